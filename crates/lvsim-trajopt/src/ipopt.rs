//! A small, safe binding to IPOPT's C interface (`IpStdCInterface.h`, IPOPT 3.11).
//!
//! [`solve`] hands an [`Nlp`] to IPOPT's interior-point method (Wächter & Biegler, "On the
//! implementation of an interior-point filter line-search algorithm for large-scale nonlinear
//! programming", Math. Program. 106, 2006) and returns a [`Solution`]: the final point, the
//! objective and constraint values, the multipliers, IPOPT's [`SolveStatus`], the iteration
//! count and the first callback error, if any.
//!
//! # Why a hand-written FFI
//!
//! The interface needed is eight C functions and six callback types (`OpenIpoptOutputFile` is
//! not bound: IPOPT's `output_file`/`file_print_level` options do the same). The crates.io
//! bindings do not fit this workspace: `ipopt-sys` (0.6.0, used by the `ipopt` crate) links a
//! custom C++ shim ("CNLP") instead of IPOPT's own C interface, so it needs a C++ compiler,
//! and its build script depends on `bindgen` (libclang), `cmake` and `curl`/`flate2`/`tar` to
//! fetch and build IPOPT from source when no system library is found (its README on
//! lib.rs/crates/ipopt-sys; build dependencies on docs.rs/ipopt-sys/0.6.0);
//! `coinipopt-sys`/`ipopt-src` (0.2.3+3.14.16) by default build IPOPT 3.14 with MUMPS and
//! OpenBLAS from vendored sources. Here the crate's `build.rs` finds Debian's
//! `coinor-libipopt-dev` (3.11.9, `ipopt.pc`) with pkg-config and links it; nothing is
//! downloaded or compiled besides this file. The declarations below are transcribed from
//! `/usr/include/coin/IpStdCInterface.h` and `IpReturnCodes_inc.h` of that package.
//!
//! # Conventions
//!
//! * Indices are 0-based (IPOPT's `index_style` 0, "C style").
//! * The Lagrangian is `L = σ f(x) + Σ λ_i g_i(x)`; [`Solution::mult_g`] are the λ at the final
//!   point, [`Solution::mult_x_l`] and [`Solution::mult_x_u`] the (non-negative) bound
//!   multipliers `z_L`, `z_U` of IPOPT.
//! * Infinite bounds are `±f64::INFINITY` (IPOPT treats anything beyond ±1e19 as infinite).
//! * Scaling: if [`Nlp::scaling`] returns factors they are passed with
//!   `SetIpoptProblemScaling` and `nlp_scaling_method user-scaling` is set; otherwise IPOPT's
//!   default gradient-based scaling applies. Results are always unscaled.
//! * Options are IPOPT's own (see its option reference); [`IpoptOptions`] names the common ones
//!   and passes [`IpoptOptions::extra`] verbatim, after the named ones (so they override them).
//!   `sb yes` (no banner) is always set first; pass `("sb", Str("no"))` in `extra` to see it.
//!   Like every IPOPT program, `IpoptSolve` also reads an options file `ipopt.opt` from the
//!   current directory if one exists, and its settings override these (checked: a file with
//!   `max_iter 2` turns HS071 into [`SolveStatus::IterationLimit`]); the option
//!   `option_file_name` names another file.
//!
//! # Errors, panics and evaluation failures
//!
//! Problem definitions that IPOPT would reject or misread are checked before IPOPT is called
//! and reported as named [`IpoptError`]s: inverted bounds, structure entries out of range or
//! repeated, a Hessian entry above the diagonal, warm-start vectors of the wrong length, and
//! options IPOPT refuses. A callback returning `Err(EvalError)` makes its trampoline return
//! `FALSE` to IPOPT. IPOPT uses this as a signal to shorten the step (a domain error, e.g. a
//! square root of a negative number), so the solve may still succeed; the first such error is
//! kept in [`Solution::eval_error`] either way. A panic in a callback is caught
//! (`catch_unwind`; unwinding into C would abort the process), turned into an [`EvalError`]
//! naming the callback, and the problem is then considered poisoned: all later callbacks
//! return `FALSE` without calling it, so IPOPT stops — with
//! [`SolveStatus::InvalidNumberDetected`] if this happens at the starting point, otherwise at
//! the next intermediate callback with [`SolveStatus::UserStop`].
//!
//! # Threads
//!
//! IPOPT 3.11 with MUMPS is not safe to run from several threads at once: MUMPS is not
//! thread-safe, and IPOPT only started guarding against simultaneous MUMPS calls in 3.14
//! (coin-or/Ipopt issue #733). [`solve`] therefore holds a process-wide lock from problem
//! creation to its release; concurrent solves run one after another.
//!
//! # Allocation
//!
//! Bounds, structures and the output vectors are allocated once per [`solve`]. The callback
//! trampolines allocate nothing (except to format an error message): they hand IPOPT's own
//! buffers to the [`Nlp`] as slices and copy the structures fetched once at the start.
//! (IPOPT's C layer itself copies `x` and λ internally; that is outside this crate.)

use std::fmt;
use std::sync::{Mutex, PoisonError};
use std::time::{Duration, Instant};

use crate::nlp::{EvalError, Nlp};

/// Serializes all use of IPOPT in this process (see the module doc, "Threads").
static SOLVER_LOCK: Mutex<()> = Mutex::new(());

/// How IPOPT obtains second derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Hessian {
    /// The NLP's exact Lagrangian Hessian ([`Nlp::hessian_values`]).
    #[default]
    Exact,
    /// IPOPT's limited-memory quasi-Newton (L-BFGS) approximation; [`Nlp::hessian_structure`]
    /// and [`Nlp::hessian_values`] are not called.
    LimitedMemory,
}

/// Value of an IPOPT option passed through [`IpoptOptions::extra`].
#[derive(Debug, Clone, PartialEq)]
pub enum OptionValue {
    /// String option (`AddIpoptStrOption`).
    Str(String),
    /// Numeric option (`AddIpoptNumOption`).
    Num(f64),
    /// Integer option (`AddIpoptIntOption`).
    Int(i32),
}

impl fmt::Display for OptionValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Str(s) => write!(f, "\"{s}\""),
            Self::Num(v) => write!(f, "{v:e}"),
            Self::Int(v) => write!(f, "{v}"),
        }
    }
}

