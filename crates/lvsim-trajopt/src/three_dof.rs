//! The library's 3-DOF model as a phase of an optimal control problem.
//!
//! [`ThreeDofPhase`] wraps `lvsim::sim::dynamics::ThreeDof` — the very function the simulator
//! integrates — and maps the optimizer's control vector onto its [`Controls`]: aerodynamic
//! angles (α, β, bank μ) or a 3-2-1 attitude relative to NED (pitch, yaw, roll: regular at
//! vertical lift-off), throttle and gimbal angles; everything not optimized is held at the
//! phase's fixed controls. Its states are the simulator's: `r_E` (m), `v_N` (m/s) and the
//! burning tank's propellant (kg), or the same state in other coordinates ([`StateForm`]:
//! geodetic position and flight-path angles, or ECI position and inertial velocity).
//!
//! Path-constraint and endpoint quantities ([`Quantity`]) are computed from the model's own
//! evaluation (altitude, Mach, dynamic pressure, load factor, heat flux …) or from the state
//! (geodetic position, flight-path angles, orbital elements in the Earth-centred inertial frame
//! of the environment's Earth rotation), all generic over the scalar.

use std::sync::Arc;

use lvsim::kinematics::angles::FlightPathAngles;
use lvsim::kinematics::attitude::EulerAngles;
use lvsim::kinematics::position::{EcefState, EciState, earth_rate_cross, geodetic_rates};
use lvsim::kinematics::rates::omega_ni_ned;
use lvsim::math::frames::{Ecef, Eci, Ned};
use lvsim::math::{Scalar, Vec3};
use lvsim::sim::dynamics::{Controls, Evaluation, ThreeDof};
use lvsim::vehicle::propulsion::G0;
use lvsim::world::ellipsoid::GeodeticPosition;
use nalgebra::SVector;

use crate::endpoint::EndpointFunction;
use crate::model::{Dims, ModelError, PhaseModel};

/// A control the optimizer varies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ControlVar {
    /// Angle of attack α (rad).
    Alpha,
    /// Sideslip β (rad).
    Beta,
    /// Bank μ (rad).
    Bank,
    /// Throttle (fraction).
    Throttle,
    /// Pitch Θ of the 3-2-1 attitude relative to NED (rad).
    Pitch,
    /// Yaw Ψ (rad).
    Yaw,
    /// Roll Φ (rad).
    Roll,
    /// Gimbal pitch angle (rad).
    GimbalPitch,
    /// Gimbal yaw angle (rad).
    GimbalYaw,
    /// Component `i` (0, 1, 2 = x, y, z) of the commanded thrust axis in ECI
    /// ([`Controls::thrust_axis_i`], normalized by the model; all three must be given, with
    /// the path constraint `thrust_axis_norm = 1` to remove the free length).
    ThrustAxis(usize),
}

impl ControlVar {
    /// Parses a control name as written in problem files.
    pub fn parse(s: &str) -> Option<(Self, bool)> {
        // (variable, given in degrees)
        Some(match s {
            "alpha_deg" => (Self::Alpha, true),
            "alpha_rad" => (Self::Alpha, false),
            "beta_deg" => (Self::Beta, true),
            "beta_rad" => (Self::Beta, false),
            "bank_deg" | "mu_deg" => (Self::Bank, true),
            "bank_rad" | "mu_rad" => (Self::Bank, false),
            "throttle" => (Self::Throttle, false),
            "pitch_deg" => (Self::Pitch, true),
            "pitch_rad" => (Self::Pitch, false),
            "yaw_deg" => (Self::Yaw, true),
            "yaw_rad" => (Self::Yaw, false),
            "roll_deg" => (Self::Roll, true),
            "roll_rad" => (Self::Roll, false),
            "gimbal_pitch_deg" => (Self::GimbalPitch, true),
            "gimbal_yaw_deg" => (Self::GimbalYaw, true),
            "thrust_axis_x_eci" => (Self::ThrustAxis(0), false),
            "thrust_axis_y_eci" => (Self::ThrustAxis(1), false),
            "thrust_axis_z_eci" => (Self::ThrustAxis(2), false),
            _ => return None,
        })
    }
    /// Name in SI (rad) units.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Alpha => "alpha_rad",
            Self::Beta => "beta_rad",
            Self::Bank => "bank_rad",
            Self::Throttle => "throttle",
            Self::Pitch => "pitch_rad",
            Self::Yaw => "yaw_rad",
            Self::Roll => "roll_rad",
            Self::GimbalPitch => "gimbal_pitch_rad",
            Self::GimbalYaw => "gimbal_yaw_rad",
            Self::ThrustAxis(0) => "thrust_axis_x_eci",
            Self::ThrustAxis(1) => "thrust_axis_y_eci",
            Self::ThrustAxis(_) => "thrust_axis_z_eci",
        }
    }
    /// Writes `value` into the controls (or into `[roll, pitch, yaw]` for attitude angles).
    pub fn set<S: Scalar>(&self, c: &mut Controls<S>, euler: &mut [S; 3], value: S) {
        match self {
            Self::Alpha => c.alpha = value,
            Self::Beta => c.beta = value,
            Self::Bank => c.mu = value,
            Self::Throttle => c.throttle = value,
            Self::Roll => euler[0] = value,
            Self::Pitch => euler[1] = value,
            Self::Yaw => euler[2] = value,
            Self::GimbalPitch => c.gimbal[0] = value,
            Self::GimbalYaw => c.gimbal[1] = value,
            Self::ThrustAxis(i) => {
                let z = S::c(0.0);
                let a = c.thrust_axis_i.unwrap_or_else(|| Vec3::new(z, z, z));
                let mut v = [a.x(), a.y(), a.z()];
                if let Some(vi) = v.get_mut(*i) {
                    *vi = value;
                }
                c.thrust_axis_i = Some(Vec3::new(v[0], v[1], v[2]));
            }
        }
    }
    fn is_euler(&self) -> bool {
        matches!(self, Self::Pitch | Self::Yaw | Self::Roll)
    }
}

