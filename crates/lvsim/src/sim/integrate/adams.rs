//! Fixed-step Adams methods of order 4: Adams–Bashforth (AB4, 1 evaluation per step) and
//! Adams–Bashforth–Moulton in PECE mode (ABM4, 2 evaluations per step), started by RK4.
//!
//! # Methods
//! On the grid `t_k = t_s + k h` with `f_k = f(t_k, x_k)` (HNW I Section III.1, eqs. 1.5 and
//! 1.8; the coefficients are those of Table III.1.1 and III.1.2 for k = 4 and k = 3):
//! - AB4: `x_{k+1} = x_k + h/24 (55 f_k − 59 f_{k−1} + 37 f_{k−2} − 9 f_{k−3})`, local error
//!   `251/720 h⁵ x⁽⁵⁾`;
//! - ABM4 (PECE): predict with AB4, evaluate `f^p_{k+1}`, correct with the 4th-order
//!   Adams–Moulton formula `x_{k+1} = x_k + h/24 (9 f^p_{k+1} + 19 f_k − 5 f_{k−1} + f_{k−2})`
//!   (local error `−19/720 h⁵ x⁽⁵⁾`, 13× smaller than AB4's), evaluate `f_{k+1}`. Its stability
//!   region on the imaginary axis is larger than AB4's (HNW I Fig. III.3.3), which matters for
//!   a tumbling body (eigenvalues ±iω).
//!
//! Both are globally of order 4 (tested: `tests/val_integrate.rs`). JSBSim's rotational
//! integrator choices include AB4; the difference here is the start: the first three steps
//! (and every restart) are RK4 steps, so the history has 4th-order accuracy from the start,
//! where a start by lower-order steps leaves a lower-order error for the whole run.
//!
//! # Continuation, restarts and the step-wise API
//! As for [`super::Rk4`], the history is kept only while the caller continues from
//! *bitwise* the state the last step returned; any other start (an event, an action's state
//! jump, a new phase) restarts with RK4 steps. [`super::Integrator::projected`] lets the
//! caller replace the returned state by its projection (the runner's quaternion
//! normalisation) without a restart: the history derivatives are kept (they differ from the
//! projected state's by the projection, ~1e-16 relative).
//!
//! The grid does not move with the caller's `t_end`: a request ending inside the current grid
//! interval (an output sample between grid points) returns a *sub-step* to `t_end` on the
//! method's interpolating polynomial (no evaluation); the next request continues the same grid
//! interval, so the grid trajectory does not depend on where outputs are sampled (tested). A
//! grid point within a relative [`GRID_TOL`] of `t_end` is snapped to it. During start-up a
//! request ending before the next grid point is served by a shortened RK4 step, after which
//! the start-up begins again from there.
//!
//! # Dense output
//! On a grid interval `[t_k, t_k + h]`, `s = (t − t_k)/h`, the continuous extension is the
//! method's own polynomial `x(s) = x_k + h Σ_j b_j(s) f_j` with `b_j(s) = ∫₀ˢ ℓ_j(σ) dσ`, ℓ_j the
//! Lagrange basis on the nodes of the formula: σ = 0, −1, −2, −3 for AB4, σ = 1, 0, −1, −2 for
//! the corrector of ABM4. At `s = 1` this is the step itself; inside, its error is of the order
//! of the local error, `O(h⁵)` (a 4th-degree polynomial whose derivative interpolates f to
//! `O(h⁴)`), better than the cubic Hermite interpolant of RK4 (`O(h⁴)`). For ABM4 the part of
//! an interval before an interior sub-step end uses the predictor polynomial (no evaluation
//! beyond `t_end`), the rest the corrector polynomial plus a linear blend of their difference
//! at the sub-step end (`O(h⁵)`), so the dense output is continuous. Start-up RK4 steps carry
//! the cubic Hermite interpolant. Events are located on this dense output exactly as for RK4.
//!
//! # Cost and limits
//! In a continuing run: 1 (AB4) or 2 (ABM4) evaluations per step, plus 13 for the start-up.
//! Restarts are expensive (an RK4 start-up): with turbulence, which resets the integrator
//! after each step, these methods cost as much as RK4. Not suited to stiff problems (explicit
//! multistep: h |λ| must stay within the small stability region, about 0.3 on the negative
//! real axis for AB4, 1.8 for ABM4 PECE, HNW I Section V.1).

