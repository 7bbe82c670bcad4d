//! Explicit Runge–Kutta integrators with dense output, and event location on the dense output.
//!
//! # What is here
//! - [`Rk4`]: fixed-step classical Runge–Kutta of order 4 (what the NESC check-case tools use),
//!   with a cubic Hermite dense output built from the step's endpoint derivatives
//!   ([`HermiteDense`]: local interpolation error `O(h⁴)`, i.e. 3rd-order continuous
//!   extension, consistent with the method's global order 4).
//! - [`Adams`]: fixed-step Adams–Bashforth 4 (1 evaluation per step) or
//!   Adams–Bashforth–Moulton 4 in PECE mode (2 evaluations per step), started by RK4, with the
//!   methods' own polynomial dense output (see the `adams` module docs for sub-steps between
//!   grid points, restarts and accuracy).
//! - [`Dopri5`]: adaptive Dormand–Prince 5(4), FSAL (7 stages, 6 new evaluations per accepted
//!   step), with its 4th-order continuous extension ([`Dopri5Dense`], no extra evaluations).
//!   Tableau, error estimate and dense-output coefficients as in Hairer, Nørsett & Wanner,
//!   *Solving Ordinary Differential Equations I* (2nd ed., Springer 1993), Table II.5.2
//!   (Dormand–Prince 5(4)) and Section II.6 (dense output of DOPRI5), and
//!   Hairer's code `dopri5.f` (coefficients `d1…d7`, routine `CONTD5`).
//! - [`Dop853`]: adaptive Dormand–Prince 8(5,3), 12 stages (the 13th, `f(t+h, x₁)`, is reused
//!   as the next step's first stage), with the 7th-order dense output of three extra stages
//!   ([`Dop853Dense`], 3 extra evaluations per accepted step). Coefficients: Hairer & Wanner's
//!   `dop853.f` (version of 2004, <http://www.unige.ch/~hairer/software.html>), described in
//!   HNW I Section II.5 (and II.6 for the dense output), transcribed digit for digit from
//!   SciPy's `scipy/integrate/_ivp/dop853_coefficients.py`, which reproduces the Fortran values.
//!   The error estimate is the Fortran code's combined 5th/3rd-order estimate.
//! - [`EventDetector`]: zero crossings of user event functions `g(t, x)` with a direction
//!   filter, located by the Anderson–Björck method on a step's dense output.
//!
//! # Step-wise API
//! The simulator owns the loop (phases, events, output sampling, actions between steps), so
//! every integrator implements [`Integrator::step`]: given the current `(t, x)` and the phase
//! end `t_end`, it performs one accepted step (retrying rejected ones internally) and returns a
//! [`Step`] with the new state, the step size and a dense-output interpolant ([`DenseOutput`])
//! valid on `[t, t+h]`. A step never passes `t_end`. [`integrate`] and [`integrate_to_event`]
//! are convenience loops over `step`.
//!
//! The integrator keeps the derivative at the end of its last step (FSAL / Hermite reuse) and
//! reuses it only if the next call starts from *bitwise* the same `(t, x)`; any other start
//! (an event restart, a state jump applied by an action, a new phase) re-evaluates the
//! derivative, so discontinuities between steps are handled without an explicit reset.
//! Integration runs forward in time only (`t_end > t`).
//!
//! A simulator loop with an impact event and a state jump at the event:
//! ```
//! use lvsim::sim::integrate::{AdaptiveSettings, Direction, Dopri5, EventDetector, FnSystem, Integrator};
//! use nalgebra::Vector2;
//!
//! // Ball: x = [height m, vertical speed m/s].
//! let mut ball = FnSystem(|_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -9.81));
//! let mut integ = Dopri5::new(AdaptiveSettings::uniform(1e-9, 1e-9))?;
//! let mut events = EventDetector::new([Direction::Falling]);
//! let mut ground = |_t: f64, x: &Vector2<f64>, g: &mut [f64; 1]| g[0] = x[0];
//! let (mut t, mut x, mut bounces) = (0.0, Vector2::new(10.0, 0.0), 0);
//! while t < 5.0 {
//!     let step = integ.step(&mut ball, t, &x, 5.0)?;
//!     // (sample outputs on [step.t0, step.t1] with step.dense here)
//!     if let Some(hit) = events.locate(&step, &mut ground)? {
//!         (t, x) = (hit.t, Vector2::new(hit.x[0], -0.8 * hit.x[1])); // action: bounce
//!         bounces += 1;
//!     } else {
//!         (t, x) = (step.t1, step.x1);
//!     }
//! }
//! assert_eq!(bounces, 2); // impacts at 1.43 s and 3.71 s (the next one is at 5.54 s)
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Step-size control (adaptive methods)
//! Error norm (HNW I Section II.4): the root-mean-square over components of
//! `err_i / (atol_i + rtol_i · max(|x₀_i|, |x₁_i|))` with **per-component** `atol`, `rtol`
//! (for DOP853 the 5th/3rd-order blend of `dop853.f`). A step is accepted if the norm is ≤ 1.
//! New step: the PI controller of Gustafsson (Gustafsson, Lundh & Söderlind, BIT 28, 1988; HNW II
//! Section IV.2) in the form of
//! `dopri5.f`: `h_new = h · clamp(safety · err^(−α) · err_old^β, fac_min, fac_max)` with
//! `α = 1/q − 0.75 β` (`q` = 5 for DP5, 8 for DOP853), `err_old` the last accepted norm
//! (floored at 1e-4); after a rejection the step may not grow. The initial step, unless
//! given, is Hairer's `HINIT` algorithm (HNW I Section II.4, "Starting step size").
//! `h_max` bounds every step; a controller-proposed step below `h_min` (or below the
//! round-off floor `10·ε·|t|`) ends with [`IntegrateError::StepTooSmall`].
//! A step landing within 1 % of `t_end` is stretched to hit `t_end` exactly (as `dopri5.f`).
//!
//! # Failures are statuses, never panics
//! [`IntegrateError`] names what happened, the last accepted time and state, and where the
//! failing evaluation was: a model error ([`OdeSystem::Error`], e.g. a table out of range),
//! a non-finite derivative or state (checked after every evaluation: no silent retry with a
//! smaller step, a NaN is reported), step-size underflow, or the step budget exhausted.
//! Invalid settings (negative / non-finite tolerances, bad step limits) are rejected when the
//! integrator is constructed ([`SettingsError`]).
//!
//! # Hand-written, not a crate
//! - `ode_solvers` (checked: 0.6.1; Dopri5, Dop853, Rk4 on nalgebra `SVector`) exposes a
//!   whole-interval `integrate()` driven by the solver, which collects the output in `Vec`s;
//!   the user sees steps only through `System::solout(&mut self, x, y, dy) -> bool`, which can
//!   stop the run but not restart it from a modified state, and the dense output is only
//!   sampled on a fixed output grid (`dx`), so event location by root finding on a step's
//!   interpolant is not possible from outside (no step-wise control). `System::system(&self, …)`
//!   cannot return an error (no status for a NaN or a table out of range) nor mutate the
//!   model, and `Dopri5::new(…, rtol: T, atol: T)` takes scalars: no per-component
//!   tolerances.
//! - `diffsol` targets large, possibly sparse, stiff/implicit problems (BDF, SDIRK with
//!   Jacobians and linear solvers); our systems are small (7–14 states), non-stiff and
//!   evaluated millions of times, where fixed-size `SVector` arithmetic without heap
//!   allocation matters more.
//!
//! Decision: the three methods are a few hundred lines on top of published tableaux, and
//! writing them gives the step-wise control, per-component tolerances, error statuses and
//! allocation-free steps the simulator needs. They are validated against analytic solutions
//! (convergence orders, Kepler orbits, event times) in `tests/val_integrate.rs`.
//!
//! # Allocation
//! Every step works on fixed-size `SVector<f64, N>` arrays held in the integrator; nothing is
//! allocated per step. Errors box the state (allocation only on the failure path).

