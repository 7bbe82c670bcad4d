//! The NLP's derivative structure from the recording tape ([`Sparsity::Tape`]) against the
//! dense per-point blocks ([`Sparsity::Dense`], the default).
//!
//! * On both benchmark problems (Betts' shuttle, the Delta III ascent in ECI states), with
//!   both transcriptions: the tape's structure is a subset of the dense one (strictly smaller
//!   Jacobian on both, strictly smaller Hessian on the shuttle), the
//!   values on the kept entries equal the dense ones, and the dense values on the dropped
//!   entries are zero — at the initial guess and at a perturbed point (property: the dense
//!   structure is the reference, the structural zeros are exact zeros of the dual numbers).
//! * A model whose structure changes after the guess (a path function with a branch not seen
//!   at any point of the guess): the run with the tape's structure is stopped with
//!   `StructureChanged`, the driver re-solves densely, reaches the analytic optimum of the
//!   minimum-energy double integrator (J* = 12) and reports the fallback.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use std::collections::HashMap;
use std::path::Path;

use lvsim::math::Scalar;
use lvsim_trajopt::collocation::Method;
use lvsim_trajopt::model::{Dims, ModelError, PhaseModel};
use lvsim_trajopt::nlp::Nlp;
use lvsim_trajopt::ocp_file::{OcpCase, load_problem};
use lvsim_trajopt::problem::{Bound, Guess, Phase, Problem};
use lvsim_trajopt::solve::{OptimizeOptions, optimize};
use lvsim_trajopt::transcription::{Mesh, Sparsity, Transcription};

