//! Event location: zero crossings of `g_i(t, x)` on a step's dense output.
//!
//! # Detection
//! After every step the detector evaluates all `M` event functions at the step end and
//! compares signs with the step start. Event `i` crosses in the step if its sign at the start
//! is non-zero and its sign at the end differs (the opposite sign **or zero**): rising if it
//! started negative, falling if positive. A zero at the start of a step is not a crossing (so
//! a state that starts on an event surface, or a restart exactly at a root, does not fire).
//! Only sign changes between the examined points are seen: by default the step ends, so two
//! crossings of the same function inside one step cancel. Bound the step (`h_max`) or let the
//! detector also sample `g` at interior points of the dense output
//! ([`EventDetector::with_samples`]); sub-intervals are examined in time order.
//!
//! # Location
//! Each crossing that passes its [`Direction`] filter is located on the dense output by the
//! Anderson–Björck variant of regula falsi (Anderson & Björck, BIT 13 (1973) 253–264), which
//! keeps a bracket and converges superlinearly, safeguarded by bisection when the bracket
//! shrinks by less than half over two iterations. It stops when the bracket is narrower
//! than the time tolerance `max(time_tol, 4 ε |t₁|)`, default `time_tol` = 1e-12 s absolute
//! ([`DEFAULT_TIME_TOL`]), and returns the bracket end **after** the crossing: the reported
//! time lies within the tolerance after the root of the interpolated `g`, and `g` at the
//! reported state already has its new sign (or is zero). Accuracy relative to the exact
//! solution is then the dense output's (order 3 for RK4's Hermite, 4 for DP5, 7 for DOP853).
//!
//! # Several events, restarts
//! The earliest located crossing is reported; all events located within the time tolerance
//! of it are flagged in [`EventHit::simultaneous`]. Later crossings in the same step are not
//! reported: the simulator is expected to restart from the event (time, possibly modified
//! state), and they are found again in the following steps.
//!
//! When the next step starts exactly at the reported event time, the events that fired there
//! are examined only from `t0 + rearm_time` on (default 1e-9 s, [`DEFAULT_REARM_TIME`]): their
//! reference sign is the one `g` takes just after the restart. This prevents immediate
//! re-triggering when an action changes the state at the event (a bounce reverses the
//! velocity while the state lies up to the time tolerance past the surface), and still
//! detects the next crossing even if one step spans the whole following arc. If the first
//! step after the restart is shorter than `rearm_time`, those events are not examined in it.
//!
//! The detector keeps `g` at the last step end and reuses it when the next step starts at
//! bitwise the same `(t, x)`; otherwise it re-evaluates `g` at the step start.

use nalgebra::SVector;

use super::{DenseOutput, SettingsError, Step, same_bits};

/// Default absolute time tolerance of event location (s).
pub const DEFAULT_TIME_TOL: f64 = 1e-12;
/// Default window after a restart at an event in which the same event is masked (s).
pub const DEFAULT_REARM_TIME: f64 = 1e-9;
/// Iteration cap of the root finder. The bisection safeguard halves the bracket at least
/// every three iterations, so 300 covers a bracket/tolerance ratio of 2¹⁰⁰.
const MAX_ITER: usize = 300;

/// Which sign changes of `g` fire the event.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// `g` from negative to non-negative.
    Rising,
    /// `g` from positive to non-positive.
    Falling,
    /// Either.
    Either,
    /// None: a slot not in use (its function is not examined).
    Off,
}

/// The sign change that fired.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crossing {
    /// Negative to non-negative.
    Rising,
    /// Positive to non-positive.
    Falling,
}

/// A located event.
#[derive(Debug, Clone, Copy)]
pub struct EventHit<const N: usize, const M: usize> {
    /// Index of the earliest event function.
    pub index: usize,
    /// Event time (s): within the time tolerance after the root.
    pub t: f64,
    /// Interpolated state at `t`.
    pub x: SVector<f64, N>,
    /// Direction of the crossing of `index`.
    pub crossing: Crossing,
    /// Events (including `index`) located within the time tolerance of `t`.
    pub simultaneous: [bool; M],
}

/// Event-location failures.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EventError {
    /// An event function returned NaN or ±∞.
    #[error("event function {index} is not finite ({value}) at t = {t} s")]
    NonFinite {
        /// Event index.
        index: usize,
        /// Time (s).
        t: f64,
        /// The value.
        value: f64,
    },
    /// The root finder did not reach the time tolerance (should not happen).
    #[error("event {index}: root not bracketed to tolerance within [{lo}, {hi}] s")]
    NoConvergence {
        /// Event index.
        index: usize,
        /// Bracket start (s).
        lo: f64,
        /// Bracket end (s).
        hi: f64,
    },
}