/// Solver options; the names follow IPOPT's option reference.
#[derive(Debug, Clone, PartialEq)]
pub struct IpoptOptions {
    /// `tol`: desired relative convergence tolerance of the scaled NLP error (default 1e-8,
    /// IPOPT's default).
    pub tol: f64,
    /// `acceptable_tol`: tolerance for the "solved to acceptable level" exit (default 1e-6,
    /// IPOPT's default).
    pub acceptable_tol: f64,
    /// `constr_viol_tol`: absolute tolerance on the unscaled constraint violation (default
    /// 1e-4, IPOPT's default).
    pub constr_viol_tol: f64,
    /// `max_iter`: iteration limit (default 3000, IPOPT's default).
    pub max_iter: usize,
    /// `max_cpu_time` in seconds; `None` keeps IPOPT's default (1e6 s).
    pub max_cpu_time_s: Option<f64>,
    /// `print_level` of IPOPT's console output, 0 (silent, the default) to 12. (A rejected
    /// option is still reported on stdout by IPOPT, which prints that message before the
    /// print level takes effect.)
    pub print_level: i32,
    /// `linear_solver`: `"lvsim"` (the default: lvsim's own sparse LDLᵀ, [`crate::linsolve`],
    /// plugged into IPOPT's run-time Pardiso slot) or one IPOPT is built with (`"mumps"` in
    /// Debian's package). `"pardiso"` is refused: that slot carries lvsim's solver.
    pub linear_solver: String,
    /// Threshold `u` of the pivot test of the `"lvsim"` solver, in (0, 0.5]; default
    /// [`crate::linsolve::DEFAULT_PIVOT_TOL`].
    pub lvsim_pivot_tol: f64,
    /// `mu_strategy` (default `"adaptive"`; IPOPT's own default is `"monotone"`).
    pub mu_strategy: String,
    /// `mumps_pivot_order`, MUMPS's fill-reducing ordering (ICNTL(7)), applied when
    /// `linear_solver` is `"mumps"`; `None` keeps IPOPT's default (7, MUMPS's automatic
    /// choice). Default `Some(6)`, QAMD (approximate minimum degree with quasi-dense row
    /// detection): on the collocation KKT systems of the benchmark problems MUMPS's automatic
    /// choice fills in more. Measured (instructions of the whole solve, cachegrind, one
    /// thread): Betts' shuttle HS N = 100 3.03 → 2.78 G, N = 400 21.7 → 10.6 G, Delta III HS
    /// 20 2.72 → 2.68 G; same iterations and optimum.
    pub mumps_pivot_order: Option<i32>,
    /// Exact Hessian or limited-memory approximation (`hessian_approximation`).
    pub hessian: Hessian,
    /// Require a warm start: [`solve`] then fails with
    /// [`IpoptError::WarmStartWithoutMultipliers`] unless multipliers are given, instead of
    /// warm-starting silently from zero multipliers. Giving multipliers always warm-starts.
    pub warm_start: bool,
    /// Further options, applied after the ones above (so they can override them). Do not
    /// override `hessian_approximation` here: with [`Hessian::LimitedMemory`] no Hessian
    /// structure is passed to IPOPT.
    pub extra: Vec<(String, OptionValue)>,
}

impl Default for IpoptOptions {
    fn default() -> Self {
        Self {
            tol: 1e-8,
            acceptable_tol: 1e-6,
            constr_viol_tol: 1e-4,
            max_iter: 3000,
            max_cpu_time_s: None,
            print_level: 0,
            linear_solver: "lvsim".to_owned(),
            lvsim_pivot_tol: crate::linsolve::DEFAULT_PIVOT_TOL,
            mu_strategy: "adaptive".to_owned(),
            mumps_pivot_order: Some(6),
            hessian: Hessian::Exact,
            warm_start: false,
            extra: Vec::new(),
        }
    }
}

/// Initial multipliers for a warm start (typically [`Solution::multipliers`] of a previous
/// solve of a similar problem).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Multipliers {
    /// Constraint multipliers λ (length `n_cons`).
    pub mult_g: Vec<f64>,
    /// Lower-bound multipliers z_L (length `n_vars`).
    pub mult_x_l: Vec<f64>,
    /// Upper-bound multipliers z_U (length `n_vars`).
    pub mult_x_u: Vec<f64>,
}

/// Outcome of a solve: IPOPT's `ApplicationReturnStatus` (3.11).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SolveStatus {
    /// `Solve_Succeeded`: converged to `tol`.
    Optimal,
    /// `Solved_To_Acceptable_Level`: converged to `acceptable_tol`.
    Acceptable,
    /// `Infeasible_Problem_Detected`: converged to a point of local infeasibility.
    Infeasible,
    /// `Search_Direction_Becomes_Too_Small`.
    SearchDirectionTooSmall,
    /// `Diverging_Iterates`: the iterates grow without bound.
    DivergingIterates,
    /// `User_Requested_Stop`: [`Nlp::intermediate`] returned `false` (or a callback panicked).
    UserStop,
    /// `Feasible_Point_Found` (only with the `start_with_resto` feasibility mode).
    FeasiblePointFound,
    /// `Maximum_Iterations_Exceeded`.
    IterationLimit,
    /// `Restoration_Failed`.
    RestorationFailed,
    /// `Error_In_Step_Computation`.
    ErrorInStepComputation,
    /// `Maximum_CpuTime_Exceeded`.
    CpuTimeLimit,
    /// `Not_Enough_Degrees_Of_Freedom`: more equality constraints than variables.
    NotEnoughDegreesOfFreedom,
    /// `Invalid_Problem_Definition`.
    InvalidProblemDefinition,
    /// `Invalid_Option`: an option value was rejected when the solve started (e.g. an
    /// unavailable linear solver).
    InvalidOption,
    /// `Invalid_Number_Detected`: a callback returned NaN/Inf (or failed at the start point).
    InvalidNumberDetected,
    /// `Unrecoverable_Exception`.
    UnrecoverableException,
    /// `NonIpopt_Exception_Thrown`.
    NonIpoptException,
    /// `Insufficient_Memory`.
    InsufficientMemory,
    /// `Internal_Error`.
    InternalError,
}

impl SolveStatus {
    /// Maps IPOPT's integer return code; `None` for a code 3.11 does not define.
    #[must_use]
    pub fn from_code(code: i32) -> Option<Self> {
        Some(match code {
            0 => Self::Optimal,
            1 => Self::Acceptable,
            2 => Self::Infeasible,
            3 => Self::SearchDirectionTooSmall,
            4 => Self::DivergingIterates,
            5 => Self::UserStop,
            6 => Self::FeasiblePointFound,
            -1 => Self::IterationLimit,
            -2 => Self::RestorationFailed,
            -3 => Self::ErrorInStepComputation,
            -4 => Self::CpuTimeLimit,
            -10 => Self::NotEnoughDegreesOfFreedom,
            -11 => Self::InvalidProblemDefinition,
            -12 => Self::InvalidOption,
            -13 => Self::InvalidNumberDetected,
            -100 => Self::UnrecoverableException,
            -101 => Self::NonIpoptException,
            -102 => Self::InsufficientMemory,
            -199 => Self::InternalError,
            _ => return None,
        })
    }

    /// IPOPT's integer return code.
    #[must_use]
    pub fn code(self) -> i32 {
        match self {
            Self::Optimal => 0,
            Self::Acceptable => 1,
            Self::Infeasible => 2,
            Self::SearchDirectionTooSmall => 3,
            Self::DivergingIterates => 4,
            Self::UserStop => 5,
            Self::FeasiblePointFound => 6,
            Self::IterationLimit => -1,
            Self::RestorationFailed => -2,
            Self::ErrorInStepComputation => -3,
            Self::CpuTimeLimit => -4,
            Self::NotEnoughDegreesOfFreedom => -10,
            Self::InvalidProblemDefinition => -11,
            Self::InvalidOption => -12,
            Self::InvalidNumberDetected => -13,
            Self::UnrecoverableException => -100,
            Self::NonIpoptException => -101,
            Self::InsufficientMemory => -102,
            Self::InternalError => -199,
        }
    }

