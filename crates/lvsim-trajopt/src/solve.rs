//! The optimization driver: transcribe, solve with IPOPT, estimate the collocation error,
//! refine the mesh and warm-start, until the error meets the tolerance.
//!
//! **Structure fallback.** Each mesh is transcribed with [`OptimizeOptions::structure`]
//! (by default the tape's structure, [`Sparsity::Tape`], found at the pass's initial guess).
//! If an evaluation inside IPOPT finds a derivative entry outside that structure non-zero
//! (the model took a branch not seen at the guess: a table segment, a clamp, a `max`), the
//! transcription ends the run with [`TranscriptionError::StructureChanged`]; the driver then
//! rebuilds the same mesh with [`Sparsity::Dense`] and solves again from the same starting
//! point and options. The message is kept in [`MeshPass::structure_fallback`] (and listed by
//! [`OptimizationResult::structure_fallbacks`]), the aborted run's iterations and time are
//! counted in the pass, and the progress observer sees the re-solve's iterations, numbered
//! from 0 again, under the same pass number. The next pass (refined mesh) finds its structure
//! again at its own initial guess (the previous solution).

use std::time::Instant;

use crate::collocation::Method;
use crate::ipopt::{IpoptError, IpoptOptions, SolveStatus, solve};
use crate::nlp::{IterationInfo, Nlp};
use crate::problem::{Guess, Problem};
use crate::refine::{guess_from, interval_errors, refine_mesh};
use crate::transcription::{Mesh, PhaseTrajectory, Sparsity, Transcription, TranscriptionError};

/// Options of [`optimize`].
#[derive(Debug, Clone)]
pub struct OptimizeOptions {
    /// Collocation method.
    pub method: Method,
    /// Initial number of mesh intervals per phase (one entry, or one per phase).
    pub intervals: Vec<usize>,
    /// Mesh-refinement tolerance on the relative collocation error η (see [`crate::refine`]);
    /// `None` solves on the initial mesh only.
    pub refine_tolerance: Option<f64>,
    /// Most refinement passes.
    pub max_refinements: usize,
    /// Most intervals per phase.
    pub max_intervals: usize,
    /// IPOPT options.
    pub ipopt: IpoptOptions,
    /// Derivative structure of the NLP (see the module doc, "Structure fallback").
    pub structure: Sparsity,
    /// Evaluate the collocation points in parallel (default `true`), on a thread pool of the
    /// solve's own that IPOPT runs in (see `evaluation_pool`; `RAYON_NUM_THREADS` sets its
    /// size). Serial when `false`, on one CPU, or when `optimize` is called from a rayon
    /// worker (a study already parallel over cases). On the 2-core benchmark machine
    /// (shuttle HS 100 / 200 / 400, Delta III ECI HS 20; best of 10, three rounds) the solve
    /// takes 0.103–0.120 / 0.185–0.191 / 0.404–0.423 / 0.082–0.086 s parallel against
    /// 0.129–0.131 / 0.236–0.251 / 0.516–0.520 / 0.098–0.115 s serial. The results are the
    /// same either way: each point is evaluated by one thread, and the assembly is serial.
    pub parallel: bool,
}

impl Default for OptimizeOptions {
    fn default() -> Self {
        Self {
            method: Method::HermiteSimpson,
            intervals: vec![20],
            refine_tolerance: None,
            max_refinements: 6,
            max_intervals: 2000,
            // IPOPT's own default barrier strategy (monotone): on Betts' shuttle the adaptive
            // strategy converged to a spurious local optimum with one midpoint control at its
            // bound; monotone reaches CasADi's optimum (also run with IPOPT's defaults).
            ipopt: IpoptOptions {
                mu_strategy: "monotone".into(),
                ..IpoptOptions::default()
            },
            structure: Sparsity::Dense,
            parallel: true,
        }
    }
}