/// A scalar quantity of the vehicle's state and evaluation (path constraints, boundary
/// conditions, objectives). All SI; angles in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Quantity {
    /// Altitude used by atmosphere and wind (m).
    Altitude,
    /// Geodetic latitude (rad).
    Latitude,
    /// Longitude (rad).
    Longitude,
    /// Earth-relative speed (m/s).
    Speed,
    /// Earth-relative flight-path angle γ (rad).
    FlightPathAngle,
    /// Earth-relative heading χ (rad, from north).
    Heading,
    /// Total mass (kg).
    Mass,
    /// Propellant of the burning tank (kg).
    Propellant,
    /// Distance from the Earth's centre (m).
    Radius,
    /// Mach number (path only).
    Mach,
    /// Dynamic pressure (Pa) (path only).
    DynamicPressure,
    /// Aerodynamic load factor |F_aero| / (m g₀) (path only).
    AeroLoadFactor,
    /// Total non-gravitational load factor |F_aero + F_thrust| / (m g₀) (path only).
    LoadFactor,
    /// Stagnation-point heat flux by Sutton–Graves, k √(ρ/R_n) V³ with k = 1.7415e-4 (SI)
    /// (W/m²) for nose radius `R_n` (m) (path only).
    HeatFluxSuttonGraves {
        /// Nose radius (m).
        nose_radius_m: f64,
    },
    /// Inertial speed (m/s).
    InertialSpeed,
    /// Semi-major axis (m).
    SemiMajorAxis,
    /// Eccentricity.
    Eccentricity,
    /// Inclination (rad).
    Inclination,
    /// Right ascension of the ascending node (rad, in [0, 2π)).
    Raan,
    /// Argument of periapsis (rad).
    ArgumentOfPeriapsis,
    /// Specific orbital energy v²/2 − μ/r (J/kg).
    SpecificEnergy,
    /// Magnitude of the specific angular momentum |r × v| (m²/s).
    AngularMomentum,
    /// Length of the commanded thrust axis ([`ControlVar::ThrustAxis`]; path only: the
    /// constraint `= 1` removes the length the model's normalization leaves free).
    ThrustAxisNorm,
}

