//! Case files: a mission in TOML (`deny_unknown_fields`; every problem reported at once with
//! file and key). Angles in degrees only where a key ends in `_deg`.
//!
//! ```toml
//! [case]
//! name = "NESC Atmos_01: dropped sphere"
//! dof = 6                                   # 3 or 6
//! # attitude_states = "euler"               # 6-DOF only: quaternion (default) | euler (3-2-1)
//! vehicle = "../vehicles/nesc-sphere.toml"  # relative to this file
//! output_step_s = 0.1
//! # signals = ["time_s", "altitude_m", "mach"]   # optional: columns of history.csv (default all)
//!
//! [environment]                             # see env::config
//! planet = "wgs84"
//! earth_rotation = { alpha0_deg = 0.0, rate_rad_s = 7.292115e-5 }
//! start_epoch = "2000-01-01T12:00:00 UTC"
//! altitude_reference = "ellipsoid"
//! gravity = { model = "j2" }
//! atmosphere = { model = "us76", out_of_range = "error" }
//!
//! [initial]
//! latitude_deg = 0.0                        # geodetic; or ecef_m = [x, y, z]
//! longitude_deg = 0.0
//! altitude_m = 9144.0
//! velocity_ned_m_s = [0.0, 0.0, 0.0]        # or speed_m_s + flight_path_deg + heading_deg
//! euler_deg = [0.0, 0.0, 0.0]               # roll, pitch, yaw (3-2-1); or quaternion = [q0, qx, qy, qz]
//! body_rates_deg_s = [0.0, 0.0, 0.0]
//! body_rates_relative_to = "inertial"       # inertial | earth
//!
//! [[phase]]
//! name = "fall"
//! stages = ["sphere"]                       # attached stages, bottom first
//! aero_stage = "sphere"                     # whose aerodynamics apply, or "none"; required when a stage has aerodynamics
//! burning_tank = "first.propellant"         # optional: the tank feeding the engines
//! integrator = { method = "rk4", step_s = 0.01 }
//! # attitude_hold = "tvc"                   # 6-DOF hold of roll/pitch/yaw_deg or alpha/beta/mu_deg:
//! #                                         # ideal_moment (default) | tvc | rcs | surfaces
//! # integrator = { method = "abm4", step_s = 0.01 }   # or "ab4": fixed-step Adams, RK4 start
//! # integrator = { method = "dopri5", rtol = 1e-10, atol = 1e-8, max_step_s = 1.0 }   # or dop853
//! # atol per state group: atol = { position_m = 1e-3, velocity_m_s = 1e-6, quaternion = 1e-10,
//! #                                rate_rad_s = 1e-10, mass_kg = 1e-3 }  (quaternion, rate: 6-DOF)
//! controls = { throttle = 1.0, alpha_deg = { time_s = [0, 10], value = [0, 5] } }  # optional
//! # controls keys: throttle, alpha_deg, beta_deg, mu_deg | roll_deg, pitch_deg, yaw_deg (one
//! # set or the other; 3-DOF imposed, 6-DOF attitude hold; of a set, unspecified angles are 0),
//! # gimbal_pitch_deg, gimbal_yaw_deg, deflection_deg = { elevon_left = 2.0, ... } (with
//! # attitude_hold = "surfaces": the trim the hold deflects about), moment_x_Nm / moment_y_Nm /
//! # moment_z_Nm (6-DOF),
//! # rcs_duty = { "thruster name" = 0.5, ... } (duty cycle in [0, 1]);
//! # each a number or a table held constant outside its range: { time_s = [...], value = [...] }
//! # (phase time), or against mission_time_s, altitude_m, speed_m_s or mach instead of time_s
//! [[phase.end]]
//! signal = "time_s"                         # phase_time_s or any output signal (time_s altitude_m mach qbar_Pa pitch_deg …)
//! value = 30.0
//! direction = "rising"                      # rising | falling | either
//! then = "stop"                             # stop | next | separate (with branch = "<name>")
//!
//! [[branch]]                                # a body that separates and flies on
//! name = "booster"
//! separation_dv_m_s = [-1.0, 0.0, 0.0]      # added to the separated body, stack body axes
//! [[branch.phase]]                          # its phases, as above
//! ```
//! A built-in event stops the run with status `GroundImpact` when the altitude falls through 0.

use std::path::Path;

use serde::Deserialize;

