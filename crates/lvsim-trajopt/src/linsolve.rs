//! lvsim's own sparse symmetric indefinite solver (`lvsim_sparse`) as IPOPT's linear solver.
//!
//! IPOPT spends most of a collocation solve factorizing its KKT matrix; with Debian's IPOPT
//! 3.11 the only solver built in is MUMPS, whose per-factorization overhead dominates on the
//! small fronts of direct-collocation problems. IPOPT 3.11 can also load a linear solver at run
//! time: with `linear_solver = pardiso` its Pardiso interface `dlopen`s `libpardiso.so` and
//! calls `pardisoinit` / `pardiso` (the pre-4.0 Pardiso calling convention). lvsim uses that
//! documented extension point: the build compiles a tiny forwarding shared object
//! (`csrc/pardiso_shim.c`, SONAME `libpardiso.so`, no numerics), this module embeds it, writes it
//! once per process to a private temporary directory, loads it (after which the file is
//! removed; the loaded object stays mapped) and registers the two entry points below. IPOPT's
//! later `dlopen("libpardiso.so")` then finds the already loaded object by its SONAME, so no
//! search path, environment variable or system installation is involved.
//!
//! The contract IPOPT's Pardiso interface relies on (its `IpPardisoSolverInterface.cpp`):
//! the matrix arrives as the upper triangle in 1-based CSR (`ia`, `ja`, values `a` in that
//! order); phase 11 analyses the pattern, phase 22 factorizes and reports the inertia in
//! `iparm[21]` (positive) and `iparm[22]` (negative eigenvalues) — error −4 (zero pivot) makes
//! IPOPT treat the matrix as singular and perturb it; phase 33 solves `nrhs` right-hand sides in
//! place in `b` (IPOPT sets `iparm[5] = 1`); phase −1 releases. `iparm[13]` (perturbed pivots)
//! and `iparm[6]` (refinement steps) are always 0: the factorization is exact up to rounding,
//! pivots are never perturbed. IPOPT does its own iterative refinement on the full system.
//!
//! Selected by [`crate::ipopt::IpoptOptions::linear_solver`] `= "lvsim"`; the threshold of the
//! pivot test is [`crate::ipopt::IpoptOptions::lvsim_pivot_tol`]. Each IPOPT solve owns its
//! solver state (one per `PardisoSolverInterface`, kept in the first slot of its `PT` array), so
//! solves on different threads are independent.

use std::cell::Cell;
use std::sync::OnceLock;

use lvsim_sparse::{Analysis, Factor, Inertia};

/// Counters of the lvsim linear solver on the calling thread (all IPOPT solves run their
/// callbacks on the thread that called `IpoptSolve`), cumulative since the thread started or
/// since [`reset_stats`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinsolveStats {
    /// Symbolic analyses (IPOPT phase 11).
    pub analyses: usize,
    /// Numerical factorizations (phase 22).
    pub factorizations: usize,
    /// Factorizations that found the matrix singular (reported to IPOPT as error −4): a zero
    /// pivot, or fewer negative eigenvalues than the NLP has constraints.
    pub singular: usize,
    /// Solves (phase 33), counting each right-hand side.
    pub solves: usize,
    /// Delayed pivots summed over all factorizations.
    pub delayed_pivots: usize,
    /// 2 × 2 pivots summed over all factorizations.
    pub two_by_two_pivots: usize,
}

thread_local! {
    static STATS: Cell<LinsolveStats> = const { Cell::new(LinsolveStats {
        analyses: 0, factorizations: 0, singular: 0, solves: 0, delayed_pivots: 0,
        two_by_two_pivots: 0,
    }) };
    static PIVOT_TOL: Cell<f64> = const { Cell::new(DEFAULT_PIVOT_TOL) };
    static CONSTRAINTS: Cell<usize> = const { Cell::new(0) };
}

/// Default threshold of the pivot test (1×1 pivot `k` accepted when `|a_kk| ≥ u · max_i |a_ik|`
/// within its front, else a 2×2 or a delay): 1e-6, the value of IPOPT's `mumps_pivtol`, which
/// lvsim used with MUMPS on all its problems.
pub const DEFAULT_PIVOT_TOL: f64 = 1e-6;