impl Quantity {
    /// Parses a quantity name (`_deg` names convert to rad; the returned factor multiplies
    /// user values to SI).
    pub fn parse(s: &str) -> Option<(Self, f64)> {
        let d = std::f64::consts::PI / 180.0;
        Some(match s {
            "altitude_m" => (Self::Altitude, 1.0),
            "altitude_km" => (Self::Altitude, 1e3),
            "latitude_deg" => (Self::Latitude, d),
            "longitude_deg" => (Self::Longitude, d),
            "speed_m_s" => (Self::Speed, 1.0),
            "flight_path_deg" | "gamma_deg" => (Self::FlightPathAngle, d),
            "heading_deg" | "chi_deg" => (Self::Heading, d),
            "mass_kg" => (Self::Mass, 1.0),
            "propellant_kg" => (Self::Propellant, 1.0),
            "radius_m" => (Self::Radius, 1.0),
            "mach" => (Self::Mach, 1.0),
            "qbar_Pa" | "dynamic_pressure_Pa" => (Self::DynamicPressure, 1.0),
            "qbar_kPa" => (Self::DynamicPressure, 1e3),
            "aero_load_factor_g" => (Self::AeroLoadFactor, 1.0),
            "load_factor_g" => (Self::LoadFactor, 1.0),
            "inertial_speed_m_s" => (Self::InertialSpeed, 1.0),
            "semi_major_axis_m" => (Self::SemiMajorAxis, 1.0),
            "eccentricity" => (Self::Eccentricity, 1.0),
            "inclination_deg" => (Self::Inclination, d),
            "raan_deg" => (Self::Raan, d),
            "arg_periapsis_deg" => (Self::ArgumentOfPeriapsis, d),
            "specific_energy_J_kg" => (Self::SpecificEnergy, 1.0),
            "angular_momentum_m2_s" => (Self::AngularMomentum, 1.0),
            "thrust_axis_norm" => (Self::ThrustAxisNorm, 1.0),
            _ => return None,
        })
    }
    /// True if the quantity needs the model's evaluation (forces, atmosphere).
    pub fn needs_evaluation(&self) -> bool {
        matches!(
            self,
            Self::Mach
                | Self::DynamicPressure
                | Self::AeroLoadFactor
                | Self::LoadFactor
                | Self::HeatFluxSuttonGraves { .. }
                | Self::Mass
        )
    }
    /// Name in SI units.
    pub fn name(&self) -> String {
        match self {
            Self::Altitude => "altitude_m",
            Self::Latitude => "latitude_rad",
            Self::Longitude => "longitude_rad",
            Self::Speed => "speed_m_s",
            Self::FlightPathAngle => "flight_path_rad",
            Self::Heading => "heading_rad",
            Self::Mass => "mass_kg",
            Self::Propellant => "propellant_kg",
            Self::Radius => "radius_m",
            Self::Mach => "mach",
            Self::DynamicPressure => "qbar_Pa",
            Self::AeroLoadFactor => "aero_load_factor_g",
            Self::LoadFactor => "load_factor_g",
            Self::HeatFluxSuttonGraves { .. } => "heat_flux_W_m2",
            Self::InertialSpeed => "inertial_speed_m_s",
            Self::SemiMajorAxis => "semi_major_axis_m",
            Self::Eccentricity => "eccentricity",
            Self::Inclination => "inclination_rad",
            Self::Raan => "raan_rad",
            Self::ArgumentOfPeriapsis => "arg_periapsis_rad",
            Self::SpecificEnergy => "specific_energy_J_kg",
            Self::AngularMomentum => "angular_momentum_m2_s",
            Self::ThrustAxisNorm => "thrust_axis_norm",
        }
        .to_string()
    }
}

/// How the optimizer carries the 3-DOF state. The model is the same; only the coordinates
/// of its state differ (a change of variables through the library's kinematics).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateForm {
    /// The simulator's states `[r_E, v_N, m_prop]`: singularity-free (vertical lift-off,
    /// poles), but altitude and speed are not variables, so their limits are path constraints.
    Ecef,
    /// `[latitude, longitude, altitude, speed, flight-path angle γ, heading χ, m_prop]`
    /// (rad, m, m/s): the classical entry/ascent coordinates, where altitude, speed and γ
    /// bounds are simple variable bounds that the solver never violates; singular at zero
    /// speed, γ = ±90° and the poles. Rates: the geodetic position rates of `v_N`
    /// (`kinematics::position::geodetic_rates`) and `V̇ = v·v̇/V`,
    /// `γ̇ = (v_d ḣ − v̇_d h)/V²`, `χ̇ = (v_n v̇_e − v_e v̇_n)/h²` with h = √(v_n² + v_e²) —
    /// the derivatives of `FlightPathAngles::from_v_ned` along the model's `v̇_N`. In an
    /// environment symmetric about the polar axis the model is evaluated at longitude 0
    /// ([`ThreeDofPhase::longitude_symmetric`]): on Betts' shuttle this takes the recording
    /// of a point from 422 to 285 nodes and the longitude out of every derivative.
    FlightPath,
    /// `[r_I, v_I, m_prop]`: position and inertial velocity resolved in the environment's
    /// Earth-centred inertial frame (m, m/s) — the frame of the `thrust_axis_*_eci` controls
    /// and of the orbital endpoint quantities, with T_EI(t) = T_EI(α_E(t)) from
    /// `earth_rotation` (paper eq. 6a) and ω = dα_E/dt. Smooth and nearly linear along an
    /// ascent to orbit (the inertial velocity grows monotonically from ω × r at lift-off to
    /// the orbital velocity, where v_N turns with the rotating NED frame), which is why
    /// launch problems are usually posed in these coordinates (Benson's Delta III).
    ///
    /// The model is still the simulator's: the state is mapped to `[r_E, v_N]` by
    /// `r_E = T_EI r_I`, `v_E = T_EI v_I − ω × r_E`, `v_N = T_NE v_E` (paper eqs. 12–14,
    /// `kinematics::position::EciState::to_ecef_at`), and the model's rates back by the chain
    /// rule of the inverse map `r_I = T_IE r_E`, `v_I = T_IE (v_E + ω × r_E)` with
    /// `Ṫ_IE = T_IE [ω×]`:
    /// `ṙ_I = T_IE (ṙ_E + ω × r_E)`,
    /// `v̇_I = T_IE (v̇_E + ω × ṙ_E + ω × (v_E + ω × r_E))`,
    /// `v̇_E = T_NEᵀ (v̇_N + ω_NE^N × v_N)` with the transport rate ω_NE^N of the geodetic
    /// rates (eq. 13; `kinematics::rates::omega_ni_ned` without Earth rate). On the model's
    /// own `ṙ_E = v_E` this is `ṙ_I = v_I`, `v̇_I = T_IE T_NEᵀ (f_N + g_N)`: Newton's law in
    /// the inertial frame, not a second copy of it. Like the model, singular only at the
    /// geographic poles (the NED velocity behind it).
    Eci,
}

