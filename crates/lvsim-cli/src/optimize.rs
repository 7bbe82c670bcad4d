//! `lvsim optimize PROBLEM -o DIR`: solves a trajectory-optimization problem file
//! (`lvsim_trajopt::ocp_file`) and writes the solution.
//!
//! Outputs (all in DIR, written also when the solver fails, with its status):
//!
//! | file | content |
//! |------|---------|
//! | `trajectory.csv` | one row per point of the final mesh (collocation and interval points) of every phase |
//! | `reference.csv` | the reference for the inverse model, densely sampled at a fixed step |
//! | `iterations.csv` | every IPOPT iteration of every mesh pass |
//! | `summary.json` | status, objective, static parameters, mesh passes, timings, final times, violations, re-simulation |
//! | `*.svg` | quick-look plots (unless `--no-plots`), drawn by [`crate::plots`] |
//!
//! `trajectory.csv` columns: `phase`, `time_s`, `latitude_deg`, `longitude_deg`, `altitude_m`,
//! `speed_m_s`, `flight_path_deg`, `heading_deg` (Earth-relative), `mass_kg`, `propellant_kg`,
//! `mach`, `qbar_Pa`, `alpha_deg`, `beta_deg` (effective α*, β* of the model's evaluation, paper
//! eq. 11), `bank_deg`, `throttle`, then the optimized controls as `control_<name>` in the
//! problem file's units (degrees where the file wrote `_deg`), then the path-constraint values
//! as `path_<name>` (names from the model's `path_names()`, SI). Phases with different controls
//! or path constraints share one header (the union, in order of first appearance); a phase
//! leaves the others' cells empty. A control a static parameter supplies (`fixed_controls =
//! { throttle = "name" }`) is a `control_` column like the optimized ones, constant over
//! the phase.
//!
//! `summary.json` `parameters`: per `[[parameter]]`, `name`, `value` and `unit` (the file's:
//! `deg` for a parameter driving `_deg` controls, else SI), and IPOPT's bound multipliers
//! `multiplier_lower`, `multiplier_upper` (≥ 0, objective units per parameter unit; non-zero
//! only at an active bound).
//!
//! Every derived column comes from the model's own evaluation at the point
//! (`ThreeDofPhase::evaluate`), the same function the optimizer saw, so the file shows what
//! the solution means to the model. Where the evaluation fails at a point its cells are `NaN`.
//! The altitude is the model's reference altitude (that of its atmosphere; above the
//! ellipsoid unless the environment asks for a geoid).
//!
//! Bank angle: the control itself when μ is optimized; with an Euler-angle attitude
//! (pitch/yaw/roll controls or fixed) it is recovered from T_BN by
//! `lvsim::kinematics::angles::bank_angle` (paper eq. 8a, wind-free: it uses the
//! Earth-relative flight-path angles, so with wind it is the bank about the ground velocity);
//! otherwise the phase's fixed μ. The throttle is the command (optimized or fixed).
//!
//! `reference.csv` columns: `phase`, `time_s`, `alpha_deg`, `beta_deg`, `bank_deg`, `throttle`,
//! sampled every `--reference-step-s` (default 1 s) on one grid `t0 + k·h` from the first
//! phase's start, with the transcription's own interpolants (`lvsim_trajopt::refine::sample`);
//! each phase takes the grid points in `[t0, tf)` of the phase, and the last row is at the
//! last phase's `tf`. Rows whose time would not increase (overlapping phases) are left out,
//! so time is strictly increasing down the file. It covers the first flying body only (the
//! phases of `OcpCase::body` 0): a second body separated by `link_from` is in
//! `trajectory.csv` but not in the reference.
//!
//! `iterations.csv`: `pass`, `iteration`, `objective` (in the NLP's own scaling: the problem's
//! objective divided by its objective scale), `inf_pr`, `inf_du`, `mu`, `alpha_pr`,
//! `alpha_du`, `ls_trials`.
//!
//! Exit codes: 0 when the solver converged (optimal or acceptable), 1 when it did not (all
//! files are still written) or an output could not be written, 2 when the problem file has
//! problems (each printed with file and key; nothing is written) or the problem cannot be
//! transcribed (the model fails at the guess, IPOPT rejects an option).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lvsim::kinematics::angles::bank_angle;
use lvsim_trajopt::model::PointFunctions;
use lvsim_trajopt::nlp::IterationInfo;
use lvsim_trajopt::ocp_file::{OcpCase, load_problem};
use lvsim_trajopt::refine::sample;
use lvsim_trajopt::resim::{PhaseDeviation, resimulate};
use lvsim_trajopt::solve::{OptimizationResult, optimize};
use lvsim_trajopt::three_dof::{ControlVar, Quantity, ThreeDofPhase, quantity};
use lvsim_trajopt::transcription::PhaseTrajectory;
use serde_json::json;

