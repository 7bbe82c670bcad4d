//! `lvsim-bench CASE [--repeat N] [--dt S] [--method M] [--csv PATH]`: wall-clock throughput of the simulator
//! on one case file, for the JSBSim comparison (`bench/jsbsim_compare.sh`).
//!
//! Loads the case once, then flies it `N` times with [`lvsim::sim::run::run`] (the same call
//! `lvsim run` makes: integration, event detection and recording of the sampled outputs at the
//! case's `output_step_s`) and times each run with [`std::time::Instant`]. Loading and CSV
//! writing are outside the timed region. `--dt` replaces the step of every fixed-step (RK4,
//! AB4, ABM4) phase, so both tools can be run at the same step; `--method rk4|ab4|abm4`
//! replaces the method of every fixed-step phase.
//!
//! Prints one line of `key=value` pairs (machine-read by `bench/jsbsim_nesc.py`):
//! `steps` and `evaluations` of one run, the best and median wall time of one run (s),
//! `steps_per_s` and `ns_per_eval` from the best time (the least disturbed run on a shared
//! machine), and `steps_per_s_median`. With `--csv`, the last run's time history is written
//! (the case's `signals`, as `lvsim run` writes them; all by default).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use lvsim::sim::case::load_case;
use lvsim::sim::integrate::AdamsMethod;
use lvsim::sim::run::{IntegratorChoice, Status, run};

/// Throughput of lvsim on one case file.
#[derive(Parser, Debug)]
#[command(name = "lvsim-bench", version, about)]
struct Args {
    /// Case file (TOML).
    case: PathBuf,
    /// Number of timed runs.
    #[arg(long, default_value_t = 20)]
    repeat: usize,
    /// Replace the step (s) of every fixed-step phase.
    #[arg(long)]
    dt: Option<f64>,
    /// Replace the method of every fixed-step phase: rk4, ab4 or abm4.
    #[arg(long)]
    method: Option<String>,
    /// Write the last run's time history here (CSV).
    #[arg(long)]
    csv: Option<PathBuf>,
}

/// What can go wrong.
#[derive(Debug, thiserror::Error)]
enum BenchError {
    /// The case file has problems.
    #[error("{0}")]
    Case(#[from] lvsim::config::Issues),
    /// A bad command-line value.
    #[error("{0}")]
    Usage(String),
    /// The run did not end by a stop event.
    #[error("{case}: run ended with {status:?}")]
    Run {
        /// Case file.
        case: String,
        /// Its status.
        status: Status,
    },
    /// CSV output.
    #[error("{path}: {reason}")]
    Write {
        /// Path.
        path: String,
        /// Why.
        reason: String,
    },
}

fn bench(args: &Args) -> Result<(), BenchError> {
    if args.repeat == 0 {
        return Err(BenchError::Usage("--repeat must be ≥ 1".into()));
    }
    let mut mission = load_case(&args.case)?;
    if let Some(dt) = args.dt
        && !(dt.is_finite() && dt > 0.0)
    {
        return Err(BenchError::Usage(format!("--dt {dt}: must be > 0")));
    }
    let method = match args.method.as_deref() {
        None => None,
        Some("rk4") => Some(None),
        Some("ab4") => Some(Some(AdamsMethod::Ab4)),
        Some("abm4") => Some(Some(AdamsMethod::Abm4)),
        Some(other) => {
            return Err(BenchError::Usage(format!(
                "--method {other}: expected rk4, ab4 or abm4"
            )));
        }
    };
    for p in mission.phases.iter_mut().chain(
        mission
            .branches
            .iter_mut()
            .flat_map(|b| b.phases.iter_mut()),
    ) {
        let (old_method, old_step) = match p.integrator {
            IntegratorChoice::Rk4 { step_s } => (None, step_s),
            IntegratorChoice::Adams { method, step_s } => (Some(method), step_s),
            IntegratorChoice::Adaptive { .. } => continue,
        };
        let step_s = args.dt.unwrap_or(old_step);
        p.integrator = match method.unwrap_or(old_method) {
            None => IntegratorChoice::Rk4 { step_s },
            Some(method) => IntegratorChoice::Adams { method, step_s },
        };
    }
    let mut times = Vec::with_capacity(args.repeat);
    let mut last = None;
    for _ in 0..args.repeat {
        let t0 = Instant::now();
        let r = run(std::hint::black_box(&mission));
        times.push(t0.elapsed().as_secs_f64());
        last = Some(r);
    }
    let Some(r) = last else {
        return Err(BenchError::Usage("no run".into()));
    };
    if !matches!(r.status, Status::Stopped { .. }) {
        return Err(BenchError::Run {
            case: args.case.display().to_string(),
            status: r.status,
        });
    }
    times.sort_by(f64::total_cmp);
    let best = times[0];
    let median = times[times.len() / 2];
    println!(
        "steps={} evaluations={} t_final_s={} best_s={best:.6e} median_s={median:.6e} \
         steps_per_s={:.6e} steps_per_s_median={:.6e} ns_per_eval={:.3}",
        r.steps,
        r.evaluations,
        r.t_final,
        r.steps as f64 / best,
        r.steps as f64 / median,
        best * 1e9 / r.evaluations as f64,
    );
    if let Some(path) = &args.csv {
        r.write_csv_columns(path, mission.output_signals.as_deref())
            .map_err(|e| BenchError::Write {
                path: path.display().to_string(),
                reason: e.to_string(),
            })?;
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match bench(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("lvsim-bench: {e}");
            ExitCode::FAILURE
        }
    }
}
