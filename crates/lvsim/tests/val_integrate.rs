//! Validation of lvsim's integrators and event location against analytic solutions.
//!
//! References (all analytic, computed independently here):
//! - the Kepler two-body orbit (μ = 1, a = 1) from Kepler's equation `M = E − e sin E`,
//!   solved by Newton's method: position and velocity at any time;
//! - `y' = −y + sin t`: `y = 1.5 e^{−t} + (sin t − cos t)/2`;
//! - the harmonic oscillator (energy conservation), the falling body `y'' = −g` (impact time
//!   `√(2h/g)`), the bouncing ball (impact times from the restitution series),
//!   `y' = y²` (finite-time blow-up at t = 1).
//! - properties: convergence orders measured by halving the step, error ∝ tolerance,
//!   evaluation counts of FSAL schemes, no heap allocation per step.

// Test code: unwrapping on results of known-good setups is the point (a failure is a test failure).
#![allow(clippy::unwrap_used, clippy::panic, clippy::needless_range_loop)]

use std::f64::consts::PI;

use lvsim::sim::integrate::{
    AdaptiveSettings, Crossing, DenseOutput, Direction, Dop853, Dopri5, EventDetector, FnSystem,
    IntegrateError, Integrator, NonFiniteKind, OdeSystem, Outcome, Rk4, SettingsError, Step,
    integrate, integrate_to_event,
};
use nalgebra::{SVector, Vector2, Vector4};

// ---------------------------------------------------------------------------------------------
// Reference problems
// ---------------------------------------------------------------------------------------------

/// Kepler orbit with μ = 1, a = 1 (period 2π), starting at periapsis at t = 0.
fn kepler_exact(e: f64, t: f64) -> Vector4<f64> {
    let m = t; // mean motion n = 1
    let mut ea = if e > 0.8 { PI } else { m };
    for _ in 0..50 {
        let d = (ea - e * ea.sin() - m) / (1.0 - e * ea.cos());
        ea -= d;
        if d.abs() < 1e-16 {
            break;
        }
    }
    let (s, c) = ea.sin_cos();
    let b = (1.0 - e * e).sqrt();
    let den = 1.0 - e * c;
    Vector4::new(c - e, b * s, -s / den, b * c / den)
}

fn kepler() -> FnSystem<impl FnMut(f64, &Vector4<f64>) -> Vector4<f64>> {
    FnSystem(|_t: f64, x: &Vector4<f64>| {
        let r3 = (x[0] * x[0] + x[1] * x[1]).powf(1.5);
        Vector4::new(x[2], x[3], -x[0] / r3, -x[1] / r3)
    })
}

/// Max-norm position/velocity error at `t`.
fn kepler_err(e: f64, t: f64, x: &Vector4<f64>) -> f64 {
    (x - kepler_exact(e, t)).amax()
}

/// Integrate a whole interval and return the final state.
fn run<const N: usize, I: Integrator<N>, S: OdeSystem<N>>(
    integ: &mut I,
    sys: &mut S,
    x0: &SVector<f64, N>,
    t0: f64,
    t1: f64,
) -> SVector<f64, N> {
    integrate(integ, sys, t0, x0, t1, |_| {}).unwrap()
}

/// Adaptive settings that make the pair run with the fixed step `h` (tolerance huge, so every
/// step is accepted; `h_max = h_init = h` stops growth).
fn fixed(h: f64) -> AdaptiveSettings<4> {
    let mut s = AdaptiveSettings::uniform(1e10, 1e10);
    s.h_init = Some(h);
    s.h_max = h;
    s
}

/// Observed order from errors at step `h` and `h/2`.
fn order(e_h: f64, e_h2: f64) -> f64 {
    (e_h / e_h2).log2()
}

// ---------------------------------------------------------------------------------------------
// Convergence orders
// ---------------------------------------------------------------------------------------------

/// RK4 is 4th order: the error ratio when halving h is 2⁴ = 16 asymptotically. The brief asks
/// for ≥ 15 (observed order ≥ 3.9) at steps where round-off is negligible.
const RK4_MIN_RATIO: f64 = 15.0;
/// Ratio must also stay below 2⁴·1.1: an order-5 surprise would mean a wrong test.
const RK4_MAX_RATIO: f64 = 17.6;

#[test]
fn val_rk4_order_nonlinear_kepler() {
    let e = 0.1;
    let t1 = 2.0 * PI;
    let x0 = kepler_exact(e, 0.0);
    let errs: Vec<f64> = [200, 400, 800]
        .iter()
        .map(|&n| {
            let mut rk = Rk4::new(t1 / f64::from(n)).unwrap();
            kepler_err(e, t1, &run(&mut rk, &mut kepler(), &x0, 0.0, t1))
        })
        .collect();
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        eprintln!(
            "RK4 Kepler e=0.1: err {:.3e} -> {:.3e}, ratio {ratio:.2}",
            w[0], w[1]
        );
        assert!(
            (RK4_MIN_RATIO..RK4_MAX_RATIO).contains(&ratio),
            "ratio {ratio}"
        );
    }
}

#[test]
fn val_rk4_order_forced_decay() {
    // y' = −y + sin t, y(0) = 1; exact y = 1.5 e^{−t} + (sin t − cos t)/2.
    let exact = |t: f64| 1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos());
    let mut sys = FnSystem(|t: f64, y: &SVector<f64, 1>| SVector::<f64, 1>::new(-y[0] + t.sin()));
    let t1 = 5.0;
    let x0 = SVector::<f64, 1>::new(1.0);
    let errs: Vec<f64> = [20, 40, 80]
        .iter()
        .map(|&n| {
            let mut rk = Rk4::new(t1 / f64::from(n)).unwrap();
            (run(&mut rk, &mut sys, &x0, 0.0, t1)[0] - exact(t1)).abs()
        })
        .collect();
    for w in errs.windows(2) {
        let ratio = w[0] / w[1];
        eprintln!(
            "RK4 y'=-y+sin t: err {:.3e} -> {:.3e}, ratio {ratio:.2}",
            w[0], w[1]
        );
        assert!(
            (RK4_MIN_RATIO..RK4_MAX_RATIO).contains(&ratio),
            "ratio {ratio}"
        );
    }
}