use crate::plots::{self, Body, Group, Series, Signal, TIME, XAxis, sig, wrapped};
use crate::run_cmd::{SPINNER_DELAY, SPINNER_INTERVAL};

/// Inputs of `lvsim optimize`.
#[derive(Args, Debug)]
pub struct OptimizeArgs {
    /// Problem file (TOML).
    problem: PathBuf,
    /// Output directory (created).
    #[arg(short, long)]
    output: PathBuf,
    /// Do not write the SVG quick-look plots.
    #[arg(long)]
    no_plots: bool,
    /// Initial mesh intervals per phase (overrides the file's `intervals`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
    intervals: Option<u32>,
    /// Do not re-simulate the optimal controls.
    #[arg(long)]
    no_resim: bool,
    /// Time step of `reference.csv` (s).
    #[arg(long, default_value_t = 1.0)]
    reference_step_s: f64,
}

/// Problems of `lvsim optimize`.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeCmdError {
    /// The problem file has problems.
    #[error("{0}")]
    Problem(#[from] lvsim::config::Issues),
    /// A command-line value is out of range.
    #[error("{option}: {reason}")]
    Argument {
        /// Option.
        option: &'static str,
        /// Why.
        reason: String,
    },
    /// The problem could not be set up for the solver.
    #[error("{path}: {source}")]
    Setup {
        /// Problem file.
        path: String,
        /// Why.
        source: lvsim_trajopt::solve::OptimizeError,
    },
    /// Output could not be written.
    #[error("{path}: {reason}")]
    Write {
        /// Path.
        path: String,
        /// Why.
        reason: String,
    },
    /// The plots could not be drawn or written.
    #[error(transparent)]
    Plot(#[from] plots::PlotError),
    /// The solver did not converge (the outputs were written).
    #[error("solver did not converge: {status} (outputs written to {dir})")]
    NotConverged {
        /// IPOPT's status.
        status: String,
        /// Output directory.
        dir: String,
    },
}

impl OptimizeCmdError {
    /// Process exit code: 2 for an unusable problem or argument, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Problem(_) | Self::Argument { .. } | Self::Setup { .. } => 2,
            Self::Write { .. } | Self::Plot(_) | Self::NotConverged { .. } => 1,
        }
    }
}

/// Most violated constraints printed when the solver fails.
const PRINTED_VIOLATIONS: usize = 5;

/// One phase's output table: column names and rows (for CSV and plots).
struct Table {
    phase: String,
    names: Vec<String>,
    rows: Vec<Vec<f64>>,
    /// Event marks: the phase's start (for every phase after the first).
    events: Vec<(f64, String)>,
}

impl Table {
    fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

impl Series for Table {
    fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.index(name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
    fn events(&self) -> Vec<(f64, String)> {
        self.events.clone()
    }
}

/// Columns every phase has, in order (after `phase`).
const BASE_COLUMNS: [&str; 15] = [
    "time_s",
    "latitude_deg",
    "longitude_deg",
    "altitude_m",
    "speed_m_s",
    "flight_path_deg",
    "heading_deg",
    "mass_kg",
    "propellant_kg",
    "mach",
    "qbar_Pa",
    "alpha_deg",
    "beta_deg",
    "bank_deg",
    "throttle",
];

/// Reference-file columns (after `phase`).
const REFERENCE_COLUMNS: [&str; 5] = ["time_s", "alpha_deg", "beta_deg", "bank_deg", "throttle"];

/// Names of a phase's optimized controls in the file's units, `control_` prefixed, with the
/// factor from the solution's SI values.
fn control_columns(m: &ThreeDofPhase, deg: &[bool]) -> Vec<(String, f64)> {
    m.controls
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let si = c.name();
            if deg.get(i).copied().unwrap_or(false) {
                let base = si.strip_suffix("_rad").unwrap_or(si);
                (format!("control_{base}_deg"), 180.0 / std::f64::consts::PI)
            } else {
                (format!("control_{si}"), 1.0)
            }
        })
        .collect()
}