use nalgebra::SVector;

use super::rk4::HermiteDense;
use super::{
    DenseOutput, IntegrateError, Integrator, NonFiniteKind, OdeSystem, SettingsError, Stats, Step,
    eval, first_non_finite, non_finite,
};

/// Relative tolerance (of h) within which a request's `t_end` is taken as the next grid point
/// `t_k + h`: it absorbs the round-off of accumulated times (≈ ε t / h, below 1e-9 for
/// t ≤ 1e5 s at h ≥ 0.02 s; beyond that a near-miss costs one extra sub-step, no accuracy),
/// while the snapped spacing error (≤ 1e-9 h) is far below the method's local error.
pub const GRID_TOL: f64 = 1e-9;

/// AB4 weights at s = 1 (times 1/24), for `f_k, f_{k−1}, f_{k−2}, f_{k−3}`.
const AB4: [f64; 4] = [55.0 / 24.0, -59.0 / 24.0, 37.0 / 24.0, -9.0 / 24.0];
/// AM4 (3-step Adams–Moulton) weights at s = 1, for `f_{k+1}, f_k, f_{k−1}, f_{k−2}`.
const AM4: [f64; 4] = [9.0 / 24.0, 19.0 / 24.0, -5.0 / 24.0, 1.0 / 24.0];
/// Nodes (in steps from `t_k`) of the AB4 interpolant.
const AB_NODES: [f64; 4] = [0.0, -1.0, -2.0, -3.0];
/// Nodes of the AM4 interpolant.
const AM_NODES: [f64; 4] = [1.0, 0.0, -1.0, -2.0];

/// Which fixed-step Adams method.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum AdamsMethod {
    /// Adams–Bashforth 4 (1 evaluation per step).
    Ab4,
    /// Adams–Bashforth–Moulton 4, PECE (2 evaluations per step).
    Abm4,
}

/// Integrated Lagrange basis `b_j(s) = ∫₀ˢ ℓ_j(σ) dσ` on four nodes.
#[must_use]
pub fn integrated_weights(nodes: &[f64; 4], s: f64) -> [f64; 4] {
    let mut w = [0.0; 4];
    for (j, wj) in w.iter_mut().enumerate() {
        // The three other nodes a, b, c: Π (σ − n) = σ³ − e1 σ² + e2 σ − e3.
        let mut o = [0.0; 3];
        let mut k = 0;
        let mut den = 1.0;
        for (i, &n) in nodes.iter().enumerate() {
            if i != j {
                o[k] = n;
                k += 1;
                den *= nodes[j] - n;
            }
        }
        let e1 = o[0] + o[1] + o[2];
        let e2 = o[0] * o[1] + o[1] * o[2] + o[2] * o[0];
        let e3 = o[0] * o[1] * o[2];
        let s2 = s * s;
        *wj = (s2 * s2 / 4.0 - e1 * s2 * s / 3.0 + e2 * s2 / 2.0 - e3 * s) / den;
    }
    w
}

/// The state the last step of an [`Adams`] integrator returned.
#[derive(Debug, Clone)]
enum Last<const N: usize> {
    /// None (a fresh or reset integrator, or a non-finite projection).
    None,
    /// The current grid point `(t_g, xg[gi])`.
    Grid,
    /// A sub-step's end inside the grid interval.
    State(f64, SVector<f64, N>),
}

