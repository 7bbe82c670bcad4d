//! The simulator against the NASA NESC atmospheric check cases 1, 2, 3, 6 and 9
//! (NASA/TM-2015-218675): each shipped case file (`examples/nesc/`) is flown, and at every
//! reference sample time lvsim's state lies within the envelope of the six reference tools
//! plus a stated margin, for every state column the references share. Case 2: the attitude at
//! 30 s agrees with the tools' consensus (median) to < 1e-4°.
//!
//! Printed per case and column: the largest deviation from the reference tools' mean.

#![allow(clippy::unwrap_used)] // tests may unwrap

use std::collections::BTreeMap;
use std::path::PathBuf;

use lvsim::sim::case::load_case;
use lvsim::sim::run::{Status, run};

const FT: f64 = 0.3048;

/// The envelope of the tools is widened on each side by this fraction of its own width: the
/// envelope of five or six curves is a thin sample of the tools' scatter (in case 9 the tools
/// spread by 1.2 m in altitude and lvsim sits 0.9 mm above the highest), and by a floor per
/// column kind that covers print precision and lvsim's own RK4 truncation error at 0.01 s
/// (measured against 0.0025 s: 4e-8 m in position, 2.3e-5° in attitude and 1.8e-6°/s in body
/// rates in case 3, the most demanding).
const ENVELOPE_FRACTION: f64 = 0.05;
/// Position floor (m).
const MARGIN_POSITION_M: f64 = 1e-3;
/// Velocity floor (m/s).
const MARGIN_VELOCITY_M_S: f64 = 1e-4;
/// Latitude/longitude floor (deg): ~1e-4 m on the ground.
const MARGIN_ANGLE_POS_DEG: f64 = 1e-9;
/// Euler angle floor (deg): lvsim's truncation error with margin.
const MARGIN_EULER_DEG: f64 = 1e-4;
/// Body rate floor (deg/s).
const MARGIN_RATE_DEG_S: f64 = 1e-5;
/// Case 2 requirement: attitude error at 30 s against the tools' consensus.
const CASE2_ATTITUDE_TOL_DEG: f64 = 1e-4;

/// (lvsim column, reference column, factor to SI/deg, margin, is an angle to wrap).
const COLUMNS: [(&str, &str, f64, f64, bool); 12] = [
    ("altitude_m", "altitudeMsl_ft", FT, MARGIN_POSITION_M, false),
    (
        "latitude_deg",
        "latitude_deg",
        1.0,
        MARGIN_ANGLE_POS_DEG,
        false,
    ),
    (
        "longitude_deg",
        "longitude_deg",
        1.0,
        MARGIN_ANGLE_POS_DEG,
        false,
    ),
    (
        "v_north_m_s",
        "feVelocity_ft_s_X",
        FT,
        MARGIN_VELOCITY_M_S,
        false,
    ),
    (
        "v_east_m_s",
        "feVelocity_ft_s_Y",
        FT,
        MARGIN_VELOCITY_M_S,
        false,
    ),
    (
        "v_down_m_s",
        "feVelocity_ft_s_Z",
        FT,
        MARGIN_VELOCITY_M_S,
        false,
    ),
    (
        "roll_deg",
        "eulerAngle_deg_Roll",
        1.0,
        MARGIN_EULER_DEG,
        true,
    ),
    (
        "pitch_deg",
        "eulerAngle_deg_Pitch",
        1.0,
        MARGIN_EULER_DEG,
        true,
    ),
    ("yaw_deg", "eulerAngle_deg_Yaw", 1.0, MARGIN_EULER_DEG, true),
    (
        "p_deg_s",
        "bodyAngularRateWrtEi_deg_s_Roll",
        1.0,
        MARGIN_RATE_DEG_S,
        false,
    ),
    (
        "q_deg_s",
        "bodyAngularRateWrtEi_deg_s_Pitch",
        1.0,
        MARGIN_RATE_DEG_S,
        false,
    ),
    (
        "r_deg_s",
        "bodyAngularRateWrtEi_deg_s_Yaw",
        1.0,
        MARGIN_RATE_DEG_S,
        false,
    ),
];