    /// IPOPT's name of the status (`Solve_Succeeded`, …).
    #[must_use]
    pub fn ipopt_name(self) -> &'static str {
        match self {
            Self::Optimal => "Solve_Succeeded",
            Self::Acceptable => "Solved_To_Acceptable_Level",
            Self::Infeasible => "Infeasible_Problem_Detected",
            Self::SearchDirectionTooSmall => "Search_Direction_Becomes_Too_Small",
            Self::DivergingIterates => "Diverging_Iterates",
            Self::UserStop => "User_Requested_Stop",
            Self::FeasiblePointFound => "Feasible_Point_Found",
            Self::IterationLimit => "Maximum_Iterations_Exceeded",
            Self::RestorationFailed => "Restoration_Failed",
            Self::ErrorInStepComputation => "Error_In_Step_Computation",
            Self::CpuTimeLimit => "Maximum_CpuTime_Exceeded",
            Self::NotEnoughDegreesOfFreedom => "Not_Enough_Degrees_Of_Freedom",
            Self::InvalidProblemDefinition => "Invalid_Problem_Definition",
            Self::InvalidOption => "Invalid_Option",
            Self::InvalidNumberDetected => "Invalid_Number_Detected",
            Self::UnrecoverableException => "Unrecoverable_Exception",
            Self::NonIpoptException => "NonIpopt_Exception_Thrown",
            Self::InsufficientMemory => "Insufficient_Memory",
            Self::InternalError => "Internal_Error",
        }
    }

    /// True for [`SolveStatus::Optimal`] and [`SolveStatus::Acceptable`].
    #[must_use]
    pub fn is_success(self) -> bool {
        matches!(self, Self::Optimal | Self::Acceptable)
    }
}

impl fmt::Display for SolveStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.ipopt_name(), self.code())
    }
}

/// Result of [`solve`].
///
/// When IPOPT stops before computing a final point (e.g. [`SolveStatus::InvalidOption`]),
/// `x` is the starting point, `objective` and `g` are NaN and the multipliers are the initial
/// ones (zero without a warm start).
#[derive(Debug, Clone)]
pub struct Solution {
    /// IPOPT's return status.
    pub status: SolveStatus,
    /// Final point (length `n_vars`).
    pub x: Vec<f64>,
    /// Objective at `x`.
    pub objective: f64,
    /// Constraint values at `x` (length `n_cons`).
    pub g: Vec<f64>,
    /// Constraint multipliers λ (length `n_cons`).
    pub mult_g: Vec<f64>,
    /// Lower-bound multipliers z_L ≥ 0 (length `n_vars`).
    pub mult_x_l: Vec<f64>,
    /// Upper-bound multipliers z_U ≥ 0 (length `n_vars`).
    pub mult_x_u: Vec<f64>,
    /// Iterations performed (the last iteration number IPOPT reported to the intermediate
    /// callback; 0 if it never got that far).
    pub iterations: usize,
    /// Wall-clock time spent in `IpoptSolve`.
    pub solve_time: Duration,
    /// First error (or caught panic) raised by an NLP callback, if any.
    pub eval_error: Option<EvalError>,
    /// Work of lvsim's KKT solver in this solve (all zero with `linear_solver = "mumps"`).
    pub kkt: crate::linsolve::LinsolveStats,
}

impl Solution {
    /// The final multipliers, for warm-starting a later solve.
    #[must_use]
    pub fn multipliers(&self) -> Multipliers {
        Multipliers {
            mult_g: self.mult_g.clone(),
            mult_x_l: self.mult_x_l.clone(),
            mult_x_u: self.mult_x_u.clone(),
        }
    }
}

/// Errors detected before or while handing a problem to IPOPT.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IpoptError {
    /// lvsim's own linear solver could not be plugged into IPOPT.
    #[error("lvsim's linear solver is unavailable: {reason}")]
    LinearSolverUnavailable {
        /// What failed.
        reason: String,
    },
    /// IPOPT requires at least one variable.
    #[error("the NLP has no variables (IPOPT needs n ≥ 1)")]
    NoVariables,
    /// A count does not fit IPOPT's 32-bit `Index`.
    #[error("{what} count {count} exceeds IPOPT's index range (i32)")]
    TooLarge {
        /// What was counted.
        what: &'static str,
        /// The count.
        count: usize,
    },
    /// A variable's bounds are inverted or NaN.
    #[error("variable {index}: lower bound {lower} > upper bound {upper} (or NaN)")]
    InvalidVariableBounds {
        /// Variable index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A constraint's bounds are inverted or NaN.
    #[error("constraint {index}: lower bound {lower} > upper bound {upper} (or NaN)")]
    InvalidConstraintBounds {
        /// Constraint index.
        index: usize,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// A Jacobian structure entry lies outside the `n_cons × n_vars` matrix.
    #[error(
        "Jacobian structure entry {entry} = ({row}, {col}) is out of range for \
         {n_cons} constraints × {n_vars} variables"
    )]
    JacobianEntryOutOfRange {
        /// Position in the structure.
        entry: usize,
        /// Constraint row.
        row: usize,
        /// Variable column.
        col: usize,
        /// Number of constraints.
        n_cons: usize,
        /// Number of variables.
        n_vars: usize,
    },
    /// The Jacobian structure lists an entry twice.
    #[error("Jacobian structure lists entry ({row}, {col}) more than once")]
    JacobianDuplicate {
        /// Constraint row.
        row: usize,
        /// Variable column.
        col: usize,
    },
    /// IPOPT 3.11's C interface rejects constraints with an empty Jacobian.
    #[error("{n_cons} constraints but an empty Jacobian structure (IPOPT needs ≥ 1 entry)")]
    JacobianEmpty {
        /// Number of constraints.
        n_cons: usize,
    },
    /// A Hessian structure entry lies outside the `n_vars × n_vars` matrix.
    #[error(
        "Hessian structure entry {entry} = ({row}, {col}) is out of range for {n_vars} variables"
    )]
    HessianEntryOutOfRange {
        /// Position in the structure.
        entry: usize,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
        /// Number of variables.
        n_vars: usize,
    },
    /// A Hessian structure entry lies above the diagonal.
    #[error(
        "Hessian structure entry {entry} = ({row}, {col}) is above the diagonal (need row ≥ col)"
    )]
    HessianNotLowerTriangular {
        /// Position in the structure.
        entry: usize,
        /// Row.
        row: usize,
        /// Column.
        col: usize,
    },
    /// The Hessian structure lists an entry twice.
    #[error("Hessian structure lists entry ({row}, {col}) more than once")]
    HessianDuplicate {
        /// Row.
        row: usize,
        /// Column.
        col: usize,
    },
    /// A warm-start vector has the wrong length.
    #[error("warm-start {which} has length {got}, expected {expected}")]
    WarmStartLength {
        /// Which vector (`mult_g`, `mult_x_l`, `mult_x_u`).
        which: &'static str,
        /// Expected length.
        expected: usize,
        /// Given length.
        got: usize,
    },
    /// [`IpoptOptions::warm_start`] is set but no multipliers were given.
    #[error("warm start requested (IpoptOptions::warm_start) but no multipliers given")]
    WarmStartWithoutMultipliers,
    /// IPOPT refused an option (unknown name, wrong type or value out of range).
    #[error("IPOPT rejected option `{name}` = {value} (unknown name, wrong type or out of range)")]
    InvalidOption {
        /// Option name.
        name: String,
        /// Value as given.
        value: String,
    },
    /// An option name or string value contains a NUL byte.
    #[error("option `{name}` contains a NUL byte in its name or value")]
    OptionContainsNul {
        /// Option name (lossy).
        name: String,
    },
    /// `CreateIpoptProblem` returned NULL.
    #[error("CreateIpoptProblem failed (n = {n_vars}, m = {n_cons})")]
    ProblemCreation {
        /// Number of variables.
        n_vars: usize,
        /// Number of constraints.
        n_cons: usize,
    },
    /// A scaling factor from [`Nlp::scaling`] is not positive and finite.
    #[error(
        "{which} scaling factor {index} is {value}; scaling factors must be positive and finite"
    )]
    InvalidScaling {
        /// `objective`, `variable` or `constraint`.
        which: &'static str,
        /// Index (0 for the objective).
        index: usize,
        /// The factor.
        value: f64,
    },
    /// The binding's own consistency check between the problem and its buffers failed (a bug
    /// in this module, not in the NLP).
    #[error("internal inconsistency in the IPOPT binding: {0}")]
    Internal(&'static str),
    /// `IpoptSolve` returned a code IPOPT 3.11 does not define.
    #[error("IpoptSolve returned unknown status code {0}")]
    UnknownStatus(i32),
}