/// State names of the flight-path form.
pub const FLIGHT_PATH_STATE_NAMES: [&str; 7] = [
    "latitude_rad",
    "longitude_rad",
    "altitude_m",
    "speed_m_s",
    "flight_path_rad",
    "heading_rad",
    "propellant_kg",
];

/// State names of the inertial form.
pub const ECI_STATE_NAMES: [&str; 7] = [
    "x_eci_m",
    "y_eci_m",
    "z_eci_m",
    "vx_eci_m_s",
    "vy_eci_m_s",
    "vz_eci_m_s",
    "propellant_kg",
];

/// The simulator's state `[r_E, v_N, m]` from a state in `form` at time `t` (s since the
/// environment's start: the ECI form's Earth rotation angle).
pub fn model_state<S: Scalar>(model: &ThreeDof, form: StateForm, t: S, y: &[S]) -> [S; 7] {
    match form {
        StateForm::Ecef => [y[0], y[1], y[2], y[3], y[4], y[5], y[6]],
        StateForm::FlightPath => {
            let r = GeodeticPosition::new(y[0], y[1], y[2]).to_ecef(&model.env.ellipsoid);
            let v = FlightPathAngles {
                speed: y[3],
                gamma: y[4],
                chi: y[5],
            }
            .to_v_ned();
            [r.x(), r.y(), r.z(), v.x(), v.y(), v.z(), y[6]]
        }
        StateForm::Eci => eci_model_state(model, t, y).0,
    }
}

/// [`StateForm::Eci`]'s map to the simulator's state, with the geodetic position and the
/// ECEF velocity found on the way (kept by the rates, [`eci_rates`], so the conversion is
/// not repeated).
fn eci_model_state<S: Scalar>(
    model: &ThreeDof,
    t: S,
    y: &[S],
) -> ([S; 7], GeodeticPosition<S>, Vec3<Ecef, S>) {
    let e = EciState {
        r_ib_i: Vec3::<Eci, S>::new(y[0], y[1], y[2]),
        v_ib_i: Vec3::<Eci, S>::new(y[3], y[4], y[5]),
    }
    .to_ecef_at(&model.env.rotation, t);
    let (pos, v) = e.to_geodetic(&model.env.ellipsoid);
    let r = e.r_eb_e;
    (
        [r.x(), r.y(), r.z(), v.x(), v.y(), v.z(), y[6]],
        pos,
        e.v_eb_e,
    )
}

/// A state in `form` from the simulator's state at time `t` (f64; for guesses and outputs):
/// the inverse of [`model_state`].
pub fn form_state(model: &ThreeDof, form: StateForm, t: f64, x: &[f64]) -> Vec<f64> {
    match form {
        StateForm::Ecef => x.to_vec(),
        StateForm::FlightPath => {
            let geo = GeodeticPosition::from_ecef(
                &Vec3::<Ecef>::new(x[0], x[1], x[2]),
                &model.env.ellipsoid,
            );
            let fp = FlightPathAngles::from_v_ned(&Vec3::<Ned>::new(x[3], x[4], x[5]));
            vec![geo.lat, geo.lon, geo.alt, fp.speed, fp.gamma, fp.chi, x[6]]
        }
        StateForm::Eci => {
            let r_e = Vec3::<Ecef>::new(x[0], x[1], x[2]);
            let geo = GeodeticPosition::from_ecef(&r_e, &model.env.ellipsoid);
            let i = EcefState {
                r_eb_e: r_e,
                v_eb_e: geo.t_ne().transpose() * Vec3::<Ned>::new(x[3], x[4], x[5]),
            }
            .to_eci_at(&model.env.rotation, t);
            let (r, v) = (i.r_ib_i, i.v_ib_i);
            vec![r.x(), r.y(), r.z(), v.x(), v.y(), v.z(), x[6]]
        }
    }
}