mod adams;
mod adaptive;
mod dop853;
#[allow(clippy::excessive_precision)]
mod dop853_tableau;
mod dopri5;
mod events;
mod rk4;

pub use adams::{
    Adams, AdamsDense, AdamsMethod, AdamsPoly, AdamsStep, GRID_TOL, integrated_weights,
};
pub use adaptive::{AdaptiveSettings, Dop853, Dopri5};
pub use dop853::Dop853Dense;
pub use dopri5::Dopri5Dense;
pub use events::{
    Crossing, DEFAULT_REARM_TIME, DEFAULT_TIME_TOL, Direction, EventDetector, EventError, EventHit,
};
pub use rk4::{HermiteDense, Rk4};

use nalgebra::SVector;

/// A first-order ODE system `ẋ = f(t, x)` with `N` states.
///
/// `&mut self` lets the model cache intermediate results or count evaluations. A failure
/// (a table queried out of range, an invalid state) is returned as [`OdeSystem::Error`] and
/// ends the integration with [`IntegrateError::Model`]; it must not panic.
pub trait OdeSystem<const N: usize> {
    /// The model's error type.
    type Error: std::error::Error + 'static;

    /// The state derivative at time `t` (s) and state `x`.
    ///
    /// # Errors
    /// Whatever the model reports; the integrator wraps it with the time and state.
    fn derivative(&mut self, t: f64, x: &SVector<f64, N>) -> Result<SVector<f64, N>, Self::Error>;
}

