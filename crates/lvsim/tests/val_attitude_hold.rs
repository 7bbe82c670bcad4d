//! The 6-DOF attitude hold on aerodynamic angles and through aerodynamic surfaces
//! (`attitude_hold = "surfaces"`): the surface allocation delivers the requested moment exactly
//! where the surfaces have authority (the effectiveness is the exact dual-number derivative) and
//! redistributes past a stop; a glider with linear aerodynamics held at a commanded α settles on
//! the analytic trim deflection; a command beyond the surface's travel pins it at its stop; bad
//! input is a named error, and a hold on α without airspeed a named failure. The same glider
//! held at α through RCS thrusters and through a gimballed engine follows the hold law's
//! analytic tracking lag. (The 3-DOF ↔ 6-DOF consistency of the hold on aerodynamic angles:
//! `val_mission.rs`.)

#![allow(clippy::unwrap_used)] // tests may unwrap

use std::path::{Path, PathBuf};

use lvsim::math::Vec3;
use lvsim::math::frames::Body;
use lvsim::sim::case::load_case;
use lvsim::sim::dynamics::{
    RCS_HOLD_OMEGA_RAD_S, SURFACE_HOLD_OMEGA_RAD_S, TVC_HOLD_OMEGA_RAD_S, surface_allocation,
};
use lvsim::sim::run::{RunResult, Status, run};
use lvsim::vehicle::aero::{AeroDatabase, AeroInput, MAX_SURFACES};
use lvsim::vehicle::aero_file::load_aero_file;

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// The glider's linear pitching moment (glider.aero.toml), per degree.
const CM0: f64 = 0.01;
const CM_ALPHA: f64 = -0.004;
const CM_DELTA: f64 = -0.008;

/// The analytic trim deflection (deg) at angle of attack `alpha_deg`: Cm = 0.
fn trim_deg(alpha_deg: f64) -> f64 {
    -(CM0 + CM_ALPHA * alpha_deg) / CM_DELTA
}

/// A 6-DOF case for the glider `vehicle` (in `dir`) on the flat test Earth: 10 km, 250 m/s,
/// level, nose at `alpha0_deg`, holding `controls` through `hold` for `end_s` seconds.
fn case_text(vehicle: &Path, alpha0_deg: f64, hold: &str, controls: &str, end_s: f64) -> String {
    let env = std::fs::read_to_string(data().join("dynamics/flat.env.toml")).unwrap();
    format!(
        "[case]\nname = \"surface hold\"\ndof = 6\nvehicle = \"{}\"\noutput_step_s = 0.1\n\n\
         [environment]\n{env}\n[initial]\nlatitude_deg = 0.0\nlongitude_deg = 0.0\n\
         altitude_m = 10000.0\nspeed_m_s = 250.0\nflight_path_deg = 0.0\nheading_deg = 0.0\n\
         euler_deg = [0.0, {alpha0_deg}, 0.0]\nbody_rates_deg_s = [0.0, 0.0, 0.0]\n\
         body_rates_relative_to = \"earth\"\n\n[[phase]]\nname = \"hold\"\nstages = [\"glider\"]\n\
         aero_stage = \"glider\"\nintegrator = {{ method = \"rk4\", step_s = 0.01 }}\n\
         attitude_hold = \"{hold}\"\ncontrols = {{ {controls} }}\n[[phase.end]]\n\
         signal = \"time_s\"\nvalue = {end_s}\ndirection = \"rising\"\nthen = \"stop\"\n",
        vehicle.display()
    )
}