/// Detects and locates zero crossings of `M` event functions of an `N`-state system.
///
/// The functions are one closure `g(t, x, out)` writing all `M` values into `out` (shared
/// intermediate quantities are computed once; no allocation).
#[derive(Debug, Clone)]
pub struct EventDetector<const N: usize, const M: usize> {
    directions: [Direction; M],
    /// Indices of the slots that are not [`Direction::Off`] (first `n_active`): the per-step
    /// sign test looks at these only.
    active_slots: [usize; M],
    n_active: usize,
    time_tol: f64,
    rearm_time: f64,
    samples: usize,
    reference: Option<(f64, SVector<f64, N>, [f64; M])>,
    /// The state of `reference` is not yet written (its time and values are): steps of
    /// `integrate_to_event_adams` that continue from one another leave it to the end of the
    /// call ([`EventDetector::settle_reference`]) instead of copying every step's state. A
    /// stale state never matches.
    reference_stale: bool,
    mask_t: f64,
    masked: [bool; M],
}

fn sign(v: f64) -> i8 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

impl<const N: usize, const M: usize> EventDetector<N, M> {
    /// A detector with the default time tolerance and rearm window.
    #[must_use]
    pub fn new(directions: [Direction; M]) -> Self {
        let mut active_slots = [0; M];
        let mut n_active = 0;
        for (i, d) in directions.iter().enumerate() {
            if *d != Direction::Off {
                active_slots[n_active] = i;
                n_active += 1;
            }
        }
        Self {
            directions,
            active_slots,
            n_active,
            time_tol: DEFAULT_TIME_TOL,
            rearm_time: DEFAULT_REARM_TIME,
            samples: 0,
            reference: None,
            reference_stale: false,
            mask_t: f64::NAN,
            masked: [false; M],
        }
    }

    /// Set the absolute time tolerance (s).
    ///
    /// # Errors
    /// [`SettingsError::Parameter`] unless finite and `> 0`.
    pub fn with_time_tol(mut self, time_tol: f64) -> Result<Self, SettingsError> {
        if !(time_tol.is_finite() && time_tol > 0.0) {
            return Err(SettingsError::Parameter {
                name: "time_tol",
                value: time_tol,
                reason: "need finite > 0",
            });
        }
        self.time_tol = time_tol;
        Ok(self)
    }

    /// Set the window after a restart at an event in which that event is masked (s).
    ///
    /// # Errors
    /// [`SettingsError::Parameter`] unless finite and `>= 0`.
    pub fn with_rearm_time(mut self, rearm_time: f64) -> Result<Self, SettingsError> {
        if !(rearm_time.is_finite() && rearm_time >= 0.0) {
            return Err(SettingsError::Parameter {
                name: "rearm_time",
                value: rearm_time,
                reason: "need finite >= 0",
            });
        }
        self.rearm_time = rearm_time;
        Ok(self)
    }

    /// Also evaluate the event functions at `samples` equally spaced interior points of each
    /// step's dense output (default 0), so that two crossings of one function inside a step
    /// are seen when they are separated by a sample. Costs `samples` evaluations of `g` (and
    /// of the dense output) per step.
    #[must_use]
    pub fn with_samples(mut self, samples: usize) -> Self {
        self.samples = samples;
        self
    }

    /// Evaluate and store `g` at `(t, x)` as the start of the next step (after the caller
    /// changed the state without a discontinuity, e.g. renormalized a quaternion): the next
    /// [`EventDetector::locate`] from `(t, x)` then uses these values. The same values `locate`
    /// would compute there; evaluated now, while quantities the caller caches for the last
    /// derivative evaluation are still current.
    ///
    /// # Errors
    /// [`EventError::NonFinite`] if an event function is not finite.
    pub fn refresh<G>(&mut self, t: f64, x: &SVector<f64, N>, g: &mut G) -> Result<(), EventError>
    where
        G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
    {
        if let Some((tr, xr, _)) = &self.reference
            && tr.to_bits() == t.to_bits()
            && !self.reference_stale
            && same_bits(xr, x)
        {
            return Ok(());
        }
        if let Some((tr, _, _)) = &self.reference
            && tr.to_bits() == t.to_bits()
        {
            self.reference = Some((t, *x, eval_g(g, t, x)?));
            self.reference_stale = false;
        }
        Ok(())
    }