fn wrap(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// Reference samples: time (ms) → column → values of the tools that wrote it.
fn references(dir: &str) -> BTreeMap<i64, BTreeMap<&'static str, Vec<f64>>> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/nesc")
        .join(dir);
    let mut out: BTreeMap<i64, BTreeMap<&'static str, Vec<f64>>> = BTreeMap::new();
    for e in std::fs::read_dir(d).unwrap() {
        let p = e.unwrap().path();
        let mut rdr = csv::Reader::from_path(&p).unwrap();
        let h = rdr.headers().unwrap().clone();
        for r in rdr.records() {
            let r = r.unwrap();
            let get = |name: &str| {
                h.iter()
                    .position(|c| c == name)
                    .and_then(|i| r.get(i))
                    .and_then(|s| s.trim().parse::<f64>().ok())
            };
            let Some(t) = get("time") else { continue };
            let ms = (t * 1000.0).round() as i64;
            // Only the 0.1-s grid all tools share.
            if ms % 100 != 0 {
                continue;
            }
            let slot = out.entry(ms).or_default();
            for (_, rc, f, _, _) in COLUMNS {
                if let Some(v) = get(rc) {
                    slot.entry(rc).or_default().push(v * f);
                }
            }
        }
    }
    out
}

fn check_case(file: &str, dir: &str) -> BTreeMap<&'static str, f64> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/nesc")
        .join(file);
    let mut mission = load_case(&path).unwrap();
    // Every state column the references share (the brick's case file records only the
    // JSBSim benchmark's columns).
    mission.output_signals = None;
    let result = run(&mission);
    assert!(
        matches!(result.status, Status::Stopped { .. }),
        "{file}: {:?}",
        result.status
    );
    let times = result.column("time_s").unwrap();
    let refs = references(dir);
    let mut worst_mean: BTreeMap<&'static str, f64> = BTreeMap::new();
    for (lc, rc, _, margin, angle) in COLUMNS {
        let ours = result.column(lc).unwrap();
        for (t, v) in times.iter().zip(&ours) {
            let ms = (t * 1000.0).round() as i64;
            let Some(vals) = refs.get(&ms).and_then(|m| m.get(rc)) else {
                continue;
            };
            if vals.len() < 2 {
                continue;
            }
            let (lo, hi, mean) = if angle {
                // Envelope of the wrapped differences from lvsim's value.
                let d: Vec<f64> = vals.iter().map(|r| wrap(r - v)).collect();
                let lo = d.iter().cloned().fold(f64::INFINITY, f64::min);
                let hi = d.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                (lo + v, hi + v, v + d.iter().sum::<f64>() / d.len() as f64)
            } else {
                let lo = vals.iter().cloned().fold(f64::INFINITY, f64::min);
                let hi = vals.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                (lo, hi, vals.iter().sum::<f64>() / vals.len() as f64)
            };
            let margin = margin + ENVELOPE_FRACTION * (hi - lo);
            assert!(
                *v >= lo - margin && *v <= hi + margin,
                "{file} t = {t} s: {lc} = {v} outside the tools' envelope [{lo}, {hi}] ± {margin}"
            );
            let e = worst_mean.entry(lc).or_insert(0.0);
            *e = e.max((v - mean).abs());
        }
    }
    println!("{file}: max |lvsim − mean of the tools|:");
    for (k, v) in &worst_mean {
        println!("  {k:>16}: {v:.3e}");
    }
    worst_mean
}

#[test]
fn val_nesc_case_01_dropped_sphere() {
    check_case("atmos_01_dropped_sphere.toml", "Atmos_01_DroppedSphere");
}

#[test]
fn val_nesc_case_02_tumbling_brick() {
    check_case(
        "atmos_02_tumbling_brick.toml",
        "Atmos_02_TumblingBrickNoDamping",
    );
    // Attitude at 30 s against the median of the tools.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/nesc/atmos_02_tumbling_brick.toml");
    let r = run(&load_case(&path).unwrap());
    let refs = references("Atmos_02_TumblingBrickNoDamping");
    let at30 = &refs[&30_000];
    for (lc, rc) in [
        ("roll_deg", "eulerAngle_deg_Roll"),
        ("pitch_deg", "eulerAngle_deg_Pitch"),
        ("yaw_deg", "eulerAngle_deg_Yaw"),
    ] {
        let ours = *r.column(lc).unwrap().last().unwrap();
        let mut d: Vec<f64> = at30[rc].iter().map(|x| wrap(x - ours)).collect();
        d.sort_by(f64::total_cmp);
        let median = d[d.len() / 2];
        println!(
            "case 2 at 30 s: {lc} − median of {} tools = {median:.3e} deg",
            d.len()
        );
        assert!(
            median.abs() < CASE2_ATTITUDE_TOL_DEG,
            "{lc}: {median} deg from the consensus"
        );
    }
}

