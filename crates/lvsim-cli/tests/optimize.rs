//! `lvsim optimize` end to end: Betts' Space Shuttle maximum-crossrange entry (Betts,
//! *Practical Methods for Optimal Control and Estimation Using Nonlinear Programming*, 2nd ed.,
//! example 6.1), a malformed problem file and an infeasible one.
//!
//! The shuttle runs on 20 Hermite–Simpson intervals (`--intervals 20`, no plots) so the debug
//! binary stays within about half a minute; its results are checked against the problem's
//! own final conditions, Betts' published optimum and the files' internal consistency.
#![allow(clippy::unwrap_used, clippy::panic)] // tests may unwrap

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Final conditions of the problem file: altitude 24384 m, speed 762 m/s, γ = −5°.
const FINAL_ALTITUDE_M: f64 = 24384.0;
const FINAL_SPEED_M_S: f64 = 762.0;
const FINAL_GAMMA_DEG: f64 = -5.0;
/// The final conditions are bounds on state variables (flight-path state form), met to IPOPT's
/// bound relaxation (1e-8 relative: 2.4e-4 m, 7.6e-6 m/s, 5.7e-7°) and its tolerance; the
/// tolerances leave margins of 17× to 130× over that.
const ALTITUDE_TOL_M: f64 = 1e-2;
const SPEED_TOL_M_S: f64 = 1e-3;
const GAMMA_TOL_DEG: f64 = 1e-5;
/// Betts' published optimum (example 6.1): final latitude 34.1412°, final time 2008.59 s.
const BETTS_LATITUDE_DEG: f64 = 34.1412;
const BETTS_TF_S: f64 = 2008.59;
/// On 20 Hermite–Simpson intervals the transcription error of the optimum is about 3e-4° in
/// latitude and 0.07 s in t_f (the trajopt crate's CasADi reference converges at order 4 to
/// 34.14118°); the tolerances allow 3× that (and the 4-digit rounding of the published values).
const LATITUDE_TOL_DEG: f64 = 1e-3;
const TF_TOL_S: f64 = 0.25;
/// Sampled reference vs the same controls at the collocation points: the interpolant passes
/// through its nodes, up to the 17 significant digits written to the CSV.
const NODE_TOL_DEG: f64 = 1e-9;
/// The objective is −(final latitude in degrees): the same number computed twice from the
/// same state, equal to rounding.
const OBJECTIVE_REL_TOL: f64 = 1e-9;
/// A 20-interval solution flown by the adaptive integrator drifts by kilometres, not more;
/// the bound only guards against a meaningless (e.g. unit-mixed) deviation.
const RESIM_POSITION_MAX_M: f64 = 1e5;

fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn shuttle_file() -> PathBuf {
    repo_root().join("examples/trajopt/betts-shuttle-crossrange.toml")
}

/// The shuttle problem with the vehicle path made absolute and `edit` applied, written to `dir`.
fn shuttle_copy(dir: &Path, name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(shuttle_file()).unwrap();
    let from = "vehicle = \"../vehicles/betts-shuttle.toml\"";
    assert!(text.contains(from));
    let vehicle = repo_root().join("examples/vehicles/betts-shuttle.toml");
    let text = text.replace(
        from,
        &format!("vehicle = {:?}", vehicle.display().to_string()),
    );
    let edited = edit(text.clone());
    assert_ne!(edited, text, "edit changed nothing");
    let path = dir.join(name);
    std::fs::write(&path, edited).unwrap();
    path
}

fn lvsim(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lvsim"))
        .args(args)
        .output()
        .unwrap()
}

/// `lvsim optimize PROBLEM -o OUT --intervals N --no-plots EXTRA…`.
fn optimize(problem: &Path, out: &Path, intervals: &str, extra: &[&str]) -> Output {
    let mut args: Vec<&std::ffi::OsStr> = vec![
        "optimize".as_ref(),
        problem.as_os_str(),
        "-o".as_ref(),
        out.as_os_str(),
        "--intervals".as_ref(),
        intervals.as_ref(),
        "--no-plots".as_ref(),
    ];
    args.extend(extra.iter().map(|a| std::ffi::OsStr::new(*a)));
    lvsim(&args)
}

/// Header and rows of a CSV file (the `phase` column kept as text in the rows' first cell).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn num(rows: &[Vec<String>], k: usize) -> Vec<f64> {
    rows.iter().map(|r| r[k].parse::<f64>().unwrap()).collect()
}

