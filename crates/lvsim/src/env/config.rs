//! The `[environment]` section of case files: choosing each environment component by name.
//!
//! ```toml
//! [environment]
//! planet = "wgs84"                      # wgs84 | sphere (then sphere_radius_m) | custom
//! # custom_planet = { name = "Mars", equatorial_radius_m = 3396190.0, flattening = 0.005886,
//! #                   mu_m3_s2 = 4.282837e13, rotation_rate_rad_s = 7.088218e-5, j = [1.96045e-3, 0.0, 0.0] }
//! earth_rotation = { epoch = "2025-06-01T12:00:00 UTC", dut1_s = 0.0 }
//! # or, for check cases: earth_rotation = { alpha0_deg = 0.0, rate_rad_s = 7.292115e-5 }
//! start_epoch = "2025-06-01T12:00:00 UTC"   # needed with the linear rotation model
//! altitude_reference = "ellipsoid"      # ellipsoid | geoid (needs geoid_file)
//! gravity = { model = "j2" }            # point_mass | j2 | j2j3j4 | spherical_harmonics
//! # gravity = { model = "j2", gradient_torque = true }   # + the 6-DOF gravity-gradient torque
//! #                                                     # 3μ/r⁵ r_B × (I r_B) (default off)
//! # gravity = { model = "spherical_harmonics", file = "../data/gravity/EGM96low.cof", degree = 8, order = 8 }
//! atmosphere = { model = "us76", out_of_range = "error" }
//! # atmosphere = { model = "nrlmsise00", f107 = 150.0, f107a = 150.0, ap = 4.0, out_of_range = "error" }
//! # atmosphere = { model = "exponential", rho0_kg_m3 = 1.225, scale_height_m = 7200.0, temperature_K = 288.15 }
//! # atmosphere = { model = "table", file = "atmosphere.csv", out_of_range = "error" }
//! [[environment.wind]]
//! model = "log_boundary_layer"          # constant | log_boundary_layer | power_law | table | gust
//! speed_ref_m_s = 10.0
//! height_ref_m = 10.0
//! roughness_m = 0.03
//! direction_from_deg = 270.0
//!
//! [environment.turbulence]              # optional: Dryden, stepped by the simulator per step
//! model = "dryden"
//! form = "mil-f-8785c"                  # mil-f-8785c | mil-hdbk-1797
//! intensity = "moderate"                # light | moderate | severe
//! seed = 42
//! ```
//!
//! Every key is required unless the comment above says otherwise; unknown keys are errors;
//! every problem is reported with the file and the key.

use std::path::Path;

use serde::Deserialize;

use super::atmosphere::{
    AtmosphereModel, ExponentialAtmosphere, GeomagneticActivity, Isa, Nrlmsise00, OutOfRange,
    SpaceWeather, TabulatedAtmosphere, Us76,
};
use super::environment::{AltitudeReference, Environment};
use super::gravity::{Egm96Geoid, GravityField, parse_cof_file};
use super::wind::{
    ConstantWind, DiscreteGust, Extrapolation, GustCoordinate, GustShape, LogBoundaryLayer,
    PowerLawProfile, TabulatedProfile, WindComponent, WindField,
};
use crate::config::Collector;
use crate::math::Vec3;
use crate::time::{EarthRotation, Epoch};
use crate::world::Planet;
use crate::world::ellipsoid::Ellipsoid;

/// `[environment]` as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentSpec {
    /// `wgs84` or `sphere`.
    pub planet: String,
    /// Sphere radius (m) with `planet = "sphere"`.
    pub sphere_radius_m: Option<f64>,
    /// A user-defined body with `planet = "custom"`.
    pub custom_planet: Option<CustomPlanetSpec>,
    /// Earth rotation model.
    pub earth_rotation: RotationSpec,
    /// Start epoch (required with the linear rotation model; the epoch model's own epoch
    /// otherwise and must then be absent).
    pub start_epoch: Option<String>,
    /// `ellipsoid` or `geoid`.
    pub altitude_reference: String,
    /// EGM96 `.cof` file for `altitude_reference = "geoid"`.
    pub geoid_file: Option<String>,
    /// Gravity model.
    pub gravity: GravitySpec,
    /// Atmosphere model.
    pub atmosphere: AtmosphereSpec,
    /// Wind components (summed); none means calm.
    #[serde(default)]
    pub wind: Vec<WindSpec>,
    /// Dryden turbulence, stepped by the simulator.
    pub turbulence: Option<TurbulenceSpec>,
}

