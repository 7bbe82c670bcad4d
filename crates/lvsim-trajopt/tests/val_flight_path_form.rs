//! The flight-path state form (`states = "flight_path"`, [`StateForm::FlightPath`]) on Betts'
//! shuttle: its rates against the time derivative of the map from the simulator's state along
//! the simulator's own rates (at the true longitude), and the longitude symmetry
//! ([`ThreeDofPhase::longitude_symmetric`]): the model evaluated at longitude 0 gives the
//! rates of the true longitude, and the longitude leaves the derivatives and their structure.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use std::path::Path;

use lvsim_trajopt::model::{PhaseModel, PointFunctions};
use lvsim_trajopt::ocp_file::{OcpCase, load_problem};
use lvsim_trajopt::three_dof::{
    ControlVar, Quantity, StateForm, ThreeDofPhase, form_state, model_state,
};
use proptest::prelude::*;

fn load() -> OcpCase {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt/betts-shuttle-crossrange.toml");
    load_problem(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Central difference of the map along the simulator's rates, step 1e-3 s: truncation
/// h²/6 · |d³y/dt³|, for the speed |a|³/V² at the sampled extremes (|a| ≈ 2300 m/s² of drag
/// at 20 km, 5.4 km/s, α = 38°) ≈ 1e-7 of the rate (1.3e-5 measured at h = 1e-2 s);
/// round-off eps · |y| / h ~1e-9 (speed 7e3 m/s). A wrong term (a missing transport rate, a
/// sign) is ≥ 1e-3 of the rate.
const RATE_FD_TOL: f64 = 1e-6;
const RATE_FD_STEP_S: f64 = 1e-3;
/// The model at longitude 0 against the model at the true longitude: the same operations on
/// a rotated ECEF position, round-off of a few ulp of 6.4e6 m in the conversions, relative
/// ~1e-15 to the rates; bound with margin.
const SYMMETRY_REL_TOL: f64 = 1e-11;
/// The longitude path quantity of the general evaluation against the state's longitude (rad):
/// ECEF → geodetic → `atan2` of the position built from it, a few ulp of π.
const LONGITUDE_ROUND_TRIP_TOL_RAD: f64 = 1e-12;

/// Rates of the phase's flight-path state (`eval`) against the rates of the same state in
/// the simulator's coordinates, and a scale per component (the rates are O(1e-3) rad/s,
/// O(100) m/s, O(10) m/s², O(1e-3) rad/s).
fn rates(m: &ThreeDofPhase, y: &[f64], u: &[f64]) -> [f64; 7] {
    let mut f = [0.0; 7];
    m.eval(0.0, y, u, &mut f, &mut [], &mut []).unwrap();
    f
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// The flight-path rates are d/dt of `form_state(x(t))` with `ẋ` the simulator's rates at
    /// the true longitude (the model's `evaluate`, which does not use the symmetry), and
    /// they are the same whether the longitude symmetry is used or not.
    #[test]
    fn val_flight_path_rates_are_the_derivative_of_the_map(
        lat in -1.2f64..1.2, lon in -3.0f64..3.0, alt in 2.0e4f64..8.0e4,
        speed in 800.0f64..7800.0, gamma in -0.3f64..0.1, chi in -3.0f64..3.0,
        alpha in 0.0f64..0.7, bank in -1.5f64..0.0,
    ) {
        let case = load();
        let m = &case.models[0];
        prop_assert!(m.longitude_symmetric());
        let y = [lat, lon, alt, speed, gamma, chi, 0.0];
        let u = [alpha, bank];
        let f = rates(m, &y, &u);
        // Reference: the simulator's state and rates at the true longitude.
        let xm = model_state(&m.model, StateForm::FlightPath, 0.0, &y);
        let (dx, _) = m.evaluate(0.0, &y, &u).unwrap();
        let at = |h: f64| {
            let x: Vec<f64> = xm.iter().zip(dx.iter()).map(|(a, b)| a + h * b).collect();
            form_state(&m.model, StateForm::FlightPath, 0.0, &x)
        };
        let (p, q) = (at(RATE_FD_STEP_S), at(-RATE_FD_STEP_S));
        let scale = [1e-3, 1e-3, 100.0, 10.0, 1e-3, 1e-3];
        for i in 0..6 {
            let fd = (p[i] - q[i]) / (2.0 * RATE_FD_STEP_S);
            let err = (f[i] - fd).abs() / f[i].abs().max(scale[i]);
            prop_assert!(err < RATE_FD_TOL, "rate {i}: {} vs {fd} ({err:e})", f[i]);
        }
        // The same model without the symmetry (a longitude path quantity switches it off).
        let mut general = m.clone();
        general.path.push(Quantity::Longitude);
        prop_assert!(!general.longitude_symmetric());
        let mut g = [0.0; 7];
        let mut path = [0.0; 1];
        general.eval(0.0, &y, &u, &mut g, &mut path, &mut []).unwrap();
        prop_assert!((path[0] - lon).abs() < LONGITUDE_ROUND_TRIP_TOL_RAD);
        for i in 0..6 {
            let err = (f[i] - g[i]).abs() / f[i].abs().max(scale[i]);
            prop_assert!(err < SYMMETRY_REL_TOL, "rate {i}: {} vs {} ({err:e})", f[i], g[i]);
        }
    }
}

/// With the symmetry the longitude column of every derivative is exactly zero and absent
/// from the structure (and the recording shorter); without it (a longitude path quantity)
/// the structure has it. Only round Earths' symmetric set-ups use it: the ECEF form, an
/// inertial thrust-axis control or an integrand of the absolute longitude switch it off.
#[test]
fn val_longitude_symmetry_removes_the_longitude_from_the_derivatives() {
    let case = load();
    let m = &case.models[0];
    let mut general = m.clone();
    general.path.push(Quantity::Longitude);
    let z = [0.3, 1.1, 6.0e4, 6000.0, -0.02, 0.8, 0.0, 0.5, -1.0, 500.0];
    let d = PhaseModel::dims(m);
    let mut out = vec![0.0; d.nout()];
    let mut jac = vec![0.0; d.nout() * d.nz()];
    for tape in [false, true] {
        if tape {
            m.jacobian_tape(&z, &mut out, &mut jac).unwrap();
        } else {
            m.jacobian(&z, &mut out, &mut jac).unwrap();
        }
        for r in 0..d.nout() {
            assert_eq!(jac[r * d.nz() + 1], 0.0, "row {r} (tape {tape})");
        }
    }
    let s = m.structure(&z).unwrap();
    assert!(s.jacobian.iter().all(|j| !j.contains(1)));
    assert!(s.hessian.iter().all(|h| !h.contains(1)));
    let sg = general.structure(&z).unwrap();
    assert!(
        sg.jacobian[3].contains(1),
        "the general evaluation reads the longitude"
    );
    assert!(sg.tape_nodes > s.tape_nodes);
    eprintln!(
        "tape nodes: {} with the symmetry, {} without",
        s.tape_nodes, sg.tape_nodes
    );
    // What switches it off.
    let mut ecef = m.clone();
    ecef.form = StateForm::Ecef;
    assert!(!ecef.longitude_symmetric());
    let mut thrust = m.clone();
    thrust.controls.push(ControlVar::ThrustAxis(0));
    assert!(!thrust.longitude_symmetric());
    let mut raan = m.clone();
    raan.integrand = Some(Quantity::Raan);
    assert!(!raan.longitude_symmetric());
}
