//! Multifrontal sparse symmetric indefinite LDLᵀ factorization with threshold pivoting,
//! 1×1 and 2×2 pivots, delayed pivots and exact inertia, for the KKT systems that IPOPT
//! factorizes at every iteration:
//! `K = [[W + Σ + δw I, Jᵀ], [J, −δc I]]`.
//!
//! # Why hand-written
//! IPOPT needs, from its linear solver, the factorization of a symmetric *indefinite* matrix
//! whose (2,2) block is often exactly zero, solves with it, and the exact inertia (numbers of
//! positive, negative and zero eigenvalues). The solvers that do this (MA27/MA57, MUMPS,
//! SSIDS, Pardiso) are Fortran/C libraries; Debian packages only MUMPS. No Rust crate
//! provides a sparse symmetric indefinite LDLᵀ with *delayed* pivoting: faer's sparse
//! Bunch–Kaufman pivots only inside a supernode and breaks down on zero-diagonal rows that
//! the ordering eliminates early (a constraint row before the variables it couples), which is
//! exactly the KKT case. So this crate implements the classical algorithm.
//!
//! # Algorithm
//! * **Ordering**: approximate minimum degree (AMD, Amestoy–Davis–Duff 1996) on the pattern
//!   of `K + Kᵀ`, from the `amd` crate (a safe-Rust port of SuiteSparse AMD whose only
//!   dependency is `num-traits`; writing AMD again would gain nothing). The elimination tree
//!   (Liu's algorithm) is then postordered.
//! * **Two-way split** (for two threads): AMD orders a collocation KKT matrix as one chain
//!   along the time grid. One step of nested dissection (George 1973) on that chain cuts it
//!   where half the work is done: the first half keeps AMD's order, the boundary `S` of that
//!   half goes last, and the second half is swept from its far end towards `S` (decreasing
//!   breadth-first distance from `S`, AMD's order within a distance). The two halves are
//!   then independent subtrees: [`Factor`] eliminates them on two threads (`rayon::join`)
//!   when called from a rayon pool, with the same result bit for bit as serially. On the
//!   KKT matrices tried the split keeps AMD's work (to 0.1 %) and balances to 49–50 %; it is
//!   kept only when its work is within 15 % of AMD's and the lighter half has ≥ 30 %.
//! * **Supernodes**: fundamental supernodes, then relaxed amalgamation with CHOLMOD's default
//!   rules (merge a child into its parent when the merged front has at most 4 columns, or at
//!   most 16 with < 80 % explicit zeros, 48 with < 10 %, or any size with < 5 %).
//! * **Numeric factorization** (multifrontal, Duff & Reid 1983): fronts are processed in
//!   postorder; each front is a dense `nf × nf` column-major matrix, assembled from the
//!   original entries (precomputed index maps) and from the children's contribution blocks
//!   (kept on a stack). Its fully summed variables are the supernode's own columns plus the
//!   columns its children could not eliminate (*delayed*). Pivots are chosen by the
//!   threshold test of MA57 (Duff 2004) with threshold `u` (MA57's default is 0.01):
//!   a 1×1 pivot `k` is accepted if `|a_kk| ≥ u · max_{i≠k} |a_ik|` over the whole front
//!   column; otherwise a 2×2 pivot with the largest off-diagonal entry `r` of column `k` in
//!   the fully summed rows is accepted if `|D⁻¹| [γ_k, γ_r]ᵀ ≤ [1/u, 1/u]ᵀ` (γ = the column
//!   maxima outside the 2×2 block); a column that passes neither test is tried again after
//!   each accepted pivot, and when no candidate is accepted the remaining fully summed
//!   columns are delayed to the parent front. At a root front (nothing left to delay to) the
//!   columns that still fail are eliminated with Bunch–Parlett complete pivoting on the
//!   remaining block (largest diagonal as a 1×1 pivot if it is at least half the largest
//!   off-diagonal entry, else a 2×2 on that entry; cf. Bunch & Kaufman 1977 for the 1×1/2×2
//!   choice): [`Stats::forced_pivots`] counts them.
//! * **Zero pivots**: a fully summed column whose entries (diagonal included, over the whole
//!   front) are all at most `zero_tol_rel · max_j |K_vj|` in magnitude, the maximum taken
//!   over the variable's own row of the input `K`, is a zero row/column of the current Schur
//!   complement (the row cancelled out): it counts as a zero eigenvalue, its `L` column is set
//!   to zero, and [`Factor::solve`] refuses the singular factor. Judging each variable
//!   against its own row keeps the test scale-invariant (IPOPT's `Σ` spans many decades, so
//!   a tolerance relative to `max |K|` would call well-scaled small rows zero). The default
//!   `zero_tol_rel` is [`DEFAULT_ZERO_TOL_REL`] (1e-14, about 45 ε: the rounding noise left
//!   where an exactly dependent row cancels), settable by [`Factor::set_zero_tol_rel`].
//! * **Scaling**: when delays cascade (more than `n/4`, as on IPOPT iterates with huge barrier
//!   terms, where fronts grew to half the matrix), the factorization is restarted on the
//!   symmetric Ruiz equilibration `S K S` (3 sweeps); the solve undoes `S`. Successive
//!   matrices of an optimizer are alike, so after such an abandoned attempt the next 7
//!   factorizations are equilibrated from the start (no abandoned attempt), then one tries
//!   unscaled again.
//! * **Inertia** by Sylvester's law from the block-diagonal `D`: a 1×1 pivot counts by its
//!   sign, a 2×2 pivot with negative determinant counts one of each, one with positive
//!   determinant twice the sign of its diagonal.
//!
//! The Schur complement update of a front's contribution block is done once per front as a
//! rank-`e` update of its lower triangle (tight, vectorizable column loops); the elimination
//! within the fully summed columns is right-looking, rank-1 or rank-2 per pivot.
//!
//! # References
//! * I. S. Duff, J. K. Reid, *The multifrontal solution of indefinite sparse symmetric linear
//!   equations*, ACM TOMS 9 (1983) 302–325.
//! * J. R. Bunch, L. Kaufman, *Some stable methods for calculating inertia and solving
//!   symmetric linear systems*, Math. Comp. 31 (1977) 163–179.
//! * I. S. Duff, *MA57 — a code for the solution of sparse symmetric definite and indefinite
//!   systems*, ACM TOMS 30 (2004) 118–144 (threshold 1×1/2×2 test, default `u = 0.01`).
//! * P. R. Amestoy, T. A. Davis, I. S. Duff, *An approximate minimum degree ordering
//!   algorithm*, SIAM J. Matrix Anal. Appl. 17 (1996) 886–905.
//! * Y. Chen, T. A. Davis, W. W. Hager, S. Rajamanickam, *CHOLMOD*, ACM TOMS 35 (2008)
//!   (relaxed supernode amalgamation).

