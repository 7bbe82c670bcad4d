//! The transcription of a [`Problem`] into a sparse [`Nlp`]: variables, constraints, exact
//! sparse Jacobian and Lagrangian Hessian, and automatic scaling.
//!
//! **Variables**: first the static parameters ([`crate::problem::Parameter`]), one column
//! each; then phase by phase: at every point the states, and the controls where the point is
//! collocated ([`crate::collocation`]) — except the controls a parameter supplies, whose
//! input slot maps to the parameter's column at every point; then t₀ and t_f.
//! **Constraints**, phase by phase: the defect rows (state by state), the path functions at every collocated point,
//! control-rate limits between consecutive collocated points, the boundary conditions, the
//! duration bound; then the linkages, then the boundary values given by parameters. Linear
//! rows whose variables the bounds all fix (the duration of a phase with fixed t₀ and t_f,
//! the time linkage between two such phases) are checked at build time and left out: as
//! `0 = 0` rows they would make the constraint Jacobian rank-deficient.
//!
//! **Derivatives.** The model is evaluated once per collocated point on dual vectors: the
//! per-point Jacobian block (outputs × `[x, u, t]`) and the Hessian of the multiplier-weighted
//! outputs. Time enters through the duration T = t_f − t₀ multiplying the rates and through
//! t = t₀ + τT; the chain rule for both is applied here exactly (see
//! [`crate::model::PointFunctions::hessian`]). The sparsity structure — the entries of the
//! per-point blocks that can be non-zero (see "Structure" below), the linear terms and the
//! endpoint blocks — is found once when the transcription is built. No finite differences. A
//! parameter's column appears in the block of every point (of every phase) that uses it: the
//! entries of one (row, column) or (column, column) pair are merged into one non-zero when the
//! structure is built, and the per-point contributions are summed into it — the model's
//! derivatives are used unchanged.
//!
//! **Structure.** Each point's blocks are dense over its local variables `[x, u, t₀, t_f]`,
//! but many of their entries are structurally zero (a rate that does not depend on a state,
//! a path function of the controls only): on Betts' shuttle 34 of the 70 Jacobian and 36 of
//! the 100 Hessian entries of a point. With [`Sparsity::Tape`] only the entries that can be
//! non-zero are registered; the default, [`Sparsity::Dense`], registers the whole blocks,
//! because MUMPS factorizes those faster here (measured below). When the transcription is
//! built with `Tape`, the recording tape
//! ([`crate::model::PointFunctions::structure`], [`crate::tape::PointStructure`]) gives at every
//! collocated point of the starting point (the guess, clamped to the bounds) the inputs each
//! output depends on, `J_r`, and the input pairs with a possibly non-zero second derivative of
//! some output, `H`, for the branches the model takes there; they are united over the points
//! of each phase (one structure per phase). The NLP entries follow by the chain rule through
//! `T = t_f − t₀` and `t = t₀ + τT`:
//!
//! * defect row of state `i` (term `c·T·f_i` of a point): the x and u columns in `J_i`;
//!   t₀ and t_f (`∂/∂t_f = c·(f_i + T·τ·∂f_i/∂t)`, `∂/∂t₀ = c·(−f_i + T·(1−τ)·∂f_i/∂t)`)
//!   unless `f_i` is constant and zero at every point of the guess;
//! * path row `k`: the x and u columns in `J_k`; t₀ and t_f if `J_k` contains t;
//! * Hessian of a point's terms `Φ = T·φ_T + w_pᵀ·path`, `φ_T = w_fᵀ f + w_l·L`: the x/u pair
//!   `(a, b)` if `H(a, b)`; `(a, t₀)` and `(a, t_f)` if `H(a, t)` or `φ_T` depends on `z_a`
//!   (`a` in the `J` of a rate or of the integrand), since
//!   `∂²Φ/∂z_a∂t_f = τ·∂²Φ/∂z_a∂t + ∂φ_T/∂z_a` — the duration multiplies the rates, so
//!   `∂²/∂x∂t_f ≠ 0` wherever `∂f/∂x ≠ 0`; the t₀/t_f pairs if `H(t, t)` or `φ_T` depends on t.
//!
//! Linear rows (control rates, durations, linkages, boundary values given by parameters) and
//! the endpoint blocks (boundary conditions, Mayer terms) are registered whole, as before. A
//! control supplied by a parameter takes that control's entries, in the parameter's column.
//!
//! Measured (HS; registered here → as IPOPT counts them after removing the fixed variables'
//! columns): Betts' shuttle, N = 100: Jacobian 30,026 → 20,226 (IPOPT 25,749 → 18,963),
//! Hessian 12,666 → 8,458 (IPOPT 8,806 → 7,013). The shuttle's flight-path states are
//! evaluated at longitude 0 on its round, non-rotating Earth
//! ([`crate::three_dof::ThreeDofPhase::longitude_symmetric`]), so the longitude is in no
//! block; the 7 other inputs of a point are all coupled in the Hessian, as in CasADi's
//! textbook equations, whose Jacobian is sparser (16,414 and 6,184 non-zeros): the general
//! model's rates of speed and flight-path angle go through the NED velocity vector, which
//! couples them structurally to latitude, heading and bank where the terms cancel in value.
//! Delta III in ECI states, 20 intervals per phase: Jacobian 34,814 → 23,710 (IPOPT 32,119 →
//! 21,355), Hessian 12,312 both (its Lagrangian couples every input of a point). Iterations
//! and optima are unchanged; MUMPS's time did not follow the non-zeros: instructions of the
//! whole solve (cachegrind, one thread, QAMD ordering) Tape ÷ Dense = 2.95 ÷ 2.62 G (shuttle
//! N = 100; 3.02 ÷ 2.78 G before the longitude symmetry), 11.6 ÷ 10.7 G (N = 400), 2.82 ÷
//! 2.71 G (Delta III) — with the sparser pattern MUMPS 5.5 builds about twice as many, smaller
//! fronts (its integer workspace INFO(10) 40,000 against 19,000 words on the shuttle, for
//! 15 % fewer factor entries) under the orderings tried (QAMD, AMD, AMF, METIS, SCOTCH,
//! auto; with or without MUMPS's scaling and permutation). Hence the default
//! [`Sparsity::Dense`]; `Tape` remains for models whose blocks are sparser.
//!
//! *Branches.* The structure is that of the branches taken at the guess points; the model
//! may take another one later (a table segment, a clamp, a `max`). Every Jacobian and Hessian
//! evaluation computes the dense per-point blocks anyway, so each contribution to an entry
//! left out is compared with exactly 0.0 as the values are accumulated (one comparison per
//! entry, no allocation; structural zeros are exact zeros of the dual-number and tape
//! derivatives, so no tolerance applies, and a NaN counts as non-zero). A non-zero one is
//! never dropped: it is a [`TranscriptionError::StructureChanged`] naming the phase, the time,
//! the row ([`Transcription::describe_row`]) or Hessian column and the input; that callback
//! and every later one fail, the iteration callback stops IPOPT, and
//! [`Transcription::structure_error`] holds the error. [`crate::solve::optimize`] then rebuilds
//! the mesh with [`Sparsity::Dense`] (every entry of the local blocks: the structure before
//! this choice) and solves again from the same start, noting it in
//! [`crate::solve::MeshPass::structure_fallback`]. The `active` input mask of the Hessian
//! pass ([`crate::model::InputMask`]) is independent of this and unchanged.
//!
//! **Scaling.** The NLP variables are `y = x / s_x` with `s_x` from the variable's bounds
//! (the larger finite magnitude) or, when unbounded, the largest magnitude of that state or
//! control in the initial guess (a parameter: its own `scale` if given, else its bounds, else
//! its guess); defect rows are scaled by their state's scale, path and
//! boundary rows by their bounds' magnitude, the objective by its value at the guess (or the
//! problem's `objective_scale`). IPOPT's own gradient-based scaling then acts on top.

use rustc_hash::FxHashMap;

use crate::collocation::{Method, PointSpec, discretize};
use crate::model::{Dims, InputMask, ModelError};
use crate::nlp::{EvalError, IterationInfo, Nlp};
use crate::problem::{Bound, End, Problem};

/// Problems found before the solver starts.
#[derive(Debug, Clone, thiserror::Error)]
pub enum TranscriptionError {
    /// A bound has lower > upper or a NaN.
    #[error("phase `{phase}`: bound of {what} is inconsistent: [{lo}, {hi}]")]
    Bound {
        /// Phase name.
        phase: String,
        /// Which bound.
        what: String,
        /// Lower.
        lo: f64,
        /// Upper.
        hi: f64,
    },
    /// Wrong number of entries.
    #[error("phase `{phase}`: {what} has {got} entries, the model needs {want}")]
    Size {
        /// Phase name.
        phase: String,
        /// What.
        what: String,
        /// Given.
        got: usize,
        /// Needed.
        want: usize,
    },
    /// A mesh that is not increasing from 0 to 1 or too small.
    #[error("phase `{phase}`: mesh invalid: {reason}")]
    Mesh {
        /// Phase name.
        phase: String,
        /// Why.
        reason: String,
    },
    /// An index out of range (linkage, objective).
    #[error("{0}")]
    Index(String),
    /// A linear constraint between variables that the bounds fix (a duration, a linkage)
    /// that their fixed values violate.
    #[error("{what}: the fixed values give {value}, outside [{lo}, {hi}]")]
    FixedRow {
        /// The constraint.
        what: String,
        /// Its value at the fixed variables.
        value: f64,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// The guess cannot be used.
    #[error("phase `{phase}`: initial guess invalid: {reason}")]
    Guess {
        /// Phase name.
        phase: String,
        /// Why.
        reason: String,
    },
    /// A static parameter is malformed or used inconsistently.
    #[error("parameter `{name}`: {reason}")]
    Parameter {
        /// Parameter name.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// A derivative entry left out of the NLP structure (structurally zero at every point of
    /// the initial guess, see the module doc, "Structure") is not zero: the model has taken
    /// another branch. The solver run is ended; [`crate::solve::optimize`] re-solves with
    /// [`Sparsity::Dense`].
    #[error(
        "phase `{phase}`, t = {t} s: {what} depends on {input}, which the structure found at the initial guess left out"
    )]
    StructureChanged {
        /// Phase name.
        phase: String,
        /// Time of the point (s).
        t: f64,
        /// The Jacobian row ([`Transcription::describe_row`]) or Hessian entry.
        what: String,
        /// The variable (state, control, parameter, t0 or tf).
        input: String,
    },
    /// The model fails at the initial guess.
    #[error("phase `{phase}`: the model fails at the initial guess (t = {t} s): {source}")]
    Model {
        /// Phase name.
        phase: String,
        /// Time of the failing point.
        t: f64,
        /// The model error.
        source: ModelError,
    },
}

/// Meshes of the phases: interval breaks in normalized time, from 0 to 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Mesh {
    /// Increasing breaks τ₀ = 0 < … < τ_N = 1.
    pub breaks: Vec<f64>,
}

impl Mesh {
    /// `n` equal intervals.
    pub fn uniform(n: usize) -> Self {
        Self {
            breaks: (0..=n).map(|k| k as f64 / n as f64).collect(),
        }
    }
    /// Number of intervals.
    pub fn intervals(&self) -> usize {
        self.breaks.len().saturating_sub(1)
    }
}

/// Which entries of the per-point derivative blocks the NLP structures hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Sparsity {
    /// Only the entries the recording tape finds structurally non-zero at some point of the
    /// initial guess ([`crate::model::PointFunctions::structure`], united over the points;
    /// see the module doc, "Structure"), checked at every evaluation.
    Tape,
    /// Every entry of each point's block over its local variables `[x, u, t₀, t_f]` (the
    /// default: on the benchmark problems MUMPS factorizes these faster, module doc).
    #[default]
    Dense,
}

/// The entries of the per-point blocks of one phase that the NLP structures hold, in the
/// point inputs `z = [x, u, t]`.
#[derive(Debug, Clone)]
struct PhaseSparsity {
    /// Per output `[f; path; L]`: the inputs of its Jacobian row.
    jac: Vec<InputMask>,
    /// Per input (row of the symmetric `nz × nz` Hessian of the point's Lagrangian terms):
    /// the inputs of its row.
    hess: Vec<InputMask>,
    /// The inputs of `∇φ_T`, `φ_T = w_fᵀ f + w_l·L` (the terms the duration multiplies):
    /// the union of the rate rows and the integrand row.
    phi_t: InputMask,
    /// Per state: its defect rows keep their t₀ and t_f columns (the rate is not constant,
    /// or not zero at some point of the guess: `∂(T·f)/∂t_f ∋ f`).
    rate_time: Vec<bool>,
}

