//! Multi-phase missions with separation: the shipped two-stage example flies to orbit; mass is
//! conserved across the split and both bodies continue from the same state.

#![allow(clippy::unwrap_used)] // tests may unwrap

use std::path::PathBuf;

use lvsim::sim::case::load_case;
use lvsim::sim::run::{Status, run};

/// Mass bookkeeping across the split: sums of O(1e5) kg, exact to round-off.
const MASS_TOL_KG: f64 = 1e-6;
/// The separated body starts at the stack's state; positions agree exactly, velocities differ
/// by the separation Δv (1 m/s).
const STATE_TOL: f64 = 1e-9;

#[test]
fn val_two_stage_separation_conserves_mass_and_state() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/two-stage-to-orbit.toml");
    let r = run(&load_case(&path).unwrap());
    assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
    let (name, booster) = &r.branches[0];
    assert_eq!(name, "booster");
    assert_eq!(booster.status, Status::GroundImpact);
    let t_sep = r
        .events
        .iter()
        .find(|e| e.event.contains("separation"))
        .unwrap()
        .t;
    // Rows at the separation time: end of the stack's phase, start of the upper stage's.
    let time = r.column("time_s").unwrap();
    let mass = r.column("mass_kg").unwrap();
    let alt = r.column("altitude_m").unwrap();
    let speed = r.column("speed_m_s").unwrap();
    let at: Vec<usize> = (0..time.len())
        .filter(|&k| (time[k] - t_sep).abs() < 1e-12)
        .collect();
    assert_eq!(at.len(), 2, "stack end and upper-stage start rows");
    let (stack, upper) = (mass[at[0]], mass[at[1]]);
    let b_mass = booster.column("mass_kg").unwrap()[0];
    assert!(
        (stack - upper - b_mass).abs() < MASS_TOL_KG,
        "{stack} ≠ {upper} + {b_mass}"
    );
    assert!(
        (stack - (25_600.0 + 22_000.0 + 92_670.0)).abs() < MASS_TOL_KG,
        "first stage burnt out: {stack}"
    );
    let b_alt = booster.column("altitude_m").unwrap()[0];
    assert!((b_alt - alt[at[1]]).abs() < STATE_TOL * alt[at[1]]);
    // The separation Δv is 1 m/s along the stack's −x body axis: |Δv_N| = 1, and the booster
    // is slower (the body axis is within a few degrees of the velocity).
    let dv: f64 = ["v_north_m_s", "v_east_m_s", "v_down_m_s"]
        .iter()
        .map(|c| (r.column(c).unwrap()[at[1]] - booster.column(c).unwrap()[0]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!((dv - 1.0).abs() < STATE_TOL, "|Δv| = {dv}");
    assert!(speed[at[1]] > booster.column("speed_m_s").unwrap()[0]);
    // The upper stage reaches orbit: one revolution later it is still above 200 km.
    let min_coast_alt = alt
        .iter()
        .zip(r.column("phase_index").unwrap())
        .filter(|(_, p)| *p == 2.0)
        .map(|(a, _)| *a)
        .fold(f64::INFINITY, f64::min);
    println!(
        "separation at {t_sep:.3} s; coast perigee altitude {min_coast_alt:.0} m; booster impact at {:.1} s",
        booster.t_final
    );
    assert!(min_coast_alt > 200e3);
}

/// Flies an example case (3-DOF) and its 6-DOF copy: `dof = 6`, the vehicle path made
/// absolute (the copy lives in a temporary directory), the integrator's `atol` table (given
/// as it stands in the file) extended by the quaternion and body-rate groups, and the `extra`
/// rewrites (first occurrence each). Returns the (3-DOF, 6-DOF) results.
fn run_three_and_six_dof(
    example: &str,
    atol: &str,
    extra: &[(&str, &str)],
) -> (lvsim::sim::run::RunResult, lvsim::sim::run::RunResult) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(example);
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains(atol) && text.contains("dof = 3"),
        "{example}: the rewrite no longer matches the file"
    );
    let mut six = text
        .replace("dof = 3", "dof = 6")
        .replace(
            "vehicle = \"vehicles/",
            &format!(
                "vehicle = \"{}/",
                path.parent().unwrap().join("vehicles").display()
            ),
        )
        .replace(
            atol,
            &atol.replace(
                ", mass_kg",
                ", quaternion = 1e-9, rate_rad_s = 1e-9, mass_kg",
            ),
        );
    for (from, to) in extra {
        assert!(six.contains(from), "{example}: `{from}` not found");
        six = six.replacen(from, to, 1);
    }
    let dir = std::env::temp_dir().join(format!(
        "lvsim-6dof-{}-{}",
        example.replace(['/', '.'], "_"),
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let p6 = dir.join("six.toml");
    std::fs::write(&p6, six).unwrap();
    let r6 = run(&load_case(&p6).unwrap());
    let r3 = run(&load_case(&path).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    (r3, r6)
}

/// 3-DOF ↔ 6-DOF consistency on the launcher: the 6-DOF model holding the 3-DOF's pitch
/// programme by its attitude hold lags the command by 2/ωₙ (0.05 s at ωₙ = 40 rad/s, i.e.
/// ~0.03° at the programme's 0.6°/s); over the 147 s burn at ~30 m/s² that tilt moves the
/// trajectory by tens of metres. The difference scales with the lag — measured at burnout:
/// 152 m / 2.0 m/s at ωₙ = 10, 38 m / 0.5 m/s at ωₙ = 40 — so the 6-DOF converges to the
/// 3-DOF as the hold tightens. Bound: the ωₙ = 40 figures with margin.
const DOF_ALTITUDE_TOL_M: f64 = 50.0;
/// Speed agreement at burnout (m/s), see [`DOF_ALTITUDE_TOL_M`].
const DOF_SPEED_TOL_M_S: f64 = 1.0;

#[test]
fn val_six_dof_with_attitude_hold_reproduces_three_dof_ascent() {
    let (r3, r6) = run_three_and_six_dof(
        "two-stage-to-orbit.toml",
        "atol = { position_m = 1e-4, velocity_m_s = 1e-7, mass_kg = 1e-3 }",
        &[],
    );
    let at_meco = |r: &lvsim::sim::run::RunResult, c: &str| {
        let t_sep = r.events[0].t;
        let time = r.column("time_s").unwrap();
        let k = (0..time.len())
            .find(|&k| (time[k] - t_sep).abs() < 1e-9)
            .unwrap();
        (t_sep, r.column(c).unwrap()[k])
    };
    let (t3, h3) = at_meco(&r3, "altitude_m");
    let (t6, h6) = at_meco(&r6, "altitude_m");
    let (_, v3) = at_meco(&r3, "speed_m_s");
    let (_, v6) = at_meco(&r6, "speed_m_s");
    println!("burnout: 3-DOF t {t3:.3} h {h3:.1} V {v3:.2}; 6-DOF t {t6:.3} h {h6:.1} V {v6:.2}");
    assert!((t3 - t6).abs() < 1e-6, "same burn time (same mass flow)");
    assert!((h3 - h6).abs() < DOF_ALTITUDE_TOL_M);
    assert!((v3 - v6).abs() < DOF_SPEED_TOL_M_S);
}

/// 3-DOF ↔ 6-DOF consistency on the winged-cone glide (Mach 8 → 2, 750 s): the 6-DOF model
/// holding the 3-DOF's α = 6° (β = μ = 0) by its attitude hold on aerodynamic angles (ideal
/// moment, ωₙ = 40 rad/s) lags the turning flight path by sin⁻¹(2q/ωₙ) (≤ 0.02° at the
/// phugoid's |q| ≤ 0.4°/s), which changes the lift by ~0.3 % at times; the damping derivatives
/// act on moments only, which the hold cancels. The difference scales with the lag — measured
/// max over the same-time rows: 281 m / 6.8 m/s / 0.51° (γ) at ωₙ = 10, 71 m / 1.69 m/s /
/// 0.13° at 40, 17.8 m / 0.43 m/s / 0.033° at 160 rad/s; the Mach-2 event 1.53 / 0.385 /
/// 0.096 s earlier — so the 6-DOF converges to the 3-DOF as 1/ωₙ. Bounds: the ωₙ = 40
/// figures with margin.
const GLIDE_ALTITUDE_TOL_M: f64 = 100.0;
/// Speed agreement (m/s), see [`GLIDE_ALTITUDE_TOL_M`].
const GLIDE_SPEED_TOL_M_S: f64 = 2.5;
/// Mach-2 event time agreement (s), see [`GLIDE_ALTITUDE_TOL_M`].
const GLIDE_EVENT_TOL_S: f64 = 0.6;
/// The flown α after the first second: within the lag 2q/ωₙ ≤ 0.02° of the command (measured
/// 0.0206°); bound 0.03°.
const GLIDE_ALPHA_TOL_DEG: f64 = 0.03;

#[test]
fn val_six_dof_holding_alpha_reproduces_three_dof_glide() {
    let (r3, r6) = run_three_and_six_dof(
        "winged-cone-glide.toml",
        "atol = { position_m = 1e-3, velocity_m_s = 1e-6, mass_kg = 1e-3 }",
        &[],
    );
    let stop = Status::Stopped {
        event: "Mach 2".into(),
    };
    assert_eq!(r3.status, stop);
    assert_eq!(r6.status, stop);
    let (t3, t6) = (r3.t_final, r6.t_final);
    // Rows at the same times (the output grid, 1 s) up to the earlier event.
    let (time3, time6) = (r3.column("time_s").unwrap(), r6.column("time_s").unwrap());
    let (h3, h6) = (
        r3.column("altitude_m").unwrap(),
        r6.column("altitude_m").unwrap(),
    );
    let (v3, v6) = (
        r3.column("speed_m_s").unwrap(),
        r6.column("speed_m_s").unwrap(),
    );
    let (g3, g6) = (
        r3.column("flight_path_angle_deg").unwrap(),
        r6.column("flight_path_angle_deg").unwrap(),
    );
    let (mut dh, mut dv, mut dg) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut worst_at = 0.0;
    let n = time3.len().min(time6.len()) - 1;
    for (k, t) in time3.iter().enumerate().take(n) {
        assert_eq!(*t, time6[k]);
        if (h6[k] - h3[k]).abs() > dh {
            worst_at = *t;
        }
        dh = dh.max((h6[k] - h3[k]).abs());
        dv = dv.max((v6[k] - v3[k]).abs());
        dg = dg.max((g6[k] - g3[k]).abs());
    }
    let alpha = r6.column("alpha_deg").unwrap();
    let q = r6.column("q_deg_s").unwrap();
    let worst_alpha = alpha
        .iter()
        .zip(&time6)
        .filter(|(_, t)| **t >= 1.0)
        .map(|(a, _)| (a - 6.0).abs())
        .fold(0.0, f64::max);
    let worst_q = q.iter().map(|x| x.abs()).fold(0.0, f64::max);
    println!(
        "glide to Mach 2: event at 3-DOF {t3:.3} s, 6-DOF {t6:.3} s; same-time rows: \
         |Δh| ≤ {dh:.3} m (at {worst_at} s), |ΔV| ≤ {dv:.4} m/s, |Δγ| ≤ {dg:.2e}°; \
         6-DOF |α − 6°| ≤ {worst_alpha:.2e}° after 1 s, |q| ≤ {worst_q:.3}°/s"
    );
    assert!((t3 - t6).abs() < GLIDE_EVENT_TOL_S);
    assert!(dh < GLIDE_ALTITUDE_TOL_M);
    assert!(dv < GLIDE_SPEED_TOL_M_S);
    assert!(worst_alpha < GLIDE_ALPHA_TOL_DEG);
}

#[test]
fn tank_signals_follow_the_propellant() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/two-stage-to-orbit.toml");
    let r = run(&load_case(&path).unwrap());
    let first = r.column("first.propellant_propellant_kg").unwrap();
    let second = r.column("second.propellant_propellant_kg").unwrap();
    let phase = r.column("phase_index").unwrap();
    assert_eq!(first[0], 395_700.0);
    assert_eq!(second[0], 92_670.0);
    // After separation the first stage's tank is not part of the main body: NaN there.
    let k = phase.iter().position(|p| *p == 1.0).unwrap();
    assert!(first[k].is_nan() && second[k] > 0.0);
    // The booster carries its (empty) tank.
    let b = r.branches[0]
        .1
        .column("first.propellant_propellant_kg")
        .unwrap();
    assert!(b[0].abs() < MASS_TOL_KG);
}

/// Events located on the dense output to 1e-12 s; Mach changes by < 0.1 /s here, so the Mach
/// at the event equals the threshold to ~1e-10 (the interpolated state) — bound with margin.
const MACH_EVENT_TOL: f64 = 1e-6;

#[test]
fn winged_cone_glide_stops_on_a_mach_event_with_its_deflections() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/winged-cone-glide.toml");
    let r = run(&load_case(&path).unwrap());
    assert_eq!(
        r.status,
        Status::Stopped {
            event: "Mach 2".into()
        }
    );
    let mach = *r.column("mach").unwrap().last().unwrap();
    assert!((mach - 2.0).abs() < MACH_EVENT_TOL, "{mach}");
    // The table database flies: lift and drag non-zero, elevons at their commanded −2°.
    assert!(r.column("CL").unwrap().iter().all(|c| *c > 0.0));
    assert!(
        r.column("delta_elevon_left_deg")
            .unwrap()
            .iter()
            .all(|d| (*d + 2.0).abs() < 1e-12)
    );
    assert!(
        r.column("delta_rudder_deg")
            .unwrap()
            .iter()
            .all(|d| *d == 0.0)
    );
}