/// Observed orders of the pairs run at fixed step must be within this of the nominal order:
/// finite-h effects (the asymptotic regime is only approached) are of this size at the steps
/// used, where the errors stay 3+ decades above round-off.
const ORDER_SLACK: f64 = 0.35;

#[test]
fn val_dopri5_fixed_step_order_5() {
    let e = 0.1;
    let t1 = 2.0 * PI;
    let x0 = kepler_exact(e, 0.0);
    let errs: Vec<f64> = [100, 200, 400]
        .iter()
        .map(|&n| {
            let mut dp = Dopri5::new(fixed(t1 / f64::from(n))).unwrap();
            kepler_err(e, t1, &run(&mut dp, &mut kepler(), &x0, 0.0, t1))
        })
        .collect();
    for w in errs.windows(2) {
        let p = order(w[0], w[1]);
        eprintln!("DP5 fixed: err {:.3e} -> {:.3e}, order {p:.2}", w[0], w[1]);
        assert!((p - 5.0).abs() < ORDER_SLACK, "order {p}");
    }
}

#[test]
fn val_dop853_fixed_step_order_8() {
    let e = 0.1;
    let t1 = 2.0 * PI;
    let x0 = kepler_exact(e, 0.0);
    let errs: Vec<f64> = [25, 50, 100]
        .iter()
        .map(|&n| {
            let mut dp = Dop853::new(fixed(t1 / f64::from(n))).unwrap();
            kepler_err(e, t1, &run(&mut dp, &mut kepler(), &x0, 0.0, t1))
        })
        .collect();
    for w in errs.windows(2) {
        let p = order(w[0], w[1]);
        eprintln!(
            "DOP853 fixed: err {:.3e} -> {:.3e}, order {p:.2}",
            w[0], w[1]
        );
        assert!((p - 8.0).abs() < ORDER_SLACK, "order {p}");
    }
}

// ---------------------------------------------------------------------------------------------
// Adaptive integrators meet their tolerance
// ---------------------------------------------------------------------------------------------

/// Global error after three periods of the e = 0.6 orbit must be below this multiple of the
/// tolerance (atol = rtol = tol). Local error control does not bound the global error: the
/// along-track error accumulates over the orbit, and both these codes and SciPy's independent
/// RK45/DOP853 (tests/data/integrate/scipy_kepler.json) reach 200–3000 × tol here.
const GLOBAL_ERR_FACTOR: f64 = 5000.0;
/// Over 6 decades of tolerance the global error must fall by at least 5 decades: the error is
/// (roughly) proportional to tol, the defining property of a tolerance-proportional code.
const MIN_DECADES_GAINED: f64 = 5.0;
/// Against SciPy's implementation of the same method at the same tolerance: the global error
/// within this factor (different PI controller and initial step, same error norm).
const SCIPY_ERR_FACTOR: f64 = 5.0;
/// Accepted steps within this factor of SciPy's (same tableau and norm, different controller).
const SCIPY_STEPS_FACTOR: f64 = 1.5;

/// SciPy's results for `method` (reference data generated by `scipy_kepler.py`).
fn scipy_runs(method: &str) -> Vec<(f64, f64, f64)> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/integrate/scipy_kepler.json");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    v["runs"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["method"] == method)
        .map(|r| {
            (
                r["tol"].as_f64().unwrap(),
                r["max_err"].as_f64().unwrap(),
                r["steps"].as_f64().unwrap(),
            )
        })
        .collect()
}

fn tolerance_sweep<I: Integrator<4>>(name: &str, scipy: &str, make: impl Fn(f64) -> I) {
    let e = 0.6;
    let t1 = 3.0 * 2.0 * PI;
    let x0 = kepler_exact(e, 0.0);
    let reference = scipy_runs(scipy);
    assert_eq!(reference.len(), 4);
    let mut errs = Vec::new();
    for (tol, scipy_err, scipy_steps) in reference {
        let mut integ = make(tol);
        let mut max_err: f64 = 0.0;
        // Error along the whole trajectory (at every step end), not only at the end.
        integrate(
            &mut integ,
            &mut kepler(),
            0.0,
            &x0,
            t1,
            |s: &Step<4, I::Dense>| {
                max_err = max_err.max(kepler_err(e, s.t1, &s.x1));
            },
        )
        .unwrap();
        let st = integ.stats();
        #[allow(clippy::cast_precision_loss)]
        let steps = st.accepted as f64;
        eprintln!(
            "{name} e=0.6 3 periods tol {tol:.0e}: max err {max_err:.3e} ({:.0} tol; SciPy {scipy_err:.3e}), {} steps (SciPy {scipy_steps}), {} rejected, {} evals",
            max_err / tol,
            st.accepted,
            st.rejected,
            st.evaluations
        );
        assert!(
            max_err < GLOBAL_ERR_FACTOR * tol,
            "{name} tol {tol}: err {max_err}"
        );
        assert!(
            max_err < SCIPY_ERR_FACTOR * scipy_err,
            "{name} tol {tol}: err {max_err} vs SciPy {scipy_err}"
        );
        assert!(
            steps < SCIPY_STEPS_FACTOR * scipy_steps && steps > scipy_steps / SCIPY_STEPS_FACTOR,
            "{name} tol {tol}: {steps} steps vs SciPy {scipy_steps}"
        );
        errs.push(max_err);
    }
    let gained = (errs[0] / errs[3]).log10();
    assert!(
        gained > MIN_DECADES_GAINED,
        "{name}: gained {gained} decades"
    );
}

#[test]
fn val_dopri5_kepler_e06_meets_tolerance() {
    tolerance_sweep("DP5", "RK45", |tol| {
        Dopri5::new(AdaptiveSettings::uniform(tol, tol)).unwrap()
    });
}

#[test]
fn val_dop853_kepler_e06_meets_tolerance() {
    tolerance_sweep("DOP853", "DOP853", |tol| {
        Dop853::new(AdaptiveSettings::uniform(tol, tol)).unwrap()
    });
}

/// Energy drift and state error of the harmonic oscillator over 20 periods, as a multiple of
/// tol (global errors; measured ≤ 40 × tol for DP5, ≤ 8 × tol for DOP853).
const ENERGY_ERR_FACTOR: f64 = 200.0;