impl LinsolveStats {
    /// The counts added since `earlier` (an earlier reading of the same thread's counters).
    #[must_use]
    pub fn since(&self, earlier: &Self) -> Self {
        Self {
            analyses: self.analyses - earlier.analyses,
            factorizations: self.factorizations - earlier.factorizations,
            singular: self.singular - earlier.singular,
            solves: self.solves - earlier.solves,
            delayed_pivots: self.delayed_pivots - earlier.delayed_pivots,
            two_by_two_pivots: self.two_by_two_pivots - earlier.two_by_two_pivots,
        }
    }
    /// The sum of two sets of counts.
    #[must_use]
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            analyses: self.analyses + other.analyses,
            factorizations: self.factorizations + other.factorizations,
            singular: self.singular + other.singular,
            solves: self.solves + other.solves,
            delayed_pivots: self.delayed_pivots + other.delayed_pivots,
            two_by_two_pivots: self.two_by_two_pivots + other.two_by_two_pivots,
        }
    }
}

/// The counters of the calling thread (the thread IPOPT ran on: inside
/// [`crate::solve::optimize`] with parallel evaluation, a thread of its pool; per solve, see
/// [`crate::ipopt::Solution::kkt`]).
pub fn stats() -> LinsolveStats {
    STATS.with(Cell::get)
}

/// Resets the counters of the calling thread.
pub fn reset_stats() {
    STATS.with(|s| s.set(LinsolveStats::default()));
}

fn count(f: impl FnOnce(&mut LinsolveStats)) {
    STATS.with(|s| {
        let mut v = s.get();
        f(&mut v);
        s.set(v);
    });
}

/// Sets the pivot threshold the solves on the calling thread use (read at each factorization).
pub(crate) fn set_pivot_tol(u: f64) {
    PIVOT_TOL.with(|p| p.set(u));
}

/// Sets the number of constraints of the NLP being solved on the calling thread (the KKT
/// matrices of its main and restoration phases need that many negative eigenvalues).
pub(crate) fn set_constraint_count(m: usize) {
    CONSTRAINTS.with(|c| c.set(m));
}

/// Loads the forwarding object once per process; afterwards IPOPT's `linear_solver = pardiso`
/// reaches this module. The error says what failed (temporary file, loading, symbol).
pub(crate) fn ensure_loaded() -> Result<(), String> {
    static LOADED: OnceLock<Result<(), String>> = OnceLock::new();
    LOADED.get_or_init(ffi::load).clone()
}

/// IPOPT error codes of the Pardiso convention this module returns.
mod code {
    /// Input inconsistent (also: unknown phase, factor missing).
    pub const INPUT: i32 = -1;
    /// Zero pivot: IPOPT reports `SYMSOLVER_SINGULAR` and perturbs the matrix.
    pub const ZERO_PIVOT: i32 = -4;
    /// Internal failure (a caught panic).
    pub const INTERNAL: i32 = -99;
}

/// The solver state of one IPOPT `PardisoSolverInterface`.
#[derive(Default)]
struct State {
    analysis: Option<Analysis>,
    factor: Option<Factor>,
    /// Whether the last factorization succeeded (a solve needs one).
    factored: bool,
    /// Number of stored entries (`ia[n] − 1`).
    nnz: usize,
}

impl State {
    /// Phase 11: the pattern (1-based upper CSR) → analysis.
    fn analyse(&mut self, n: usize, ia: &[i32], ja: &[i32]) -> Result<(), i32> {
        let row_ptr: Vec<usize> = ia
            .iter()
            .map(|&p| usize::try_from(p - 1).map_err(|_| code::INPUT))
            .collect::<Result<_, _>>()?;
        let cols: Vec<usize> = ja
            .iter()
            .map(|&c| usize::try_from(c - 1).map_err(|_| code::INPUT))
            .collect::<Result<_, _>>()?;
        let analysis = Analysis::new(n, &row_ptr, &cols).map_err(|_| code::INPUT)?;
        self.factor = Some(Factor::new(&analysis));
        self.analysis = Some(analysis);
        self.nnz = cols.len();
        self.factored = false;
        count(|s| s.analyses += 1);
        Ok(())
    }

    /// Phase 22: numerical factorization; the inertia (positive, negative).
    fn factorize(&mut self, a: &[f64]) -> Result<Inertia, i32> {
        self.factored = false;
        let (Some(analysis), Some(factor)) = (&self.analysis, &mut self.factor) else {
            return Err(code::INPUT);
        };
        let u = PIVOT_TOL.with(Cell::get);
        let inertia = factor.factorize(analysis, a, u).map_err(|_| code::INPUT)?;
        let st = factor.stats();
        count(|s| {
            s.factorizations += 1;
            s.delayed_pivots += st.delayed;
            s.two_by_two_pivots += st.two_by_two;
        });
        // For K = [[H, Jᵀ], [J, −δc I]] with J of full row rank m, K has at least m negative
        // eigenvalues (inertia(K) = inertia(Zᵀ H Z) + (0, m, 0) for δc = 0; δc > 0 only
        // adds negative ones); fewer means J is (numerically) rank deficient: singular, so that
        // IPOPT regularizes the constraint block (δc > 0). IPOPT's Pardiso interface itself
        // accepts too few (it takes max(reported, required)) because Pardiso perturbs tiny
        // pivots; this solver does not, so it reports singular like IPOPT's MUMPS and MA27
        // interfaces, which compare the count exactly.
        if inertia.zero > 0 || inertia.negative < CONSTRAINTS.with(Cell::get) {
            count(|s| s.singular += 1);
            return Err(code::ZERO_PIVOT);
        }
        self.factored = true;
        Ok(inertia)
    }

