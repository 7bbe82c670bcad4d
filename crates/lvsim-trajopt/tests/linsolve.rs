//! lvsim's own KKT solver (`linear_solver = "lvsim"`, `lvsim_trajopt::linsolve`) inside IPOPT,
//! checked against IPOPT with MUMPS on the same NLPs: the same optimum to IPOPT's tolerance,
//! the solver's work counted, bad settings refused before IPOPT starts.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use std::path::{Path, PathBuf};

use lvsim_trajopt::ipopt::IpoptError;
use lvsim_trajopt::linsolve;
use lvsim_trajopt::ocp_file::{OcpCase, load_problem};
use lvsim_trajopt::solve::{OptimizeError, optimize};

fn load(name: &str) -> OcpCase {
    let p: PathBuf = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt")
        .join(name);
    load_problem(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Both runs converge to IPOPT's `tol` = 1e-8 on the same NLP; the optima differ by the
/// solvers' rounding only (measured at the level of 1e-10°): two orders of margin below the
/// 6-digit agreement the benchmarks ask for.
const SAME_NLP_LAT_TOL_DEG: f64 = 1e-7;
/// Delta III final mass, same NLP, both solvers: IPOPT's tolerance on a 7,530-kg objective.
const SAME_NLP_MASS_TOL_KG: f64 = 1e-5;

fn solve_with(
    case: &OcpCase,
    solver: &str,
    intervals: usize,
) -> lvsim_trajopt::solve::OptimizationResult {
    let mut o = case.options.clone();
    o.intervals = vec![intervals];
    o.refine_tolerance = None;
    o.ipopt.linear_solver = solver.to_owned();
    optimize(&case.problem, &o, None).unwrap_or_else(|e| panic!("{solver}: {e}"))
}

#[test]
fn val_shuttle_same_optimum_as_with_mumps() {
    let case = load("betts-shuttle-crossrange.toml");
    let ours = solve_with(&case, "lvsim", 50);
    let st = ours.passes[0].kkt;
    let mumps = solve_with(&case, "mumps", 50);
    assert!(ours.status.is_success() && mumps.status.is_success());
    let (a, b) = (-ours.objective, -mumps.objective);
    eprintln!(
        "θf lvsim {a:.12} ({} it.) mumps {b:.12} ({} it.); {st:?}",
        ours.iterations(),
        mumps.iterations()
    );
    assert!((a - b).abs() < SAME_NLP_LAT_TOL_DEG, "{a} vs {b}");
    // One analysis per IPOPT solve (the KKT pattern is fixed), at least one factorization and
    // one solve per iteration, and the MUMPS run did not touch the counters.
    assert_eq!(st.analyses, 1);
    assert!(st.factorizations > ours.iterations(), "{st:?}");
    assert!(st.solves >= st.factorizations - st.singular, "{st:?}");
    assert_eq!(mumps.passes[0].kkt, linsolve::LinsolveStats::default());
}

#[test]
fn val_delta_iii_same_final_mass_as_with_mumps() {
    let case = load("delta-iii-ascent-eci.toml");
    let ours = solve_with(&case, "lvsim", 20);
    let mumps = solve_with(&case, "mumps", 20);
    assert!(ours.status.is_success() && mumps.status.is_success());
    eprintln!(
        "m_f lvsim {:.9} ({} it.) mumps {:.9} ({} it.)",
        ours.objective,
        ours.iterations(),
        mumps.objective,
        mumps.iterations()
    );
    assert!((ours.objective - mumps.objective).abs() < SAME_NLP_MASS_TOL_KG);
}

#[test]
fn pardiso_name_and_bad_pivot_threshold_are_refused() {
    let case = load("betts-shuttle-crossrange.toml");
    let mut o = case.options.clone();
    o.intervals = vec![10];
    o.ipopt.linear_solver = "pardiso".into();
    let e = optimize(&case.problem, &o, None).expect_err("pardiso refused");
    assert!(
        matches!(&e, OptimizeError::Ipopt(IpoptError::InvalidOption { name, .. }) if name == "linear_solver"),
        "{e}"
    );
    for u in [0.0, -1.0, 0.6, f64::NAN] {
        o.ipopt.linear_solver = "lvsim".into();
        o.ipopt.lvsim_pivot_tol = u;
        let e = optimize(&case.problem, &o, None).expect_err("bad threshold");
        assert!(
            matches!(&e, OptimizeError::Ipopt(IpoptError::InvalidOption { name, .. }) if name == "lvsim_pivot_tol"),
            "{u}: {e}"
        );
    }
}