/// Failures before or around the solver (the solver's own outcomes are statuses).
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// The problem is malformed or the model fails at the guess.
    #[error("problem: {0}")]
    Problem(#[from] TranscriptionError),
    /// IPOPT rejected the problem or an option.
    #[error("IPOPT: {0}")]
    Ipopt(#[from] IpoptError),
    /// The threads for parallel evaluation could not be started.
    #[error("could not start the evaluation threads (set parallel = false to run serially): {0}")]
    Threads(String),
}

/// One solve on one mesh.
#[derive(Debug, Clone)]
pub struct MeshPass {
    /// Intervals per phase.
    pub intervals: Vec<usize>,
    /// NLP variables, constraints, Jacobian and Hessian non-zeros.
    pub nlp_size: (usize, usize, usize, usize),
    /// IPOPT's status.
    pub status: SolveStatus,
    /// IPOPT iterations (including those of a run ended by a structure change).
    pub iterations: usize,
    /// Objective (unscaled).
    pub objective: f64,
    /// Largest interval error per phase after the solve.
    pub max_error: Vec<f64>,
    /// Time to build the transcription (s).
    pub setup_s: f64,
    /// Time in IPOPT (s), including a run ended by a structure change.
    pub solve_s: f64,
    /// The derivative structure of the (last) solve of this pass.
    pub structure: Sparsity,
    /// Why the pass was solved again with [`Sparsity::Dense`]: the
    /// [`TranscriptionError::StructureChanged`] message that ended the run with the tape's
    /// structure, with its iterations (`None`: no fallback).
    pub structure_fallback: Option<String>,
    /// Work of lvsim's KKT solver in the pass (all solves of it; zero with MUMPS).
    pub kkt: crate::linsolve::LinsolveStats,
}

/// A violated constraint at the returned point.
#[derive(Debug, Clone)]
pub struct Violation {
    /// What the row is.
    pub what: String,
    /// Value.
    pub value: f64,
    /// Bounds.
    pub bounds: (f64, f64),
}

/// The optimal value of a static parameter ([`crate::problem::Parameter`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ParameterValue {
    /// Name.
    pub name: String,
    /// Value (SI).
    pub value: f64,
    /// IPOPT's lower-bound multiplier z_L ≥ 0, unscaled: the objective's rate of increase
    /// per unit of the parameter as the lower bound pushes it up (0 when inactive).
    pub multiplier_lower: f64,
    /// Upper-bound multiplier z_U ≥ 0, unscaled (0 when inactive).
    pub multiplier_upper: f64,
}

/// Result of [`optimize`].
#[derive(Debug, Clone)]
pub struct OptimizationResult {
    /// Status of the last solve.
    pub status: SolveStatus,
    /// Objective of the last solve (unscaled).
    pub objective: f64,
    /// Trajectory per phase (points of the final mesh).
    pub phases: Vec<PhaseTrajectory>,
    /// The static parameters, in problem order.
    pub parameters: Vec<ParameterValue>,
    /// Unscaled constraint multipliers of the last solve (defects first, see
    /// [`Transcription`]).
    pub multipliers: Vec<f64>,
    /// Largest constraint violations (worst first; empty when feasible to 1e-6 relative).
    pub violations: Vec<Violation>,
    /// The passes (initial mesh and refinements).
    pub passes: Vec<MeshPass>,
    /// Total wall time (s).
    pub total_s: f64,
    /// Error message of a model evaluation that failed inside the solver, or of the error
    /// estimate / constraint report after it (refinement then stops), if any.
    pub eval_error: Option<String>,
    /// The last pass's objective scale: the solver (and [`IterationInfo::objective`]) sees
    /// objective / scale.
    pub objective_scale: f64,
}

impl OptimizationResult {
    /// Total IPOPT iterations over all passes.
    pub fn iterations(&self) -> usize {
        self.passes.iter().map(|p| p.iterations).sum()
    }
    /// Total time in IPOPT (s).
    pub fn solve_s(&self) -> f64 {
        self.passes.iter().map(|p| p.solve_s).sum()
    }
    /// The structure-fallback notes of the passes that needed one
    /// ([`MeshPass::structure_fallback`]).
    pub fn structure_fallbacks(&self) -> Vec<&str> {
        self.passes
            .iter()
            .filter_map(|p| p.structure_fallback.as_deref())
            .collect()
    }
}

/// Observer of solver iterations: (mesh pass, iteration).
pub type Progress<'a> = &'a mut (dyn FnMut(usize, &IterationInfo) + Send);

