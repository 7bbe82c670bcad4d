//! Analytic optimal control problems: optimum values and convergence order of both
//! transcriptions.
//!
//! * Brachistochrone (free final time, Mayer objective): the cycloid through the end point,
//!   x = R(φ − sin φ), y = R(1 − cos φ), t_f = φ_f √(R/g).
//! * Scalar LQ (fixed time, Lagrange objective): ẋ = u, min ½∫₀¹ (x² + u²) dt, x(0) = 1,
//!   x(1) free: J* = ½ tanh 1 (Riccati solution x = cosh(1 − t)/cosh 1).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use lvsim::math::Scalar;
use lvsim_trajopt::collocation::Method;
use lvsim_trajopt::endpoint::Component;
use lvsim_trajopt::ipopt::IpoptOptions;
use lvsim_trajopt::model::{Dims, ModelError, PhaseModel};
use lvsim_trajopt::problem::{Bound, End, Guess, MayerTerm, Phase, Problem};
use lvsim_trajopt::solve::{OptimizeOptions, optimize};

const G: f64 = 9.81;

struct Brach;
impl PhaseModel for Brach {
    fn dims(&self) -> Dims {
        Dims {
            nx: 3,
            nu: 1,
            np: 0,
            nl: 0,
        }
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x_m".into(), "y_m".into(), "v_m_s".into()]
    }
    fn control_names(&self) -> Vec<String> {
        vec!["theta_rad".into()]
    }
    fn path_names(&self) -> Vec<String> {
        vec![]
    }
    fn eval<S: Scalar>(
        &self,
        _t: S,
        x: &[S],
        u: &[S],
        f: &mut [S],
        _p: &mut [S],
        _l: &mut [S],
    ) -> Result<(), ModelError> {
        let (s, c) = u[0].sin_cos();
        f[0] = x[2] * s;
        f[1] = x[2] * c;
        f[2] = c * G;
        Ok(())
    }
}

struct Lq;
impl PhaseModel for Lq {
    fn dims(&self) -> Dims {
        Dims {
            nx: 1,
            nu: 1,
            np: 0,
            nl: 1,
        }
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x".into()]
    }
    fn control_names(&self) -> Vec<String> {
        vec!["u".into()]
    }
    fn path_names(&self) -> Vec<String> {
        vec![]
    }
    fn eval<S: Scalar>(
        &self,
        _t: S,
        x: &[S],
        u: &[S],
        f: &mut [S],
        _p: &mut [S],
        l: &mut [S],
    ) -> Result<(), ModelError> {
        f[0] = u[0];
        l[0] = (x[0] * x[0] + u[0] * u[0]) * 0.5;
        Ok(())
    }
}

fn brachistochrone(xf: f64, yf: f64) -> Problem {
    Problem {
        name: "brachistochrone".into(),
        phases: vec![Phase {
            name: "slide".into(),
            model: Box::new(Brach),
            state_bounds: vec![
                Bound::new(0.0, 20.0),
                Bound::new(0.0, 20.0),
                Bound::new(0.0, 50.0),
            ],
            initial_state: vec![Bound::fixed(0.0); 3],
            final_state: vec![Bound::fixed(xf), Bound::fixed(yf), Bound::FREE],
            control_bounds: vec![Bound::new(0.0, std::f64::consts::PI)],
            path_bounds: vec![],
            t0: Bound::fixed(0.0),
            tf: Bound::new(0.1, 10.0),
            duration: Bound::FREE,
            boundary: vec![],
            lagrange_weight: 0.0,
            control_rate: vec![None],
            control_parameter: vec![None],
            guess: Guess {
                time_s: vec![0.0, 2.0],
                states: vec![vec![0.0, 0.0, 0.0], vec![xf, yf, 10.0]],
                controls: vec![vec![0.5], vec![1.5]],
            },
        }],
        linkages: vec![],
        mayer: vec![MayerTerm {
            phase: 0,
            end: End::Final,
            function: Box::new(Component {
                index: 3,
                name: "tf_s".into(),
            }),
            weight: 1.0,
        }],
        objective_scale: None,
        parameters: vec![],
        parameter_objective: vec![],
        state_parameters: vec![],
    }
}

/// The cycloid's final time to the point (xf, yf), by Newton on (φ − sin φ)/(1 − cos φ) = xf/yf.
fn cycloid_time(xf: f64, yf: f64) -> f64 {
    let r = xf / yf;
    let mut p: f64 = 2.0;
    for _ in 0..60 {
        let f = (p - p.sin()) / (1.0 - p.cos()) - r;
        let df =
            ((1.0 - p.cos()) * (1.0 - p.cos()) - (p - p.sin()) * p.sin()) / (1.0 - p.cos()).powi(2);
        p -= f / df;
    }
    let big_r = yf / (1.0 - p.cos());
    p * (big_r / G).sqrt()
}