    /// Phase 33: `nrhs` right-hand sides of length `n`, solved in place.
    fn solve(&mut self, b: &mut [f64], n: usize) -> Result<(), i32> {
        let (Some(analysis), Some(factor)) = (&self.analysis, &mut self.factor) else {
            return Err(code::INPUT);
        };
        if !self.factored || n == 0 {
            return Err(code::INPUT);
        }
        for rhs in b.chunks_exact_mut(n) {
            factor.solve(analysis, rhs).map_err(|_| code::INPUT)?;
            count(|s| s.solves += 1);
        }
        Ok(())
    }
}

/// The only unsafe code of this module: the two C entry points IPOPT calls through the shim,
/// and loading the shim.
mod ffi {
    #![allow(unsafe_code)]

    use std::ffi::{c_int, c_void};
    use std::panic::{AssertUnwindSafe, catch_unwind};

    use super::{State, code};

    /// The forwarding object built from `csrc/pardiso_shim.c` by `build.rs`.
    static SHIM: &[u8] = include_bytes!(concat!(env!("OUT_DIR"), "/libpardiso.so"));

    /// Length of Pardiso's `PT` and `IPARM` arrays (IPOPT allocates 64 of each).
    const SLOTS: usize = 64;

    type InitFn = unsafe extern "C" fn(*mut c_void, *const c_int, *mut c_int);
    type PardisoFn = unsafe extern "C" fn(
        *mut *mut c_void,
        *const c_int,
        *const c_int,
        *const c_int,
        *const c_int,
        *const c_int,
        *const f64,
        *const c_int,
        *const c_int,
        *const c_int,
        *const c_int,
        *mut c_int,
        *const c_int,
        *mut f64,
        *mut f64,
        *mut c_int,
    );
    type RegisterFn = unsafe extern "C" fn(InitFn, PardisoFn);