/// The derived values of one point: [`BASE_COLUMNS`] after `time_s`, NaN where the evaluation
/// fails.
fn point_values(m: &ThreeDofPhase, t: f64, x: &[f64], u: &[f64]) -> ([f64; 14], Vec<f64>) {
    let mut v = [f64::NAN; 14];
    let mut path = vec![f64::NAN; m.path.len()];
    let xm = lvsim_trajopt::three_dof::model_state(&m.model, m.form, t, x);
    let geo = |q: Quantity| quantity(&m.model, q, t, &xm, None).unwrap_or(f64::NAN);
    v[0] = geo(Quantity::Latitude).to_degrees();
    v[1] = geo(Quantity::Longitude).to_degrees();
    v[2] = geo(Quantity::Altitude);
    v[3] = geo(Quantity::Speed);
    v[4] = geo(Quantity::FlightPathAngle).to_degrees();
    v[5] = geo(Quantity::Heading).to_degrees();
    v[7] = xm[6];
    let commanded = |var: ControlVar| {
        m.controls
            .iter()
            .position(|c| *c == var)
            .and_then(|i| u.get(i).copied())
    };
    v[13] = commanded(ControlVar::Throttle).unwrap_or(m.fixed.throttle);
    if let Ok((_, ev)) = m.evaluate(t, x, u) {
        v[2] = ev.reference_altitude;
        v[6] = ev.mass;
        v[8] = ev.mach;
        v[9] = ev.qbar;
        v[10] = ev.aero_angles.alpha.to_degrees();
        v[11] = ev.aero_angles.beta.to_degrees();
        // An imposed attitude (Euler angles or thrust axis): the bank follows from T_BN.
        let euler = m.fixed.euler.is_some()
            || m.fixed.thrust_axis_i.is_some()
            || m.controls.iter().any(|c| {
                matches!(
                    c,
                    ControlVar::Pitch
                        | ControlVar::Yaw
                        | ControlVar::Roll
                        | ControlVar::ThrustAxis(_)
                )
            });
        let bank = match commanded(ControlVar::Bank) {
            Some(mu) => mu,
            None if euler => bank_angle(
                &ev.t_bn,
                ev.flight_path.chi,
                ev.flight_path.gamma,
                ev.aero_angles.alpha,
                ev.aero_angles.beta,
            ),
            None => m.fixed.mu,
        };
        v[12] = bank.to_degrees();
        for (p, q) in path.iter_mut().zip(&m.path) {
            *p = m.path_value(*q, t, &xm, u, Some(&ev)).unwrap_or(f64::NAN);
        }
    } else {
        v[6] = geo(Quantity::Mass);
    }
    (v, path)
}

/// The trajectory tables, one per phase.
fn trajectory_tables(case: &OcpCase, phases: &[PhaseTrajectory]) -> Vec<Table> {
    phases
        .iter()
        .enumerate()
        .filter_map(|(pi, tr)| {
            let m = case.models.get(pi)?;
            let deg = case.control_deg.get(pi).map(Vec::as_slice).unwrap_or(&[]);
            let controls = control_columns(m, deg);
            let path_names = case.problem.phases.get(pi)?.model.path_names();
            let mut names: Vec<String> = BASE_COLUMNS.iter().map(|s| s.to_string()).collect();
            names.extend(controls.iter().map(|(n, _)| n.clone()));
            names.extend(path_names.iter().map(|n| format!("path_{n}")));
            let rows = tr
                .time_s
                .iter()
                .zip(&tr.states)
                .zip(&tr.controls)
                .map(|((&t, x), u)| {
                    let (v, path) = point_values(m, t, x, u);
                    let mut row = Vec::with_capacity(names.len());
                    row.push(t);
                    row.extend_from_slice(&v);
                    row.extend(controls.iter().zip(u).map(|((_, f), ui)| ui * f));
                    row.extend(path);
                    row
                })
                .collect();
            let events = if pi > 0 {
                vec![(tr.t0, tr.name.clone())]
            } else {
                Vec::new()
            };
            Some(Table {
                phase: tr.name.clone(),
                names,
                rows,
                events,
            })
        })
        .collect()
}