impl PhaseSparsity {
    fn dense(d: Dims) -> Self {
        let all = InputMask::all(d.nz());
        Self {
            jac: vec![all; d.nout()],
            hess: vec![all; d.nz()],
            phi_t: all,
            rate_time: vec![true; d.nx],
        }
    }
    /// Whether the Jacobian entry of defect row `comp` at local variable `k` (of `nv`: x, u
    /// when collocated, then t₀, t_f) is kept.
    fn defect_keeps(&self, comp: usize, k: usize, nv: usize) -> bool {
        if k + 2 >= nv {
            self.rate_time[comp]
        } else {
            self.jac[comp].contains(k)
        }
    }
    /// Same for path row `comp` (an output index ≥ n_x); `t` is the index of t in z.
    fn path_keeps(&self, comp: usize, k: usize, nv: usize, t: usize) -> bool {
        self.jac[comp].contains(if k + 2 >= nv { t } else { k })
    }
    /// Whether the Hessian entry between local variables `a` and `b` (x, u, t₀, t_f of a
    /// collocated point, `nl = nz + 1` of them) is kept: through `t = t₀ + τT` and the
    /// factor `T = t_f − t₀` of `φ_T`, the t₀ and t_f entries of input `a` are
    /// `∂²Φ/∂z_a∂t·(1−τ or τ) ∓ ∂φ_T/∂z_a`.
    fn hess_keeps(&self, a: usize, b: usize, nz: usize) -> bool {
        let t = nz - 1;
        let time = |k: usize| k >= t;
        match (time(a), time(b)) {
            (false, false) => self.hess[a].contains(b),
            (true, false) => self.hess[b].contains(t) || self.phi_t.contains(b),
            (false, true) => self.hess[a].contains(t) || self.phi_t.contains(a),
            (true, true) => self.hess[t].contains(t) || self.phi_t.contains(t),
        }
    }
}

/// Value index of an entry left out of a structure.
const NONE: usize = usize::MAX;

/// Adds `v` to `values[i]`; an entry left out (`i == NONE`) must be exactly zero (false if not).
#[inline]
fn put(values: &mut [f64], i: usize, v: f64) -> bool {
    if i == NONE {
        v == 0.0
    } else {
        values[i] += v;
        true
    }
}

#[derive(Debug, Clone)]
struct Point {
    spec: PointSpec,
    x: usize,
    u: Option<usize>,
    path_row: Option<usize>,
}

/// Where the NLP column of a control of a collocated point is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ControlCol {
    /// The point's own control block, at this offset.
    Point(usize),
    /// A static parameter's column.
    Parameter(usize),
}

impl ControlCol {
    /// The column at a point whose own control block starts at `u`.
    fn at(self, u: usize) -> usize {
        match self {
            Self::Point(o) => u + o,
            Self::Parameter(c) => c,
        }
    }
}

#[derive(Debug, Clone)]
struct DynPlan {
    point: usize,
    comp: usize,
    coef: f64,
    row: usize,
    /// Jacobian value indices for the point's z columns (x, u) then t₀, t_f (`NONE`: left out
    /// of the structure, must be zero).
    idx: Vec<usize>,
}

#[derive(Debug, Clone)]
struct PathPlan {
    point: usize,
    k: usize,
    row: usize,
    idx: Vec<usize>,
}

/// A run of whole constraint rows of the Jacobian: its values `vals` (entries are numbered
/// row by row, so a run of rows is a run of entries) and the constant entries, dynamics and
/// path plans of those rows (each list is in row order). Blocks are filled in parallel:
/// every entry gets its contributions in the order of the serial fill (the constants, then
/// the plans in list order), so the values do not depend on the number of threads.
#[derive(Debug, Clone)]
struct JacBlock {
    vals: std::ops::Range<usize>,
    consts: std::ops::Range<usize>,
    dyns: std::ops::Range<usize>,
    paths: std::ops::Range<usize>,
}

/// One phase's dynamics plans by point: `(ptr, entries)`, point `j`'s plans are
/// `entries[ptr[j]..ptr[j + 1]]` as `(state, coefficient, row)` ([`Transcription`]'s
/// `wf_plans`).
type WfPlans = (Vec<usize>, Vec<(usize, f64, usize)>);

/// Number of row blocks of the Jacobian fill (a fixed number: the values do not depend on
/// it; about four tasks per thread on two to four threads).
const JAC_BLOCKS: usize = 16;

/// Blocks of whole rows ([`JacBlock`]), each with about the same number of plans; one
/// block when the entries, the constant entries or the plans are not in row order (then
/// the fill is serial).
fn jac_blocks(
    m: usize,
    entries: &[(usize, usize)],
    consts: &[(usize, f64)],
    dyns: &[DynPlan],
    paths: &[PathPlan],
) -> Vec<JacBlock> {
    let one = vec![JacBlock {
        vals: 0..entries.len(),
        consts: 0..consts.len(),
        dyns: 0..dyns.len(),
        paths: 0..paths.len(),
    }];
    let sorted = entries.windows(2).all(|w| w[0].0 <= w[1].0)
        && consts
            .windows(2)
            .all(|w| entries[w[0].0].0 <= entries[w[1].0].0)
        && dyns.windows(2).all(|w| w[0].row <= w[1].row)
        && paths.windows(2).all(|w| w[0].row <= w[1].row);
    if !sorted || m == 0 {
        return one;
    }
    // Row r's entries start at `first_at(r)`.
    let first_at = |r: usize| entries.partition_point(|e| e.0 < r);
    let total = dyns.len() + paths.len();
    let mut blocks = Vec::with_capacity(JAC_BLOCKS);
    let (mut r0, mut d0, mut p0, mut c0) = (0usize, 0usize, 0usize, 0usize);
    for b in 1..=JAC_BLOCKS {
        // The row where the b-th share of the plans ends (the last block takes every row).
        let r1 = if b == JAC_BLOCKS {
            m
        } else {
            let goal = total * b / JAC_BLOCKS;
            let (mut lo, mut hi) = (r0, m);
            while lo < hi {
                let mid = (lo + hi) / 2;
                let done =
                    dyns.partition_point(|d| d.row < mid) + paths.partition_point(|p| p.row < mid);
                if done < goal { lo = mid + 1 } else { hi = mid }
            }
            lo
        };
        if r1 <= r0 && b != JAC_BLOCKS {
            continue;
        }
        let d1 = dyns.partition_point(|d| d.row < r1);
        let p1 = paths.partition_point(|p| p.row < r1);
        let c1 = consts.partition_point(|c| entries[c.0].0 < r1);
        blocks.push(JacBlock {
            vals: first_at(r0)..first_at(r1),
            consts: c0..c1,
            dyns: d0..d1,
            paths: p0..p1,
        });
        (r0, d0, p0, c0) = (r1, d1, p1, c1);
    }
    blocks
}

#[derive(Debug, Clone)]
struct BoundaryPlan {
    phase: usize,
    which: usize,
    end: End,
    row: usize,
    vars: Vec<usize>,
    jac_idx: Vec<usize>,
    hess_idx: Vec<usize>,
}

#[derive(Debug, Clone)]
struct PhaseLayout {
    dims: Dims,
    points: Vec<Point>,
    t0: usize,
    tf: usize,
    rows: Vec<crate::collocation::RowSpec>,
    defect_row0: usize,
    /// The state components with defect rows (see [`crate::model::PhaseModel::constant_states`]).
    dcomps: Vec<usize>,
    /// Per point: Hessian value index for each (a, b) with a ≥ b over the point's local
    /// variables [x, u, t₀, t_f] (row-major over the local square, unused above the diagonal;
    /// `NONE` for an entry left out of the structure).
    hess_idx: Vec<Vec<usize>>,
    method: Method,
    mesh: Mesh,
    /// Per control: its column at a collocated point.
    controls: Vec<ControlCol>,
    /// Some control comes from a parameter (else every point's controls are contiguous).
    uses_parameters: bool,
}

impl PhaseLayout {
    /// NLP column of control `i` at a point whose own control block starts at `u`.
    fn control_col(&self, u: usize, i: usize) -> usize {
        self.controls[i].at(u)
    }
}

/// Observer of solver iterations; `false` stops the solver.
pub type IterationHook<'p> = Box<dyn FnMut(&IterationInfo) -> bool + Send + 'p>;

/// Relative tolerance (of the largest fixed value) within which a linkage between fixed
/// variables counts as satisfied: round-off of the sums that computed the fixed values
/// (e.g. staging times 75.2 + 75.2), far below any intended jump.
const FIXED_ROW_RTOL: f64 = 1e-12;

/// The value of the linear row `Σ c_i x_i` when the bounds fix all its variables, else `None`.
fn fixed_row(lo: &[f64], hi: &[f64], terms: &[(usize, f64)]) -> Option<f64> {
    terms
        .iter()
        .map(|&(i, c)| (lo[i] == hi[i]).then(|| c * lo[i]))
        .sum()
}

/// A transcribed problem, implementing [`Nlp`] in scaled variables.
pub struct Transcription<'p> {
    problem: &'p Problem,
    phases: Vec<PhaseLayout>,
    n: usize,
    m: usize,
    var_lo: Vec<f64>,
    var_hi: Vec<f64>,
    con_lo: Vec<f64>,
    con_hi: Vec<f64>,
    x_scale: Vec<f64>,
    g_scale: Vec<f64>,
    f_scale: f64,
    start: Vec<f64>,
    jac_entries: Vec<(usize, usize)>,
    /// Per Jacobian entry: `x_scale[column] / g_scale[row]` (the NLP's scaling).
    jac_scale: Vec<f64>,
    /// The Jacobian's values in blocks of whole rows, to be filled in parallel (see
    /// [`JacBlock`]).
    jac_blocks: Vec<JacBlock>,
    jac_const: Vec<(usize, f64)>,
    dyn_plans: Vec<DynPlan>,
    path_plans: Vec<PathPlan>,
    boundary: Vec<BoundaryPlan>,
    mayer: Vec<BoundaryPlan>,
    hess_entries: Vec<(usize, usize)>,
    /// Per Hessian entry: `x_scale[a] · x_scale[b]`.
    hess_scale: Vec<f64>,
    /// Per phase, the dynamics plans by point (compressed: point `j`'s are
    /// `entries[ptr[j]..ptr[j + 1]]`, as `(state, coefficient, row)` in plan order): the
    /// weights `w_f` of the point's dynamics in the Hessian of the Lagrangian.
    wf_plans: Vec<WfPlans>,
    /// Linear rows: (row, [(var, coef)]) — linkages, control rates, durations.
    linear_rows: Vec<(usize, Vec<(usize, f64)>)>,
    // Work buffers.
    xbuf: Vec<f64>,
    out: Vec<Vec<f64>>,
    jac: Vec<Vec<f64>>,
    /// Per phase: the point inputs seen active (non-zero Jacobian column) at any point of
    /// any Jacobian evaluated so far, starting with every point of the initial guess; the
    /// Hessian pass seeds only these (see [`crate::model::InputMask`]).
    active: Vec<InputMask>,
    /// Per phase: the per-point Hessian blocks of one Hessian evaluation (see `hess_stride`).
    hbuf: Vec<Vec<f64>>,
    /// Per phase, per point: the recording of the last Jacobian evaluation, reused by the
    /// Hessian at the same point (IPOPT evaluates the Jacobian, then the Hessian, at each new
    /// iterate), and the unscaled variables it was made at (empty: none valid).
    tapes: Vec<Vec<crate::tape::PointTape>>,
    tapes_x: Vec<f64>,
    /// Observer of solver iterations.
    pub on_iteration: Option<IterationHook<'p>>,
    /// Evaluate the collocation points on the current rayon pool (default `false`: on the
    /// calling thread; [`crate::solve::optimize`] sets it and runs the solve inside a pool of
    /// its own, see [`crate::solve::OptimizeOptions::parallel`]).
    pub parallel: bool,
    /// Number of model evaluations per kind (values, Jacobians, Hessians), for benchmarks.
    pub evaluations: [usize; 3],
    /// The structure choice this transcription was built with.
    structure: Sparsity,
    /// The first entry outside the structure found non-zero (ends the solver run).
    structure_error: Option<TranscriptionError>,
}