/// An infallible system from a closure `f(t, x) -> ẋ` (tests, simple models).
#[derive(Debug, Clone, Copy)]
pub struct FnSystem<F>(pub F);

impl<const N: usize, F> OdeSystem<N> for FnSystem<F>
where
    F: FnMut(f64, &SVector<f64, N>) -> SVector<f64, N>,
{
    type Error = std::convert::Infallible;

    fn derivative(&mut self, t: f64, x: &SVector<f64, N>) -> Result<SVector<f64, N>, Self::Error> {
        Ok((self.0)(t, x))
    }
}

/// A continuous extension of one step, valid on `[t0(), t1()]`.
pub trait DenseOutput<const N: usize> {
    /// Start of the step (s).
    fn t0(&self) -> f64;
    /// End of the step (s).
    fn t1(&self) -> f64;
    /// The interpolated state at `t`. Accurate on `[t0, t1]` only: outside it the polynomial
    /// extrapolates and carries no accuracy guarantee (callers sample inside the step).
    fn eval(&self, t: f64) -> SVector<f64, N>;
}

/// One accepted step from `t0` to `t1 = t0 + h`.
#[derive(Debug, Clone, Copy)]
pub struct Step<const N: usize, D> {
    /// Start time (s).
    pub t0: f64,
    /// Step size taken (s), `> 0`.
    pub h: f64,
    /// End time (s); exactly `t_end` when the step was clipped to the phase end.
    pub t1: f64,
    /// State at `t0`.
    pub x0: SVector<f64, N>,
    /// State at `t1`.
    pub x1: SVector<f64, N>,
    /// Dense output on `[t0, t1]`.
    pub dense: D,
}

/// Counters since construction or the last [`Integrator::reset`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected step attempts (adaptive methods).
    pub rejected: u64,
    /// Calls of [`OdeSystem::derivative`].
    pub evaluations: u64,
}

/// Which quantity was not finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NonFiniteKind {
    /// The derivative returned by the model.
    Derivative,
    /// The state computed by the integrator (overflow).
    State,
}