/// The ECI form's rates `[ṙ_I, v̇_I]` from the model's `[ṙ_E, v̇_N]` (`dx`) at the simulator's
/// state `xm` (geodetic position `pos`, ECEF velocity `v_e`, from [`eci_model_state`]) and time
/// `t`: the chain rule of [`StateForm::Eci`]'s map (see there).
fn eci_rates<S: Scalar>(
    model: &ThreeDof,
    t: S,
    xm: &[S; 7],
    pos: &GeodeticPosition<S>,
    v_e: &Vec3<Ecef, S>,
    dx: &[S],
) -> [S; 6] {
    let env = &model.env;
    let w = S::c(env.rotation.rate_rad_s());
    let wx = |a: Vec3<Ecef, S>| earth_rate_cross(w, &a);
    let r_e = Vec3::<Ecef, S>::new(xm[0], xm[1], xm[2]);
    let v_n = Vec3::<Ned, S>::new(xm[3], xm[4], xm[5]);
    let r_dot_e = Vec3::<Ecef, S>::new(dx[0], dx[1], dx[2]);
    let v_dot_n = Vec3::<Ned, S>::new(dx[3], dx[4], dx[5]);
    let rates = geodetic_rates(&env.ellipsoid, pos, &v_n);
    // Transport rate ω_NE^N: ω_NI^N without the Earth rate.
    let w_ne = omega_ni_ned(pos.lat, rates.lat_dot, rates.lon_dot, S::c(0.0));
    let t_en = pos.t_ne().transpose();
    let v_e = *v_e;
    let v_dot_e = t_en * (v_dot_n + w_ne.cross(&v_n));
    let t_ie = env.rotation.t_ei(t).transpose();
    let r_dot_i: Vec3<Eci, S> = t_ie * (r_dot_e + wx(r_e));
    let v_dot_i: Vec3<Eci, S> = t_ie * (v_dot_e + wx(r_dot_e) + wx(v_e + wx(r_e)));
    [
        r_dot_i.x(),
        r_dot_i.y(),
        r_dot_i.z(),
        v_dot_i.x(),
        v_dot_i.y(),
        v_dot_i.z(),
    ]
}

/// State names of the 3-DOF model (the simulator's layout).
pub const STATE_NAMES: [&str; 7] = [
    "x_ecef_m",
    "y_ecef_m",
    "z_ecef_m",
    "v_north_m_s",
    "v_east_m_s",
    "v_down_m_s",
    "propellant_kg",
];

/// The 3-DOF model as a phase model.
#[derive(Clone)]
pub struct ThreeDofPhase {
    /// The simulator's model (environment and flying body).
    pub model: Arc<ThreeDof>,
    /// The optimized controls, in NLP order.
    pub controls: Vec<ControlVar>,
    /// Values of everything not optimized (throttle, fixed angles …).
    pub fixed: Controls<f64>,
    /// Fixed Euler attitude components used when some (not all) of pitch/yaw/roll are
    /// optimized: `[roll, pitch, yaw]` (rad).
    pub fixed_euler: [f64; 3],
    /// Path-constraint quantities.
    pub path: Vec<Quantity>,
    /// Lagrange integrand (quantity integrated over the phase), if any.
    pub integrand: Option<Quantity>,
    /// Time of the burning engines' ignition (s, mission time): burn time = t − this.
    pub ignition_time_s: f64,
    /// Coordinates of the state the optimizer sees.
    pub form: StateForm,
}

impl ThreeDofPhase {
    fn controls<S: Scalar>(&self, t: S, u: &[S]) -> Controls<S> {
        let f = &self.fixed;
        let mut c = Controls::<S> {
            alpha: S::c(f.alpha),
            beta: S::c(f.beta),
            mu: S::c(f.mu),
            throttle: S::c(f.throttle),
            gimbal: [S::c(f.gimbal[0]), S::c(f.gimbal[1])],
            burn_time_s: t - self.ignition_time_s,
            thrust_axis_i: f.thrust_axis_i.map(|a| a.lift::<S>()),
            ..Controls::zero()
        };
        let euler = self.controls.iter().any(ControlVar::is_euler) || f.euler.is_some();
        let mut e = [
            S::c(self.fixed_euler[0]),
            S::c(self.fixed_euler[1]),
            S::c(self.fixed_euler[2]),
        ];
        for (v, &ui) in self.controls.iter().zip(u) {
            v.set(&mut c, &mut e, ui);
        }
        if euler {
            c.euler = Some(EulerAngles {
                roll: e[0],
                pitch: e[1],
                yaw: e[2],
            });
        }
        c
    }