struct Builder {
    /// Entry index by (row, column). Fx hashing (rustc's, not DoS-resistant: the keys are
    /// the transcription's own indices) instead of the standard SipHash: 1.0 % fewer
    /// instructions for a whole shuttle solve at N = 100 and at N = 400 (cachegrind).
    map: FxHashMap<(usize, usize), usize>,
    entries: Vec<(usize, usize)>,
}

impl Builder {
    fn new() -> Self {
        Self {
            map: FxHashMap::default(),
            entries: Vec::new(),
        }
    }
    fn idx(&mut self, r: usize, c: usize) -> usize {
        let n = self.entries.len();
        *self.map.entry((r, c)).or_insert_with(|| {
            self.entries.push((r, c));
            n
        })
    }
    fn lower(&mut self, a: usize, b: usize) -> usize {
        if a >= b {
            self.idx(a, b)
        } else {
            self.idx(b, a)
        }
    }
}

fn check_bound(
    phase: &str,
    what: impl Fn() -> String,
    b: &Bound,
) -> Result<(), TranscriptionError> {
    if b.lo.is_nan() || b.hi.is_nan() || b.lo > b.hi {
        return Err(TranscriptionError::Bound {
            phase: phase.into(),
            what: what(),
            lo: b.lo,
            hi: b.hi,
        });
    }
    Ok(())
}

/// The tape's structure of a phase's point functions, united over its collocated points at
/// the starting point `start` (see the module doc, "Structure").
fn phase_sparsity(
    model: &dyn crate::model::PointFunctions,
    phase: &str,
    points: &[Point],
    controls: &[ControlCol],
    start: &[f64],
    (t0, tf): (usize, usize),
) -> Result<PhaseSparsity, TranscriptionError> {
    let d = model.dims();
    let nz = d.nz();
    if nz > crate::model::MAX_POINT_INPUTS {
        return Err(TranscriptionError::Model {
            phase: phase.into(),
            t: start[t0],
            source: ModelError::TooManyInputs(nz),
        });
    }
    let mut sp = PhaseSparsity {
        jac: vec![InputMask::empty(); d.nout()],
        hess: vec![InputMask::empty(); nz],
        phi_t: InputMask::empty(),
        rate_time: vec![false; d.nx],
    };
    let mut z = [0.0; crate::model::MAX_POINT_INPUTS];
    let mut out = vec![0.0; d.nout()];
    for p in points {
        let Some(u) = p.u else { continue };
        z[..d.nx].copy_from_slice(&start[p.x..p.x + d.nx]);
        for (i, c) in controls.iter().enumerate() {
            z[d.nx + i] = start[c.at(u)];
        }
        let t = start[t0] + p.spec.tau * (start[tf] - start[t0]);
        z[nz - 1] = t;
        let model_err = |source| TranscriptionError::Model {
            phase: phase.into(),
            t,
            source,
        };
        let s = model.structure(&z[..nz]).map_err(model_err)?;
        model.values(&z[..nz], &mut out).map_err(model_err)?;
        for (a, b) in sp.jac.iter_mut().zip(&s.jacobian) {
            *a = a.union(*b);
        }
        for (a, b) in sp.hess.iter_mut().zip(&s.hessian) {
            *a = a.union(*b);
        }
        for (rt, f) in sp.rate_time.iter_mut().zip(&out) {
            *rt |= *f != 0.0;
        }
    }
    for i in 0..d.nx {
        sp.rate_time[i] |= sp.jac[i] != InputMask::empty();
        sp.phi_t = sp.phi_t.union(sp.jac[i]);
    }
    if d.nl > 0 {
        sp.phi_t = sp.phi_t.union(sp.jac[d.nx + d.np]);
    }
    Ok(sp)
}

/// Checks the static parameters and their uses; returns each parameter's bounds intersected
/// with those of every control it supplies.
fn parameter_bounds(problem: &Problem) -> Result<Vec<Bound>, TranscriptionError> {
    let perr = |k: usize, reason: String| TranscriptionError::Parameter {
        name: problem.parameters[k].name.clone(),
        reason,
    };
    let mut bounds: Vec<Bound> = problem.parameters.iter().map(|p| p.bound).collect();
    for (k, p) in problem.parameters.iter().enumerate() {
        let b = p.bound;
        if b.lo.is_nan() || b.hi.is_nan() || b.lo > b.hi {
            return Err(perr(
                k,
                format!("bounds are inconsistent: [{}, {}]", b.lo, b.hi),
            ));
        }
        if let Some(s) = p.scale {
            let positive = s.is_finite() && s > 0.0;
            if !positive {
                return Err(perr(k, format!("scale {s} must be finite and positive")));
            }
        }
    }
    for ph in &problem.phases {
        let nu = ph.model.dims().nu;
        if ph.control_parameter.len() != nu {
            return Err(TranscriptionError::Size {
                phase: ph.name.clone(),
                what: "control_parameter".into(),
                got: ph.control_parameter.len(),
                want: nu,
            });
        }
        let cnames = ph.model.control_names();
        for (i, cp) in ph.control_parameter.iter().enumerate() {
            let Some(k) = *cp else { continue };
            let Some(b) = bounds.get_mut(k) else {
                return Err(TranscriptionError::Index(format!(
                    "phase `{}`: control {} uses parameter {k}, but there are {} parameters",
                    ph.name,
                    cnames[i],
                    problem.parameters.len()
                )));
            };
            if ph.control_parameter[..i].contains(&Some(k)) {
                return Err(perr(
                    k,
                    format!("supplies two controls of phase `{}`", ph.name),
                ));
            }
            let cb = ph.control_bounds.get(i).copied().unwrap_or(Bound::FREE);
            let joint = b.intersect(&cb);
            let meet = joint.lo <= joint.hi;
            if !meet {
                return Err(perr(
                    k,
                    format!(
                        "bounds [{}, {}] do not meet the bounds [{}, {}] of control {} of phase `{}`",
                        b.lo, b.hi, cb.lo, cb.hi, cnames[i], ph.name
                    ),
                ));
            }
            *b = joint;
        }
    }
    for (k, (p, b)) in problem.parameters.iter().zip(&bounds).enumerate() {
        let inside = p.guess >= b.lo && p.guess <= b.hi;
        if !inside {
            return Err(perr(
                k,
                format!(
                    "guess {} is outside its bounds [{}, {}]",
                    p.guess, b.lo, b.hi
                ),
            ));
        }
    }
    for t in &problem.parameter_objective {
        let finite = t.weight.is_finite();
        if t.parameter >= problem.parameters.len() || !finite {
            return Err(TranscriptionError::Index(format!(
                "objective term on parameter {} (weight {}): no such parameter or a non-finite weight",
                t.parameter, t.weight
            )));
        }
    }
    Ok(bounds)
}

/// Linear interpolation of a guess table at time t (clamped at the ends).
pub(crate) fn interp_rows(times: &[f64], rows: &[Vec<f64>], t: f64, out: &mut [f64]) {
    let n = times.len();
    if n == 1 || t <= times[0] {
        out.copy_from_slice(&rows[0][..out.len()]);
        return;
    }
    if t >= times[n - 1] {
        out.copy_from_slice(&rows[n - 1][..out.len()]);
        return;
    }
    let k = times.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
    let w = (t - times[k]) / (times[k + 1] - times[k]);
    for (i, o) in out.iter_mut().enumerate() {
        *o = rows[k][i] * (1.0 - w) + rows[k + 1][i] * w;
    }
}

impl<'p> Transcription<'p> {
    /// Transcribes `problem` with `method` on the given meshes (one per phase), checking the
    /// problem first. The initial point comes from each phase's guess.
    pub fn new(
        problem: &'p Problem,
        method: Method,
        meshes: &[Mesh],
    ) -> Result<Self, TranscriptionError> {
        Self::with_guesses(problem, method, meshes, None, None)
    }

    /// As [`Transcription::new`], with the initial point from `guesses` (one per phase)
    /// instead of the phases' own guesses and from `parameters` (one per problem parameter)
    /// instead of the parameters' guesses (warm start from a previous solution).
    pub fn with_guesses(
        problem: &'p Problem,
        method: Method,
        meshes: &[Mesh],
        guesses: Option<&[crate::problem::Guess]>,
        parameters: Option<&[f64]>,
    ) -> Result<Self, TranscriptionError> {
        Self::with_structure(
            problem,
            method,
            meshes,
            guesses,
            parameters,
            Sparsity::default(),
        )
    }