/// Why integration stopped before the requested end (a named status).
///
/// `t`, `x` are the last accepted time (s) and state: a simulator can keep and write what it
/// computed up to there.
#[derive(Debug, thiserror::Error)]
pub enum IntegrateError<E: std::error::Error + 'static, const N: usize> {
    /// The model reported an error when evaluated at `t_eval` (a stage of the step from `t`).
    #[error("model error at t = {t_eval} s (step from t = {t} s): {source}")]
    Model {
        /// Last accepted time (s).
        t: f64,
        /// Last accepted state.
        x: Box<SVector<f64, N>>,
        /// Time of the failing evaluation (s).
        t_eval: f64,
        /// The model's error.
        source: E,
    },
    /// A derivative or a computed state had a NaN or infinite component.
    #[error("non-finite {kind:?} component {component} at t = {t_eval} s (step from t = {t} s)")]
    NonFinite {
        /// Last accepted time (s).
        t: f64,
        /// Last accepted state.
        x: Box<SVector<f64, N>>,
        /// Time of the evaluation or of the state (s).
        t_eval: f64,
        /// Derivative or state.
        kind: NonFiniteKind,
        /// Index of the first non-finite component.
        component: usize,
    },
    /// The step-size controller asked for a step below `h_min` (or the round-off floor).
    #[error("step size {h} s below minimum {h_min} s at t = {t} s")]
    StepTooSmall {
        /// Last accepted time (s).
        t: f64,
        /// Last accepted state.
        x: Box<SVector<f64, N>>,
        /// The proposed step (s).
        h: f64,
        /// The effective minimum (s).
        h_min: f64,
    },
    /// More than `max_steps` step attempts (accepted + rejected) since construction or reset.
    #[error("step budget of {max_steps} attempts exhausted at t = {t} s")]
    MaxSteps {
        /// Last accepted time (s).
        t: f64,
        /// Last accepted state.
        x: Box<SVector<f64, N>>,
        /// The budget.
        max_steps: u64,
    },
    /// `step` was called with `t_end <= t` or non-finite `t`, `t_end`, or state.
    #[error(
        "invalid step request: t = {t} s, t_end = {t_end} s (need finite t < t_end and a finite state)"
    )]
    InvalidRequest {
        /// Requested start (s).
        t: f64,
        /// Requested end (s).
        t_end: f64,
    },
}

impl<E: std::error::Error + 'static, const N: usize> IntegrateError<E, N> {
    /// The last accepted time (s) and state: what a simulator keeps and writes before
    /// reporting the failure. `None` for [`IntegrateError::InvalidRequest`].
    #[must_use]
    pub fn last_accepted(&self) -> Option<(f64, &SVector<f64, N>)> {
        match self {
            Self::Model { t, x, .. }
            | Self::NonFinite { t, x, .. }
            | Self::StepTooSmall { t, x, .. }
            | Self::MaxSteps { t, x, .. } => Some((*t, x)),
            Self::InvalidRequest { .. } => None,
        }
    }
}

/// Invalid integrator settings, rejected at construction.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SettingsError {
    /// A tolerance component is negative or not finite, or both `atol_i` and `rtol_i` are zero.
    #[error(
        "tolerance {which}[{component}] = {value} invalid (need finite, >= 0, and atol + rtol > 0)"
    )]
    Tolerance {
        /// `"atol"` or `"rtol"`.
        which: &'static str,
        /// Component index.
        component: usize,
        /// The value given.
        value: f64,
    },
    /// A step-size or controller parameter is out of its range.
    #[error("setting {name} = {value} invalid: {reason}")]
    Parameter {
        /// Setting name.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The admissible range.
        reason: &'static str,
    },
}

/// The common interface of the integrators.
pub trait Integrator<const N: usize> {
    /// The dense-output type of one step.
    type Dense: DenseOutput<N> + Copy;

    /// One accepted step from `(t, x)` towards `t_end` (never beyond it).
    ///
    /// # Errors
    /// [`IntegrateError`]: model error, non-finite values, step underflow, step budget, or an
    /// invalid request.
    fn step<S: OdeSystem<N>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &SVector<f64, N>,
        t_end: f64,
    ) -> Result<Step<N, Self::Dense>, IntegrateError<S::Error, N>>;

    /// Forget the cached derivative and step-size history (the next step re-selects its size)
    /// and zero the statistics and the step budget.
    fn reset(&mut self);

    /// Counters since construction or the last reset.
    fn stats(&self) -> Stats;

    /// The caller replaced the state `x1` the last step returned at `t` by its projection `x`
    /// (e.g. a unit-quaternion normalisation), a change of the order of round-off that is not
    /// a discontinuity. Multistep methods keep their history for it; the default does nothing
    /// (the next step then starts from a state that is not bitwise the cached one and
    /// re-evaluates its derivative, as after any other change).
    fn projected(&mut self, _t: f64, _x: &SVector<f64, N>) {}
}

