//! Optimal control problems in TOML on the library's vehicles and environments.
//!
//! ```toml
//! [problem]
//! name = "Space Shuttle reentry, maximum crossrange (Betts ex. 6.1)"
//! vehicle = "vehicles/betts-shuttle.toml"   # relative to this file
//! method = "hermite-simpson"                 # hermite-simpson | radau
//! # radau_degree = 4                         # radau: collocation points per interval
//! intervals = 50                             # initial mesh intervals per phase
//! # refine_tolerance = 1e-7                  # mesh refinement on the relative collocation error
//! # max_refinements = 6, max_intervals = 2000
//! # tol = 1e-8, max_iter = 3000              # IPOPT
//! # sparsity = "dense"                       # per-point derivative blocks: dense | tape
//! # linear_solver = "lvsim"                  # IPOPT's KKT solver: lvsim | mumps
//! # parallel = true                          # evaluate the points on 2+ threads
//! # objective_scale = 1.0                    # default: |objective at the guess|
//! # max_radius_m = 1.3e7, max_speed_m_s = 2e4  # box on the ECEF position / NED velocity states
//!
//! [environment]                              # as in case files (lvsim::env::config)
//! planet = "custom" …
//!
//! [[phase]]
//! name = "entry"
//! stages = ["orbiter"]                       # attached stages, bottom first
//! aero_stage = "orbiter"                     # or "none"
//! # burning_tank = "first.propellant"        # the tank whose propellant is the mass state
//! # ignition_time_s = 0.0                    # burn time = t − this (default: t0 of the phase guess)
//! t0_s = 0.0                                 # a number (fixed) or [lo, hi]
//! tf_s = [100.0, 4000.0]
//! # duration_s = [lo, hi]
//! tf_guess_s = 2000.0                        # default: t0 + midpoint of the duration range
//! controls = [
//!   { name = "alpha_deg", bounds = [-90.0, 90.0], guess = 17.0 },   # optional rate_per_s
//!   { name = "bank_deg", bounds = [-89.0, 1.0], guess = -75.0 },
//! ]
//! # fixed_controls = { throttle = 1.0, beta_deg = 0.0 }   # the rest (default 0, throttle 1 with a tank)
//! # fixed_controls = { throttle = "throttle_level" }     # a string: the [[parameter]] of that name
//! initial = { altitude_m = 79248.0, latitude_deg = 0.0, longitude_deg = 0.0,
//!             speed_m_s = 7802.88, flight_path_deg = -1.0, heading_deg = 90.0 }
//! final = { altitude_m = 24384.0, speed_m_s = 762.0, flight_path_deg = -5.0 }
//! # path = { qbar_Pa = [0.0, 5e4] }          # path constraints on quantities
//! # integrand = "heat_flux_W_m2", lagrange_weight = 1.0
//! # states = "ecef"                          # ecef | flight_path | eci (see below)
//! # state_bounds = { altitude_m = [0.0, 1e5] }  # flight_path: bounds on its states (deg, m, m/s)
//! # guess = { simulate = true }              # or tables: { time_s = [...], latitude_deg = [...], ... }
//! # link_previous = true                     # phases after the first: continuity with the previous
//! # link_from = "ascent"                     # or with the end of any earlier phase: a second body
//! #                                          # separating there (e.g. a returning booster), see below
//!
//! [[objective]]
//! phase = "entry"
//! end = "final"                              # initial | final
//! quantity = "latitude_deg"
//! weight = -1.0                              # negative: maximize
//!
//! # [[parameter]]                            # a static parameter (see below)
//! # name = "throttle_level"
//! # bounds = [0.5, 1.0]
//! # guess = 0.8
//! # scale = 1.0                              # optional: NLP scale (default: from the bounds)
//!
//! # initial = { propellant_kg = "load" }     # a tank's initial load as a parameter (kg)
//!
//! # [[objective]]                            # a linear objective term on a parameter
//! # parameter = "throttle_level"
//! # weight = 1.0
//! ```
//!
//! **Phases and bodies.** A phase after the first starts, by default, where the previous phase
//! ends (position, velocity and time continuous; the propellant too if it burns the same tank,
//! otherwise the new tank starts at its load or `initial.propellant_kg`: a staging mass jump).
//! `link_previous = false` leaves it unlinked. `link_from = "<earlier phase>"` starts it at
//! the end of that phase instead: a **second body** separating there, flying its own stages
//! (e.g. the spent booster returning while the upper stage flies on to orbit, both in one
//! problem); the phases after it continue that body ([`OcpCase::body`]). Phase names must be
//! unique.
//!
//! **Static parameters.** A `[[parameter]]` is one decision variable, constant over the whole
//! problem, with `bounds = [lo, hi]` (lo ≤ hi; equal bounds fix it), a `guess` inside them and
//! an optional positive `scale`. A phase uses it as a constant control by naming it in
//! `fixed_controls` (`{ alpha_deg = "alpha_trim" }`; a number there stays a fixed value); any
//! number of phases may name the same parameter, each control at most once per phase. The
//! control is then an input of the phase's model like an optimized one, and its slot maps to
//! the parameter's single NLP column at every point: the model's exact derivatives carry over
//! unchanged. Units: the parameter takes the unit of the controls it drives — degrees when
//! they are written `_deg` (its bounds, guess and scale are then in degrees), else SI; all its
//! uses must agree. An `[[objective]]` with `parameter` and `weight` (nothing else) adds
//! `weight · value` in that unit. `initial.propellant_kg = "name"` makes the burning tank's
//! load at the phase start equal to the parameter (kg; a linear row x₆(t₀) = p; not for a
//! tank that burns on from the previous phase). The optimal values (with their bound
//! multipliers) are in `OptimizationResult::parameters`; the trajectory carries the value as
//! the control. A parameter nothing uses (no `fixed_controls`, `initial` or objective entry),
//! an unknown parameter name, lower above upper bound, NaN and a guess outside the bounds are
//! errors naming the key.
//!
//! **State coordinates** (`states`, [`StateForm`]): `"ecef"` (default) the simulator's
//! `[r_E, v_N, m_prop]`; `"flight_path"` geodetic latitude, longitude, altitude, speed,
//! flight-path angle and heading (then `state_bounds` takes latitude_deg, longitude_deg,
//! altitude_m, speed_m_s, flight_path_deg, heading_deg, propellant_kg); `"eci"` position and
//! inertial velocity in the environment's ECI frame (the frame of the thrust-axis controls and
//! of the orbital quantities; Earth rotation angle from `earth_rotation`), the formulation of
//! launch benchmarks. With `"ecef"` and `"eci"` only `propellant_kg` has state bounds (the
//! position and velocity boxes are `max_radius_m`/`max_speed_m_s`; limit altitude, speed … by
//! `path`). The model and every key are the same in all three: `initial`, `final`, `path`,
//! objectives and guess tables are written in the quantities below and converted; with `"eci"`
//! a full initial state needs a fixed `t0_s` (a launch site's inertial state depends on the
//! time). Linked phases must use the same coordinates. Any other value is an error naming the
//! key.
//!
//! Quantities (`initial`, `final`, `path`, `objective`): altitude_m, latitude_deg,
//! longitude_deg, speed_m_s, flight_path_deg, heading_deg, mass_kg, propellant_kg, radius_m,
//! inertial_speed_m_s, semi_major_axis_m, eccentricity, inclination_deg, raan_deg,
//! arg_periapsis_deg, specific_energy_J_kg, angular_momentum_m2_s; path only: mach, qbar_Pa,
//! aero_load_factor_g, load_factor_g, heat_flux_W_m2 (Sutton–Graves, needs
//! `nose_radius_m` in `[phase]`), thrust_axis_norm (the length of the thrust-axis controls).
//!
//! Controls: alpha_deg, beta_deg, bank_deg (aerodynamic angles), pitch_deg, yaw_deg, roll_deg
//! (3-2-1 attitude relative to NED), or thrust_axis_x_eci, thrust_axis_y_eci,
//! thrust_axis_z_eci (the body x axis in ECI, normalized by the model: singularity-free at a
//! vertical lift-off, Benson's formulation; give all three and the path constraint
//! `thrust_axis_norm = [1.0, 1.0]`), and throttle, gimbal_pitch_deg, gimbal_yaw_deg. `initial` fixes the whole state when it gives
//! latitude, longitude, altitude and a velocity (`velocity_ned_m_s = [n, e, d]`, or speed,
//! flight-path angle and heading) as numbers; other entries become boundary conditions.
//! Phases after the first continue from the previous one (position, velocity, time; the
//! propellant too when the same tank burns, else the new tank starts at its load): staging
//! is a change of stages, and the dropped stages' mass is the jump. Unknown keys, unknown
//! quantities and inconsistent bounds are errors naming file and key, all reported at once.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

