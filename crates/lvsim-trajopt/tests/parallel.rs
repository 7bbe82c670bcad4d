//! Parallel evaluation of the collocation points (`OptimizeOptions::parallel`, the default):
//! the same solve as the serial one, bit for bit (each point is evaluated by one thread and
//! the assembly is serial), also when `optimize` is called from inside a rayon pool (a study
//! parallel over cases, where the solve runs serially on the calling worker).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use std::path::{Path, PathBuf};

use lvsim_trajopt::ocp_file::{OcpCase, load_problem};
use lvsim_trajopt::solve::{OptimizationResult, optimize};
use rayon::prelude::*;

fn load(name: &str) -> OcpCase {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt")
        .join(name);
    load_problem(&p).unwrap_or_else(|e| panic!("{e}"))
}

fn run(case: &OcpCase, intervals: usize, parallel: bool) -> OptimizationResult {
    let mut o = case.options.clone();
    o.intervals = vec![intervals];
    o.refine_tolerance = None;
    o.parallel = parallel;
    optimize(&case.problem, &o, None).unwrap_or_else(|e| panic!("{e}"))
}

/// Bitwise equality of everything the solve returns that depends on the iterates.
fn assert_same(a: &OptimizationResult, b: &OptimizationResult, what: &str) {
    assert!(a.status.is_success(), "{what}: {:?}", a.status);
    assert_eq!(a.status, b.status, "{what}");
    assert_eq!(a.iterations(), b.iterations(), "{what}");
    assert_eq!(a.objective.to_bits(), b.objective.to_bits(), "{what}");
    assert_eq!(a.multipliers, b.multipliers, "{what}");
    for (pa, pb) in a.phases.iter().zip(&b.phases) {
        assert_eq!(pa.states, pb.states, "{what}: phase {}", pa.name);
        assert_eq!(pa.controls, pb.controls, "{what}: phase {}", pa.name);
        assert_eq!(pa.time_s, pb.time_s, "{what}: phase {}", pa.name);
    }
    assert_eq!(a.passes[0].kkt, b.passes[0].kkt, "{what}: KKT solver work");
}

#[test]
fn parallel_solve_equals_serial_solve() {
    for (file, n) in [
        ("betts-shuttle-crossrange.toml", 40),
        ("delta-iii-ascent-eci.toml", 10),
    ] {
        let case = load(file);
        let par = run(&case, n, true);
        let ser = run(&case, n, false);
        assert_same(&par, &ser, file);
        // The KKT solver's counters are those of the solve's own thread (in the pool).
        assert_eq!(par.passes[0].kkt.analyses, 1, "{file}");
        assert!(
            par.passes[0].kkt.factorizations >= par.iterations(),
            "{file}"
        );
    }
}

#[test]
fn solves_inside_a_rayon_pool_run_serially_and_agree() {
    let case = load("betts-shuttle-crossrange.toml");
    let reference = run(&case, 30, false);
    // Four parallel-asking solves on a pool of two: each runs on its worker, serially.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let results: Vec<OptimizationResult> = pool.install(|| {
        (0..4)
            .into_par_iter()
            .map(|_| run(&case, 30, true))
            .collect()
    });
    for (i, r) in results.iter().enumerate() {
        assert_same(r, &reference, &format!("solve {i} in the pool"));
    }
}