#[test]
fn val_shuttle_crossrange_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = optimize(&shuttle_file(), &out, "20", &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "stderr: {stderr}");
    for f in [
        "trajectory.csv",
        "reference.csv",
        "iterations.csv",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    assert!(
        !out.join("altitude.svg").exists(),
        "--no-plots wrote a plot"
    );

    // trajectory.csv: unit-suffixed header, final conditions met.
    let (h, rows) = read_csv(&out.join("trajectory.csv"));
    let expected = [
        "phase",
        "time_s",
        "latitude_deg",
        "longitude_deg",
        "altitude_m",
        "speed_m_s",
        "flight_path_deg",
        "heading_deg",
        "mass_kg",
        "propellant_kg",
        "mach",
        "qbar_Pa",
        "alpha_deg",
        "beta_deg",
        "bank_deg",
        "throttle",
        "control_alpha_deg",
        "control_bank_deg",
    ];
    assert_eq!(h, expected);
    // Hermite–Simpson on 20 intervals: 41 points (ends and midpoints).
    assert_eq!(rows.len(), 41);
    assert!(rows.iter().all(|r| r[0] == "entry"));
    let last = rows.last().unwrap();
    let v = |name: &str| last[col(&h, name)].parse::<f64>().unwrap();
    assert!((v("altitude_m") - FINAL_ALTITUDE_M).abs() < ALTITUDE_TOL_M);
    assert!((v("speed_m_s") - FINAL_SPEED_M_S).abs() < SPEED_TOL_M_S);
    assert!((v("flight_path_deg") - FINAL_GAMMA_DEG).abs() < GAMMA_TOL_DEG);
    assert!(
        (v("latitude_deg") - BETTS_LATITUDE_DEG).abs() < LATITUDE_TOL_DEG,
        "final latitude {}",
        v("latitude_deg")
    );
    // α and μ are the optimized controls themselves (wind-free, no sideslip).
    let alpha = num(&rows, col(&h, "alpha_deg"));
    let control_alpha = num(&rows, col(&h, "control_alpha_deg"));
    let bank = num(&rows, col(&h, "bank_deg"));
    let control_bank = num(&rows, col(&h, "control_bank_deg"));
    for j in 0..rows.len() {
        assert!((alpha[j] - control_alpha[j]).abs() < NODE_TOL_DEG);
        assert!((bank[j] - control_bank[j]).abs() < NODE_TOL_DEG);
    }

    // summary.json.
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "Optimal");
    assert_eq!(s["converged"], true);
    let tf = s["phases"][0]["tf_s"].as_f64().unwrap();
    assert!((tf - BETTS_TF_S).abs() < TF_TOL_S, "tf {tf}");
    let objective = s["objective"].as_f64().unwrap();
    assert!((objective + v("latitude_deg")).abs() < OBJECTIVE_REL_TOL * objective.abs());
    assert_eq!(s["passes"][0]["intervals"][0], 20);
    assert!(s["passes"][0]["solve_s"].as_f64().unwrap() > 0.0);
    assert!(s["eval_error"].is_null());
    let resim = &s["resimulation"][0];
    assert_eq!(resim["phase"], "entry");
    assert!(resim["error"].is_null());
    for key in ["position_m", "velocity_m_s", "propellant_kg"] {
        let d = resim[key].as_f64().unwrap_or(f64::NAN);
        assert!(d.is_finite(), "{key} = {}", resim[key]);
    }
    let dr = resim["position_m"].as_f64().unwrap();
    assert!(dr > 0.0 && dr < RESIM_POSITION_MAX_M, "resim |Δr| {dr}");

    // iterations.csv: one row per IPOPT iteration, plus the initial point of the pass.
    let (h_it, its) = read_csv(&out.join("iterations.csv"));
    assert_eq!(
        h_it,
        [
            "pass",
            "iteration",
            "objective",
            "inf_pr",
            "inf_du",
            "mu",
            "alpha_pr",
            "alpha_du",
            "ls_trials"
        ]
    );
    let n_it = s["iterations"].as_u64().unwrap() as usize;
    assert_eq!(its.len(), n_it + 1);
    let iteration = num(&its, 1);
    assert!(iteration.iter().enumerate().all(|(k, &i)| i == k as f64));

    // reference.csv: 1 s steps from t0, ending at tf; the interpolant passes through the
    // controls at the mesh points whose time lies on the grid (t0 = 0 here).
    let (h_ref, refs) = read_csv(&out.join("reference.csv"));
    assert_eq!(
        h_ref,
        [
            "phase",
            "time_s",
            "alpha_deg",
            "beta_deg",
            "bank_deg",
            "throttle"
        ]
    );
    let t = num(&refs, 1);
    assert!(t.windows(2).all(|w| w[1] > w[0]));
    assert_eq!(t[0], 0.0);
    assert_eq!(t[t.len() - 1], tf, "the last reference row is at tf");
    assert_eq!(t.len(), tf.ceil() as usize + 1);
    let ref_alpha = num(&refs, 2);
    let ref_bank = num(&refs, 4);
    assert!((ref_alpha[0] - alpha[0]).abs() < NODE_TOL_DEG);
    assert!((ref_bank[0] - bank[0]).abs() < NODE_TOL_DEG);
    assert!((ref_alpha[t.len() - 1] - alpha[rows.len() - 1]).abs() < NODE_TOL_DEG);
    assert!((ref_bank[t.len() - 1] - bank[rows.len() - 1]).abs() < NODE_TOL_DEG);
}