fn load(name: &str) -> OcpCase {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt")
        .join(name);
    load_problem(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Kept entries: the same contributions summed in the same order, the dropped ones being
/// exact zeros in the dense sum (x + 0.0 = x), so the values are bit-identical.
const KEPT_ENTRY_TOL: f64 = 0.0;

/// Structure → value map (entries are unique in a structure).
fn as_map(s: &[(usize, usize)], v: &[f64]) -> HashMap<(usize, usize), f64> {
    s.iter().copied().zip(v.iter().copied()).collect()
}

/// Compares one pair of transcriptions at `y`; returns the (Jacobian, Hessian) entries
/// dropped.
fn compare_at(
    what: &str,
    sparse: &mut Transcription<'_>,
    dense: &mut Transcription<'_>,
    y: &[f64],
    lambda: &[f64],
) -> (usize, usize) {
    let (js, jd) = (sparse.jacobian_structure(), dense.jacobian_structure());
    let (hs, hd) = (sparse.hessian_structure(), dense.hessian_structure());
    let mut jvs = vec![f64::NAN; js.len()];
    let mut jvd = vec![f64::NAN; jd.len()];
    sparse
        .jacobian_values(y, &mut jvs)
        .expect("sparse Jacobian");
    dense.jacobian_values(y, &mut jvd).expect("dense Jacobian");
    let mut hvs = vec![f64::NAN; hs.len()];
    let mut hvd = vec![f64::NAN; hd.len()];
    sparse
        .hessian_values(y, 0.7, lambda, &mut hvs)
        .expect("sparse Hessian");
    dense
        .hessian_values(y, 0.7, lambda, &mut hvd)
        .expect("dense Hessian");
    let mut dropped = (0, 0);
    for (kind, s, vs, d, vd, count) in [
        ("Jacobian", &js, &jvs, &jd, &jvd, &mut dropped.0),
        ("Hessian", &hs, &hvs, &hd, &hvd, &mut dropped.1),
    ] {
        let sm = as_map(s, vs);
        assert_eq!(sm.len(), s.len(), "{what}: repeated {kind} entries");
        let dm = as_map(d, vd);
        for (e, v) in &sm {
            let Some(w) = dm.get(e) else {
                panic!("{what}: {kind} entry {e:?} is not in the dense structure");
            };
            assert!(
                (v - w).abs() <= KEPT_ENTRY_TOL * w.abs(),
                "{what}: {kind} entry {e:?}: sparse {v} vs dense {w}"
            );
        }
        for (e, w) in &dm {
            if !sm.contains_key(e) {
                *count += 1;
                assert!(
                    *w == 0.0,
                    "{what}: dropped {kind} entry {e:?} is {w} in the dense block"
                );
            }
        }
    }
    dropped
}

#[test]
fn val_tape_structure_is_a_subset_of_the_dense_one_with_equal_values() {
    for name in ["betts-shuttle-crossrange.toml", "delta-iii-ascent-eci.toml"] {
        let case = load(name);
        for method in [Method::HermiteSimpson, Method::Radau { degree: 3 }] {
            let meshes: Vec<Mesh> = case
                .problem
                .phases
                .iter()
                .map(|_| Mesh::uniform(4))
                .collect();
            let build = |s| {
                Transcription::with_structure(&case.problem, method, &meshes, None, None, s)
                    .expect("transcription")
            };
            let mut sparse = build(Sparsity::Tape);
            let mut dense = build(Sparsity::Dense);
            assert_eq!(sparse.structure(), Sparsity::Tape);
            assert_eq!(sparse.size(), dense.size());
            let (ns, nd) = (sparse.nonzeros(), dense.nonzeros());
            eprintln!("{name} {method:?}: non-zeros tape {ns:?}, dense {nd:?}");
            // Both models have structural zeros in their Jacobian blocks; the shuttle also in
            // its Hessian block (36 of 100 entries per point), while the Delta III's
            // Lagrangian couples all its point inputs (rates and the thrust-axis norm).
            assert!(ns.0 < nd.0 && ns.1 <= nd.1, "{name}: {ns:?} vs {nd:?}");
            if name.starts_with("betts") {
                assert!(ns.1 < nd.1, "{name}: {ns:?} vs {nd:?}");
            }
            let (n, m) = (sparse.n_vars(), sparse.n_cons());
            let mut y = vec![0.0; n];
            sparse.initial_point(&mut y);
            let lambda: Vec<f64> = (0..m).map(|i| ((i as f64) * 0.7).cos()).collect();
            let at_guess = compare_at(name, &mut sparse, &mut dense, &y, &lambda);
            // Off the guess (off the lift-off point v_N = 0 of the Delta III).
            for (i, v) in y.iter_mut().enumerate() {
                *v += 1e-3 * ((i as f64) * 0.37).sin();
            }
            let perturbed = compare_at(name, &mut sparse, &mut dense, &y, &lambda);
            assert_eq!(at_guess, (nd.0 - ns.0, nd.1 - ns.1));
            assert_eq!(perturbed, at_guess);
            assert!(sparse.structure_error().is_none());
        }
    }
}

/// Which derivative of the path function changes its structure after the guess.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Branch {
    /// `p = max(v, C)`: constant below C (at the guess, v = 0), ∂p/∂v = 1 above.
    Jacobian,
    /// `p = v` below C, `v²/(2C) + C/2` above (C¹): ∂²p/∂v² = 0 at the guess, 1/C above.
    Hessian,
}

/// Threshold of the path function's branch (m/s): the optimal velocity 6t(1 − t) exceeds it
/// on the middle of the interval, the guess (v = 0) never does.
const C_BRANCH: f64 = 0.5;

/// Minimum-energy double integrator ẋ = v, v̇ = u, min ∫₀¹ u² dt, from rest at 0 to rest at 1:
/// u = 6 − 12t, J* = 12. The path function is bounded by ±10, never active.
struct Switching(Branch);

impl PhaseModel for Switching {
    fn dims(&self) -> Dims {
        Dims {
            nx: 2,
            nu: 1,
            np: 1,
            nl: 1,
        }
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x_m".into(), "v_m_s".into()]
    }
    fn control_names(&self) -> Vec<String> {
        vec!["u_m_s2".into()]
    }
    fn path_names(&self) -> Vec<String> {
        vec!["p".into()]
    }
    fn eval<S: Scalar>(
        &self,
        _t: S,
        x: &[S],
        u: &[S],
        f: &mut [S],
        p: &mut [S],
        l: &mut [S],
    ) -> Result<(), ModelError> {
        let v = x[1];
        f[0] = v;
        f[1] = u[0];
        let above = v.value() > C_BRANCH;
        p[0] = match (self.0, above) {
            (Branch::Jacobian, false) => S::c(C_BRANCH),
            (Branch::Jacobian, true) => v,
            (Branch::Hessian, false) => v,
            (Branch::Hessian, true) => v * v * (0.5 / C_BRANCH) + C_BRANCH * 0.5,
        };
        l[0] = u[0] * u[0];
        Ok(())
    }
}

fn switching_problem(branch: Branch) -> Problem {
    let phase = Phase {
        name: "double integrator".into(),
        model: Box::new(Switching(branch)),
        state_bounds: vec![Bound::new(-10.0, 10.0); 2],
        initial_state: vec![Bound::fixed(0.0), Bound::fixed(0.0)],
        final_state: vec![Bound::fixed(1.0), Bound::fixed(0.0)],
        control_bounds: vec![Bound::new(-100.0, 100.0)],
        path_bounds: vec![Bound::new(-10.0, 10.0)],
        t0: Bound::fixed(0.0),
        tf: Bound::fixed(1.0),
        duration: Bound::FREE,
        boundary: vec![],
        lagrange_weight: 1.0,
        control_rate: vec![None],
        control_parameter: vec![None],
        // At rest at the origin until the end (the fixed final position is the last
        // point's bound): v = 0 < C everywhere.
        guess: Guess {
            time_s: vec![0.0, 1.0],
            states: vec![vec![0.0, 0.0], vec![0.0, 0.0]],
            controls: vec![vec![0.0], vec![0.0]],
        },
    };
    Problem {
        name: "switching".into(),
        phases: vec![phase],
        linkages: vec![],
        mayer: vec![],
        objective_scale: Some(1.0),
        parameters: vec![],
        parameter_objective: vec![],
        state_parameters: vec![],
    }
}

/// Hermite–Simpson represents the cubic optimal state and linear control exactly (Simpson's
/// rule integrates u² exactly), so the NLP optimum is J* = 12 to IPOPT's tolerance (1e-8,
/// relative to the objective scale 1).
const ENERGY_TOL: f64 = 1e-6;
/// The dense re-solve and a dense solve from the start are the same NLP from the same point:
/// the same iterates, the same optimum to round-off.
const SAME_SOLVE_TOL: f64 = 1e-12;

#[test]
fn val_structure_change_after_the_guess_falls_back_to_the_dense_structure() {
    for branch in [Branch::Jacobian, Branch::Hessian] {
        let problem = switching_problem(branch);
        let mesh = [Mesh::uniform(10)];
        // The premise: the branch seen at the guess leaves the entry out.
        let sparse = Transcription::with_structure(
            &problem,
            Method::HermiteSimpson,
            &mesh,
            None,
            None,
            Sparsity::Tape,
        )
        .expect("transcription");
        let dense = Transcription::with_structure(
            &problem,
            Method::HermiteSimpson,
            &mesh,
            None,
            None,
            Sparsity::Dense,
        )
        .expect("transcription");
        let (ns, nd) = (sparse.nonzeros(), dense.nonzeros());
        match branch {
            Branch::Jacobian => assert!(ns.0 < nd.0, "{ns:?} vs {nd:?}"),
            Branch::Hessian => assert!(ns.1 < nd.1, "{ns:?} vs {nd:?}"),
        }
        let opts = OptimizeOptions {
            method: Method::HermiteSimpson,
            intervals: vec![10],
            refine_tolerance: None,
            structure: Sparsity::Tape,
            ..OptimizeOptions::default()
        };
        let r = optimize(&problem, &opts, None).expect("optimize");
        assert!(r.status.is_success(), "{branch:?}: {:?}", r.status);
        let notes = r.structure_fallbacks();
        eprintln!(
            "{branch:?}: J = {:.12}, {} iterations, fallback {notes:?}",
            r.objective,
            r.iterations()
        );
        assert_eq!(notes.len(), 1, "{branch:?}: {notes:?}");
        assert!(notes[0].contains("state v_m_s"), "{}", notes[0]);
        match branch {
            Branch::Jacobian => assert!(notes[0].contains("path constraint p"), "{}", notes[0]),
            Branch::Hessian => assert!(notes[0].contains("Hessian"), "{}", notes[0]),
        }
        assert_eq!(r.passes[0].structure, Sparsity::Dense);
        assert!((r.objective - 12.0).abs() < ENERGY_TOL, "{}", r.objective);
        // Same as solving densely from the start.
        let reference = optimize(
            &problem,
            &OptimizeOptions {
                structure: Sparsity::Dense,
                ..opts.clone()
            },
            None,
        )
        .expect("optimize");
        assert!(reference.structure_fallbacks().is_empty());
        assert!(
            (r.objective - reference.objective).abs() < SAME_SOLVE_TOL * reference.objective,
            "{} vs {}",
            r.objective,
            reference.objective
        );
    }
}

/// The check itself: at a point on the branch not seen at the guess, the Jacobian evaluation
/// fails with `StructureChanged` naming the row and the input, and from then on every
/// callback fails and the iteration callback stops the solver.
#[test]
fn val_entry_outside_the_structure_ends_the_run_with_a_named_error() {
    use lvsim_trajopt::nlp::IterationInfo;
    use lvsim_trajopt::transcription::TranscriptionError;
    let problem = switching_problem(Branch::Jacobian);
    let mut tr = Transcription::with_structure(
        &problem,
        Method::HermiteSimpson,
        &[Mesh::uniform(4)],
        None,
        None,
        Sparsity::Tape,
    )
    .expect("transcription");
    let (n, m) = (tr.n_vars(), tr.n_cons());
    let mut y = vec![0.0; n];
    tr.initial_point(&mut y);
    let mut jv = vec![0.0; tr.jacobian_structure().len()];
    tr.jacobian_values(&y, &mut jv).expect("at the guess");
    let info = IterationInfo {
        iteration: 0,
        objective: 0.0,
        inf_pr: 0.0,
        inf_du: 0.0,
        mu: 0.1,
        d_norm: 0.0,
        alpha_pr: 0.0,
        alpha_du: 0.0,
        ls_trials: 0,
        restoration: false,
    };
    assert!(tr.intermediate(&info));
    // v = 1 m/s > C at every point. Layout (module doc of the transcription): per point the
    // states (x, v) and the control, then t₀ and t_f; Hermite–Simpson on 4 intervals has 9
    // points, all collocated.
    let points = 9;
    assert_eq!(n, points * 3 + 2);
    let mut x = tr.unscaled(&y);
    for j in 0..points {
        x[j * 3 + 1] = 1.0;
    }
    // Scaled variables y = x / s, s = the unscaled unit vector.
    let s = tr.unscaled(&vec![1.0; n]);
    let y_bad: Vec<f64> = x.iter().zip(&s).map(|(a, s)| a / s).collect();
    let err = tr
        .jacobian_values(&y_bad, &mut jv)
        .expect_err("outside the structure");
    eprintln!("{err}");
    match tr.structure_error() {
        Some(TranscriptionError::StructureChanged {
            phase, what, input, ..
        }) => {
            assert_eq!(phase, "double integrator");
            assert!(what.contains("path constraint p"), "{what}");
            assert_eq!(input, "state v_m_s");
        }
        other => panic!("{other:?}"),
    }
    // The run is over: every callback fails, the iteration callback stops the solver.
    let mut g = vec![0.0; m];
    assert!(tr.constraints(&y, &mut g).is_err());
    assert!(tr.objective(&y).is_err());
    assert!(!tr.intermediate(&info));
}