/// `[environment.turbulence]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TurbulenceSpec {
    /// `dryden`.
    pub model: String,
    /// `mil-f-8785c` or `mil-hdbk-1797`.
    pub form: String,
    /// `light`, `moderate` or `severe`.
    pub intensity: String,
    /// Random seed.
    pub seed: u64,
}

/// A user-defined planet (all SI).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CustomPlanetSpec {
    /// Name.
    pub name: String,
    /// Equatorial radius a (m).
    pub equatorial_radius_m: f64,
    /// Flattening f (0 ≤ f < 1).
    pub flattening: f64,
    /// GM (m³/s²).
    pub mu_m3_s2: f64,
    /// Rotation rate (rad/s).
    pub rotation_rate_rad_s: f64,
    /// Unnormalized zonal harmonics [J2, J3, J4].
    pub j: [f64; 3],
}

/// Earth rotation, eq. 6a.
#[derive(Debug, Clone, Deserialize)]
#[serde(untagged, deny_unknown_fields)]
pub enum RotationSpec {
    /// From an epoch (IAU 2000 ERA).
    Epoch {
        /// Epoch with time scale, e.g. `"2025-06-01T12:00:00 UTC"`.
        epoch: String,
        /// UT1 − UTC (s), |DUT1| < 0.9.
        dut1_s: f64,
    },
    /// α_E = α0 + rate · t.
    Linear {
        /// α0 (deg).
        alpha0_deg: f64,
        /// Rate (rad/s).
        rate_rad_s: f64,
    },
}

/// Gravity model.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravitySpec {
    /// Model name.
    pub model: String,
    /// `.cof` file (spherical harmonics).
    pub file: Option<String>,
    /// Degree (spherical harmonics).
    pub degree: Option<usize>,
    /// Order (spherical harmonics).
    pub order: Option<usize>,
    /// The 6-DOF gravity-gradient torque of the central term (default off).
    #[serde(default)]
    pub gradient_torque: bool,
}

/// Atmosphere model.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AtmosphereSpec {
    /// Model name: us76, isa, nrlmsise00, exponential, table.
    pub model: String,
    /// `error` or `clamp` (us76, isa, nrlmsise00, table).
    pub out_of_range: Option<String>,
    /// NRLMSISE-00: F10.7 of the previous day (sfu).
    pub f107: Option<f64>,
    /// NRLMSISE-00: 81-day mean F10.7 (sfu).
    pub f107a: Option<f64>,
    /// NRLMSISE-00: daily Ap.
    pub ap: Option<f64>,
    /// Exponential: ρ0 (kg/m³).
    pub rho0_kg_m3: Option<f64>,
    /// Exponential: scale height (m).
    pub scale_height_m: Option<f64>,
    /// Exponential: temperature (K).
    #[serde(rename = "temperature_K")]
    pub temperature_k: Option<f64>,
    /// Table: CSV file.
    pub file: Option<String>,
}

/// One wind component.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSpec {
    /// constant | log_boundary_layer | power_law | table | gust.
    pub model: String,
    /// constant: speed (m/s).
    pub speed_m_s: Option<f64>,
    /// constant, log_boundary_layer, power_law: direction the wind blows from (deg from north).
    pub direction_from_deg: Option<f64>,
    /// log_boundary_layer, power_law: reference speed (m/s).
    pub speed_ref_m_s: Option<f64>,
    /// log_boundary_layer, power_law: reference height (m).
    pub height_ref_m: Option<f64>,
    /// log_boundary_layer: roughness length z0 (m).
    pub roughness_m: Option<f64>,
    /// power_law: exponent.
    pub exponent: Option<f64>,
    /// table: CSV file.
    pub file: Option<String>,
    /// table: scale factor (the paper's Fig. 9 sweeps −5…5).
    pub scale: Option<f64>,
    /// table: `clamp`, `linear` or `error`.
    pub extrapolation: Option<String>,
    /// gust: amplitude in NED (m/s).
    pub amplitude_ned_m_s: Option<[f64; 3]>,
    /// gust: onset time (s).
    pub start_s: Option<f64>,
    /// gust: length d_m (s).
    pub length_s: Option<f64>,
    /// gust: `hold` or `pulse`.
    pub shape: Option<String>,
}