fn lq() -> Problem {
    Problem {
        name: "lq".into(),
        phases: vec![Phase {
            name: "lq".into(),
            model: Box::new(Lq),
            state_bounds: vec![Bound::new(-10.0, 10.0)],
            initial_state: vec![Bound::fixed(1.0)],
            final_state: vec![Bound::FREE],
            control_bounds: vec![Bound::new(-10.0, 10.0)],
            path_bounds: vec![],
            t0: Bound::fixed(0.0),
            tf: Bound::fixed(1.0),
            duration: Bound::FREE,
            boundary: vec![],
            lagrange_weight: 1.0,
            control_rate: vec![None],
            control_parameter: vec![None],
            guess: Guess {
                time_s: vec![0.0, 1.0],
                states: vec![vec![1.0], vec![0.5]],
                controls: vec![vec![0.0], vec![0.0]],
            },
        }],
        linkages: vec![],
        mayer: vec![],
        objective_scale: Some(1.0),
        parameters: vec![],
        parameter_objective: vec![],
        state_parameters: vec![],
    }
}

fn opts(method: Method, n: usize) -> OptimizeOptions {
    OptimizeOptions {
        method,
        intervals: vec![n],
        refine_tolerance: None,
        ipopt: IpoptOptions {
            tol: 1e-12,
            ..IpoptOptions::default()
        },
        ..OptimizeOptions::default()
    }
}

/// HS on the brachistochrone (singular at v = 0) with 40 intervals: measured error 2.6e-9 s
/// the bound leaves an order of magnitude.
const BRACH_TF_TOL_S: f64 = 2e-8;

#[test]
fn val_brachistochrone_final_time_matches_cycloid() {
    let exact = cycloid_time(10.0, 5.0);
    for method in [Method::HermiteSimpson, Method::Radau { degree: 4 }] {
        let p = brachistochrone(10.0, 5.0);
        let r = optimize(&p, &opts(method, 40), None).expect("solve");
        assert!(r.status.is_success(), "{method:?}: {:?}", r.status);
        let tf = r.phases[0].tf;
        eprintln!(
            "{method:?}: tf = {tf:.12} exact {exact:.12} err {:.3e} iters {}",
            tf - exact,
            r.iterations()
        );
        assert!(
            (tf - exact).abs() < BRACH_TF_TOL_S,
            "{method:?}: tf {tf} vs {exact}"
        );
    }
}

#[test]
fn val_lq_convergence_order() {
    let exact = 0.5 * 1f64.tanh();
    for (method, min_order) in [
        // HS is fourth order; 3.5 leaves room for the pre-asymptotic range.
        (Method::HermiteSimpson, 3.5),
        // LGR with K = 3 per interval: objective error O(h^{2K−1}) = O(h⁵) for smooth
        // problems; 4.5 leaves the same room.
        (Method::Radau { degree: 3 }, 4.5),
    ] {
        let errs: Vec<f64> = [4usize, 8, 16]
            .iter()
            .map(|&n| {
                let p = lq();
                let r = optimize(&p, &opts(method, n), None).expect("solve");
                assert!(r.status.is_success());
                (r.objective - exact).abs()
            })
            .collect();
        let o1 = (errs[0] / errs[1]).log2();
        let o2 = (errs[1] / errs[2]).log2();
        eprintln!("{method:?}: errors {errs:?}, orders {o1:.2} {o2:.2}");
        assert!(
            o1 > min_order && o2 > min_order,
            "{method:?}: orders {o1} {o2}"
        );
    }
}

/// Refinement to η ≤ 1e-7 reaches the cycloid to better than the fixed-mesh bound.
const REFINED_TF_TOL_S: f64 = 1e-8;

#[test]
fn val_mesh_refinement_reduces_error() {
    let exact = cycloid_time(10.0, 5.0);
    let p = brachistochrone(10.0, 5.0);
    let mut o = opts(Method::HermiteSimpson, 8);
    o.refine_tolerance = Some(1e-7);
    let r = optimize(&p, &o, None).expect("solve");
    assert!(r.status.is_success());
    assert!(r.passes.len() > 1, "refinement expected");
    let last = r.passes.last().expect("pass");
    eprintln!(
        "passes: {:?}",
        r.passes
            .iter()
            .map(|p| (p.intervals.clone(), p.max_error.clone(), p.iterations))
            .collect::<Vec<_>>()
    );
    assert!(last.max_error[0] <= 1e-7);
    assert!(
        (r.phases[0].tf - exact).abs() < REFINED_TF_TOL_S,
        "tf {} vs {exact}",
        r.phases[0].tf
    );
}
