//! Vehicle files (*userPar*): TOML with `deny_unknown_fields`; tables from CSV paths relative to
//! the file. Units are SI; angles in degrees only where a key ends in `_deg`.
//!
//! ```toml
//! name = "two-stage launcher"
//! # All positions are in body axes (x forward, y right, z down) relative to the vehicle's
//! # body reference point (for a stack: e.g. the nose of the upper stage), in metres.
//!
//! [[stage]]                          # bottom stage first
//! name = "first"
//! dry_mass_kg = 25600.0
//! dry_cg_m = [-30.0, 0.0, 0.0]
//! dry_inertia_kg_m2 = { ixx = 6.0e4, iyy = 7.0e6, izz = 7.0e6 }   # products optional
//!
//! [[stage.tank]]
//! name = "first.propellant"
//! aft_x_m = -45.0
//! length_m = 30.0
//! radius_m = 1.83
//! capacity_kg = 395700.0
//! initial_kg = 395700.0
//!
//! [[stage.engine]]
//! name = "first.main"
//! tank = "first.propellant"
//! position_m = [-47.0, 0.0, 0.0]
//! thrust_vac_n = 8.2e6
//! isp_vac_s = 311.0
//! exit_area_m2 = 8.0
//! throttle_range = [0.57, 1.0]
//! cant_deg = [0.0, 0.0]             # optional
//! gimbal = { max_pitch_deg = 5.0, max_yaw_deg = 5.0, max_rate_deg_s = 15.0 }   # optional
//! # (the simulator limits gimbal positions; the rate limit is validated and kept in
//! #  `Gimbal::max_rate_rad_s` / `Gimbal::limit` but not yet applied in flight: no actuator
//! #  states — see the README's "Not yet")
//! # optional curves (linear), replacing thrust_vac_n / isp_vac_s:
//! # thrust_vac_vs_time = { x = [0, 2, 60, 62], y = [0, 1.2e6, 1.0e6, 0], extrapolation = "clamp" }  # N vs burn time (s)
//! # isp_vac_vs_time = { x = [...], y = [...], extrapolation = "clamp" }         # s vs burn time (s)
//! # isp_vac_vs_throttle = { x = [0.4, 1.0], y = [300, 311], extrapolation = "error" }   # s vs throttle
//!
//! [stage.rcs]                        # optional
//! tank = "first.propellant"          # optional: the stage's tank the thrusters draw from
//!                                    # (drawn in flight while it is the phase's burning tank)
//! [[stage.rcs.thruster]]
//! name = "r1"
//! position_m = [0.0, 1.8, 0.0]
//! direction = [0.0, 0.0, -1.0]
//! thrust_n = 400.0
//! isp_s = 220.0
//! min_impulse_bit_ns = 2.0
//!
//! aero_file = "launcher.aero.toml"   # optional, a file with an [aero] section (see aero_file)
//! # or a DAVE-ML model (AIAA S-119), e.g. the NESC brick:
//! # daveml_aero = { file = "brick_aero.dml", side_force = "wind_axis", moment_reference_m = [0, 0, 0],
//! #                 constants = { CD = 0.0 } }   # optional: replace model constants by varID
//! # and mass properties from a DAVE-ML inertia file instead of the three dry_* keys:
//! # daveml_mass_file = "brick_inertia.dml"
//! ```
//!
//! [`load_vehicle`] reports every problem at once, each with the file, the key path and the
//! reason (e.g. `stage[0].engine[1].gimbal.max_pitch_deg: -1 must be ≥ 0`).

use std::path::Path;

use serde::Deserialize;