/// Solves `problem` with IPOPT.
///
/// `warm` gives initial multipliers; with them IPOPT's `warm_start_init_point` is set and the
/// starting point is still [`Nlp::initial_point`] (so the NLP should start at the previous
/// solution). IPOPT's warm-start tuning (`warm_start_bound_push`,
/// `warm_start_mult_bound_push`, `mu_init`) can be passed through [`IpoptOptions::extra`].
///
/// # Errors
///
/// See [`IpoptError`]; all problem-definition checks happen before IPOPT is called. Failures
/// of the optimization itself are not errors: they are the [`Solution::status`].
pub fn solve<P: Nlp>(
    problem: &mut P,
    options: &IpoptOptions,
    warm: Option<&Multipliers>,
) -> Result<Solution, IpoptError> {
    let n = problem.n_vars();
    let m = problem.n_cons();
    if n == 0 {
        return Err(IpoptError::NoVariables);
    }
    let _ = to_index("variable", n)?;
    let _ = to_index("constraint", m)?;

    let mut x_l = vec![f64::NEG_INFINITY; n];
    let mut x_u = vec![f64::INFINITY; n];
    problem.var_bounds(&mut x_l, &mut x_u);
    if let Some((index, lower, upper)) = first_invalid_bound(&x_l, &x_u) {
        return Err(IpoptError::InvalidVariableBounds {
            index,
            lower,
            upper,
        });
    }
    let mut g_l = vec![f64::NEG_INFINITY; m];
    let mut g_u = vec![f64::INFINITY; m];
    problem.con_bounds(&mut g_l, &mut g_u);
    if let Some((index, lower, upper)) = first_invalid_bound(&g_l, &g_u) {
        return Err(IpoptError::InvalidConstraintBounds {
            index,
            lower,
            upper,
        });
    }

    let mut x_scaling = vec![1.0; n];
    let mut g_scaling = vec![1.0; m];
    let obj_scaling = problem.scaling(&mut x_scaling, &mut g_scaling);
    if let Some(s) = obj_scaling {
        check_scaling("objective", &[s])?;
        check_scaling("variable", &x_scaling)?;
        check_scaling("constraint", &g_scaling)?;
    }

    let jac = jacobian_structure(&problem.jacobian_structure(), n, m)?;
    let hess = match options.hessian {
        Hessian::Exact => hessian_structure(&problem.hessian_structure(), n)?,
        Hessian::LimitedMemory => Vec::new(),
    };

    let mut x = vec![0.0; n];
    problem.initial_point(&mut x);
    let (mut mult_g, mut mult_x_l, mut mult_x_u) = match warm {
        Some(w) => {
            check_len("mult_g", &w.mult_g, m)?;
            check_len("mult_x_l", &w.mult_x_l, n)?;
            check_len("mult_x_u", &w.mult_x_u, n)?;
            (w.mult_g.clone(), w.mult_x_l.clone(), w.mult_x_u.clone())
        }
        None if options.warm_start => return Err(IpoptError::WarmStartWithoutMultipliers),
        None => (vec![0.0; m], vec![0.0; n], vec![0.0; n]),
    };
    let mut g = vec![f64::NAN; m];
    let mut objective = f64::NAN;

    // The lock guards no data, so a poisoned lock carries no broken invariant.
    let _guard = SOLVER_LOCK.lock().unwrap_or_else(PoisonError::into_inner);
    let mut raw = ffi::Problem::<P>::create(&x_l, &x_u, &g_l, &g_u, jac.len(), hess.len()).ok_or(
        IpoptError::ProblemCreation {
            n_vars: n,
            n_cons: m,
        },
    )?;
    if let Some(s) = obj_scaling
        && !raw.set_scaling(s, &x_scaling, &g_scaling)
    {
        return Err(IpoptError::Internal(
            "scaling vectors do not match the problem",
        ));
    }
    apply_options(&mut raw, options, warm.is_some(), obj_scaling.is_some())?;
    crate::linsolve::set_constraint_count(m);

    let mut data = ffi::CallbackData::new(problem, n, m, &jac, &hess);
    let outputs = ffi::Outputs {
        x: &mut x,
        g: &mut g,
        objective: &mut objective,
        mult_g: &mut mult_g,
        mult_x_l: &mut mult_x_l,
        mult_x_u: &mut mult_x_u,
    };
    let kkt_before = crate::linsolve::stats();
    let start = Instant::now();
    let code = raw.solve(&mut data, outputs);
    let solve_time = start.elapsed();
    let kkt = crate::linsolve::stats().since(&kkt_before);
    let (eval_error, iterations) = data.finish();
    drop(raw);

    let code = code.ok_or(IpoptError::Internal(
        "solve buffers or callback data do not match the problem",
    ))?;
    let status = SolveStatus::from_code(code).ok_or(IpoptError::UnknownStatus(code))?;
    Ok(Solution {
        status,
        x,
        objective,
        g,
        mult_g,
        mult_x_l,
        mult_x_u,
        iterations,
        solve_time,
        eval_error,
        kkt,
    })
}

/// Converts a count to IPOPT's `Index`.
fn to_index(what: &'static str, count: usize) -> Result<ffi::Index, IpoptError> {
    ffi::Index::try_from(count).map_err(|_| IpoptError::TooLarge { what, count })
}

/// First index whose bounds are NaN or inverted.
fn first_invalid_bound(lower: &[f64], upper: &[f64]) -> Option<(usize, f64, f64)> {
    lower
        .iter()
        .zip(upper)
        .enumerate()
        .find(|(_, (l, u))| l.is_nan() || u.is_nan() || l > u)
        .map(|(i, (&l, &u))| (i, l, u))
}