    /// As [`Transcription::with_guesses`], with the given choice of derivative structure
    /// (see the module doc, "Structure").
    pub fn with_structure(
        problem: &'p Problem,
        method: Method,
        meshes: &[Mesh],
        guesses: Option<&[crate::problem::Guess]>,
        parameters: Option<&[f64]>,
        structure: Sparsity,
    ) -> Result<Self, TranscriptionError> {
        if meshes.len() != problem.phases.len() {
            return Err(TranscriptionError::Index(format!(
                "{} meshes for {} phases",
                meshes.len(),
                problem.phases.len()
            )));
        }
        if let Method::Radau { degree } = method
            && degree == 0
        {
            return Err(TranscriptionError::Index("Radau degree must be ≥ 1".into()));
        }
        let mut n = 0usize;
        let mut m = 0usize;
        let mut phases = Vec::new();
        let (mut var_lo, mut var_hi, mut con_lo, mut con_hi) = (vec![], vec![], vec![], vec![]);
        let mut start = Vec::new();
        let mut x_scale = Vec::new();
        let mut g_scale = Vec::new();
        let mut jb = Builder::new();
        let mut hb = Builder::new();
        let mut jac_const: Vec<(usize, f64)> = Vec::new();
        let mut dyn_plans = Vec::new();
        let mut path_plans = Vec::new();
        let mut boundary = Vec::new();
        let mut linear_rows: Vec<(usize, Vec<(usize, f64)>)> = Vec::new();
        // Static parameters: columns 0..n_p.
        let pbounds = parameter_bounds(problem)?;
        for (k, (par, b)) in problem.parameters.iter().zip(&pbounds).enumerate() {
            let g = parameters
                .and_then(|v| v.get(k))
                .copied()
                .unwrap_or(par.guess);
            var_lo.push(b.lo);
            var_hi.push(b.hi);
            start.push(g.clamp(b.lo, b.hi));
            x_scale.push(par.scale.unwrap_or_else(|| {
                b.magnitude().unwrap_or(if par.guess != 0.0 {
                    par.guess.abs()
                } else {
                    1.0
                })
            }));
            n += 1;
        }
        for (pi, ph) in problem.phases.iter().enumerate() {
            let d = ph.model.dims();
            let name = ph.name.as_str();
            let size = |what: &str, got: usize, want: usize| {
                if got == want {
                    Ok(())
                } else {
                    Err(TranscriptionError::Size {
                        phase: name.into(),
                        what: what.into(),
                        got,
                        want,
                    })
                }
            };
            size("state_bounds", ph.state_bounds.len(), d.nx)?;
            size("initial_state", ph.initial_state.len(), d.nx)?;
            size("final_state", ph.final_state.len(), d.nx)?;
            size("control_bounds", ph.control_bounds.len(), d.nu)?;
            size("path_bounds", ph.path_bounds.len(), d.np)?;
            size("control_rate", ph.control_rate.len(), d.nu)?;
            let snames = ph.model.state_names();
            let cnames = ph.model.control_names();
            let pnames = ph.model.path_names();
            for i in 0..d.nx {
                check_bound(name, || format!("state {}", snames[i]), &ph.state_bounds[i])?;
                check_bound(
                    name,
                    || format!("initial state {}", snames[i]),
                    &ph.state_bounds[i].intersect(&ph.initial_state[i]),
                )?;
                check_bound(
                    name,
                    || format!("final state {}", snames[i]),
                    &ph.state_bounds[i].intersect(&ph.final_state[i]),
                )?;
            }
            for (i, b) in ph.control_bounds.iter().enumerate() {
                check_bound(name, || format!("control {}", cnames[i]), b)?;
            }
            for (i, b) in ph.path_bounds.iter().enumerate() {
                check_bound(name, || format!("path constraint {}", pnames[i]), b)?;
            }
            check_bound(name, || "t0".into(), &ph.t0)?;
            check_bound(name, || "tf".into(), &ph.tf)?;
            check_bound(name, || "duration".into(), &ph.duration)?;
            for bc in &ph.boundary {
                check_bound(
                    name,
                    || format!("boundary {}", bc.function.name()),
                    &bc.bound,
                )?;
            }
            if ph.tf.hi <= ph.t0.lo || ph.duration.hi <= 0.0 {
                return Err(TranscriptionError::Bound {
                    phase: name.into(),
                    what: "phase duration (t0/tf bounds allow no positive duration)".into(),
                    lo: ph.tf.hi - ph.t0.lo,
                    hi: ph.duration.hi,
                });
            }
            let mesh = &meshes[pi];
            if mesh.breaks.len() < 2
                || mesh.breaks[0] != 0.0
                || *mesh.breaks.last().unwrap_or(&0.0) != 1.0
                || mesh.breaks.windows(2).any(|w| !(w[1] > w[0]))
            {
                return Err(TranscriptionError::Mesh {
                    phase: name.into(),
                    reason: "breaks must increase strictly from 0 to 1".into(),
                });
            }
            let g = guesses.and_then(|g| g.get(pi)).unwrap_or(&ph.guess);
            if g.time_s.is_empty()
                || g.states.len() != g.time_s.len()
                || g.controls.len() != g.time_s.len()
                || g.states.iter().any(|s| s.len() != d.nx)
                || g.controls.iter().any(|c| c.len() != d.nu)
                || g.time_s.windows(2).any(|w| !(w[1] > w[0]))
                || g.states
                    .iter()
                    .flatten()
                    .chain(g.controls.iter().flatten())
                    .any(|v| !v.is_finite())
            {
                return Err(TranscriptionError::Guess {
                    phase: name.into(),
                    reason: format!(
                        "needs increasing times and, per time, {} finite states and {} controls",
                        d.nx, d.nu
                    ),
                });
            }
            // Magnitudes for scaling unbounded variables.
            let mut smag = vec![0.0f64; d.nx];
            let mut cmag = vec![0.0f64; d.nu];
            for s in &g.states {
                for (a, v) in smag.iter_mut().zip(s) {
                    *a = a.max(v.abs());
                }
            }
            for c in &g.controls {
                for (a, v) in cmag.iter_mut().zip(c) {
                    *a = a.max(v.abs());
                }
            }
            let sscale: Vec<f64> = (0..d.nx)
                .map(|i| {
                    ph.state_bounds[i].magnitude().unwrap_or(if smag[i] > 0.0 {
                        smag[i]
                    } else {
                        1.0
                    })
                })
                .collect();
            let cscale: Vec<f64> = (0..d.nu)
                .map(|i| {
                    ph.control_bounds[i]
                        .magnitude()
                        .unwrap_or(if cmag[i] > 0.0 { cmag[i] } else { 1.0 })
                })
                .collect();
            // Control columns: the point's own block holds the controls no parameter supplies.
            let mut nown = 0;
            let controls: Vec<ControlCol> = (0..d.nu)
                .map(|i| match ph.control_parameter[i] {
                    Some(k) => ControlCol::Parameter(k),
                    None => {
                        nown += 1;
                        ControlCol::Point(nown - 1)
                    }
                })
                .collect();
            let uses_parameters = nown < d.nu;
            let (specs, rows) = discretize(method, &mesh.breaks);
            let t0g = g.time_s[0];
            let tfg = *g.time_s.last().unwrap_or(&t0g);
            let mut points = Vec::with_capacity(specs.len());
            let mut xb = vec![0.0; d.nx];
            let mut ub = vec![0.0; d.nu];
            let last = specs.len() - 1;
            for (j, sp) in specs.iter().enumerate() {
                let x = n;
                let tg = t0g + sp.tau * (tfg - t0g);
                interp_rows(&g.time_s, &g.states, tg, &mut xb);
                interp_rows(&g.time_s, &g.controls, tg, &mut ub);
                for i in 0..d.nx {
                    let mut b = ph.state_bounds[i];
                    if j == 0 {
                        b = b.intersect(&ph.initial_state[i]);
                    }
                    if j == last {
                        b = b.intersect(&ph.final_state[i]);
                    }
                    var_lo.push(b.lo);
                    var_hi.push(b.hi);
                    start.push(xb[i].clamp(b.lo, b.hi));
                    x_scale.push(sscale[i]);
                }
                n += d.nx;
                let u = if sp.collocated {
                    let u = n;
                    for i in 0..d.nu {
                        if ph.control_parameter[i].is_some() {
                            continue;
                        }
                        let b = ph.control_bounds[i];
                        var_lo.push(b.lo);
                        var_hi.push(b.hi);
                        start.push(ub[i].clamp(b.lo, b.hi));
                        x_scale.push(cscale[i]);
                    }
                    n += nown;
                    Some(u)
                } else {
                    None
                };
                points.push(Point {
                    spec: *sp,
                    x,
                    u,
                    path_row: None,
                });
            }
            let t0 = n;
            let tf = n + 1;
            n += 2;
            var_lo.extend([ph.t0.lo, ph.tf.lo]);
            var_hi.extend([ph.t0.hi, ph.tf.hi]);
            start.extend([t0g.clamp(ph.t0.lo, ph.t0.hi), tfg.clamp(ph.tf.lo, ph.tf.hi)]);
            let tscale = ph
                .tf
                .magnitude()
                .or(ph.t0.magnitude())
                .unwrap_or(tfg.abs().max(t0g.abs()).max(1.0));
            x_scale.extend([ph.t0.magnitude().unwrap_or(tscale), tscale]);
            let sparsity = match structure {
                Sparsity::Dense => PhaseSparsity::dense(d),
                Sparsity::Tape => {
                    phase_sparsity(&*ph.model, name, &points, &controls, &start, (t0, tf))?
                }
            };

            // Local variable list of a point: x, u (a parameter's column for the controls it
            // supplies), t0, tf.
            let local = |p: &Point| -> Vec<usize> {
                let mut v: Vec<usize> = (p.x..p.x + d.nx).collect();
                if let Some(u) = p.u {
                    v.extend(controls.iter().map(|c| c.at(u)));
                }
                v.push(t0);
                v.push(tf);
                v
            };
            // Defect rows, for every state except those with an identically zero rate that
            // the bounds fix to one value at every point (their rows would be 0 = 0).
            let constant = ph.model.constant_states();
            let dcomps: Vec<usize> = (0..d.nx)
                .filter(|&i| {
                    let fixed_value = |p: &Point| {
                        let (lo, hi) = (var_lo[p.x + i], var_hi[p.x + i]);
                        (lo == hi).then_some(lo)
                    };
                    let c0 = points.first().and_then(fixed_value);
                    let fixed = c0.is_some() && points.iter().all(|p| fixed_value(p) == c0);
                    !(constant.get(i).copied().unwrap_or(false) && fixed)
                })
                .collect();
            let defect_row0 = m;
            for r in &rows {
                for &comp in &dcomps {
                    let row = m;
                    m += 1;
                    con_lo.push(0.0);
                    con_hi.push(0.0);
                    g_scale.push(sscale[comp]);
                    for &(p, c) in &r.lin {
                        let idx = jb.idx(row, points[p].x + comp);
                        jac_const.push((idx, c));
                    }
                    for &(p, c) in &r.dynamics {
                        let vars = local(&points[p]);
                        let nv = vars.len();
                        let idx = vars
                            .iter()
                            .enumerate()
                            .map(|(k, &v)| {
                                if sparsity.defect_keeps(comp, k, nv) {
                                    jb.idx(row, v)
                                } else {
                                    NONE
                                }
                            })
                            .collect();
                        dyn_plans.push(DynPlan {
                            point: p,
                            comp,
                            coef: c,
                            row,
                            idx,
                        });
                    }
                }
            }
            // Path rows.
            for (j, p) in points.iter_mut().enumerate() {
                if !p.spec.collocated || d.np == 0 {
                    continue;
                }
                p.path_row = Some(m);
                let vars = local(p);
                for k in 0..d.np {
                    let row = m;
                    m += 1;
                    con_lo.push(ph.path_bounds[k].lo);
                    con_hi.push(ph.path_bounds[k].hi);
                    g_scale.push(ph.path_bounds[k].magnitude().unwrap_or(1.0));
                    let nv = vars.len();
                    let idx = vars
                        .iter()
                        .enumerate()
                        .map(|(c, &v)| {
                            if sparsity.path_keeps(d.nx + k, c, nv, d.nz() - 1) {
                                jb.idx(row, v)
                            } else {
                                NONE
                            }
                        })
                        .collect();
                    path_plans.push(PathPlan {
                        point: j,
                        k,
                        row,
                        idx,
                    });
                }
            }
            // Control-rate rows: u_{j+1} − u_j ∓ rate·Δτ·(t_f − t₀) ≶ 0.
            let coll: Vec<usize> = (0..points.len())
                .filter(|&j| points[j].u.is_some())
                .collect();
            for (i, rate) in ph.control_rate.iter().enumerate() {
                let Some(rate) = rate else { continue };
                // A parameter is constant: its rate is zero, within any limit.
                let ControlCol::Point(o) = controls[i] else {
                    continue;
                };
                for w in coll.windows(2) {
                    let (a, b) = (&points[w[0]], &points[w[1]]);
                    let (Some(ua), Some(ub)) = (a.u, b.u) else {
                        continue;
                    };
                    let dt = b.spec.tau - a.spec.tau;
                    for sign in [-1.0, 1.0] {
                        let row = m;
                        m += 1;
                        // sign = −1: u_b − u_a − r Δτ T ≤ 0 ; sign = +1: u_b − u_a + r Δτ T ≥ 0
                        if sign < 0.0 {
                            con_lo.push(f64::NEG_INFINITY);
                            con_hi.push(0.0);
                        } else {
                            con_lo.push(0.0);
                            con_hi.push(f64::INFINITY);
                        }
                        g_scale.push(cscale[i]);
                        let terms = vec![
                            (ub + o, 1.0),
                            (ua + o, -1.0),
                            (tf, sign * rate * dt),
                            (t0, -sign * rate * dt),
                        ];
                        for &(v, c) in &terms {
                            jac_const.push((jb.idx(row, v), c));
                        }
                        linear_rows.push((row, terms));
                    }
                }
            }
            // Boundary rows.
            for (bi, bc) in ph.boundary.iter().enumerate() {
                let row = m;
                m += 1;
                con_lo.push(bc.bound.lo);
                con_hi.push(bc.bound.hi);
                g_scale.push(bc.bound.magnitude().unwrap_or(1.0));
                let p = match bc.end {
                    End::Initial => &points[0],
                    End::Final => &points[last],
                };
                let mut vars: Vec<usize> = (p.x..p.x + d.nx).collect();
                vars.push(if bc.end == End::Initial { t0 } else { tf });
                let jac_idx = vars.iter().map(|&v| jb.idx(row, v)).collect();
                let mut hess_idx = Vec::with_capacity(vars.len() * vars.len());
                for &a in &vars {
                    for &b in &vars {
                        hess_idx.push(hb.lower(a, b));
                    }
                }
                boundary.push(BoundaryPlan {
                    phase: pi,
                    which: bi,
                    end: bc.end,
                    row,
                    vars,
                    jac_idx,
                    hess_idx,
                });
            }
            // Duration row t_f − t₀ ∈ duration (keeps T > 0 explicit), unless the bounds fix
            // both times (then it is checked here: a row without free variables).
            let (lo, hi) = (ph.duration.lo.max(0.0), ph.duration.hi);
            if let Some(v) = fixed_row(&var_lo, &var_hi, &[(tf, 1.0), (t0, -1.0)]) {
                if !(v >= lo && v <= hi) {
                    return Err(TranscriptionError::FixedRow {
                        what: format!("phase `{name}`: duration t_f − t0"),
                        value: v,
                        lo,
                        hi,
                    });
                }
            } else {
                let row = m;
                m += 1;
                con_lo.push(lo);
                con_hi.push(hi);
                g_scale.push(tscale);
                let terms = vec![(tf, 1.0), (t0, -1.0)];
                for &(v, c) in &terms {
                    jac_const.push((jb.idx(row, v), c));
                }
                linear_rows.push((row, terms));
            }
            // Hessian blocks of the collocated points.
            let mut hess_idx = Vec::with_capacity(points.len());
            for p in &points {
                if p.u.is_none() {
                    hess_idx.push(Vec::new());
                    continue;
                }
                let vars = local(p);
                let nl = vars.len();
                let mut v = vec![NONE; nl * nl];
                for a in 0..nl {
                    for b in 0..=a {
                        if sparsity.hess_keeps(a, b, d.nz()) {
                            v[a * nl + b] = hb.lower(vars[a], vars[b]);
                        }
                    }
                }
                hess_idx.push(v);
            }
            phases.push(PhaseLayout {
                dims: d,
                points,
                t0,
                tf,
                rows,
                defect_row0,
                dcomps,
                hess_idx,
                method,
                mesh: mesh.clone(),
                controls,
                uses_parameters,
            });
        }
        // Linkages.
        for (li, l) in problem.linkages.iter().enumerate() {
            let get =
                |(p, e): (usize, End)| -> Result<(&PhaseLayout, usize, usize), TranscriptionError> {
                    let ph = phases.get(p).ok_or_else(|| {
                        TranscriptionError::Index(format!("linkage {li}: no phase {p}"))
                    })?;
                    let pt = match e {
                        End::Initial => &ph.points[0],
                        End::Final => &ph.points[ph.points.len() - 1],
                    };
                    Ok((ph, pt.x, if e == End::Initial { ph.t0 } else { ph.tf }))
                };
            let (fa, xa, ta) = get(l.from)?;
            let (fb, xb, tb) = get(l.to)?;
            // A linkage row between two fixed variables (e.g. the staging times of phases
            // with fixed t0 and tf) has no free variable: a zero row of the constraint
            // Jacobian, which makes it rank-deficient (IPOPT then regularizes every step and
            // needs twice the iterations on Delta III). Such rows are checked and left out.
            let skip_fixed = |terms: &[(usize, f64)], target: f64, what: String| match fixed_row(
                &var_lo, &var_hi, terms,
            ) {
                None => Ok(false),
                Some(v)
                    if (v - target).abs()
                        <= FIXED_ROW_RTOL
                            * terms
                                .iter()
                                .map(|&(i, _)| var_lo[i].abs())
                                .fold(1.0, f64::max) =>
                {
                    Ok(true)
                }
                Some(v) => Err(TranscriptionError::FixedRow {
                    what,
                    value: v,
                    lo: target,
                    hi: target,
                }),
            };
            for &(ia, ib, jump) in &l.states {
                if ia >= fa.dims.nx || ib >= fb.dims.nx {
                    return Err(TranscriptionError::Index(format!(
                        "linkage {li}: state index out of range ({ia} → {ib})"
                    )));
                }
                if skip_fixed(
                    &[(xb + ib, 1.0), (xa + ia, -1.0)],
                    jump,
                    format!("linkage {li}: state {ia} → {ib}"),
                )? {
                    continue;
                }
                let row = m;
                m += 1;
                con_lo.push(jump);
                con_hi.push(jump);
                g_scale.push(x_scale[xb + ib]);
                let terms = vec![(xb + ib, 1.0), (xa + ia, -1.0)];
                for &(v, c) in &terms {
                    jac_const.push((jb.idx(row, v), c));
                }
                linear_rows.push((row, terms));
            }
            if l.time && !skip_fixed(&[(tb, 1.0), (ta, -1.0)], 0.0, format!("linkage {li}: time"))?
            {
                let row = m;
                m += 1;
                con_lo.push(0.0);
                con_hi.push(0.0);
                g_scale.push(x_scale[tb]);
                let terms = vec![(tb, 1.0), (ta, -1.0)];
                for &(v, c) in &terms {
                    jac_const.push((jb.idx(row, v), c));
                }
                linear_rows.push((row, terms));
            }
        }
        // Boundary values given by parameters: x_state(t_end) − p = 0.
        for (si, sp) in problem.state_parameters.iter().enumerate() {
            let ph = phases.get(sp.phase).ok_or_else(|| {
                TranscriptionError::Index(format!("state parameter {si}: no phase {}", sp.phase))
            })?;
            if sp.state >= ph.dims.nx || sp.parameter >= problem.parameters.len() {
                return Err(TranscriptionError::Index(format!(
                    "state parameter {si}: state {} or parameter {} out of range",
                    sp.state, sp.parameter
                )));
            }
            let pt = match sp.end {
                End::Initial => &ph.points[0],
                End::Final => &ph.points[ph.points.len() - 1],
            };
            let xc = pt.x + sp.state;
            // The state's bounds at that point move onto the parameter (x = p, so p ∈ B_p ∩ B_x
            // ⟺ p ∈ B_p, x ∈ B_x): with both kept, a value at a bound (a load equal to the tank's
            // capacity) would be a bound and an equality on one variable — degenerate
            // multipliers, which IPOPT converges on slowly and only to "acceptable".
            let k = sp.parameter;
            let joint =
                Bound::new(var_lo[k], var_hi[k]).intersect(&Bound::new(var_lo[xc], var_hi[xc]));
            let meet = joint.lo <= joint.hi;
            if !meet {
                return Err(TranscriptionError::Parameter {
                    name: problem.parameters[k].name.clone(),
                    reason: format!(
                        "bounds [{}, {}] do not meet those of state {} at the {:?} end of phase `{}`: [{}, {}]",
                        var_lo[k],
                        var_hi[k],
                        sp.state,
                        sp.end,
                        problem.phases[sp.phase].name,
                        var_lo[xc],
                        var_hi[xc]
                    ),
                });
            }
            let inside =
                problem.parameters[k].guess >= joint.lo && problem.parameters[k].guess <= joint.hi;
            if parameters.is_none() && !inside {
                return Err(TranscriptionError::Parameter {
                    name: problem.parameters[k].name.clone(),
                    reason: format!(
                        "guess {} is outside the bounds [{}, {}] of state {} at the {:?} end of phase `{}`",
                        problem.parameters[k].guess,
                        joint.lo,
                        joint.hi,
                        sp.state,
                        sp.end,
                        problem.phases[sp.phase].name
                    ),
                });
            }
            (var_lo[k], var_hi[k]) = (joint.lo, joint.hi);
            (var_lo[xc], var_hi[xc]) = (f64::NEG_INFINITY, f64::INFINITY);
            start[k] = start[k].clamp(joint.lo, joint.hi);
            start[xc] = start[k];
            let row = m;
            m += 1;
            con_lo.push(0.0);
            con_hi.push(0.0);
            g_scale.push(x_scale[xc]);
            let terms = vec![(xc, 1.0), (sp.parameter, -1.0)];
            for &(v, c) in &terms {
                jac_const.push((jb.idx(row, v), c));
            }
            linear_rows.push((row, terms));
        }
        // Mayer terms.
        let mut mayer = Vec::new();
        for (mi, t) in problem.mayer.iter().enumerate() {
            let ph = phases.get(t.phase).ok_or_else(|| {
                TranscriptionError::Index(format!("objective term {mi}: no phase {}", t.phase))
            })?;
            let p = match t.end {
                End::Initial => &ph.points[0],
                End::Final => &ph.points[ph.points.len() - 1],
            };
            let mut vars: Vec<usize> = (p.x..p.x + ph.dims.nx).collect();
            vars.push(if t.end == End::Initial { ph.t0 } else { ph.tf });
            let mut hess_idx = Vec::new();
            for &a in &vars {
                for &b in &vars {
                    hess_idx.push(hb.lower(a, b));
                }
            }
            mayer.push(BoundaryPlan {
                phase: t.phase,
                which: mi,
                end: t.end,
                row: usize::MAX,
                vars,
                jac_idx: Vec::new(),
                hess_idx,
            });
        }
        let out = phases
            .iter()
            .map(|p| vec![0.0; p.points.len() * p.dims.nout()])
            .collect();
        let jac = phases
            .iter()
            .map(|p| vec![0.0; p.points.len() * p.dims.nout() * p.dims.nz()])
            .collect();
        let hbuf = phases
            .iter()
            .map(|p| vec![0.0; p.points.len() * hess_stride(p.dims)])
            .collect();
        let tapes = phases
            .iter()
            .map(|p| vec![crate::tape::PointTape::default(); p.points.len()])
            .collect();
        let jac_scale = jb
            .entries
            .iter()
            .map(|&(r, c)| x_scale[c] / g_scale[r])
            .collect();
        let hess_scale = hb
            .entries
            .iter()
            .map(|&(a, b)| x_scale[a] * x_scale[b])
            .collect();
        let jac_blocks = jac_blocks(m, &jb.entries, &jac_const, &dyn_plans, &path_plans);
        let mut wf_plans: Vec<WfPlans> = phases
            .iter()
            .map(|p| (vec![0usize; p.points.len() + 1], Vec::new()))
            .collect();
        for dp in &dyn_plans {
            wf_plans[phase_of_row(&phases, dp.row)].0[dp.point + 1] += 1;
        }
        for (ptr, ent) in &mut wf_plans {
            for j in 1..ptr.len() {
                ptr[j] += ptr[j - 1];
            }
            ent.resize(ptr[ptr.len() - 1], (0, 0.0, 0));
        }
        let mut fill: Vec<Vec<usize>> = wf_plans.iter().map(|(p, _)| p.clone()).collect();
        for dp in &dyn_plans {
            let pi = phase_of_row(&phases, dp.row);
            let f = &mut fill[pi][dp.point];
            wf_plans[pi].1[*f] = (dp.comp, dp.coef, dp.row);
            *f += 1;
        }
        let mut t = Self {
            problem,
            phases,
            n,
            m,
            var_lo,
            var_hi,
            con_lo,
            con_hi,
            x_scale,
            g_scale,
            f_scale: 1.0,
            start,
            jac_entries: jb.entries,
            jac_scale,
            jac_blocks,
            jac_const,
            dyn_plans,
            path_plans,
            boundary,
            mayer,
            hess_entries: hb.entries,
            hess_scale,
            wf_plans,
            linear_rows,
            xbuf: vec![0.0; n],
            out,
            jac,
            active: vec![InputMask::empty(); problem.phases.len()],
            hbuf,
            tapes,
            tapes_x: Vec::new(),
            on_iteration: None,
            parallel: false,
            evaluations: [0; 3],
            structure,
            structure_error: None,
        };
        // Check the model at the guess, and set the objective scale.
        let x0 = t.start.clone();
        t.eval_points(&x0, false)?;
        // Active inputs of the Hessian pass: united over all points of the guess (and widened
        // by every later Jacobian evaluation in `eval_points`).
        // If a Jacobian is not available at the guess, fall back to the full pass.
        if t.eval_points(&x0, true).is_err() {
            for (a, ph) in t.active.iter_mut().zip(&t.phases) {
                *a = InputMask::all(ph.dims.nz());
            }
        }
        t.evaluations[1] = 0;
        let f0 = t
            .objective_unscaled(&x0)
            .map_err(|e| TranscriptionError::Model {
                phase: "objective".into(),
                t: f64::NAN,
                source: ModelError::Model(e.0),
            })?;
        t.f_scale =
            problem
                .objective_scale
                .unwrap_or(if f0.abs() > 1e-12 { f0.abs() } else { 1.0 });
        Ok(t)
    }