#[test]
fn val_harmonic_oscillator_energy() {
    let x0 = Vector2::new(1.0, 0.0);
    let t1 = 20.0 * 2.0 * PI;
    let mk = || FnSystem(|_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -x[0]));
    for tol in [1e-6, 1e-9, 1e-12] {
        let set = AdaptiveSettings::uniform(tol, tol);
        let x_dp = run(&mut Dopri5::new(set).unwrap(), &mut mk(), &x0, 0.0, t1);
        let x_d8 = run(&mut Dop853::new(set).unwrap(), &mut mk(), &x0, 0.0, t1);
        for (name, x) in [("DP5", x_dp), ("DOP853", x_d8)] {
            let de = (0.5 * x.norm_squared() - 0.5).abs();
            let dx = (x - x0).amax();
            eprintln!("{name} oscillator tol {tol:.0e}: energy err {de:.3e}, state err {dx:.3e}");
            assert!(de < ENERGY_ERR_FACTOR * tol, "{name} tol {tol}: {de}");
            assert!(dx < ENERGY_ERR_FACTOR * tol, "{name} tol {tol}: {dx}");
        }
    }
}

/// Per-component tolerances: a loose tolerance on one component must not spoil another's
/// tight one. Errors of the tight component stay within [`ENERGY_ERR_FACTOR`] × its tol
/// (a non-chaotic oscillator, as above), and the loose component alone needs far fewer steps.
#[test]
fn val_per_component_tolerances() {
    // Components 0,1: fast oscillator (ω = 3); 2,3: slow oscillator (ω = 0.5).
    let mk = || {
        FnSystem(|_t: f64, x: &Vector4<f64>| Vector4::new(x[1], -9.0 * x[0], x[3], -0.25 * x[2]))
    };
    let x0 = Vector4::new(1.0, 0.0, 1.0, 0.0);
    let t1: f64 = 10.0;
    let exact = Vector4::new(
        (3.0 * t1).cos(),
        -3.0 * (3.0 * t1).sin(),
        (0.5 * t1).cos(),
        -0.5 * (0.5 * t1).sin(),
    );
    let tight = 1e-11;
    let loose = 1e-3;
    let run_tol = |atol: Vector4<f64>| {
        let mut dp = Dopri5::new(AdaptiveSettings::new(atol, atol)).unwrap();
        let x = run(&mut dp, &mut mk(), &x0, 0.0, t1);
        (x - exact, dp.stats().accepted)
    };
    // Tight on the slow oscillator only.
    let (err, steps_mixed) = run_tol(Vector4::new(loose, loose, tight, tight));
    let (_, steps_loose) = run_tol(Vector4::repeat(loose));
    eprintln!(
        "per-component: slow err {:.3e}, steps mixed {steps_mixed}, loose {steps_loose}",
        err[2].abs().max(err[3].abs())
    );
    assert!(err[2].abs().max(err[3].abs()) < ENERGY_ERR_FACTOR * tight);
    assert!(steps_mixed > 5 * steps_loose);
}

// ---------------------------------------------------------------------------------------------
// Dense output
// ---------------------------------------------------------------------------------------------

/// Observed interpolation orders within this of nominal (single steps from the exact state,
/// max over interior points; see [`ORDER_SLACK`]).
const DENSE_ORDER_SLACK: f64 = 0.45;

/// Local error of the dense output over one step of size h from the exact state: max over
/// θ ∈ {0.1, …, 0.9} of |dense(t0 + θh) − exact|.
fn dense_local_err<I: Integrator<4>>(mut integ: I, e: f64, t0: f64, h: f64) -> f64 {
    let x0 = kepler_exact(e, t0);
    let step = integ.step(&mut kepler(), t0, &x0, t0 + h).unwrap();
    assert!((step.t1 - (t0 + h)).abs() < 1e-15);
    (1..10)
        .map(|k| {
            let t = t0 + h * f64::from(k) / 10.0;
            kepler_err(e, t, &step.dense.eval(t))
        })
        .fold(0.0, f64::max)
}

#[test]
fn val_dense_output_orders() {
    // Local interpolation error O(h^(p+1)) for an order-p interpolant: Hermite p = 3,
    // DP5 p = 4, DOP853 p = 7. Near periapsis of e = 0.3 (nonlinear, all derivatives non-zero).
    let e = 0.3;
    let t0 = 0.2;
    let cases: [(&str, usize, f64, f64); 3] = [
        ("RK4 Hermite", 3, 0.2, 0.1),
        ("DP5", 4, 0.2, 0.1),
        ("DOP853", 7, 0.4, 0.2),
    ];
    for (name, p, h1, h2) in cases {
        let (e1, e2) = match name {
            "RK4 Hermite" => (
                dense_local_err(Rk4::new(h1).unwrap(), e, t0, h1),
                dense_local_err(Rk4::new(h2).unwrap(), e, t0, h2),
            ),
            "DP5" => (
                dense_local_err(Dopri5::new(fixed(h1)).unwrap(), e, t0, h1),
                dense_local_err(Dopri5::new(fixed(h2)).unwrap(), e, t0, h2),
            ),
            _ => (
                dense_local_err(Dop853::new(fixed(h1)).unwrap(), e, t0, h1),
                dense_local_err(Dop853::new(fixed(h2)).unwrap(), e, t0, h2),
            ),
        };
        #[allow(clippy::cast_precision_loss)]
        let expected = (p + 1) as f64;
        let q = order(e1, e2);
        eprintln!(
            "{name} dense: err {e1:.3e} -> {e2:.3e}, local order {q:.2} (expected {expected})"
        );
        assert!((q - expected).abs() < DENSE_ORDER_SLACK, "{name}: {q}");
    }
}

/// Interior dense-output error over an adaptive run, relative to the largest error at the step
/// ends. At tight tolerances the interpolant's local error is negligible against the global
/// error (ratio → 1); at loose ones DOP853 takes ~17 steps per orbit and its 7th-order
/// interpolant on 8th-order steps can be several times the step-end error (measured 5.8 at
/// tol 1e-6; SciPy's DOP853 1.7, with a 15× larger step-end error). DP5 and RK4: ≈ 1.
const INTERIOR_VS_ENDS: f64 = 10.0;