/// The thread pool the solves run in when the points are evaluated in parallel: `None`
/// when serial — asked for, one thread only (`RAYON_NUM_THREADS=1` or one CPU), or called
/// from inside a rayon pool already (a study parallel over cases, whose threads are busy).
///
/// A pool of its own for each [`optimize`] call, and the whole IPOPT solve runs on one of its
/// threads: the callbacks' parallel loops then start on the calling worker, which works on
/// its share and takes back what the other threads have not stolen (a `join` inside the
/// pool), instead of handing every callback over from a thread outside the pool and sleeping
/// until it is done. On the 2-core benchmark machine that is what makes parallel evaluation
/// pay: shuttle HS 100 / 200 / 400 solve 0.129 / 0.243 / 0.518 s serial against 0.103 /
/// 0.185 / 0.404 s (best of 10, three rounds), where handing over from outside the pool gave
/// 0.122–0.136 / 0.216–0.245 s. Private, because a worker waiting in a `join` runs other jobs
/// of its pool: in the global pool that could be another caller's whole solve, nested inside
/// this one's callback on the same thread (IPOPT and the KKT solver's per-thread settings
/// are not re-entrant).
fn evaluation_pool(parallel: bool) -> Result<Option<rayon::ThreadPool>, OptimizeError> {
    if !parallel || rayon::current_thread_index().is_some() {
        return Ok(None);
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .thread_name(|i| format!("lvsim-trajopt-{i}"))
        .build()
        .map_err(|e| OptimizeError::Threads(e.to_string()))?;
    Ok((pool.current_num_threads() > 1).then_some(pool))
}

/// Solves `problem`, refining the mesh as asked. `progress` sees every IPOPT iteration with
/// the pass number.
pub fn optimize(
    problem: &Problem,
    options: &OptimizeOptions,
    mut progress: Option<Progress<'_>>,
) -> Result<OptimizationResult, OptimizeError> {
    let t_start = Instant::now();
    let np = problem.phases.len();
    let intervals = |i: usize| {
        options
            .intervals
            .get(i)
            .or(options.intervals.last())
            .copied()
            .unwrap_or(20)
            .max(1)
    };
    let mut meshes: Vec<Mesh> = (0..np).map(|i| Mesh::uniform(intervals(i))).collect();
    let mut guesses: Option<Vec<Guess>> = None;
    let mut parameter_guess: Option<Vec<f64>> = None;
    let mut passes = Vec::new();
    let mut ipopt = options.ipopt.clone();
    let pool = evaluation_pool(options.parallel)?;
    loop {
        let pass = passes.len();
        let mut structure = options.structure;
        let mut structure_fallback: Option<String> = None;
        let (mut setup_s, mut solve_s, mut aborted_iterations) = (0.0, 0.0, 0);
        let mut kkt = crate::linsolve::LinsolveStats::default();
        let (mut tr, sol) = loop {
            let t0 = Instant::now();
            let mut tr = Transcription::with_structure(
                problem,
                options.method,
                &meshes,
                guesses.as_deref(),
                parameter_guess.as_deref(),
                structure,
            )?;
            if let Some(p) = progress.as_deref_mut() {
                // Forward iterations to the caller with the pass number.
                let p: &mut (dyn FnMut(usize, &IterationInfo) + Send) = p;
                let cb: Box<dyn FnMut(&IterationInfo) -> bool + Send + '_> =
                    Box::new(move |info| {
                        p(pass, info);
                        true
                    });
                tr.on_iteration = Some(cb);
            }
            setup_s += t0.elapsed().as_secs_f64();
            tr.parallel = pool.is_some();
            let sol = match &pool {
                Some(pool) => {
                    let tr = &mut tr;
                    pool.install(|| solve(tr, &ipopt, None))?
                }
                None => solve(&mut tr, &ipopt, None)?,
            };
            tr.on_iteration = None;
            solve_s += sol.solve_time.as_secs_f64();
            kkt = kkt.plus(&sol.kkt);
            match tr.structure_error() {
                Some(e) if structure != Sparsity::Dense => {
                    // The tape's structure missed a branch: solve again, densely.
                    structure_fallback = Some(format!(
                        "{e}; the run with the tape's structure stopped after {} iterations, re-solved with the dense structure",
                        sol.iterations
                    ));
                    aborted_iterations += sol.iterations;
                    structure = Sparsity::Dense;
                }
                _ => break (tr, sol),
            }
        };
        let x = tr.unscaled(&sol.x);
        let phases = tr.trajectory(&x);
        let pvalues = tr.parameter_values(&x);
        let mut max_error = Vec::with_capacity(np);
        let mut errors = Vec::with_capacity(np);
        // A failure after the solve (error estimate, constraint report) is reported, and
        // stops refinement, rather than being taken as "no error".
        let mut post_error: Option<String> = None;
        for (pi, ph) in phases.iter().enumerate() {
            match interval_errors(&*problem.phases[pi].model, ph) {
                Ok(e) => {
                    max_error.push(e.iter().copied().fold(0.0, f64::max));
                    errors.push(e);
                }
                Err(e) => {
                    post_error = Some(format!(
                        "phase `{}`: collocation-error estimate failed: {e}",
                        ph.name
                    ));
                    max_error.push(f64::NAN);
                    errors.push(Vec::new());
                }
            }
        }
        let (n, m) = tr.size();
        let (nj, nh) = tr.nonzeros();
        // The NLP's objective is scaled; recompute the unscaled value from x.
        let objective = unscaled_objective(&mut tr, &sol.x);
        passes.push(MeshPass {
            intervals: meshes.iter().map(Mesh::intervals).collect(),
            nlp_size: (n, m, nj, nh),
            status: sol.status,
            iterations: sol.iterations + aborted_iterations,
            objective,
            max_error: max_error.clone(),
            setup_s,
            solve_s,
            structure,
            structure_fallback,
            kkt,
        });
        let success = sol.status.is_success();
        let mut new_meshes = Vec::with_capacity(np);
        let mut refined = false;
        if let (true, Some(tol), None) = (success, options.refine_tolerance, &post_error)
            && pass < options.max_refinements
        {
            for (pi, e) in errors.iter().enumerate() {
                match refine_mesh(&meshes[pi], e, tol, options.method, options.max_intervals) {
                    Some(m) => {
                        refined = true;
                        new_meshes.push(m);
                    }
                    None => new_meshes.push(meshes[pi].clone()),
                }
            }
        }
        if !refined {
            let g = match tr.constraints_unscaled(&x) {
                Ok(g) => g,
                Err(e) => {
                    post_error.get_or_insert(format!("constraint report failed: {}", e.0));
                    Vec::new()
                }
            };
            let (lo, hi) = tr.constraint_bounds();
            let mut viol: Vec<(f64, usize)> = g
                .iter()
                .enumerate()
                .map(|(r, &v)| {
                    let d = (lo[r] - v).max(v - hi[r]).max(0.0);
                    let scale = lo[r].abs().max(hi[r].abs()).clamp(1.0, 1e300);
                    (d / scale, r)
                })
                .filter(|&(d, _)| d > 1e-6)
                .collect();
            viol.sort_by(|a, b| b.0.total_cmp(&a.0));
            let violations = viol
                .iter()
                .take(10)
                .map(|&(_, r)| Violation {
                    what: tr.describe_row(r),
                    value: g[r],
                    bounds: (lo[r], hi[r]),
                })
                .collect();
            let zl = tr.unscaled_bound_multipliers(&sol.mult_x_l);
            let zu = tr.unscaled_bound_multipliers(&sol.mult_x_u);
            let parameters = problem
                .parameters
                .iter()
                .enumerate()
                .map(|(k, p)| ParameterValue {
                    name: p.name.clone(),
                    value: pvalues[k],
                    multiplier_lower: zl.get(k).copied().unwrap_or(f64::NAN),
                    multiplier_upper: zu.get(k).copied().unwrap_or(f64::NAN),
                })
                .collect();
            return Ok(OptimizationResult {
                status: sol.status,
                objective,
                phases,
                parameters,
                multipliers: tr.unscaled_multipliers(&sol.mult_g),
                violations,
                passes,
                total_s: t_start.elapsed().as_secs_f64(),
                eval_error: match (sol.eval_error.map(|e| e.0), post_error) {
                    (Some(a), Some(b)) => Some(format!("{a}; {b}")),
                    (a, b) => a.or(b),
                },
                objective_scale: tr.objective_scale(),
            });
        }
        guesses = Some(phases.iter().map(guess_from).collect());
        parameter_guess = Some(pvalues);
        meshes = new_meshes;
        // Warm start from a converged neighbour: start the barrier small.
        ipopt.extra.retain(|(k, _)| k != "mu_init");
        ipopt
            .extra
            .push(("mu_init".into(), crate::ipopt::OptionValue::Num(1e-5)));
    }
}

fn unscaled_objective(tr: &mut Transcription<'_>, y: &[f64]) -> f64 {
    let f = tr.objective(y).unwrap_or(f64::NAN);
    f * tr.objective_scale()
}