    /// The static parameters' values from unscaled variables `x`.
    pub fn parameter_values(&self, x: &[f64]) -> Vec<f64> {
        x[..self.problem.parameters.len()].to_vec()
    }

    /// Unscaled bound multipliers (objective units per variable unit) from the solver's
    /// (scaled) ones.
    pub fn unscaled_bound_multipliers(&self, z: &[f64]) -> Vec<f64> {
        z.iter()
            .zip(&self.x_scale)
            .map(|(z, s)| z * self.f_scale / s)
            .collect()
    }

    /// The objective scale: the NLP minimizes objective / scale.
    pub fn objective_scale(&self) -> f64 {
        self.f_scale
    }

    /// Number of NLP variables and constraints.
    pub fn size(&self) -> (usize, usize) {
        (self.n, self.m)
    }

    /// Non-zeros of the Jacobian and of the lower-triangular Hessian.
    pub fn nonzeros(&self) -> (usize, usize) {
        (self.jac_entries.len(), self.hess_entries.len())
    }

    /// The unscaled starting point.
    pub fn start_unscaled(&self) -> &[f64] {
        &self.start
    }

    /// Replace the starting point (unscaled; e.g. a previous solution).
    pub fn set_start_unscaled(&mut self, x: &[f64]) {
        for (i, v) in x.iter().enumerate().take(self.n) {
            self.start[i] = v.clamp(self.var_lo[i], self.var_hi[i]);
        }
    }