#[test]
fn val_nesc_case_03_tumbling_brick_damping() {
    check_case(
        "atmos_03_tumbling_brick_damping.toml",
        "Atmos_03_TumblingBrickDamping",
    );
}

#[test]
fn val_nesc_case_06_sphere_drag() {
    check_case(
        "atmos_06_sphere_drag.toml",
        "Atmos_06_DroppedSphereEllipsoidalNoWind",
    );
}

#[test]
fn val_nesc_case_09_eastward_cannonball() {
    check_case(
        "atmos_09_eastward_cannonball.toml",
        "Atmos_09_EastwardCannonball",
    );
}

/// Euler-angle attitude states against quaternion states on the tumbling brick: the two state
/// choices are different ODEs for the same motion, so RK4 at 0.01 s leaves them apart by its
/// truncation error (measured 7e-9° over 30 s, pitch within ±38°, far from the 90° singularity).
const EULER_VS_QUATERNION_DEG: f64 = 1e-6;

#[test]
fn val_nesc_case_02_with_euler_attitude_states() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/nesc/atmos_02_tumbling_brick.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let euler = text
        .replace("dof = 6", "dof = 6\nattitude_states = \"euler\"")
        .replace(
            "\"../vehicles/",
            &format!(
                "\"{}/",
                path.parent().unwrap().join("../vehicles").display()
            ),
        );
    let dir = std::env::temp_dir().join(format!("lvsim-euler-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let pe = dir.join("euler.toml");
    std::fs::write(&pe, euler).unwrap();
    let re = run(&load_case(&pe).unwrap());
    let rq = run(&load_case(&path).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
    for c in ["roll_deg", "pitch_deg", "yaw_deg"] {
        let worst = re
            .column(c)
            .unwrap()
            .iter()
            .zip(rq.column(c).unwrap())
            .map(|(a, b)| wrap(a - b).abs())
            .fold(0.0, f64::max);
        println!("Euler vs quaternion states, {c}: {worst:.2e} deg");
        assert!(worst < EULER_VS_QUATERNION_DEG);
    }
}

/// The fixed-step Adams methods against RK4 on case 2 at the same 0.01 s: all three are 4th
/// order, so they differ by their truncation errors (measured over 30 s: AB4 1.6e-7°, ABM4
/// 1.4e-8° from RK4); the bound leaves a factor of ≥ 6.
const ADAMS_VS_RK4_DEG: f64 = 1e-6;

#[test]
fn val_nesc_case_02_adams_methods() {
    use lvsim::sim::integrate::AdamsMethod;
    use lvsim::sim::run::IntegratorChoice;
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/nesc/atmos_02_tumbling_brick.toml");
    let rk = run(&load_case(&path).unwrap());
    let refs = references("Atmos_02_TumblingBrickNoDamping");
    for method in [AdamsMethod::Ab4, AdamsMethod::Abm4] {
        let mut m = load_case(&path).unwrap();
        for p in &mut m.phases {
            p.integrator = IntegratorChoice::Adams {
                method,
                step_s: 0.01,
            };
        }
        let r = run(&m);
        assert!(matches!(r.status, Status::Stopped { .. }), "{:?}", r.status);
        // One grid step per 0.01 s (the outputs every 0.1 s are grid points).
        assert_eq!(r.steps, 3000, "{method:?}");
        for (lc, rc) in [
            ("roll_deg", "eulerAngle_deg_Roll"),
            ("pitch_deg", "eulerAngle_deg_Pitch"),
            ("yaw_deg", "eulerAngle_deg_Yaw"),
        ] {
            let ours = r.column(lc).unwrap();
            let worst = ours
                .iter()
                .zip(rk.column(lc).unwrap())
                .map(|(a, b)| wrap(a - b).abs())
                .fold(0.0, f64::max);
            let last = *ours.last().unwrap();
            let mut d: Vec<f64> = refs[&30_000][rc].iter().map(|x| wrap(x - last)).collect();
            d.sort_by(f64::total_cmp);
            let median = d[d.len() / 2];
            println!(
                "{method:?} {lc}: max vs RK4 {worst:.2e} deg, at 30 s − median {median:.3e} deg"
            );
            assert!(worst < ADAMS_VS_RK4_DEG, "{method:?} {lc}: {worst}");
            assert!(median.abs() < CASE2_ATTITUDE_TOL_DEG, "{method:?} {lc}");
        }
    }
}