/// The reference tables (dense samples), one per phase; see the module doc.
fn reference_tables(
    case: &OcpCase,
    phases: &[PhaseTrajectory],
    step_s: f64,
) -> Result<Vec<Table>, String> {
    let Some(t_start) = phases.first().map(|p| p.t0) else {
        return Ok(Vec::new());
    };
    // The first body's phases only (see the module doc); the last of them ends the table.
    let n = phases.len();
    let last_phase = (0..n)
        .rev()
        .find(|pi| case.body.get(*pi) == Some(&0))
        .unwrap_or(0);
    let mut last = f64::NEG_INFINITY;
    let mut out = Vec::with_capacity(n);
    for (pi, tr) in phases.iter().enumerate() {
        let (Some(m), Some(ph)) = (case.models.get(pi), case.problem.phases.get(pi)) else {
            continue;
        };
        if case.body.get(pi) != Some(&0) {
            continue;
        }
        let pf: &dyn PointFunctions = &*ph.model;
        let k0 = ((tr.t0 - t_start) / step_s).ceil().max(0.0) as u64;
        let mut times = Vec::new();
        let mut k = k0;
        loop {
            let t = t_start + k as f64 * step_s;
            if t >= tr.tf {
                break;
            }
            if t >= tr.t0 && t > last {
                times.push(t);
                last = t;
            }
            k += 1;
        }
        if pi == last_phase && tr.tf > last {
            times.push(tr.tf);
            last = tr.tf;
        }
        let samples = sample(pf, tr, &times).map_err(|e| format!("phase `{}`: {e}", tr.name))?;
        let rows = times
            .iter()
            .zip(&samples)
            .map(|(&t, (x, u))| {
                let (v, _) = point_values(m, t, x, u);
                vec![t, v[10], v[11], v[12], v[13]]
            })
            .collect();
        out.push(Table {
            phase: tr.name.clone(),
            names: REFERENCE_COLUMNS.iter().map(|s| s.to_string()).collect(),
            rows,
            events: Vec::new(),
        });
    }
    Ok(out)
}

/// Writes tables as one CSV: `phase`, then the union of the tables' columns.
fn write_tables(path: &Path, tables: &[Table]) -> Result<(), OptimizeCmdError> {
    let werr = |e: &dyn std::fmt::Display| OptimizeCmdError::Write {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let mut header: Vec<&str> = Vec::new();
    for t in tables {
        for n in &t.names {
            if !header.contains(&n.as_str()) {
                header.push(n);
            }
        }
    }
    let mut w = csv::Writer::from_path(path).map_err(|e| werr(&e))?;
    let mut record = vec!["phase"];
    record.extend(&header);
    w.write_record(&record).map_err(|e| werr(&e))?;
    for t in tables {
        let map: Vec<Option<usize>> = header.iter().map(|h| t.index(h)).collect();
        for row in &t.rows {
            let mut r = Vec::with_capacity(header.len() + 1);
            r.push(t.phase.clone());
            r.extend(map.iter().map(|k| match k {
                Some(k) => format!("{}", row[*k]),
                None => String::new(),
            }));
            w.write_record(&r).map_err(|e| werr(&e))?;
        }
    }
    w.flush().map_err(|e| werr(&e))
}

/// Writes `iterations.csv`.
fn write_iterations(path: &Path, its: &[(usize, IterationInfo)]) -> Result<(), OptimizeCmdError> {
    let werr = |e: &dyn std::fmt::Display| OptimizeCmdError::Write {
        path: path.display().to_string(),
        reason: e.to_string(),
    };
    let mut w = csv::Writer::from_path(path).map_err(|e| werr(&e))?;
    w.write_record([
        "pass",
        "iteration",
        "objective",
        "inf_pr",
        "inf_du",
        "mu",
        "alpha_pr",
        "alpha_du",
        "ls_trials",
    ])
    .map_err(|e| werr(&e))?;
    for (pass, i) in its {
        w.write_record([
            pass.to_string(),
            i.iteration.to_string(),
            i.objective.to_string(),
            i.inf_pr.to_string(),
            i.inf_du.to_string(),
            i.mu.to_string(),
            i.alpha_pr.to_string(),
            i.alpha_du.to_string(),
            i.ls_trials.to_string(),
        ])
        .map_err(|e| werr(&e))?;
    }
    w.flush().map_err(|e| werr(&e))
}

/// Runs the optimizer with a progress line on stderr (pass, iteration, objective in the NLP's
/// scaling as in `iterations.csv`, inf_pr, inf_du); like `lvsim run`'s spinner it appears after a delay, only on a terminal, and is
/// cleared at the end. Returns the result and every iteration seen.
fn optimize_with_progress(
    case: &OcpCase,
    options: &lvsim_trajopt::solve::OptimizeOptions,
) -> (
    Result<OptimizationResult, lvsim_trajopt::solve::OptimizeError>,
    Vec<(usize, IterationInfo)>,
) {
    let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::hidden());
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    let start = Instant::now();
    let mut last = start;
    let mut shown = false;
    let mut its = Vec::new();
    let mut cb = |pass: usize, info: &IterationInfo| {
        its.push((pass, *info));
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
        bar.set_message(format!(
            "pass {pass} iteration {} objective (scaled) {:.6e} inf_pr {:.2e} inf_du {:.2e}",
            info.iteration, info.objective, info.inf_pr, info.inf_du
        ));
        bar.tick();
    };
    let result = optimize(&case.problem, options, Some(&mut cb));
    bar.finish_and_clear();
    (result, its)
}