fn check_scaling(which: &'static str, factors: &[f64]) -> Result<(), IpoptError> {
    match factors
        .iter()
        .enumerate()
        .find(|(_, v)| !(v.is_finite() && **v > 0.0))
    {
        Some((index, &value)) => Err(IpoptError::InvalidScaling {
            which,
            index,
            value,
        }),
        None => Ok(()),
    }
}

fn check_len(which: &'static str, v: &[f64], expected: usize) -> Result<(), IpoptError> {
    if v.len() == expected {
        Ok(())
    } else {
        Err(IpoptError::WarmStartLength {
            which,
            expected,
            got: v.len(),
        })
    }
}

/// Checks the Jacobian structure and converts it to IPOPT indices.
fn jacobian_structure(
    entries: &[(usize, usize)],
    n: usize,
    m: usize,
) -> Result<Vec<(ffi::Index, ffi::Index)>, IpoptError> {
    if m > 0 && entries.is_empty() {
        return Err(IpoptError::JacobianEmpty { n_cons: m });
    }
    let _ = to_index("Jacobian entry", entries.len())?;
    if let Some((entry, &(row, col))) = entries
        .iter()
        .enumerate()
        .find(|(_, (r, c))| *r >= m || *c >= n)
    {
        return Err(IpoptError::JacobianEntryOutOfRange {
            entry,
            row,
            col,
            n_cons: m,
            n_vars: n,
        });
    }
    if let Some((row, col)) = first_duplicate(entries) {
        return Err(IpoptError::JacobianDuplicate { row, col });
    }
    indices(entries, "Jacobian row/column")
}

/// Checks the Hessian structure (in range, lower triangle, no repeats) and converts it.
fn hessian_structure(
    entries: &[(usize, usize)],
    n: usize,
) -> Result<Vec<(ffi::Index, ffi::Index)>, IpoptError> {
    let _ = to_index("Hessian entry", entries.len())?;
    for (entry, &(row, col)) in entries.iter().enumerate() {
        if row >= n || col >= n {
            return Err(IpoptError::HessianEntryOutOfRange {
                entry,
                row,
                col,
                n_vars: n,
            });
        }
        if row < col {
            return Err(IpoptError::HessianNotLowerTriangular { entry, row, col });
        }
    }
    if let Some((row, col)) = first_duplicate(entries) {
        return Err(IpoptError::HessianDuplicate { row, col });
    }
    indices(entries, "Hessian row/column")
}

/// A repeated `(row, col)` pair, if any (sorts a copy once per solve).
fn first_duplicate(entries: &[(usize, usize)]) -> Option<(usize, usize)> {
    let mut sorted = entries.to_vec();
    sorted.sort_unstable();
    sorted.windows(2).find(|w| w[0] == w[1]).map(|w| w[0])
}

/// Converts checked `(row, col)` pairs (all below n, m ≤ i32::MAX) to IPOPT indices.
fn indices(
    entries: &[(usize, usize)],
    what: &'static str,
) -> Result<Vec<(ffi::Index, ffi::Index)>, IpoptError> {
    entries
        .iter()
        .map(|&(r, c)| Ok((to_index(what, r)?, to_index(what, c)?)))
        .collect()
}

fn apply_options<P: Nlp>(
    raw: &mut ffi::Problem<P>,
    o: &IpoptOptions,
    warm: bool,
    user_scaling: bool,
) -> Result<(), IpoptError> {
    let str_opt = |s: &str| OptionValue::Str(s.to_owned());
    let max_iter = i32::try_from(o.max_iter).map_err(|_| IpoptError::InvalidOption {
        name: "max_iter".to_owned(),
        value: o.max_iter.to_string(),
    })?;
    set_option(raw, "sb", &str_opt("yes"))?;
    set_option(raw, "print_level", &OptionValue::Int(o.print_level))?;
    set_option(raw, "tol", &OptionValue::Num(o.tol))?;
    set_option(raw, "acceptable_tol", &OptionValue::Num(o.acceptable_tol))?;
    set_option(raw, "constr_viol_tol", &OptionValue::Num(o.constr_viol_tol))?;
    set_option(raw, "max_iter", &OptionValue::Int(max_iter))?;
    if let Some(t) = o.max_cpu_time_s {
        set_option(raw, "max_cpu_time", &OptionValue::Num(t))?;
    }
    let linear_solver = match o.linear_solver.as_str() {
        "lvsim" => {
            if !(o.lvsim_pivot_tol > 0.0 && o.lvsim_pivot_tol <= 0.5) {
                return Err(IpoptError::InvalidOption {
                    name: "lvsim_pivot_tol".to_owned(),
                    value: o.lvsim_pivot_tol.to_string(),
                });
            }
            crate::linsolve::ensure_loaded()
                .map_err(|reason| IpoptError::LinearSolverUnavailable { reason })?;
            crate::linsolve::set_pivot_tol(o.lvsim_pivot_tol);
            "pardiso"
        }
        "pardiso" => {
            return Err(IpoptError::InvalidOption {
                name: "linear_solver".to_owned(),
                value:
                    "\"pardiso\" (IPOPT's Pardiso slot carries lvsim's own solver: use \"lvsim\")"
                        .to_owned(),
            });
        }
        other => other,
    };
    set_option(raw, "linear_solver", &str_opt(linear_solver))?;
    set_option(raw, "mu_strategy", &str_opt(&o.mu_strategy))?;
    if let Some(order) = o.mumps_pivot_order
        && o.linear_solver == "mumps"
    {
        set_option(raw, "mumps_pivot_order", &OptionValue::Int(order))?;
    }
    let hessian = match o.hessian {
        Hessian::Exact => "exact",
        Hessian::LimitedMemory => "limited-memory",
    };
    set_option(raw, "hessian_approximation", &str_opt(hessian))?;
    if warm {
        set_option(raw, "warm_start_init_point", &str_opt("yes"))?;
    }
    if user_scaling {
        set_option(raw, "nlp_scaling_method", &str_opt("user-scaling"))?;
    }
    for (name, value) in &o.extra {
        set_option(raw, name, value)?;
    }
    Ok(())
}

fn set_option<P: Nlp>(
    raw: &mut ffi::Problem<P>,
    name: &str,
    value: &OptionValue,
) -> Result<(), IpoptError> {
    let nul = || IpoptError::OptionContainsNul {
        name: name.to_owned(),
    };
    let key = std::ffi::CString::new(name).map_err(|_| nul())?;
    let accepted = match value {
        OptionValue::Str(s) => {
            let v = std::ffi::CString::new(s.as_str()).map_err(|_| nul())?;
            raw.set_str(&key, &v)
        }
        OptionValue::Num(v) => raw.set_num(&key, *v),
        OptionValue::Int(v) => raw.set_int(&key, *v),
    };
    if accepted {
        Ok(())
    } else {
        Err(IpoptError::InvalidOption {
            name: name.to_owned(),
            value: value.to_string(),
        })
    }
}

/// The only unsafe code of the crate: IPOPT's C declarations, a safe owner of an
/// `IpoptProblem`, and the callback trampolines.
mod ffi {
    #![allow(unsafe_code)]

    use std::ffi::{CStr, c_char, c_int, c_void};
    use std::marker::PhantomData;
    use std::panic::{AssertUnwindSafe, catch_unwind};
    use std::ptr::NonNull;

