//! Validation of the fixed-step Adams methods (AB4, ABM4 PECE with RK4 start-up) against
//! analytic solutions and published coefficients.
//!
//! References:
//! - the Kepler two-body orbit (μ = 1, a = 1) from Kepler's equation, solved by Newton's method;
//! - `y' = −y + sin t`: `y = 1.5 e^{−t} + (sin t − cos t)/2`;
//! - the falling body `y'' = −g` (impact time `√(2h/g)`);
//! - the Adams–Bashforth and Adams–Moulton coefficients of Hairer, Nørsett & Wanner, *Solving
//!   ODEs I*, Tables III.1.1 and III.1.2;
//! - properties: convergence order 4 when halving h, the grid trajectory independent of the
//!   output requests, a continuous dense output, evaluation counts.

#![allow(clippy::unwrap_used, clippy::panic)]

use std::f64::consts::PI;

use lvsim::sim::integrate::{
    Adams, AdamsMethod, AdamsStep, DenseOutput, Direction, EventDetector, FnSystem, Integrator,
    OdeSystem, Outcome, Step, integrate, integrate_to_event, integrate_to_event_adams,
    integrated_weights,
};
use nalgebra::{SVector, Vector2, Vector4};

fn kepler_exact(e: f64, t: f64) -> Vector4<f64> {
    let mut ea = if e > 0.8 { PI } else { t };
    for _ in 0..50 {
        let d = (ea - e * ea.sin() - t) / (1.0 - e * ea.cos());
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

fn run<const N: usize, S: OdeSystem<N>>(
    integ: &mut Adams<N>,
    sys: &mut S,
    x0: &SVector<f64, N>,
    t1: f64,
) -> SVector<f64, N> {
    integrate(integ, sys, 0.0, x0, t1, |_| {}).unwrap()
}

/// Order 4 within ± 0.3 (the brief): at the steps used the errors are 4+ decades above
/// round-off and the start-up's RK4 error (also 4th order) only changes the constant.
const ORDER_SLACK: f64 = 0.3;

const METHODS: [(AdamsMethod, &str); 2] = [(AdamsMethod::Ab4, "AB4"), (AdamsMethod::Abm4, "ABM4")];

#[test]
fn val_adams_order_4_kepler() {
    let e = 0.1;
    let t1 = 2.0 * PI;
    let x0 = kepler_exact(e, 0.0);
    for (m, name) in METHODS {
        let errs: Vec<f64> = [400, 800, 1600]
            .iter()
            .map(|&n| {
                let mut a = Adams::new(m, t1 / f64::from(n)).unwrap();
                (run(&mut a, &mut kepler(), &x0, t1) - kepler_exact(e, t1)).amax()
            })
            .collect();
        for w in errs.windows(2) {
            let q = (w[0] / w[1]).log2();
            eprintln!(
                "{name} Kepler: err {:.3e} -> {:.3e}, order {q:.2}",
                w[0], w[1]
            );
            assert!((q - 4.0).abs() < ORDER_SLACK, "{name}: order {q}");
        }
    }
}

#[test]
fn val_adams_order_4_forced_decay() {
    let exact = |t: f64| 1.5 * (-t).exp() + 0.5 * (t.sin() - t.cos());
    let t1 = 5.0;
    let x0 = SVector::<f64, 1>::new(1.0);
    for (m, name) in METHODS {
        let errs: Vec<f64> = [80, 160, 320]
            .iter()
            .map(|&n| {
                let mut sys =
                    FnSystem(|t: f64, y: &SVector<f64, 1>| SVector::<f64, 1>::new(-y[0] + t.sin()));
                let mut a = Adams::new(m, t1 / f64::from(n)).unwrap();
                (run(&mut a, &mut sys, &x0, t1)[0] - exact(t1)).abs()
            })
            .collect();
        for w in errs.windows(2) {
            let q = (w[0] / w[1]).log2();
            eprintln!(
                "{name} y'=-y+sin t: err {:.3e} -> {:.3e}, order {q:.2}",
                w[0], w[1]
            );
            assert!((q - 4.0).abs() < ORDER_SLACK, "{name}: order {q}");
        }
    }
}

/// Round-off of the integrated Lagrange weights (a few dozen operations on values ≤ 10).
const WEIGHT_TOL: f64 = 1e-14;

#[test]
fn val_adams_weights_match_published_coefficients() {
    // HNW I Table III.1.1 (explicit Adams, k = 4) and III.1.2 (implicit Adams, k = 3).
    let ab = integrated_weights(&[0.0, -1.0, -2.0, -3.0], 1.0);
    let am = integrated_weights(&[1.0, 0.0, -1.0, -2.0], 1.0);
    for (w, c) in ab.iter().zip([55.0, -59.0, 37.0, -9.0]) {
        assert!((w - c / 24.0).abs() < WEIGHT_TOL, "AB4 {ab:?}");
    }
    for (w, c) in am.iter().zip([9.0, 19.0, -5.0, 1.0]) {
        assert!((w - c / 24.0).abs() < WEIGHT_TOL, "AM4 {am:?}");
    }
    // Consistency at any s: the weights integrate f ≡ 1 exactly (Σ b_j(s) = s).
    for k in 0..=10 {
        let s = f64::from(k) / 10.0;
        let sum: f64 = integrated_weights(&[0.0, -1.0, -2.0, -3.0], s).iter().sum();
        assert!((sum - s).abs() < WEIGHT_TOL);
    }
}

/// Continuity of the dense output between consecutive pieces: round-off of evaluating the
/// polynomial at s recomputed from t (states of size 1).
const CONTINUITY_TOL: f64 = 1e-13;

#[test]
fn val_adams_grid_independent_of_output_requests() {
    // Requests ending between grid points (sub-steps on the interpolant) must not change the
    // grid trajectory: the final state is bitwise that of the uninterrupted run. (During the
    // RK4 start-up, the first three steps, a shortened request restarts the start-up: the
    // requests begin after it.)
    let e = 0.3;
    let x0 = kepler_exact(e, 0.0);
    let h = 2.0 * PI / 500.0;
    for (m, name) in METHODS {
        let mut a = Adams::new(m, h).unwrap();
        let plain = run(&mut a, &mut kepler(), &x0, 2.0 * PI);
        let mut b = Adams::new(m, h).unwrap();
        let mut sys = kepler();
        let (mut t, mut x) = (0.0, x0);
        let mut prev_end: Option<(f64, Vector4<f64>)> = None;
        let mut jump: f64 = 0.0;
        // Output requests every 0.37 h after the start-up (never on the grid except by
        // accident), then 2π.
        let mut k = 1;
        while t < 2.0 * PI {
            let t_req = (3.0 * h + f64::from(k) * 0.37 * h).min(2.0 * PI);
            while t < t_req {
                let s = b.step(&mut sys, t, &x, t_req).unwrap();
                // The dense output is continuous from piece to piece.
                if let Some((tp, xp)) = prev_end {
                    assert_eq!(tp, s.t0);
                    jump = jump.max((s.dense.eval(s.t0) - xp).amax());
                }
                prev_end = Some((s.t1, s.dense.eval(s.t1)));
                (t, x) = (s.t1, s.x1);
            }
            k += 1;
        }
        eprintln!("{name}: max dense-output jump between pieces {jump:.2e}");
        assert!(jump < CONTINUITY_TOL, "{name}: jump {jump}");
        assert_eq!(
            x, plain,
            "{name}: the grid trajectory depends on the output requests"
        );
        let err = (x - kepler_exact(e, 2.0 * PI)).amax();
        eprintln!("{name}: error after one orbit {err:.2e}");
        // Sanity (not the subject here): 500 steps per orbit of e = 0.3.
        assert!(err < 1e-4, "{name}: {err}");
    }
}

/// Interior dense-output error relative to the step-end error over an orbit: the polynomial
/// interpolant's local error is O(h⁵), below the global O(h⁴) error, so the ratio stays near 1.
const INTERIOR_VS_ENDS: f64 = 1.5;

#[test]
fn val_adams_dense_output_interior_accuracy() {
    let e = 0.6;
    let x0 = kepler_exact(e, 0.0);
    for (m, name) in METHODS {
        let mut a = Adams::new(m, 2.0 * PI / 4000.0).unwrap();
        let (mut ends, mut interior): (f64, f64) = (0.0, 0.0);
        integrate(
            &mut a,
            &mut kepler(),
            0.0,
            &x0,
            2.0 * PI,
            |s: &Step<4, _>| {
                ends = ends.max((s.x1 - kepler_exact(e, s.t1)).amax());
                for k in 1..8 {
                    let t = s.t0 + s.h * f64::from(k) / 8.0;
                    let d: &lvsim::sim::integrate::AdamsDense<4> = &s.dense;
                    interior = interior.max((d.eval(t) - kepler_exact(e, t)).amax());
                }
            },
        )
        .unwrap();
        eprintln!("{name} e=0.6: interior dense err {interior:.3e}, step ends {ends:.3e}");
        assert!(interior < INTERIOR_VS_ENDS * ends, "{name}");
    }
}

/// Required accuracy of located event times: the polynomial dense output reproduces the
/// quadratic trajectory of y'' = −g exactly (f is linear in t), so only the root finder's
/// tolerance (1e-12 s) and round-off remain.
const EVENT_TIME_TOL: f64 = 1e-10;

#[test]
fn val_adams_event_falling_body() {
    const G0: f64 = 9.806_65;
    let h0 = 100.0;
    let t_exact = (2.0 * h0 / G0).sqrt();
    for (m, name) in METHODS {
        let mut sys = FnSystem(|_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -G0));
        let mut g = |_t: f64, x: &Vector2<f64>, out: &mut [f64; 1]| out[0] = x[0];
        let mut ev = EventDetector::new([Direction::Falling]);
        let o = integrate_to_event(
            &mut Adams::new(m, 0.37).unwrap(),
            &mut sys,
            &mut ev,
            &mut g,
            0.0,
            &Vector2::new(h0, 0.0),
            100.0,
        )
        .unwrap();
        let Outcome::Event(hit) = o else {
            panic!("{name}: no impact")
        };
        eprintln!(
            "{name} impact: t = {:.15} s, diff {:.2e}",
            hit.t,
            hit.t - t_exact
        );
        assert!((hit.t - t_exact).abs() < EVENT_TIME_TOL, "{name}");
    }
}

#[test]
fn val_adams_evaluation_counts() {
    // Start-up: f(t0) and three RK4 steps (4 evaluations each, the last for f at the step
    // end); then 1 (AB4) or 2 (ABM4) per step.
    let x0 = kepler_exact(0.1, 0.0);
    let n = 100_u64;
    for (m, per_step) in [(AdamsMethod::Ab4, 1), (AdamsMethod::Abm4, 2)] {
        let mut a = Adams::new(m, 0.01).unwrap();
        run(&mut a, &mut kepler(), &x0, 0.01 * n as f64);
        let st = a.stats();
        assert_eq!(st.accepted, n);
        assert_eq!(st.evaluations, 13 + per_step * (n - 3), "{m:?}");
    }
}

/// `step_lazy` + `last_grid_state` + `last_grid_dense` is `step`, bit for bit: the same ends,
/// statistics and dense output (sampled inside each step), through start-up, sub-steps
/// (requests ending between grid points), grid steps and a restart, for both methods.
/// (`step` itself is built on `step_lazy`, so this pins the lazy API, not the polynomial: the
/// dense output's values are checked against analytic solutions by
/// `val_adams_dense_output_interior_accuracy` and the grid/output independence tests above,
/// which fail when the ring order is wrong.)
#[test]
fn val_adams_lazy_step_is_bitwise_the_step() {
    let bits = |v: &Vector4<f64>| v.map(f64::to_bits);
    for (m, name) in METHODS {
        let (mut a, mut b) = (Adams::new(m, 0.05).unwrap(), Adams::new(m, 0.05).unwrap());
        let (mut sa, mut sb) = (kepler(), kepler());
        let x0 = kepler_exact(0.3, 0.0);
        let (mut t, mut x) = (0.0, x0);
        let mut grid_steps = 0;
        // Requests every 0.17 s (not a multiple of h: sub-steps; long enough for the RK4
        // start-up to finish) to t = 10.2 s, with a restart from a perturbed state at 6.8 s.
        for k in 1..=60 {
            if k == 40 {
                x[0] += 1e-3;
            }
            let t_req = f64::from(k) * 0.17;
            while t < t_req {
                let full = a.step(&mut sa, t, &x, t_req).unwrap();
                let lazy = match b.step_lazy(&mut sb, t, &x, t_req).unwrap() {
                    AdamsStep::Grid { t1 } => {
                        grid_steps += 1;
                        Step {
                            t0: t,
                            h: t1 - t,
                            t1,
                            x0: x,
                            x1: *b.last_grid_state(),
                            dense: b.last_grid_dense(),
                        }
                    }
                    AdamsStep::Full(s) => s,
                };
                assert_eq!(full.t1.to_bits(), lazy.t1.to_bits(), "{name} t1 at t = {t}");
                assert_eq!(bits(&full.x1), bits(&lazy.x1), "{name} x1 at t = {t}");
                for f in [0.0, 0.3, 0.71, 1.0] {
                    let tau = full.t0 + f * (full.t1 - full.t0);
                    assert_eq!(
                        bits(&full.dense.eval(tau)),
                        bits(&lazy.dense.eval(tau)),
                        "{name} dense at {tau}"
                    );
                }
                assert_eq!(a.stats(), b.stats(), "{name} stats");
                t = full.t1;
                x = full.x1;
            }
        }
        if m == AdamsMethod::Ab4 {
            assert!(grid_steps > 40, "{name}: only {grid_steps} lazy grid steps");
        } else {
            assert_eq!(grid_steps, 0, "{name}: ABM4 steps are always complete");
        }
    }
}

/// `integrate_to_event_adams` (lazy dense output, `EventDetector::quick`) gives bitwise the
/// outcome of `integrate_to_event` (dense output with every step): the falling body's impact
/// (an event inside a grid step) and a run that ends without an event.
#[test]
fn val_adams_lazy_event_loop_matches_generic() {
    const G0: f64 = 9.806_65;
    for (m, name) in METHODS {
        for t_end in [100.0, 3.0] {
            let mk = || FnSystem(|_t: f64, x: &Vector2<f64>| Vector2::new(x[1], -G0));
            let mut g = |_t: f64, x: &Vector2<f64>, out: &mut [f64; 2]| {
                out[0] = x[0];
                out[1] = x[0] - 1e9; // never crosses
            };
            let dirs = [Direction::Falling, Direction::Either];
            let (mut ea, mut eb) = (EventDetector::new(dirs), EventDetector::new(dirs));
            let x0 = Vector2::new(100.0, 0.0);
            let (mut ia, mut ib) = (Adams::new(m, 0.037).unwrap(), Adams::new(m, 0.037).unwrap());
            let oa =
                integrate_to_event(&mut ia, &mut mk(), &mut ea, &mut g, 0.0, &x0, t_end).unwrap();
            let ob = integrate_to_event_adams(&mut ib, &mut mk(), &mut eb, &mut g, 0.0, &x0, t_end)
                .unwrap();
            match (oa, ob) {
                (Outcome::Event(a), Outcome::Event(b)) => {
                    assert_eq!(a.t.to_bits(), b.t.to_bits(), "{name} event time");
                    assert_eq!(a.x.map(f64::to_bits), b.x.map(f64::to_bits), "{name}");
                    assert_eq!(a.index, b.index);
                    assert!(t_end > 10.0, "{name}: impact expected only in the long run");
                }
                (Outcome::Reached { t: ta, x: xa }, Outcome::Reached { t: tb, x: xb }) => {
                    assert_eq!(ta.to_bits(), tb.to_bits(), "{name}");
                    assert_eq!(xa.map(f64::to_bits), xb.map(f64::to_bits), "{name}");
                    assert!(t_end < 10.0, "{name}: the long run must hit the ground");
                }
                (a, b) => panic!("{name}: different outcomes {a:?} / {b:?}"),
            }
            assert_eq!(ia.stats(), ib.stats(), "{name} stats");
        }
    }
}