/// Writes `text` as a case in a fresh temporary directory, loads and runs it.
fn fly(tag: &str, text: &str) -> RunResult {
    let dir = std::env::temp_dir().join(format!("lvsim-surf-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("case.toml");
    std::fs::write(&p, text).unwrap();
    let r = run(&load_case(&p).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    r
}

fn glider_db() -> AeroDatabase {
    load_aero_file(&data().join("surface_hold/glider.aero.toml")).unwrap()
}

fn input(db: &AeroDatabase, alpha_deg: f64, deflection_deg: &[f64]) -> AeroInput {
    let mut deflection = [0.0; MAX_SURFACES];
    for (d, v) in deflection.iter_mut().zip(deflection_deg) {
        *d = v.to_radians();
    }
    assert_eq!(deflection_deg.len(), db.surfaces.len());
    AeroInput {
        mach: 6.0,
        alpha: alpha_deg.to_radians(),
        beta: 0.01,
        airspeed: 1800.0,
        qbar: 4.0e4,
        altitude: 30e3,
        reynolds: 0.0,
        omega_b: Vec3::new(0.01, -0.02, 0.005),
        deflection,
    }
}

fn moment(db: &AeroDatabase, i: &AeroInput, cg: &Vec3<Body>) -> Vec3<Body> {
    db.evaluate(i, cg).unwrap().moment_cg_b
}

/// The winged-cone's elevon and rudder tables are linear in δ between breakpoints, so within
/// a cell the exact (dual-number) effectiveness makes the allocated deflections deliver the
/// requested moment to round-off of the ~1e6 N·m moments and the 3×3 pseudo-inverse
/// (measured 5e-16 relative; bound 1e-12).
const ALLOC_REL_TOL: f64 = 1e-12;

#[test]
fn surface_allocation_delivers_the_requested_moment() {
    // The winged-cone: elevons (left, right) and rudder give roll, pitch and yaw (rank 3).
    let db = load_aero_file(
        &PathBuf::from(env!("CARGO_MANIFEST_DIR"))
            .join("../../examples/vehicles/winged-cone.aero.toml"),
    )
    .unwrap();
    let cg = Vec3::<Body>::new(-42.278808, 0.0, 0.0);
    // Deflections inside their cells ([−5°, 0°] for the elevons, [0°, 5°] for the rudder): at
    // a breakpoint the derivative is that of one side.
    let at = input(&db, 5.0, &[-2.0, -2.0, 2.0]);
    let m0 = moment(&db, &at, &cg);
    // A request small enough to keep every surface inside the table cell it starts in.
    let need = Vec3::<Body>::new(2.0e4, -5.0e4, 1.0e4);
    let d = surface_allocation(&db, &at, &cg, &need).unwrap();
    let mut steered = at;
    steered.deflection = d;
    let got = moment(&db, &steered, &cg) - m0;
    let err = (got - need).norm() / need.norm();
    println!(
        "winged-cone allocation: δ = {:.4?}°, |ΔM − M_req|/|M_req| = {err:.2e}",
        d[..3].iter().map(|x| x.to_degrees()).collect::<Vec<_>>()
    );
    assert!(err < ALLOC_REL_TOL, "{err:e}");

    // The glider's single elevator has pitch authority only (rank 1): the pitch moment is met,
    // roll and yaw get nothing (the least-squares solution), and nothing panics.
    let g = glider_db();
    let at = input(&g, 5.0, &[0.0]);
    let cg = Vec3::<Body>::zeros();
    let m0 = moment(&g, &at, &cg);
    let need = Vec3::<Body>::new(3.0e3, -2.0e3, 1.0e3);
    let d = surface_allocation(&g, &at, &cg, &need).unwrap();
    let mut steered = at;
    steered.deflection = d;
    let got = moment(&g, &steered, &cg) - m0;
    println!(
        "glider allocation: δ = {:.4}°, ΔM = {:?}",
        d[0].to_degrees(),
        got
    );
    assert!((got.y() - need.y()).abs() < ALLOC_REL_TOL * need.norm());
    assert!(got.x() == 0.0 && got.z() == 0.0);
    // The analytic answer: ΔM_y = q̄ S l Cmδ Δδ (Cmδ per degree).
    let want = need.y() / (4.0e4 * 2.0 * 1.0 * CM_DELTA);
    assert!(
        (d[0].to_degrees() - want).abs() < 1e-12,
        "{}",
        d[0].to_degrees()
    );

    // Without authority (q̄ = 0) the scheduled deflections stay.
    let mut still = at;
    still.qbar = 0.0;
    still.deflection[0] = 2.0_f64.to_radians();
    let d = surface_allocation(&g, &still, &cg, &need).unwrap();
    assert_eq!(d[0], 2.0_f64.to_radians());
}

/// Three surfaces with linear, rank-3 effectiveness (an inline test database): left and right
/// elevons for roll (±0.003 /deg) and pitch (−0.004 /deg each), a rudder for yaw (0.002 /deg).
const THREE_SURFACES: &str = r#"
[aero]
name = "three linear surfaces"
force_axes = "wind"
reference_area_m2 = 2.0
reference_length_m = { roll = 1.0, pitch = 1.0, yaw = 1.0 }
moment_reference_m = [0.0, 0.0, 0.0]
[[aero.surface]]
name = "left"
limits_deg = [-10.0, 10.0]
[[aero.surface]]
name = "right"
limits_deg = [-10.0, 10.0]
[[aero.surface]]
name = "rudder"
limits_deg = [-10.0, 10.0]
[[aero.term]]
name = "Cl_left"
coefficient = "roll"
inputs = ["left_deg"]
polynomial = [0.0, 0.003]
[[aero.term]]
name = "Cl_right"
coefficient = "roll"
inputs = ["right_deg"]
polynomial = [0.0, -0.003]
[[aero.term]]
name = "Cm_left"
coefficient = "pitch"
inputs = ["left_deg"]
polynomial = [0.0, -0.004]
[[aero.term]]
name = "Cm_right"
coefficient = "pitch"
inputs = ["right_deg"]
polynomial = [0.0, -0.004]
[[aero.term]]
name = "Cn_rudder"
coefficient = "yaw"
inputs = ["rudder_deg"]
polynomial = [0.0, 0.002]
"#;

#[test]
fn surface_allocation_redistributes_past_a_stop() {
    let dir = std::env::temp_dir().join(format!("lvsim-surf-three-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("three.aero.toml");
    std::fs::write(&p, THREE_SURFACES).unwrap();
    let db = load_aero_file(&p).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let at = input(&db, 5.0, &[0.0, 0.0, 0.0]);
    let cg = Vec3::<Body>::zeros();
    let qsl = 4.0e4 * 2.0; // q̄ S l (N·m per unit coefficient)
    // Roll for δL − δR = 4°, pitch for δL + δR = −18°, yaw for δr = 3°: unconstrained
    // δL = −7°, δR = −11°, past the right elevon's −10° stop.
    let need = Vec3::<Body>::new(qsl * 0.003 * 4.0, qsl * -0.004 * -18.0, qsl * 0.002 * 3.0);
    let d = surface_allocation(&db, &at, &cg, &need).unwrap();
    let deg: Vec<f64> = d[..3].iter().map(|x| x.to_degrees()).collect();
    let mut steered = at;
    steered.deflection = d;
    let got = moment(&db, &steered, &cg);
    // The plain pseudo-inverse solution clamped at the stops, for comparison.
    let mut clamped = at;
    for (k, v) in [-7.0_f64, -10.0, 3.0].iter().enumerate() {
        clamped.deflection[k] = v.to_radians();
    }
    let res = (got - need).norm();
    let res_clamped = (moment(&db, &clamped, &cg) - need).norm();
    println!(
        "redistribution: δ = {deg:.4?}°, |ΔM − M_req| = {res:.1} N·m (clamped pseudo-inverse \
         {res_clamped:.1} N·m)"
    );
    assert!(deg.iter().all(|x| x.abs() <= 10.0 + 1e-12));
    assert!((deg[1] + 10.0).abs() < 1e-12, "right elevon at its stop");
    // The left elevon then minimizes the roll and pitch residual |0.003 (δL + 6)|² +
    // |0.004 (δL + 8)|² (q̄ S l factored out): δL = −(9·6 + 16·8)/25 = −7.28°.
    assert!((deg[0] + 7.28).abs() < 1e-9, "{}", deg[0]);
    assert!(
        (got.z() - need.z()).abs() < ALLOC_REL_TOL * need.norm(),
        "yaw met"
    );
    assert!(res < res_clamped, "{res} ≥ {res_clamped}");
}

/// After the transient (10 s, five time constants 2/ωₙ of the hold's critically damped error
/// plus the glide's slow phugoid start), the remaining hold moment is I·ω̇_cmd with ω̇_cmd the
/// slow change of the flight path's turn rate (|q̇| < 1e-3 rad/s², I_yy = 1300 kg·m²: ~1 N·m),
/// against an elevator of q̄ S l Cmδ ≈ 200 N·m/deg: a trim offset below ~0.005°. Bound 0.01°.
const TRIM_TOL_DEG: f64 = 0.01;
/// The hold lags a target that turns at the flight-path rate q by sin(α_cmd − α) = 2q/ωₙ
/// (the critically damped law's ramp error). After the transient the flown α follows that law
/// to the neglected q̇ term (2q̇/ωₙ² < 1e-4 rad); bound 0.01°.
const LAG_LAW_TOL_DEG: f64 = 0.01;
/// Quaternion and Euler-angle attitude states integrate the same motion with different
/// truncation errors (RK4 at 0.01 s): the deflections agree to round-off and truncation
/// (measured 8.6e-13°; bound 1e-9°).
const STATES_DELTA_TOL_DEG: f64 = 1e-9;
/// Settling time (s) before the steady-state checks.
const SETTLE_S: f64 = 10.0;

#[test]
fn val_surface_hold_trims_the_elevator_analytically() {
    let vehicle = data().join("surface_hold/glider.vehicle.toml");
    let alpha_cmd = 5.0;
    let r = fly(
        "trim",
        &case_text(&vehicle, 6.0, "surfaces", "alpha_deg = 5.0", 30.0),
    );
    assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
    let t = r.column("time_s").unwrap();
    let alpha = r.column("alpha_deg").unwrap();
    let delta = r.column("delta_elevator_deg").unwrap();
    let q = r.column("q_deg_s").unwrap();
    // The start (1° off the command, δ = 0) needs the elevator: it moves.
    assert!(delta[1].abs() > 0.1, "δ = {}° at {} s", delta[1], t[1]);
    let (mut worst_trim, mut worst_lag, mut worst_err) = (0.0_f64, 0.0_f64, 0.0_f64);
    for k in 0..t.len() {
        assert!(delta[k].abs() <= 10.0 && alpha[k].is_finite());
        if t[k] < SETTLE_S {
            continue;
        }
        worst_trim = worst_trim.max((delta[k] - trim_deg(alpha[k])).abs());
        let lag = (2.0 * q[k].to_radians() / SURFACE_HOLD_OMEGA_RAD_S)
            .asin()
            .to_degrees();
        worst_lag = worst_lag.max((alpha_cmd - alpha[k] - lag).abs());
        worst_err = worst_err.max((alpha[k] - alpha_cmd).abs());
    }
    let n = t.len() - 1;
    println!(
        "surface hold at α = 5°: after {SETTLE_S} s |δ − δ_trim(α)| ≤ {worst_trim:.2e}°, \
         |α_cmd − α − lag| ≤ {worst_lag:.2e}°, |α − α_cmd| ≤ {worst_err:.3}°; at {} s \
         α = {:.4}°, δ = {:.4}° (trim {:.4}°), q = {:.4}°/s",
        t[n],
        alpha[n],
        delta[n],
        trim_deg(alpha[n]),
        q[n]
    );
    assert!(worst_trim < TRIM_TOL_DEG, "{worst_trim}");
    assert!(worst_lag < LAG_LAW_TOL_DEG, "{worst_lag}");
    // The same with Euler-angle attitude states: the same flight (the attitude states agree
    // to the integrator's round-off) and the steered deflections in its outputs too.
    let text = case_text(&vehicle, 6.0, "surfaces", "alpha_deg = 5.0", 30.0)
        .replace("dof = 6", "dof = 6\nattitude_states = \"euler\"");
    let re = fly("trim-euler", &text);
    let de = re.column("delta_elevator_deg").unwrap();
    let worst = de
        .iter()
        .zip(&delta)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("Euler-angle states: max |Δδ| against the quaternion run {worst:.1e}°");
    assert!(worst < STATES_DELTA_TOL_DEG, "{worst}");
}

/// The saturated glider flies δ at its stop, α where Cm(α, δ_stop) = 0; the residual from the
/// pitch oscillation (undamped but for the lift's plunge damping, ζ ≈ 0.1) after 30 s and
/// the turn rate's moment: bound 0.05°.
const SATURATED_ALPHA_TOL_DEG: f64 = 0.05;

#[test]
fn surface_hold_beyond_the_travel_pins_the_surface_at_its_stop() {
    // The glider with ±1° of elevator: α = 5° needs −1.25°.
    let dir = std::env::temp_dir().join(format!("lvsim-surf-tight-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = data().join("surface_hold");
    std::fs::copy(
        src.join("glider.vehicle.toml"),
        dir.join("glider.vehicle.toml"),
    )
    .unwrap();
    let aero = std::fs::read_to_string(src.join("glider.aero.toml")).unwrap();
    assert!(aero.contains("limits_deg = [-10.0, 10.0]"));
    std::fs::write(
        dir.join("glider.aero.toml"),
        aero.replace("limits_deg = [-10.0, 10.0]", "limits_deg = [-1.0, 1.0]"),
    )
    .unwrap();
    let r = fly(
        "tight",
        &case_text(
            &dir.join("glider.vehicle.toml"),
            5.0,
            "surfaces",
            "alpha_deg = 5.0",
            30.0,
        ),
    );
    let _ = std::fs::remove_dir_all(&dir);
    assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
    let t = r.column("time_s").unwrap();
    let alpha = r.column("alpha_deg").unwrap();
    let delta = r.column("delta_elevator_deg").unwrap();
    assert!(alpha.iter().chain(&delta).all(|x| x.is_finite()));
    assert!(delta.iter().all(|d| d.abs() <= 1.0 + 1e-12));
    let pinned = delta.iter().filter(|d| **d == -1.0).count();
    // α where Cm(α, δ_stop) = 0 at the stop δ_stop = −1°.
    let delta_stop = -1.0;
    let alpha_stop = -(CM0 + CM_DELTA * delta_stop) / CM_ALPHA;
    let n = t.len() - 1;
    println!(
        "saturated surface hold: δ at the −1° stop in {pinned} of {} rows; at {} s α = {:.4}° \
         (Cm = 0 at the stop: {alpha_stop:.4}°, commanded 5°)",
        t.len(),
        t[n],
        alpha[n]
    );
    assert!(pinned > t.len() * 9 / 10, "{pinned}");
    assert!((alpha[n] - alpha_stop).abs() < SATURATED_ALPHA_TOL_DEG);
}

#[test]
fn surfaces_hold_without_surfaces_is_a_named_error() {
    let dir = std::env::temp_dir().join(format!("lvsim-surf-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let glider = data().join("surface_hold/glider.vehicle.toml");
    let ball =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/jsbsim-ball.toml");
    let base = case_text(&glider, 5.0, "surfaces", "alpha_deg = 5.0", 1.0);
    let cases: Vec<(String, &str, &str)> = vec![
        // An aerodynamic database without surfaces (the ball's).
        (
            base.replace(&glider.display().to_string(), &ball.display().to_string())
                .replace("\"glider\"", "\"ball\""),
            "phase[0].attitude_hold",
            "surfaces",
        ),
        // No aerodynamic stage.
        (
            base.replace("aero_stage = \"glider\"", "aero_stage = \"none\""),
            "phase[0].attitude_hold",
            "surfaces",
        ),
        // A hold without a commanded attitude.
        (
            base.replace("alpha_deg = 5.0", "deflection_deg = { elevator = 1.0 }"),
            "phase[0].attitude_hold",
            "commanded attitude",
        ),
        // A hold in 3-DOF.
        (
            base.replace("dof = 6", "dof = 3"),
            "phase[0].attitude_hold",
            "6-DOF",
        ),
        // An unknown actuator.
        (
            base.replace("\"surfaces\"", "\"flaps\""),
            "phase[0].attitude_hold",
            "expected ideal_moment, tvc, rcs or surfaces",
        ),
    ];
    for (k, (text, key, what)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{k}.toml"));
        std::fs::write(&p, text).unwrap();
        let e = load_case(&p).unwrap_err().to_string();
        println!("{e}");
        assert!(e.contains(key) && e.contains(what), "case {k}: {e}");
        assert!(
            e.contains(&p.display().to_string()),
            "case {k} names the file: {e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn aero_angle_hold_without_airspeed_is_a_named_failure() {
    // At rest in still air the air-relative flight path, and so the target, is undefined.
    let vehicle = data().join("surface_hold/glider.vehicle.toml");
    let text = case_text(&vehicle, 5.0, "ideal_moment", "alpha_deg = 5.0", 1.0)
        .replace("speed_m_s = 250.0", "speed_m_s = 0.0");
    let r = fly("still", &text);
    println!("{:?}", r.status);
    match &r.status {
        Status::Failed { reason, .. } => {
            assert!(reason.contains("flight path is undefined"), "{reason}")
        }
        s => panic!("expected a failure, got {s:?}"),
    }
}

/// The RCS and TVC holds on α: after the start transient the hold law's steady tracking of the
/// rotating flight path leaves α behind the command by the analytic lag asin(2q/ωₙ) (as for
/// the surface hold above), here with ωₙ = 2 rad/s. The RCS request is allocated once per
/// 0.01-s step (sample and hold) and the TVC hold acts through the thrust's lateral component
/// (whose force also rotates the path, q ≈ 0.45°/s): bound 0.02° on the law's residual
/// (measured 2.8e-3° RCS, 5.1e-3° TVC; the lag formula is the steady state of a constant-rate
/// target). A hold that ignored the aerodynamic moment (≈ 260 N·m at 5°) would sit
/// M / (I_yy ωₙ²) ≈ 2.8° off.
const RCS_TVC_LAG_LAW_TOL_DEG: f64 = 0.02;
/// The start is 1° off the command; the critically damped law at ωₙ = 2 rad/s has decayed to
/// (1 + ωₙt) e^{−ωₙt} ≈ 2e-7 of it after 10 s.
const RCS_TVC_SETTLE_S: f64 = 10.0;

#[test]
fn val_aero_angle_hold_through_rcs_and_tvc_follows_the_hold_law() {
    for (hold, vehicle, extra, omega, actuator) in [
        (
            "rcs",
            "glider_rcs.vehicle.toml",
            "",
            RCS_HOLD_OMEGA_RAD_S,
            "rcs_mass_flow_kg_s",
        ),
        (
            "tvc",
            "glider_tvc.vehicle.toml",
            "throttle = 1.0, ",
            TVC_HOLD_OMEGA_RAD_S,
            "gimbal_pitch_deg",
        ),
    ] {
        let vehicle = data().join("surface_hold").join(vehicle);
        let mut text = case_text(
            &vehicle,
            6.0,
            hold,
            &format!("{extra}alpha_deg = 5.0"),
            30.0,
        );
        if hold == "tvc" {
            text = text.replace(
                "aero_stage = \"glider\"\n",
                "aero_stage = \"glider\"\nburning_tank = \"glider.propellant\"\n",
            );
        }
        let r = fly(hold, &text);
        assert!(
            matches!(r.status, Status::Stopped { .. }),
            "{hold}: {:?}",
            r.status
        );
        let t = r.column("time_s").unwrap();
        let alpha = r.column("alpha_deg").unwrap();
        let q = r.column("q_deg_s").unwrap();
        let act = r.column(actuator).unwrap();
        // The actuator works: the aerodynamic moment (Cm ≈ −0.01 at 5°) must be held off.
        assert!(
            act[t.len() / 2].abs() > 1e-3,
            "{hold}: {actuator} = {} at {} s",
            act[t.len() / 2],
            t[t.len() / 2]
        );
        let mut worst: f64 = 0.0;
        for k in 0..t.len() {
            assert!(alpha[k].is_finite(), "{hold}: α at {} s", t[k]);
            if t[k] < RCS_TVC_SETTLE_S {
                continue;
            }
            let lag = (2.0 * q[k].to_radians() / omega).asin().to_degrees();
            worst = worst.max((5.0 - alpha[k] - lag).abs());
        }
        let n = t.len() - 1;
        println!(
            "{hold} hold at α = 5°: after {RCS_TVC_SETTLE_S} s |α_cmd − α − lag| ≤ {worst:.2e}°; \
             at {} s α = {:.4}°, q = {:.4}°/s, {actuator} = {:.4}",
            t[n], alpha[n], q[n], act[n]
        );
        assert!(worst < RCS_TVC_LAG_LAW_TOL_DEG, "{hold}: {worst}");
    }
}