fn interior_vs_ends<I: Integrator<4>>(name: &str, mut integ: I) {
    let e = 0.6;
    let x0 = kepler_exact(e, 0.0);
    let (mut ends, mut interior): (f64, f64) = (0.0, 0.0);
    integrate(
        &mut integ,
        &mut kepler(),
        0.0,
        &x0,
        2.0 * PI,
        |s: &Step<4, I::Dense>| {
            ends = ends.max(kepler_err(e, s.t1, &s.x1));
            for k in 1..8 {
                let t = s.t0 + s.h * f64::from(k) / 8.0;
                interior = interior.max(kepler_err(e, t, &s.dense.eval(t)));
            }
        },
    )
    .unwrap();
    eprintln!("{name} e=0.6 one period: interior dense err {interior:.3e}, step ends {ends:.3e}");
    assert!(interior < INTERIOR_VS_ENDS * ends, "{name}");
}

#[test]
fn val_dense_output_adaptive_interior() {
    for tol in [1e-6, 1e-9] {
        let set = AdaptiveSettings::uniform(tol, tol);
        interior_vs_ends("DP5", Dopri5::new(set).unwrap());
        interior_vs_ends("DOP853", Dop853::new(set).unwrap());
    }
    interior_vs_ends("RK4", Rk4::new(2.0 * PI / 2000.0).unwrap());
}

// ---------------------------------------------------------------------------------------------
// Events
// ---------------------------------------------------------------------------------------------

const G0: f64 = 9.806_65;
/// Required accuracy of located event times (brief: < 1e-10 s). The dense outputs reproduce
/// the quadratic trajectory of y'' = −g exactly, so only the root finder's tolerance
/// (default 1e-12 s) and round-off remain.
const EVENT_TIME_TOL: f64 = 1e-10;

fn falling() -> FnSystem<impl FnMut(f64, &Vector2<f64>) -> Vector2<f64>> {
    FnSystem(|_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -G0))
}