    use crate::nlp::{EvalError, IterationInfo, Nlp};

    /// `Index` of `IpStdCInterface.h` (`typedef int Index`; also `Int`).
    pub(super) type Index = c_int;
    /// `Number` (`typedef double Number`).
    type Number = f64;
    /// `Bool` (`typedef int Bool`).
    type Bool = c_int;
    const TRUE: Bool = 1;
    const FALSE: Bool = 0;
    type UserDataPtr = *mut c_void;

    /// Opaque `struct IpoptProblemInfo`.
    #[repr(C)]
    pub(super) struct IpoptProblemInfo {
        _opaque: [u8; 0],
        _not_send_sync: PhantomData<*mut u8>,
    }

    type EvalFCb = unsafe extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
    type EvalGradFCb =
        unsafe extern "C" fn(Index, *mut Number, Bool, *mut Number, UserDataPtr) -> Bool;
    type EvalGCb =
        unsafe extern "C" fn(Index, *mut Number, Bool, Index, *mut Number, UserDataPtr) -> Bool;
    type EvalJacGCb = unsafe extern "C" fn(
        Index,
        *mut Number,
        Bool,
        Index,
        Index,
        *mut Index,
        *mut Index,
        *mut Number,
        UserDataPtr,
    ) -> Bool;
    type EvalHCb = unsafe extern "C" fn(
        Index,
        *mut Number,
        Bool,
        Number,
        Index,
        *mut Number,
        Bool,
        Index,
        *mut Index,
        *mut Index,
        *mut Number,
        UserDataPtr,
    ) -> Bool;
    /// `Intermediate_CB` of 3.11: the iteration data come as arguments (alg_mod, iter_count,
    /// obj_value, inf_pr, inf_du, mu, d_norm, regularization_size, alpha_du, alpha_pr,
    /// ls_trials, user_data) — note alpha_du before alpha_pr.
    type IntermediateCb = unsafe extern "C" fn(
        Index,
        Index,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Number,
        Index,
        UserDataPtr,
    ) -> Bool;

    // Transcribed from IpStdCInterface.h (IPOPT 3.11.9). The return type of IpoptSolve is
    // `enum ApplicationReturnStatus`, a C enum with int-range values, hence `c_int`.
    unsafe extern "C" {
        fn CreateIpoptProblem(
            n: Index,
            x_l: *mut Number,
            x_u: *mut Number,
            m: Index,
            g_l: *mut Number,
            g_u: *mut Number,
            nele_jac: Index,
            nele_hess: Index,
            index_style: Index,
            eval_f: EvalFCb,
            eval_g: EvalGCb,
            eval_grad_f: EvalGradFCb,
            eval_jac_g: EvalJacGCb,
            eval_h: EvalHCb,
        ) -> *mut IpoptProblemInfo;
        fn FreeIpoptProblem(problem: *mut IpoptProblemInfo);
        fn AddIpoptStrOption(
            problem: *mut IpoptProblemInfo,
            keyword: *mut c_char,
            val: *mut c_char,
        ) -> Bool;
        fn AddIpoptNumOption(
            problem: *mut IpoptProblemInfo,
            keyword: *mut c_char,
            val: Number,
        ) -> Bool;
        fn AddIpoptIntOption(
            problem: *mut IpoptProblemInfo,
            keyword: *mut c_char,
            val: Index,
        ) -> Bool;
        fn SetIpoptProblemScaling(
            problem: *mut IpoptProblemInfo,
            obj_scaling: Number,
            x_scaling: *mut Number,
            g_scaling: *mut Number,
        ) -> Bool;
        fn SetIntermediateCallback(
            problem: *mut IpoptProblemInfo,
            intermediate_cb: Option<IntermediateCb>,
        ) -> Bool;
        fn IpoptSolve(
            problem: *mut IpoptProblemInfo,
            x: *mut Number,
            g: *mut Number,
            obj_val: *mut Number,
            mult_g: *mut Number,
            mult_x_l: *mut Number,
            mult_x_u: *mut Number,
            user_data: UserDataPtr,
        ) -> c_int;
    }

    /// Owner of an `IpoptProblem` whose callbacks are the trampolines for `P`.
    pub(super) struct Problem<P> {
        raw: NonNull<IpoptProblemInfo>,
        n: usize,
        m: usize,
        nele_jac: usize,
        nele_hess: usize,
        _nlp: PhantomData<fn(&mut P)>,
    }