/// A pitch programme against altitude: the 3-DOF attitude is imposed, so the pitch written at
/// every row is the table's value at that row's altitude (round-off of the linear lookup).
const SCHEDULE_TOL_DEG: f64 = 1e-9;

#[test]
fn control_schedule_against_altitude() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/two-stage-to-orbit.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let from = "pitch_deg = { time_s = [0.0, 10.0, 40.0, 80.0, 120.0, 150.0], value = [90.0, 90.0, 71.0, 50.0, 35.0, 27.0] }";
    assert!(text.contains(from));
    let by_alt = text
        .replace(
            from,
            "pitch_deg = { altitude_m = [0.0, 1000.0, 60000.0], value = [90.0, 90.0, 40.0] }",
        )
        .replace(
            "vehicle = \"vehicles/",
            &format!(
                "vehicle = \"{}/",
                path.parent().unwrap().join("vehicles").display()
            ),
        );
    let dir = std::env::temp_dir().join(format!("lvsim-sched-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("alt.toml");
    std::fs::write(&p, &by_alt).unwrap();
    let r = run(&load_case(&p).unwrap());
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        by_alt.replace(
            "altitude_m = [0.0, 1000.0, 60000.0]",
            "altitude_m = [0.0, 1000.0, 60000.0], mach = [0.0, 1.0, 2.0]",
        ),
    )
    .unwrap();
    let msg = load_case(&bad).err().unwrap().to_string();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        msg.contains("phase[0].controls.pitch_deg") && msg.contains("exactly one"),
        "{msg}"
    );
    let (h, pitch, phase) = (
        r.column("altitude_m").unwrap(),
        r.column("pitch_deg").unwrap(),
        r.column("phase_index").unwrap(),
    );
    let mut checked = 0;
    for k in 0..h.len() {
        if phase[k] != 0.0 {
            break;
        }
        let expected = if h[k] <= 1000.0 {
            90.0
        } else if h[k] >= 60000.0 {
            40.0
        } else {
            90.0 - 50.0 * (h[k] - 1000.0) / 59000.0
        };
        // Pitch 90° is gimbal lock for 3-2-1 angles; compare the pitch angle only.
        assert!(
            (pitch[k] - expected).abs() < SCHEDULE_TOL_DEG,
            "h {} m: pitch {} vs {expected}",
            h[k],
            pitch[k]
        );
        checked += 1;
    }
    assert!(checked > 100);
}

