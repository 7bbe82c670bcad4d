//! Static parameters (`[[parameter]]`, `fixed_controls = { x = "name" }`): exact derivatives
//! through the shared parameter column, equivalence with a fixed control, the optimum against
//! an independent 1-D search over solves with the control fixed, and named errors for bad
//! input before IPOPT starts.
//!
//! The reference of `val_parameter_optimum_matches_a_1d_search` is independent of the
//! parameter code: every function value of the search is a solve of the problem with the
//! parameter replaced by a number in `fixed_controls` (no `[[parameter]]` table at all).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test helpers

use std::path::{Path, PathBuf};

use lvsim::math::Scalar;
use lvsim_trajopt::check::{DerivativeReport, check_derivatives};
use lvsim_trajopt::collocation::Method;
use lvsim_trajopt::endpoint::Component;
use lvsim_trajopt::model::{Dims, ModelError, PhaseModel};
use lvsim_trajopt::nlp::Nlp;
use lvsim_trajopt::ocp_file::load_problem;
use lvsim_trajopt::problem::{
    Bound, End, Guess, Linkage, MayerTerm, Parameter, ParameterTerm, Phase, Problem, StateParameter,
};
use lvsim_trajopt::solve::{OptimizationResult, optimize};
use lvsim_trajopt::transcription::{Mesh, Transcription, TranscriptionError};

const EXAMPLE: &str = "shuttle-glide-trim-alpha.toml";

fn example_text() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let vehicle = root.join("vehicles/betts-shuttle.toml");
    std::fs::read_to_string(root.join("trajopt").join(EXAMPLE))
        .expect("example")
        .replace(
            "\"../vehicles/betts-shuttle.toml\"",
            &format!("{:?}", vehicle.display().to_string()),
        )
}

fn write(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lvsim-trajopt-param-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("dir");
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write");
    p
}

fn solve_text(name: &str, text: &str) -> OptimizationResult {
    let case = load_problem(&write(name, text)).unwrap_or_else(|e| panic!("{e}"));
    let r = optimize(&case.problem, &case.options, None).expect("optimize");
    assert!(r.status.is_success(), "{name}: {:?}", r.status);
    r
}

/// The example with α fixed to `alpha_deg` by a number (no parameter anywhere).
fn fixed_alpha_text(alpha_deg: f64) -> String {
    let t = example_text();
    let start = t.find("[[parameter]]").expect("parameter table");
    let end = t.find("[[phase]]").expect("phase table");
    let mut t = format!("{}{}", &t[..start], &t[end..]);
    t = t.replace(
        "alpha_deg = \"alpha_trim\"",
        &format!("alpha_deg = {alpha_deg:?}"),
    );
    t
}

// ---------------------------------------------------------------------------------------
// 1. Derivatives.

/// A brachistochrone-like model with a second control `k` (the parameter in the tests) that
/// enters the dynamics, the path function and the integrand nonlinearly, together with the
/// free control and the states, so the parameter column has Jacobian entries in every row
/// kind and Hessian entries with itself, the states, the control and t₀/t_f.
struct BrachK;
impl PhaseModel for BrachK {
    fn dims(&self) -> Dims {
        Dims {
            nx: 3,
            nu: 2,
            np: 1,
            nl: 1,
        }
    }
    fn state_names(&self) -> Vec<String> {
        vec!["x_m".into(), "y_m".into(), "v_m_s".into()]
    }
    fn control_names(&self) -> Vec<String> {
        vec!["theta_rad".into(), "k".into()]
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
        let k = u[1];
        f[0] = x[2] * s * k;
        f[1] = x[2] * c;
        f[2] = c * 9.81 * k * k + (t * 0.1).sin() * 0.01 * k;
        p[0] = x[0] * x[1] * k + u[0] * u[0];
        l[0] = u[0] * u[0] * x[2] + t * t * 0.001 * k.exp();
        Ok(())
    }
}

fn brach_phase(name: &str, t0: Bound, guess_t: [f64; 2], parameter: usize) -> Phase {
    Phase {
        name: name.into(),
        model: Box::new(BrachK),
        state_bounds: vec![Bound::new(-30.0, 30.0); 3],
        initial_state: vec![Bound::FREE; 3],
        final_state: vec![Bound::FREE; 3],
        control_bounds: vec![Bound::new(-3.0, 3.0), Bound::new(0.2, 5.0)],
        path_bounds: vec![Bound::new(-100.0, 100.0)],
        t0,
        tf: Bound::new(0.1, 20.0),
        duration: Bound::FREE,
        boundary: vec![],
        lagrange_weight: 0.3,
        control_rate: vec![Some(5.0), Some(1.0)],
        control_parameter: vec![None, Some(parameter)],
        guess: Guess {
            time_s: guess_t.to_vec(),
            states: vec![vec![0.1, 0.2, 0.3], vec![10.0, 10.0, 12.0]],
            controls: vec![vec![0.5, 9.9], vec![1.2, 9.9]],
        },
    }
}