    /// Writes the shim to a fresh private directory, loads it, removes the file, registers the
    /// entry points; the library handle is leaked on purpose (the object must stay loaded for
    /// the life of the process).
    pub(super) fn load() -> Result<(), String> {
        let base = std::env::temp_dir();
        let stamp = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir = base.join(format!("lvsim-linsolve-{}-{stamp}", std::process::id()));
        std::fs::create_dir(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let path = dir.join("libpardiso.so");
        let written = std::fs::write(&path, SHIM)
            .map_err(|e| format!("cannot write {}: {e}", path.display()));
        let loaded = written.and_then(|()| {
            // SAFETY: the object is the shim built from csrc/pardiso_shim.c, whose only
            // initialization is two static null pointers.
            unsafe {
                libloading::os::unix::Library::open(
                    Some(&path),
                    libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_LOCAL,
                )
            }
            .map_err(|e| format!("cannot load {}: {e}", path.display()))
        });
        let _ = std::fs::remove_file(&path);
        let _ = std::fs::remove_dir(&dir);
        let lib = loaded?;
        // SAFETY: the symbol has exactly this signature in csrc/pardiso_shim.c.
        let register = unsafe { lib.get::<RegisterFn>(b"lvsim_pardiso_register\0") }
            .map_err(|e| format!("shim lacks lvsim_pardiso_register: {e}"))?;
        // SAFETY: both functions match the shim's typedefs and live for the whole process.
        unsafe { register(pardisoinit, pardiso) };
        std::mem::forget(lib);
        Ok(())
    }

    /// `pardisoinit(PT, MTYPE, IPARM)`: empties `PT` (no state yet) and `IPARM`.
    unsafe extern "C" fn pardisoinit(pt: *mut c_void, _mtype: *const c_int, iparm: *mut c_int) {
        if pt.is_null() || iparm.is_null() {
            return;
        }
        // SAFETY: IPOPT passes arrays of SLOTS pointers and SLOTS integers.
        unsafe {
            std::slice::from_raw_parts_mut(pt.cast::<*mut c_void>(), SLOTS)
                .fill(std::ptr::null_mut());
            std::slice::from_raw_parts_mut(iparm, SLOTS).fill(0);
        }
    }

    /// `pardiso(PT, MAXFCT, MNUM, MTYPE, PHASE, N, A, IA, JA, PERM, NRHS, IPARM, MSGLVL, B, X,
    /// ERROR)`: phases 11, 22, 33 and −1 (module doc); a panic becomes error −99.
    unsafe extern "C" fn pardiso(
        pt: *mut *mut c_void,
        _maxfct: *const c_int,
        _mnum: *const c_int,
        _mtype: *const c_int,
        phase: *const c_int,
        n: *const c_int,
        a: *const f64,
        ia: *const c_int,
        ja: *const c_int,
        _perm: *const c_int,
        nrhs: *const c_int,
        iparm: *mut c_int,
        _msglvl: *const c_int,
        b: *mut f64,
        _x: *mut f64,
        error: *mut c_int,
    ) {
        if error.is_null() {
            return;
        }
        let result = catch_unwind(AssertUnwindSafe(|| {
            // SAFETY: IPOPT's Pardiso interface passes valid pointers for the arrays a phase
            // uses, sized as documented: ia n+1, ja and a ia[n]−1, b n·nrhs, iparm 64, PT 64.
            unsafe { dispatch(pt, phase, n, a, ia, ja, nrhs, iparm, b) }
        }));
        let e = match result {
            Ok(Ok(())) => 0,
            Ok(Err(c)) => c,
            Err(_) => code::INTERNAL,
        };
        // SAFETY: checked non-null above.
        unsafe { *error = e };
    }

    #[allow(clippy::too_many_arguments)]
    unsafe fn dispatch(
        pt: *mut *mut c_void,
        phase: *const c_int,
        n: *const c_int,
        a: *const f64,
        ia: *const c_int,
        ja: *const c_int,
        nrhs: *const c_int,
        iparm: *mut c_int,
        b: *mut f64,
    ) -> Result<(), i32> {
        if pt.is_null() || phase.is_null() {
            return Err(code::INPUT);
        }
        // SAFETY: non-null, provided by IPOPT.
        let phase = unsafe { *phase };
        // SAFETY: PT has SLOTS entries; slot 0 holds this solver's boxed State or null.
        let slot = unsafe { &mut *pt };
        if phase == -1 {
            if !slot.is_null() {
                // SAFETY: the pointer was produced by Box::into_raw below and is released once.
                drop(unsafe { Box::from_raw(slot.cast::<State>()) });
                *slot = std::ptr::null_mut();
            }
            return Ok(());
        }
        if n.is_null() {
            return Err(code::INPUT);
        }
        // SAFETY: non-null.
        let n = usize::try_from(unsafe { *n }).map_err(|_| code::INPUT)?;
        if slot.is_null() {
            *slot = Box::into_raw(Box::<State>::default()).cast();
        }
        // SAFETY: slot holds a live State owned by this PT array.
        let state = unsafe { &mut *slot.cast::<State>() };
        // SAFETY: iparm is an array of SLOTS integers.
        let iparm = unsafe { std::slice::from_raw_parts_mut(iparm, SLOTS) };
        match phase {
            11 => {
                if ia.is_null() || ja.is_null() {
                    return Err(code::INPUT);
                }
                // SAFETY: ia has n + 1 entries.
                let ia = unsafe { std::slice::from_raw_parts(ia, n + 1) };
                let nnz = usize::try_from(ia[n] - 1).map_err(|_| code::INPUT)?;
                // SAFETY: ja has ia[n] − 1 entries.
                let ja = unsafe { std::slice::from_raw_parts(ja, nnz) };
                state.analyse(n, ia, ja)
            }
            22 => {
                if a.is_null() {
                    return Err(code::INPUT);
                }
                // SAFETY: a has as many entries as the analysed pattern.
                let a = unsafe { std::slice::from_raw_parts(a, state.nnz) };
                let result = state.factorize(a);
                iparm[13] = 0;
                if let Ok(inertia) = &result {
                    iparm[21] = c_int::try_from(inertia.positive).map_err(|_| code::INPUT)?;
                    iparm[22] = c_int::try_from(inertia.negative).map_err(|_| code::INPUT)?;
                }
                result.map(|_| ())
            }
            33 => {
                if b.is_null() || nrhs.is_null() {
                    return Err(code::INPUT);
                }
                // SAFETY: non-null.
                let nrhs = usize::try_from(unsafe { *nrhs }).map_err(|_| code::INPUT)?;
                // SAFETY: b holds nrhs right-hand sides of length n.
                let b = unsafe { std::slice::from_raw_parts_mut(b, n * nrhs) };
                iparm[6] = 0;
                state.solve(b, n)
            }
            _ => Err(code::INPUT),
        }
    }
}
