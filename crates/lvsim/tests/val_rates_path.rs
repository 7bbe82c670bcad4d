//! The integrator's derivative path (`SixDof::evaluate_rates`, `ThreeDof::evaluate_rates`,
//! which skip output-only quantities) gives bitwise the derivative of the full evaluation, on
//! the shipped cases (6-DOF without and with aerodynamics, 3-DOF launcher and glider) at their
//! initial state and along a few perturbed states.

#![allow(clippy::unwrap_used)] // tests may unwrap

use std::path::PathBuf;

use lvsim::sim::case::load_case;
use lvsim::sim::dynamics::{Controls, SixDof, ThreeDof};
use nalgebra::SVector;

fn case(name: &str) -> lvsim::sim::run::Mission {
    load_case(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples")
            .join(name),
    )
    .unwrap()
}

#[test]
fn val_rates_path_bitwise_equal_six_dof() {
    for name in [
        "nesc/atmos_02_tumbling_brick.toml",
        "nesc/atmos_06_sphere_drag.toml",
        "jsbsim-ball.toml",
    ] {
        let m = case(name);
        let sys = SixDof {
            env: m.env.clone(),
            body: m.phases[0].body.clone(),
        };
        let x0 = m.initial.state_6dof();
        let c = Controls::<f64>::zero();
        for k in 0..8 {
            let mut x = x0;
            // Perturb position, velocity and rates (a spread of states along a trajectory).
            x[0] += 1.0e3 * f64::from(k);
            x[2] -= 5.0e2 * f64::from(k);
            x[3] += 10.0 * f64::from(k);
            x[11] += 0.05 * f64::from(k);
            let t = 0.7 * f64::from(k);
            let (full, ev_full) = sys.evaluate(t, &x, &c).unwrap();
            let (lean, ev_lean) = sys.evaluate_rates(t, &x, &c).unwrap();
            assert_eq!(full, lean, "{name} k = {k}");
            assert_eq!(ev_full.alt, ev_lean.alt);
            assert_eq!(ev_full.moment_b.raw(), ev_lean.moment_b.raw());
        }
    }
}

#[test]
fn val_rates_path_bitwise_equal_three_dof() {
    for name in ["two-stage-to-orbit.toml", "winged-cone-glide.toml"] {
        let m = case(name);
        let sys = ThreeDof {
            env: m.env.clone(),
            body: m.phases[0].body.clone(),
        };
        let x0: SVector<f64, 7> = m.initial.state_3dof();
        let mut c = Controls::<f64>::zero();
        c.alpha = 0.05;
        c.mu = 0.1;
        for k in 0..4 {
            let mut x = x0;
            x[3] += 50.0 * f64::from(k);
            x[5] -= 20.0 * f64::from(k);
            let (full, _) = sys.evaluate(1.0, &x, &c).unwrap();
            let (lean, _) = sys.evaluate_rates(1.0, &x, &c).unwrap();
            assert_eq!(full, lean, "{name} k = {k}");
        }
    }
}

/// A body that reads no air data (the brick: no aerodynamics, no engines) skips the
/// atmosphere in the derivative path but keeps its range check: above US76's 1000 km (case
/// policy "error") both paths fail with the same atmosphere error, and the skip is not taken
/// for the ball, which has aerodynamics.
#[test]
fn val_rates_path_without_air_keeps_the_atmosphere_range_check() {
    let m = case("nesc/atmos_02_tumbling_brick.toml");
    assert!(!m.phases[0].body.needs_air());
    assert!(case("jsbsim-ball.toml").phases[0].body.needs_air());
    let sys = SixDof {
        env: m.env.clone(),
        body: m.phases[0].body.clone(),
    };
    let mut x = m.initial.state_6dof();
    // Scale the position to 1,200 km above the surface (equatorial start: radius ≈ a).
    let r = (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt();
    let k = (r + 1.2e6) / r;
    for c in x.iter_mut().take(3) {
        *c *= k;
    }
    let c = Controls::<f64>::zero();
    let full = sys
        .evaluate(0.0, &x, &c)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    let lean = sys
        .evaluate_rates(0.0, &x, &c)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert_eq!(full, lean);
    assert!(full.contains("us76"), "{full}");
}

/// The point-mass model's mass and CG (`BodyConfig::mass_and_cg`, no inertia) are bitwise
/// those of the full mass properties, on every phase body of the multi-stage examples and
/// across the burning tank's propellant range.
#[test]
fn val_mass_and_cg_bitwise_equal_to_mass_properties() {
    for name in ["two-stage-to-orbit.toml", "winged-cone-glide.toml"] {
        let m = case(name);
        for ph in &m.phases {
            for f in [0.0, 1e-3, 0.25, 0.5, 1.0] {
                let m_prop: f64 = 1.0e5 * f;
                let full = ph.body.mass_properties(m_prop).unwrap();
                let (mass, cg) = ph.body.mass_and_cg(m_prop).unwrap();
                assert_eq!(mass.to_bits(), full.mass_kg.to_bits(), "{name} {}", ph.name);
                assert_eq!(cg.raw(), full.cg_b.raw(), "{name} {}", ph.name);
            }
        }
    }
}

/// An aerodynamic model that reads neither α* nor β* (the ball: C_D over Mach, wind axes)
/// lets the derivative path skip the angles (`atan2`, `asin`): they are NaN in its
/// evaluation, while the full evaluation has them and the derivative, airspeed, Mach and
/// dynamic pressure are bitwise the same. A database over α (the winged cone) keeps them.
#[test]
fn val_rates_path_skips_aero_angles_only_when_unread() {
    let ball = case("jsbsim-ball.toml");
    let cone = case("winged-cone-glide.toml");
    let reads = |m: &lvsim::sim::run::Mission| {
        let b = &m.phases[0].body;
        b.aero_stage
            .and_then(|k| b.stages[k].aero.as_ref())
            .unwrap()
            .reads_aero_angles()
    };
    assert!(!reads(&ball));
    assert!(reads(&cone));
    let sys = SixDof {
        env: ball.env.clone(),
        body: ball.phases[0].body.clone(),
    };
    let x = ball.initial.state_6dof();
    let c = Controls::<f64>::zero();
    let (full, ev_full) = sys.evaluate(0.0, &x, &c).unwrap();
    let (lean, ev_lean) = sys.evaluate_rates(0.0, &x, &c).unwrap();
    assert_eq!(full, lean);
    assert!(ev_lean.aero_angles.alpha.is_nan() && ev_lean.aero_angles.beta.is_nan());
    assert!(ev_full.aero_angles.alpha.is_finite() && ev_full.aero_angles.beta.is_finite());
    assert_eq!(
        ev_full.aero_angles.airspeed.to_bits(),
        ev_lean.aero_angles.airspeed.to_bits()
    );
    assert_eq!(ev_full.mach.to_bits(), ev_lean.mach.to_bits());
    assert_eq!(ev_full.qbar.to_bits(), ev_lean.qbar.to_bits());
}