    /// Evaluates the model at every collocated point (values, or values and Jacobians).
    ///
    /// The points are independent: with [`Transcription::parallel`] they are evaluated on
    /// rayon's pool (sized by `RAYON_NUM_THREADS` or the number of cores), otherwise on the
    /// calling thread; the first failing point in point order is reported, whatever the
    /// scheduling.
    fn eval_points(&mut self, x: &[f64], with_jac: bool) -> Result<(), TranscriptionError> {
        use rayon::prelude::*;
        if with_jac {
            // Invalid until every phase is done.
            self.tapes_x.clear();
        }
        for pi in 0..self.phases.len() {
            let ph = &self.phases[pi];
            let d = ph.dims;
            let (nz, no) = (d.nz(), d.nout());
            let model = &*self.problem.phases[pi].model;
            let npts = ph.points.len();
            let one =
                |j: usize,
                 out: &mut [f64],
                 jac: Option<(&mut [f64], &mut crate::tape::PointTape)>| {
                    if ph.points[j].u.is_none() {
                        return Ok(());
                    }
                    let mut z = [0.0; crate::model::MAX_POINT_INPUTS];
                    let t = point_inputs(ph, j, x, &mut z);
                    match jac {
                        // The tape, not the forward duals: 8.9 against 19.0 µs per Delta III point
                        // (the duals' wide values make the model's struct moves costly), 4.3
                        // against 4.0 µs per shuttle point (`cargo bench --bench point`). The
                        // recording is kept for the Hessian at the same point.
                        Some((jac, keep)) => model.jacobian_tape_keep(&z[..nz], out, jac, keep),
                        None => model.values(&z[..nz], out),
                    }
                    .map_err(|e| (t, e))
                };
            let out = &mut self.out[pi][..npts * no];
            // The failing point of lowest index (no allocation: a parallel min-reduction).
            // With the Jacobians, the union of the points' active inputs (an input believed
            // inert with a non-zero column is seeded from now on), found in the same pass.
            let mut seen = InputMask::empty();
            let first_error = if with_jac {
                let jac = &mut self.jac[pi][..npts * no * nz];
                let tapes = &mut self.tapes[pi][..npts];
                let points = &ph.points;
                let (err, mask) = out
                    .par_chunks_mut(no)
                    .zip(jac.par_chunks_mut(no * nz))
                    .zip(tapes.par_iter_mut())
                    .enumerate()
                    .with_min_len(par_min_points(npts, self.parallel))
                    .map(|(j, ((o, jc), tp))| match one(j, o, Some((&mut *jc, tp))) {
                        Err(e) => (Some((j, e)), InputMask::empty()),
                        Ok(()) => {
                            let mut m = InputMask::empty();
                            if points[j].u.is_some() {
                                m.widen_from_jacobian(d, jc);
                            }
                            (None, m)
                        }
                    })
                    .reduce(
                        || (None, InputMask::empty()),
                        |(ea, ma), (eb, mb)| {
                            let e = match (ea, eb) {
                                (Some(a), Some(b)) => Some(if a.0 <= b.0 { a } else { b }),
                                (a, b) => a.or(b),
                            };
                            (e, InputMask(ma.0 | mb.0))
                        },
                    );
                seen = mask;
                err
            } else {
                out.par_chunks_mut(no)
                    .enumerate()
                    .with_min_len(par_min_points(npts, self.parallel))
                    .filter_map(|(j, o)| one(j, o, None).err().map(|e| (j, e)))
                    .min_by_key(|(j, _)| *j)
            };
            if let Some((_, (t, source))) = first_error {
                return Err(TranscriptionError::Model {
                    phase: self.problem.phases[pi].name.clone(),
                    t,
                    source,
                });
            }
            if with_jac {
                self.active[pi] = InputMask(self.active[pi].0 | seen.0);
            }
            self.evaluations[usize::from(with_jac)] += npts;
        }
        if with_jac {
            self.tapes_x.extend_from_slice(x);
        }
        Ok(())
    }
}

/// The parts of a [`Transcription`] the Jacobian fill reads.
struct JacFill<'a> {
    phases: &'a [PhaseLayout],
    jac_const: &'a [(usize, f64)],
    dyn_plans: &'a [DynPlan],
    path_plans: &'a [PathPlan],
    jac: &'a [Vec<f64>],
    out: &'a [Vec<f64>],
}

impl JacFill<'_> {
    /// Fills the Jacobian values `vals` of block `b` (unscaled): zero, the constant entries,
    /// then the dynamics and path plans' entries from the point Jacobians. Returns the first
    /// plan with a non-zero value left out of the structure: `(0, dynamics plan, local
    /// input)` or `(1, path plan, local input)`.
    fn block(&self, x: &[f64], b: &JacBlock, vals: &mut [f64]) -> Option<(u8, usize, usize)> {
        let off = b.vals.start;
        // `put` on the block's values (indices are global).
        let put = |vals: &mut [f64], i: usize, v: f64| -> bool {
            if i == NONE {
                v == 0.0
            } else {
                vals[i - off] += v;
                true
            }
        };
        vals.fill(0.0);
        for &(idx, c) in &self.jac_const[b.consts.clone()] {
            vals[idx - off] += c;
        }
        for k in b.dyns.clone() {
            let dp = &self.dyn_plans[k];
            let pi = phase_of_row(self.phases, dp.row);
            let ph = &self.phases[pi];
            let d = ph.dims;
            let (no, nz) = (d.nout(), d.nz());
            let big_t = x[ph.tf] - x[ph.t0];
            let base = (dp.point * no + dp.comp) * nz;
            let jr = &self.jac[pi][base..base + nz];
            let f = self.out[pi][dp.point * no + dp.comp];
            let has_u = ph.points[dp.point].u.is_some();
            let na = d.nx + if has_u { d.nu } else { 0 };
            let mut bad = None;
            for a in 0..na {
                if !put(vals, dp.idx[a], dp.coef * big_t * jr[a]) {
                    bad.get_or_insert(a);
                }
            }
            let tau = ph.points[dp.point].spec.tau;
            let ft = jr[d.nx + d.nu];
            if !put(vals, dp.idx[na], dp.coef * (-f + big_t * ft * (1.0 - tau))) {
                bad.get_or_insert(na);
            }
            if !put(vals, dp.idx[na + 1], dp.coef * (f + big_t * ft * tau)) {
                bad.get_or_insert(na + 1);
            }
            if let Some(a) = bad {
                return Some((0, k, a));
            }
        }
        for k in b.paths.clone() {
            let pp = &self.path_plans[k];
            let pi = phase_of_row(self.phases, pp.row);
            let ph = &self.phases[pi];
            let d = ph.dims;
            let (no, nz) = (d.nout(), d.nz());
            let base = (pp.point * no + d.nx + pp.k) * nz;
            let jr = &self.jac[pi][base..base + nz];
            let na = d.nx + d.nu;
            let mut bad = None;
            for a in 0..na {
                if !put(vals, pp.idx[a], jr[a]) {
                    bad.get_or_insert(a);
                }
            }
            let tau = ph.points[pp.point].spec.tau;
            if !put(vals, pp.idx[na], jr[na] * (1.0 - tau)) {
                bad.get_or_insert(na);
            }
            if !put(vals, pp.idx[na + 1], jr[na] * tau) {
                bad.get_or_insert(na + 1);
            }
            if let Some(a) = bad {
                return Some((1, k, a));
            }
        }
        None
    }
}

/// Phase of constraint row `row`: phases' rows are contiguous and increasing; the last
/// phase starting at or before `row`.
fn phase_of_row(phases: &[PhaseLayout], row: usize) -> usize {
    phases
        .iter()
        .rposition(|p| p.defect_row0 <= row)
        .unwrap_or(0)
}

/// Length of one point's slot in the Hessian work buffer: `nz × nz` Hessian, `nz` gradient of
/// φ_T, one flag.
fn hess_stride(d: Dims) -> usize {
    d.nz() * d.nz() + d.nz() + 1
}

/// Fewest points per parallel task. Serial (`parallel = false`): all of them, so rayon does
/// not split and runs the whole iteration on the calling thread (no hand-over to the pool).
/// Parallel: about two tasks per thread (every further task is a steal between threads, and a
/// waking thread a context switch), at least 4 points.
fn par_min_points(points: usize, parallel: bool) -> usize {
    if !parallel {
        return points.max(1);
    }
    points
        .div_ceil(2 * rayon::current_num_threads().max(1))
        .max(4)
}

/// Inputs `z = [x, u, t]` of point `j` of a phase from the NLP variables `x`; returns `t`.
fn point_inputs(ph: &PhaseLayout, j: usize, x: &[f64], z: &mut [f64]) -> f64 {
    {
        let p = &ph.points[j];
        let d = ph.dims;
        z[..d.nx].copy_from_slice(&x[p.x..p.x + d.nx]);
        if let Some(u) = p.u {
            if ph.uses_parameters {
                for i in 0..d.nu {
                    z[d.nx + i] = x[ph.control_col(u, i)];
                }
            } else {
                z[d.nx..d.nx + d.nu].copy_from_slice(&x[u..u + d.nu]);
            }
        }
        let (t0, tf) = (x[ph.t0], x[ph.tf]);
        let t = t0 + p.spec.tau * (tf - t0);
        z[d.nx + d.nu] = t;
        t
    }
}