    /// Whether [`PhaseModel::eval`] evaluates the model at longitude 0 instead of the state's
    /// longitude: in the flight-path form, when the environment is symmetric about the polar
    /// axis ([`lvsim::env::environment::Environment::longitude_symmetric`]), no control is
    /// an inertial direction (`thrust_axis_*_eci`) and no path quantity or integrand reads
    /// the absolute longitude (longitude, RAAN). The rates are then those at the true
    /// longitude up to round-off (the longitude rate itself depends on latitude, altitude and
    /// velocity only), and the longitude column drops out of the Jacobian and Hessian
    /// structure — on a round Earth most of the general model's coupling through the ECEF
    /// position (see [`StateForm::FlightPath`]).
    pub fn longitude_symmetric(&self) -> bool {
        let absolute = |q: &Quantity| matches!(q, Quantity::Longitude | Quantity::Raan);
        self.form == StateForm::FlightPath
            && self.model.env.longitude_symmetric()
            && self.fixed.thrust_axis_i.is_none()
            && !self
                .controls
                .iter()
                .any(|c| matches!(c, ControlVar::ThrustAxis(_)))
            && !self.path.iter().any(absolute)
            && !self.integrand.as_ref().is_some_and(absolute)
    }

    /// A path quantity at `(t, xm, u)` (`xm` the simulator's state): [`quantity`], plus the
    /// quantities of the controls themselves ([`Quantity::ThrustAxisNorm`]).
    pub fn path_value<S: Scalar>(
        &self,
        q: Quantity,
        t: S,
        xm: &[S],
        u: &[S],
        ev: Option<&Evaluation<S>>,
    ) -> Result<S, ModelError> {
        match q {
            Quantity::ThrustAxisNorm => match self.controls(t, u).thrust_axis_i {
                Some(a) => Ok(a.norm()),
                None => Err(ModelError::Model(
                    "thrust_axis_norm needs the thrust_axis_*_eci controls".into(),
                )),
            },
            _ => quantity(&self.model, q, t, xm, ev),
        }
    }

    /// Evaluates the model: rates and the evaluation behind them.
    pub fn evaluate<S: Scalar>(
        &self,
        t: S,
        x: &[S],
        u: &[S],
    ) -> Result<(SVector<S, 7>, Evaluation<S>), ModelError> {
        let xm = model_state(&self.model, self.form, t, x);
        self.evaluate_model_state(t, &xm, u, true)
    }

    /// As [`ThreeDofPhase::evaluate`] from the simulator's state `xm` (already converted
    /// from the phase's state form). Without `outputs`, the evaluation's output-only
    /// quantities are NaN ([`ThreeDof::evaluate_rates`]; the rates are bitwise the same).
    fn evaluate_model_state<S: Scalar>(
        &self,
        t: S,
        xm: &[S; 7],
        u: &[S],
        outputs: bool,
    ) -> Result<(SVector<S, 7>, Evaluation<S>), ModelError> {
        let xs = SVector::<S, 7>::from_fn(|i, _| xm[i]);
        let c = self.controls(t, u);
        let r = if outputs {
            self.model.evaluate(t, &xs, &c)
        } else {
            self.model.evaluate_rates(t, &xs, &c)
        };
        r.map_err(|e| ModelError::Model(e.to_string()))
    }
}

