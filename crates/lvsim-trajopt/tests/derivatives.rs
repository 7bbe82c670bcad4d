//! Exact sparse Jacobian and Hessian of the transcriptions vs central differences on an
//! analytic problem (brachistochrone with a Lagrange term and a path constraint, so every
//! term of the chain rule through t₀, t_f and T is exercised).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use lvsim::math::Scalar;
use lvsim_trajopt::check::check_derivatives;
use lvsim_trajopt::collocation::Method;
use lvsim_trajopt::endpoint::Component;
use lvsim_trajopt::model::{Dims, ModelError, PhaseModel};
use lvsim_trajopt::nlp::Nlp;
use lvsim_trajopt::problem::{Bound, BoundaryConstraint, End, Guess, MayerTerm, Phase, Problem};
use lvsim_trajopt::transcription::{Mesh, Sparsity, Transcription};

/// Brachistochrone with an explicitly time-dependent term so ∂f/∂t ≠ 0.
struct Brach;
impl PhaseModel for Brach {
    fn dims(&self) -> Dims {
        Dims {
            nx: 3,
            nu: 1,
            np: 1,
            nl: 1,
        }
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x_m".into(), "y_m".into(), "v_m_s".into()]
    }
    fn control_names(&self) -> Vec<String> {
        vec!["theta_rad".into()]
    }
    fn path_names(&self) -> Vec<String> {
        vec!["p".into()]
    }
    fn eval<S: Scalar>(
        &self,
        t: S,
        x: &[S],
        u: &[S],
        f: &mut [S],
        p: &mut [S],
        l: &mut [S],
    ) -> Result<(), ModelError> {
        let (s, c) = u[0].sin_cos();
        f[0] = x[2] * s;
        f[1] = x[2] * c;
        f[2] = c * 9.81 + (t * 0.1).sin() * 0.01;
        p[0] = x[0] * x[1] + u[0] * u[0];
        l[0] = u[0] * u[0] * x[2] + t * t * 0.001;
        Ok(())
    }
}

fn problem() -> Problem {
    let phase = Phase {
        name: "brach".into(),
        model: Box::new(Brach),
        state_bounds: vec![Bound::new(-20.0, 20.0); 3],
        initial_state: vec![Bound::fixed(0.0); 3],
        final_state: vec![Bound::fixed(10.0), Bound::fixed(10.0), Bound::FREE],
        control_bounds: vec![Bound::new(-3.0, 3.0)],
        path_bounds: vec![Bound::new(-100.0, 100.0)],
        t0: Bound::new(-1.0, 1.0),
        tf: Bound::new(0.1, 10.0),
        duration: Bound::FREE,
        boundary: vec![BoundaryConstraint {
            end: End::Final,
            function: Box::new(Component {
                index: 2,
                name: "v".into(),
            }),
            bound: Bound::new(0.0, 50.0),
        }],
        lagrange_weight: 0.3,
        control_rate: vec![Some(5.0)],
        control_parameter: vec![None],
        guess: Guess {
            time_s: vec![0.2, 2.0],
            states: vec![vec![0.1, 0.2, 0.3], vec![10.0, 10.0, 12.0]],
            controls: vec![vec![0.5], vec![1.2]],
        },
    };
    Problem {
        name: "brach".into(),
        phases: vec![phase],
        linkages: vec![],
        mayer: vec![MayerTerm {
            phase: 0,
            end: End::Final,
            function: Box::new(Component {
                index: 3,
                name: "tf".into(),
            }),
            weight: 1.0,
        }],
        objective_scale: None,
        parameters: vec![],
        parameter_objective: vec![],
        state_parameters: vec![],
    }
}

/// FD truncation + round-off at relative step 1e-6 on O(1) scaled quantities.
const FD_TOL: f64 = 2e-6;

fn check(method: Method) {
    // On both structures: the default dense blocks and the tape's sparse ones.
    for structure in [Sparsity::Dense, Sparsity::Tape] {
        check_on(method, structure);
    }
}

fn check_on(method: Method, structure: Sparsity) {
    let p = problem();
    let mut tr = Transcription::with_structure(
        &p,
        method,
        &[Mesh {
            breaks: vec![0.0, 0.2, 0.5, 1.0],
        }],
        None,
        None,
        structure,
    )
    .expect("transcription");
    assert_eq!(tr.structure(), structure);
    let n = tr.n_vars();
    let m = tr.n_cons();
    let mut y = vec![0.0; n];
    tr.initial_point(&mut y);
    // Perturb so no variable sits at a special value.
    for (i, v) in y.iter_mut().enumerate() {
        *v += 0.01 * ((i as f64) * 0.37).sin();
    }
    let lambda: Vec<f64> = (0..m).map(|i| ((i as f64) * 0.7).cos()).collect();
    let rep = check_derivatives(&mut tr, &y, 0.8, &lambda, 1e-6).expect("check");
    assert!(rep.jacobian < FD_TOL, "{method:?}: Jacobian {rep:?}");
    assert!(rep.hessian < FD_TOL, "{method:?}: Hessian {rep:?}");
    assert!(rep.gradient < FD_TOL, "{method:?}: gradient {rep:?}");
}

#[test]
fn hermite_simpson_derivatives_match_central_differences() {
    check(Method::HermiteSimpson);
}

#[test]
fn radau_derivatives_match_central_differences() {
    check(Method::Radau { degree: 3 });
}