fn finite(v: f64) -> serde_json::Value {
    // serde_json writes non-finite numbers as null.
    json!(v)
}

/// `summary.json`.
fn summary(
    case: &OcpCase,
    r: &OptimizationResult,
    resim: Option<&[PhaseDeviation]>,
    wall_s: f64,
) -> serde_json::Value {
    let passes: Vec<_> = r
        .passes
        .iter()
        .map(|p| {
            json!({
                "intervals": p.intervals,
                "nlp_variables": p.nlp_size.0,
                "nlp_constraints": p.nlp_size.1,
                "jacobian_nonzeros": p.nlp_size.2,
                "hessian_nonzeros": p.nlp_size.3,
                "status": format!("{:?}", p.status),
                "iterations": p.iterations,
                "objective": finite(p.objective),
                "max_collocation_error": p.max_error.iter().map(|e| finite(*e)).collect::<Vec<_>>(),
                "setup_s": p.setup_s,
                "solve_s": p.solve_s,
                "derivative_structure": format!("{:?}", p.structure),
                "structure_fallback": p.structure_fallback,
            })
        })
        .collect();
    let phases: Vec<_> = r
        .phases
        .iter()
        .map(|p| json!({"name": p.name, "t0_s": finite(p.t0), "tf_s": finite(p.tf)}))
        .collect();
    let parameters: Vec<_> = r
        .parameters
        .iter()
        .zip(&case.parameter_deg)
        .map(|(p, &deg)| {
            // File units: degrees for a parameter driving `_deg` controls.
            let (f, unit) = if deg {
                (180.0 / std::f64::consts::PI, "deg")
            } else {
                (1.0, "SI")
            };
            json!({
                "name": p.name,
                "value": finite(p.value * f),
                "unit": unit,
                "multiplier_lower": finite(p.multiplier_lower / f),
                "multiplier_upper": finite(p.multiplier_upper / f),
            })
        })
        .collect();
    let violations: Vec<_> = r
        .violations
        .iter()
        .map(|v| {
            json!({
                "what": v.what,
                "value": finite(v.value),
                "bounds": [finite(v.bounds.0), finite(v.bounds.1)],
            })
        })
        .collect();
    let resim = resim.map(|d| {
        d.iter()
            .map(|d| {
                json!({
                    "phase": d.phase,
                    "position_m": finite(d.position_m),
                    "velocity_m_s": finite(d.velocity_m_s),
                    "propellant_kg": finite(d.propellant_kg),
                    "error": d.error,
                })
            })
            .collect::<Vec<_>>()
    });
    json!({
        "problem": case.problem.name,
        "status": format!("{:?}", r.status),
        "converged": r.status.is_success(),
        "objective": finite(r.objective),
        "iterations": r.iterations(),
        "parameters": parameters,
        "passes": passes,
        "optimize_s": r.total_s,
        "wall_time_s": wall_s,
        "phases": phases,
        "violations": violations,
        "resimulation": resim,
        "eval_error": r.eval_error,
    })
}

/// Splits a column name into quantity and unit (`alpha_deg` → `alpha`, `deg`); `-` when the
/// name carries no unit.
fn split_unit(name: &str) -> (&str, &'static str) {
    const UNITS: [(&str, &str); 12] = [
        ("_m2_s", "m²/s"),
        ("_W_m2", "W/m²"),
        ("_J_kg", "J/kg"),
        ("_m_s", "m/s"),
        ("_deg", "deg"),
        ("_rad", "rad"),
        ("_kPa", "kPa"),
        ("_Pa", "Pa"),
        ("_kg", "kg"),
        ("_km", "km"),
        ("_m", "m"),
        ("_g", "g"),
    ];
    for (suffix, unit) in UNITS {
        if let Some(q) = name.strip_suffix(suffix) {
            return (q, unit);
        }
    }
    (name, "-")
}