fn all_integrators_event(
    x0: Vector2<f64>,
    dir: Direction,
    level: f64,
) -> [(&'static str, Outcome<2, 1>); 3] {
    let mut g = move |_t: f64, x: &Vector2<f64>, out: &mut [f64; 1]| out[0] = x[0] - level;
    let set = AdaptiveSettings::uniform(1e-8, 1e-8);
    let t1 = 100.0;
    let mut ev = EventDetector::new([dir]);
    let rk = integrate_to_event(
        &mut Rk4::new(0.37).unwrap(),
        &mut falling(),
        &mut ev,
        &mut g,
        0.0,
        &x0,
        t1,
    )
    .unwrap();
    let mut ev = EventDetector::new([dir]);
    let dp = integrate_to_event(
        &mut Dopri5::new(set).unwrap(),
        &mut falling(),
        &mut ev,
        &mut g,
        0.0,
        &x0,
        t1,
    )
    .unwrap();
    let mut ev = EventDetector::new([dir]);
    let d8 = integrate_to_event(
        &mut Dop853::new(set).unwrap(),
        &mut falling(),
        &mut ev,
        &mut g,
        0.0,
        &x0,
        t1,
    )
    .unwrap();
    [("RK4", rk), ("DP5", dp), ("DOP853", d8)]
}

fn hit_time(o: &Outcome<2, 1>) -> (f64, Crossing, Vector2<f64>) {
    match o {
        Outcome::Event(h) => (h.t, h.crossing, h.x),
        Outcome::Reached { .. } => panic!("no event"),
    }
}

#[test]
fn val_event_falling_body_impact_time() {
    let h0 = 100.0;
    let t_exact = (2.0 * h0 / G0).sqrt();
    for (name, o) in all_integrators_event(Vector2::new(h0, 0.0), Direction::Falling, 0.0) {
        let (t, c, x) = hit_time(&o);
        eprintln!(
            "{name} impact: t = {t:.15} s, exact {t_exact:.15}, diff {:.2e}",
            t - t_exact
        );
        assert!((t - t_exact).abs() < EVENT_TIME_TOL, "{name}");
        assert_eq!(c, Crossing::Falling);
        // Reported on the post-crossing side (or at the root).
        assert!(x[0] <= 0.0, "{name}: y = {}", x[0]);
        assert!((x[1] + G0 * t_exact).abs() < 1e-9);
    }
}

#[test]
fn val_event_direction_filter() {
    // Thrown up from y = 10 m at 20 m/s: y = 15 m is crossed rising, then falling.
    let (y0, v0, level) = (10.0, 20.0, 15.0);
    let disc = (v0 * v0 - 2.0 * G0 * (level - y0)).sqrt();
    let t_up = (v0 - disc) / G0;
    let t_down = (v0 + disc) / G0;
    let x0 = Vector2::new(y0, v0);
    for (dir, t_exact, want) in [
        (Direction::Rising, t_up, Crossing::Rising),
        (Direction::Falling, t_down, Crossing::Falling),
        (Direction::Either, t_up, Crossing::Rising),
    ] {
        for (name, o) in all_integrators_event(x0, dir, level) {
            let (t, c, _) = hit_time(&o);
            assert_eq!(c, want, "{name} {dir:?}");
            assert!(
                (t - t_exact).abs() < EVENT_TIME_TOL,
                "{name} {dir:?}: {t} vs {t_exact}"
            );
        }
    }
}

#[test]
fn val_event_at_start_does_not_fire() {
    // Launched from the ground (y = 0, g = 0 at the start): the falling "impact" event must
    // fire at landing 2 v0 / g, not at t = 0.
    let v0 = 15.0;
    for (name, o) in all_integrators_event(Vector2::new(0.0, v0), Direction::Either, 0.0) {
        let (t, c, _) = hit_time(&o);
        assert_eq!(c, Crossing::Falling, "{name}");
        assert!((t - 2.0 * v0 / G0).abs() < EVENT_TIME_TOL, "{name}: {t}");
    }
}

#[test]
fn val_event_two_in_one_step_earliest_first() {
    // RK4 with a 1 s step from 100 m: y = 70 m (t = 2.4735 s) and y = 65 m (t = 2.6717 s)
    // fall in the same step [2, 3]. Listed out of time order to test the ordering.
    let x0 = Vector2::new(100.0, 0.0);
    let mut g = |_t: f64, x: &Vector2<f64>, out: &mut [f64; 2]| {
        out[0] = x[0] - 65.0;
        out[1] = x[0] - 70.0;
    };
    let t65 = (2.0 * 35.0 / G0).sqrt();
    let t70 = (2.0 * 30.0 / G0).sqrt();
    assert_eq!(t65.floor(), t70.floor(), "test premise: same 1 s step");
    let mut rk = Rk4::new(1.0).unwrap();
    let mut ev = EventDetector::new([Direction::Falling; 2]);
    let mut sys = falling();
    let mut t = 0.0;
    let mut x = x0;
    let mut hits = Vec::new();
    while t < 10.0 && hits.len() < 2 {
        let step = rk.step(&mut sys, t, &x, 10.0).unwrap();
        if let Some(hit) = ev.locate(&step, &mut g).unwrap() {
            hits.push((hit.index, hit.t, step.t0));
            t = hit.t;
            x = hit.x;
        } else {
            t = step.t1;
            x = step.x1;
        }
    }
    assert_eq!(hits.len(), 2);
    assert_eq!(hits[0].0, 1);
    assert!((hits[0].1 - t70).abs() < EVENT_TIME_TOL);
    assert_eq!(hits[1].0, 0);
    assert!((hits[1].1 - t65).abs() < EVENT_TIME_TOL);
    // The second event was found in the restarted step from the first.
    assert_eq!(hits[1].2, hits[0].1);
}

#[test]
fn val_event_interior_samples_see_double_crossing() {
    // Thrown up from 10 m at 20 m/s, RK4 with one 5 s step: y = 15 m is crossed rising
    // (t = 0.2900 s) and falling (t = 3.789 s) inside the first step. From the step ends alone
    // the signs agree (both below 15 m) and nothing fires; 4 interior samples of the dense
    // output resolve both crossings, in time order.
    let (y0, v0, level) = (10.0, 20.0, 15.0);
    let disc = (v0 * v0 - 2.0 * G0 * (level - y0)).sqrt();
    let t_up = (v0 - disc) / G0;
    let t_down = (v0 + disc) / G0;
    let x0 = Vector2::new(y0, v0);
    let mut g = |_t: f64, x: &Vector2<f64>, out: &mut [f64; 1]| out[0] = x[0] - level;
    let mut rk = Rk4::new(5.0).unwrap();
    let mut sys = falling();
    let step = rk.step(&mut sys, 0.0, &x0, 5.0).unwrap();
    let mut plain = EventDetector::new([Direction::Either]);
    assert!(plain.locate(&step, &mut g).unwrap().is_none());
    let mut sampled = EventDetector::new([Direction::Either]).with_samples(4);
    let hit = sampled.locate(&step, &mut g).unwrap().unwrap();
    assert_eq!(hit.crossing, Crossing::Rising);
    assert!((hit.t - t_up).abs() < EVENT_TIME_TOL, "{}", hit.t);
    let step = rk.step(&mut sys, hit.t, &hit.x, 10.0).unwrap();
    let hit = sampled.locate(&step, &mut g).unwrap().unwrap();
    assert_eq!(hit.crossing, Crossing::Falling);
    assert!((hit.t - t_down).abs() < EVENT_TIME_TOL, "{}", hit.t);
}

#[test]
fn val_event_simultaneous_flags() {
    let x0 = Vector2::new(20.0, 0.0);
    let mut g = |_t: f64, x: &Vector2<f64>, out: &mut [f64; 3]| {
        out[0] = x[0] - 5.0;
        out[1] = 5.0 - x[0]; // same surface, rising
        out[2] = x[0] - 1.0; // later
    };
    let mut ev = EventDetector::new([Direction::Either; 3]);
    let o = integrate_to_event(
        &mut Dopri5::new(AdaptiveSettings::uniform(1e-9, 1e-9)).unwrap(),
        &mut falling(),
        &mut ev,
        &mut g,
        0.0,
        &x0,
        10.0,
    )
    .unwrap();
    let Outcome::Event(hit) = o else { panic!() };
    assert_eq!(hit.simultaneous, [true, true, false]);
    assert!((hit.t - (2.0 * 15.0 / G0).sqrt()).abs() < EVENT_TIME_TOL);
}

#[test]
fn val_bouncing_ball_restart_no_retrigger() {
    // Dropped from h = 10 m, restitution 0.8: impacts at t1 = √(2h/g) and then every
    // 2 v_k / g with v_k = 0.8^k √(2 g h). `Either` direction: an immediate re-trigger right
    // after the velocity reversal (state up to the time tolerance below ground) would show as
    // a rising hit or a wrong time.
    let (h, restitution) = (10.0, 0.8_f64);
    let v_impact = (2.0 * G0 * h).sqrt();
    let mut expected = vec![(2.0 * h / G0).sqrt()];
    for k in 1..6 {
        let vk = restitution.powi(k) * v_impact;
        expected.push(expected[expected.len() - 1] + 2.0 * vk / G0);
    }
    let mut g = |_t: f64, x: &Vector2<f64>, out: &mut [f64; 1]| out[0] = x[0];
    for name in ["RK4", "DP5", "DOP853"] {
        let mut ev = EventDetector::new([Direction::Either]);
        let mut sys = falling();
        let mut rk = Rk4::new(0.05).unwrap();
        let set = AdaptiveSettings::uniform(1e-10, 1e-10);
        let mut dp = Dopri5::new(set).unwrap();
        let mut d8 = Dop853::new(set).unwrap();
        let mut t = 0.0;
        let mut x = Vector2::new(h, 0.0);
        let mut hits = Vec::new();
        while hits.len() < expected.len() {
            let o = match name {
                "RK4" => integrate_to_event(&mut rk, &mut sys, &mut ev, &mut g, t, &x, 20.0),
                "DP5" => integrate_to_event(&mut dp, &mut sys, &mut ev, &mut g, t, &x, 20.0),
                _ => integrate_to_event(&mut d8, &mut sys, &mut ev, &mut g, t, &x, 20.0),
            }
            .unwrap();
            let Outcome::Event(hit) = o else {
                panic!("{name}: no impact")
            };
            assert_eq!(
                hit.crossing,
                Crossing::Falling,
                "{name}: re-triggered at {}",
                hit.t
            );
            hits.push(hit.t);
            t = hit.t;
            x = Vector2::new(hit.x[0], -restitution * hit.x[1]);
        }
        for (k, (got, want)) in hits.iter().zip(&expected).enumerate() {
            eprintln!(
                "{name} bounce {k}: {got:.12} vs {want:.12} ({:.1e})",
                got - want
            );
            // Velocity after each bounce is the interpolated one: dense output is exact for
            // the parabola, so errors stay at the root tolerance, accumulated over bounces.
            assert!(
                (got - want).abs() < 10.0 * EVENT_TIME_TOL,
                "{name} bounce {k}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Failure statuses
// ---------------------------------------------------------------------------------------------

#[derive(Debug, thiserror::Error)]
#[error("table out of range at t = {0}")]
struct TableError(f64);

/// A model failing after `t_fail` (table out of range) or returning NaN after `t_nan`.
struct Failing {
    t_fail: f64,
    t_nan: f64,
}

impl OdeSystem<2> for Failing {
    type Error = TableError;
    fn derivative(&mut self, t: f64, x: &Vector2<f64>) -> Result<Vector2<f64>, TableError> {
        if t > self.t_fail {
            return Err(TableError(t));
        }
        let v = if t > self.t_nan { f64::NAN } else { -x[0] };
        Ok(Vector2::new(x[1], v))
    }
}

fn check_failure<I: Integrator<2>>(
    mut integ: I,
    sys: &mut Failing,
    t_bad: f64,
) -> IntegrateError<TableError, 2> {
    let x0 = Vector2::new(1.0, 0.0);
    let mut last = (0.0, x0);
    let err = integrate(&mut integ, sys, 0.0, &x0, 10.0, |s| last = (s.t1, s.x1)).unwrap_err();
    let (t, x) = match &err {
        IntegrateError::Model {
            t,
            x,
            t_eval,
            source,
        } => {
            assert!(*t_eval > t_bad && source.0 == *t_eval);
            (*t, **x)
        }
        IntegrateError::NonFinite {
            t,
            x,
            t_eval,
            kind,
            component,
        } => {
            assert_eq!(*kind, NonFiniteKind::Derivative);
            assert_eq!(*component, 1);
            assert!(*t_eval > t_bad);
            (*t, **x)
        }
        other => panic!("unexpected {other:?}"),
    };
    // The status carries the last accepted time and state, which is the last step's end.
    assert_eq!(err.last_accepted(), Some((t, &x)));
    assert_eq!(t, last.0);
    assert_eq!(x, last.1);
    assert!(t <= t_bad && x.iter().all(|v| v.is_finite()));
    err
}

#[test]
fn val_nan_and_model_error_statuses() {
    let set = AdaptiveSettings::uniform(1e-8, 1e-8);
    for t_nan in [0.0, 1.0] {
        let mk = || Failing {
            t_fail: f64::INFINITY,
            t_nan,
        };
        let e = check_failure(Rk4::new(0.1).unwrap(), &mut mk(), t_nan);
        assert!(matches!(e, IntegrateError::NonFinite { .. }));
        check_failure(Dopri5::new(set).unwrap(), &mut mk(), t_nan);
        check_failure(Dop853::new(set).unwrap(), &mut mk(), t_nan);
    }
    let mk = || Failing {
        t_fail: 2.5,
        t_nan: f64::INFINITY,
    };
    let e = check_failure(Rk4::new(0.1).unwrap(), &mut mk(), 2.5);
    assert!(matches!(e, IntegrateError::Model { .. }));
    assert!(e.to_string().contains("table out of range"));
    check_failure(Dopri5::new(set).unwrap(), &mut mk(), 2.5);
    check_failure(Dop853::new(set).unwrap(), &mut mk(), 2.5);
}

#[test]
fn val_step_size_underflow_status() {
    // y' = y², y(0) = 1 blows up at t = 1: the controller shrinks h below h_min.
    let mut sys = FnSystem(|_t: f64, y: &SVector<f64, 1>| SVector::<f64, 1>::new(y[0] * y[0]));
    let mut set = AdaptiveSettings::uniform(1e-8, 1e-8);
    set.h_min = 1e-8;
    let x0 = SVector::<f64, 1>::new(1.0);
    let mut dp = Dopri5::new(set).unwrap();
    let err = integrate(&mut dp, &mut sys, 0.0, &x0, 2.0, |_| {}).unwrap_err();
    let IntegrateError::StepTooSmall { t, x, h, h_min } = err else {
        panic!("{err:?}")
    };
    eprintln!("underflow at t = {t}, y = {:.3e}, h = {h:.3e}", x[0]);
    assert!(t < 1.0 && t > 1.0 - 1e-5, "{t}");
    assert!(h < h_min && h_min == 1e-8);
    // y = 1/(1−t) at the last accepted point; the relative error grows like y near the
    // blow-up (the problem's condition), so only 5 % is asked at y ≈ 10⁶.
    assert!((x[0] * (1.0 - t) - 1.0).abs() < 5e-2);
    // Same with the round-off floor only (h_min = 0) for DOP853.
    let mut d8 = Dop853::new(AdaptiveSettings::uniform(1e-8, 1e-8)).unwrap();
    let err = integrate(&mut d8, &mut sys, 0.0, &x0, 2.0, |_| {}).unwrap_err();
    assert!(
        matches!(err, IntegrateError::StepTooSmall { t, .. } if (t - 1.0).abs() < 1e-6),
        "{err:?}"
    );
}

#[test]
fn val_max_steps_status() {
    let mut set = AdaptiveSettings::uniform(1e-10, 1e-10);
    set.max_steps = 20;
    let x0 = kepler_exact(0.6, 0.0);
    let mut dp = Dopri5::new(set).unwrap();
    let err = integrate(&mut dp, &mut kepler(), 0.0, &x0, 100.0, |_| {}).unwrap_err();
    assert!(
        matches!(err, IntegrateError::MaxSteps { max_steps: 20, .. }),
        "{err:?}"
    );
    let st = dp.stats();
    assert_eq!(st.accepted + st.rejected, 20);
}

#[test]
fn val_bad_settings_rejected() {
    let bad_tol =
        |atol: f64, rtol: f64| Dopri5::<2>::new(AdaptiveSettings::uniform(atol, rtol)).err();
    assert!(matches!(
        bad_tol(-1e-6, 1e-6),
        Some(SettingsError::Tolerance { which: "atol", .. })
    ));
    assert!(matches!(
        bad_tol(1e-6, f64::NAN),
        Some(SettingsError::Tolerance { which: "rtol", .. })
    ));
    assert!(matches!(
        bad_tol(f64::INFINITY, 1e-6),
        Some(SettingsError::Tolerance { .. })
    ));
    assert!(matches!(
        bad_tol(0.0, 0.0),
        Some(SettingsError::Tolerance { .. })
    ));
    assert!(bad_tol(0.0, 1e-6).is_none());
    // One bad component among good ones, named by index.
    let mut set = AdaptiveSettings::<3>::uniform(1e-6, 1e-6);
    set.rtol[2] = -1.0;
    assert!(matches!(
        Dop853::new(set).err(),
        Some(SettingsError::Tolerance {
            which: "rtol",
            component: 2,
            ..
        })
    ));
    let with = |f: fn(&mut AdaptiveSettings<2>)| {
        let mut s = AdaptiveSettings::uniform(1e-6, 1e-6);
        f(&mut s);
        Dopri5::new(s).err()
    };
    for (name, f) in [
        (
            "h_min",
            (|s: &mut AdaptiveSettings<2>| s.h_min = -1.0) as fn(&mut AdaptiveSettings<2>),
        ),
        ("h_min", |s| {
            s.h_max = 1.0;
            s.h_min = 2.0;
        }),
        ("h_max", |s| s.h_max = 0.0),
        ("h_init", |s| s.h_init = Some(f64::NAN)),
        ("safety", |s| s.safety = 1.5),
        ("fac_min", |s| s.fac_min = 0.0),
        ("fac_max", |s| s.fac_max = 0.5),
        ("beta", |s| s.beta = -0.1),
        ("max_steps", |s| s.max_steps = 0),
    ] {
        assert!(
            matches!(with(f), Some(SettingsError::Parameter { name: n, .. }) if n == name),
            "{name}"
        );
    }
    assert!(Rk4::<2>::new(0.0).is_err());
    assert!(Rk4::<2>::new(f64::NAN).is_err());
    assert!(
        EventDetector::<2, 1>::new([Direction::Either])
            .with_time_tol(0.0)
            .is_err()
    );
    assert!(
        EventDetector::<2, 1>::new([Direction::Either])
            .with_rearm_time(-1.0)
            .is_err()
    );
}

#[test]
fn val_invalid_request_status() {
    let mut rk = Rk4::new(0.1).unwrap();
    let x = Vector2::new(1.0, 0.0);
    assert!(matches!(
        rk.step(&mut falling(), 1.0, &x, 1.0),
        Err(IntegrateError::InvalidRequest { .. })
    ));
    assert!(matches!(
        rk.step(&mut falling(), 0.0, &Vector2::new(f64::NAN, 0.0), 1.0),
        Err(IntegrateError::InvalidRequest { .. })
    ));
}

// ---------------------------------------------------------------------------------------------
// Statistics, FSAL reuse, no allocation
// ---------------------------------------------------------------------------------------------

#[test]
fn val_evaluation_counts_fsal() {
    let x0 = kepler_exact(0.9, 0.0);
    let t1 = 2.0 * PI;
    let set = AdaptiveSettings::uniform(1e-6, 1e-6);
    let mut rk = Rk4::new(0.01).unwrap();
    run(&mut rk, &mut kepler(), &x0, 0.0, t1);
    let s = rk.stats();
    // 1 initial + 4 per step (the end derivative is the next first stage).
    assert_eq!(s.evaluations, 1 + 4 * s.accepted);
    let mut dp = Dopri5::new(set).unwrap();
    run(&mut dp, &mut kepler(), &x0, 0.0, t1);
    let s = dp.stats();
    assert!(s.rejected > 0, "e = 0.9 should provoke rejections");
    // f(t0) + HINIT's one evaluation + 6 per attempt (FSAL).
    assert_eq!(s.evaluations, 2 + 6 * (s.accepted + s.rejected));
    let mut d8 = Dop853::new(set).unwrap();
    run(&mut d8, &mut kepler(), &x0, 0.0, t1);
    let s = d8.stats();
    // f(t0) + HINIT + 11 per attempt + (f(t1) + 3 dense stages) per accepted step.
    assert_eq!(
        s.evaluations,
        2 + 11 * (s.accepted + s.rejected) + 4 * s.accepted
    );
    eprintln!(
        "Kepler e=0.9, tol 1e-6, one period: DOP853 {s:?}, DP5 {:?}",
        dp.stats()
    );
}

#[test]
fn val_restart_with_changed_state_reevaluates() {
    let mut rk = Rk4::new(0.1).unwrap();
    let mut sys = falling();
    let x0 = Vector2::new(1.0, 0.0);
    let s1 = rk.step(&mut sys, 0.0, &x0, 1.0).unwrap();
    let n1 = rk.stats().evaluations;
    // Continue from the same state: first stage reused.
    let s2 = rk.step(&mut sys, s1.t1, &s1.x1, 1.0).unwrap();
    assert_eq!(rk.stats().evaluations, n1 + 4);
    // Jump the state (an action): re-evaluated.
    rk.step(&mut sys, s2.t1, &Vector2::new(s2.x1[0], 5.0), 1.0)
        .unwrap();
    assert_eq!(rk.stats().evaluations, n1 + 9);
}

#[allow(unsafe_code)]
mod alloc_counter {
    //! A global allocator counting allocations per thread (tests run on several threads).
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    thread_local! {
        static COUNT: Cell<u64> = const { Cell::new(0) };
    }

    pub struct Counting;

    // SAFETY: forwards to the system allocator unchanged; only counts.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
            COUNT.with(|c| c.set(c.get() + 1));
            // SAFETY: same contract as the caller's.
            unsafe { System.alloc(layout) }
        }
        unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
            // SAFETY: same contract as the caller's.
            unsafe { System.dealloc(ptr, layout) }
        }
    }

    pub fn count() -> u64 {
        COUNT.with(Cell::get)
    }
}

#[global_allocator]
static ALLOC: alloc_counter::Counting = alloc_counter::Counting;

#[test]
fn val_no_allocation_per_step() {
    let x0 = kepler_exact(0.6, 0.0);
    let set = AdaptiveSettings::uniform(1e-10, 1e-10);
    let mut g = |_t: f64, x: &Vector4<f64>, out: &mut [f64; 2]| {
        out[0] = x[1]; // crossing the x axis (twice per period)
        out[1] = x[0] - 0.25;
    };
    let mut rk = Rk4::new(0.01).unwrap();
    let mut dp = Dopri5::new(set).unwrap();
    let mut d8 = Dop853::new(set).unwrap();
    let mut ev = EventDetector::new([Direction::Either; 2]);
    let mut sys = kepler();
    const T_END_ALLOC: f64 = 3.5 * PI;
    let before = alloc_counter::count();
    let mut hits = 0;
    for integ in 0..3 {
        let (mut t, mut x) = (0.0, x0);
        while t < T_END_ALLOC {
            let step = match integ {
                0 => rk
                    .step(&mut sys, t, &x, T_END_ALLOC)
                    .map(|s| (s.t1, s.x1, ev.locate(&s, &mut g))),
                1 => dp
                    .step(&mut sys, t, &x, T_END_ALLOC)
                    .map(|s| (s.t1, s.x1, ev.locate(&s, &mut g))),
                _ => d8
                    .step(&mut sys, t, &x, T_END_ALLOC)
                    .map(|s| (s.t1, s.x1, ev.locate(&s, &mut g))),
            };
            let Ok((t1, x1, hit)) = step else { panic!() };
            match hit {
                Ok(Some(h)) => {
                    hits += 1;
                    (t, x) = (h.t, h.x);
                }
                Ok(None) => (t, x) = (t1, x1),
                Err(_) => panic!(),
            }
        }
        ev.reset();
    }
    let allocs = alloc_counter::count() - before;
    // 1.75 periods: 3 x-axis crossings (t = π, 2π, 3π) + 3 crossings of x = 0.25 per integrator.
    assert_eq!(hits, 3 * 6);
    assert_eq!(allocs, 0, "{allocs} allocations in the stepping loop");
}

#[test]
fn val_event_off_slot_is_never_examined() {
    // Falling from 100 m: slot 0 (y = 50 m, crossed at t = 3.193 s) is off, slot 1 (impact)
    // falls: only the impact fires, at the exact time; with slot 0 on it fires first.
    let x0 = Vector2::new(100.0, 0.0);
    let mut g = |_t: f64, x: &Vector2<f64>, out: &mut [f64; 2]| {
        out[0] = x[0] - 50.0;
        out[1] = x[0];
    };
    let t50 = (2.0 * 50.0 / G0).sqrt();
    let t_impact = (2.0 * 100.0 / G0).sqrt();
    for (dirs, index, t_exact) in [
        ([Direction::Off, Direction::Falling], 1, t_impact),
        ([Direction::Falling, Direction::Falling], 0, t50),
    ] {
        let mut ev = EventDetector::new(dirs);
        let o = integrate_to_event(
            &mut Rk4::new(0.37).unwrap(),
            &mut falling(),
            &mut ev,
            &mut g,
            0.0,
            &x0,
            100.0,
        )
        .unwrap();
        let Outcome::Event(hit) = o else {
            panic!("no event with {dirs:?}")
        };
        assert_eq!(hit.index, index, "{dirs:?}");
        assert!(
            (hit.t - t_exact).abs() < EVENT_TIME_TOL,
            "{dirs:?}: {}",
            hit.t
        );
    }
}

#[test]
fn val_event_refresh_stores_the_values_at_the_changed_state() {
    // After a step, the state at its end is changed without a discontinuity (as a quaternion
    // renormalization would): `refresh` evaluates g there once, and the next `locate` from that
    // state reuses it (one evaluation, at the new step's end) and answers as without it.
    let level = 50.0;
    let calls = std::cell::Cell::new(0_usize);
    let mut g = |_t: f64, x: &Vector2<f64>, out: &mut [f64; 1]| {
        calls.set(calls.get() + 1);
        out[0] = x[0] - level;
    };
    let mut rk = Rk4::new(0.5).unwrap();
    let mut sys = falling();
    let mut answers = Vec::new();
    for use_refresh in [false, true] {
        let mut ev = EventDetector::new([Direction::Falling]);
        let s1 = rk
            .step(&mut sys, 0.0, &Vector2::new(100.0, 0.0), 10.0)
            .unwrap();
        assert!(ev.locate(&s1, &mut g).unwrap().is_none());
        // Changed: 1 mm higher (still above the level, so no crossing is hidden).
        let x_changed = s1.x1 + Vector2::new(1e-3, 0.0);
        if use_refresh {
            ev.refresh(s1.t1, &x_changed, &mut g).unwrap();
        }
        let mut t = s1.t1;
        let mut x = x_changed;
        let before = calls.get();
        let s2 = rk.step(&mut sys, t, &x, 10.0).unwrap();
        assert!(ev.locate(&s2, &mut g).unwrap().is_none());
        let evaluations_in_locate = calls.get() - before;
        assert_eq!(evaluations_in_locate, if use_refresh { 1 } else { 2 });
        (t, x) = (s2.t1, s2.x1);
        // Fly on to the crossing: the same answer either way.
        loop {
            let s = rk.step(&mut sys, t, &x, 10.0).unwrap();
            if let Some(hit) = ev.locate(&s, &mut g).unwrap() {
                answers.push(hit.t);
                break;
            }
            (t, x) = (s.t1, s.x1);
        }
    }
    assert_eq!(answers[0].to_bits(), answers[1].to_bits());
}