use lvsim::config::{Collector, Issues, parse_toml};
use lvsim::env::config::EnvironmentSpec;
use lvsim::sim::case::body_config;
use lvsim::sim::dynamics::{Controls, ThreeDof};
use lvsim::sim::integrate::{FnSystem, Rk4, integrate};
use lvsim::vehicle::file::load_vehicle;
use nalgebra::SVector;
use serde::Deserialize;

use crate::collocation::Method;
use crate::endpoint::EndpointDerivatives;
use crate::ipopt::IpoptOptions;
use crate::problem::{
    Bound, BoundaryConstraint, End, Guess, Linkage, MayerTerm, Parameter, ParameterTerm, Phase,
    Problem, StateParameter,
};
use crate::solve::OptimizeOptions;
use crate::three_dof::{
    ControlVar, EndQuantity, Quantity, StateForm, ThreeDofPhase, form_state, state_from,
};

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    problem: ProblemSpec,
    environment: EnvironmentSpec,
    phase: Vec<PhaseSpec>,
    #[serde(default)]
    objective: Vec<ObjectiveSpec>,
    #[serde(default)]
    parameter: Vec<ParameterSpec>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ParameterSpec {
    name: String,
    bounds: [f64; 2],
    guess: f64,
    scale: Option<f64>,
}