#[test]
fn user_closure_control_law_in_the_api() {
    use lvsim::sim::run::CustomLaw;
    use std::sync::Arc;
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/two-stage-to-orbit.toml");
    let mut m = load_case(&path).unwrap();
    // Throttle back to 60 % above 10 km (a closure of the state's altitude): the first stage
    // then burns longer than at full throttle (146.7 s).
    m.phases[0].controls.custom = Some(CustomLaw(Arc::new(|i, c| {
        if i.altitude > 10_000.0 {
            c.throttle = 0.6;
        }
    })));
    let r = run(&m);
    let meco = r.events[0].t;
    println!("MECO with the closure: {meco:.2} s");
    assert!(meco > 160.0, "{meco}");
}

/// TVC attitude hold (ωₙ = 2 rad/s, critically damped): the steady tracking lag of a ramp is
/// 2/ωₙ · θ̇ = 1 s × up to 0.63°/s in the first-stage programme; bound with margin.
const TVC_TRACKING_DEG: f64 = 1.0;
/// First-stage gimbal limit of the vehicle file (deg).
const GIMBAL_LIMIT_DEG: f64 = 5.0;

#[test]
fn six_dof_flies_the_pitch_programme_by_tvc_within_gimbal_limits() {
    let (r3, r6) = run_three_and_six_dof(
        "two-stage-to-orbit.toml",
        "atol = { position_m = 1e-4, velocity_m_s = 1e-7, mass_kg = 1e-3 }",
        &[(
            "burning_tank = \"first.propellant\"",
            "burning_tank = \"first.propellant\"\nattitude_hold = \"tvc\"",
        )],
    );
    let (t6, p6, g6, ph6) = (
        r6.column("time_s").unwrap(),
        r6.column("pitch_deg").unwrap(),
        r6.column("gimbal_pitch_deg").unwrap(),
        r6.column("phase_index").unwrap(),
    );
    let (t3, p3) = (
        r3.column("time_s").unwrap(),
        r3.column("pitch_deg").unwrap(),
    );
    let mut worst: f64 = 0.0;
    for k in 0..t6.len() {
        if ph6[k] != 0.0 {
            break;
        }
        assert!(
            g6[k].abs() <= GIMBAL_LIMIT_DEG + 1e-12,
            "gimbal {} at {} s",
            g6[k],
            t6[k]
        );
        if t6[k] >= 20.0 && t6[k] <= 140.0 {
            let j = t3.iter().position(|t| (t - t6[k]).abs() < 1e-9).unwrap();
            worst = worst.max((p6[k] - p3[j]).abs());
        }
    }
    println!("TVC hold: max pitch − programme over 20–140 s: {worst:.3}°");
    assert!(worst < TVC_TRACKING_DEG);
}