fn need<T: Copy>(c: &mut Collector, key: &str, v: Option<T>) -> Option<T> {
    if v.is_none() {
        c.push(key, "required for this model");
    }
    v
}

fn policy(c: &mut Collector, key: &str, v: &Option<String>) -> Option<OutOfRange> {
    match v.as_deref() {
        Some("error") => Some(OutOfRange::Error),
        Some("clamp") => Some(OutOfRange::Clamp),
        Some(other) => {
            c.push(
                key,
                format!("unknown policy {other:?}; expected error or clamp"),
            );
            None
        }
        None => {
            c.push(key, "required: error or clamp");
            None
        }
    }
}

fn parse_epoch(c: &mut Collector, key: &str, s: &str) -> Option<Epoch> {
    match s.parse::<Epoch>() {
        Ok(e) => Some(e),
        Err(e) => {
            c.push(key, format!("cannot parse epoch {s:?}: {e}"));
            None
        }
    }
}

impl EnvironmentSpec {
    /// Builds the environment; paths are relative to `base_dir`; problems go to `c` under
    /// `prefix` (e.g. `"environment"`).
    pub fn build(&self, base_dir: &Path, prefix: &str, c: &mut Collector) -> Option<Environment> {
        let before = c.len();
        let k = |s: &str| format!("{prefix}.{s}");
        let planet = match self.planet.as_str() {
            "wgs84" => {
                if self.sphere_radius_m.is_some() {
                    c.push(k("sphere_radius_m"), "only with planet = \"sphere\"");
                }
                Some(Planet::WGS84)
            }
            "sphere" => need(c, &k("sphere_radius_m"), self.sphere_radius_m).map(|r| {
                c.positive(&k("sphere_radius_m"), r);
                Planet::sphere(r)
            }),
            "custom" => match &self.custom_planet {
                None => {
                    c.push(k("custom_planet"), "required with planet = \"custom\"");
                    None
                }
                Some(p) => {
                    c.positive(
                        &k("custom_planet.equatorial_radius_m"),
                        p.equatorial_radius_m,
                    );
                    c.positive(&k("custom_planet.mu_m3_s2"), p.mu_m3_s2);
                    c.finite(
                        &k("custom_planet.rotation_rate_rad_s"),
                        p.rotation_rate_rad_s,
                    );
                    if !(p.flattening.is_finite() && (0.0..1.0).contains(&p.flattening)) {
                        c.push(
                            k("custom_planet.flattening"),
                            format!("{} must be within [0, 1)", p.flattening),
                        );
                    }
                    for (i, j) in p.j.iter().enumerate() {
                        c.finite(&format!("{prefix}.custom_planet.j[{i}]"), *j);
                    }
                    Some(Planet {
                        name: std::borrow::Cow::Owned(p.name.clone()),
                        equatorial_radius_m: p.equatorial_radius_m,
                        flattening: p.flattening,
                        mu_m3_s2: p.mu_m3_s2,
                        rotation_rate_rad_s: p.rotation_rate_rad_s,
                        j: p.j,
                    })
                }
            },
            other => {
                c.push(
                    k("planet"),
                    format!("unknown planet {other:?}; expected wgs84, sphere or custom"),
                );
                None
            }
        };
        if self.planet != "custom" && self.custom_planet.is_some() {
            c.push(k("custom_planet"), "only with planet = \"custom\"");
        }
        let (rotation, start_epoch) = match &self.earth_rotation {
            RotationSpec::Epoch { epoch, dut1_s } => {
                if self.start_epoch.is_some() {
                    c.push(
                        k("start_epoch"),
                        "the epoch rotation model's epoch is the start epoch; remove start_epoch",
                    );
                }
                let e = parse_epoch(c, &k("earth_rotation.epoch"), epoch);
                let r = e.and_then(|e| match EarthRotation::from_epoch(e, *dut1_s) {
                    Ok(r) => Some(r),
                    Err(err) => {
                        c.push(k("earth_rotation.dut1_s"), err.to_string());
                        None
                    }
                });
                (r, e)
            }
            RotationSpec::Linear {
                alpha0_deg,
                rate_rad_s,
            } => {
                let r = match EarthRotation::linear(alpha0_deg.to_radians(), *rate_rad_s) {
                    Ok(r) => Some(r),
                    Err(err) => {
                        c.push(k("earth_rotation"), err.to_string());
                        None
                    }
                };
                let e = match &self.start_epoch {
                    Some(s) => parse_epoch(c, &k("start_epoch"), s),
                    None => {
                        c.push(k("start_epoch"), "required with the linear rotation model");
                        None
                    }
                };
                (r, e)
            }
        };
        let gravity = planet.as_ref().and_then(|p| {
            let file = self.gravity.file.as_ref().map(|f| base_dir.join(f));
            match GravityField::from_name(
                &self.gravity.model,
                p,
                file.as_deref(),
                self.gravity.degree,
                self.gravity.order,
            ) {
                Ok(g) => Some(g),
                Err(e) => {
                    c.push(k("gravity"), e.to_string());
                    None
                }
            }
        });
        let altitude_reference = match (self.altitude_reference.as_str(), &self.geoid_file) {
            ("ellipsoid", None) => Some(AltitudeReference::Ellipsoid),
            ("geoid", Some(f)) => match parse_cof_file(&base_dir.join(f)).and_then(|co| {
                let d = co.max_degree();
                Egm96Geoid::new(&co, d)
            }) {
                Ok(g) => Some(AltitudeReference::Geoid(Box::new(g))),
                Err(e) => {
                    c.push(k("geoid_file"), e.to_string());
                    None
                }
            },
            ("geoid", None) => {
                c.push(
                    k("geoid_file"),
                    "required with altitude_reference = \"geoid\"",
                );
                None
            }
            ("ellipsoid", Some(_)) => {
                c.push(k("geoid_file"), "only with altitude_reference = \"geoid\"");
                None
            }
            (other, _) => {
                c.push(
                    k("altitude_reference"),
                    format!("unknown reference {other:?}; expected ellipsoid or geoid"),
                );
                None
            }
        };
        let atmosphere = self.build_atmosphere(base_dir, &k("atmosphere"), c);
        let mut components = Vec::new();
        for (i, w) in self.wind.iter().enumerate() {
            if let Some(comp) = build_wind(w, base_dir, &format!("{prefix}.wind[{i}]"), c) {
                components.push(comp);
            }
        }
        let turbulence = self.turbulence.as_ref().and_then(|t| {
            use crate::env::wind::{DrydenForm, DrydenParams, TurbulenceIntensity};
            if t.model != "dryden" {
                c.push(
                    k("turbulence.model"),
                    format!("{:?}: expected dryden", t.model),
                );
            }
            let form = match t.form.as_str() {
                "mil-f-8785c" => Some(DrydenForm::MilF8785C),
                "mil-hdbk-1797" => Some(DrydenForm::MilHdbk1797),
                o => {
                    c.push(
                        k("turbulence.form"),
                        format!("{o:?}: expected mil-f-8785c or mil-hdbk-1797"),
                    );
                    None
                }
            };
            let intensity = match TurbulenceIntensity::from_name(&t.intensity) {
                Ok(i) => Some(i),
                Err(e) => {
                    c.push(k("turbulence.intensity"), e.to_string());
                    None
                }
            };
            Some((DrydenParams::new(form?, intensity?), t.seed))
        });
        if c.len() > before {
            return None;
        }
        let planet = planet?;
        Some(Environment {
            ellipsoid: Ellipsoid::of(&planet),
            planet,
            rotation: rotation?,
            start_epoch: start_epoch?,
            gravity: gravity?,
            atmosphere: atmosphere?,
            altitude_reference: altitude_reference?,
            wind: WindField::new(components),
            turbulence,
            gravity_gradient_torque: self.gravity.gradient_torque,
        })
    }

