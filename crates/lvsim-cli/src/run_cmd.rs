//! `lvsim run CASE -o DIR` and `lvsim check CASE`.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lvsim::sim::case::load_case;
use lvsim::sim::run::{Mission, RunResult, Status, run_with_progress};

use crate::plots;

/// Inputs of `lvsim run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Case file (TOML).
    case: PathBuf,
    /// Output directory (created).
    #[arg(short, long)]
    output: PathBuf,
    /// Do not write the SVG quick-look plots.
    #[arg(long)]
    no_plots: bool,
}

/// Inputs of `lvsim check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// Case file (TOML).
    case: PathBuf,
}

/// Problems of `lvsim run`/`check`.
#[derive(Debug, thiserror::Error)]
pub enum RunCmdError {
    /// The case has problems.
    #[error("{0}")]
    Case(#[from] lvsim::config::Issues),
    /// Output could not be written.
    #[error("{path}: {reason}")]
    Write {
        /// Path.
        path: String,
        /// Why.
        reason: String,
    },
    /// The run ended in failure (its outputs were written).
    #[error("run failed at t = {t} s: {reason} (outputs up to then written to {dir})")]
    Failed {
        /// Time.
        t: f64,
        /// Why.
        reason: String,
        /// Output directory.
        dir: String,
    },
    /// The plots could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] plots::PlotError),
}

/// Wall time after which the progress spinner appears (shorter runs print nothing extra).
pub(crate) const SPINNER_DELAY: Duration = Duration::from_secs(1);
/// Shortest interval between spinner updates.
pub(crate) const SPINNER_INTERVAL: Duration = Duration::from_millis(100);

/// Runs the mission with a spinner on stderr showing the simulated time and the number of
/// output rows so far. The spinner appears only after [`SPINNER_DELAY`] of wall time and only when stderr
/// is a terminal (indicatif draws nothing otherwise, so logs stay clean); it is cleared at the end.
fn run_with_spinner(mission: &Mission) -> RunResult {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    let start = Instant::now();
    let mut last = start;
    let mut shown = false;
    let mut rows: u64 = 0;
    let result = run_with_progress(mission, &mut |t| {
        rows += 1;
        let now = Instant::now();
        if now.duration_since(last) < SPINNER_INTERVAL {
            return;
        }
        last = now;
        if !shown {
            if now.duration_since(start) < SPINNER_DELAY {
                return;
            }
            bar.set_draw_target(ProgressDrawTarget::stderr());
            shown = true;
        }
        bar.set_message(format!("t = {t:.1} s, {rows} rows"));
        bar.tick();
    });
    bar.finish_and_clear();
    result
}

fn json_str(s: &str) -> String {
    let mut o = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '\n' => o.push_str("\\n"),
            c if (c as u32) < 0x20 => o.push_str(&format!("\\u{:04x}", c as u32)),
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// Validates a case without running it.
pub fn check(a: &CheckArgs) -> Result<(), RunCmdError> {
    let m = load_case(&a.case)?;
    println!(
        "{}: ok ({} phase(s), {}-DOF)",
        a.case.display(),
        m.phases.len(),
        if m.dof == lvsim::sim::run::Dof::Six {
            6
        } else {
            3
        }
    );
    Ok(())
}

/// Runs a case and writes `history.csv` (and `history_<body>.csv` per separated body),
/// `summary.json` and, unless `--no-plots`, the SVG quick-look plots to the output directory.
pub fn run_case(a: &RunArgs) -> Result<(), RunCmdError> {
    let mission = load_case(&a.case)?;
    let dir = a.output.display().to_string();
    let werr = |path: String| {
        move |e: std::io::Error| RunCmdError::Write {
            path,
            reason: e.to_string(),
        }
    };
    std::fs::create_dir_all(&a.output).map_err(werr(dir.clone()))?;
    let t0 = Instant::now();
    let result = run_with_spinner(&mission);
    let wall = t0.elapsed().as_secs_f64();
    let csv_path = a.output.join("history.csv");
    result
        .write_csv_columns(&csv_path, mission.output_signals.as_deref())
        .map_err(|e| RunCmdError::Write {
            path: csv_path.display().to_string(),
            reason: e.to_string(),
        })?;
    let status = match &result.status {
        Status::Completed => "completed".to_string(),
        Status::Stopped { event } => format!("stopped: {event}"),
        Status::GroundImpact => "ground impact".to_string(),
        Status::Failed { t, reason } => format!("failed at t = {t} s: {reason}"),
    };
    let last = result.rows.last();
    let final_state: Vec<String> = match last {
        Some(r) => result
            .catalogue
            .names()
            .iter()
            .zip(r)
            // The recorded signals (the others are not computed: NaN).
            .filter(|(n, _)| {
                mission
                    .output_signals
                    .as_ref()
                    .is_none_or(|sel| sel.contains(n))
            })
            .map(|(n, v)| {
                format!(
                    "    {}: {}",
                    json_str(n),
                    if v.is_finite() {
                        format!("{v}")
                    } else {
                        "null".into()
                    }
                )
            })
            .collect(),
        None => vec![],
    };
    let events: Vec<String> = result
        .events
        .iter()
        .map(|e| {
            format!(
                "    {{\"phase\": {}, \"event\": {}, \"time_s\": {}}}",
                json_str(&e.phase),
                json_str(&e.event),
                e.t
            )
        })
        .collect();
    let summary = format!(
        "{{\n  \"case\": {},\n  \"status\": {},\n  \"t_final_s\": {},\n  \"steps\": {},\n  \"derivative_evaluations\": {},\n  \"wall_time_s\": {},\n  \"events\": [\n{}\n  ],\n  \"final\": {{\n{}\n  }}\n}}\n",
        json_str(&mission.name),
        json_str(&status),
        result.t_final,
        result.steps,
        result.evaluations,
        wall,
        events.join(",\n"),
        final_state.join(",\n")
    );
    let mut branch_lines = Vec::new();
    for (name, b) in &result.branches {
        let bp = a.output.join(format!("history_{name}.csv"));
        b.write_csv_columns(&bp, mission.output_signals.as_deref())
            .map_err(|e| RunCmdError::Write {
                path: bp.display().to_string(),
                reason: e.to_string(),
            })?;
        let st = match &b.status {
            Status::Completed => "completed".to_string(),
            Status::Stopped { event } => format!("stopped: {event}"),
            Status::GroundImpact => "ground impact".to_string(),
            Status::Failed { t, reason } => format!("failed at t = {t} s: {reason}"),
        };
        branch_lines.push(format!(
            "    {{\"body\": {}, \"status\": {}, \"t_final_s\": {}, \"steps\": {}, \"history\": {}}}",
            json_str(name),
            json_str(&st),
            b.t_final,
            b.steps,
            json_str(&format!("history_{name}.csv"))
        ));
        eprintln!(
            "lvsim run: separated body {name} — {st}; t = {} s",
            b.t_final
        );
    }
    let summary = summary.replacen(
        "  \"events\":",
        &format!(
            "  \"separated_bodies\": [\n{}\n  ],\n  \"events\":",
            branch_lines.join(",\n")
        ),
        1,
    );
    let sp = a.output.join("summary.json");
    std::fs::write(&sp, summary).map_err(werr(sp.display().to_string()))?;
    eprintln!(
        "lvsim run: {} — {status}; t = {} s, {} steps, {:.3} s wall; wrote {dir}/history.csv, summary.json",
        mission.name, result.t_final, result.steps, wall
    );
    if !a.no_plots {
        let mut bodies = vec![plots::Body {
            name: "main",
            result: &result,
        }];
        bodies.extend(
            result
                .branches
                .iter()
                .map(|(name, b)| plots::Body { name, result: b }),
        );
        let files = plots::write_plots(&a.output, &bodies)?;
        let names: Vec<String> = files
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        eprintln!("lvsim run: plots: {}", names.join(", "));
    }
    if let Status::Failed { t, reason } = result.status {
        return Err(RunCmdError::Failed { t, reason, dir });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use lvsim::sim::run::run;

    /// The progress hook observes without changing the run: identical results to `run`, and one
    /// call per output row, at the row's time.
    #[test]
    fn progress_hook_is_called_per_row_and_changes_nothing() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let text = std::fs::read_to_string(root.join("examples/nesc/atmos_01_dropped_sphere.toml"))
            .unwrap();
        let vehicle = root.join("examples/vehicles/nesc-sphere.toml");
        let text = text
            .replace(
                "vehicle = \"../vehicles/nesc-sphere.toml\"",
                &format!("vehicle = {:?}", vehicle.display().to_string()),
            )
            .replace("value = 30.0", "value = 1.0");
        let dir = tempfile::tempdir().unwrap();
        let case = dir.path().join("case.toml");
        std::fs::write(&case, text).unwrap();
        let mission = load_case(&case).unwrap();

        let mut times = Vec::new();
        let with = run_with_progress(&mission, &mut |t| times.push(t));
        let without = run(&mission);
        assert_eq!(with.rows, without.rows);
        assert_eq!(with.steps, without.steps);
        assert_eq!(with.t_final, without.t_final);
        // One call per row, with the row's time: 0, 0.1, …, 0.9 s samples (output step 0.1 s)
        // and the end-event row at 1 s.
        let row_times = with.column("time_s").unwrap();
        assert_eq!(times, row_times);
        assert_eq!(times.len(), 11);
        for (k, t) in times.iter().enumerate() {
            assert!((t - 0.1 * k as f64).abs() < 1e-9, "row {k} at {t}");
        }
    }
}