/// A quantity from a state (and an evaluation when it needs one).
pub fn quantity<S: Scalar>(
    model: &ThreeDof,
    q: Quantity,
    t: S,
    x: &[S],
    ev: Option<&Evaluation<S>>,
) -> Result<S, ModelError> {
    let env = &model.env;
    let r_e = Vec3::<Ecef, S>::new(x[0], x[1], x[2]);
    let v_n = Vec3::<Ned, S>::new(x[3], x[4], x[5]);
    let need = |ev: Option<&Evaluation<S>>| {
        ev.copied().ok_or_else(|| {
            ModelError::Model(format!(
                "{} needs the model's evaluation (a path quantity, not a boundary one)",
                q.name()
            ))
        })
    };
    let orbital = |x: &[S]| {
        // ECI position and velocity: r_I = T_EIᵀ r_E, v_I = T_EIᵀ (v_E + ω × r_E).
        let geo = GeodeticPosition::from_ecef(&r_e, &env.ellipsoid);
        let v_e = geo.t_ne().transpose() * Vec3::<Ned, S>::new(x[3], x[4], x[5]);
        let w = S::c(env.planet.rotation_rate_rad_s);
        let v_rel = Vec3::<Ecef, S>::new(v_e.x() - w * r_e.y(), v_e.y() + w * r_e.x(), v_e.z());
        let t_ie = env.rotation.t_ei(t).transpose();
        let r_i: Vec3<Eci, S> = t_ie * r_e;
        let v_i: Vec3<Eci, S> = t_ie * v_rel;
        (r_i, v_i)
    };
    let mu = env.planet.mu_m3_s2;
    Ok(match q {
        Quantity::Altitude | Quantity::Latitude | Quantity::Longitude => {
            if let (Quantity::Altitude, Some(ev)) = (q, ev) {
                return Ok(ev.reference_altitude);
            }
            let geo = GeodeticPosition::from_ecef(&r_e, &env.ellipsoid);
            match q {
                Quantity::Latitude => geo.lat,
                Quantity::Longitude => geo.lon,
                _ => match &env.altitude_reference {
                    lvsim::env::environment::AltitudeReference::Ellipsoid => geo.alt,
                    lvsim::env::environment::AltitudeReference::Geoid(g) => g.altitude_msl(&geo),
                },
            }
        }
        Quantity::Speed => FlightPathAngles::from_v_ned(&v_n).speed,
        Quantity::FlightPathAngle => FlightPathAngles::from_v_ned(&v_n).gamma,
        Quantity::Heading => FlightPathAngles::from_v_ned(&v_n).chi,
        Quantity::Propellant => x[6],
        Quantity::Mass => match ev {
            Some(e) => e.mass,
            None => {
                model
                    .body
                    .mass_properties(x[6])
                    .map_err(|e| ModelError::Model(e.to_string()))?
                    .mass_kg
            }
        },
        Quantity::Radius => r_e.norm(),
        Quantity::Mach => need(ev)?.mach,
        Quantity::DynamicPressure => need(ev)?.qbar,
        Quantity::AeroLoadFactor => {
            let e = need(ev)?;
            e.aero_force_b.norm() / (e.mass * G0)
        }
        Quantity::LoadFactor => {
            let e = need(ev)?;
            (e.aero_force_b + e.thrust_b).norm() / (e.mass * G0)
        }
        Quantity::HeatFluxSuttonGraves { nose_radius_m } => {
            let e = need(ev)?;
            let v = e.aero_angles.airspeed;
            (e.atmosphere.density * (1.0 / nose_radius_m)).sqrt() * v * v * v * 1.7415e-4
        }
        Quantity::InertialSpeed => orbital(x).1.norm(),
        Quantity::SpecificEnergy => {
            let (r, v) = orbital(x);
            v.dot(&v) * 0.5 - S::c(mu) / r.norm()
        }
        Quantity::AngularMomentum => {
            let (r, v) = orbital(x);
            r.cross(&v).norm()
        }
        Quantity::ThrustAxisNorm => {
            return Err(ModelError::Model(
                "thrust_axis_norm is a control quantity: a path constraint only".into(),
            ));
        }
        Quantity::SemiMajorAxis => {
            let (r, v) = orbital(x);
            (S::c(2.0) / r.norm() - v.dot(&v) / mu).recip()
        }
        Quantity::Eccentricity | Quantity::ArgumentOfPeriapsis => {
            let (r, v) = orbital(x);
            let rn = r.norm();
            let e_vec = (r * (v.dot(&v) - S::c(mu) / rn) - v * r.dot(&v)) * S::c(1.0 / mu);
            if q == Quantity::Eccentricity {
                e_vec.norm()
            } else {
                let h = r.cross(&v);
                // Node vector n = ẑ × h; ω = angle from n to e, in the orbit plane.
                let n = Vec3::<Eci, S>::new(-h.y(), h.x(), S::c(0.0));
                let cos_w = n.dot(&e_vec);
                let sin_w = n.cross(&e_vec).dot(&h) / h.norm();
                sin_w.atan2(cos_w)
            }
        }
        Quantity::Inclination => {
            let (r, v) = orbital(x);
            let h = r.cross(&v);
            let hxy = (h.x() * h.x() + h.y() * h.y()).sqrt();
            hxy.atan2(h.z())
        }
        Quantity::Raan => {
            let (r, v) = orbital(x);
            let h = r.cross(&v);
            // Ω = atan2(h_x, −h_y), wrapped to [0, 2π).
            let o = h.x().atan2(-h.y());
            if o.value() < 0.0 {
                o + std::f64::consts::TAU
            } else {
                o
            }
        }
    })
}