#[test]
fn a_run_failing_part_way_keeps_what_it_computed() {
    // The winged cone is commanded past its database: its tables (policy "error") end at
    // α = 24°, reached at t = 75 s by this ramp; the run must stop there with a Failed status
    // naming the table, keeping every sample up to the failure.
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/winged-cone-glide.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("alpha_deg = 6.0,"));
    let long = text
        .replace(
            "alpha_deg = 6.0,",
            "alpha_deg = { time_s = [0.0, 100.0], value = [6.0, 30.0] },",
        )
        .replace(
            "vehicle = \"vehicles/",
            &format!(
                "vehicle = \"{}/",
                path.parent().unwrap().join("vehicles").display()
            ),
        );
    let dir = std::env::temp_dir().join(format!("lvsim-fail-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("long.toml");
    std::fs::write(&p, long).unwrap();
    let r = run(&load_case(&p).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    match &r.status {
        Status::Failed { t, reason } => {
            println!("failed at {t} s: {reason}");
            assert!(reason.contains("alpha"), "{reason}");
            assert!((*t - 75.0).abs() < 2.0, "failure near α = 24° at 75 s: {t}");
            let times = r.column("time_s").unwrap();
            assert!(times.len() >= 70 && *times.last().unwrap() <= *t + 1e-9);
        }
        other => unreachable!("expected a failure, got {other:?}"),
    }
}

/// Dryden turbulence in the flight loop: reproducible per seed, different across seeds, zero
/// without it; the sampled gust stays within 6 σ of its intensity (moderate, MIL-F-8785C low
/// altitude: σ_w = 0.1 W20 = 1.5 m/s, σ_u = σ_v up to ≈ 3 m/s near the ground), a bound a
/// Gaussian process exceeds with probability ~1e-9 per sample.
const GUST_BOUND_M_S: f64 = 6.0 * 3.0;

#[test]
fn dryden_turbulence_in_the_flight_loop() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/nesc/atmos_09_eastward_cannonball.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace(
        "\"../vehicles/",
        &format!(
            "\"{}/",
            path.parent().unwrap().join("../vehicles").display()
        ),
    );
    let dir = std::env::temp_dir().join(format!("lvsim-turb-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let with = |seed: u64| {
        let t = text.replacen(
            "[initial]",
            &format!("[environment.turbulence]\nmodel = \"dryden\"\nform = \"mil-f-8785c\"\nintensity = \"moderate\"\nseed = {seed}\n\n[initial]"),
            1,
        );
        let p = dir.join(format!("t{seed}.toml"));
        std::fs::write(&p, t).unwrap();
        run(&load_case(&p).unwrap())
    };
    let (a, b, c) = (with(1), with(1), with(2));
    let plain = run(&load_case(&path).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    let w = |r: &lvsim::sim::run::RunResult| r.column("wind_north_m_s").unwrap();
    assert_eq!(w(&a), w(&b), "same seed, same history");
    assert_ne!(w(&a), w(&c), "another seed, another history");
    assert!(w(&plain).iter().all(|v| *v == 0.0));
    let peak = ["wind_north_m_s", "wind_east_m_s", "wind_down_m_s"]
        .iter()
        .flat_map(|k| a.column(k).unwrap())
        .fold(0.0_f64, |m, v| m.max(v.abs()));
    println!(
        "peak gust component {peak:.2} m/s; altitude difference vs calm at 30 s {:.1} m",
        a.column("altitude_m").unwrap().last().unwrap()
            - plain.column("altitude_m").unwrap().last().unwrap()
    );
    assert!(peak > 0.1 && peak < GUST_BOUND_M_S, "{peak}");
}