    /// Writes the deferred state of the stored values (see `reference_stale`): `x`, the
    /// state at their time.
    #[inline(always)]
    pub(crate) fn settle_reference(&mut self, x: &SVector<f64, N>) {
        if self.reference_stale {
            if let Some((_, xr, _)) = &mut self.reference {
                *xr = *x;
            }
            self.reference_stale = false;
        }
    }

    /// Forget the stored `g` values and masks (e.g. at a phase change that swaps functions).
    pub fn reset(&mut self) {
        self.reference = None;
        self.reference_stale = false;
        self.mask_t = f64::NAN;
        self.masked = [false; M];
    }

    /// The effective time tolerance near `t` (s).
    fn tol(&self, t: f64) -> f64 {
        self.time_tol.max(4.0 * f64::EPSILON * t.abs())
    }

    /// `g` at both ends of a step and whether the step is *quiet*: without interior samples
    /// or a masked restart, [`EventDetector::locate`] examines the one interval `[t0, t1]`,
    /// where only a sign change of an active function between the ends can fire; none → no
    /// event (exactly the full search's answer, without its bookkeeping).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    fn ends<G>(
        &self,
        t0: f64,
        x0: &SVector<f64, N>,
        t1: f64,
        x1: &SVector<f64, N>,
        g: &mut G,
    ) -> Result<([f64; M], [f64; M], bool), EventError>
    where
        G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
    {
        let g0 = match &self.reference {
            Some((t, x, gv))
                if t.to_bits() == t0.to_bits() && !self.reference_stale && same_bits(x, x0) =>
            {
                *gv
            }
            _ => eval_g(g, t0, x0)?,
        };
        let g1 = eval_g(g, t1, x1)?;
        let quiet = self.samples == 0
            && self.mask_t.to_bits() != t0.to_bits()
            && !self.sign_change(&g0, &g1);
        Ok((g0, g1, quiet))
    }

    /// Whether an active function changes sign from `g0` to `g1` (finite values): its sign
    /// at `g0` is non-zero and its sign at `g1` differs (the opposite sign or zero), as
    /// `sign(g0) != 0 && sign(g1) != sign(g0)`, without branches.
    #[inline(always)]
    fn sign_change(&self, g0: &[f64; M], g1: &[f64; M]) -> bool {
        self.active_slots[..self.n_active]
            .iter()
            .fold(false, |acc, &i| {
                let (a, b) = (g0[i], g1[i]);
                acc | ((a > 0.0) & (b <= 0.0)) | ((a < 0.0) & (b >= 0.0))
            })
    }

    /// The common case of [`EventDetector::locate`] from a step's ends only, for integrators
    /// that build their dense output on demand: `Ok(false)` — no event in `(t0, t1]`, and
    /// the detector has advanced exactly as `locate` would have; `Ok(true)` — the step needs
    /// the full search: call `locate` with the step (nothing was stored, so it starts over
    /// from the same values).
    ///
    /// # Errors
    /// [`EventError::NonFinite`] if an event function is not finite.
    #[inline(always)]
    pub fn quick<G>(
        &mut self,
        t0: f64,
        x0: &SVector<f64, N>,
        t1: f64,
        x1: &SVector<f64, N>,
        g: &mut G,
    ) -> Result<bool, EventError>
    where
        G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
    {
        self.quick_from(t0, x0, t1, x1, g, false, false)
    }

    /// [`EventDetector::quick`]; with `continuing`, the caller's step starts at exactly the
    /// end of the last step this detector examined without an event (`integrate_to_event_adams`
    /// after its first step), where the stored values are, so their state is not compared.
    /// With `defer_state`, a quiet step stores its end time and values but not its end state
    /// `x1` (when values are stored already): the caller writes it with
    /// [`EventDetector::settle_reference`] before anything else reads the detector.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(crate) fn quick_from<G>(
        &mut self,
        t0: f64,
        x0: &SVector<f64, N>,
        t1: f64,
        x1: &SVector<f64, N>,
        g: &mut G,
        continuing: bool,
        defer_state: bool,
    ) -> Result<bool, EventError>
    where
        G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
    {
        // As `ends`, comparing with the stored start values in place (no copy of them).
        let g1;
        debug_assert!(
            !continuing
                || self
                    .reference
                    .as_ref()
                    .is_some_and(|(t, x, _)| t.to_bits() == t0.to_bits()
                        && (self.reference_stale || same_bits(x, x0)))
        );
        let change = match &self.reference {
            Some((t, x, g0))
                if t.to_bits() == t0.to_bits()
                    && (continuing || (!self.reference_stale && same_bits(x, x0))) =>
            {
                g1 = eval_g(g, t1, x1)?;
                self.sign_change(g0, &g1)
            }
            _ => {
                let g0 = eval_g(g, t0, x0)?;
                g1 = eval_g(g, t1, x1)?;
                self.sign_change(&g0, &g1)
            }
        };
        let quiet = self.samples == 0 && self.mask_t.to_bits() != t0.to_bits() && !change;
        if quiet {
            match &mut self.reference {
                Some((t, _, gv)) if defer_state => {
                    *t = t1;
                    *gv = g1;
                    self.reference_stale = true;
                }
                _ => {
                    self.reference = Some((t1, *x1, g1));
                    self.reference_stale = false;
                }
            }
            self.mask_t = f64::NAN;
        }
        Ok(!quiet)
    }

    /// Check one step for crossings; locate and return the earliest.
    ///
    /// # Errors
    /// [`EventError`] if an event function is not finite or the root finder fails.
    pub fn locate<D, G>(
        &mut self,
        step: &Step<N, D>,
        g: &mut G,
    ) -> Result<Option<EventHit<N, M>>, EventError>
    where
        D: DenseOutput<N>,
        G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
    {
        let (t0, t1) = (step.t0, step.t1);
        let (g0, g1, quiet) = self.ends(t0, &step.x0, t1, &step.x1, g)?;
        let restart_masked = self.mask_t.to_bits() == t0.to_bits();
        if quiet {
            self.reference = Some((t1, step.x1, g1));
            self.reference_stale = false;
            self.mask_t = f64::NAN;
            return Ok(None);
        }
        let tol = self.tol(t1);
        // Per event: the left end of the interval still to be examined and g there. For an
        // event that fired at this restart point: the end of its rearm window (the sign it
        // takes just after the restart); it is skipped if the window covers the step.
        let mut prev_t = [t0; M];
        let mut prev_g = g0;
        let mut active = [true; M];
        for (a, d) in active.iter_mut().zip(&self.directions) {
            *a = *d != Direction::Off;
        }
        if restart_masked {
            let ts = t0 + self.rearm_time;
            for i in 0..M {
                if self.masked[i] {
                    if ts >= t1 {
                        active[i] = false;
                    } else {
                        prev_t[i] = ts;
                        prev_g[i] = eval_g(g, ts, &step.dense.eval(ts))?[i];
                    }
                }
            }
        }
        let mut best: Option<(usize, f64, Crossing)> = None;
        let mut roots = [f64::INFINITY; M];
        let n_sub = self.samples + 1;
        for j in 1..=n_sub {
            // Sub-interval ends: interior samples of the dense output, then the step end.
            let (tau, g_tau) = if j == n_sub {
                (t1, g1)
            } else {
                #[allow(clippy::cast_precision_loss)]
                let tau = t0 + (t1 - t0) * (j as f64 / n_sub as f64);
                (tau, eval_g(g, tau, &step.dense.eval(tau))?)
            };
            for i in 0..M {
                if !active[i] || prev_t[i] >= tau {
                    continue;
                }
                let (lo, glo) = (prev_t[i], prev_g[i]);
                prev_t[i] = tau;
                prev_g[i] = g_tau[i];
                let (s0, s1) = (sign(glo), sign(g_tau[i]));
                if s0 == 0 || s1 == s0 {
                    continue;
                }
                let crossing = if s0 < 0 {
                    Crossing::Rising
                } else {
                    Crossing::Falling
                };
                let wanted = match self.directions[i] {
                    Direction::Either => true,
                    Direction::Rising => crossing == Crossing::Rising,
                    Direction::Falling => crossing == Crossing::Falling,
                    Direction::Off => false,
                };
                if !wanted {
                    continue;
                }
                let root = find_root(i, &step.dense, g, lo, glo, tau, g_tau[i], tol)?;
                roots[i] = root;
                if best.is_none_or(|(_, tb, _)| root < tb) {
                    best = Some((i, root, crossing));
                }
            }
            // Crossings in later sub-intervals cannot be earlier.
            if best.is_some() {
                break;
            }
        }
        let Some((index, t, crossing)) = best else {
            self.reference = Some((t1, step.x1, g1));
            self.reference_stale = false;
            self.mask_t = f64::NAN;
            return Ok(None);
        };
        let x = if t.to_bits() == t1.to_bits() {
            step.x1
        } else {
            step.dense.eval(t)
        };
        let mut simultaneous = [false; M];
        for (s, r) in simultaneous.iter_mut().zip(roots.iter()) {
            *s = *r - t <= tol;
        }
        self.reference = Some((t, x, eval_g(g, t, &x)?));
        self.reference_stale = false;
        self.mask_t = t;
        self.masked = simultaneous;
        Ok(Some(EventHit {
            index,
            t,
            x,
            crossing,
            simultaneous,
        }))
    }
}