#[test]
fn malformed_problem_files_exit_2_naming_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "unknown_key.toml",
            "intervals = 100\n",
            "intervals = 100\nmesh_points = 7\n",
            "mesh_points",
        ),
        (
            "unknown_quantity.toml",
            "final = { altitude_m = 24384.0,",
            "final = { altitude_ft = 80000.0, altitude_m = 24384.0,",
            "altitude_ft",
        ),
    ];
    for (name, from, to, key) in cases {
        let problem = shuttle_copy(dir.path(), name, |t| t.replace(from, to));
        let out = dir.path().join(format!("out_{name}"));
        let o = optimize(&problem, &out, "20", &[]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{name}: {stderr}");
        assert!(
            stderr.contains(&problem.display().to_string()),
            "{name}: no file in {stderr}"
        );
        assert!(stderr.contains(key), "{name}: no key {key} in {stderr}");
        assert!(!out.exists(), "{name}: output written");
    }
}

#[test]
fn infeasible_problem_exits_1_and_writes_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    // 20 s cannot take the shuttle from 79 km and 7.8 km/s to 24 km and 762 m/s.
    let problem = shuttle_copy(dir.path(), "too_short.toml", |t| {
        t.replace("tf_s = [500.0, 4000.0]", "tf_s = [10.0, 20.0]")
    });
    let out = dir.path().join("out");
    // On 10 intervals and without the re-simulation: only the failure path matters here, and
    // the debug binary takes about 1 s per interval.
    let o = optimize(&problem, &out, "10", &["--no-resim"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "stderr: {stderr}");
    assert!(stderr.contains("Infeasible"), "stderr: {stderr}");
    assert!(stderr.contains("violated:"), "stderr: {stderr}");
    for f in ["trajectory.csv", "reference.csv", "iterations.csv"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["status"], "Infeasible");
    assert_eq!(s["converged"], false);
    assert!(!s["violations"].as_array().unwrap().is_empty());
    assert!(s["resimulation"].is_null(), "--no-resim re-simulated");
    let tf = s["phases"][0]["tf_s"].as_f64().unwrap();
    assert!(tf <= 20.0 + 1e-6, "tf {tf}");
}

/// The parameter optimum of `examples/trajopt/shuttle-glide-trim-alpha.toml` on its own 20
/// intervals, from `lvsim-trajopt`'s `val_parameter_optimum_matches_a_1d_search` (17.16381832°,
/// within the 2e-5° final bracket of a golden-section search over fixed-α solves); the same
/// NLP here, so only IPOPT's tolerance separates the two.
const GLIDE_ALPHA_DEG: f64 = 17.16381832;
const GLIDE_ALPHA_TOL_DEG: f64 = 1e-6;

#[test]
fn static_parameter_in_summary_and_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let file = repo_root().join("examples/trajopt/shuttle-glide-trim-alpha.toml");
    let o = optimize(&file, &out, "20", &["--no-resim"]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "stderr: {stderr}");
    assert!(stderr.contains("parameter alpha_trim = 17.16"), "{stderr}");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let p = &s["parameters"][0];
    assert_eq!(p["name"], "alpha_trim");
    assert_eq!(p["unit"], "deg");
    let v = p["value"].as_f64().unwrap();
    assert!((v - GLIDE_ALPHA_DEG).abs() < GLIDE_ALPHA_TOL_DEG, "{v}");
    // Interior optimum: both bound multipliers vanish.
    assert!(p["multiplier_lower"].as_f64().unwrap().abs() < 1e-6);
    assert!(p["multiplier_upper"].as_f64().unwrap().abs() < 1e-6);
    // The trajectory carries the value as the control (and α* equals it: no wind, β = 0).
    let (h, rows) = read_csv(&out.join("trajectory.csv"));
    for name in ["control_alpha_deg", "alpha_deg"] {
        let a = num(&rows, col(&h, name));
        assert!(a.iter().all(|x| (x - v).abs() < 1e-9), "{name}: {a:?}");
    }
}