impl PhaseModel for ThreeDofPhase {
    fn dims(&self) -> Dims {
        Dims {
            nx: 7,
            nu: self.controls.len(),
            np: self.path.len(),
            nl: usize::from(self.integrand.is_some()),
        }
    }
    /// The propellant when no tank burns: the mass flow is then zero whatever the inputs
    /// (engines and tank-fed RCS draw only from the burning tank).
    fn constant_states(&self) -> Vec<bool> {
        let mut c = vec![false; 7];
        c[6] = self.model.body.burning.is_none();
        c
    }
    fn state_names(&self) -> Vec<String> {
        match self.form {
            StateForm::Ecef => STATE_NAMES.iter().map(|s| s.to_string()).collect(),
            StateForm::FlightPath => FLIGHT_PATH_STATE_NAMES
                .iter()
                .map(|s| s.to_string())
                .collect(),
            StateForm::Eci => ECI_STATE_NAMES.iter().map(|s| s.to_string()).collect(),
        }
    }
    fn control_names(&self) -> Vec<String> {
        self.controls.iter().map(|c| c.name().to_string()).collect()
    }
    fn path_names(&self) -> Vec<String> {
        self.path.iter().map(Quantity::name).collect()
    }
    fn eval<S: Scalar>(
        &self,
        t: S,
        x: &[S],
        u: &[S],
        f: &mut [S],
        path: &mut [S],
        integrand: &mut [S],
    ) -> Result<(), ModelError> {
        // The ECI form keeps the geodetic position and ECEF velocity of its conversion for
        // its rates.
        let (xm, eci) = match self.form {
            StateForm::Eci => {
                let (xm, pos, v_e) = eci_model_state(&self.model, t, x);
                (xm, Some((pos, v_e)))
            }
            StateForm::FlightPath if self.longitude_symmetric() => {
                // Evaluated at longitude 0 (a constant): the same rates by symmetry, without
                // a longitude dependence for the derivatives to carry.
                let xl = [x[0], S::c(0.0), x[2], x[3], x[4], x[5], x[6]];
                (
                    model_state(&self.model, StateForm::FlightPath, t, &xl),
                    None,
                )
            }
            form => (model_state(&self.model, form, t, x), None),
        };
        // The evaluation is needed only by path constraints and integrands.
        let needs_evaluation = !self.path.is_empty() || self.integrand.is_some();
        let (dx, ev) = if needs_evaluation {
            let (dx, ev) = self.evaluate_model_state(t, &xm, u, true)?;
            (dx, Some(ev))
        } else {
            let xs = SVector::<S, 7>::from_fn(|i, _| xm[i]);
            let c = self.controls(t, u);
            let dx = self
                .model
                .rates(t, &xs, &c)
                .map_err(|e| ModelError::Model(e.to_string()))?;
            (dx, None)
        };
        match self.form {
            StateForm::Ecef => f.copy_from_slice(dx.as_slice()),
            StateForm::FlightPath => {
                let v = Vec3::<Ned, S>::new(xm[3], xm[4], xm[5]);
                let pos = GeodeticPosition::new(x[0], x[1], x[2]);
                let r = geodetic_rates(&self.model.env.ellipsoid, &pos, &v);
                let (vn, ve, vd) = (v.x(), v.y(), v.z());
                let (an, ae, ad) = (dx[3], dx[4], dx[5]);
                let h2 = vn * vn + ve * ve;
                let h = h2.sqrt();
                let hdot = (vn * an + ve * ae) / h;
                let speed = x[3];
                f[0] = r.lat_dot;
                f[1] = r.lon_dot;
                f[2] = r.alt_dot;
                f[3] = (vn * an + ve * ae + vd * ad) / speed;
                f[4] = (vd * hdot - ad * h) / (speed * speed);
                f[5] = (vn * ae - ve * an) / h2;
                f[6] = dx[6];
            }
            StateForm::Eci => {
                let Some((pos, v_e)) = &eci else {
                    return Err(ModelError::Model(
                        "ECI state form: conversion missing (internal)".into(),
                    ));
                };
                f[..6].copy_from_slice(&eci_rates(&self.model, t, &xm, pos, v_e, dx.as_slice()));
                f[6] = dx[6];
            }
        }
        for (p, q) in path.iter_mut().zip(&self.path) {
            *p = self.path_value(*q, t, &xm, u, ev.as_ref())?;
        }
        if let (Some(q), Some(l)) = (self.integrand, integrand.first_mut()) {
            *l = quantity(&self.model, q, t, &xm, ev.as_ref())?;
        }
        Ok(())
    }
}

/// A [`Quantity`] at a phase end, as an endpoint function of `[x, t]`.
#[derive(Clone)]
pub struct EndQuantity {
    /// The phase's model.
    pub model: Arc<ThreeDof>,
    /// The quantity.
    pub quantity: Quantity,
    /// The phase's state coordinates.
    pub form: StateForm,
}

impl EndpointFunction for EndQuantity {
    fn name(&self) -> String {
        self.quantity.name()
    }
    fn eval<S: Scalar>(&self, e: &[S]) -> Result<S, ModelError> {
        if self.quantity.needs_evaluation() && self.quantity != Quantity::Mass {
            return Err(ModelError::Model(format!(
                "{} is a path quantity; it cannot be a boundary condition or objective",
                self.quantity.name()
            )));
        }
        let xm = model_state(&self.model, self.form, e[7], &e[..7]);
        quantity(&self.model, self.quantity, e[7], &xm, None)
    }
}

/// The 3-DOF state `[r_E, v_N, m_prop]` from geodetic position, flight-path angles and
/// propellant (for guesses and initial conditions).
pub fn state_from(
    model: &ThreeDof,
    lat: f64,
    lon: f64,
    alt: f64,
    speed: f64,
    gamma: f64,
    heading: f64,
    propellant: f64,
) -> Vec<f64> {
    let r = GeodeticPosition::new(lat, lon, alt).to_ecef(&model.env.ellipsoid);
    let v = FlightPathAngles {
        speed,
        gamma,
        chi: heading,
    }
    .to_v_ned();
    vec![r.x(), r.y(), r.z(), v.x(), v.y(), v.z(), propellant]
}