/// Integrate from `(t0, x0)` to `t1`, calling `on_step` after every accepted step.
/// Returns the state at `t1`.
///
/// # Errors
/// The first [`IntegrateError`] of [`Integrator::step`].
pub fn integrate<const N: usize, I, S>(
    integrator: &mut I,
    sys: &mut S,
    t0: f64,
    x0: &SVector<f64, N>,
    t1: f64,
    mut on_step: impl FnMut(&Step<N, I::Dense>),
) -> Result<SVector<f64, N>, IntegrateError<S::Error, N>>
where
    I: Integrator<N>,
    S: OdeSystem<N>,
{
    let mut t = t0;
    let mut x = *x0;
    while t < t1 {
        let step = integrator.step(sys, t, &x, t1)?;
        on_step(&step);
        t = step.t1;
        x = step.x1;
    }
    Ok(x)
}

/// How [`integrate_to_event`] ended.
#[derive(Debug, Clone, Copy)]
pub enum Outcome<const N: usize, const M: usize> {
    /// The end time was reached without an event: time (s) and state.
    Reached {
        /// End time (s).
        t: f64,
        /// State at the end time.
        x: SVector<f64, N>,
    },
    /// An event fired first.
    Event(EventHit<N, M>),
}

/// Errors of [`integrate_to_event`].
#[derive(Debug, thiserror::Error)]
pub enum RunError<E: std::error::Error + 'static, const N: usize> {
    /// The integrator stopped.
    #[error(transparent)]
    Integrate(#[from] IntegrateError<E, N>),
    /// Event location failed.
    #[error(transparent)]
    Event(#[from] EventError),
}

/// Integrate from `(t0, x0)` until the first event of `events` (functions `g`) or `t1`.
///
/// # Errors
/// [`RunError`]: the integrator's or the event detector's error.
pub fn integrate_to_event<const N: usize, const M: usize, I, S, G>(
    integrator: &mut I,
    sys: &mut S,
    events: &mut EventDetector<N, M>,
    g: &mut G,
    t0: f64,
    x0: &SVector<f64, N>,
    t1: f64,
) -> Result<Outcome<N, M>, RunError<S::Error, N>>
where
    I: Integrator<N>,
    S: OdeSystem<N>,
    G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
{
    let mut t = t0;
    let mut x = *x0;
    while t < t1 {
        let step = integrator.step(sys, t, &x, t1)?;
        if let Some(hit) = events.locate(&step, g)? {
            return Ok(Outcome::Event(hit));
        }
        t = step.t1;
        x = step.x1;
    }
    Ok(Outcome::Reached { t, x })
}

/// [`integrate_to_event`] for the Adams integrators: the same steps, events and result, bit for
/// bit, but an AB4 grid step's dense output is built only when the event functions change
/// sign in it ([`Adams::step_lazy`], [`EventDetector::quick`]), instead of being built and
/// moved with every step.
///
/// # Errors
/// As [`integrate_to_event`].
pub fn integrate_to_event_adams<const N: usize, const M: usize, S, G>(
    integrator: &mut Adams<N>,
    sys: &mut S,
    events: &mut EventDetector<N, M>,
    g: &mut G,
    t0: f64,
    x0: &SVector<f64, N>,
    t1: f64,
) -> Result<Outcome<N, M>, RunError<S::Error, N>>
where
    S: OdeSystem<N>,
    G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
{
    let mut t = t0;
    let mut x = *x0;
    // After the first step every step starts at exactly the end of the last (its time and
    // state, read back from the integrator), where the integrator's history and the
    // detector's stored values are: their continuation tests are not repeated.
    let mut continuing = false;
    while t < t1 {
        // Matched in place: `?` would move the result (a whole `Step` with its dense output,
        // the size of the largest variant) to a new place on every step, grid steps included.
        let r = integrator.step_lazy_from(sys, t, &x, t1, continuing);
        let step = match r {
            Ok(ref step) => step,
            Err(e) => return Err(e.into()),
        };
        match step {
            adams::AdamsStep::Grid { t1: tn } => {
                let tn = *tn;
                if events.quick_from(
                    t,
                    &x,
                    tn,
                    integrator.last_grid_state(),
                    g,
                    continuing,
                    true,
                )? {
                    // The full search compares the stored start values with this step's start.
                    events.settle_reference(&x);
                    let step = Step {
                        t0: t,
                        h: tn - t,
                        t1: tn,
                        x0: x,
                        x1: *integrator.last_grid_state(),
                        dense: integrator.last_grid_dense(),
                    };
                    if let Some(hit) = events.locate(&step, g)? {
                        return Ok(Outcome::Event(hit));
                    }
                }
                t = tn;
                x = *integrator.last_grid_state();
            }
            adams::AdamsStep::Full(step) => {
                events.settle_reference(&x);
                if let Some(hit) = events.locate(step, g)? {
                    return Ok(Outcome::Event(hit));
                }
                t = step.t1;
                x = step.x1;
            }
        }
        continuing = true;
    }
    events.settle_reference(&x);
    Ok(Outcome::Reached { t, x })
}

/// Whether `a` and `b` are bitwise the same vector (the test behind every "continues from
/// exactly the last state" reuse: FSAL, multistep history, event values, row evaluations).
/// One branch-free pass (OR of the components' XORed bits, which the compiler vectorizes)
/// instead of a comparison and a branch per component: the common answer, "the same", costs
/// the whole pass either way.
#[inline(always)]
pub(crate) fn same_bits<const N: usize>(a: &SVector<f64, N>, b: &SVector<f64, N>) -> bool {
    a.iter()
        .zip(b.iter())
        .fold(0u64, |acc, (p, q)| acc | (p.to_bits() ^ q.to_bits()))
        == 0
}

/// Index of the first non-finite component, if any. The common all-finite case is one
/// branch-free pass (`Σ cᵢ·0` is 0 exactly when every cᵢ is finite, NaN otherwise: any order
/// of summation gives that answer), in two interleaved sums, even and odd components, which
/// the compiler turns into packed operations instead of one serial chain; the search only
/// runs when the sum is not 0.
#[inline(always)]
fn first_non_finite<const N: usize>(v: &SVector<f64, N>) -> Option<usize> {
    let mut acc = [0.0; 2];
    for (k, c) in v.iter().enumerate() {
        acc[k & 1] += c * 0.0;
    }
    if acc[0] + acc[1] == 0.0 {
        return None;
    }
    v.iter().position(|c| !c.is_finite())
}

/// Evaluate the derivative with statistics, error wrapping and the finiteness check.
/// `(t, x)` is the last accepted point (for the error), `(te, xe)` the evaluation point.
#[inline(always)]
fn eval<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    stats: &mut Stats,
    t: f64,
    x: &SVector<f64, N>,
    te: f64,
    xe: &SVector<f64, N>,
) -> Result<SVector<f64, N>, IntegrateError<S::Error, N>> {
    stats.evaluations += 1;
    let f = sys
        .derivative(te, xe)
        .map_err(|source| IntegrateError::Model {
            t,
            x: Box::new(*x),
            t_eval: te,
            source,
        })?;
    if let Some(component) = first_non_finite(&f) {
        return Err(non_finite(t, x, te, NonFiniteKind::Derivative, component));
    }
    Ok(f)
}