    fn build_atmosphere(
        &self,
        base_dir: &Path,
        key: &str,
        c: &mut Collector,
    ) -> Option<AtmosphereModel> {
        let a = &self.atmosphere;
        let pk = format!("{key}.out_of_range");
        match a.model.as_str() {
            "us76" => policy(c, &pk, &a.out_of_range).map(|p| AtmosphereModel::Us76(Us76::new(p))),
            "isa" => policy(c, &pk, &a.out_of_range).map(|p| AtmosphereModel::Isa(Isa::new(p))),
            "nrlmsise00" => {
                let p = policy(c, &pk, &a.out_of_range);
                let f = need(c, &format!("{key}.f107"), a.f107);
                let fa = need(c, &format!("{key}.f107a"), a.f107a);
                let ap = need(c, &format!("{key}.ap"), a.ap);
                match (p, f, fa, ap) {
                    (Some(p), Some(f), Some(fa), Some(ap)) => {
                        let w = SpaceWeather {
                            f107_previous_day: f,
                            f107_81day_average: fa,
                            ap: GeomagneticActivity::Daily { ap },
                        };
                        match Nrlmsise00::new(w, p) {
                            Ok(m) => Some(AtmosphereModel::Nrlmsise00(m)),
                            Err(e) => {
                                c.push(key, e.to_string());
                                None
                            }
                        }
                    }
                    _ => None,
                }
            }
            "exponential" => {
                let r0 = need(c, &format!("{key}.rho0_kg_m3"), a.rho0_kg_m3);
                let h = need(c, &format!("{key}.scale_height_m"), a.scale_height_m);
                let t = need(c, &format!("{key}.temperature_K"), a.temperature_k);
                match (r0, h, t) {
                    (Some(r0), Some(h), Some(t)) => match ExponentialAtmosphere::new(r0, h, t) {
                        Ok(m) => Some(AtmosphereModel::Exponential(m)),
                        Err(e) => {
                            c.push(key, e.to_string());
                            None
                        }
                    },
                    _ => None,
                }
            }
            "table" => {
                let p = policy(c, &pk, &a.out_of_range);
                let f = a.file.clone();
                if f.is_none() {
                    c.push(format!("{key}.file"), "required for the table model");
                }
                match (p, f) {
                    (Some(p), Some(f)) => {
                        match TabulatedAtmosphere::from_csv_path(base_dir.join(&f), p) {
                            Ok(m) => Some(AtmosphereModel::Tabulated(m)),
                            Err(e) => {
                                c.push(format!("{key}.file"), e.to_string());
                                None
                            }
                        }
                    }
                    _ => None,
                }
            }
            other => {
                c.push(format!("{key}.model"), format!("unknown atmosphere {other:?}; expected us76, isa, nrlmsise00, exponential or table"));
                None
            }
        }
    }
}