mod analysis;
mod factor;
pub mod generate;

pub use analysis::Analysis;
pub use factor::{DEFAULT_SCALING_SWEEPS, Factor};

/// Default relative zero-pivot tolerance: a fully summed column whose entries are all at most
/// `DEFAULT_ZERO_TOL_REL · max_j |K_vj|` (its variable's row of the input) is a zero
/// eigenvalue.
pub const DEFAULT_ZERO_TOL_REL: f64 = 1e-14;

/// Inertia of the factorized matrix: numbers of positive, negative and zero eigenvalues.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Inertia {
    /// Number of positive eigenvalues.
    pub positive: usize,
    /// Number of negative eigenvalues.
    pub negative: usize,
    /// Number of zero eigenvalues (zero pivots); `zero > 0` means the matrix is singular.
    pub zero: usize,
}

/// Statistics of the last factorization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Stats {
    /// Number of columns delayed from a front to its parent, summed over fronts (a column
    /// delayed twice counts twice).
    pub delayed: usize,
    /// Number of 2×2 pivots.
    pub two_by_two: usize,
    /// Pivots taken at a root front by complete pivoting after the threshold test failed.
    pub forced_pivots: usize,
    /// Number of zero pivots.
    pub zero_pivots: usize,
    /// Stored entries of `L` (strictly below the diagonal, explicit zeros of the dense fronts
    /// included) plus the entries of `D`.
    pub factor_nnz: usize,
    /// Floating-point operations (multiplications and additions) of the factorization.
    pub flops: u64,
    /// Number of fronts (supernodes).
    pub fronts: usize,
    /// Largest front order met in the factorization (delays included).
    pub max_front: usize,
    /// The automatic scaling refactorized the matrix equilibrated (delays cascaded).
    pub rescaled: bool,
    /// An unscaled attempt was abandoned (delays cascaded) before the scaled factorization.
    pub abandoned: bool,
}