    /// Output buffers of `IpoptSolve` (inputs too: `x` is the start, the multipliers are the
    /// warm-start values).
    pub(super) struct Outputs<'a> {
        pub(super) x: &'a mut [f64],
        pub(super) g: &'a mut [f64],
        pub(super) objective: &'a mut f64,
        pub(super) mult_g: &'a mut [f64],
        pub(super) mult_x_l: &'a mut [f64],
        pub(super) mult_x_u: &'a mut [f64],
    }

    impl<P: Nlp> Problem<P> {
        /// `CreateIpoptProblem` with C-style indices; `None` if the lengths are inconsistent,
        /// a count exceeds `Index`, or IPOPT returns NULL.
        pub(super) fn create(
            x_l: &[f64],
            x_u: &[f64],
            g_l: &[f64],
            g_u: &[f64],
            nele_jac: usize,
            nele_hess: usize,
        ) -> Option<Self> {
            if x_l.len() != x_u.len() || g_l.len() != g_u.len() {
                return None;
            }
            let n = Index::try_from(x_l.len()).ok()?;
            let m = Index::try_from(g_l.len()).ok()?;
            let nj = Index::try_from(nele_jac).ok()?;
            let nh = Index::try_from(nele_hess).ok()?;
            // SAFETY: the bound pointers are valid for n resp. m reads (lengths checked
            // above); IPOPT only copies them (IpStdCInterface.cpp copies x_L/x_U/g_L/g_U into
            // its own arrays and never writes through them, so `cast_mut` is sound); for
            // m == 0 it does not read g_L/g_U. The callbacks are `extern "C"` functions with
            // exactly the typedef'd signatures. A NULL result is handled below.
            let raw = unsafe {
                CreateIpoptProblem(
                    n,
                    x_l.as_ptr().cast_mut(),
                    x_u.as_ptr().cast_mut(),
                    m,
                    g_l.as_ptr().cast_mut(),
                    g_u.as_ptr().cast_mut(),
                    nj,
                    nh,
                    0,
                    eval_f::<P>,
                    eval_g::<P>,
                    eval_grad_f::<P>,
                    eval_jac_g::<P>,
                    eval_h::<P>,
                )
            };
            NonNull::new(raw).map(|raw| Self {
                raw,
                n: x_l.len(),
                m: g_l.len(),
                nele_jac,
                nele_hess,
                _nlp: PhantomData,
            })
        }

        /// `AddIpoptStrOption`; false if IPOPT rejects it.
        pub(super) fn set_str(&mut self, key: &CStr, value: &CStr) -> bool {
            // SAFETY: `self.raw` is a live problem (owned, freed only in Drop); both strings
            // are NUL-terminated and outlive the call; IPOPT copies them into std::string and
            // does not write through the pointers.
            unsafe {
                AddIpoptStrOption(
                    self.raw.as_ptr(),
                    key.as_ptr().cast_mut(),
                    value.as_ptr().cast_mut(),
                ) != FALSE
            }
        }

        /// `AddIpoptNumOption`; false if IPOPT rejects it.
        pub(super) fn set_num(&mut self, key: &CStr, value: f64) -> bool {
            // SAFETY: as in `set_str`.
            unsafe { AddIpoptNumOption(self.raw.as_ptr(), key.as_ptr().cast_mut(), value) != FALSE }
        }

        /// `AddIpoptIntOption`; false if IPOPT rejects it.
        pub(super) fn set_int(&mut self, key: &CStr, value: i32) -> bool {
            // SAFETY: as in `set_str`.
            unsafe { AddIpoptIntOption(self.raw.as_ptr(), key.as_ptr().cast_mut(), value) != FALSE }
        }

        /// `SetIpoptProblemScaling`; false if the lengths do not match the problem.
        pub(super) fn set_scaling(&mut self, obj: f64, x: &[f64], g: &[f64]) -> bool {
            if x.len() != self.n || g.len() != self.m {
                return false;
            }
            // SAFETY: `self.raw` is live; x and g are valid for n resp. m reads (checked);
            // IPOPT copies them into its own arrays (IpStdCInterface.cpp) and never writes
            // through the pointers; for m == 0 it reads nothing from g.
            unsafe {
                SetIpoptProblemScaling(
                    self.raw.as_ptr(),
                    obj,
                    x.as_ptr().cast_mut(),
                    g.as_ptr().cast_mut(),
                ) != FALSE
            }
        }

        /// Installs the intermediate callback and runs `IpoptSolve`; returns IPOPT's status
        /// code, or `None` if the buffers or callback data do not match the problem (nothing
        /// is called then).
        pub(super) fn solve(
            &mut self,
            data: &mut CallbackData<'_, P>,
            out: Outputs<'_>,
        ) -> Option<i32> {
            let (n, m) = (self.n, self.m);
            let consistent = data.n == n
                && data.m == m
                && data.jac.len() == self.nele_jac
                && data.hess.len() == self.nele_hess
                && out.x.len() == n
                && out.mult_x_l.len() == n
                && out.mult_x_u.len() == n
                && out.g.len() == m
                && out.mult_g.len() == m;
            if !consistent {
                return None;
            }
            let user_data: UserDataPtr = std::ptr::from_mut(data).cast();
            // SAFETY: `self.raw` is live. All buffers have the lengths IPOPT reads and writes
            // (x, mult_x_l, mult_x_u: n; g, mult_g: m; checked above) and are exclusively
            // borrowed for the call. `user_data` points to `data`, exclusively borrowed for
            // the whole call and not touched by Rust until IpoptSolve returns; IPOPT only
            // passes it back to the trampolines for `P`, which cast it back to
            // `CallbackData<P>`. IPOPT runs the callbacks on this thread, one at a time.
            unsafe {
                SetIntermediateCallback(self.raw.as_ptr(), Some(intermediate::<P>));
                Some(IpoptSolve(
                    self.raw.as_ptr(),
                    out.x.as_mut_ptr(),
                    out.g.as_mut_ptr(),
                    std::ptr::from_mut(out.objective),
                    out.mult_g.as_mut_ptr(),
                    out.mult_x_l.as_mut_ptr(),
                    out.mult_x_u.as_mut_ptr(),
                    user_data,
                ))
            }
        }
    }

    impl<P> Drop for Problem<P> {
        fn drop(&mut self) {
            // SAFETY: `self.raw` came from CreateIpoptProblem, is freed exactly once here,
            // and no IpoptSolve call is running (solve borrows `self` mutably).
            unsafe { FreeIpoptProblem(self.raw.as_ptr()) }
        }
    }

    /// State shared with the trampolines through IPOPT's `user_data`.
    pub(super) struct CallbackData<'a, P> {
        problem: &'a mut P,
        n: usize,
        m: usize,
        jac: &'a [(Index, Index)],
        hess: &'a [(Index, Index)],
        error: Option<EvalError>,
        poisoned: bool,
        iterations: usize,
    }

    impl<'a, P: Nlp> CallbackData<'a, P> {
        pub(super) fn new(
            problem: &'a mut P,
            n: usize,
            m: usize,
            jac: &'a [(Index, Index)],
            hess: &'a [(Index, Index)],
        ) -> Self {
            Self {
                problem,
                n,
                m,
                jac,
                hess,
                error: None,
                poisoned: false,
                iterations: 0,
            }
        }

        /// First callback error and the iteration count.
        pub(super) fn finish(self) -> (Option<EvalError>, usize) {
            (self.error, self.iterations)
        }
    }

    /// Runs a callback body on the `CallbackData` behind `user_data`, catching panics and
    /// errors; returns the `Bool` for IPOPT.
    ///
    /// # Safety
    /// `user_data` must be NULL or the pointer `Problem::solve` passed to IpoptSolve for this
    /// `P`, during that call.
    unsafe fn guarded<P: Nlp>(
        user_data: UserDataPtr,
        callback: &'static str,
        body: impl FnOnce(&mut CallbackData<'_, P>) -> Result<bool, EvalError>,
    ) -> Bool {
        if user_data.is_null() {
            return FALSE;
        }
        // SAFETY: per the contract, `user_data` is the `&mut CallbackData<P>` lent to
        // IpoptSolve; IPOPT calls back sequentially on the solving thread, so this is the
        // only live reference to it.
        let data = unsafe { &mut *user_data.cast::<CallbackData<'_, P>>() };
        if data.poisoned {
            return FALSE;
        }
        // AssertUnwindSafe: after a panic the NLP is never called again (`poisoned`).
        match catch_unwind(AssertUnwindSafe(|| body(&mut *data))) {
            Ok(Ok(true)) => TRUE,
            Ok(Ok(false)) => FALSE,
            Ok(Err(e)) => {
                data.error.get_or_insert(e);
                FALSE
            }
            Err(payload) => {
                data.poisoned = true;
                let msg = payload
                    .downcast_ref::<&str>()
                    .map(|s| (*s).to_owned())
                    .or_else(|| payload.downcast_ref::<String>().cloned())
                    .unwrap_or_else(|| "non-string panic payload".to_owned());
                data.error.get_or_insert(EvalError(format!(
                    "NLP callback `{callback}` panicked: {msg}"
                )));
                FALSE
            }
        }
    }

    fn mismatch(what: &str) -> EvalError {
        EvalError(format!("IPOPT interface mismatch: {what}"))
    }

    /// Length of a buffer IPOPT passed, checked against what the problem declared.
    fn checked_len(got: Index, expected: usize, what: &str) -> Result<usize, EvalError> {
        match usize::try_from(got) {
            Ok(len) if len == expected => Ok(len),
            _ => Err(mismatch(what)),
        }
    }

    /// Read-only view of an IPOPT array.
    ///
    /// # Safety
    /// If `len > 0` and `ptr` is non-NULL, `ptr` must be valid for `len` reads for `'s` and
    /// not written during `'s`.
    unsafe fn input<'s>(ptr: *const f64, len: usize, what: &str) -> Result<&'s [f64], EvalError> {
        if len == 0 {
            Ok(&[])
        } else if ptr.is_null() {
            Err(mismatch(what))
        } else {
            // SAFETY: per the contract.
            Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
        }
    }

    /// Writable view of an IPOPT array.
    ///
    /// # Safety
    /// If `len > 0` and `ptr` is non-NULL, `ptr` must be valid for `len` reads and writes for
    /// `'s` and not otherwise accessed during `'s`.
    unsafe fn output<'s, T>(ptr: *mut T, len: usize, what: &str) -> Result<&'s mut [T], EvalError> {
        if len == 0 {
            Ok(&mut [])
        } else if ptr.is_null() {
            Err(mismatch(what))
        } else {
            // SAFETY: per the contract.
            Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
        }
    }

    // SAFETY (all trampolines): IPOPT calls them with the arrays documented in
    // IpStdCInterface.h — x of length n, g/lambda of length m, grad_f of length n, iRow/jCol
    // or values of length nele_* — valid for the duration of the call, output arrays distinct
    // from x and lambda. The lengths are checked against the problem before slices are
    // formed, NULL pointers are rejected, and `user_data` is the pointer given to IpoptSolve.

    unsafe extern "C" fn eval_f<P: Nlp>(
        n: Index,
        x: *mut Number,
        _new_x: Bool,
        obj_value: *mut Number,
        user_data: UserDataPtr,
    ) -> Bool {
        // SAFETY: see the note above the trampolines.
        unsafe {
            guarded::<P>(user_data, "objective", |d| {
                let x = input(x, checked_len(n, d.n, "n in eval_f")?, "x in eval_f")?;
                let f = output(obj_value, 1, "obj_value in eval_f")?;
                f[0] = d.problem.objective(x)?;
                Ok(true)
            })
        }
    }

    unsafe extern "C" fn eval_grad_f<P: Nlp>(
        n: Index,
        x: *mut Number,
        _new_x: Bool,
        grad_f: *mut Number,
        user_data: UserDataPtr,
    ) -> Bool {
        // SAFETY: see the note above the trampolines.
        unsafe {
            guarded::<P>(user_data, "gradient", |d| {
                let n = checked_len(n, d.n, "n in eval_grad_f")?;
                let x = input(x, n, "x in eval_grad_f")?;
                let grad = output(grad_f, n, "grad_f in eval_grad_f")?;
                d.problem.gradient(x, grad)?;
                Ok(true)
            })
        }
    }

    unsafe extern "C" fn eval_g<P: Nlp>(
        n: Index,
        x: *mut Number,
        _new_x: Bool,
        m: Index,
        g: *mut Number,
        user_data: UserDataPtr,
    ) -> Bool {
        // SAFETY: see the note above the trampolines.
        unsafe {
            guarded::<P>(user_data, "constraints", |d| {
                let x = input(x, checked_len(n, d.n, "n in eval_g")?, "x in eval_g")?;
                let g = output(g, checked_len(m, d.m, "m in eval_g")?, "g in eval_g")?;
                d.problem.constraints(x, g)?;
                Ok(true)
            })
        }
    }

    /// Fills IPOPT's iRow/jCol from a structure fetched once.
    ///
    /// # Safety
    /// As for [`output`], for both arrays with `entries.len()` elements.
    unsafe fn fill_structure(
        entries: &[(Index, Index)],
        i_row: *mut Index,
        j_col: *mut Index,
        what: &str,
    ) -> Result<(), EvalError> {
        // SAFETY: per the contract.
        let (rows, cols) = unsafe {
            (
                output(i_row, entries.len(), what)?,
                output(j_col, entries.len(), what)?,
            )
        };
        for ((r, c), &(er, ec)) in rows.iter_mut().zip(cols.iter_mut()).zip(entries) {
            *r = er;
            *c = ec;
        }
        Ok(())
    }

    unsafe extern "C" fn eval_jac_g<P: Nlp>(
        n: Index,
        x: *mut Number,
        _new_x: Bool,
        m: Index,
        nele_jac: Index,
        i_row: *mut Index,
        j_col: *mut Index,
        values: *mut Number,
        user_data: UserDataPtr,
    ) -> Bool {
        // SAFETY: see the note above the trampolines.
        unsafe {
            guarded::<P>(user_data, "jacobian", |d| {
                checked_len(n, d.n, "n in eval_jac_g")?;
                checked_len(m, d.m, "m in eval_jac_g")?;
                let nele = checked_len(nele_jac, d.jac.len(), "nele_jac in eval_jac_g")?;
                if values.is_null() {
                    fill_structure(d.jac, i_row, j_col, "iRow/jCol in eval_jac_g")?;
                } else {
                    let x = input(x, d.n, "x in eval_jac_g")?;
                    let v = output(values, nele, "values in eval_jac_g")?;
                    d.problem.jacobian_values(x, v)?;
                }
                Ok(true)
            })
        }
    }

    unsafe extern "C" fn eval_h<P: Nlp>(
        n: Index,
        x: *mut Number,
        _new_x: Bool,
        obj_factor: Number,
        m: Index,
        lambda: *mut Number,
        _new_lambda: Bool,
        nele_hess: Index,
        i_row: *mut Index,
        j_col: *mut Index,
        values: *mut Number,
        user_data: UserDataPtr,
    ) -> Bool {
        // SAFETY: see the note above the trampolines.
        unsafe {
            guarded::<P>(user_data, "hessian", |d| {
                checked_len(n, d.n, "n in eval_h")?;
                let m = checked_len(m, d.m, "m in eval_h")?;
                let nele = checked_len(nele_hess, d.hess.len(), "nele_hess in eval_h")?;
                if values.is_null() {
                    // Structure mode: x and lambda may be NULL.
                    fill_structure(d.hess, i_row, j_col, "iRow/jCol in eval_h")?;
                } else if nele > 0 {
                    let x = input(x, d.n, "x in eval_h")?;
                    let lambda = input(lambda, m, "lambda in eval_h")?;
                    let v = output(values, nele, "values in eval_h")?;
                    d.problem.hessian_values(x, obj_factor, lambda, v)?;
                }
                Ok(true)
            })
        }
    }

    unsafe extern "C" fn intermediate<P: Nlp>(
        alg_mod: Index,
        iter_count: Index,
        obj_value: Number,
        inf_pr: Number,
        inf_du: Number,
        mu: Number,
        d_norm: Number,
        _regularization_size: Number,
        alpha_du: Number,
        alpha_pr: Number,
        ls_trials: Index,
        user_data: UserDataPtr,
    ) -> Bool {
        let iteration = usize::try_from(iter_count).unwrap_or(0);
        let info = IterationInfo {
            iteration,
            objective: obj_value,
            inf_pr,
            inf_du,
            mu,
            d_norm,
            alpha_pr,
            alpha_du,
            ls_trials: usize::try_from(ls_trials).unwrap_or(0),
            restoration: alg_mod == 1,
        };
        // SAFETY: `user_data` is the pointer given to IpoptSolve (see `guarded`).
        unsafe {
            guarded::<P>(user_data, "intermediate", |d| {
                d.iterations = d.iterations.max(iteration);
                Ok(d.problem.intermediate(&info))
            })
        }
    }
}