/// Fixed-step AB4 or ABM4 (PECE) with RK4 start-up (module docs).
#[derive(Debug, Clone)]
pub struct Adams<const N: usize> {
    h: f64,
    method: AdamsMethod,
    /// Current grid point; its state is `xg[gi]` ([`Adams::x_g`]). Two slots, so that an
    /// AB4 grid step writes its new state once and the state it stepped from stays (in
    /// `xg[gi ^ 1]`) for [`Adams::last_grid_dense`].
    t_g: f64,
    xg: [SVector<f64, N>; 2],
    gi: usize,
    /// `f_k, f_{k−1}, f_{k−2}, f_{k−3}` at the grid points (first `n_hist` valid), as a ring:
    /// `f_{k−j}` is `f[(head − j) mod 8]` ([`Adams::fk`]), so a new grid point overwrites one
    /// slot instead of shifting all four. Eight slots, not four: after a grid step the four
    /// derivatives of that step's polynomial are still there (slots `head − 1 … head − 4`),
    /// so its dense output can be built afterwards ([`Adams::last_grid_dense`]).
    f: [SVector<f64, N>; 8],
    head: usize,
    n_hist: usize,
    /// Of the last AB4 grid step ([`Adams::step_lazy`]): its start time, the grid point it
    /// stepped from (whose state is `xg[gi ^ 1]`), and its start in grid units.
    prev_grid: (f64, f64, f64),
    /// The state the last step returned (continuation test).
    last: Last<N>,
    stats: Stats,
}

impl<const N: usize> Adams<N> {
    /// A fixed-step Adams integrator with step `h` (s).
    ///
    /// # Errors
    /// [`SettingsError::Parameter`] unless `h` is finite and positive.
    pub fn new(method: AdamsMethod, h: f64) -> Result<Self, SettingsError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(SettingsError::Parameter {
                name: "h",
                value: h,
                reason: "need a finite step > 0",
            });
        }
        Ok(Self {
            h,
            method,
            t_g: 0.0,
            xg: [SVector::zeros(); 2],
            gi: 0,
            f: [SVector::zeros(); 8],
            head: 0,
            n_hist: 0,
            prev_grid: (0.0, 0.0, 0.0),
            last: Last::None,
            stats: Stats::default(),
        })
    }

    /// The fixed step (s).
    #[must_use]
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The method.
    #[must_use]
    pub fn method(&self) -> AdamsMethod {
        self.method
    }

    /// The current grid point's state.
    #[inline(always)]
    fn x_g(&self) -> &SVector<f64, N> {
        &self.xg[self.gi]
    }

    #[inline(always)]
    fn continues(&self, t: f64, x: &SVector<f64, N>) -> bool {
        let (tl, xl) = match &self.last {
            Last::None => return false,
            Last::Grid => (self.t_g, self.x_g()),
            Last::State(tl, xl) => (*tl, xl),
        };
        self.n_hist > 0 && tl.to_bits() == t.to_bits() && super::same_bits(xl, x)
    }

    /// `f_{k−j}`, `j` in 0..4.
    #[inline(always)]
    fn fk(&self, j: usize) -> &SVector<f64, N> {
        &self.f[(self.head + 8 - j) & 7]
    }

    /// Start a new history with `f_k` only.
    fn restart_history(&mut self, f0: SVector<f64, N>) {
        self.head = 0;
        self.f[0] = f0;
        self.n_hist = 1;
    }

    fn push(&mut self, f1: SVector<f64, N>) {
        self.head = (self.head + 1) & 7;
        self.f[self.head] = f1;
        self.n_hist = (self.n_hist + 1).min(4);
    }

    fn poly(&self, s: f64) -> SVector<f64, N> {
        let w = integrated_weights(&AB_NODES, s);
        self.x_g()
            + (self.fk(0) * w[0] + self.fk(1) * w[1] + self.fk(2) * w[2] + self.fk(3) * w[3])
                * self.h
    }
}

