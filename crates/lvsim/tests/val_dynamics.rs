//! Physics of the simulator against analytic results: conservation over 10 orbits, torque-free
//! rigid body, Tsiolkovsky, jet damping, RK4 convergence order, adaptive tolerance, the
//! flat-Earth limit of the 3-DOF model (eq. 27), and 3-DOF ↔ 6-DOF consistency.

#![allow(clippy::unwrap_used)] // tests may unwrap

use std::path::{Path, PathBuf};

use lvsim::kinematics::attitude::EulerAngles;
use lvsim::kinematics::transforms::t_ne;
use lvsim::math::Vec3;
use lvsim::math::frames::{Ecef, Ned};
use lvsim::sim::case::load_case;
use lvsim::sim::run::{RunResult, Status, run};
use lvsim::vehicle::propulsion::G0;

const MU: f64 = 3.986004418e14;
const R_EARTH: f64 = 6378137.0;

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/dynamics")
}

/// Writes a case file with the given environment file, vehicle and body, runs it.
fn fly(tag: &str, env_file: &str, vehicle: &str, dof: u8, initial: &str, phase: &str) -> RunResult {
    let env = std::fs::read_to_string(data().join(env_file)).unwrap();
    let text = format!(
        "[case]\nname = \"{tag}\"\ndof = {dof}\nvehicle = \"{}\"\noutput_step_s = {}\n\n[environment]\n{env}\n[initial]\n{initial}\n\n{phase}",
        data().join(vehicle).display(),
        if tag.contains("orbit") { 60.0 } else { 0.1 },
    );
    let dir = std::env::temp_dir().join(format!("lvsim-dyn-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("case.toml");
    std::fs::write(&p, text).unwrap();
    let m = load_case(&p).unwrap();
    let r = run(&m);
    let _ = std::fs::remove_dir_all(&dir);
    r
}

fn phase(stages: &str, integrator: &str, end_s: f64, extra: &str) -> String {
    format!(
        "[[phase]]\nname = \"p\"\nstages = [\"{stages}\"]\nintegrator = {integrator}\n{extra}\n[[phase.end]]\nsignal = \"time_s\"\nvalue = {end_s}\ndirection = \"rising\"\nthen = \"stop\"\n"
    )
}

fn inertial_state(r: &RunResult, k: usize) -> (Vec3<Ecef>, Vec3<Ecef>) {
    let c = |n: &str| r.column(n).unwrap()[k];
    let pos = Vec3::<Ecef>::new(c("ecef_x_m"), c("ecef_y_m"), c("ecef_z_m"));
    let v_n = Vec3::<Ned>::new(c("v_north_m_s"), c("v_east_m_s"), c("v_down_m_s"));
    let t = t_ne(
        c("latitude_deg").to_radians(),
        c("longitude_deg").to_radians(),
    );
    (pos, t.transpose() * v_n)
}

/// Energy and angular momentum drift over 10 orbits with Dormand–Prince at rtol 1e-11: the
/// per-step local error is below 1e-11 relative, accumulated over ~2,000 steps.
const ORBIT_INVARIANT_TOL: f64 = 1e-8;
/// Position after 10 circular orbits vs the analytic position, relative to the radius: the
/// phase error of the adaptive integrator at rtol 1e-11 over 10 periods.
const ORBIT_POSITION_TOL: f64 = 1e-7;

#[test]
fn val_orbit_conserves_energy_and_angular_momentum_10_orbits() {
    let r0 = R_EARTH + 500e3;
    let v0 = (MU / r0).sqrt();
    let period = 2.0 * std::f64::consts::PI * (r0.powi(3) / MU).sqrt();
    let init = format!(
        "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, {v0}, 0.0]\neuler_deg = [0.0, 0.0, 90.0]\nbody_rates_deg_s = [0.0, 0.0, 0.0]\nbody_rates_relative_to = \"inertial\""
    );
    let r = fly(
        "orbit",
        "vacuum.env.toml",
        "brick.vehicle.toml",
        3,
        &init,
        &phase(
            "body",
            "{ method = \"dopri5\", rtol = 1e-11, atol = 1e-6, max_step_s = 100.0 }",
            10.0 * period,
            "aero_stage = \"none\"",
        ),
    );
    assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
    let n = r.rows.len();
    let (p0, u0) = inertial_state(&r, 0);
    let e0 = 0.5 * u0.norm_squared() - MU / p0.norm();
    let h0 = p0.cross(&u0).norm();
    let mut worst = (0.0_f64, 0.0_f64);
    for k in 0..n {
        let (p, u) = inertial_state(&r, k);
        let e = 0.5 * u.norm_squared() - MU / p.norm();
        let h = p.cross(&u).norm();
        worst.0 = worst.0.max(((e - e0) / e0).abs());
        worst.1 = worst.1.max(((h - h0) / h0).abs());
    }
    println!(
        "10 orbits: max relative energy drift {:.2e}, angular momentum {:.2e}, {} steps",
        worst.0, worst.1, r.steps
    );
    assert!(worst.0 < ORBIT_INVARIANT_TOL && worst.1 < ORBIT_INVARIANT_TOL);
    // After exactly 10 periods the body is back at its start.
    let (pf, _) = inertial_state(&r, n - 1);
    let err = (pf - p0).norm() / r0;
    println!("position error after 10 orbits: {err:.2e} of the radius");
    assert!(err < ORBIT_POSITION_TOL);
}

/// Torque-free rigid body: RK4 at 1 ms over 20 s conserves H and T to its truncation error.
const RIGID_BODY_TOL: f64 = 1e-9;

#[test]
fn val_torque_free_rigid_body_conserves_momentum_and_energy() {
    let init = "latitude_deg = 10.0\nlongitude_deg = 20.0\naltitude_m = 1.0e6\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [10.0, 20.0, 30.0]\nbody_rates_deg_s = [20.0, 10.0, -15.0]\nbody_rates_relative_to = \"inertial\"";
    let r = fly(
        "rigid",
        "nogravity.env.toml",
        "brick.vehicle.toml",
        6,
        init,
        &phase(
            "body",
            "{ method = \"rk4\", step_s = 0.001 }",
            20.0,
            "aero_stage = \"none\"",
        ),
    );
    let inertia = nalgebra::Matrix3::new(2.0, 0.0, -0.3, 0.0, 5.0, 0.0, -0.3, 0.0, 6.5);
    let col = |n: &str| r.column(n).unwrap();
    let (roll, pitch, yaw) = (col("roll_deg"), col("pitch_deg"), col("yaw_deg"));
    let (p, q, rr) = (col("p_deg_s"), col("q_deg_s"), col("r_deg_s"));
    let (lat, lon) = (col("latitude_deg"), col("longitude_deg"));
    let mut h_ref = None;
    let mut t_ref = None;
    let mut worst = (0.0_f64, 0.0_f64);
    for k in 0..r.rows.len() {
        let w = nalgebra::Vector3::new(p[k], q[k], rr[k]).map(f64::to_radians);
        let t_bn = EulerAngles::from_deg(roll[k], pitch[k], yaw[k]).to_rotation();
        let t_bi = *t_bn.matrix() * *t_ne(lat[k].to_radians(), lon[k].to_radians()).matrix();
        let h_i = t_bi.transpose() * (inertia * w);
        let energy = 0.5 * w.dot(&(inertia * w));
        let h0 = *h_ref.get_or_insert(h_i);
        let e0 = *t_ref.get_or_insert(energy);
        worst.0 = worst.0.max((h_i - h0).norm() / h0.norm());
        worst.1 = worst.1.max(((energy - e0) / e0).abs());
    }
    println!(
        "torque-free body: |ΔH|/|H| {:.2e}, ΔT/T {:.2e}",
        worst.0, worst.1
    );
    assert!(worst.0 < RIGID_BODY_TOL && worst.1 < RIGID_BODY_TOL);
}

/// Tsiolkovsky through the full 6-DOF model (engine, tank, mass flow, events): the event
/// locating burnout has 1e-12 s resolution and RK4 at 1 ms integrates the 1/m thrust
/// acceleration to ~1e-12; the bound allows the rounding of ~2e5 steps.
const TSIOLKOVSKY_TOL: f64 = 1e-9;

#[test]
fn val_vertical_vacuum_burn_matches_tsiolkovsky() {
    let init = "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 90.0, 0.0]\nbody_rates_deg_s = [0.0, 0.0, 0.0]\nbody_rates_relative_to = \"inertial\"";
    let ph = "[[phase]]\nname = \"burn\"\nstages = [\"rocket\"]\naero_stage = \"none\"\nburning_tank = \"prop\"\nintegrator = { method = \"rk4\", step_s = 0.001 }\ncontrols = { throttle = 1.0 }\n[[phase.end]]\nsignal = \"propellant_kg\"\nvalue = 0.0\ndirection = \"falling\"\nthen = \"stop\"\n";
    let r = fly(
        "tsiolkovsky",
        "nogravity.env.toml",
        "rocket.vehicle.toml",
        6,
        init,
        ph,
    );
    assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
    let speed = *r.column("speed_m_s").unwrap().last().unwrap();
    let dv = 300.0 * G0 * (4000.0_f64 / 1000.0).ln();
    println!(
        "Δv {speed} vs Tsiolkovsky {dv}: rel {:.2e}",
        (speed - dv).abs() / dv
    );
    assert!((speed - dv).abs() / dv < TSIOLKOVSKY_TOL);
}

/// Jet damping: I q̇ = −ṁ l² q with I and l constant gives q(t) = q0 exp(−ṁ l² t / I). The
/// millimetre tank is not quite at rest: its settled propellant's CG moves aft by up to
/// 0.5 mm as it drains, moving the composite CG by up to 0.375 mm, i.e. l² by up to 7.5e-5
/// relative and ln q by up to 6e-5 relative at 5 s; measured 1.8e-6. RK4's own error is ~1e-12.
const JET_DAMPING_TOL: f64 = 1e-5;

#[test]
fn val_jet_damping_sign_and_size() {
    let init = "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\nbody_rates_deg_s = [0.0, 5.0, 0.0]\nbody_rates_relative_to = \"inertial\"";
    let ph = "[[phase]]\nname = \"burn\"\nstages = [\"rocket\"]\naero_stage = \"none\"\nburning_tank = \"prop\"\nintegrator = { method = \"rk4\", step_s = 0.001 }\ncontrols = { throttle = 1.0 }\n[[phase.end]]\nsignal = \"phase_time_s\"\nvalue = 5.0\ndirection = \"rising\"\nthen = \"stop\"\n";
    let r = fly(
        "jet",
        "nogravity.env.toml",
        "rocket.vehicle.toml",
        6,
        init,
        ph,
    );
    let q = *r.column("q_deg_s").unwrap().last().unwrap();
    let mdot = 100000.0 / (300.0 * G0);
    let expected = 5.0 * (-mdot * 100.0 * 5.0 / 20000.0_f64).exp();
    println!("jet damping: q(5 s) = {q} deg/s, analytic {expected}");
    assert!(q < 5.0, "jet damping must reduce the rate");
    assert!((q - expected).abs() / expected < JET_DAMPING_TOL);
}

/// RK4 error ratio when halving the step: 2⁴ = 16 for a 4th-order method; ≥ 14 allows the
/// higher-order terms at these step sizes.
const RK4_RATIO_MIN: f64 = 14.0;

#[test]
fn val_rk4_convergence_order_on_tumbling_brick() {
    let init = "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 9144.0\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\nbody_rates_deg_s = [10.0, 20.0, 30.0]\nbody_rates_relative_to = \"inertial\"";
    let yaw = |h: f64| {
        let r = fly(
            &format!("conv{h}"),
            "vacuum.env.toml",
            "brick.vehicle.toml",
            6,
            init,
            &phase(
                "body",
                &format!("{{ method = \"rk4\", step_s = {h} }}"),
                10.0,
                "aero_stage = \"none\"",
            ),
        );
        *r.column("yaw_deg").unwrap().last().unwrap()
    };
    let (a, b, c) = (yaw(0.02), yaw(0.01), yaw(0.005));
    let ratio = (a - b) / (b - c);
    println!(
        "RK4 differences {:.3e}, {:.3e}: ratio {ratio:.2}",
        a - b,
        b - c
    );
    assert!(ratio > RK4_RATIO_MIN);
}

#[test]
fn val_three_dof_and_six_dof_agree_for_a_point_mass() {
    // A sphere with drag and no moments: the 6-DOF attitude does not matter for its forces,
    // the 3-DOF imposes zero α, β — both must give the same translational history. Bound:
    // RK4 round-off at 0.01 s over 30 s (the two models share every translational equation).
    const TOL_M: f64 = 1e-6;
    let vehicle = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/nesc/atmos_09_eastward_cannonball.toml");
    let text = std::fs::read_to_string(&vehicle).unwrap().replace(
        "../vehicles/",
        &format!(
            "{}/",
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("../../examples/vehicles")
                .display()
        ),
    );
    let dir = std::env::temp_dir().join(format!("lvsim-dof-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (p6, p3) = (dir.join("six.toml"), dir.join("three.toml"));
    std::fs::write(&p6, &text).unwrap();
    std::fs::write(&p3, text.replace("dof = 6", "dof = 3")).unwrap();
    let r6 = run(&load_case(&p6).unwrap());
    let r3 = run(&load_case(&p3).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    let (a6, a3) = (
        r6.column("altitude_m").unwrap(),
        r3.column("altitude_m").unwrap(),
    );
    let worst = a6
        .iter()
        .zip(&a3)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    println!("3-DOF vs 6-DOF sphere, max altitude difference {worst:.2e} m");
    assert_eq!(a6.len(), a3.len());
    assert!(worst < TOL_M);
}

/// Eq. 27 is the flat-Earth, no-sideslip limit of the 3-DOF model: on a sphere of radius
/// 1e12 m the curvature and transport terms (≈ V/R = 1.5e-9 rad/s) are 3e-7 of γ̇ here.
const EQ27_REL_TOL: f64 = 1e-6;

#[test]
fn val_three_dof_flat_earth_limit_is_eq27() {
    use lvsim::env::config::load_environment_file;
    use lvsim::kinematics::angles::FlightPathAngles;
    use lvsim::kinematics::transforms::t_bw;
    use lvsim::sim::dynamics::{BodyConfig, Controls, ThreeDof};
    use lvsim::vehicle::file::load_vehicle;
    use lvsim::world::ellipsoid::GeodeticPosition;
    let dir = std::env::temp_dir().join(format!("lvsim-eq27-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let envp = dir.join("env.toml");
    std::fs::write(
        &envp,
        format!(
            "[environment]\n{}",
            std::fs::read_to_string(data().join("flat.env.toml")).unwrap()
        ),
    )
    .unwrap();
    let env = load_environment_file(&envp).unwrap();
    let aero = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/vehicles/winged-cone.aero.toml");
    let vp = dir.join("v.toml");
    std::fs::write(
        &vp,
        format!(
            "name = \"powered winged cone\"\n[[stage]]\nname = \"wc\"\ndry_mass_kg = 63502.9\ndry_cg_m = [-42.278808, 0.0, 0.0]\ndry_inertia_kg_m2 = {{ ixx = 5.965599e5, iyy = 5.965599e6, izz = 5.965599e6 }}\naero_file = \"{}\"\n[[stage.tank]]\nname = \"t\"\naft_x_m = -50.0\nlength_m = 20.0\nradius_m = 2.0\ncapacity_kg = 50000.0\ninitial_kg = 40000.0\n[[stage.engine]]\nname = \"e\"\ntank = \"t\"\nposition_m = [-60.0, 0.0, 0.0]\nthrust_vac_n = 1.5e6\nisp_vac_s = 1000.0\nexit_area_m2 = 1.0\nthrottle_range = [0.1, 1.0]\n",
            aero.display()
        ),
    )
    .unwrap();
    let v = load_vehicle(&vp).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let stage = v.stages[0].clone();
    let body = BodyConfig {
        loads_kg: vec![vec![40000.0]],
        stages: vec![stage],
        burning: Some((0, 0)),
        aero_stage: Some(0),
    };
    let model = ThreeDof { env, body };
    let (gamma, chi, speed) = (5f64.to_radians(), 30f64.to_radians(), 1500.0);
    let v_n = FlightPathAngles { speed, gamma, chi }.to_v_ned();
    let r_e = GeodeticPosition::new(0.3, 0.2, 20_000.0).to_ecef(&model.env.ellipsoid);
    let x = nalgebra::SVector::<f64, 7>::from([
        r_e.x(),
        r_e.y(),
        r_e.z(),
        v_n.x(),
        v_n.y(),
        v_n.z(),
        40000.0,
    ]);
    let mut c = Controls::zero();
    c.alpha = 5f64.to_radians();
    c.mu = 20f64.to_radians();
    c.throttle = 1.0;
    let (dx, ev) = model.evaluate(0.0, &x, &c).unwrap();
    // Eq. 27 with the model's own D, L, T and G = m g.
    let f_w = t_bw(c.alpha, 0.0).transpose() * ev.aero_force_b;
    let (d, l) = (-f_w.x(), -f_w.z());
    let t = ev.thrust_b.norm();
    let m = ev.mass;
    let g = ev.gravitation_n.z() * m;
    let v_dot = (t * c.alpha.cos() - d - g * gamma.sin()) / m;
    let gamma_dot = ((t * c.alpha.sin() + l) * c.mu.cos() - g * gamma.cos()) / (m * speed);
    let chi_dot = (t * c.alpha.sin() + l) * c.mu.sin() / (m * speed * gamma.cos());
    // The model's rates, from v̇_N.
    let (vn, ve, vd) = (x[3], x[4], x[5]);
    let (an, ae, ad) = (dx[3], dx[4], dx[5]);
    let vh = (vn * vn + ve * ve).sqrt();
    let model_v_dot = (vn * an + ve * ae + vd * ad) / speed;
    let vh_dot = (vn * an + ve * ae) / vh;
    let model_gamma_dot = (-ad * vh + vd * vh_dot) / (speed * speed);
    let model_chi_dot = (vn * ae - ve * an) / (vh * vh);
    println!(
        "eq. 27: V̇ {v_dot} vs {model_v_dot}; γ̇ {gamma_dot} vs {model_gamma_dot}; χ̇ {chi_dot} vs {model_chi_dot}"
    );
    assert!(d > 0.0 && l > 0.0 && t > 1e6);
    assert!(((model_v_dot - v_dot) / v_dot).abs() < EQ27_REL_TOL);
    assert!(((model_gamma_dot - gamma_dot) / gamma_dot).abs() < EQ27_REL_TOL);
    assert!(((model_chi_dot - chi_dot) / chi_dot).abs() < EQ27_REL_TOL);
}

/// A constant external pitch moment on a body at rest with diagonal inertia: q = M t / I_yy
/// (no gyroscopic coupling while p = r = 0; RK4 integrates a linear rate exactly). The
/// millimetre tank adds m (3r² + h²)/12 = 1e-3 kg·m² to I_yy = 20000: 5e-8 relative.
const MOMENT_REL_TOL: f64 = 1e-7;

#[test]
fn val_external_moment_input_accelerates_as_m_over_i() {
    let init = "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\nbody_rates_deg_s = [0.0, 0.0, 0.0]\nbody_rates_relative_to = \"inertial\"";
    let ph = phase(
        "rocket",
        "{ method = \"rk4\", step_s = 0.01 }",
        1.0,
        "aero_stage = \"none\"\ncontrols = { moment_y_Nm = 100.0 }",
    );
    let r = fly(
        "moment",
        "nogravity.env.toml",
        "rocket.vehicle.toml",
        6,
        init,
        &ph,
    );
    let q = r.column("q_deg_s").unwrap().last().unwrap().to_radians();
    // Dry 1000 kg + 3000 kg of propellant at the CG (I of the millimetre tank ≈ 0): I_yy = 20000.
    let expected = 100.0 * 1.0 / 20000.0;
    println!("q(1 s) = {q} rad/s, M t / I = {expected}");
    assert!((q - expected).abs() < MOMENT_REL_TOL * expected);
}

/// RCS firing in the flight loop: a roll couple at half duty, 2 × 0.5 × 100 N × 1 m = 100 N·m on
/// I_xx = 1000 kg·m², gives ṗ = 0.1 rad/s² exactly (a pure couple: no force, no other axes).
const RCS_TOL: f64 = 1e-12;

#[test]
fn val_rcs_duty_cycles_give_the_couple() {
    let init = "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\nbody_rates_deg_s = [0.0, 0.0, 0.0]\nbody_rates_relative_to = \"inertial\"";
    let ph = phase(
        "body",
        "{ method = \"rk4\", step_s = 0.01 }",
        1.0,
        "aero_stage = \"none\"\ncontrols = { rcs_duty = { \"roll+a\" = 0.5, \"roll+b\" = 0.5 } }",
    );
    let r = fly(
        "rcs",
        "nogravity.env.toml",
        "rcs.vehicle.toml",
        6,
        init,
        &ph,
    );
    let p = r.column("p_deg_s").unwrap().last().unwrap().to_radians();
    assert!((p - 0.1).abs() < RCS_TOL, "p = {p}");
    let q = r.column("q_deg_s").unwrap().last().unwrap().abs();
    assert!(q < RCS_TOL);
    // Propellant flow 2 × 0.5 × 100 / (220 g0), reported.
    let flow = r.column("rcs_mass_flow_kg_s").unwrap()[1];
    assert!((flow - 100.0 / (220.0 * G0)).abs() < 1e-15);
}

/// RCS propellant drawn from its tank through the propellant state: constant duty gives a
/// constant flow, which RK4 integrates exactly; only round-off of 1000 steps on 50 kg remains.
const RCS_PROPELLANT_TOL_KG: f64 = 1e-10;

#[test]
fn val_rcs_propellant_drawn_from_its_tank_3dof_and_6dof() {
    let init = "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\nbody_rates_deg_s = [0.0, 0.0, 0.0]\nbody_rates_relative_to = \"inertial\"";
    let duty = [0.5, 0.25];
    let ph = phase(
        "body",
        "{ method = \"rk4\", step_s = 0.01 }",
        10.0,
        &format!(
            "aero_stage = \"none\"\nburning_tank = \"body.rcs\"\ncontrols = {{ throttle = 0.0, rcs_duty = {{ \"roll+a\" = {}, \"roll+b\" = {} }} }}",
            duty[0], duty[1]
        ),
    );
    // Σ duty × thrust / (Isp g0).
    let flow = (duty[0] + duty[1]) * 100.0 / (220.0 * G0);
    let mut histories = Vec::new();
    for dof in [3, 6] {
        let r = fly(
            &format!("rcs-tank-{dof}"),
            "nogravity.env.toml",
            "rcs_tank.vehicle.toml",
            dof,
            init,
            &ph,
        );
        assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
        let t = r.column("time_s").unwrap();
        let m = r.column("body.rcs_propellant_kg").unwrap();
        let total = r.column("mass_kg").unwrap();
        let reported = r.column("rcs_mass_flow_kg_s").unwrap();
        for k in 0..t.len() {
            let want = 50.0 - flow * t[k];
            assert!(
                (m[k] - want).abs() < RCS_PROPELLANT_TOL_KG,
                "{dof}-DOF t = {}: {} kg, want {want}",
                t[k],
                m[k]
            );
            assert!((total[k] - (1000.0 + m[k])).abs() < RCS_PROPELLANT_TOL_KG);
            assert!((reported[k] - flow).abs() < 1e-15);
        }
        println!(
            "{dof}-DOF: RCS tank {:.9} kg after {} s (duty × F/(Isp g0) × t: {:.9})",
            m[m.len() - 1],
            t[t.len() - 1],
            50.0 - flow * t[t.len() - 1]
        );
        histories.push(m);
    }
    // Identical bookkeeping in both models.
    assert_eq!(histories[0], histories[1]);
}

#[test]
fn val_rcs_firing_from_a_tank_that_is_not_burning_is_a_named_failure() {
    let init = "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\nbody_rates_deg_s = [0.0, 0.0, 0.0]\nbody_rates_relative_to = \"inertial\"";
    let ph = phase(
        "body",
        "{ method = \"rk4\", step_s = 0.01 }",
        1.0,
        "aero_stage = \"none\"\ncontrols = { rcs_duty = { \"roll+a\" = 0.5 } }",
    );
    let r = fly(
        "rcs-not-burning",
        "nogravity.env.toml",
        "rcs_tank.vehicle.toml",
        6,
        init,
        &ph,
    );
    match &r.status {
        Status::Failed { reason, .. } => {
            assert!(reason.contains("not the phase's burning tank"), "{reason}")
        }
        other => panic!("expected a failure, got {other:?}"),
    }
}

/// RCS attitude hold: from zero attitude and rest, a commanded (10°, 5°, −8°) is tracked with
/// the critically damped law at ωₙ = 2 rad/s, delivered by the least-propellant allocation
/// held over each 0.02-s step (no saturation: the demand ωₙ² φ ≤ 0.7 rad/s² is within the
/// 0.8 rad/s² authority). Linear single-axis response: error(t) = φ₀ (1 + ωₙt) e^{−ωₙt},
/// 0.092 φ₀ at 2 s and 1.9e-6 φ₀ (1.9e-5° for 10°) at 8 s. Bound after 8 s: 1e-4°
/// (measured 2.8e-5°).
const RCS_HOLD_TRACK_TOL_DEG: f64 = 1e-4;
/// At 2 s the error follows the linear law within this factor (the three axes couple through
/// the 10° rotation; measured 0.96–1.11).
const RCS_HOLD_LINEAR_FACTOR: f64 = 1.25;

#[test]
fn val_rcs_attitude_hold_tracks_commanded_attitude() {
    let init = "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, 0.0, 0.0]\neuler_deg = [0.0, 0.0, 0.0]\nbody_rates_deg_s = [0.0, 0.0, 0.0]\nbody_rates_relative_to = \"earth\"";
    let cmd = [10.0, 5.0, -8.0];
    let ph = phase(
        "body",
        "{ method = \"rk4\", step_s = 0.02 }",
        8.0,
        &format!(
            "aero_stage = \"none\"\nattitude_hold = \"rcs\"\ncontrols = {{ roll_deg = {}, pitch_deg = {}, yaw_deg = {} }}",
            cmd[0], cmd[1], cmd[2]
        ),
    );
    let r = fly(
        "rcs-hold",
        "nogravity.env.toml",
        "rcs3.vehicle.toml",
        6,
        init,
        &ph,
    );
    assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
    let t = r.column("time_s").unwrap();
    let flow = r.column("rcs_mass_flow_kg_s").unwrap();
    // The thrusters fire at the start (the flow is reported with the held duty cycles).
    assert!(flow[1] > 0.0, "no RCS flow: {}", flow[1]);
    for (k, (name, want)) in ["roll_deg", "pitch_deg", "yaw_deg"]
        .iter()
        .zip(cmd)
        .enumerate()
    {
        let v = r.column(name).unwrap();
        let err = (v[v.len() - 1] - want).abs();
        let at2 = (v[20] - want).abs();
        let linear = want.abs() * (1.0 + 2.0 * t[20]) * (-2.0 * t[20]).exp();
        assert!(
            at2 < RCS_HOLD_LINEAR_FACTOR * linear && at2 > linear / RCS_HOLD_LINEAR_FACTOR,
            "{name}: {at2}° at 2 s, linear law {linear}°"
        );
        println!(
            "RCS hold {name}: |error| {at2:.3e}° at t = {} s, {err:.3e}° at {} s",
            t[20],
            t[t.len() - 1]
        );
        assert!(err < RCS_HOLD_TRACK_TOL_DEG, "{name}: {err}° (axis {k})");
    }
}

/// Pitch libration of a satellite in a circular orbit under the gravity-gradient torque
/// (`gravity = { …, gradient_torque = true }`): with x along the velocity, z to nadir and the
/// body turning with the local horizontal, θ̈ = −(3/2) n² (I_xx − I_zz)/I_yy sin 2θ (Wie,
/// *Space Vehicle Dynamics and Control*, Section 6.4) — a pendulum in 2θ of small-amplitude
/// period T₀ = 2π / (n √(3 (I_xx − I_zz)/I_yy)), and at amplitude θ₀ the pendulum series
/// T = T₀ (1 + (2θ₀)²/16 + 11 (2θ₀)⁴/3072). Measured from the zero crossings of the pitch over
/// 2 orbits (RK4, 1-s step); bound 2e-6 relative (measured 6.2e-7): the series' next term is
/// 2e-11, the zero crossings are interpolated linearly between 60-s samples (third order at a
/// zero of a sinusoid, ≈ 1e-7 of the period), RK4's phase error at ω h = 2e-3 is ≈ 1e-13. The
/// amplitude term (2θ₀)²/16 = 7.6e-5 is resolved: a wrong torque constant shows as O(1).
const GG_PERIOD_REL_TOL: f64 = 2e-6;
/// The libration's amplitude is θ₀ (released at rest relative to the local horizontal); the
/// largest sample of 60-s samples of a 3,278-s oscillation is within θ₀(1 − cos(π·60/3278))
/// ≈ 1.7e-3 θ₀ of it: bound 2e-3 θ₀ (measured 1.000000°).
const GG_AMPLITUDE_REL_TOL: f64 = 2e-3;
/// Without the torque the same body keeps its pitch to round-off of 11,000 RK4 steps.
const GG_OFF_PITCH_TOL_DEG: f64 = 1e-6;

#[test]
fn val_gravity_gradient_pitch_libration_period() {
    let r0 = R_EARTH + 500e3;
    let v0 = (MU / r0).sqrt();
    let n = (MU / r0.powi(3)).sqrt();
    let theta0_deg: f64 = 1.0;
    let (ixx, iyy, izz): (f64, f64, f64) = (300.0, 200.0, 100.0);
    let t0 = 2.0 * std::f64::consts::PI / (n * (3.0 * (ixx - izz) / iyy).sqrt());
    let phi0 = 2.0 * theta0_deg.to_radians();
    let t_expected = t0 * (1.0 + phi0 * phi0 / 16.0 + 11.0 * phi0.powi(4) / 3072.0);
    // Nose east (yaw 90°), pitched up θ₀, turning with the local horizontal: ω_BI = −n about
    // body y (= south, the negative orbit normal).
    let init = format!(
        "latitude_deg = 0.0\nlongitude_deg = 0.0\naltitude_m = 500000.0\nvelocity_ned_m_s = [0.0, {v0}, 0.0]\neuler_deg = [0.0, {theta0_deg}, 90.0]\nbody_rates_deg_s = [0.0, {}, 0.0]\nbody_rates_relative_to = \"inertial\"",
        -n.to_degrees()
    );
    let end_s = 2.0 * 2.0 * std::f64::consts::PI / n;
    let ph = phase(
        "body",
        "{ method = \"rk4\", step_s = 1.0 }",
        end_s,
        "aero_stage = \"none\"",
    );
    let env_on = std::fs::read_to_string(data().join("vacuum.env.toml"))
        .unwrap()
        .replace(
            "gravity = { model = \"point_mass\" }",
            "gravity = { model = \"point_mass\", gradient_torque = true }",
        );
    assert!(env_on.contains("gradient_torque = true"));
    let dir = std::env::temp_dir().join(format!("lvsim-gg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let env_path = dir.join("gg.env.toml");
    std::fs::write(&env_path, env_on).unwrap();
    let on = fly(
        "gg-orbit-on",
        env_path.to_str().unwrap(),
        "gg_sat.vehicle.toml",
        6,
        &init,
        &ph,
    );
    let off = fly(
        "gg-orbit-off",
        "vacuum.env.toml",
        "gg_sat.vehicle.toml",
        6,
        &init,
        &ph,
    );
    let _ = std::fs::remove_dir_all(&dir);
    for r in [&on, &off] {
        assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
    }
    let t = on.column("time_s").unwrap();
    let pitch = on.column("pitch_deg").unwrap();
    let (roll, yaw) = (
        on.column("roll_deg").unwrap(),
        on.column("yaw_deg").unwrap(),
    );
    let mut crossings = Vec::new();
    for k in 1..t.len() {
        if (pitch[k - 1] > 0.0) != (pitch[k] > 0.0) {
            let f = pitch[k - 1] / (pitch[k - 1] - pitch[k]);
            crossings.push(t[k - 1] + f * (t[k] - t[k - 1]));
        }
    }
    assert!(crossings.len() >= 5, "{} crossings", crossings.len());
    let half_periods = (crossings.len() - 1) as f64;
    let period = 2.0 * (crossings[crossings.len() - 1] - crossings[0]) / half_periods;
    let amp = pitch.iter().fold(0.0_f64, |m, p| m.max(p.abs()));
    let off_axis = roll
        .iter()
        .zip(yaw)
        .fold(0.0_f64, |m, (r, y)| m.max(r.abs()).max((y - 90.0).abs()));
    let rel = (period - t_expected) / t_expected;
    println!(
        "gravity-gradient pitch libration: period {period:.4} s, expected {t_expected:.4} s \
         (T0 {t0:.4} s), relative {rel:.2e}; amplitude {amp:.6}°, roll/yaw excursion {off_axis:.1e}°"
    );
    assert!(rel.abs() < GG_PERIOD_REL_TOL, "{rel}");
    assert!(
        (amp - theta0_deg).abs() < GG_AMPLITUDE_REL_TOL * theta0_deg,
        "amplitude {amp}"
    );
    // Off (the default): no torque, the pitch stays θ₀.
    let p_off = off.column("pitch_deg").unwrap();
    let drift = p_off
        .iter()
        .fold(0.0_f64, |m, p| m.max((p - theta0_deg).abs()));
    println!("without the torque: max |θ − θ₀| {drift:.1e}°");
    assert!(drift < GG_OFF_PITCH_TOL_DEG, "{drift}");
}
