//! The 6-DOF attitude hold on aerodynamic angles: without airspeed it is a named failure.
//! (The 3-DOF ↔ 6-DOF consistency of the hold on aerodynamic angles: `val_mission.rs`.)

#![allow(clippy::unwrap_used)] // tests may unwrap

use std::path::{Path, PathBuf};

use lvsim::sim::case::load_case;
use lvsim::sim::run::{RunResult, Status, run};

fn data() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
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