use super::aero::AeroModel;
use super::aero_file::load_aero_file;
use super::mass::{CylindricalTank, InertiaTensor, MassProperties};
use super::propulsion::{Engine, Gimbal, Rcs, RcsThruster};
use crate::config::{Collector, Issues, parse_toml};
use crate::math::Vec3;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleSpec {
    name: String,
    stage: Vec<StageSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct StageSpec {
    name: String,
    dry_mass_kg: Option<f64>,
    dry_cg_m: Option<[f64; 3]>,
    dry_inertia_kg_m2: Option<InertiaSpec>,
    daveml_mass_file: Option<String>,
    #[serde(default)]
    tank: Vec<TankSpec>,
    #[serde(default)]
    engine: Vec<EngineSpec>,
    rcs: Option<RcsSpec>,
    aero_file: Option<String>,
    daveml_aero: Option<DaveAeroSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct DaveAeroSpec {
    file: String,
    /// `wind_axis` or `body_axis` (see [`super::daveml::SideForceReading`]).
    side_force: String,
    /// Moment reference point in B relative to the body reference point (m).
    moment_reference_m: [f64; 3],
    /// Reference lengths `[roll, pitch, yaw]` (m) for axes the file does not define.
    #[serde(default)]
    reference_length_m: Option<[f64; 3]>,
    /// Model inputs fed by the stage's control surfaces (varIDs or names).
    #[serde(default)]
    surfaces: Vec<String>,
    /// Constants of the model to replace, by varID (e.g. `{ CD = 0.0 }`).
    #[serde(default)]
    constants: std::collections::BTreeMap<String, f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct InertiaSpec {
    ixx: f64,
    iyy: f64,
    izz: f64,
    #[serde(default)]
    ixy: f64,
    #[serde(default)]
    ixz: f64,
    #[serde(default)]
    iyz: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct TankSpec {
    name: String,
    aft_x_m: f64,
    length_m: f64,
    radius_m: f64,
    capacity_kg: f64,
    initial_kg: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct GimbalSpec {
    max_pitch_deg: f64,
    max_yaw_deg: f64,
    max_rate_deg_s: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct EngineSpec {
    name: String,
    tank: String,
    position_m: [f64; 3],
    thrust_vac_n: f64,
    isp_vac_s: f64,
    exit_area_m2: f64,
    throttle_range: [f64; 2],
    #[serde(default)]
    cant_deg: [f64; 2],
    gimbal: Option<GimbalSpec>,
    thrust_vac_vs_time: Option<CurveSpec>,
    isp_vac_vs_time: Option<CurveSpec>,
    isp_vac_vs_throttle: Option<CurveSpec>,
}

/// A 1-D curve `y(x)` as written: breakpoints, values and an explicit extrapolation policy.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveSpec {
    x: Vec<f64>,
    y: Vec<f64>,
    extrapolation: String,
}

fn curve(
    c: &mut Collector,
    key: &str,
    name: &str,
    spec: &Option<CurveSpec>,
) -> Option<crate::math::table::Table1> {
    use crate::math::table::{Axis, Extrapolation, Method, Table};
    let s = spec.as_ref()?;
    let ex = match s.extrapolation.as_str() {
        "clamp" => Extrapolation::Clamp,
        "linear" => Extrapolation::Linear,
        "error" => Extrapolation::Error,
        o => {
            c.push(
                format!("{key}.extrapolation"),
                format!("{o:?}: expected clamp, linear or error"),
            );
            return None;
        }
    };
    match Table::new_1d(
        Some(name),
        Axis::named("x", s.x.clone(), ex),
        s.y.clone(),
        Method::Linear,
    ) {
        Ok(t) => Some(t),
        Err(e) => {
            c.push(key, e.to_string());
            None
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RcsSpec {
    /// Tank of the same stage the thrusters draw from (optional).
    tank: Option<String>,
    thruster: Vec<ThrusterSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ThrusterSpec {
    name: String,
    position_m: [f64; 3],
    direction: [f64; 3],
    thrust_n: f64,
    isp_s: f64,
    min_impulse_bit_ns: f64,
}

/// A propellant tank with its initial load.
#[derive(Clone, Debug, PartialEq)]
pub struct TankState {
    /// Geometry and capacity.
    pub tank: CylindricalTank,
    /// Initial propellant mass (kg).
    pub initial_kg: f64,
}

/// An engine and the tank it draws from.
#[derive(Clone, Debug, PartialEq)]
pub struct FedEngine {
    /// The engine.
    pub engine: Engine,
    /// Index of the tank in the stage's `tanks`.
    pub tank: usize,
}

/// One stage of a vehicle.
#[derive(Clone, Debug, PartialEq)]
pub struct Stage {
    /// Name.
    pub name: String,
    /// Dry (structure) mass properties.
    pub dry: MassProperties,
    /// Tanks.
    pub tanks: Vec<TankState>,
    /// Engines.
    pub engines: Vec<FedEngine>,
    /// Reaction control, if any.
    pub rcs: Option<Rcs>,
    /// Aerodynamics, if any.
    pub aero: Option<AeroModel>,
}

impl Stage {
    /// Mass properties of the stage with propellant masses `prop_kg[i]` in its tanks.
    pub fn mass_properties(
        &self,
        prop_kg: &[f64],
    ) -> Result<MassProperties, super::mass::MassError> {
        let mut parts = vec![self.dry];
        for (t, &m) in self.tanks.iter().zip(prop_kg) {
            if m > 0.0 {
                parts.push(t.tank.propellant(m));
            }
        }
        MassProperties::composite(&parts)
    }
}

/// A vehicle: a stack of stages, bottom first.
#[derive(Clone, Debug, PartialEq)]
pub struct Vehicle {
    /// Name.
    pub name: String,
    /// Stages, bottom first.
    pub stages: Vec<Stage>,
}

fn vec3(v: [f64; 3]) -> Vec3<crate::math::frames::Body> {
    Vec3::new(v[0], v[1], v[2])
}

/// Loads and validates a vehicle file, reporting every problem at once.
pub fn load_vehicle(path: &Path) -> Result<Vehicle, Issues> {
    let mut c = Collector::new(path);
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            c.push("", format!("cannot read: {e}"));
            return c.finish(()).map(|()| unreachable_vehicle());
        }
    };
    let spec: VehicleSpec = parse_toml(path, &text)?;
    let base = path.parent().unwrap_or(Path::new("."));
    if spec.stage.is_empty() {
        c.push("stage", "a vehicle needs at least one stage");
    }
    // Names are vehicle-wide: they become signal names (e.g. `<tank>_mass_kg`).
    let mut seen: Vec<(&str, String)> = Vec::new();
    for (si, s) in spec.stage.iter().enumerate() {
        let names = std::iter::once((s.name.as_str(), format!("stage[{si}].name")))
            .chain(
                s.tank
                    .iter()
                    .enumerate()
                    .map(|(i, t)| (t.name.as_str(), format!("stage[{si}].tank[{i}].name"))),
            )
            .chain(
                s.engine
                    .iter()
                    .enumerate()
                    .map(|(i, e)| (e.name.as_str(), format!("stage[{si}].engine[{i}].name"))),
            );
        for (name, key) in names {
            if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
                c.push(
                    key,
                    format!("duplicate name {name:?} (first used at {first})"),
                );
            } else {
                seen.push((name, key));
            }
        }
    }
    let mut stages = Vec::new();
    for (si, s) in spec.stage.iter().enumerate() {
        let key = format!("stage[{si}]");
        if let Some(st) = build_stage(s, &key, base, &mut c) {
            stages.push(st);
        }
    }
    c.finish(Vehicle {
        name: spec.name,
        stages,
    })
}

/// Never called: `finish` on a collector holding an issue is always `Err`.
fn unreachable_vehicle() -> Vehicle {
    Vehicle {
        name: String::new(),
        stages: Vec::new(),
    }
}

fn build_stage(s: &StageSpec, key: &str, base: &Path, c: &mut Collector) -> Option<Stage> {
    let before = c.len();
    let dry = match (
        &s.dry_mass_kg,
        &s.dry_cg_m,
        &s.dry_inertia_kg_m2,
        &s.daveml_mass_file,
    ) {
        (Some(m), Some(cg), Some(i), None) => {
            let dry = MassProperties {
                mass_kg: *m,
                cg_b: vec3(*cg),
                inertia_cg: InertiaTensor::from_moments(i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz),
            };
            if let Err(e) = dry.validate(&format!("stage {}", s.name)) {
                let field = match e {
                    super::mass::MassError::Mass { .. } => "dry_mass_kg",
                    super::mass::MassError::NotFinite { field: "cg", .. } => "dry_cg_m",
                    _ => "dry_inertia_kg_m2",
                };
                c.push(format!("{key}.{field}"), e.to_string());
            }
            Some(dry)
        }
        (None, None, None, Some(f)) => match super::daveml::DaveModel::load(base.join(f))
            .and_then(|m| super::daveml::mass_properties(&m))
        {
            Ok(p) => Some(p),
            Err(e) => {
                c.push(format!("{key}.daveml_mass_file"), e.to_string());
                None
            }
        },
        _ => {
            c.push(
                key,
                "give either dry_mass_kg, dry_cg_m and dry_inertia_kg_m2, or daveml_mass_file",
            );
            None
        }
    };
    let mut tanks = Vec::new();
    for (ti, t) in s.tank.iter().enumerate() {
        let tk = format!("{key}.tank[{ti}]");
        c.finite(&format!("{tk}.aft_x_m"), t.aft_x_m);
        c.positive(&format!("{tk}.length_m"), t.length_m);
        c.positive(&format!("{tk}.radius_m"), t.radius_m);
        c.positive(&format!("{tk}.capacity_kg"), t.capacity_kg);
        let tank = CylindricalTank {
            name: t.name.clone(),
            aft_x_m: t.aft_x_m,
            length_m: t.length_m,
            radius_m: t.radius_m,
            capacity_kg: t.capacity_kg,
        };
        if !(t.initial_kg.is_finite() && t.initial_kg >= 0.0 && t.initial_kg <= t.capacity_kg) {
            c.push(
                format!("{tk}.initial_kg"),
                format!(
                    "{} must be within [0, capacity_kg = {}]",
                    t.initial_kg, t.capacity_kg
                ),
            );
        }
        tanks.push(TankState {
            tank,
            initial_kg: t.initial_kg,
        });
    }
    let mut engines = Vec::new();
    for (ei, e) in s.engine.iter().enumerate() {
        let ek = format!("{key}.engine[{ei}]");
        let tank = s.tank.iter().position(|t| t.name == e.tank);
        if tank.is_none() {
            c.push(
                format!("{ek}.tank"),
                format!("no tank named {:?} in this stage", e.tank),
            );
        }
        c.positive(&format!("{ek}.thrust_vac_n"), e.thrust_vac_n);
        c.positive(&format!("{ek}.isp_vac_s"), e.isp_vac_s);
        if !(e.exit_area_m2.is_finite() && e.exit_area_m2 >= 0.0) {
            c.push(
                format!("{ek}.exit_area_m2"),
                format!("{} must be finite and ≥ 0", e.exit_area_m2),
            );
        }
        let [lo, hi] = e.throttle_range;
        if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi >= lo && hi > 0.0) {
            c.push(
                format!("{ek}.throttle_range"),
                format!("[{lo}, {hi}] must satisfy 0 ≤ min ≤ max, max > 0"),
            );
        }
        for (k, v) in e.position_m.iter().enumerate() {
            c.finite(&format!("{ek}.position_m[{k}]"), *v);
        }
        for (k, v) in e.cant_deg.iter().enumerate() {
            c.finite(&format!("{ek}.cant_deg[{k}]"), *v);
        }
        if let Some(g) = &e.gimbal {
            for (name, v) in [
                ("max_pitch_deg", g.max_pitch_deg),
                ("max_yaw_deg", g.max_yaw_deg),
            ] {
                if !(v.is_finite() && v >= 0.0) {
                    c.push(
                        format!("{ek}.gimbal.{name}"),
                        format!("{v} must be finite and ≥ 0"),
                    );
                }
            }
            c.positive(&format!("{ek}.gimbal.max_rate_deg_s"), g.max_rate_deg_s);
        }
        let thrust_vac_vs_time = curve(
            c,
            &format!("{ek}.thrust_vac_vs_time"),
            &format!("{} thrust_vac_N(burn_time_s)", e.name),
            &e.thrust_vac_vs_time,
        );
        let isp_vac_vs_time = curve(
            c,
            &format!("{ek}.isp_vac_vs_time"),
            &format!("{} isp_vac_s(burn_time_s)", e.name),
            &e.isp_vac_vs_time,
        );
        let isp_vac_vs_throttle = curve(
            c,
            &format!("{ek}.isp_vac_vs_throttle"),
            &format!("{} isp_vac_s(throttle)", e.name),
            &e.isp_vac_vs_throttle,
        );
        if e.isp_vac_vs_time.is_some() && e.isp_vac_vs_throttle.is_some() {
            c.push(
                ek.clone(),
                "give isp_vac_vs_time or isp_vac_vs_throttle, not both",
            );
        }
        let engine = Engine {
            name: e.name.clone(),
            position_b: vec3(e.position_m),
            cant_rad: [e.cant_deg[0].to_radians(), e.cant_deg[1].to_radians()],
            thrust_vac_n: e.thrust_vac_n,
            isp_vac_s: e.isp_vac_s,
            exit_area_m2: e.exit_area_m2,
            throttle_range: e.throttle_range,
            gimbal: e.gimbal.as_ref().map(|g| Gimbal {
                max_pitch_rad: g.max_pitch_deg.to_radians(),
                max_yaw_rad: g.max_yaw_deg.to_radians(),
                max_rate_rad_s: g.max_rate_deg_s.to_radians(),
            }),
            thrust_vac_vs_time,
            isp_vac_vs_time,
            isp_vac_vs_throttle,
        };
        // Field checks above name each key; validate() is the component's own check of the
        // same rules, kept as a guard so the two cannot drift apart silently.
        let field_errors = c.len();
        if let Err(err) = engine.validate()
            && field_errors == before
        {
            c.push(ek.clone(), err.to_string());
        }
        if let Some(t) = tank {
            engines.push(FedEngine { engine, tank: t });
        }
    }
    if let Some(r) = &s.rcs {
        for (ti, t) in r.thruster.iter().enumerate() {
            let rk = format!("{key}.rcs.thruster[{ti}]");
            c.positive(&format!("{rk}.thrust_n"), t.thrust_n);
            c.positive(&format!("{rk}.isp_s"), t.isp_s);
            if !(t.min_impulse_bit_ns.is_finite() && t.min_impulse_bit_ns >= 0.0) {
                c.push(
                    format!("{rk}.min_impulse_bit_ns"),
                    format!("{} must be finite and ≥ 0", t.min_impulse_bit_ns),
                );
            }
            let n = (t.direction.iter().map(|x| x * x).sum::<f64>()).sqrt();
            if (n - 1.0).abs().is_nan() || (n - 1.0).abs() >= super::propulsion::DIRECTION_NORM_TOL
            {
                c.push(
                    format!("{rk}.direction"),
                    format!("|direction| = {n} must be 1"),
                );
            }
            for (k, v) in t.position_m.iter().enumerate() {
                c.finite(&format!("{rk}.position_m[{k}]"), *v);
            }
        }
    }
    let rcs_tank = s
        .rcs
        .as_ref()
        .and_then(|r| r.tank.as_ref())
        .and_then(|name| {
            let t = s.tank.iter().position(|t| &t.name == name);
            if t.is_none() {
                c.push(
                    format!("{key}.rcs.tank"),
                    format!("no tank named {name:?} in this stage"),
                );
            }
            t
        });
    let rcs = s.rcs.as_ref().map(|r| Rcs {
        tank: rcs_tank,
        thrusters: r
            .thruster
            .iter()
            .map(|t| RcsThruster {
                name: t.name.clone(),
                position_b: vec3(t.position_m),
                direction_b: vec3(t.direction),
                thrust_n: t.thrust_n,
                isp_s: t.isp_s,
                min_impulse_bit_ns: t.min_impulse_bit_ns,
            })
            .collect(),
    });
    if let Some(r) = &rcs
        && let Err(e) = r.validate()
        && c.len() == before
    {
        c.push(format!("{key}.rcs"), e.to_string());
    }
    let aero = match (&s.aero_file, &s.daveml_aero) {
        (None, None) => None,
        (Some(f), None) => match load_aero_file(&base.join(f)) {
            Ok(db) => Some(AeroModel::BuildUp(db)),
            Err(issues) => {
                c.push(format!("{key}.aero_file"), format!("{f}: see below"));
                c.extend(issues);
                None
            }
        },
        (None, Some(d)) => build_daveml_aero(d, base, &format!("{key}.daveml_aero"), c),
        (Some(_), Some(_)) => {
            c.push(key, "give aero_file or daveml_aero, not both");
            None
        }
    };
    if c.len() > before {
        return None;
    }
    Some(Stage {
        name: s.name.clone(),
        dry: dry?,
        tanks,
        engines,
        rcs,
        aero,
    })
}

fn build_daveml_aero(
    d: &DaveAeroSpec,
    base: &Path,
    key: &str,
    c: &mut Collector,
) -> Option<AeroModel> {
    use super::daveml::{DaveAero, DaveAeroConfig, DaveModel, SideForceReading};
    let side_force = match d.side_force.as_str() {
        "wind_axis" => SideForceReading::WindAxis,
        "body_axis" => SideForceReading::BodyAxis,
        other => {
            c.push(
                format!("{key}.side_force"),
                format!("unknown reading {other:?}; expected wind_axis or body_axis"),
            );
            return None;
        }
    };
    let config = DaveAeroConfig {
        surfaces: d.surfaces.clone(),
        moment_reference_b: vec3(d.moment_reference_m),
        reference_length_m: d.reference_length_m.map_or([None; 3], |l| l.map(Some)),
        side_force,
    };
    let loaded = DaveModel::load(base.join(&d.file)).and_then(|mut m| {
        for (k, v) in &d.constants {
            m.set_constant(k, *v)?;
        }
        DaveAero::new(m, &config)
    });
    match loaded {
        Ok(a) => Some(AeroModel::DaveMl(Box::new(a))),
        Err(e) => {
            c.push(format!("{key}.file"), e.to_string());
            None
        }
    }
}
