//! The inertial state form (`states = "eci"`, [`StateForm::Eci`]) on the Delta III ascent:
//! the map to the simulator's state and back, its rates against the time derivative of the map
//! along the model's own rates, the transcription's exact derivatives against central
//! differences, and the optimum against CasADi's solution of the same transcription.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use std::path::Path;

use lvsim_trajopt::check::{DerivativeReport, check_derivatives};
use lvsim_trajopt::collocation::Method;
use lvsim_trajopt::model::PhaseModel;
use lvsim_trajopt::nlp::Nlp;
use lvsim_trajopt::ocp_file::{OcpCase, load_problem};
use lvsim_trajopt::solve::optimize;
use lvsim_trajopt::three_dof::{StateForm, form_state, model_state, state_from};
use lvsim_trajopt::transcription::{Mesh, Transcription};
use proptest::prelude::*;

const FILE: &str = "delta-iii-ascent-eci.toml";

fn load() -> OcpCase {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt")
        .join(FILE);
    load_problem(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Round trip ECI → (r_E, v_N) → ECI: a few rotations of O(1e7) m vectors and one geodetic
/// conversion, relative round-off ~1e-15 (measured ≤ 4e-9 m).
const ROUND_TRIP_POS_TOL_M: f64 = 1e-6;
/// Velocity round trip: O(1e4) m/s through the same rotations plus ω × r (O(500) m/s).
const ROUND_TRIP_VEL_TOL_M_S: f64 = 1e-8;
/// Central difference of the map along the model's rates, step h = 1e-2 s: truncation
/// h²/6 · |d³y/dt³| (≤ 1e-6 for the jerk of an ascent) plus round-off eps · 1e7 m / h
/// (≈ 2e-7); a wrong term (Coriolis, transport rate) is ≥ 1e-2.
const RATE_FD_TOL: f64 = 1e-5;
const RATE_FD_STEP_S: f64 = 1e-2;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// `model_state ∘ form_state` is the identity, and the ECI form's rates are the time
    /// derivative of `form_state(t, x(t))` along the simulator's `ẋ` (the chain rule of the
    /// change of variables, `StateForm::Eci`).
    #[test]
    fn val_eci_state_round_trip_and_rates(
        lat in -1.3f64..1.3, lon in -3.1f64..3.1, alt in 0.0f64..2.0e6,
        vn in -8.0e3f64..8.0e3, ve in -8.0e3f64..8.0e3, vd in -3.0e3f64..3.0e3,
        t in 0.0f64..1.0e3, ux in -1.0f64..1.0, uy in -1.0f64..1.0,
    ) {
        let case = load();
        let m = &case.models[3]; // second stage (the phase with a free final time)
        prop_assert_eq!(m.form, StateForm::Eci);
        let mut x = state_from(&m.model, lat, lon, alt, 0.0, 0.0, 0.0, 8000.0);
        x[3..6].copy_from_slice(&[vn, ve, vd]);
        let y = form_state(&m.model, StateForm::Eci, t, &x);
        let back = model_state(&m.model, StateForm::Eci, t, &y);
        let d = |a: usize, b: usize| ((a..b).map(|i| (back[i] - x[i]).powi(2)).sum::<f64>()).sqrt();
        prop_assert!(d(0, 3) < ROUND_TRIP_POS_TOL_M, "position {}", d(0, 3));
        prop_assert!(d(3, 6) < ROUND_TRIP_VEL_TOL_M_S, "velocity {}", d(3, 6));
        prop_assert_eq!(back[6], x[6]);

        let u = [ux, uy, 0.5];
        let mut f = [0.0; 7];
        let (mut path, mut integ) = (vec![0.0; m.path.len()], vec![0.0; 1]);
        m.eval(t, &y, &u, &mut f, &mut path, &mut integ).expect("eval eci");
        let mut ecef = m.clone();
        ecef.form = StateForm::Ecef;
        let (xdot, _) = ecef.evaluate(t, &x, &u).expect("eval ecef");
        let h = RATE_FD_STEP_S;
        let at = |s: f64| {
            let xs: Vec<f64> = (0..7).map(|i| x[i] + s * xdot[i]).collect();
            form_state(&m.model, StateForm::Eci, t + s, &xs)
        };
        let (yp, ym) = (at(h), at(-h));
        for i in 0..7 {
            let fd = (yp[i] - ym[i]) / (2.0 * h);
            prop_assert!((f[i] - fd).abs() < RATE_FD_TOL, "rate {i}: {} vs {fd}", f[i]);
        }
    }
}

/// As `val_derivatives_match_central_differences_on_benchmark_problems` (val_benchmarks.rs):
/// 1e-6 relative is limited by truncation/round-off at ~1e-7; a wrong term is O(1).
const FD_TOL: f64 = 1e-5;

#[test]
fn val_eci_derivatives_match_central_differences() {
    let case = load();
    for method in [Method::HermiteSimpson, Method::Radau { degree: 3 }] {
        let meshes: Vec<Mesh> = case
            .problem
            .phases
            .iter()
            .map(|_| Mesh::uniform(2))
            .collect();
        let mut tr = Transcription::new(&case.problem, method, &meshes).expect("transcription");
        let (n, m) = (tr.n_vars(), tr.n_cons());
        let mut y = vec![0.0; n];
        tr.initial_point(&mut y);
        // Off the lift-off point (v_rel = 0: drag ∝ |v|v has no second derivative there).
        for (i, v) in y.iter_mut().enumerate() {
            *v += 1e-3 * ((i as f64) * 0.37).sin();
        }
        let lambda: Vec<f64> = (0..m).map(|i| ((i as f64) * 0.7).cos()).collect();
        // The smaller discrepancy of two steps (truncation ∝ h², round-off ∝ 1/h).
        let a = check_derivatives(&mut tr, &y, 1.0, &lambda, 1e-5).expect("check");
        let b = check_derivatives(&mut tr, &y, 1.0, &lambda, 1e-6).expect("check");
        let rep = DerivativeReport {
            jacobian: a.jacobian.min(b.jacobian),
            hessian: a.hessian.min(b.hessian),
            gradient: a.gradient.min(b.gradient),
            nonzeros: a.nonzeros,
        };
        eprintln!("{FILE} {method:?}: {rep:?}");
        assert!(
            rep.jacobian < FD_TOL && rep.hessian < FD_TOL && rep.gradient < FD_TOL,
            "{method:?}: {rep:?}"
        );
    }
}

/// CasADi, same transcription (separated Hermite–Simpson, 20 intervals per phase, ECI states,
/// thrust-axis controls): tests/data/casadi/delta3_ref.json `per_N[0]`.
const CASADI_HS20_MF_KG: f64 = 7529.714873562203;
/// Same NLP, both solved to IPOPT tol 1e-8: measured difference 5e-7 kg.
const SAME_NLP_MF_TOL_KG: f64 = 1e-4;
/// Published optimum (GPOPS-II); HS 20's discretization error is 2.6e-3 kg, so 6 significant
/// digits (half a unit of 7529.71x's last digit).
const PUBLISHED_MF_KG: f64 = 7529.712287;
const PUBLISHED_MF_TOL_KG: f64 = 5e-3;
/// CasADi needs 16 iterations; lvsim measured 19 (the iteration goal of the speed comparison).
const MAX_ITERATIONS: usize = 25;

#[test]
fn val_delta_iii_eci_hermite_simpson_matches_casadi() {
    let case = load();
    let r = optimize(&case.problem, &case.options, None).expect("optimize");
    assert!(r.status.is_success(), "{:?}", r.status);
    let m = -r.objective;
    eprintln!(
        "Delta III ECI HS 20: m_f {m:.9} kg, iterations {}",
        r.iterations()
    );
    assert!(
        (m - CASADI_HS20_MF_KG).abs() < SAME_NLP_MF_TOL_KG,
        "m_f {m}"
    );
    assert!((m - PUBLISHED_MF_KG).abs() < PUBLISHED_MF_TOL_KG, "m_f {m}");
    assert!(
        r.iterations() <= MAX_ITERATIONS,
        "{} iterations",
        r.iterations()
    );
}