impl<const N: usize> Adams<N> {
    /// One step as [`Integrator::step`], except that an AB4 step on the grid (the common
    /// step of a continuing run) returns its ends only, [`AdamsStep::Grid`]: its dense output
    /// is not built (nor copied) unless the caller asks for it, right after the step, with
    /// [`Adams::last_grid_dense`]. The numbers are the same as `step`'s, bit for bit (`step`
    /// is this plus `last_grid_dense`).
    ///
    /// # Errors
    /// As [`Integrator::step`].
    #[inline(always)]
    pub fn step_lazy<S: OdeSystem<N>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &SVector<f64, N>,
        t_end: f64,
    ) -> Result<AdamsStep<N>, IntegrateError<S::Error, N>> {
        self.step_lazy_from(sys, t, x, t_end, false)
    }

    /// [`Adams::step_lazy`]; with `continuing`, the caller passes exactly the end time and
    /// state of the last step this integrator returned (read from it, as
    /// `integrate_to_event_adams` does after its first step), so the continuation test —
    /// which would pass — is not made.
    #[inline(always)]
    pub(crate) fn step_lazy_from<S: OdeSystem<N>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &SVector<f64, N>,
        t_end: f64,
        continuing: bool,
    ) -> Result<AdamsStep<N>, IntegrateError<S::Error, N>> {
        // The request checks of `check_request`; a continuing state is bitwise the last
        // step's end, which was checked finite when it was computed.
        if !(t.is_finite() && t_end.is_finite() && t < t_end) {
            return Err(IntegrateError::InvalidRequest { t, t_end });
        }
        let h = self.h;
        debug_assert!(!continuing || self.continues(t, x));
        if !(continuing || self.continues(t, x)) {
            if first_non_finite(x).is_some() {
                return Err(IntegrateError::InvalidRequest { t, t_end });
            }
            self.t_g = t;
            self.xg[self.gi] = *x;
            let f0 = eval(sys, &mut self.stats, t, x, t, x)?;
            self.restart_history(f0);
        }
        if self.n_hist < 4 {
            // Start-up by RK4 (always from a grid point: sub-steps need a full history).
            let f0 = *self.fk(0);
            let remaining = t_end - t;
            let (hh, t1, on_grid) = if remaining <= h * (1.0 + GRID_TOL) {
                (remaining, t_end, remaining >= h * (1.0 - GRID_TOL))
            } else {
                (h, t + h, true)
            };
            let st = &mut self.stats;
            let th = t + 0.5 * hh;
            let k2 = eval(sys, st, t, x, th, &(x + f0 * (0.5 * hh)))?;
            let k3 = eval(sys, st, t, x, th, &(x + k2 * (0.5 * hh)))?;
            let k4 = eval(sys, st, t, x, t1, &(x + k3 * hh))?;
            let x1 = x + (f0 + (k2 + k3) * 2.0 + k4) * (hh / 6.0);
            if let Some(c) = first_non_finite(&x1) {
                return Err(non_finite(t, x, t1, NonFiniteKind::State, c));
            }
            let f1 = eval(sys, st, t, x, t1, &x1)?;
            st.accepted += 1;
            if on_grid {
                self.push(f1);
            } else {
                self.restart_history(f1);
            }
            self.t_g = t1;
            self.xg[self.gi] = x1;
            self.last = Last::Grid;
            return Ok(AdamsStep::Full(Step {
                t0: t,
                h: hh,
                t1,
                x0: *x,
                x1,
                dense: AdamsDense::Hermite(HermiteDense::new(t, hh, *x, f0, x1, f1)),
            }));
        }
        let s_a = (t - self.t_g) / h;
        let s_end = (t_end - self.t_g) / h;
        if s_end < 1.0 - GRID_TOL {
            // Sub-step inside the grid interval, on the predictor polynomial: no evaluation.
            let x1 = self.poly(s_end);
            if let Some(c) = first_non_finite(&x1) {
                return Err(non_finite(t, x, t_end, NonFiniteKind::State, c));
            }
            self.stats.accepted += 1;
            self.last = Last::State(t_end, x1);
            return Ok(AdamsStep::Full(Step {
                t0: t,
                h: t_end - t,
                t1: t_end,
                x0: *x,
                x1,
                dense: AdamsDense::Poly(AdamsPoly {
                    t0: t,
                    t1: t_end,
                    t_g: self.t_g,
                    h,
                    x_g: *self.x_g(),
                    f: [*self.fk(0), *self.fk(3), *self.fk(2), *self.fk(1)],
                    head: 0,
                    nodes: AB_NODES,
                    s_a,
                    gap: SVector::zeros(),
                }),
            }));
        }
        let t1 = if s_end <= 1.0 + GRID_TOL {
            t_end
        } else {
            self.t_g + h
        };
        // Field borrows (not `fk`), so that the statistics can be borrowed mutably below.
        let (ring, hd) = (&self.f, self.head);
        let (f0, f1, f2, f3) = (
            &ring[hd],
            &ring[(hd + 7) & 7],
            &ring[(hd + 6) & 7],
            &ring[(hd + 5) & 7],
        );
        let xp = self.x_g() + (f0 * AB4[0] + f1 * AB4[1] + f2 * AB4[2] + f3 * AB4[3]) * h;
        if let Some(c) = first_non_finite(&xp) {
            return Err(non_finite(t, x, t1, NonFiniteKind::State, c));
        }
        let st = &mut self.stats;
        let (x1, fs, gap) = match self.method {
            AdamsMethod::Ab4 => {
                let f_new = eval(sys, st, t, x, t1, &xp)?;
                st.accepted += 1;
                self.prev_grid = (t, self.t_g, s_a);
                self.push(f_new);
                self.t_g = t1;
                self.gi ^= 1;
                self.xg[self.gi] = xp;
                self.last = Last::Grid;
                return Ok(AdamsStep::Grid { t1 });
            }
            AdamsMethod::Abm4 => {
                let fp = eval(sys, st, t, x, t1, &xp)?;
                let xc =
                    self.xg[self.gi] + (fp * AM4[0] + f0 * AM4[1] + f1 * AM4[2] + f2 * AM4[3]) * h;
                if let Some(c) = first_non_finite(&xc) {
                    return Err(non_finite(t, x, t1, NonFiniteKind::State, c));
                }
                // [fp, f_k, f_{k−1}, f_{k−2}] as a ring with head 0.
                let fs = [fp, *f2, *f1, *f0];
                // Continuity with a sub-step that ended inside this interval (module docs).
                let gap = if s_a > 0.0 {
                    let w = integrated_weights(&AM_NODES, s_a);
                    let c_a =
                        self.xg[self.gi] + (fp * w[0] + f0 * w[1] + f1 * w[2] + f2 * w[3]) * h;
                    x - c_a
                } else {
                    SVector::zeros()
                };
                (xc, fs, gap)
            }
        };
        let f_new = eval(sys, st, t, x, t1, &x1)?;
        st.accepted += 1;
        let dense = AdamsDense::Poly(AdamsPoly {
            t0: t,
            t1,
            t_g: self.t_g,
            h,
            x_g: *self.x_g(),
            f: fs,
            head: 0,
            nodes: AM_NODES,
            s_a,
            gap,
        });
        self.push(f_new);
        self.t_g = t1;
        self.xg[self.gi] = x1;
        self.last = Last::Grid;
        Ok(AdamsStep::Full(Step {
            t0: t,
            h: t1 - t,
            t1,
            x0: *x,
            x1,
            dense,
        }))
    }

    /// The state at the end of the last step when [`Adams::step_lazy`] returned
    /// [`AdamsStep::Grid`] (read it before the next step): the AB4 predictor at the new grid
    /// point, which the step evaluated the derivative at.
    #[must_use]
    #[inline(always)]
    pub fn last_grid_state(&self) -> &SVector<f64, N> {
        self.x_g()
    }

    /// The dense output of the last step when [`Adams::step_lazy`] returned
    /// [`AdamsStep::Grid`] (call it before the next step): the AB4 polynomial through the
    /// four derivatives of that step, the same as [`Integrator::step`] would have returned.
    #[must_use]
    pub fn last_grid_dense(&self) -> AdamsDense<N> {
        let (t0, t_g, s_a) = self.prev_grid;
        let x_g = self.xg[self.gi ^ 1];
        // f_k of that step is one slot behind the head; node j of a head-0 ring of four is
        // slot (4 − j) mod 4.
        let hd = (self.head + 7) & 7;
        let r = &self.f;
        AdamsDense::Poly(AdamsPoly {
            t0,
            t1: self.t_g,
            t_g,
            h: self.h,
            x_g,
            f: [r[hd], r[(hd + 5) & 7], r[(hd + 6) & 7], r[(hd + 7) & 7]],
            head: 0,
            nodes: AB_NODES,
            s_a,
            gap: SVector::zeros(),
        })
    }
}