use super::dynamics::BodyConfig;
use super::integrate::{AdamsMethod, Direction};
use super::run::{
    AdaptiveMethod, Branch, ControlLaw, Dof, EndAction, EndEvent, EventSignal, InitialState,
    IntegratorChoice, MAX_EVENTS, Mission, Phase, Schedule,
};
use crate::config::{Collector, Issue, Issues, parse_toml};
use crate::env::config::EnvironmentSpec;
use crate::kinematics::angles::FlightPathAngles;
use crate::kinematics::attitude::EulerAngles;
use crate::math::frames::{Body, Ecef, Ned};
use crate::math::table::{Axis, Extrapolation, Method, Table};
use crate::math::{Quat, Vec3};
use crate::sim::run::StateTolerances;
use crate::vehicle::file::load_vehicle;
use crate::world::ellipsoid::GeodeticPosition;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseFile {
    case: CaseSpec,
    environment: EnvironmentSpec,
    initial: InitialSpec,
    phase: Vec<PhaseSpec>,
    #[serde(default)]
    branch: Vec<BranchSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct BranchSpec {
    name: String,
    separation_dv_m_s: [f64; 3],
    phase: Vec<PhaseSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct CaseSpec {
    name: String,
    dof: u8,
    /// 6-DOF attitude states: `quaternion` (the default, singularity-free) or `euler` (3-2-1).
    attitude_states: Option<String>,
    vehicle: String,
    output_step_s: f64,
    /// Signals to write (default: all).
    signals: Option<Vec<String>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct InitialSpec {
    latitude_deg: Option<f64>,
    longitude_deg: Option<f64>,
    altitude_m: Option<f64>,
    ecef_m: Option<[f64; 3]>,
    velocity_ned_m_s: Option<[f64; 3]>,
    speed_m_s: Option<f64>,
    flight_path_deg: Option<f64>,
    heading_deg: Option<f64>,
    euler_deg: Option<[f64; 3]>,
    quaternion: Option<[f64; 4]>,
    #[serde(default)]
    body_rates_deg_s: [f64; 3],
    body_rates_relative_to: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(untagged)]
enum ValueSpec {
    Number(f64),
    Table { time_s: Vec<f64>, value: Vec<f64> },
    TableOf(TableOfSpec),
}

/// A schedule tabulated against one state quantity (exactly one of the keys).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TableOfSpec {
    mission_time_s: Option<Vec<f64>>,
    altitude_m: Option<Vec<f64>>,
    speed_m_s: Option<Vec<f64>>,
    mach: Option<Vec<f64>>,
    value: Vec<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControlsSpec {
    alpha_deg: Option<ValueSpec>,
    beta_deg: Option<ValueSpec>,
    mu_deg: Option<ValueSpec>,
    throttle: Option<ValueSpec>,
    gimbal_pitch_deg: Option<ValueSpec>,
    gimbal_yaw_deg: Option<ValueSpec>,
    roll_deg: Option<ValueSpec>,
    pitch_deg: Option<ValueSpec>,
    yaw_deg: Option<ValueSpec>,
    /// Deflections (deg) by surface name of the aerodynamic stage.
    #[serde(default)]
    deflection_deg: std::collections::BTreeMap<String, ValueSpec>,
    /// RCS duty cycles in [0, 1] by thruster name.
    #[serde(default)]
    rcs_duty: std::collections::BTreeMap<String, ValueSpec>,
    /// External body moment (N·m), 6-DOF.
    #[serde(rename = "moment_x_Nm")]
    moment_x_nm: Option<ValueSpec>,
    #[serde(rename = "moment_y_Nm")]
    moment_y_nm: Option<ValueSpec>,
    #[serde(rename = "moment_z_Nm")]
    moment_z_nm: Option<ValueSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegratorSpec {
    method: String,
    step_s: Option<f64>,
    rtol: Option<f64>,
    atol: Option<AtolSpec>,
    max_step_s: Option<f64>,
}

/// Absolute tolerance: one number for all states, or per state group.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged, deny_unknown_fields)]
enum AtolSpec {
    Uniform(f64),
    Groups {
        position_m: f64,
        velocity_m_s: f64,
        quaternion: Option<f64>,
        rate_rad_s: Option<f64>,
        mass_kg: f64,
    },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct EndSpec {
    signal: String,
    value: f64,
    direction: String,
    then: String,
    name: Option<String>,
    branch: Option<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct PhaseSpec {
    name: String,
    /// 6-DOF attitude hold actuator: `ideal_moment` (default) or `tvc`.
    attitude_hold: Option<String>,
    stages: Vec<String>,
    aero_stage: Option<String>,
    burning_tank: Option<String>,
    integrator: IntegratorSpec,
    #[serde(default)]
    controls: ControlsSpec,
    end: Vec<EndSpec>,
}

fn schedule(c: &mut Collector, key: &str, v: &Option<ValueSpec>, scale: f64) -> Schedule {
    use super::run::ScheduleInput;
    let (input, axis_name, xs, value) = match v {
        None => return Schedule::Constant(0.0),
        Some(ValueSpec::Number(x)) => {
            c.finite(key, *x);
            return Schedule::Constant(x * scale);
        }
        Some(ValueSpec::Table { time_s, value }) => {
            (ScheduleInput::PhaseTime, "phase_time_s", time_s, value)
        }
        Some(ValueSpec::TableOf(t)) => {
            let given = [
                (ScheduleInput::Time, "mission_time_s", &t.mission_time_s),
                (ScheduleInput::Altitude, "altitude_m", &t.altitude_m),
                (ScheduleInput::Speed, "speed_m_s", &t.speed_m_s),
                (ScheduleInput::Mach, "mach", &t.mach),
            ];
            let mut it = given.iter().filter(|(_, _, x)| x.is_some());
            match (it.next(), it.next()) {
                (Some((i, n, Some(x))), None) => (*i, *n, x, &t.value),
                _ => {
                    c.push(key, "a table needs exactly one of time_s, mission_time_s, altitude_m, speed_m_s, mach, with value");
                    return Schedule::Constant(f64::NAN);
                }
            }
        }
    };
    if xs.len() != value.len() {
        c.push(
            key,
            format!(
                "{axis_name} has {} entries, value has {}",
                xs.len(),
                value.len()
            ),
        );
        return Schedule::Constant(f64::NAN);
    }
    // Held constant outside the schedule's range (clamp): the schedule's first and last values
    // are the commands before and after it, as users write them.
    match Table::new_1d(
        Some(key),
        Axis::named(axis_name, xs.clone(), Extrapolation::Clamp),
        value.iter().map(|v| v * scale).collect(),
        Method::Linear,
    ) {
        Ok(t) if input == ScheduleInput::PhaseTime => Schedule::Table(t),
        Ok(t) => Schedule::TableOf(input, t),
        Err(e) => {
            c.push(key, e.to_string());
            Schedule::Constant(f64::NAN)
        }
    }
}

/// Loads a case file into a [`Mission`], reporting every problem at once.
pub fn load_case(path: &Path) -> Result<Mission, Issues> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Issues(vec![Issue {
            file: path.to_path_buf(),
            key: String::new(),
            message: format!("cannot read: {e}"),
        }])
    })?;
    let spec: CaseFile = parse_toml(path, &text)?;
    let base = path.parent().unwrap_or(Path::new("."));
    let mut c = Collector::new(path);
    let dof = match spec.case.dof {
        3 => {
            if spec.case.attitude_states.is_some() {
                c.push(
                    "case.attitude_states",
                    "only for dof = 6 (the 3-DOF attitude is not a state)",
                );
            }
            Some(Dof::Three)
        }
        6 => match spec.case.attitude_states.as_deref() {
            None | Some("quaternion") => Some(Dof::Six),
            Some("euler") => Some(Dof::SixEuler),
            Some(o) => {
                c.push(
                    "case.attitude_states",
                    format!("{o:?}: expected quaternion or euler"),
                );
                None
            }
        },
        d => {
            c.push("case.dof", format!("{d}: expected 3 or 6"));
            None
        }
    };
    c.positive("case.output_step_s", spec.case.output_step_s);
    if let Some(sig) = &spec.case.signals {
        for (k, n) in sig.iter().enumerate() {
            if super::run::signal_index(n).is_none() {
                c.push(
                    format!("case.signals[{k}]"),
                    format!(
                        "unknown signal {n:?}; known: {}",
                        super::run::signal_names().join(", ")
                    ),
                );
            }
        }
        if sig.is_empty() {
            c.push(
                "case.signals",
                "give at least one signal, or leave the key out for all",
            );
        }
    }
    let vehicle = match load_vehicle(&base.join(&spec.case.vehicle)) {
        Ok(v) => Some(v),
        Err(e) => {
            c.push("case.vehicle", format!("{}: see below", spec.case.vehicle));
            c.extend(e);
            None
        }
    };
    let env = spec.environment.build(base, "environment", &mut c);

    // Initial state.
    let i = &spec.initial;
    // Position: geodetic (lat, lon, alt) or ECEF, exactly one of them.
    enum Pos {
        Geodetic(f64, f64, f64),
        Ecef([f64; 3]),
    }
    let position = match (i.latitude_deg, i.longitude_deg, i.altitude_m, i.ecef_m) {
        (Some(lat), Some(lon), Some(alt), None) => {
            if !(lat.is_finite() && lat.abs() <= 90.0) {
                c.push(
                    "initial.latitude_deg",
                    format!("{lat} must be within [-90, 90]"),
                );
            }
            c.finite("initial.longitude_deg", lon);
            c.finite("initial.altitude_m", alt);
            Some(Pos::Geodetic(lat, lon, alt))
        }
        (None, None, None, Some(r)) => {
            for (k, v) in r.iter().enumerate() {
                c.finite(&format!("initial.ecef_m[{k}]"), *v);
            }
            Some(Pos::Ecef(r))
        }
        _ => {
            c.push(
                "initial",
                "give latitude_deg, longitude_deg and altitude_m, or ecef_m",
            );
            None
        }
    };
    let v_n = match (
        i.velocity_ned_m_s,
        i.speed_m_s,
        i.flight_path_deg,
        i.heading_deg,
    ) {
        (Some(v), None, None, None) => Some(Vec3::<Ned>::new(v[0], v[1], v[2])),
        (None, Some(s), Some(g), Some(h)) => Some(
            FlightPathAngles {
                speed: s,
                gamma: g.to_radians(),
                chi: h.to_radians(),
            }
            .to_v_ned(),
        ),
        _ => {
            c.push(
                "initial",
                "give velocity_ned_m_s, or speed_m_s with flight_path_deg and heading_deg",
            );
            None
        }
    };
    if let Some(v) = v_n
        && !v.raw().iter().all(|x| x.is_finite())
    {
        c.push("initial.velocity_ned_m_s", "must be finite");
    }
    let q_bn = match (i.euler_deg, i.quaternion) {
        (Some(e), None) => Some(EulerAngles::from_deg(e[0], e[1], e[2]).to_quat()),
        (None, Some(q)) => {
            let q = Quat::<Ned, Body>::from_components(q);
            if q.is_none() {
                c.push("initial.quaternion", "must be finite and non-zero");
            }
            q
        }
        _ => {
            c.push("initial", "give euler_deg or quaternion (one of them)");
            None
        }
    };
    let rates_rel = i.body_rates_relative_to.as_deref();
    let rates_from_earth = match rates_rel {
        Some("inertial") => Some(false),
        Some("earth") => Some(true),
        None => {
            c.push(
                "initial.body_rates_relative_to",
                "required: inertial or earth",
            );
            None
        }
        Some(o) => {
            c.push(
                "initial.body_rates_relative_to",
                format!("{o:?}: expected inertial or earth"),
            );
            None
        }
    };

    // Phases.
    if spec.phase.is_empty() {
        c.push("phase", "at least one phase is required");
    }
    let branch_names: Vec<String> = spec.branch.iter().map(|b| b.name.clone()).collect();
    let mut phases = Vec::new();
    let mut branches = Vec::new();
    if let Some(v) = &vehicle {
        for (pi, p) in spec.phase.iter().enumerate() {
            if let Some(ph) = build_phase(
                p,
                &format!("phase[{pi}]"),
                v,
                spec.case.dof,
                &branch_names,
                &mut c,
            ) {
                phases.push(ph);
            }
        }
        for (bi, b) in spec.branch.iter().enumerate() {
            let bk = format!("branch[{bi}]");
            if b.phase.is_empty() {
                c.push(format!("{bk}.phase"), "at least one phase is required");
            }
            for (k, d) in b.separation_dv_m_s.iter().enumerate() {
                c.finite(&format!("{bk}.separation_dv_m_s[{k}]"), *d);
            }
            let mut bp = Vec::new();
            for (pi, p) in b.phase.iter().enumerate() {
                if let Some(ph) = build_phase(
                    p,
                    &format!("{bk}.phase[{pi}]"),
                    v,
                    spec.case.dof,
                    &branch_names,
                    &mut c,
                ) {
                    bp.push(ph);
                }
            }
            let dv = b.separation_dv_m_s;
            branches.push(Branch {
                name: b.name.clone(),
                separation_dv_b: Vec3::new(dv[0], dv[1], dv[2]),
                phases: bp,
            });
        }
    }
    let (Some(env), Some(position)) = (env, position) else {
        return Err(failed(c, path));
    };
    let (pos, r_e) = match position {
        Pos::Geodetic(lat, lon, alt) => {
            let pos = GeodeticPosition::new(lat.to_radians(), lon.to_radians(), alt);
            (pos, pos.to_ecef(&env.ellipsoid))
        }
        Pos::Ecef(r) => {
            let r_e = Vec3::<Ecef>::new(r[0], r[1], r[2]);
            (GeodeticPosition::from_ecef(&r_e, &env.ellipsoid), r_e)
        }
    };
    let m_prop_kg = phases
        .first()
        .and_then(|p| p.body.burning.map(|(s, t)| p.body.loads_kg[s][t]))
        .unwrap_or(0.0);
    let omega = {
        let w = i.body_rates_deg_s.map(f64::to_radians);
        let w_b = Vec3::<Body>::new(w[0], w[1], w[2]);
        match (rates_from_earth, q_bn) {
            (Some(true), Some(q)) => {
                // ω_BI = ω_BE + T_BN T_NE ω_EI.
                let w_ei_e = Vec3::<Ecef>::new(0.0, 0.0, env.planet.rotation_rate_rad_s);
                w_b + q.to_rotation() * (pos.t_ne() * w_ei_e)
            }
            _ => w_b,
        }
    };
    let mission = match (dof, v_n, q_bn) {
        (Some(dof), Some(v_n), Some(q_bn)) if c.is_empty() => Some(Mission {
            name: spec.case.name.clone(),
            dof,
            env,
            initial: InitialState {
                r_e,
                v_n,
                q_bn,
                omega_bi_b: omega,
                m_prop_kg,
            },
            phases,
            branches,
            output_step_s: spec.case.output_step_s,
            output_signals: spec.case.signals.clone(),
        }),
        _ => None,
    };
    match mission {
        Some(m) => c.finish(m),
        None => Err(failed(c, path)),
    }
}

/// Builds one phase (problems go to `c` under `key`).
/// The flying body of a phase from a vehicle: the named stages (bottom first), the stage whose
/// aerodynamics apply (`"none"` for none; required when a stage has aerodynamics) and the
/// burning tank. Problems are recorded under `key` (e.g. `phase[0]`). Shared by case files and
/// the trajectory optimizer's problem files.
pub fn body_config(
    v: &crate::vehicle::file::Vehicle,
    stage_names: &[String],
    aero_stage_name: Option<&str>,
    burning_tank: Option<&str>,
    key: &str,
    c: &mut Collector,
) -> Option<BodyConfig> {
    let n_issues = c.len();
    let mut stages = Vec::new();
    for (k, name) in stage_names.iter().enumerate() {
        match v.stages.iter().find(|s| &s.name == name) {
            Some(s) => stages.push(s.clone()),
            None => c.push(
                format!("{key}.stages[{k}]"),
                format!("no stage {name:?} in the vehicle"),
            ),
        }
    }
    if stage_names.is_empty() {
        c.push(format!("{key}.stages"), "at least one stage");
    }
    let aero_stage = match aero_stage_name {
        None => {
            if stages.iter().any(|s| s.aero.is_some()) {
                c.push(
                    format!("{key}.aero_stage"),
                    "required: a stage of this phase has aerodynamics; name the one that applies",
                );
            }
            None
        }
        Some("none") => None,
        Some(n) => {
            let k = stages.iter().position(|s| s.name == n);
            if k.is_none() {
                c.push(
                    format!("{key}.aero_stage"),
                    format!("{n:?} is not among this phase's stages"),
                );
            }
            k
        }
    };
    let burning = match burning_tank {
        None => None,
        Some(n) => {
            let b = stages.iter().enumerate().find_map(|(si, s)| {
                s.tanks
                    .iter()
                    .position(|t| t.tank.name == n)
                    .map(|ti| (si, ti))
            });
            if b.is_none() {
                c.push(
                    format!("{key}.burning_tank"),
                    format!("no tank {n:?} in this phase's stages"),
                );
            }
            b
        }
    };
    let loads_kg = stages
        .iter()
        .map(|s| s.tanks.iter().map(|t| t.initial_kg).collect())
        .collect();
    (c.len() == n_issues).then_some(BodyConfig {
        stages,
        burning,
        loads_kg,
        aero_stage,
    })
}

fn build_phase(
    p: &PhaseSpec,
    key: &str,
    v: &crate::vehicle::file::Vehicle,
    dof: u8,
    branch_names: &[String],
    c: &mut Collector,
) -> Option<Phase> {
    let body = body_config(
        v,
        &p.stages,
        p.aero_stage.as_deref(),
        p.burning_tank.as_deref(),
        key,
        c,
    );
    let stages: &[crate::vehicle::file::Stage] = body.as_ref().map_or(&[], |b| &b.stages);
    let aero_stage = body.as_ref().and_then(|b| b.aero_stage);
    if p.burning_tank.is_some() && p.controls.throttle.is_none() {
        c.push(
            format!("{key}.controls.throttle"),
            "a phase with a burning_tank needs a throttle (0 to coast with the tank selected)",
        );
    }
    if p.burning_tank.is_none() && p.controls.throttle.is_some() {
        c.push(
            format!("{key}.controls.throttle"),
            "a throttle needs a burning_tank to draw from",
        );
    }
    let integrator = match p.integrator.method.as_str() {
        "rk4" => match p.integrator.step_s {
            Some(h) if h.is_finite() && h > 0.0 => Some(IntegratorChoice::Rk4 { step_s: h }),
            _ => {
                c.push(
                    format!("{key}.integrator.step_s"),
                    "rk4 needs a positive step_s",
                );
                None
            }
        },
        m @ ("ab4" | "abm4") => match p.integrator.step_s {
            Some(h) if h.is_finite() && h > 0.0 => Some(IntegratorChoice::Adams {
                method: if m == "ab4" {
                    AdamsMethod::Ab4
                } else {
                    AdamsMethod::Abm4
                },
                step_s: h,
            }),
            _ => {
                c.push(
                    format!("{key}.integrator.step_s"),
                    format!("{m} needs a positive step_s"),
                );
                None
            }
        },
        m @ ("dopri5" | "dop853") => match (
            p.integrator.rtol,
            &p.integrator.atol,
            p.integrator.max_step_s,
        ) {
            (Some(r), Some(a), Some(h)) => {
                let atol = match a {
                    AtolSpec::Uniform(v) => StateTolerances::uniform(*v),
                    AtolSpec::Groups {
                        position_m,
                        velocity_m_s,
                        quaternion,
                        rate_rad_s,
                        mass_kg,
                    } => StateTolerances {
                        position_m: *position_m,
                        velocity_m_s: *velocity_m_s,
                        quaternion: quaternion.unwrap_or(f64::NAN),
                        rate_rad_s: rate_rad_s.unwrap_or(f64::NAN),
                        mass_kg: *mass_kg,
                    },
                };
                if dof == 6 && (atol.quaternion.is_nan() || atol.rate_rad_s.is_nan()) {
                    c.push(
                        format!("{key}.integrator.atol"),
                        "6-DOF needs quaternion and rate_rad_s tolerances too",
                    );
                }
                Some(IntegratorChoice::Adaptive {
                    method: if m == "dop853" {
                        AdaptiveMethod::Dop853
                    } else {
                        AdaptiveMethod::Dopri5
                    },
                    rtol: r,
                    atol: StateTolerances {
                        quaternion: if atol.quaternion.is_nan() {
                            1.0
                        } else {
                            atol.quaternion
                        },
                        rate_rad_s: if atol.rate_rad_s.is_nan() {
                            1.0
                        } else {
                            atol.rate_rad_s
                        },
                        ..atol
                    },
                    max_step_s: h,
                })
            }
            _ => {
                c.push(
                    format!("{key}.integrator"),
                    format!("{m} needs rtol, atol and max_step_s"),
                );
                None
            }
        },
        other => {
            c.push(
                format!("{key}.integrator.method"),
                format!("unknown method {other:?}; expected rk4, ab4, abm4, dopri5 or dop853"),
            );
            None
        }
    };
    let d = std::f64::consts::PI / 180.0;
    let cs = &p.controls;
    let controls = ControlLaw {
        alpha: schedule(c, &format!("{key}.controls.alpha_deg"), &cs.alpha_deg, d),
        beta: schedule(c, &format!("{key}.controls.beta_deg"), &cs.beta_deg, d),
        mu: schedule(c, &format!("{key}.controls.mu_deg"), &cs.mu_deg, d),
        throttle: schedule(c, &format!("{key}.controls.throttle"), &cs.throttle, 1.0),
        gimbal: [
            schedule(
                c,
                &format!("{key}.controls.gimbal_pitch_deg"),
                &cs.gimbal_pitch_deg,
                d,
            ),
            schedule(
                c,
                &format!("{key}.controls.gimbal_yaw_deg"),
                &cs.gimbal_yaw_deg,
                d,
            ),
        ],
        euler: None,
        deflection: Vec::new(),
        moment_b: [
            schedule(
                c,
                &format!("{key}.controls.moment_x_Nm"),
                &cs.moment_x_nm,
                1.0,
            ),
            schedule(
                c,
                &format!("{key}.controls.moment_y_Nm"),
                &cs.moment_y_nm,
                1.0,
            ),
            schedule(
                c,
                &format!("{key}.controls.moment_z_Nm"),
                &cs.moment_z_nm,
                1.0,
            ),
        ],
        hold: match p.attitude_hold.as_deref() {
            None | Some("ideal_moment") => crate::sim::dynamics::AttitudeHold::IdealMoment,
            Some("tvc") => crate::sim::dynamics::AttitudeHold::Tvc,
            Some("rcs") => {
                if !stages.iter().any(|s| s.rcs.is_some()) {
                    c.push(
                        format!("{key}.attitude_hold"),
                        "\"rcs\" needs an attached stage with an RCS",
                    );
                }
                crate::sim::dynamics::AttitudeHold::Rcs
            }
            Some("surfaces") => {
                let has_surfaces = aero_stage.and_then(|k| stages.get(k)).is_some_and(|s| {
                    matches!(&s.aero, Some(crate::vehicle::aero::AeroModel::BuildUp(db))
                        if !db.surfaces.is_empty())
                });
                if !has_surfaces {
                    c.push(
                        format!("{key}.attitude_hold"),
                        "\"surfaces\" needs an aerodynamic stage (aero_stage) whose aero file \
                         has control surfaces ([[aero.surface]])",
                    );
                }
                crate::sim::dynamics::AttitudeHold::Surfaces
            }
            Some(o) => {
                c.push(
                    format!("{key}.attitude_hold"),
                    format!("{o:?}: expected ideal_moment, tvc, rcs or surfaces"),
                );
                crate::sim::dynamics::AttitudeHold::IdealMoment
            }
        },
        rcs_duty: Vec::new(),
        custom: None,
        hold_aero_angles: false,
    };
    let mut controls = controls;
    if dof == 3
        && (cs.moment_x_nm.is_some() || cs.moment_y_nm.is_some() || cs.moment_z_nm.is_some())
    {
        c.push(
            format!("{key}.controls"),
            "moment_*_Nm act on the 6-DOF model only",
        );
    }
    let thrusters: Vec<String> = stages
        .iter()
        .flat_map(|st| {
            st.rcs
                .iter()
                .flat_map(|r| r.thrusters.iter().map(|t| t.name.clone()))
        })
        .collect();
    if thrusters.len() > crate::sim::dynamics::MAX_RCS_THRUSTERS && !cs.rcs_duty.is_empty() {
        c.push(
            format!("{key}.controls.rcs_duty"),
            format!(
                "at most {} thrusters can be commanded",
                crate::sim::dynamics::MAX_RCS_THRUSTERS
            ),
        );
    }
    for (name, v) in &cs.rcs_duty {
        match thrusters.iter().position(|n| n == name) {
            Some(k) if k < crate::sim::dynamics::MAX_RCS_THRUSTERS => {
                let sch = schedule(
                    c,
                    &format!("{key}.controls.rcs_duty.{name}"),
                    &Some(v.clone()),
                    1.0,
                );
                controls.rcs_duty.push((k, sch));
            }
            _ => c.push(
                format!("{key}.controls.rcs_duty.{name}"),
                format!(
                    "no RCS thruster {name:?} in this phase's stages (thrusters: {})",
                    if thrusters.is_empty() {
                        "none".to_string()
                    } else {
                        thrusters.join(", ")
                    }
                ),
            ),
        }
    }
    for (name, v) in &cs.deflection_deg {
        let surfaces = aero_stage
            .and_then(|k| stages.get(k))
            .and_then(|s| match &s.aero {
                Some(crate::vehicle::aero::AeroModel::BuildUp(db)) => Some(
                    db.surfaces
                        .iter()
                        .map(|x| x.name.clone())
                        .collect::<Vec<_>>(),
                ),
                _ => None,
            });
        match surfaces
            .as_ref()
            .and_then(|names| names.iter().position(|n| n == name))
        {
            Some(k) => {
                let sch = schedule(
                    c,
                    &format!("{key}.controls.deflection_deg.{name}"),
                    &Some(v.clone()),
                    d,
                );
                controls.deflection.push((k, sch));
            }
            None => c.push(
                format!("{key}.controls.deflection_deg.{name}"),
                format!(
                    "no surface {name:?} in this phase's aerodynamic stage (surfaces: {})",
                    surfaces
                        .map(|s| s.join(", "))
                        .unwrap_or_else(|| "none".into())
                ),
            ),
        }
    }
    let euler_given = cs.roll_deg.is_some() || cs.pitch_deg.is_some() || cs.yaw_deg.is_some();
    let aero_given = cs.alpha_deg.is_some() || cs.beta_deg.is_some() || cs.mu_deg.is_some();
    if euler_given {
        if aero_given {
            c.push(
                format!("{key}.controls"),
                "give the attitude as roll/pitch/yaw_deg or as alpha/beta/mu_deg, not both",
            );
        }
        controls.euler = Some([
            schedule(c, &format!("{key}.controls.roll_deg"), &cs.roll_deg, d),
            schedule(c, &format!("{key}.controls.pitch_deg"), &cs.pitch_deg, d),
            schedule(c, &format!("{key}.controls.yaw_deg"), &cs.yaw_deg, d),
        ]);
    }
    // 6-DOF: alpha/beta/mu_deg are the attitude hold's target (unspecified ones 0).
    controls.hold_aero_angles = dof == 6 && aero_given && !euler_given;
    if p.attitude_hold.is_some() && (dof != 6 || !(euler_given || aero_given)) {
        c.push(
            format!("{key}.attitude_hold"),
            "the attitude hold acts in 6-DOF on a commanded attitude: give roll/pitch/yaw_deg \
             or alpha/beta/mu_deg in controls (dof = 6)",
        );
    }
    if p.end.is_empty() || p.end.len() > MAX_EVENTS - 1 {
        c.push(
            format!("{key}.end"),
            format!("1 to {} end events", MAX_EVENTS - 1),
        );
    }
    let mut ends = Vec::new();
    for (k, e) in p.end.iter().enumerate() {
        let ek = format!("{key}.end[{k}]");
        let signal = match e.signal.as_str() {
            "time_s" => Some(EventSignal::Time),
            "phase_time_s" => Some(EventSignal::PhaseTime),
            "altitude_m" => Some(EventSignal::Altitude),
            "speed_m_s" => Some(EventSignal::Speed),
            "propellant_kg" => Some(EventSignal::Propellant),
            o => match super::run::signal_index(o) {
                Some(i) => Some(EventSignal::Signal(i)),
                None => {
                    c.push(
                        format!("{ek}.signal"),
                        format!(
                            "unknown signal {o:?}; known: phase_time_s, {}",
                            super::run::signal_names().join(", ")
                        ),
                    );
                    None
                }
            },
        };
        let direction = match e.direction.as_str() {
            "rising" => Some(Direction::Rising),
            "falling" => Some(Direction::Falling),
            "either" => Some(Direction::Either),
            o => {
                c.push(
                    format!("{ek}.direction"),
                    format!("{o:?}: expected rising, falling or either"),
                );
                None
            }
        };
        let action = match e.then.as_str() {
            "next" => Some(EndAction::NextPhase),
            "stop" => Some(EndAction::Stop),
            "separate" => match &e.branch {
                Some(b) => match branch_names.iter().position(|n| n == b) {
                    Some(branch) => Some(EndAction::Separate { branch }),
                    None => {
                        c.push(format!("{ek}.branch"), format!("no [[branch]] named {b:?}"));
                        None
                    }
                },
                None => {
                    c.push(
                        format!("{ek}.branch"),
                        "then = \"separate\" needs branch = \"<name>\"",
                    );
                    None
                }
            },
            o => {
                c.push(
                    format!("{ek}.then"),
                    format!("{o:?}: expected next, stop or separate"),
                );
                None
            }
        };
        if e.then != "separate" && e.branch.is_some() {
            c.push(format!("{ek}.branch"), "only with then = \"separate\"");
        }
        c.finite(&format!("{ek}.value"), e.value);
        if let (Some(signal), Some(direction), Some(action)) = (signal, direction, action) {
            ends.push(EndEvent {
                name: e
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("{} {} {}", e.signal, e.direction, e.value)),
                signal,
                threshold: e.value,
                direction,
                action,
            });
        }
    }
    if let Some(integrator) = integrator {
        return Some(Phase {
            name: p.name.clone(),
            body: body?,
            controls,
            ends,
            integrator,
        });
    }
    None
}

/// The collected issues, or — should a part have failed without recording one — an issue that
/// says so (never an empty error).
fn failed(c: Collector, path: &Path) -> Issues {
    match c.finish(()) {
        Err(issues) => issues,
        Ok(()) => Issues(vec![Issue {
            file: path.to_path_buf(),
            key: String::new(),
            message: "the case could not be built (no specific problem was recorded)".into(),
        }]),
    }
}