fn build_wind(
    w: &WindSpec,
    base_dir: &Path,
    key: &str,
    c: &mut Collector,
) -> Option<WindComponent> {
    let f = |s: &str| format!("{key}.{s}");
    let res = match w.model.as_str() {
        "constant" => {
            let s = need(c, &f("speed_m_s"), w.speed_m_s);
            let d = need(c, &f("direction_from_deg"), w.direction_from_deg);
            s.zip(d)
                .map(|(s, d)| ConstantWind::from_speed_direction(s, d).map(WindComponent::Constant))
        }
        "log_boundary_layer" => {
            let v = need(c, &f("speed_ref_m_s"), w.speed_ref_m_s);
            let h = need(c, &f("height_ref_m"), w.height_ref_m);
            let z = need(c, &f("roughness_m"), w.roughness_m);
            let d = need(c, &f("direction_from_deg"), w.direction_from_deg);
            match (v, h, z, d) {
                (Some(v), Some(h), Some(z), Some(d)) => {
                    Some(LogBoundaryLayer::new(v, h, z, d).map(WindComponent::LogBoundaryLayer))
                }
                _ => None,
            }
        }
        "power_law" => {
            let v = need(c, &f("speed_ref_m_s"), w.speed_ref_m_s);
            let h = need(c, &f("height_ref_m"), w.height_ref_m);
            let a = need(c, &f("exponent"), w.exponent);
            let d = need(c, &f("direction_from_deg"), w.direction_from_deg);
            match (v, h, a, d) {
                (Some(v), Some(h), Some(a), Some(d)) => {
                    Some(PowerLawProfile::new(v, h, a, d).map(WindComponent::PowerLaw))
                }
                _ => None,
            }
        }
        "table" => {
            let scale = need(c, &f("scale"), w.scale);
            let ex = match w.extrapolation.as_deref() {
                Some("clamp") => Some(Extrapolation::Clamp),
                Some("linear") => Some(Extrapolation::Linear),
                Some("error") => Some(Extrapolation::Error),
                Some(o) => {
                    c.push(
                        f("extrapolation"),
                        format!("unknown policy {o:?}; expected clamp, linear or error"),
                    );
                    None
                }
                None => {
                    c.push(f("extrapolation"), "required: clamp, linear or error");
                    None
                }
            };
            if w.file.is_none() {
                c.push(f("file"), "required for the table model");
            }
            match (&w.file, ex, scale) {
                (Some(file), Some(ex), Some(k)) => Some(
                    TabulatedProfile::from_csv_path(base_dir.join(file), ex, k)
                        .map(|t| WindComponent::Tabulated(Box::new(t))),
                ),
                _ => None,
            }
        }
        "gust" => {
            let a = need(c, &f("amplitude_ned_m_s"), w.amplitude_ned_m_s);
            let s = need(c, &f("start_s"), w.start_s);
            let l = need(c, &f("length_s"), w.length_s);
            let shape = match w.shape.as_deref() {
                Some("hold") => Some(GustShape::Hold),
                Some("pulse") => Some(GustShape::Pulse),
                Some(o) => {
                    c.push(
                        f("shape"),
                        format!("unknown shape {o:?}; expected hold or pulse"),
                    );
                    None
                }
                None => {
                    c.push(f("shape"), "required: hold or pulse");
                    None
                }
            };
            match (a, s, l, shape) {
                (Some(a), Some(s), Some(l), Some(shape)) => Some(
                    DiscreteGust::new(
                        Vec3::new(a[0], a[1], a[2]),
                        GustCoordinate::Time {
                            start_s: s,
                            length_s: l,
                        },
                        shape,
                    )
                    .map(WindComponent::Gust),
                ),
                _ => None,
            }
        }
        other => {
            c.push(f("model"), format!("unknown wind model {other:?}; expected constant, log_boundary_layer, power_law, table or gust"));
            None
        }
    };
    match res {
        Some(Ok(w)) => Some(w),
        Some(Err(e)) => {
            c.push(key, e.to_string());
            None
        }
        None => None,
    }
}

/// A file with an `[environment]` section (other sections are not allowed here).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentFile {
    environment: EnvironmentSpec,
}

/// Loads a TOML file whose only section is `[environment]`; paths relative to it.
pub fn load_environment_file(path: &Path) -> Result<Environment, crate::config::Issues> {
    let mut c = Collector::new(path);
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => {
            c.push("", format!("cannot read: {e}"));
            return Err(crate::config::Issues(vec![crate::config::Issue {
                file: path.to_path_buf(),
                key: String::new(),
                message: format!("cannot read: {e}"),
            }]));
        }
    };
    let spec: EnvironmentFile = crate::config::parse_toml(path, &text)?;
    let base = path.parent().unwrap_or(Path::new("."));
    match spec.environment.build(base, "environment", &mut c) {
        Some(env) => c.finish(env),
        None => Err(crate::config::Issues(if c.is_empty() {
            vec![crate::config::Issue {
                file: path.to_path_buf(),
                key: "environment".into(),
                message: "could not be built".into(),
            }]
        } else {
            c.finish(()).err().map(|i| i.0).unwrap_or_default()
        })),
    }
}