/// Two linked phases sharing one parameter (so its column collects the blocks of every point
/// of both phases), a second parameter in the second phase only that is also a boundary
/// value of the first, and an objective term on the first.
fn two_phase_problem() -> Problem {
    let mut a = brach_phase("a", Bound::new(-1.0, 1.0), [0.2, 2.0], 0);
    a.initial_state = vec![Bound::fixed(0.0); 3];
    let mut b = brach_phase("b", Bound::new(0.1, 20.0), [2.0, 4.0], 0);
    b.control_parameter = vec![Some(1), Some(0)];
    b.final_state = vec![Bound::fixed(20.0), Bound::fixed(20.0), Bound::FREE];
    Problem {
        name: "brach-k".into(),
        phases: vec![a, b],
        linkages: vec![Linkage {
            from: (0, End::Final),
            to: (1, End::Initial),
            states: (0..3).map(|i| (i, i, 0.0)).collect(),
            time: true,
        }],
        mayer: vec![MayerTerm {
            phase: 1,
            end: End::Final,
            function: Box::new(Component {
                index: 3,
                name: "tf".into(),
            }),
            weight: 1.0,
        }],
        parameters: vec![
            Parameter {
                name: "k".into(),
                bound: Bound::new(0.5, 2.0),
                guess: 1.1,
                scale: None,
            },
            Parameter {
                name: "theta_b".into(),
                bound: Bound::new(-2.0, 2.0),
                guess: 0.7,
                scale: Some(0.5),
            },
        ],
        parameter_objective: vec![ParameterTerm {
            parameter: 0,
            weight: 0.25,
        }],
        // The speed at the end of phase a is the second parameter (a linear row).
        state_parameters: vec![StateParameter {
            phase: 0,
            end: End::Final,
            state: 2,
            parameter: 1,
        }],
        objective_scale: None,
    }
}

/// Central differences on the scaled NLP: the better of steps 1e-5 and 1e-6 is limited by
/// truncation/round-off at ~1e-7 relative; a wrong or missing term is O(1) (as in
/// `val_benchmarks.rs`).
const FD_TOL: f64 = 1e-5;

fn fd_check(tr: &mut Transcription<'_>) -> DerivativeReport {
    let (n, m) = (tr.n_vars(), tr.n_cons());
    let mut y = vec![0.0; n];
    tr.initial_point(&mut y);
    // Off any special value.
    for (i, v) in y.iter_mut().enumerate() {
        *v += 1e-3 * ((i as f64) * 0.37).sin();
    }
    let lambda: Vec<f64> = (0..m).map(|i| ((i as f64) * 0.7).cos()).collect();
    let a = check_derivatives(tr, &y, 1.0, &lambda, 1e-5).expect("check");
    let b = check_derivatives(tr, &y, 1.0, &lambda, 1e-6).expect("check");
    DerivativeReport {
        jacobian: a.jacobian.min(b.jacobian),
        hessian: a.hessian.min(b.hessian),
        gradient: a.gradient.min(b.gradient),
        nonzeros: a.nonzeros,
    }
}

