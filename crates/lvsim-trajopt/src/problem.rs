//! Multi-phase optimal control problems.
//!
//! A [`Problem`] is a list of [`Phase`]s, each with its own model (dynamics, path constraints,
//! optional Lagrange integrand), bounds, boundary conditions and time bounds; [`Linkage`]s
//! join phase ends (continuity with optional jumps, e.g. a separation Δv); the objective is a
//! weighted sum of Mayer terms (endpoint functions) and the phases' Lagrange integrals, so
//! Mayer, Lagrange, Bolza and weighted multi-objective forms are all one thing.
//!
//! **Static parameters** ([`Parameter`]) are decision variables constant over the whole
//! problem. A phase uses one as a constant control ([`Phase::control_parameter`]): the model
//! is unchanged — the parameter fills that control's input slot at every point, and the
//! transcription maps the slot to the parameter's single NLP column, so the model's exact
//! derivatives carry over. The objective may weight parameters linearly
//! ([`Problem::parameter_objective`]), and a state at a phase end may equal a parameter
//! ([`StateParameter`], e.g. an initial propellant load to be optimized).

use crate::endpoint::EndpointDerivatives;
use crate::model::PointFunctions;

/// Lower and upper bound (±∞ for none; equal for fixed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bound {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

impl Bound {
    /// No bound.
    pub const FREE: Bound = Bound {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };
    /// `[lo, hi]`.
    pub fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }
    /// Fixed at `v`.
    pub fn fixed(v: f64) -> Self {
        Self { lo: v, hi: v }
    }
    /// The tighter of two bounds.
    pub fn intersect(&self, o: &Bound) -> Bound {
        Bound {
            lo: self.lo.max(o.lo),
            hi: self.hi.min(o.hi),
        }
    }
    /// True for a fixed value.
    pub fn is_fixed(&self) -> bool {
        self.lo == self.hi
    }
    /// A representative magnitude for scaling (1 when unbounded or zero).
    pub fn magnitude(&self) -> Option<f64> {
        let m = match (self.lo.is_finite(), self.hi.is_finite()) {
            (true, true) => self.lo.abs().max(self.hi.abs()),
            (true, false) => self.lo.abs(),
            (false, true) => self.hi.abs(),
            (false, false) => return None,
        };
        (m > 0.0).then_some(m)
    }
}

/// Which end of a phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// t₀.
    Initial,
    /// t_f.
    Final,
}

/// A bounded endpoint function (boundary condition or event constraint).
pub struct BoundaryConstraint {
    /// Which end.
    pub end: End,
    /// The function of `[x(t_end), t_end]`.
    pub function: Box<dyn EndpointDerivatives>,
    /// Its bounds.
    pub bound: Bound,
}

/// A Mayer term of the objective: `weight · φ(x(t_end), t_end)` of one phase.
pub struct MayerTerm {
    /// Phase index.
    pub phase: usize,
    /// Which end.
    pub end: End,
    /// The function.
    pub function: Box<dyn EndpointDerivatives>,
    /// Weight (negative to maximize).
    pub weight: f64,
}

/// Initial guess of one phase: values at guess times, interpolated linearly.
#[derive(Debug, Clone, Default)]
pub struct Guess {
    /// Times (s), increasing (at least 2).
    pub time_s: Vec<f64>,
    /// States per guess time (each of length n_x).
    pub states: Vec<Vec<f64>>,
    /// Controls per guess time (each of length n_u).
    pub controls: Vec<Vec<f64>>,
}

/// One phase.
pub struct Phase {
    /// Name.
    pub name: String,
    /// Dynamics, path constraints and integrand.
    pub model: Box<dyn PointFunctions>,
    /// State bounds along the phase.
    pub state_bounds: Vec<Bound>,
    /// State bounds at t₀ (intersected with `state_bounds`).
    pub initial_state: Vec<Bound>,
    /// State bounds at t_f (intersected with `state_bounds`).
    pub final_state: Vec<Bound>,
    /// Control bounds.
    pub control_bounds: Vec<Bound>,
    /// Bounds of the path functions.
    pub path_bounds: Vec<Bound>,
    /// Bounds on t₀ (s).
    pub t0: Bound,
    /// Bounds on t_f (s).
    pub tf: Bound,
    /// Bounds on the duration t_f − t₀ (s); must allow a positive duration.
    pub duration: Bound,
    /// Nonlinear boundary conditions.
    pub boundary: Vec<BoundaryConstraint>,
    /// Weight of the Lagrange integral in the objective (ignored without an integrand).
    pub lagrange_weight: f64,
    /// Bounds on the control rates (per control, unit/s), imposed between consecutive points
    /// as `|u_{j+1} − u_j| ≤ rate·(t_{j+1} − t_j)`; `None` for no limit.
    pub control_rate: Vec<Option<f64>>,
    /// Per control: the index of the [`Problem::parameters`] entry that supplies it (a
    /// control constant over the phase, shared with every other use of that parameter), or
    /// `None` for a control free at every point. The parameter's bounds are intersected with
    /// the control's `control_bounds`; the guess's control values and its `control_rate` are
    /// not used for it (a constant has zero rate). One parameter drives at most one control
    /// of a phase.
    pub control_parameter: Vec<Option<usize>>,
    /// Initial guess.
    pub guess: Guess,
}

/// A static parameter: one NLP variable, constant over the whole problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameter {
    /// Name (in results and error messages).
    pub name: String,
    /// Bounds (SI; intersected with the bounds of every control it drives).
    pub bound: Bound,
    /// Initial guess (must lie within the bounds).
    pub guess: f64,
    /// Scale of the NLP variable (`None`: from the bounds, as other variables; else the
    /// guess's magnitude, else 1).
    pub scale: Option<f64>,
}

/// A boundary value given by a parameter: `x_state(t_end) = p` in phase `phase` (a linear
/// equality row; the state's bounds at that point become the parameter's, intersected).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateParameter {
    /// Phase index.
    pub phase: usize,
    /// Which end.
    pub end: End,
    /// State index.
    pub state: usize,
    /// Index into [`Problem::parameters`].
    pub parameter: usize,
}

/// A linear objective term `weight · p` on a [`Parameter`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParameterTerm {
    /// Index into [`Problem::parameters`].
    pub parameter: usize,
    /// Weight (negative to maximize).
    pub weight: f64,
}

/// A continuity condition between two phase ends:
/// `x_to[i] − x_from[i] = jump[i]` for the listed states, and `t_to = t_from` if `time`.
#[derive(Debug, Clone)]
pub struct Linkage {
    /// Earlier phase and its end (usually `Final`).
    pub from: (usize, End),
    /// Later phase and its end (usually `Initial`).
    pub to: (usize, End),
    /// `(from state index, to state index, jump)` triples.
    pub states: Vec<(usize, usize, f64)>,
    /// Link the times too.
    pub time: bool,
}

/// A multi-phase optimal control problem.
pub struct Problem {
    /// Name.
    pub name: String,
    /// Phases.
    pub phases: Vec<Phase>,
    /// Phase linkages.
    pub linkages: Vec<Linkage>,
    /// Mayer terms.
    pub mayer: Vec<MayerTerm>,
    /// Static parameters (see [`Parameter`]).
    pub parameters: Vec<Parameter>,
    /// Objective terms on parameters.
    pub parameter_objective: Vec<ParameterTerm>,
    /// Boundary values given by parameters.
    pub state_parameters: Vec<StateParameter>,
    /// Objective scale (the NLP minimizes objective / scale); `None` = from the initial guess.
    pub objective_scale: Option<f64>,
}