impl<'p> Transcription<'p> {
    /// What [`JacFill::block`] reads of the transcription (shared between threads; the
    /// transcription itself is not `Sync`: its iteration hook).
    fn jac_fill(&self) -> JacFill<'_> {
        JacFill {
            phases: &self.phases,
            jac_const: &self.jac_const,
            dyn_plans: &self.dyn_plans,
            path_plans: &self.path_plans,
            jac: &self.jac,
            out: &self.out,
        }
    }

    fn end_vector(&self, plan: &BoundaryPlan, x: &[f64], e: &mut [f64]) {
        for (k, &v) in plan.vars.iter().enumerate() {
            e[k] = x[v];
        }
    }

    fn objective_unscaled(&mut self, x: &[f64]) -> Result<f64, EvalError> {
        let mut f = 0.0;
        let mut e = [0.0; crate::model::MAX_POINT_INPUTS];
        for plan in &self.mayer {
            let term = &self.problem.mayer[plan.which];
            self.end_vector(plan, x, &mut e);
            f += term.weight
                * term
                    .function
                    .value(&e[..plan.vars.len()])
                    .map_err(|err| EvalError(err.to_string()))?;
        }
        for (pi, ph) in self.phases.iter().enumerate() {
            let w = self.problem.phases[pi].lagrange_weight;
            if ph.dims.nl == 0 || w == 0.0 {
                continue;
            }
            let no = ph.dims.nout();
            let big_t = x[ph.tf] - x[ph.t0];
            for (j, p) in ph.points.iter().enumerate() {
                if p.u.is_some() {
                    f += w * big_t * p.spec.quad * self.out[pi][j * no + ph.dims.nx + ph.dims.np];
                }
            }
        }
        // Parameters occupy columns 0..n_p.
        for t in &self.problem.parameter_objective {
            f += t.weight * x[t.parameter];
        }
        Ok(f)
    }

    fn unscale(&mut self, y: &[f64]) -> Vec<f64> {
        let mut x = std::mem::take(&mut self.xbuf);
        for ((xi, yi), s) in x.iter_mut().zip(y).zip(&self.x_scale) {
            *xi = yi * s;
        }
        x
    }

    /// Unscaled variables from scaled NLP variables.
    pub fn unscaled(&self, y: &[f64]) -> Vec<f64> {
        y.iter().zip(&self.x_scale).map(|(y, s)| y * s).collect()
    }

    /// Unscaled constraint multipliers from the solver's (scaled) ones.
    pub fn unscaled_multipliers(&self, lambda: &[f64]) -> Vec<f64> {
        lambda
            .iter()
            .zip(&self.g_scale)
            .map(|(l, s)| l * self.f_scale / s)
            .collect()
    }

    /// Unscaled constraint values and bounds (for violation reports).
    pub fn constraints_unscaled(&mut self, x: &[f64]) -> Result<Vec<f64>, EvalError> {
        self.eval_points(x, false)
            .map_err(|e| EvalError(e.to_string()))?;
        let mut g = vec![0.0; self.m];
        self.fill_constraints(x, &mut g)?;
        Ok(g)
    }

    /// Constraint bounds (unscaled).
    pub fn constraint_bounds(&self) -> (&[f64], &[f64]) {
        (&self.con_lo, &self.con_hi)
    }

    /// Describes constraint row `r` (phase, kind, point or name).
    pub fn describe_row(&self, r: usize) -> String {
        for (pi, ph) in self.phases.iter().enumerate() {
            let name = &self.problem.phases[pi].name;
            let nc = ph.dcomps.len();
            let nd = ph.rows.len() * nc;
            if r >= ph.defect_row0 && r < ph.defect_row0 + nd {
                let k = r - ph.defect_row0;
                let snames = self.problem.phases[pi].model.state_names();
                return format!(
                    "phase `{name}`: defect of {} (row {})",
                    snames[ph.dcomps[k % nc]],
                    k / nc
                );
            }
        }
        if let Some(p) = self.path_plans.iter().find(|p| p.row == r) {
            for (pi, ph) in self.phases.iter().enumerate() {
                if ph
                    .points
                    .iter()
                    .any(|q| q.path_row.is_some_and(|pr| r >= pr && r < pr + ph.dims.np))
                {
                    let names = self.problem.phases[pi].model.path_names();
                    return format!(
                        "phase `{}`: path constraint {} at τ = {:.4}",
                        self.problem.phases[pi].name, names[p.k], ph.points[p.point].spec.tau
                    );
                }
            }
        }
        if let Some(b) = self.boundary.iter().find(|b| b.row == r) {
            let ph = &self.problem.phases[b.phase];
            return format!(
                "phase `{}`: boundary condition {} at {:?}",
                ph.name,
                ph.boundary[b.which].function.name(),
                b.end
            );
        }
        format!("linear constraint row {r} (linkage, control rate, duration or state = parameter)")
    }

    fn fill_constraints(&self, x: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        // Defects.
        for (pi, ph) in self.phases.iter().enumerate() {
            let d = ph.dims;
            let no = d.nout();
            let big_t = x[ph.tf] - x[ph.t0];
            let mut row = ph.defect_row0;
            for r in &ph.rows {
                for &comp in &ph.dcomps {
                    let mut v = 0.0;
                    for &(p, c) in &r.lin {
                        v += c * x[ph.points[p].x + comp];
                    }
                    for &(p, c) in &r.dynamics {
                        v += c * big_t * self.out[pi][p * no + comp];
                    }
                    g[row] = v;
                    row += 1;
                }
            }
        }
        for p in &self.path_plans {
            let pi = self.phase_of_row(p.row);
            let ph = &self.phases[pi];
            g[p.row] = self.out[pi][p.point * ph.dims.nout() + ph.dims.nx + p.k];
        }
        let mut e = [0.0; crate::model::MAX_POINT_INPUTS];
        for b in &self.boundary {
            self.end_vector(b, x, &mut e);
            g[b.row] = self.problem.phases[b.phase].boundary[b.which]
                .function
                .value(&e[..b.vars.len()])
                .map_err(|err| EvalError(err.to_string()))?;
        }
        for (row, terms) in &self.linear_rows {
            g[*row] = terms.iter().map(|&(v, c)| c * x[v]).sum();
        }
        Ok(())
    }

    /// The structure choice this transcription was built with.
    pub fn structure(&self) -> Sparsity {
        self.structure
    }

    /// The first derivative entry outside the structure found non-zero by an evaluation
    /// ([`TranscriptionError::StructureChanged`]), if any; once set, every NLP callback fails
    /// and the solver stops at its next iteration.
    pub fn structure_error(&self) -> Option<&TranscriptionError> {
        self.structure_error.as_ref()
    }

    fn stopped(&self) -> Result<(), EvalError> {
        match &self.structure_error {
            Some(e) => Err(eval_err(e.clone())),
            None => Ok(()),
        }
    }

    /// Name of local variable `k` of a point of phase `pi` (x, u when `has_u`, t₀, t_f).
    fn local_name(&self, pi: usize, has_u: bool, k: usize) -> String {
        let ph = &self.problem.phases[pi];
        let d = self.phases[pi].dims;
        let nu = if has_u { d.nu } else { 0 };
        if k < d.nx {
            return format!("state {}", ph.model.state_names()[k]);
        }
        if k < d.nx + nu {
            let i = k - d.nx;
            let name = &ph.model.control_names()[i];
            return match self.phases[pi].controls[i] {
                ControlCol::Point(_) => format!("control {name}"),
                ControlCol::Parameter(c) => format!(
                    "control {name} (parameter `{}`)",
                    self.problem.parameters[c].name
                ),
            };
        }
        if k == d.nx + nu { "t0" } else { "tf" }.into()
    }

    fn structure_changed(
        &self,
        pi: usize,
        point: usize,
        x: &[f64],
        what: String,
        input: String,
    ) -> TranscriptionError {
        let ph = &self.phases[pi];
        let (t0, tf) = (x[ph.t0], x[ph.tf]);
        TranscriptionError::StructureChanged {
            phase: self.problem.phases[pi].name.clone(),
            t: t0 + ph.points[point].spec.tau * (tf - t0),
            what,
            input,
        }
    }

    fn phase_of_row(&self, row: usize) -> usize {
        phase_of_row(&self.phases, row)
    }

    /// The phases' points: (phase, τ, time, states, controls) for output and refinement.
    pub fn trajectory(&self, x: &[f64]) -> Vec<PhaseTrajectory> {
        self.phases
            .iter()
            .enumerate()
            .map(|(pi, ph)| {
                let d = ph.dims;
                let (t0, tf) = (x[ph.t0], x[ph.tf]);
                let mut tr = PhaseTrajectory {
                    name: self.problem.phases[pi].name.clone(),
                    time_s: vec![],
                    tau: vec![],
                    states: vec![],
                    controls: vec![],
                    collocated: vec![],
                    t0,
                    tf,
                    mesh: ph.mesh.clone(),
                    method: ph.method,
                };
                let mut last_u = vec![0.0; d.nu];
                for p in &ph.points {
                    tr.tau.push(p.spec.tau);
                    tr.time_s.push(t0 + p.spec.tau * (tf - t0));
                    tr.states.push(x[p.x..p.x + d.nx].to_vec());
                    if let Some(u) = p.u {
                        for (i, v) in last_u.iter_mut().enumerate() {
                            *v = x[ph.control_col(u, i)];
                        }
                    }
                    // Non-collocated end point (Radau): hold the last control.
                    tr.controls.push(last_u.clone());
                    tr.collocated.push(p.u.is_some());
                }
                tr
            })
            .collect()
    }
}

/// The discretized trajectory of one phase.
#[derive(Debug, Clone)]
pub struct PhaseTrajectory {
    /// Phase name.
    pub name: String,
    /// Times of the points (s).
    pub time_s: Vec<f64>,
    /// Normalized times.
    pub tau: Vec<f64>,
    /// States per point.
    pub states: Vec<Vec<f64>>,
    /// Controls per point (held from the last collocated point where there is none).
    pub controls: Vec<Vec<f64>>,
    /// Whether the point is collocated.
    pub collocated: Vec<bool>,
    /// t₀ (s).
    pub t0: f64,
    /// t_f (s).
    pub tf: f64,
    /// The mesh.
    pub mesh: Mesh,
    /// The method.
    pub method: Method,
}

fn eval_err(e: TranscriptionError) -> EvalError {
    EvalError(e.to_string())
}