#[cold]
fn non_finite<E: std::error::Error + 'static, const N: usize>(
    t: f64,
    x: &SVector<f64, N>,
    t_eval: f64,
    kind: NonFiniteKind,
    component: usize,
) -> IntegrateError<E, N> {
    IntegrateError::NonFinite {
        t,
        x: Box::new(*x),
        t_eval,
        kind,
        component,
    }
}

/// Check a step request.
fn check_request<E: std::error::Error + 'static, const N: usize>(
    t: f64,
    x: &SVector<f64, N>,
    t_end: f64,
) -> Result<(), IntegrateError<E, N>> {
    if !(t.is_finite() && t_end.is_finite() && t < t_end) || first_non_finite(x).is_some() {
        return Err(IntegrateError::InvalidRequest { t, t_end });
    }
    Ok(())
}

/// Derivative cached at the end of the last step: reused only for a bitwise-identical start.
#[derive(Debug, Clone, Copy)]
struct Cache<const N: usize> {
    t: f64,
    x: SVector<f64, N>,
    f: SVector<f64, N>,
}

impl<const N: usize> Cache<N> {
    fn matches(&self, t: f64, x: &SVector<f64, N>) -> bool {
        self.t.to_bits() == t.to_bits() && same_bits(&self.x, x)
    }
}