#[inline(always)]
fn eval_g<const N: usize, const M: usize, G>(
    g: &mut G,
    t: f64,
    x: &SVector<f64, N>,
) -> Result<[f64; M], EventError>
where
    G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
{
    let mut out = [0.0; M];
    g(t, x, &mut out);
    // `Σ vᵢ·0` is 0 exactly when every vᵢ is finite (in any order of summation: two
    // interleaved sums, for packed operations): one branch in the common case.
    let mut acc = [0.0; 2];
    for (k, v) in out.iter().enumerate() {
        acc[k & 1] += v * 0.0;
    }
    if acc[0] + acc[1] != 0.0
        && let Some(index) = out.iter().position(|v| !v.is_finite())
    {
        return Err(EventError::NonFinite {
            index,
            t,
            value: out[index],
        });
    }
    Ok(out)
}

/// Anderson–Björck bracketing root finder for event `i` on `[lo, hi]`, where `g_i(lo)` has
/// the old (non-zero) sign and `g_i(hi)` the new sign or zero. Returns the post-crossing end
/// of a bracket narrower than `tol`.
fn find_root<const N: usize, const M: usize, D, G>(
    i: usize,
    dense: &D,
    g: &mut G,
    mut lo: f64,
    mut flo: f64,
    mut hi: f64,
    mut fhi: f64,
    tol: f64,
) -> Result<f64, EventError>
where
    D: DenseOutput<N>,
    G: FnMut(f64, &SVector<f64, N>, &mut [f64; M]),
{
    let old = sign(flo);
    // Which end was replaced last: -1 lo, +1 hi, 0 none.
    let mut last_side = 0_i8;
    let mut slow = 0_u8;
    for _ in 0..MAX_ITER {
        let width = hi - lo;
        if width <= tol {
            return Ok(hi);
        }
        let secant = hi - fhi * width / (fhi - flo);
        let c = if fhi == 0.0 || slow >= 2 || !secant.is_finite() {
            0.5 * (lo + hi)
        } else {
            secant
        }
        .clamp(lo + 0.5 * tol, hi - 0.5 * tol);
        let fc = eval_g(g, c, &dense.eval(c))?[i];
        if sign(fc) == old {
            if last_side == -1 {
                fhi *= ab_factor(fc, flo);
            }
            lo = c;
            flo = fc;
            last_side = -1;
        } else {
            if last_side == 1 {
                flo *= ab_factor(fc, fhi);
            }
            hi = c;
            fhi = fc;
            last_side = 1;
        }
        slow = if hi - lo > 0.5 * width { slow + 1 } else { 0 };
    }
    Err(EventError::NoConvergence { index: i, lo, hi })
}

/// Anderson–Björck scaling `m = 1 − f(c)/f(replaced)` of the retained end, or ½ if `m <= 0`.
fn ab_factor(fc: f64, f_replaced: f64) -> f64 {
    let m = 1.0 - fc / f_replaced;
    if m > 0.0 && m.is_finite() { m } else { 0.5 }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch-free per-step test is the documented rule `sign(g0) != 0 && sign(g1) !=
    /// sign(g0)` on every pair of signed zeros, tiny and ordinary values, for active slots
    /// only (an `Off` slot never counts).
    #[test]
    fn sign_change_is_the_sign_rule() {
        let values = [-2.5, -f64::MIN_POSITIVE, -0.0, 0.0, 5e-324, 1.0, f64::MAX];
        let det = EventDetector::<1, 2>::new([Direction::Either, Direction::Off]);
        for &a in &values {
            for &b in &values {
                let rule = sign(a) != 0 && sign(b) != sign(a);
                assert_eq!(det.sign_change(&[a, 0.0], &[b, 0.0]), rule, "{a} -> {b}");
                // The same pair in the inactive slot is ignored.
                assert!(!det.sign_change(&[0.0, a], &[0.0, b]));
            }
        }
    }
}