impl Nlp for Transcription<'_> {
    fn n_vars(&self) -> usize {
        self.n
    }
    fn n_cons(&self) -> usize {
        self.m
    }
    fn var_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for i in 0..self.n {
            lower[i] = self.var_lo[i] / self.x_scale[i];
            upper[i] = self.var_hi[i] / self.x_scale[i];
        }
    }
    fn con_bounds(&self, lower: &mut [f64], upper: &mut [f64]) {
        for i in 0..self.m {
            lower[i] = self.con_lo[i] / self.g_scale[i];
            upper[i] = self.con_hi[i] / self.g_scale[i];
        }
    }
    fn initial_point(&self, x: &mut [f64]) {
        for i in 0..self.n {
            x[i] = self.start[i] / self.x_scale[i];
        }
    }
    fn objective(&mut self, y: &[f64]) -> Result<f64, EvalError> {
        self.stopped()?;
        let x = self.unscale(y);
        let r = (|| {
            if self.phases.iter().any(|p| p.dims.nl > 0) {
                self.eval_points(&x, false).map_err(eval_err)?;
            }
            self.objective_unscaled(&x)
        })();
        self.xbuf = x;
        Ok(r? / self.f_scale)
    }
    fn gradient(&mut self, y: &[f64], grad: &mut [f64]) -> Result<(), EvalError> {
        self.stopped()?;
        let x = self.unscale(y);
        let r = (|| {
            grad.fill(0.0);
            let mut e = [0.0; crate::model::MAX_POINT_INPUTS];
            let mut ge = [0.0; crate::model::MAX_POINT_INPUTS];
            for plan in &self.mayer {
                let term = &self.problem.mayer[plan.which];
                self.end_vector(plan, &x, &mut e);
                let k = plan.vars.len();
                term.function
                    .gradient(&e[..k], &mut ge[..k])
                    .map_err(|err| EvalError(err.to_string()))?;
                for (a, &v) in plan.vars.iter().enumerate() {
                    grad[v] += term.weight * ge[a];
                }
            }
            for t in &self.problem.parameter_objective {
                grad[t.parameter] += t.weight;
            }
            if self.phases.iter().any(|p| p.dims.nl > 0) {
                self.eval_points(&x, true).map_err(eval_err)?;
                for (pi, ph) in self.phases.iter().enumerate() {
                    let w = self.problem.phases[pi].lagrange_weight;
                    if ph.dims.nl == 0 || w == 0.0 {
                        continue;
                    }
                    let d = ph.dims;
                    let (no, nz) = (d.nout(), d.nz());
                    let big_t = x[ph.tf] - x[ph.t0];
                    let lr = d.nx + d.np;
                    for (j, p) in ph.points.iter().enumerate() {
                        let Some(u) = p.u else { continue };
                        let q = w * p.spec.quad;
                        let l = self.out[pi][j * no + lr];
                        let jr = &self.jac[pi][(j * no + lr) * nz..(j * no + lr + 1) * nz];
                        for i in 0..d.nx {
                            grad[p.x + i] += q * big_t * jr[i];
                        }
                        for i in 0..d.nu {
                            grad[ph.control_col(u, i)] += q * big_t * jr[d.nx + i];
                        }
                        let lt = jr[d.nx + d.nu];
                        let tau = p.spec.tau;
                        grad[ph.t0] += q * (-l + big_t * lt * (1.0 - tau));
                        grad[ph.tf] += q * (l + big_t * lt * tau);
                    }
                }
            }
            Ok(())
        })();
        self.xbuf = x;
        r?;
        for (g, s) in grad.iter_mut().zip(&self.x_scale) {
            *g *= s / self.f_scale;
        }
        Ok(())
    }
    fn constraints(&mut self, y: &[f64], g: &mut [f64]) -> Result<(), EvalError> {
        self.stopped()?;
        let x = self.unscale(y);
        let r = self
            .eval_points(&x, false)
            .map_err(eval_err)
            .and_then(|()| self.fill_constraints(&x, g));
        self.xbuf = x;
        r?;
        for (gi, s) in g.iter_mut().zip(&self.g_scale) {
            *gi /= s;
        }
        Ok(())
    }
    fn jacobian_structure(&self) -> Vec<(usize, usize)> {
        self.jac_entries.clone()
    }
    fn jacobian_values(&mut self, y: &[f64], values: &mut [f64]) -> Result<(), EvalError> {
        use rayon::prelude::*;
        self.stopped()?;
        let x = self.unscale(y);
        let mut changed: Option<TranscriptionError> = None;
        let r = (|| {
            self.eval_points(&x, true).map_err(eval_err)?;
            // The rows' blocks in parallel (each block its own run of `values`).
            let mut parts: Vec<(&JacBlock, &mut [f64])> = Vec::with_capacity(self.jac_blocks.len());
            let mut rest = &mut *values;
            let mut at = 0;
            for b in &self.jac_blocks {
                let (part, tail) = std::mem::take(&mut rest).split_at_mut(b.vals.end - at);
                parts.push((b, part));
                rest = tail;
                at = b.vals.end;
            }
            let fill = self.jac_fill();
            let xr = &x[..];
            let min_len = if self.parallel { 1 } else { parts.len().max(1) };
            // The first plan (dynamics before path plans, in list order) with a value left
            // out of the structure, as the serial fill would find it.
            let bad = parts
                .par_iter_mut()
                .with_min_len(min_len)
                .filter_map(|(b, part)| fill.block(xr, b, part))
                .min();
            if let Some((kind, k, a)) = bad {
                let (pi, point, row) = if kind == 0 {
                    let dp = &self.dyn_plans[k];
                    (self.phase_of_row(dp.row), dp.point, dp.row)
                } else {
                    let pp = &self.path_plans[k];
                    (self.phase_of_row(pp.row), pp.point, pp.row)
                };
                let has_u = kind == 1 || self.phases[pi].points[point].u.is_some();
                let e = self.structure_changed(
                    pi,
                    point,
                    &x,
                    self.describe_row(row),
                    self.local_name(pi, has_u, a),
                );
                return Err(eval_err(changed.insert(e).clone()));
            }
            let mut e = [0.0; crate::model::MAX_POINT_INPUTS];
            let mut ge = [0.0; crate::model::MAX_POINT_INPUTS];
            for b in &self.boundary {
                self.end_vector(b, &x, &mut e);
                let k = b.vars.len();
                self.problem.phases[b.phase].boundary[b.which]
                    .function
                    .gradient(&e[..k], &mut ge[..k])
                    .map_err(|err| EvalError(err.to_string()))?;
                for a in 0..k {
                    values[b.jac_idx[a]] += ge[a];
                }
            }
            Ok(())
        })();
        self.xbuf = x;
        if let Some(e) = changed {
            self.structure_error.get_or_insert(e);
        }
        r?;
        for (v, s) in values.iter_mut().zip(&self.jac_scale) {
            *v *= s;
        }
        Ok(())
    }
    fn hessian_structure(&self) -> Vec<(usize, usize)> {
        self.hess_entries.clone()
    }
    fn hessian_values(
        &mut self,
        y: &[f64],
        obj_factor: f64,
        lambda: &[f64],
        values: &mut [f64],
    ) -> Result<(), EvalError> {
        self.stopped()?;
        let x = self.unscale(y);
        let mut changed: Option<TranscriptionError> = None;
        let sigma = obj_factor / self.f_scale;
        let lam: Vec<f64> = lambda
            .iter()
            .zip(&self.g_scale)
            .map(|(l, s)| l / s)
            .collect();
        let r = (|| {
            values.fill(0.0);
            let parallel = self.parallel;
            // The Jacobian's recordings are at this point (bitwise): sweeps only.
            let kept = !self.tapes_x.is_empty()
                && self.tapes_x.len() == x.len()
                && self
                    .tapes_x
                    .iter()
                    .zip(&x)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
            for (pi, ph) in self.phases.iter().enumerate() {
                use rayon::prelude::*;
                let tapes = &self.tapes[pi];
                let d = ph.dims;
                let nz = d.nz();
                let stride = hess_stride(d);
                let big_t = x[ph.tf] - x[ph.t0];
                let wl_phase = sigma * self.problem.phases[pi].lagrange_weight;
                let model = &*self.problem.phases[pi].model;
                let active = self.active[pi];
                let (wf_ptr, wf_ent) = &self.wf_plans[pi];
                // Per point (in parallel if asked): [Hessian nz×nz, ∇φ_T nz, flag] (flag 1 =
                // computed).
                let buf = &mut self.hbuf[pi][..ph.points.len() * stride];
                let first_error = buf
                    .par_chunks_mut(stride)
                    .enumerate()
                    .with_min_len(par_min_points(ph.points.len(), parallel))
                    .filter_map(|(j, slot)| {
                        let r: Result<(), EvalError> = (|| {
                            let p = &ph.points[j];
                            slot[stride - 1] = 0.0;
                            if p.u.is_none() {
                                return Ok(());
                            }
                            // The defect multipliers on this point's dynamics, per state
                            // (summed in the order of the dynamics plans).
                            let mut wf_buf = [0.0; crate::model::MAX_POINT_INPUTS];
                            for &(comp, coef, row) in &wf_ent[wf_ptr[j]..wf_ptr[j + 1]] {
                                wf_buf[comp] += coef * lam[row];
                            }
                            let wfj = &wf_buf[..d.nx];
                            let wp: &[f64] = match p.path_row {
                                Some(r0) => &lam[r0..r0 + d.np],
                                None => &[],
                            };
                            let wl = if d.nl > 0 {
                                wl_phase * p.spec.quad
                            } else {
                                0.0
                            };
                            if wfj.iter().all(|&v| v == 0.0)
                                && wp.iter().all(|&v| v == 0.0)
                                && wl == 0.0
                            {
                                return Ok(());
                            }
                            let mut z = [0.0; crate::model::MAX_POINT_INPUTS];
                            let t = point_inputs(ph, j, &x, &mut z);
                            let zeros = [0.0; 3 * crate::model::MAX_POINT_INPUTS];
                            let wp_full: &[f64] = if wp.is_empty() {
                                &zeros[..d.np.min(zeros.len())]
                            } else {
                                wp
                            };
                            let (h, rest) = slot.split_at_mut(nz * nz);
                            let mut phi_t = 0.0;
                            if kept {
                                model.hessian_from_tape(
                                    &tapes[j],
                                    active,
                                    &z[..nz],
                                    big_t,
                                    wfj,
                                    wl,
                                    wp_full,
                                    &mut phi_t,
                                    &mut rest[..nz],
                                    h,
                                )
                            } else {
                                model.hessian_active(
                                    active,
                                    &z[..nz],
                                    big_t,
                                    wfj,
                                    wl,
                                    wp_full,
                                    &mut phi_t,
                                    &mut rest[..nz],
                                    h,
                                )
                            }
                            .map_err(|source| {
                                EvalError(
                                    TranscriptionError::Model {
                                        phase: self.problem.phases[pi].name.clone(),
                                        t,
                                        source,
                                    }
                                    .to_string(),
                                )
                            })?;
                            rest[nz] = 1.0;
                            Ok(())
                        })();
                        r.err().map(|e| (j, e))
                    })
                    .min_by_key(|(j, _)| *j);
                if let Some((_, e)) = first_error {
                    return Err(e);
                }
                // Accumulate the blocks (in point order: the sums do not depend on threads).
                for (j, p) in ph.points.iter().enumerate() {
                    let slot = &self.hbuf[pi][j * stride..(j + 1) * stride];
                    if slot[stride - 1] != 1.0 {
                        continue;
                    }
                    let (h, gphi) = slot.split_at(nz * nz);
                    // Local variables: a ∈ [0, nz−1) = (x, u), then t₀ = nz−1, t_f = nz.
                    let na = nz - 1;
                    let nl = nz + 1;
                    let tau = p.spec.tau;
                    let it = nz - 1; // t within z
                    let idx = &ph.hess_idx[j];
                    // The first entry left out of the structure that is not zero.
                    let mut bad: Option<(usize, usize)> = None;
                    let mut add = |a: usize, b: usize, v: f64| {
                        if !put(values, idx[a * nl + b], v) {
                            bad.get_or_insert((a, b));
                        }
                    };
                    for a in 0..na {
                        for b in 0..=a {
                            add(a, b, h[a * nz + b]);
                        }
                        let hat = h[a * nz + it];
                        add(na, a, hat * (1.0 - tau) - gphi[a]);
                        add(na + 1, a, hat * tau + gphi[a]);
                    }
                    let htt = h[it * nz + it];
                    let gt = gphi[it];
                    add(na, na, htt * (1.0 - tau).powi(2) - 2.0 * (1.0 - tau) * gt);
                    add(na + 1, na + 1, htt * tau * tau + 2.0 * tau * gt);
                    add(na + 1, na, htt * tau * (1.0 - tau) + gt * (1.0 - 2.0 * tau));
                    if let Some((a, b)) = bad {
                        let e = self.structure_changed(
                            pi,
                            j,
                            &x,
                            format!(
                                "the Hessian of the Lagrangian, column {},",
                                self.local_name(pi, true, b)
                            ),
                            self.local_name(pi, true, a),
                        );
                        return Err(eval_err(changed.insert(e).clone()));
                    }
                }
                self.evaluations[2] += ph.points.len();
            }
            let mut e = [0.0; crate::model::MAX_POINT_INPUTS];
            let mut ge = [0.0; crate::model::MAX_POINT_INPUTS];
            let mut he = vec![0.0; crate::model::MAX_POINT_INPUTS * crate::model::MAX_POINT_INPUTS];
            let mut add_end = |plan: &BoundaryPlan,
                               f: &dyn crate::endpoint::EndpointDerivatives,
                               w: f64,
                               values: &mut [f64]|
             -> Result<(), EvalError> {
                if w == 0.0 {
                    return Ok(());
                }
                let k = plan.vars.len();
                for (a, &v) in plan.vars.iter().enumerate() {
                    e[a] = x[v];
                }
                f.hessian(&e[..k], &mut ge[..k], &mut he[..k * k])
                    .map_err(|err| EvalError(err.to_string()))?;
                for a in 0..k {
                    for b in 0..k {
                        // Each unordered pair appears twice (a,b),(b,a) mapping to the same lower
                        // entry: add only a ≥ b in global order.
                        let (va, vb) = (plan.vars[a], plan.vars[b]);
                        if va > vb || (va == vb && a == b) {
                            values[plan.hess_idx[a * k + b]] += w * he[a * k + b];
                        }
                    }
                }
                Ok(())
            };
            for b in &self.boundary {
                let f = &*self.problem.phases[b.phase].boundary[b.which].function;
                add_end(b, f, lam[b.row], values)?;
            }
            for mp in &self.mayer {
                let term = &self.problem.mayer[mp.which];
                add_end(mp, &*term.function, sigma * term.weight, values)?;
            }
            Ok(())
        })();
        self.xbuf = x;
        if let Some(e) = changed {
            self.structure_error.get_or_insert(e);
        }
        r?;
        for (v, s) in values.iter_mut().zip(&self.hess_scale) {
            *v *= s;
        }
        Ok(())
    }
    fn intermediate(&mut self, info: &IterationInfo) -> bool {
        // A derivative outside the structure ends the run (see the module doc, "Structure").
        if self.structure_error.is_some() {
            return false;
        }
        match &mut self.on_iteration {
            Some(f) => f(info),
            None => true,
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use crate::nlp::Nlp;

    /// The Jacobian filled in row blocks (in parallel inside a pool) equals, bit for bit, the
    /// fill of all rows as one block, on the benchmark problems (three-phase Delta III with
    /// linkage and boundary rows, both transcriptions); the problems do split into blocks.
    #[test]
    fn blocked_jacobian_fill_equals_one_block() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        for (file, method) in [
            ("betts-shuttle-crossrange.toml", Method::HermiteSimpson),
            ("delta-iii-ascent-eci.toml", Method::HermiteSimpson),
            ("delta-iii-ascent-eci.toml", Method::Radau { degree: 4 }),
        ] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../examples/trajopt")
                .join(file);
            let case = crate::ocp_file::load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
            let meshes: Vec<Mesh> = case
                .problem
                .phases
                .iter()
                .map(|_| Mesh::uniform(8))
                .collect();
            let mut tr = Transcription::new(&case.problem, method, &meshes).unwrap();
            assert!(tr.jac_blocks.len() > 1, "{file} {method:?}: one block");
            let mut y = vec![0.0; tr.n_vars()];
            tr.initial_point(&mut y);
            let nnz = tr.nonzeros().0;
            tr.parallel = true;
            let mut blocked = vec![f64::NAN; nnz];
            pool.install(|| tr.jacobian_values(&y, &mut blocked))
                .unwrap();
            assert_eq!(
                tr.jac_blocks.last().map(|b| b.vals.end),
                Some(nnz),
                "{file}"
            );
            tr.jac_blocks = vec![JacBlock {
                vals: 0..nnz,
                consts: 0..tr.jac_const.len(),
                dyns: 0..tr.dyn_plans.len(),
                paths: 0..tr.path_plans.len(),
            }];
            let mut one = vec![f64::NAN; nnz];
            tr.jacobian_values(&y, &mut one).unwrap();
            assert!(
                blocked
                    .iter()
                    .zip(&one)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "{file} {method:?}"
            );
        }
    }
}