impl<const N: usize> Integrator<N> for Adams<N> {
    type Dense = AdamsDense<N>;

    // Inlined into the caller's step loop: the step (with its dense output) is then built in
    // place instead of being moved out of the `Result` (measured: fewer instructions per step).
    #[inline(always)]
    fn step<S: OdeSystem<N>>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &SVector<f64, N>,
        t_end: f64,
    ) -> Result<Step<N, AdamsDense<N>>, IntegrateError<S::Error, N>> {
        Ok(match self.step_lazy(sys, t, x, t_end)? {
            AdamsStep::Grid { t1 } => Step {
                t0: t,
                h: t1 - t,
                t1,
                x0: *x,
                x1: *self.last_grid_state(),
                dense: self.last_grid_dense(),
            },
            AdamsStep::Full(step) => step,
        })
    }

    fn reset(&mut self) {
        self.n_hist = 0;
        self.last = Last::None;
        self.stats = Stats::default();
    }

    fn stats(&self) -> Stats {
        self.stats
    }

    fn projected(&mut self, t: f64, x: &SVector<f64, N>) {
        let tl = match &self.last {
            Last::None => return,
            Last::Grid => self.t_g,
            Last::State(tl, _) => *tl,
        };
        if tl.to_bits() == t.to_bits() {
            // A continuing state is not re-checked (`step_lazy`): a non-finite projection
            // ends the continuation, so the next step rejects it.
            if first_non_finite(x).is_some() {
                self.last = Last::None;
                return;
            }
            if self.t_g.to_bits() == t.to_bits() {
                self.xg[self.gi] = *x;
                self.last = Last::Grid;
            } else {
                self.last = Last::State(t, *x);
            }
        }
    }
}