/// A `fixed_controls` entry: a value, or the name of a `[[parameter]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum FixedValue {
    Value(f64),
    Parameter(String),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProblemSpec {
    name: String,
    vehicle: String,
    method: String,
    radau_degree: Option<usize>,
    intervals: usize,
    refine_tolerance: Option<f64>,
    max_refinements: Option<usize>,
    max_intervals: Option<usize>,
    tol: Option<f64>,
    max_iter: Option<usize>,
    sparsity: Option<String>,
    linear_solver: Option<String>,
    parallel: Option<bool>,
    objective_scale: Option<f64>,
    max_radius_m: Option<f64>,
    max_speed_m_s: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum BoundSpec {
    Value(f64),
    Range([f64; 2]),
}

impl BoundSpec {
    fn bound(&self, scale: f64) -> Bound {
        match self {
            Self::Value(v) => Bound::fixed(v * scale),
            Self::Range([a, b]) => Bound::new(a * scale, b * scale),
        }
    }
    fn guess_value(&self) -> Option<f64> {
        match self {
            Self::Value(v) => Some(*v),
            Self::Range([a, b]) if a.is_finite() && b.is_finite() => Some(0.5 * (a + b)),
            Self::Range(_) => None,
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum InitialValue {
    Vector([f64; 3]),
    Bound(BoundSpec),
    Parameter(String),
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControlSpec {
    name: String,
    bounds: [f64; 2],
    guess: Option<GuessValue>,
    rate_per_s: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum GuessValue {
    Number(f64),
    Table { time_s: Vec<f64>, value: Vec<f64> },
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PhaseSpec {
    name: String,
    stages: Vec<String>,
    aero_stage: Option<String>,
    burning_tank: Option<String>,
    ignition_time_s: Option<f64>,
    t0_s: BoundSpec,
    tf_s: BoundSpec,
    duration_s: Option<[f64; 2]>,
    tf_guess_s: Option<f64>,
    controls: Vec<ControlSpec>,
    #[serde(default)]
    fixed_controls: BTreeMap<String, FixedValue>,
    #[serde(default)]
    initial: BTreeMap<String, InitialValue>,
    #[serde(default, rename = "final")]
    final_: BTreeMap<String, BoundSpec>,
    #[serde(default)]
    path: BTreeMap<String, [f64; 2]>,
    integrand: Option<String>,
    lagrange_weight: Option<f64>,
    nose_radius_m: Option<f64>,
    states: Option<String>,
    #[serde(default)]
    state_bounds: BTreeMap<String, [f64; 2]>,
    guess: Option<GuessSpec>,
    link_previous: Option<bool>,
    link_from: Option<String>,
}

/// Guess tables are flattened (names checked by the loader, so no `deny_unknown_fields`).
#[derive(Debug, Deserialize)]
struct GuessSpec {
    simulate: Option<bool>,
    time_s: Option<Vec<f64>>,
    #[serde(flatten)]
    quantities: BTreeMap<String, Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectiveSpec {
    phase: Option<String>,
    end: Option<String>,
    quantity: Option<String>,
    parameter: Option<String>,
    weight: f64,
}

/// A loaded problem file: the problem, the solver options it asks for, and what the outputs
/// need (the phases' models and their control units).
pub struct OcpCase {
    /// The problem.
    pub problem: Problem,
    /// Options from `[problem]`.
    pub options: OptimizeOptions,
    /// The phases' 3-DOF models (for outputs and re-simulation).
    pub models: Vec<ThreeDofPhase>,
    /// Per phase, per control: true if written in degrees.
    pub control_deg: Vec<Vec<bool>>,
    /// Per phase, the flying body it belongs to: 0 for the first phase and the phases that
    /// follow it in sequence; each phase with `link_from` starts a new body (1, 2, …), which
    /// the phases after it continue until the next `link_from`.
    pub body: Vec<usize>,
    /// Per parameter: true if in degrees (it drives `_deg` controls).
    pub parameter_deg: Vec<bool>,
}

/// The end of a loaded phase, where a later phase can start (its linkage and guess).
#[derive(Clone)]
struct PhaseEnd {
    /// Phase name.
    name: String,
    /// Its burning tank (empty: none).
    tank: String,
    /// Guess end state in the model's coordinates.
    state: Vec<f64>,
    /// Guess end time (s).
    tf_guess: f64,
    /// Its state coordinates.
    form: StateForm,
}

const GEO_KEYS: [&str; 6] = [
    "latitude_deg",
    "longitude_deg",
    "altitude_m",
    "speed_m_s",
    "flight_path_deg",
    "heading_deg",
];

/// Loads a problem file, reporting every problem with file and key.
pub fn load_problem(path: &Path) -> Result<OcpCase, Issues> {
    let mut c = Collector::new(path);
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            c.push("", format!("cannot read: {e}"));
            return Err(c.finish(()).err().unwrap_or(Issues(vec![])));
        }
    };
    let spec: FileSpec = parse_toml(path, &text)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let vehicle = match load_vehicle(&base.join(&spec.problem.vehicle)) {
        Ok(v) => Some(v),
        Err(e) => {
            c.push(
                "problem.vehicle",
                format!("{}: see below", spec.problem.vehicle),
            );
            c.extend(e);
            None
        }
    };
    let env = spec.environment.build(base, "environment", &mut c);
    let method = match (spec.problem.method.as_str(), spec.problem.radau_degree) {
        ("hermite-simpson", None) => Some(Method::HermiteSimpson),
        ("radau", Some(k)) if (1..=12).contains(&k) => Some(Method::Radau { degree: k }),
        ("radau", _) => {
            c.push("problem.radau_degree", "radau needs radau_degree in 1..=12");
            None
        }
        ("hermite-simpson", Some(_)) => {
            c.push("problem.radau_degree", "only with method = \"radau\"");
            None
        }
        (m, _) => {
            c.push(
                "problem.method",
                format!("{m:?}: expected hermite-simpson or radau"),
            );
            None
        }
    };
    // Keep checking the rest of the file with a stand-in method (the error is recorded).
    let method = method.or(Some(Method::HermiteSimpson));
    if spec.problem.intervals == 0 {
        c.push("problem.intervals", "must be at least 1");
    }
    if let Some(t) = spec.problem.refine_tolerance {
        c.positive("problem.refine_tolerance", t);
    }
    if let Some(t) = spec.problem.tol {
        c.positive("problem.tol", t);
    }
    let structure = match spec.problem.sparsity.as_deref() {
        None | Some("dense") => crate::transcription::Sparsity::Dense,
        Some("tape") => crate::transcription::Sparsity::Tape,
        Some(other) => {
            c.push(
                "problem.sparsity",
                format!("unknown \"{other}\" (dense | tape)"),
            );
            crate::transcription::Sparsity::Dense
        }
    };
    let linear_solver = match spec.problem.linear_solver.as_deref() {
        None => IpoptOptions::default().linear_solver,
        Some(s @ ("lvsim" | "mumps")) => s.to_owned(),
        Some(other) => {
            c.push(
                "problem.linear_solver",
                format!("unknown \"{other}\" (lvsim | mumps)"),
            );
            IpoptOptions::default().linear_solver
        }
    };
    if spec.phase.is_empty() {
        c.push("phase", "at least one phase");
    }
    let (Some(vehicle), Some(env), Some(method)) = (vehicle, env, method) else {
        return Err(c.finish(()).err().unwrap_or(Issues(vec![])));
    };
    let r_max = spec
        .problem
        .max_radius_m
        .unwrap_or(2.0 * env.planet.equatorial_radius_m);
    let v_max = spec.problem.max_speed_m_s.unwrap_or(2.0e4);
    // Static parameters (values in the unit of the controls they drive; see below).
    for (k, ps) in spec.parameter.iter().enumerate() {
        let pk = format!("parameter[{k}]");
        if ps.name.is_empty() {
            c.push(format!("{pk}.name"), "must not be empty");
        }
        if spec.parameter[..k].iter().any(|q| q.name == ps.name) {
            c.push(format!("{pk}.name"), format!("{:?} defined twice", ps.name));
        }
        let [lo, hi] = ps.bounds;
        let ordered = lo <= hi;
        if !ordered {
            c.push(format!("{pk}.bounds"), "need lower ≤ upper (and no NaN)");
        }
        let inside = ps.guess >= lo && ps.guess <= hi;
        if !ps.guess.is_finite() {
            c.push(format!("{pk}.guess"), format!("{} is not finite", ps.guess));
        } else if ordered && !inside {
            c.push(
                format!("{pk}.guess"),
                format!("{} is outside the bounds [{lo}, {hi}]", ps.guess),
            );
        }
        if let Some(sc) = ps.scale {
            c.positive(&format!("{pk}.scale"), sc);
        }
    }
    let parameter_index = |name: &str| spec.parameter.iter().position(|q| q.name == name);
    // Per parameter: the (key, in degrees) of each use.
    let mut parameter_uses: Vec<Vec<(String, bool)>> = vec![Vec::new(); spec.parameter.len()];
    let mut state_parameters = Vec::new();
    let mut phases = Vec::new();
    let mut models = Vec::new();
    let mut control_deg = Vec::new();
    let mut linkages = Vec::new();
    // Per phase loaded so far, by index: the end a later phase links to.
    let mut ends: Vec<Option<PhaseEnd>> = Vec::new();
    let mut body_of: Vec<usize> = Vec::new();
    let d2r = std::f64::consts::PI / 180.0;
    for (pi, p) in spec.phase.iter().enumerate() {
        let key = format!("phase[{pi}]");
        // Which earlier phase's end this phase starts from: the previous one (default), the
        // one `link_from` names (a second body separating there), or none.
        let link_index = match (&p.link_from, p.link_previous) {
            (Some(_), Some(false)) => {
                c.push(
                    format!("{key}.link_from"),
                    "link_from with link_previous = false: give one of them",
                );
                None
            }
            (Some(name), _) => match spec.phase[..pi].iter().position(|q| q.name == *name) {
                Some(j) => Some(j),
                None => {
                    c.push(
                        format!("{key}.link_from"),
                        format!(
                            "{name:?} is not an earlier phase (earlier phases: {})",
                            if pi == 0 {
                                "none".to_string()
                            } else {
                                spec.phase[..pi]
                                    .iter()
                                    .map(|q| q.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            }
                        ),
                    );
                    None
                }
            },
            (None, l) => (pi > 0 && l.unwrap_or(true)).then(|| pi - 1),
        };
        if spec.phase[..pi].iter().any(|q| q.name == p.name) {
            c.push(
                format!("{key}.name"),
                format!("phase name {:?} given twice", p.name),
            );
        }
        ends.push(None);
        body_of.push(match (&p.link_from, body_of.last()) {
            (Some(_), _) => body_of.iter().max().map_or(0, |b| b + 1),
            (None, Some(&b)) => b,
            (None, None) => 0,
        });
        let prev = link_index.and_then(|j| ends[j].clone());
        let n0 = c.len();
        let Some(body) = body_config(
            &vehicle,
            &p.stages,
            p.aero_stage.as_deref(),
            p.burning_tank.as_deref(),
            &key,
            &mut c,
        ) else {
            continue;
        };
        let model = Arc::new(ThreeDof {
            env: env.clone(),
            body,
        });
        let form = match p.states.as_deref() {
            None | Some("ecef") => StateForm::Ecef,
            Some("flight_path") => StateForm::FlightPath,
            Some("eci") => StateForm::Eci,
            Some(o) => {
                c.push(
                    format!("{key}.states"),
                    format!("{o:?}: expected ecef, flight_path or eci"),
                );
                StateForm::Ecef
            }
        };
        let capacity = model
            .body
            .burning
            .and_then(|(s, t)| model.body.stages.get(s).and_then(|st| st.tanks.get(t)))
            .map(|t| (t.tank.capacity_kg, t.initial_kg));
        // Controls.
        let mut controls = Vec::new();
        let mut cbounds = Vec::new();
        let mut crate_ = Vec::new();
        let mut deg = Vec::new();
        let mut cguess: Vec<GuessValue> = Vec::new();
        for (k, cs) in p.controls.iter().enumerate() {
            let ck = format!("{key}.controls[{k}]");
            match ControlVar::parse(&cs.name) {
                Some((v, is_deg)) => {
                    if controls.contains(&v) {
                        c.push(format!("{ck}.name"), format!("{} given twice", cs.name));
                    }
                    let s = if is_deg { d2r } else { 1.0 };
                    let b = Bound::new(cs.bounds[0] * s, cs.bounds[1] * s);
                    if !(b.lo <= b.hi) || !b.lo.is_finite() || !b.hi.is_finite() {
                        c.push(format!("{ck}.bounds"), "need finite lower ≤ upper");
                    }
                    controls.push(v);
                    cbounds.push(b);
                    crate_.push(cs.rate_per_s.map(|r| r * s));
                    if let Some(r) = cs.rate_per_s {
                        c.positive(&format!("{ck}.rate_per_s"), r);
                    }
                    deg.push(is_deg);
                    let g = match &cs.guess {
                        Some(GuessValue::Number(v)) => GuessValue::Number(v * s),
                        Some(GuessValue::Table { time_s, value }) => {
                            if time_s.len() != value.len() || time_s.len() < 2 || time_s.windows(2).any(|w| !(w[1] > w[0])) {
                                c.push(format!("{ck}.guess"), "table needs ≥ 2 increasing time_s and as many values");
                            }
                            GuessValue::Table {
                                time_s: time_s.clone(),
                                value: value.iter().map(|v| v * s).collect(),
                            }
                        }
                        None => GuessValue::Number(0.5 * (b.lo + b.hi)),
                    };
                    cguess.push(g);
                }
                None => c.push(
                    format!("{ck}.name"),
                    format!(
                        "unknown control {:?} (alpha_deg, beta_deg, bank_deg, throttle, pitch_deg, yaw_deg, roll_deg, gimbal_pitch_deg, gimbal_yaw_deg; _rad variants; thrust_axis_x_eci, thrust_axis_y_eci, thrust_axis_z_eci)",
                        cs.name
                    ),
                ),
            }
        }
        let mut fixed = Controls::<f64>::zero();
        fixed.throttle = if model.body.burning.is_some() {
            1.0
        } else {
            0.0
        };
        let mut fixed_euler = [0.0; 3];
        // Per control: the parameter supplying it (after the optimized controls).
        let mut control_parameter: Vec<Option<usize>> = vec![None; controls.len()];
        for (name, fv) in &p.fixed_controls {
            let fk = format!("{key}.fixed_controls.{name}");
            if let FixedValue::Value(v) = fv {
                c.finite(&fk, *v);
            }
            match ControlVar::parse(name) {
                Some((var, is_deg)) => {
                    if controls.contains(&var) {
                        c.push(fk, "also an optimized control (or given twice)");
                        continue;
                    }
                    let s = if is_deg { d2r } else { 1.0 };
                    match fv {
                        FixedValue::Value(v) => var.set(&mut fixed, &mut fixed_euler, v * s),
                        FixedValue::Parameter(pn) => {
                            let Some(k) = parameter_index(pn) else {
                                c.push(
                                    fk,
                                    format!(
                                        "unknown parameter {pn:?} (defined: {:?})",
                                        spec.parameter.iter().map(|q| &q.name).collect::<Vec<_>>()
                                    ),
                                );
                                continue;
                            };
                            // A model control whose input slot the parameter fills.
                            parameter_uses[k].push((fk, is_deg));
                            controls.push(var);
                            control_parameter.push(Some(k));
                            cbounds.push(Bound::FREE);
                            crate_.push(None);
                            deg.push(is_deg);
                            cguess.push(GuessValue::Number(spec.parameter[k].guess * s));
                        }
                    }
                }
                None => c.push(fk, format!("unknown control {name:?}")),
            }
        }
        let euler = controls
            .iter()
            .any(|v| matches!(v, ControlVar::Pitch | ControlVar::Yaw | ControlVar::Roll));
        let aero = controls
            .iter()
            .any(|v| matches!(v, ControlVar::Alpha | ControlVar::Beta | ControlVar::Bank));
        if euler && aero {
            c.push(format!("{key}.controls"), "optimize either aerodynamic angles (alpha, beta, bank) or an attitude (pitch, yaw, roll), not both");
        }
        // The thrust axis: all three components (optimized or fixed), and no other attitude.
        let axis: Vec<bool> = (0..3)
            .map(|i| {
                controls.contains(&ControlVar::ThrustAxis(i))
                    || p.fixed_controls.keys().any(|n| {
                        ControlVar::parse(n).is_some_and(|(v, _)| v == ControlVar::ThrustAxis(i))
                    })
            })
            .collect();
        if axis.iter().any(|&a| a) {
            if !axis.iter().all(|&a| a) {
                c.push(format!("{key}.controls"), "the thrust axis needs all three of thrust_axis_x_eci, thrust_axis_y_eci, thrust_axis_z_eci (optimized or fixed)");
            }
            if euler || aero {
                c.push(
                    format!("{key}.controls"),
                    "optimize either the thrust axis or attitude angles, not both",
                );
            }
        }
        // Quantities.
        let quantity = |c: &mut Collector, k: &str, name: &str| -> Option<(Quantity, f64)> {
            match (name, Quantity::parse(name)) {
                ("heat_flux_W_m2", _) => match p.nose_radius_m {
                    Some(r) if r.is_finite() && r > 0.0 => {
                        Some((Quantity::HeatFluxSuttonGraves { nose_radius_m: r }, 1.0))
                    }
                    _ => {
                        c.push(
                            k,
                            "heat_flux_W_m2 needs a positive nose_radius_m in the phase",
                        );
                        None
                    }
                },
                (_, Some(q)) => Some(q),
                (_, None) => {
                    c.push(k, format!("unknown quantity {name:?}"));
                    None
                }
            }
        };
        let mut path_q = Vec::new();
        let mut path_b = Vec::new();
        for (name, b) in &p.path {
            let k = format!("{key}.path.{name}");
            if let Some((q, s)) = quantity(&mut c, &k, name) {
                if !(b[0] <= b[1]) {
                    c.push(&k, "need lower ≤ upper");
                }
                path_q.push(q);
                path_b.push(Bound::new(b[0] * s, b[1] * s));
            }
        }
        let integrand = match &p.integrand {
            Some(n) => quantity(&mut c, &format!("{key}.integrand"), n).map(|(q, _)| q),
            None => None,
        };
        let ignition = p.ignition_time_s.unwrap_or(match &p.t0_s {
            BoundSpec::Value(v) => *v,
            BoundSpec::Range([a, _]) => *a,
        });
        let tpm = ThreeDofPhase {
            model: model.clone(),
            controls: controls.clone(),
            fixed,
            fixed_euler,
            path: path_q,
            integrand,
            ignition_time_s: ignition,
            form,
        };
        // State bounds.
        let prop_bound = match capacity {
            Some((cap, _)) => Bound::new(0.0, cap),
            None => Bound::fixed(0.0),
        };
        let mut state_bounds = match form {
            StateForm::Ecef | StateForm::Eci => {
                let mut b = vec![Bound::new(-r_max, r_max); 3];
                b.extend([Bound::new(-v_max, v_max); 3]);
                b
            }
            StateForm::FlightPath => vec![
                Bound::new(-89.0 * d2r, 89.0 * d2r),
                Bound::FREE,
                Bound::new(-1.0e4, r_max - env.planet.equatorial_radius_m),
                Bound::new(1.0, v_max),
                Bound::new(-89.0 * d2r, 89.0 * d2r),
                Bound::FREE,
            ],
        };
        state_bounds.push(prop_bound);
        for (name, b) in &p.state_bounds {
            let k = format!("{key}.state_bounds.{name}");
            let idx = match (form, name.as_str()) {
                (StateForm::FlightPath, "latitude_deg") => Some((0, d2r)),
                (StateForm::FlightPath, "longitude_deg") => Some((1, d2r)),
                (StateForm::FlightPath, "altitude_m") => Some((2, 1.0)),
                (StateForm::FlightPath, "speed_m_s") => Some((3, 1.0)),
                (StateForm::FlightPath, "flight_path_deg") => Some((4, d2r)),
                (StateForm::FlightPath, "heading_deg") => Some((5, d2r)),
                (_, "propellant_kg") => Some((6, 1.0)),
                (StateForm::Ecef | StateForm::Eci, _) => {
                    c.push(&k, "with states = \"ecef\" or \"eci\" only propellant_kg has state bounds (limit other quantities by `path`)");
                    None
                }
                _ => {
                    c.push(&k, format!("unknown state {name:?}"));
                    None
                }
            };
            if let Some((i, sc)) = idx {
                if !(b[0] <= b[1]) {
                    c.push(&k, "need lower ≤ upper");
                }
                state_bounds[i] = Bound::new(b[0] * sc, b[1] * sc);
            }
        }
        let mut initial_state = vec![Bound::FREE; 7];
        let final_state = vec![Bound::FREE; 7];
        let mut boundary = Vec::new();
        // Initial conditions.
        let num = |k: &str| match p.initial.get(k) {
            Some(InitialValue::Bound(BoundSpec::Value(v))) => Some(*v),
            _ => None,
        };
        let vel_ned = match p.initial.get("velocity_ned_m_s") {
            Some(InitialValue::Vector(v)) => Some(*v),
            _ => None,
        };
        let full_pos = num("latitude_deg").is_some()
            && num("longitude_deg").is_some()
            && num("altitude_m").is_some();
        let full_vel = vel_ned.is_some()
            || (num("speed_m_s").is_some()
                && num("flight_path_deg").is_some()
                && num("heading_deg").is_some());
        // `initial.propellant_kg = "name"`: the load is a parameter (x₆(t₀) = p).
        let mut prop_param: Option<usize> = None;
        let prop0 = match p.initial.get("propellant_kg") {
            Some(InitialValue::Bound(BoundSpec::Value(v))) => Some(*v),
            Some(InitialValue::Parameter(pn)) => {
                let pk = format!("{key}.initial.propellant_kg");
                match parameter_index(pn) {
                    Some(k) => {
                        parameter_uses[k].push((pk, false));
                        prop_param = Some(k);
                        Some(spec.parameter[k].guess)
                    }
                    None => {
                        c.push(pk, format!("unknown parameter {pn:?}"));
                        None
                    }
                }
            }
            Some(_) => {
                c.push(format!("{key}.initial.propellant_kg"), "must be a number");
                None
            }
            None => None,
        }
        .or(capacity.map(|(_, load)| load))
        .unwrap_or(0.0);
        let mut x0: Option<Vec<f64>> = None;
        if full_pos && full_vel {
            let (lat, lon, alt) = (
                num("latitude_deg").unwrap_or(0.0),
                num("longitude_deg").unwrap_or(0.0),
                num("altitude_m").unwrap_or(0.0),
            );
            let mut x = state_from(&model, lat * d2r, lon * d2r, alt, 0.0, 0.0, 0.0, prop0);
            match vel_ned {
                Some(v) => x[3..6].copy_from_slice(&v),
                None => {
                    let y = state_from(
                        &model,
                        lat * d2r,
                        lon * d2r,
                        alt,
                        num("speed_m_s").unwrap_or(0.0),
                        num("flight_path_deg").unwrap_or(0.0) * d2r,
                        num("heading_deg").unwrap_or(0.0) * d2r,
                        prop0,
                    );
                    x[3..6].copy_from_slice(&y[3..6]);
                }
            }
            let xf = match (form, vel_ned) {
                (StateForm::FlightPath, None) => vec![
                    lat * d2r,
                    lon * d2r,
                    alt,
                    num("speed_m_s").unwrap_or(0.0),
                    num("flight_path_deg").unwrap_or(0.0) * d2r,
                    num("heading_deg").unwrap_or(0.0) * d2r,
                    prop0,
                ],
                _ => {
                    // The ECI state of a given geodetic start depends on the start time.
                    if form == StateForm::Eci && !matches!(p.t0_s, BoundSpec::Value(_)) {
                        c.push(
                            format!("{key}.t0_s"),
                            "states = \"eci\" with a full initial state needs a fixed t0_s \
                             (the inertial state of a given launch site depends on the time)",
                        );
                    }
                    let t0 = match p.t0_s {
                        BoundSpec::Value(v) => v,
                        BoundSpec::Range([a, _]) => a,
                    };
                    form_state(&model, form, t0, &x)
                }
            };
            for (b, v) in initial_state.iter_mut().zip(&xf) {
                *b = Bound::fixed(*v);
            }
            if prop_param.is_some() {
                initial_state[6] = Bound::FREE;
            }
            x0 = Some(x);
        }
        for (name, v) in &p.initial {
            let k = format!("{key}.initial.{name}");
            let is_fix_key = GEO_KEYS.contains(&name.as_str())
                || name == "velocity_ned_m_s"
                || name == "propellant_kg";
            if x0.is_some() && is_fix_key {
                continue;
            }
            match v {
                InitialValue::Parameter(_) if name == "propellant_kg" => {
                    initial_state[6] = Bound::FREE;
                }
                InitialValue::Parameter(_) => {
                    c.push(&k, "only propellant_kg takes a parameter name");
                }
                InitialValue::Vector(_) => {
                    if name != "velocity_ned_m_s" {
                        c.push(&k, "a vector is only allowed for velocity_ned_m_s");
                    } else {
                        c.push(&k, "velocity_ned_m_s fixes the state only with latitude_deg, longitude_deg and altitude_m");
                    }
                }
                InitialValue::Bound(b) => {
                    if name == "propellant_kg" {
                        initial_state[6] = b.bound(1.0);
                        continue;
                    }
                    if let Some((q, s)) = quantity(&mut c, &k, name) {
                        let bd = b.bound(s);
                        if !(bd.lo <= bd.hi) {
                            c.push(&k, "need lower ≤ upper");
                        }
                        if (q.needs_evaluation() && q != Quantity::Mass)
                            || q == Quantity::ThrustAxisNorm
                        {
                            c.push(&k, format!("{name} is a path quantity"));
                            continue;
                        }
                        boundary.push(BoundaryConstraint {
                            end: End::Initial,
                            function: Box::new(EndQuantity {
                                model: model.clone(),
                                quantity: q,
                                form,
                            })
                                as Box<dyn EndpointDerivatives>,
                            bound: bd,
                        });
                    }
                }
            }
        }
        let mut final_guess: BTreeMap<&str, f64> = BTreeMap::new();
        for (name, b) in &p.final_ {
            let k = format!("{key}.final.{name}");
            if let Some((q, s)) = quantity(&mut c, &k, name) {
                let bd = b.bound(s);
                if !(bd.lo <= bd.hi) {
                    c.push(&k, "need lower ≤ upper");
                }
                if (q.needs_evaluation() && q != Quantity::Mass) || q == Quantity::ThrustAxisNorm {
                    c.push(&k, format!("{name} is a path quantity"));
                    continue;
                }
                if let Some(g) = b.guess_value() {
                    final_guess.insert(name.as_str(), g);
                }
                boundary.push(BoundaryConstraint {
                    end: End::Final,
                    function: Box::new(EndQuantity {
                        model: model.clone(),
                        quantity: q,
                        form,
                    }),
                    bound: bd,
                });
            }
        }
        // Linkage with the previous phase.
        let link = link_index.is_some();
        let tank = p.burning_tank.clone().unwrap_or_default();
        if let Some(from) = link_index {
            let same_tank = prev
                .as_ref()
                .is_some_and(|e| !e.tank.is_empty() && e.tank == tank);
            let mut states: Vec<(usize, usize, f64)> = (0..6).map(|i| (i, i, 0.0)).collect();
            if same_tank {
                states.push((6, 6, 0.0));
                if prop_param.is_some() {
                    c.push(
                        format!("{key}.initial.propellant_kg"),
                        "the same tank burns on from the phase this one links to: its load is not free",
                    );
                }
            } else if prop_param.is_none() {
                // A new tank starts at its load (or the given `initial.propellant_kg`).
                initial_state[6] = Bound::fixed(prop0);
            }
            linkages.push(Linkage {
                from: (from, End::Final),
                to: (pi, End::Initial),
                states,
                time: true,
            });
        }
        // Times.
        let t0 = p.t0_s.bound(1.0);
        let tf = p.tf_s.bound(1.0);
        let duration = p.duration_s.map_or(Bound::FREE, |d| Bound::new(d[0], d[1]));
        let t0_guess = match (&prev, link) {
            (Some(e), true) => e.tf_guess,
            _ => p.t0_s.guess_value().unwrap_or(0.0),
        };
        let tf_guess = p
            .tf_guess_s
            .or(p.tf_s.guess_value())
            .unwrap_or(t0_guess + 100.0);
        if !(tf_guess > t0_guess) {
            c.push(
                format!("{key}.tf_guess_s"),
                format!("{tf_guess} must be after the phase's start guess {t0_guess}"),
            );
        }
        // Initial guess.
        let start = x0.clone().or_else(|| {
            prev.as_ref().filter(|_| link).map(|e| {
                let mut x = e.state.clone();
                if e.tank.is_empty() || e.tank != tank {
                    x[6] = prop0;
                }
                x
            })
        });
        let Some(start) = start else {
            c.push(format!("{key}.initial"), "the first phase needs a full initial state (latitude_deg, longitude_deg, altitude_m and a velocity) to build a guess");
            continue;
        };
        let control_at = |g: &GuessValue, t: f64| match g {
            GuessValue::Number(v) => *v,
            GuessValue::Table { time_s, value } => {
                let tt = t - t0_guess;
                if tt <= time_s[0] {
                    value[0]
                } else if tt >= time_s[time_s.len() - 1] {
                    value[value.len() - 1]
                } else {
                    let k = time_s.partition_point(|&x| x <= tt) - 1;
                    let w = (tt - time_s[k]) / (time_s[k + 1] - time_s[k]);
                    value[k] * (1.0 - w) + value[k + 1] * w
                }
            }
        };
        let nguess = 101usize;
        let times: Vec<f64> = (0..nguess)
            .map(|i| t0_guess + (tf_guess - t0_guess) * i as f64 / (nguess - 1) as f64)
            .collect();
        let ctrl_rows: Vec<Vec<f64>> = times
            .iter()
            .map(|&t| {
                cguess
                    .iter()
                    .zip(&cbounds)
                    .map(|(g, b)| {
                        let v = control_at(g, t);
                        if b.lo <= b.hi { v.clamp(b.lo, b.hi) } else { v }
                    })
                    .collect()
            })
            .collect();
        let mut guess = Guess {
            time_s: times.clone(),
            states: vec![],
            controls: ctrl_rows.clone(),
        };
        let gs = p.guess.as_ref();
        if gs.is_some_and(|g| g.simulate == Some(true)) {
            if gs.is_some_and(|g| g.time_s.is_some() || !g.quantities.is_empty()) {
                c.push(format!("{key}.guess"), "simulate = true takes no tables");
            }
            // Forward simulation with the guessed controls (RK4, the simulator's model).
            let mut states = vec![start.clone()];
            let mut x = SVector::<f64, 7>::from_fn(|i, _| start[i]);
            let mut failed = None;
            for k in 0..nguess - 1 {
                let (ta, tb) = (times[k], times[k + 1]);
                let u = ctrl_rows[k].clone();
                let mut tp = tpm.clone();
                tp.form = StateForm::Ecef;
                let mut sys = FnSystem(move |t: f64, x: &SVector<f64, 7>| {
                    match tp.evaluate(t, x.as_slice(), &u) {
                        Ok((dx, _)) => dx,
                        Err(_) => SVector::<f64, 7>::from_element(f64::NAN),
                    }
                });
                let h = (tb - ta) / 4.0;
                match Rk4::<7>::new(h)
                    .map_err(|e| e.to_string())
                    .and_then(|mut rk| {
                        integrate(&mut rk, &mut sys, ta, &x, tb, |_| {}).map_err(|e| e.to_string())
                    }) {
                    Ok(xn) => x = xn,
                    Err(e) => {
                        failed = Some((ta, e));
                        break;
                    }
                }
                states.push(x.as_slice().to_vec());
            }
            if let Some((t, e)) = failed {
                c.push(
                    format!("{key}.guess.simulate"),
                    format!("the guess simulation failed at t = {t:.3} s: {e}"),
                );
                continue;
            }
            guess.states = states;
        } else {
            // Interpolation in geodetic/flight-path quantities between the start and the
            // final conditions (or the guess tables).
            let q0 = {
                let qv = |q: Quantity| {
                    crate::three_dof::quantity(&model, q, t0_guess, &start, None).unwrap_or(0.0)
                };
                [
                    qv(Quantity::Latitude) / d2r,
                    qv(Quantity::Longitude) / d2r,
                    qv(Quantity::Altitude),
                    qv(Quantity::Speed),
                    qv(Quantity::FlightPathAngle) / d2r,
                    qv(Quantity::Heading) / d2r,
                ]
            };
            let mut tables: BTreeMap<&str, Vec<f64>> = BTreeMap::new();
            let gt = gs.and_then(|g| g.time_s.clone());
            if let Some(g) = gs {
                if g.simulate == Some(false) && (g.time_s.is_some() || !g.quantities.is_empty()) {
                    // explicit tables below
                }
                for (name, v) in &g.quantities {
                    let k = format!("{key}.guess.{name}");
                    if !GEO_KEYS.contains(&name.as_str()) && name != "propellant_kg" {
                        c.push(
                            &k,
                            format!(
                                "unknown guess quantity {name:?} ({} or propellant_kg)",
                                GEO_KEYS.join(", ")
                            ),
                        );
                    } else if gt.as_ref().is_none_or(|t| t.len() != v.len()) {
                        c.push(&k, "needs as many values as guess.time_s");
                    } else {
                        tables.insert(name.as_str(), v.clone());
                    }
                }
                if let Some(t) = &gt
                    && (t.len() < 2 || t.windows(2).any(|w| !(w[1] > w[0])))
                {
                    c.push(
                        format!("{key}.guess.time_s"),
                        "needs ≥ 2 increasing times (phase time)",
                    );
                }
            }
            // A guess table's value at phase time `tp` (linear, held outside).
            let table_at = |name: &str, tp: f64| -> Option<f64> {
                let (tab, tt) = (tables.get(name)?, gt.as_ref()?);
                if tt.len() != tab.len() || tt.len() < 2 {
                    return None;
                }
                let mut o = [0.0];
                let rows: Vec<Vec<f64>> = tab.iter().map(|x| vec![*x]).collect();
                crate::transcription::interp_rows(tt, &rows, tp, &mut o);
                Some(o[0])
            };
            for &t in &times {
                let s = (t - t0_guess) / (tf_guess - t0_guess);
                let mut v = [0.0; 6];
                for (i, name) in GEO_KEYS.iter().enumerate() {
                    v[i] = match table_at(name, t - t0_guess) {
                        Some(x) => x,
                        None => match final_guess.get(name) {
                            Some(&f) => q0[i] + s * (f - q0[i]),
                            None => q0[i],
                        },
                    };
                }
                let prop = table_at("propellant_kg", t - t0_guess).unwrap_or(start[6]);
                guess.states.push(state_from(
                    &model,
                    v[0] * d2r,
                    v[1] * d2r,
                    v[2],
                    v[3],
                    v[4] * d2r,
                    v[5] * d2r,
                    prop,
                ));
            }
        }
        let end_state = guess.states.last().cloned().unwrap_or_default();
        if let Some(PhaseEnd {
            name: from_name,
            form: from_form,
            ..
        }) = prev.as_ref().filter(|_| link)
            && *from_form != form
        {
            c.push(
                format!("{key}.states"),
                format!(
                    "a phase must use the same state coordinates as the phase it links to \
                     ({from_name:?})"
                ),
            );
        }
        guess.states = guess
            .states
            .iter()
            .zip(&guess.time_s)
            .map(|(x, &t)| form_state(&model, form, t, x))
            .collect();
        ends[pi] = Some(PhaseEnd {
            name: p.name.clone(),
            tank,
            state: end_state,
            tf_guess,
            form,
        });
        if c.len() > n0 {
            continue;
        }
        let np = tpm.path.len();
        let nu = controls.len();
        phases.push(Phase {
            name: p.name.clone(),
            model: Box::new(tpm.clone()),
            state_bounds,
            initial_state,
            final_state,
            control_bounds: cbounds,
            path_bounds: path_b,
            t0,
            tf,
            duration,
            boundary,
            lagrange_weight: p.lagrange_weight.unwrap_or(if p.integrand.is_some() {
                1.0
            } else {
                0.0
            }),
            control_rate: crate_,
            control_parameter,
            guess,
        });
        debug_assert_eq!(phases.last().map(|p| p.path_bounds.len()), Some(np));
        if let Some(k) = prop_param {
            state_parameters.push(StateParameter {
                phase: phases.len() - 1,
                end: End::Initial,
                state: 6,
                parameter: k,
            });
        }
        let _ = nu;
        models.push(tpm);
        control_deg.push(deg);
    }
    // Parameter units: those of the controls they drive (all alike).
    let mut parameter_deg = vec![false; spec.parameter.len()];
    for (k, uses) in parameter_uses.iter().enumerate() {
        if let Some((_, d0)) = uses.first() {
            parameter_deg[k] = *d0;
            if let Some((other, _)) = uses.iter().find(|(_, d)| d != d0) {
                c.push(
                    format!("parameter[{k}]"),
                    format!(
                        "drives controls in degrees and in SI units ({} and {other})",
                        uses[0].0
                    ),
                );
            }
        }
    }
    let mut mayer = Vec::new();
    let mut parameter_objective = Vec::new();
    for (k, o) in spec.objective.iter().enumerate() {
        let key = format!("objective[{k}]");
        c.finite(&format!("{key}.weight"), o.weight);
        if let Some(pn) = &o.parameter {
            if o.phase.is_some() || o.end.is_some() || o.quantity.is_some() {
                c.push(
                    format!("{key}.parameter"),
                    "a parameter term takes only `parameter` and `weight`",
                );
                continue;
            }
            let Some(pk) = parameter_index(pn) else {
                c.push(
                    format!("{key}.parameter"),
                    format!("unknown parameter {pn:?}"),
                );
                continue;
            };
            parameter_uses[pk].push((format!("{key}.parameter"), parameter_deg[pk]));
            // The weight applies to the parameter in the user's unit (e.g. degrees).
            let s = if parameter_deg[pk] { d2r } else { 1.0 };
            parameter_objective.push(ParameterTerm {
                parameter: pk,
                weight: o.weight / s,
            });
            continue;
        }
        let (Some(phase), Some(end), Some(quantity)) = (&o.phase, &o.end, &o.quantity) else {
            c.push(
                &key,
                "needs phase, end and quantity (or parameter) besides weight",
            );
            continue;
        };
        let Some(pi) = spec.phase.iter().position(|p| p.name == *phase) else {
            c.push(format!("{key}.phase"), format!("no phase {phase:?}"));
            continue;
        };
        let end = match end.as_str() {
            "initial" => End::Initial,
            "final" => End::Final,
            e => {
                c.push(
                    format!("{key}.end"),
                    format!("{e:?}: expected initial or final"),
                );
                continue;
            }
        };
        let Some((q, s)) = Quantity::parse(quantity) else {
            c.push(
                format!("{key}.quantity"),
                format!("unknown quantity {quantity:?}"),
            );
            continue;
        };
        if (q.needs_evaluation() && q != Quantity::Mass) || q == Quantity::ThrustAxisNorm {
            c.push(
                format!("{key}.quantity"),
                format!("{quantity} is a path quantity"),
            );
            continue;
        }
        let Some(m) = models.get(pi) else { continue };
        // The weight applies to the quantity in the user's unit (e.g. degrees).
        mayer.push(MayerTerm {
            phase: pi,
            end,
            function: Box::new(EndQuantity {
                model: m.model.clone(),
                quantity: q,
                form: m.form,
            }),
            weight: o.weight / s,
        });
    }
    for (k, uses) in parameter_uses.iter().enumerate() {
        if uses.is_empty() {
            c.push(
                format!("parameter[{k}]"),
                format!(
                    "{:?} is used by no phase (fixed_controls, initial) and no objective",
                    spec.parameter[k].name
                ),
            );
        }
    }
    let parameters = spec
        .parameter
        .iter()
        .zip(&parameter_deg)
        .map(|(ps, &is_deg)| {
            let s = if is_deg { d2r } else { 1.0 };
            Parameter {
                name: ps.name.clone(),
                bound: Bound::new(ps.bounds[0] * s, ps.bounds[1] * s),
                guess: ps.guess * s,
                scale: ps.scale.map(|v| v * s),
            }
        })
        .collect();
    if spec.objective.is_empty() && !phases.iter().any(|p| p.lagrange_weight != 0.0) {
        c.push(
            "objective",
            "give at least one [[objective]] term or a phase integrand",
        );
    }
    let options = OptimizeOptions {
        method,
        intervals: vec![spec.problem.intervals.max(1)],
        refine_tolerance: spec.problem.refine_tolerance,
        max_refinements: spec.problem.max_refinements.unwrap_or(6),
        max_intervals: spec.problem.max_intervals.unwrap_or(2000),
        ipopt: IpoptOptions {
            tol: spec.problem.tol.unwrap_or(1e-8),
            max_iter: spec.problem.max_iter.unwrap_or(3000),
            mu_strategy: "monotone".into(),
            linear_solver,
            ..IpoptOptions::default()
        },
        structure,
        parallel: spec.problem.parallel.unwrap_or(true),
    };
    let problem = Problem {
        name: spec.problem.name.clone(),
        phases,
        linkages,
        mayer,
        parameters,
        parameter_objective,
        state_parameters,
        objective_scale: spec.problem.objective_scale,
    };
    c.finish(OcpCase {
        problem,
        options,
        models,
        control_deg,
        body: body_of,
        parameter_deg,
    })
}