/// Writes the plots; returns the files written.
fn write_plots(dir: &Path, tables: &[Table]) -> Result<Vec<PathBuf>, plots::PlotError> {
    let mut dynamic: Vec<(String, bool)> = Vec::new(); // (column, is a control)
    for t in tables {
        for n in &t.names {
            let is_control = n.starts_with("control_");
            if (is_control || n.starts_with("path_")) && !dynamic.iter().any(|(c, _)| c == n) {
                dynamic.push((n.clone(), is_control));
            }
        }
    }
    let labelled: Vec<(&str, &str, &str, bool)> = dynamic
        .iter()
        .map(|(c, is_control)| {
            let bare = c
                .strip_prefix("control_")
                .or_else(|| c.strip_prefix("path_"))
                .unwrap_or(c);
            let (q, unit) = split_unit(bare);
            (c.as_str(), q, unit, *is_control)
        })
        .collect();
    let controls: Vec<Signal<'_>> = labelled
        .iter()
        .filter(|l| l.3)
        .map(|&(c, q, u, _)| sig(c, q, u))
        .collect();
    let path: Vec<Signal<'_>> = labelled
        .iter()
        .filter(|l| !l.3)
        .map(|&(c, q, u, _)| sig(c, q, u))
        .collect();
    let altitude = [sig("altitude_m", "altitude", "m")];
    let speed = [sig("speed_m_s", "speed", "m/s")];
    let flight_path = [
        sig("flight_path_deg", "γ", "deg"),
        wrapped("heading_deg", "χ"),
    ];
    let track = [sig("latitude_deg", "latitude", "deg")];
    let mass = [sig("mass_kg", "mass", "kg")];
    let groups = [
        Group {
            file: "altitude.svg",
            title: "Altitude",
            x: TIME,
            panels: &altitude,
        },
        Group {
            file: "speed.svg",
            title: "Earth-relative speed",
            x: TIME,
            panels: &speed,
        },
        Group {
            file: "flight_path.svg",
            title: "Earth-relative flight-path angle and heading",
            x: TIME,
            panels: &flight_path,
        },
        Group {
            file: "ground_track.svg",
            title: "Ground track",
            x: XAxis {
                column: "longitude_deg",
                label: "longitude (deg)",
                is_time: false,
            },
            panels: &track,
        },
        Group {
            file: "controls.svg",
            title: "Optimized controls",
            x: TIME,
            panels: &controls,
        },
        Group {
            file: "mass.svg",
            title: "Mass",
            x: TIME,
            panels: &mass,
        },
        Group {
            file: "path_constraints.svg",
            title: "Path constraints",
            x: TIME,
            panels: &path,
        },
    ];
    let bodies: Vec<Body<'_>> = tables
        .iter()
        .map(|t| Body {
            name: &t.phase,
            result: t,
        })
        .collect();
    plots::write_groups(dir, &groups, &bodies)
}

