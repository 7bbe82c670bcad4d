//! Defect rows of states with an identically zero rate that the bounds fix everywhere (the
//! propellant of a phase without a burning tank) are omitted; all others are kept.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use std::path::Path;

use lvsim_trajopt::collocation::Method;
use lvsim_trajopt::nlp::Nlp;
use lvsim_trajopt::ocp_file::load_problem;
use lvsim_trajopt::transcription::{Mesh, Transcription};

fn defect_rows(file: &str, intervals: usize) -> std::collections::BTreeMap<String, usize> {
    let case = load_problem(Path::new(file)).unwrap();
    let n = case.problem.phases.len();
    let meshes = vec![Mesh::uniform(intervals); n];
    let t = Transcription::new(&case.problem, Method::HermiteSimpson, &meshes).unwrap();
    let mut count = std::collections::BTreeMap::new();
    for r in 0..t.n_cons() {
        let d = t.describe_row(r);
        if let Some(rest) = d.split("defect of ").nth(1) {
            let state = rest.split(' ').next().unwrap().to_string();
            *count.entry(state).or_insert(0) += 1;
        }
    }
    count
}

#[test]
fn propellant_defects_only_where_a_tank_burns() {
    // Shuttle: no tank, propellant fixed at 0 → no propellant rows; 2 rows per interval for
    // each of the six other states (separated Hermite–Simpson).
    let c = defect_rows("../../examples/trajopt/betts-shuttle-crossrange.toml", 10);
    assert!(!c.contains_key("propellant_kg"), "{c:?}");
    assert_eq!(c.len(), 6, "{c:?}");
    assert!(c.values().all(|&v| v == 20), "{c:?}");
    // Delta III: every phase burns a tank → propellant rows in all four phases.
    let c = defect_rows("../../examples/trajopt/delta-iii-ascent.toml", 5);
    assert_eq!(c.get("propellant_kg"), Some(&(4 * 2 * 5)), "{c:?}");
}
