//! Bad problems give named errors before IPOPT starts, or an infeasible-type status with the
//! violated constraints named.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use std::path::{Path, PathBuf};

use lvsim_trajopt::ocp_file::load_problem;
use lvsim_trajopt::solve::optimize;

fn shuttle_text() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt/betts-shuttle-crossrange.toml");
    let vehicle =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/vehicles/betts-shuttle.toml");
    std::fs::read_to_string(p).expect("example").replace(
        "\"../vehicles/betts-shuttle.toml\"",
        &format!("{:?}", vehicle.display().to_string()),
    )
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lvsim-trajopt-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

fn load_err(name: &str, text: &str) -> String {
    match load_problem(&write(name, text)) {
        Ok(_) => panic!("{name}: expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_unmodified_file_loads() {
    assert!(load_problem(&write("ok.toml", &shuttle_text())).is_ok());
}

#[test]
fn unknown_key_is_named() {
    let t = shuttle_text().replace("intervals = 100", "intervals = 100\ninterval = 3");
    let e = load_err("unknown_key.toml", &t);
    assert!(
        e.contains("unknown_key.toml") && e.contains("interval"),
        "{e}"
    );
}

#[test]
fn unknown_quantity_in_a_constraint_is_named() {
    let t = shuttle_text().replace("final = {", "path = { q_bar_Pa = [0.0, 1e5] }\nfinal = {");
    let e = load_err("unknown_quantity.toml", &t);
    assert!(
        e.contains("phase[0].path.q_bar_Pa") && e.contains("unknown quantity"),
        "{e}"
    );
}

#[test]
fn inconsistent_bounds_are_named() {
    let t = shuttle_text().replace("bounds = [-90.0, 90.0]", "bounds = [90.0, -90.0]");
    let e = load_err("bounds.toml", &t);
    assert!(e.contains("phase[0].controls[0].bounds"), "{e}");
    let t = shuttle_text().replace(
        "state_bounds = { altitude_m = [0.0, 100000.0]",
        "state_bounds = { altitude_m = [100000.0, 0.0]",
    );
    let e = load_err("state_bounds.toml", &t);
    assert!(e.contains("state_bounds.altitude_m"), "{e}");
}

#[test]
fn all_problems_are_reported_at_once() {
    let t = shuttle_text()
        .replace("bounds = [-90.0, 90.0]", "bounds = [90.0, -90.0]")
        .replace("quantity = \"latitude_deg\"", "quantity = \"latitude\"")
        .replace("method = \"hermite-simpson\"", "method = \"trapezoid\"");
    let e = load_err("many.toml", &t);
    assert!(
        e.contains("problem.method") && e.contains("controls[0].bounds"),
        "{e}"
    );
}

#[test]
fn a_model_failing_at_the_guess_is_named_before_ipopt() {
    // Zero speed in flight-path coordinates: the rates divide by V (NaN).
    let t = shuttle_text()
        .replace("speed_m_s = 7802.88", "speed_m_s = 0.0")
        .replace("speed_m_s = [100.0, 9000.0]", "speed_m_s = [0.0, 9000.0]");
    let case = load_problem(&write("nan.toml", &t)).expect("loads");
    let e = optimize(&case.problem, &case.options, None).expect_err("must fail before IPOPT");
    let s = e.to_string();
    assert!(
        s.contains("phase `entry`") && s.contains("non-finite"),
        "{s}"
    );
}

#[test]
fn an_infeasible_problem_reports_status_and_violated_constraints() {
    // An unpowered glider cannot end faster than it started (7802.88 m/s → 8500 m/s).
    let t = shuttle_text()
        .replace("speed_m_s = 762.0", "speed_m_s = 8500.0")
        .replace("intervals = 100", "intervals = 10");
    let case = load_problem(&write("infeasible.toml", &t)).expect("loads");
    let r = optimize(&case.problem, &case.options, None).expect("runs");
    assert!(!r.status.is_success(), "{:?}", r.status);
    assert!(!r.violations.is_empty());
    eprintln!("status {:?}; worst: {}", r.status, r.violations[0].what);
    assert!(
        r.violations
            .iter()
            .any(|v| v.what.contains("phase `entry`"))
    );
}

#[test]
fn incomplete_or_mixed_thrust_axis_controls_are_named() {
    let t = shuttle_text().replace(
        "{ name = \"bank_deg\"",
        "{ name = \"thrust_axis_x_eci\", bounds = [-1.1, 1.1], guess = 1.0 },\n  { name = \"bank_deg\"",
    );
    let t = t.replace(
        "final = { altitude_m",
        "final = { thrust_axis_norm = 1.0, altitude_m",
    );
    let e = load_err("thrust_axis.toml", &t);
    assert!(
        e.contains("phase[0].controls") && e.contains("needs all three"),
        "{e}"
    );
    assert!(
        e.contains("either the thrust axis or attitude angles"),
        "{e}"
    );
    assert!(
        e.contains("final.thrust_axis_norm") && e.contains("path quantity"),
        "{e}"
    );
}

#[test]
fn bad_phase_links_are_named() {
    // A second phase linked to a phase that does not come before it, and a duplicate name.
    let shuttle = shuttle_text();
    let start = shuttle.find("[[phase]]").expect("phase");
    let end = shuttle.find("[[objective]]").expect("objective");
    let phase = &shuttle[start..end];
    let second = phase
        .replacen("[[phase]]", "[[phase]]\nlink_from = \"later\"", 1)
        .replace("guess = { simulate = true }", "");
    let t = format!("{}{second}{}", &shuttle[..end], &shuttle[end..]);
    let e = load_err("bad_link.toml", &t);
    assert!(
        e.contains("phase[1].link_from") && e.contains("\"later\" is not an earlier phase"),
        "{e}"
    );
    assert!(
        e.contains("phase[1].name") && e.contains("given twice"),
        "{e}"
    );
    let t = t.replace(
        "link_from = \"later\"",
        "link_from = \"entry\"\nlink_previous = false",
    );
    let e = load_err("bad_link2.toml", &t);
    assert!(
        e.contains("phase[1].link_from") && e.contains("give one of them"),
        "{e}"
    );
}