/// Runs `lvsim optimize`.
pub fn run(a: &OptimizeArgs) -> Result<(), OptimizeCmdError> {
    if !(a.reference_step_s.is_finite() && a.reference_step_s > 0.0) {
        return Err(OptimizeCmdError::Argument {
            option: "--reference-step-s",
            reason: format!("must be a positive number, got {}", a.reference_step_s),
        });
    }
    let case = load_problem(&a.problem)?;
    let mut options = case.options.clone();
    if let Some(n) = a.intervals {
        options.intervals = vec![n as usize];
    }
    // The CLI shows its own progress line: keep IPOPT's console output off.
    options.ipopt.print_level = 0;
    let t0 = Instant::now();
    let (result, its) = optimize_with_progress(&case, &options);
    let r = result.map_err(|source| OptimizeCmdError::Setup {
        path: a.problem.display().to_string(),
        source,
    })?;
    let resim = if a.no_resim {
        None
    } else {
        let pts: Vec<&dyn PointFunctions> = case.problem.phases.iter().map(|p| &*p.model).collect();
        Some(resimulate(&case.models, &pts, &r.phases))
    };
    let wall = t0.elapsed().as_secs_f64();

    let dir = a.output.display().to_string();
    let werr = |path: &Path| {
        let path = path.display().to_string();
        move |e: std::io::Error| OptimizeCmdError::Write {
            path,
            reason: e.to_string(),
        }
    };
    std::fs::create_dir_all(&a.output).map_err(werr(&a.output))?;
    let tables = trajectory_tables(&case, &r.phases);
    write_tables(&a.output.join("trajectory.csv"), &tables)?;
    let reference = reference_tables(&case, &r.phases, a.reference_step_s).map_err(|reason| {
        OptimizeCmdError::Write {
            path: a.output.join("reference.csv").display().to_string(),
            reason,
        }
    })?;
    write_tables(&a.output.join("reference.csv"), &reference)?;
    write_iterations(&a.output.join("iterations.csv"), &its)?;
    let sp = a.output.join("summary.json");
    let text = serde_json::to_string_pretty(&summary(&case, &r, resim.as_deref(), wall))
        .unwrap_or_default();
    std::fs::write(&sp, text + "\n").map_err(werr(&sp))?;

    let finals: Vec<String> = r
        .phases
        .iter()
        .map(|p| format!("{} tf = {:.3} s", p.name, p.tf))
        .collect();
    eprintln!(
        "lvsim optimize: {} — {}; objective {:.10}, {} iterations, {:.3} s; {}; wrote {dir}/trajectory.csv, reference.csv, iterations.csv, summary.json",
        case.problem.name,
        r.status,
        r.objective,
        r.iterations(),
        wall,
        finals.join(", ")
    );
    for note in r.structure_fallbacks() {
        eprintln!("lvsim optimize: derivative structure fallback: {note}");
    }
    for (p, &deg) in r.parameters.iter().zip(&case.parameter_deg) {
        let (f, unit) = if deg {
            (180.0 / std::f64::consts::PI, " deg")
        } else {
            (1.0, "")
        };
        eprintln!(
            "lvsim optimize: parameter {} = {:.10}{unit} (bound multipliers: lower {:.3e}, upper {:.3e})",
            p.name,
            p.value * f,
            p.multiplier_lower / f,
            p.multiplier_upper / f
        );
    }
    for d in resim.iter().flatten() {
        match &d.error {
            None => eprintln!(
                "lvsim optimize: re-simulation of {}: |Δr| = {:.3e} m, |Δv| = {:.3e} m/s, Δpropellant = {:.3e} kg",
                d.phase, d.position_m, d.velocity_m_s, d.propellant_kg
            ),
            Some(e) => eprintln!("lvsim optimize: re-simulation of {} failed: {e}", d.phase),
        }
    }
    if let Some(e) = &r.eval_error {
        eprintln!("lvsim optimize: model evaluation failed inside the solver: {e}");
    }
    if !a.no_plots {
        let files = write_plots(&a.output, &tables)?;
        let names: Vec<String> = files
            .iter()
            .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
            .collect();
        eprintln!("lvsim optimize: plots: {}", names.join(", "));
    }
    if !r.status.is_success() {
        for v in r.violations.iter().take(PRINTED_VIOLATIONS) {
            eprintln!(
                "lvsim optimize: violated: {}: {} not in [{}, {}]",
                v.what, v.value, v.bounds.0, v.bounds.1
            );
        }
        return Err(OptimizeCmdError::NotConverged {
            status: r.status.to_string(),
            dir,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_split_from_names() {
        assert_eq!(split_unit("alpha_deg"), ("alpha", "deg"));
        assert_eq!(split_unit("speed_m_s"), ("speed", "m/s"));
        assert_eq!(split_unit("altitude_m"), ("altitude", "m"));
        assert_eq!(split_unit("heat_flux_W_m2"), ("heat_flux", "W/m²"));
        assert_eq!(split_unit("load_factor_g"), ("load_factor", "g"));
        assert_eq!(split_unit("throttle"), ("throttle", "-"));
        assert_eq!(split_unit("mach"), ("mach", "-"));
    }

    /// The bank angle recovered from an Euler-angle attitude (eq. 8a via `bank_angle`) is the
    /// μ that produced that attitude: the shuttle flown with α, μ controls gives T_BN, whose
    /// 3-2-1 angles flown as pitch/yaw/roll controls must give back α and μ.
    #[test]
    fn bank_from_euler_attitude_round_trips() {
        /// Rotations composed and decomposed in f64: agreement to rounding.
        const ROUND_TRIP_TOL_DEG: f64 = 1e-9;
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let file = root.join("examples/trajopt/betts-shuttle-crossrange.toml");
        let aero = load_problem(&file).unwrap();
        let text = std::fs::read_to_string(&file).unwrap();
        let from = r#"  { name = "alpha_deg", bounds = [-90.0, 90.0], guess = 17.0 },
  { name = "bank_deg", bounds = [-89.0, 1.0], guess = -75.0 },"#;
        let to = r#"  { name = "pitch_deg", bounds = [-90.0, 90.0], guess = 10.0 },
  { name = "yaw_deg", bounds = [-180.0, 180.0], guess = 90.0 },
  { name = "roll_deg", bounds = [-180.0, 180.0], guess = -60.0 },"#;
        assert!(text.contains(from));
        let vehicle = root.join("examples/vehicles/betts-shuttle.toml");
        let text = text.replace(from, to).replace(
            "\"../vehicles/betts-shuttle.toml\"",
            &format!("{:?}", vehicle.display().to_string()),
        );
        let dir = tempfile::tempdir().unwrap();
        let euler_file = dir.path().join("euler.toml");
        std::fs::write(&euler_file, text).unwrap();
        let euler = load_problem(&euler_file).unwrap();
        let (ma, me) = (&aero.models[0], &euler.models[0]);
        assert_eq!(
            me.controls,
            [ControlVar::Pitch, ControlVar::Yaw, ControlVar::Roll]
        );
        // A descending, north-east flight-path state (flight-path form).
        let d = std::f64::consts::PI / 180.0;
        let x = [0.1, 0.2, 70e3, 7000.0, -2.0 * d, 60.0 * d, 0.0];
        for (alpha_deg, mu_deg) in [(17.0, -40.0), (30.0, 0.0), (5.0, 75.0)] {
            let u = [alpha_deg * d, mu_deg * d];
            let (va, _) = point_values(ma, 0.0, &x, &u);
            assert_eq!(va[12], mu_deg, "μ control reported as is");
            let (_, ev) = ma.evaluate(0.0, &x, &u).unwrap();
            let e = lvsim::kinematics::attitude::EulerAngles::from_rotation(&ev.t_bn);
            let (ve, _) = point_values(me, 0.0, &x, &[e.pitch, e.yaw, e.roll]);
            assert!(
                (ve[10] - alpha_deg).abs() < ROUND_TRIP_TOL_DEG,
                "α {}",
                ve[10]
            );
            assert!(ve[11].abs() < ROUND_TRIP_TOL_DEG, "β {}", ve[11]);
            assert!((ve[12] - mu_deg).abs() < ROUND_TRIP_TOL_DEG, "μ {}", ve[12]);
        }
    }

    /// Two phases with different path constraints: one curve per phase, the ground track
    /// against longitude, path constraints and controls from the columns present.
    #[test]
    fn plots_from_phase_tables() {
        let table = |phase: &str, t0: f64, extra: &[&str]| {
            let mut names: Vec<String> = BASE_COLUMNS.iter().map(|s| s.to_string()).collect();
            names.extend(extra.iter().map(|s| s.to_string()));
            let rows = (0..10)
                .map(|k| {
                    let t = t0 + f64::from(k);
                    (0..names.len()).map(|c| t + c as f64).collect()
                })
                .collect();
            Table {
                phase: phase.into(),
                names,
                rows,
                events: vec![(t0, phase.into())],
            }
        };
        let tables = [
            table("ascent", 0.0, &["control_pitch_deg", "path_qbar_Pa"]),
            table("coast", 9.0, &["control_pitch_deg", "path_load_factor_g"]),
        ];
        let dir = tempfile::tempdir().unwrap();
        let files = write_plots(dir.path(), &tables).unwrap();
        let names: Vec<_> = files
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(
            names,
            [
                "altitude.svg",
                "speed.svg",
                "flight_path.svg",
                "ground_track.svg",
                "controls.svg",
                "mass.svg",
                "path_constraints.svg"
            ]
        );
        let track = std::fs::read_to_string(dir.path().join("ground_track.svg")).unwrap();
        assert!(track.contains("longitude (deg)") && track.contains("latitude (deg)"));
        // "coast" is in the legend of both; only the time plot also names the phase start.
        assert_eq!(track.matches("coast").count(), 1);
        let path = std::fs::read_to_string(dir.path().join("path_constraints.svg")).unwrap();
        assert!(path.contains("qbar (Pa)") && path.contains("load_factor (g)"));
        let controls = std::fs::read_to_string(dir.path().join("controls.svg")).unwrap();
        assert!(controls.contains("pitch (deg)"));
        assert_eq!(controls.matches("coast").count(), 2);
    }
}