impl Stats {
    /// Adds the counts of `other` (a disjoint set of fronts) to these.
    pub(crate) fn add(&mut self, other: &Stats) {
        self.delayed += other.delayed;
        self.two_by_two += other.two_by_two;
        self.forced_pivots += other.forced_pivots;
        self.zero_pivots += other.zero_pivots;
        self.factor_nnz += other.factor_nnz;
        self.flops += other.flops;
        self.max_front = self.max_front.max(other.max_front);
    }
}

/// Errors of the analysis, factorization and solve.
#[derive(thiserror::Error, Debug, Clone, PartialEq)]
pub enum LdlError {
    /// `row_ptr` does not have `n + 1` entries.
    #[error("row_ptr has {got} entries, expected n + 1 = {expected}")]
    RowPtrLength {
        /// Entries given.
        got: usize,
        /// `n + 1`.
        expected: usize,
    },
    /// `row_ptr[0] != 0` or `row_ptr[n] != cols.len()`.
    #[error("row_ptr must start at 0 and end at cols.len() = {nnz}, got {first}..{last}")]
    RowPtrBounds {
        /// `row_ptr[0]`.
        first: usize,
        /// `row_ptr[n]`.
        last: usize,
        /// `cols.len()`.
        nnz: usize,
    },
    /// `row_ptr` decreases at `row`.
    #[error("row_ptr decreases at row {row}")]
    RowPtrNotMonotone {
        /// The row `i` with `row_ptr[i + 1] < row_ptr[i]`.
        row: usize,
    },
    /// A column index is `>= n`.
    #[error("column index {col} out of range (n = {n}) in row {row}")]
    ColumnOutOfRange {
        /// Row of the entry.
        row: usize,
        /// Offending column.
        col: usize,
        /// Matrix order.
        n: usize,
    },
    /// An entry lies below the diagonal (the input must be the upper triangle).
    #[error("entry ({row}, {col}) is below the diagonal: the pattern must be the upper triangle")]
    LowerEntry {
        /// Row of the entry.
        row: usize,
        /// Column of the entry (< row).
        col: usize,
    },
    /// The matrix order does not fit the 32-bit index range used by the ordering.
    #[error("matrix too large: n = {n}")]
    TooLarge {
        /// Matrix order.
        n: usize,
    },
    /// The ordering failed.
    #[error("AMD ordering failed: {0}")]
    Ordering(String),
    /// `values` does not have one entry per pattern entry.
    #[error("values has {got} entries, the pattern has {expected}")]
    ValuesLength {
        /// Entries given.
        got: usize,
        /// Pattern entries.
        expected: usize,
    },
    /// A value is NaN or infinite.
    #[error("value {index} is not finite")]
    NonFinite {
        /// Index into `values`.
        index: usize,
    },
    /// The pivot threshold is outside `(0, 0.5]`.
    #[error("pivot threshold {0} outside (0, 0.5]")]
    PivotTol(f64),
    /// The right-hand side does not have `n` entries.
    #[error("right-hand side has {got} entries, expected {expected}")]
    RhsLength {
        /// Entries given.
        got: usize,
        /// Matrix order.
        expected: usize,
    },
    /// `solve` was called without a successful factorization.
    #[error("no successful factorization to solve with")]
    NotFactorized,
    /// `solve` was called on a singular factor (zero pivots).
    #[error("the matrix is singular ({zero} zero pivots)")]
    Singular {
        /// Number of zero pivots.
        zero: usize,
    },
}