/// The polynomial continuous extension of one Adams (sub-)step (module docs).
#[derive(Debug, Clone, Copy)]
pub struct AdamsPoly<const N: usize> {
    t0: f64,
    t1: f64,
    t_g: f64,
    h: f64,
    x_g: SVector<f64, N>,
    /// The four derivatives as a ring (as in [`Adams`]): node `j` is `f[(head − j) mod 4]`.
    f: [SVector<f64, N>; 4],
    head: usize,
    nodes: [f64; 4],
    /// Start of the piece in grid units, and the blended offset there (ABM4 only).
    s_a: f64,
    gap: SVector<f64, N>,
}

/// A step of [`Adams::step_lazy`].
#[derive(Debug, Clone, Copy)]
pub enum AdamsStep<const N: usize> {
    /// An AB4 step on the grid, from the requested start to `t1`: its state at `t1` is
    /// [`Adams::last_grid_state`] (read in place, not moved out of the result), its dense
    /// output [`Adams::last_grid_dense`].
    Grid {
        /// End time (s).
        t1: f64,
    },
    /// Any other step (start-up RK4, sub-step, ABM4), complete.
    Full(Step<N, AdamsDense<N>>),
}

/// Dense output of [`Adams`]: the method's polynomial, or the Hermite cubic of a start-up
/// RK4 step.
#[derive(Debug, Clone, Copy)]
pub enum AdamsDense<const N: usize> {
    /// A start-up RK4 step.
    Hermite(HermiteDense<N>),
    /// An Adams step or sub-step.
    Poly(AdamsPoly<N>),
}

impl<const N: usize> DenseOutput<N> for AdamsDense<N> {
    fn t0(&self) -> f64 {
        match self {
            AdamsDense::Hermite(d) => d.t0(),
            AdamsDense::Poly(p) => p.t0,
        }
    }
    fn t1(&self) -> f64 {
        match self {
            AdamsDense::Hermite(d) => d.t1(),
            AdamsDense::Poly(p) => p.t1,
        }
    }
    fn eval(&self, t: f64) -> SVector<f64, N> {
        match self {
            AdamsDense::Hermite(d) => d.eval(t),
            AdamsDense::Poly(p) => {
                let s = (t - p.t_g) / p.h;
                let w = integrated_weights(&p.nodes, s);
                let f = |j: usize| &p.f[(p.head + 4 - j) & 3];
                let mut x = p.x_g + (f(0) * w[0] + f(1) * w[1] + f(2) * w[2] + f(3) * w[3]) * p.h;
                if p.s_a > 0.0 && p.s_a < 1.0 {
                    x += p.gap * ((1.0 - s) / (1.0 - p.s_a));
                }
                x
            }
        }
    }
}