#[test]
fn val_parameter_derivatives_match_central_differences() {
    let p = two_phase_problem();
    for method in [Method::HermiteSimpson, Method::Radau { degree: 3 }] {
        let meshes = [
            Mesh {
                breaks: vec![0.0, 0.3, 1.0],
            },
            Mesh::uniform(2),
        ];
        let mut tr = Transcription::new(&p, method, &meshes).expect("transcription");
        // The parameter columns come first; column 0 (k) appears in both phases' blocks.
        let rows_k = tr
            .jacobian_structure()
            .iter()
            .filter(|&&(_, c)| c == 0)
            .count();
        let rep = fd_check(&mut tr);
        eprintln!("brach-k {method:?}: {rep:?}, Jacobian rows with k: {rows_k}");
        assert!(rows_k > 10, "{rows_k}");
        assert!(
            rep.jacobian < FD_TOL && rep.hessian < FD_TOL && rep.gradient < FD_TOL,
            "{method:?}: {rep:?}"
        );
    }
    // The example file (3-DOF model, the parameter in α's slot).
    let case = load_problem(&write("fd.toml", &example_text())).unwrap_or_else(|e| panic!("{e}"));
    for method in [Method::HermiteSimpson, Method::Radau { degree: 3 }] {
        let mut tr =
            Transcription::new(&case.problem, method, &[Mesh::uniform(2)]).expect("transcription");
        let rep = fd_check(&mut tr);
        eprintln!("{EXAMPLE} {method:?}: {rep:?}");
        assert!(
            rep.jacobian < FD_TOL && rep.hessian < FD_TOL && rep.gradient < FD_TOL,
            "{method:?}: {rep:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// 2. Equivalence with a fixed control.

/// The two NLPs have the same equations; the parameter version has one more variable, fixed
/// by its bounds. Both converge to IPOPT tol 1e-10: the optima agree to round-off.
const EQUIVALENCE_REL_TOL: f64 = 1e-10;

#[test]
fn val_parameter_with_equal_bounds_reproduces_the_fixed_control() {
    let v = 17.25;
    let param = example_text()
        .replace("bounds = [5.0, 40.0]", &format!("bounds = [{v:?}, {v:?}]"))
        .replace("guess = 15.0", &format!("guess = {v:?}"));
    let a = solve_text("equal_bounds.toml", &param);
    let b = solve_text("fixed.toml", &fixed_alpha_text(v));
    let rel = (a.objective - b.objective).abs() / b.objective.abs();
    eprintln!(
        "α = {v}°: parameter [v, v] objective {:.15}, fixed control {:.15}, relative Δ {rel:.2e}; parameter value {:.15}°",
        a.objective,
        b.objective,
        a.parameters[0].value.to_degrees()
    );
    assert!(rel < EQUIVALENCE_REL_TOL, "{rel}");
    assert!((a.parameters[0].value.to_degrees() - v).abs() < 1e-12);
    // The trajectory reports the parameter as the control value at every point.
    assert!(
        a.phases[0]
            .controls
            .iter()
            .all(|u| (u[0].to_degrees() - v).abs() < 1e-12)
    );
}

// ---------------------------------------------------------------------------------------
// 3. The optimum against a 1-D search.

/// Golden-section iterations over α ∈ [A_LO, A_HI] (deg): the bracket shrinks by 0.618 per
/// iteration, to 15 · 0.618^28 ≈ 2.1e-5°.
const GOLDEN_ITERATIONS: usize = 28;
const A_LO_DEG: f64 = 8.0;
const A_HI_DEG: f64 = 23.0;
/// The parameter optimum must lie in the search's final bracket, widened by the α error that
/// objective noise causes near a flat maximum f ≈ f* − c(α − α*)²: δα ≈ √(2ε/c) with
/// ε ≈ 1e-15 relative (measured objective agreement) and c ≈ 0.009 per deg² (measured) gives
/// ~5e-7°; the slack is 1e-6°.
const BRACKET_SLACK_DEG: f64 = 1e-6;
/// The parabola through samples ~0.01° either side of the best one: its vertex is off by the
/// asymmetry of f (cubic term) times the spacing — measured 5.0e-6° (4.7e-4° with 0.1°
/// spacing); the bound is ten times the measured error.
const PARABOLA_TOL_DEG: f64 = 5e-5;
/// The parameter optimum is the true maximum over α of the same discretized problem: it is
/// at least the search's best, and within round-off of it (flatness: an α error δ costs
/// only c δ² in the objective).
const OBJECTIVE_REL_TOL: f64 = 1e-9;

#[test]
fn val_parameter_optimum_matches_a_1d_search() {
    let t_start = std::time::Instant::now();
    let r = solve_text("param.toml", &example_text());
    let t_param = t_start.elapsed().as_secs_f64();
    let alpha_opt = r.parameters[0].value.to_degrees();
    let f_opt = r.objective;
    // The search: minimize the objective (−longitude) over α with α a fixed number.
    let mut solves = 0usize;
    let mut f = |a: f64| {
        solves += 1;
        solve_text(&format!("search_{solves}.toml"), &fixed_alpha_text(a)).objective
    };
    let g = (5f64.sqrt() - 1.0) / 2.0;
    let (mut a, mut b) = (A_LO_DEG, A_HI_DEG);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    let mut samples = vec![(c, fc), (d, fd)];
    for _ in 0..GOLDEN_ITERATIONS {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = f(c);
            samples.push((c, fc));
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = f(d);
            samples.push((d, fd));
        }
    }
    let t_search = t_start.elapsed().as_secs_f64() - t_param;
    let (a_best, f_best) = samples
        .iter()
        .copied()
        .min_by(|x, y| x.1.total_cmp(&y.1))
        .expect("samples");
    // Parabola through three samples around the minimum (spacing ~0.01°, where the curvature
    // still dominates the noise: c·0.01² ≈ 1e-6 ≫ 1e-15).
    let pick = |da: f64| {
        samples
            .iter()
            .copied()
            .min_by(|x, y| {
                (x.0 - a_best - da)
                    .abs()
                    .total_cmp(&(y.0 - a_best - da).abs())
            })
            .expect("sample")
    };
    let (p0, p1, p2) = (pick(-0.01), pick(0.0), pick(0.01));
    let num = (p1.0 - p0.0).powi(2) * (p1.1 - p2.1) - (p1.0 - p2.0).powi(2) * (p1.1 - p0.1);
    let den = (p1.0 - p0.0) * (p1.1 - p2.1) - (p1.0 - p2.0) * (p1.1 - p0.1);
    let a_parab = p1.0 - 0.5 * num / den;
    eprintln!(
        "parameter: α* = {alpha_opt:.8}°, objective {f_opt:.12} ({} iterations, {t_param:.3} s, z_L {:.2e}, z_U {:.2e})",
        r.iterations(),
        r.parameters[0].multiplier_lower,
        r.parameters[0].multiplier_upper
    );
    eprintln!(
        "search: {solves} fixed-α solves in {t_search:.2} s; best α = {a_best:.8}° objective {f_best:.12}; bracket [{a:.8}, {b:.8}]; parabola α = {a_parab:.8}° (points {p0:?} {p1:?} {p2:?})"
    );
    eprintln!(
        "Δα (parameter − golden) = {:.3e}°, Δα (parameter − parabola) = {:.3e}°, Δobjective (parameter − best) = {:.3e} (relative {:.3e})",
        alpha_opt - a_best,
        alpha_opt - a_parab,
        f_opt - f_best,
        (f_opt - f_best) / f_best.abs()
    );
    assert!(
        alpha_opt > A_LO_DEG + 1.0 && alpha_opt < A_HI_DEG - 1.0,
        "interior"
    );
    assert!(
        alpha_opt > a - BRACKET_SLACK_DEG && alpha_opt < b + BRACKET_SLACK_DEG,
        "α* {alpha_opt} outside the search's bracket [{a}, {b}]"
    );
    assert!((alpha_opt - a_parab).abs() < PARABOLA_TOL_DEG);
    assert!(f_opt <= f_best + OBJECTIVE_REL_TOL * f_best.abs());
    assert!((f_opt - f_best).abs() < OBJECTIVE_REL_TOL * f_best.abs());
    // Interior optimum: the bound multipliers are zero.
    assert!(r.parameters[0].multiplier_lower.abs() < 1e-6);
    assert!(r.parameters[0].multiplier_upper.abs() < 1e-6);
}

/// Mesh refinement warm-starts the parameter from the previous pass. LGR K = 4 refined to
/// 1e-9 against HS on 80 intervals: HS on 20 intervals is 5.4e-4° off the refined α*
/// (measured), so at order 4 HS 80 is ~2e-6° off; the bound leaves a factor 50.
const REFINED_ALPHA_TOL_DEG: f64 = 1e-4;

#[test]
fn val_parameter_survives_mesh_refinement() {
    let mut case =
        load_problem(&write("refine.toml", &example_text())).unwrap_or_else(|e| panic!("{e}"));
    case.options.intervals = vec![80];
    let hs = optimize(&case.problem, &case.options, None).expect("optimize");
    case.options.method = Method::Radau { degree: 4 };
    case.options.intervals = vec![4];
    case.options.refine_tolerance = Some(1e-9);
    let r = optimize(&case.problem, &case.options, None).expect("optimize");
    assert!(r.status.is_success(), "{:?}", r.status);
    let (a_hs, a_lgr) = (
        hs.parameters[0].value.to_degrees(),
        r.parameters[0].value.to_degrees(),
    );
    eprintln!(
        "refined LGR: α* = {a_lgr:.8}° (HS 80: {a_hs:.8}°, Δ {:.2e}°), passes {:?}",
        a_lgr - a_hs,
        r.passes
            .iter()
            .map(|p| (p.intervals.clone(), p.iterations))
            .collect::<Vec<_>>()
    );
    assert!(r.passes.len() > 1, "no refinement happened");
    assert!((a_lgr - a_hs).abs() < REFINED_ALPHA_TOL_DEG);
}

// ---------------------------------------------------------------------------------------
// A parameter as a boundary value: the second stage's propellant load.

/// The thrust-axis formulation: with the pitch/yaw angles (`delta-iii-ascent.toml`) IPOPT's
/// different iterates on the parameter version (one more variable and row) ended in another
/// local optimum (7521.22 kg against 7529.71 kg, both feasible) — that file's angles are known
/// to give spurious solutions; the thrust-axis controls do not.
const DELTA: &str = "delta-iii-ascent-thrust-axis.toml";
/// The second stage's load in examples/vehicles/delta-iii.toml (kg).
const UPPER_LOAD_KG: f64 = 16820.0;

fn delta_text() -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples");
    let vehicle = root.join("vehicles/delta-iii.toml");
    std::fs::read_to_string(root.join("trajopt").join(DELTA))
        .expect("example")
        .replace(
            "\"../vehicles/delta-iii.toml\"",
            &format!("{:?}", vehicle.display().to_string()),
        )
        // Tighter than the file's default 1e-8: the comparisons below are at 1e-10 and 1e-4/kg.
        .replace("intervals = 8", "intervals = 8\ntol = 1e-11")
}

/// Delta III with the second stage's initial load the parameter `upper_load` in `[lo, hi]`.
fn delta_with_load_parameter(lo: f64, hi: f64) -> String {
    let t = delta_text().replace(
        "burning_tank = \"upper.propellant\"",
        "burning_tank = \"upper.propellant\"\ninitial = { propellant_kg = \"upper_load\" }",
    );
    format!(
        "{t}\n[[parameter]]\nname = \"upper_load\"\nbounds = [{lo:?}, {hi:?}]\nguess = {hi:?}\n"
    )
}

/// Same NLP but for one fixed variable and one linear row `x₆(t₀) − p = 0` (IPOPT's iterates
/// differ): the optima agree to the solver's tolerance, 1e-11 here (measured 4.6e-14).
const DELTA_EQUIVALENCE_REL_TOL: f64 = 1e-10;
/// With the load's upper bound `hi` active, z_U = −∂objective/∂hi = ∂m_f/∂hi. Reference: the
/// central difference of two more solves at hi ± 10 kg — truncation ~f'''·h²/6 (negligible:
/// m_f is smooth in the load on a 10-kg scale) and objective noise ~1e-11 · 7500 kg / 20 kg;
/// measured Δ 1.2e-8 per kg, bound 1e-4.
const LOAD_MULTIPLIER_TOL: f64 = 1e-4;
const LOAD_STEP_KG: f64 = 10.0;

#[test]
fn val_parameter_as_initial_propellant() {
    let base = solve_text("delta.toml", &delta_text());
    let same = solve_text(
        "delta_param.toml",
        &delta_with_load_parameter(UPPER_LOAD_KG, UPPER_LOAD_KG),
    );
    let rel = (same.objective - base.objective).abs() / base.objective.abs();
    eprintln!(
        "Delta III: fixed load m_f {:.9} kg, parameter [L, L] {:.9} kg (relative Δ {rel:.2e})",
        -base.objective, -same.objective
    );
    assert!(rel < DELTA_EQUIVALENCE_REL_TOL, "{rel}");
    // At most L − 100 kg: the upper bound is active; its multiplier is ∂m_f/∂hi.
    let hi = UPPER_LOAD_KG - 100.0;
    let solve_hi =
        |name: &str, h: f64| solve_text(name, &delta_with_load_parameter(0.5 * UPPER_LOAD_KG, h));
    let less = solve_hi("delta_less.toml", hi);
    let up = solve_hi("delta_up.toml", hi + LOAD_STEP_KG);
    let down = solve_hi("delta_down.toml", hi - LOAD_STEP_KG);
    let fd = (down.objective - up.objective) / (2.0 * LOAD_STEP_KG);
    let p = &less.parameters[0];
    eprintln!(
        "Delta III load ≤ L − 100 kg: load {:.6} kg, m_f {:.6} kg (Δ {:.6} kg), z_L {:.3e}, z_U {:.9}, central difference ∂m_f/∂hi {fd:.9}",
        p.value,
        -less.objective,
        base.objective - less.objective,
        p.multiplier_lower,
        p.multiplier_upper
    );
    assert!((p.value - hi).abs() < 1e-6);
    assert!(
        (p.multiplier_upper - fd).abs() < LOAD_MULTIPLIER_TOL,
        "{fd}"
    );
    assert!(p.multiplier_lower.abs() < LOAD_MULTIPLIER_TOL);
}

// ---------------------------------------------------------------------------------------
// 4. Bad input.

fn load_err(name: &str, text: &str) -> String {
    match load_problem(&write(name, text)) {
        Ok(_) => panic!("{name}: expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn val_bad_parameters_are_named_before_the_solver() {
    let t = example_text();
    let e = load_err(
        "unknown.toml",
        &t.replace("alpha_deg = \"alpha_trim\"", "alpha_deg = \"alpha_trm\""),
    );
    assert!(
        e.contains("unknown.toml")
            && e.contains("phase[0].fixed_controls.alpha_deg")
            && e.contains("unknown parameter \"alpha_trm\""),
        "{e}"
    );
    let e = load_err(
        "order.toml",
        &t.replace("bounds = [5.0, 40.0]", "bounds = [40.0, 5.0]"),
    );
    assert!(
        e.contains("order.toml") && e.contains("parameter[0].bounds"),
        "{e}"
    );
    let e = load_err("outside.toml", &t.replace("guess = 15.0", "guess = 45.0"));
    assert!(
        e.contains("parameter[0].guess") && e.contains("outside the bounds"),
        "{e}"
    );
    let e = load_err("nan_guess.toml", &t.replace("guess = 15.0", "guess = nan"));
    assert!(
        e.contains("parameter[0].guess") && e.contains("not finite"),
        "{e}"
    );
    let e = load_err(
        "nan_bound.toml",
        &t.replace("bounds = [5.0, 40.0]", "bounds = [nan, 40.0]"),
    );
    assert!(e.contains("parameter[0].bounds"), "{e}");
    let e = load_err(
        "objective.toml",
        &format!("{t}\n[[objective]]\nparameter = \"alpha\"\nweight = 1.0\n"),
    );
    assert!(
        e.contains("objective[1].parameter") && e.contains("unknown parameter"),
        "{e}"
    );
    let e = load_err(
        "unused.toml",
        &t.replace("alpha_deg = \"alpha_trim\"", "alpha_deg = 15.0"),
    );
    assert!(
        e.contains("parameter[0]") && e.contains("used by no phase"),
        "{e}"
    );
    let e = load_err(
        "initial_param.toml",
        &t.replace("altitude_m = 30000.0,", "altitude_m = \"alpha_trim\","),
    );
    assert!(
        e.contains("phase[0].initial.altitude_m") && e.contains("only propellant_kg"),
        "{e}"
    );
    let e = load_err(
        "unknown_key.toml",
        &t.replace("guess = 15.0", "guess = 15.0\nscal = 2.0"),
    );
    assert!(e.contains("scal"), "{e}");

    // The Rust API checks the same before IPOPT.
    let case = load_problem(&write("ok.toml", &t)).unwrap_or_else(|e| panic!("{e}"));
    let mut p = case.problem;
    let mesh = [Mesh::uniform(2)];
    let transcribe = |p: &Problem| match Transcription::new(p, Method::HermiteSimpson, &mesh) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    };
    p.parameters[0].guess = 1.0; // rad, outside [5°, 40°]
    let e = transcribe(&p);
    assert!(
        matches!(&e, TranscriptionError::Parameter { name, .. } if name == "alpha_trim"),
        "{e}"
    );
    assert!(e.to_string().contains("outside its bounds"), "{e}");
    p.parameters[0].guess = 0.3;
    p.parameters[0].bound = Bound::new(f64::NAN, 1.0);
    let e = transcribe(&p);
    assert!(
        e.to_string().contains("parameter `alpha_trim`: bounds"),
        "{e}"
    );
    p.parameters[0].bound = Bound::new(0.1, 0.5);
    p.phases[0].control_parameter = vec![Some(3)];
    let e = transcribe(&p);
    assert!(e.to_string().contains("uses parameter 3"), "{e}");
    p.phases[0].control_parameter = vec![];
    let e = transcribe(&p);
    assert!(e.to_string().contains("control_parameter"), "{e}");
}
