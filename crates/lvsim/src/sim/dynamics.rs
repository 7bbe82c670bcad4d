//! 3-DOF and 6-DOF flight dynamics (paper section 3.4), built from the same components.
//!
//! **States.** Both models share the translational state of the paper's state selection
//! (section 3.3.1, eq. 14): the Earth-relative velocity resolved in NED, `v_N`, which is regular
//! at vertical lift-off. Position is carried as the CG position in ECEF, `r_E`, rather than
//! (λ, φ, h): it has no pole singularity and its rate is simply `v_E = T_NEᵀ v_N`. The
//! geodetic position (eq. 12) is computed from it.
//!
//! | model | state vector | n |
//! |---|---|---|
//! | [`ThreeDof`] | `r_E` (m, CG rel. E in E) · `v_N` (m/s, CG rel. E in N) · `m_prop` (kg) | 7 |
//! | [`SixDof`] | `r_E` · `v_N` · `q_BN` (T_BN as a unit quaternion, eqs. 15–17) · `ω_BI^B` (rad/s, B rel. I in B) · `m_prop` | 14 |
//!
//! `m_prop` is the propellant of the tank that feeds the burning engines (one tank per phase;
//! the other tanks hold their loads, set by the phase).
//!
//! **RCS propellant.** An RCS system may name a tank of its stage (vehicle file
//! `[stage.rcs] tank`). Its flow Σ dᵢ Fᵢ/(Isp,ᵢ g₀) is then drawn through the same single
//! propellant state: the phase makes that tank its burning tank (e.g. a coast phase with
//! `burning_tank = "<rcs tank>"`, or an RCS fed from the main tank), `ṁ_prop` includes the RCS
//! flow, the thrusters stop when the tank is empty, and the runner carries the load to the next
//! phase as for engines. This keeps one propellant state and so the 3-DOF (7) and 6-DOF (14)
//! state vectors and interfaces unchanged; the price is that a phase cannot draw two tanks at
//! once: thrusters firing from a tank that is not the burning tank stop the evaluation with
//! [`DynamicsError::RcsTankNotBurning`] (explicit, never a silently unbooked flow). An RCS
//! without a tank reports its flow (`rcs_mass_flow`) without drawing it.
//!
//! **Translational dynamics** (eqs. 22a, 25–26 on a rotating Earth), written once and shared:
//! with f the specific non-gravitational force (aerodynamics + thrust, divided by the mass) and
//! g the gravitation,
//! `a_E = T_NEᵀ(f_N + g_N) − 2 ω_E × v_E − ω_E × (ω_E × r_E)` (acceleration relative to E,
//! in E), and `v̇_N = T_NE a_E − ω_NE^N × v_N` where ω_NE^N = [φ̇ cos λ, −λ̇, −φ̇ sin λ] is the
//! transport rate. The NED velocity state is singular at the geographic poles (φ̇ unbounded).
//!
//! **3-DOF** (section 3.3.1 and the full rotating-Earth point mass DESIGN.md asks for): the
//! attitude is imposed by the controls — either 3-2-1 Euler angles relative to NED (a pitch
//! programme, regular at vertical lift-off) or (α, β, μ) relative to the *air-relative* flight path:
//! `T_BN = T_BK̄(α, β) · T_K̄K(μ) · T_KN(χ_a, γ_a)` (eqs. 7–8) with (χ_a, γ_a) the direction of
//! `v_N − v_W`; without wind these are the kinematic χ, γ. Aerodynamic and thrust forces come
//! from the vehicle's components at that attitude; moments are not integrated. Eq. 27 is its
//! flat-Earth, no-sideslip limit (tested).
//!
//! **6-DOF**: eq. 22b with the inertia-rate term M_C1 = −İ ω (eq. 24) and the jet-damping
//! term M_C2 = −Σ ṁ_e r_e × (ω × r_e) (r_e: nozzle exit rel. CG), all moments about the
//! current CG. Thrust is the engines' force (eq. 23 in its usual form F = ṁ v_e + (p_e − p_a)A_e,
//! as the engine component computes it). Because the position state is the CG, the Coriolis
//! force of the CG's motion within the body (eq. 22a's F_C2) does not appear. Quaternion
//! kinematics `q̇ = ½ q ⊗ ω_BN` with ω_BN^B = ω_BI^B − T_BN ω_NI^N (DESIGN.md note on eq. 21).
//!
//! **Attitude hold (6-DOF)**, when the controls command an attitude T_BN,cmd: 3-2-1 Euler
//! angles relative to NED (`Controls::euler`), or aerodynamic angles (`hold_aero_angles`):
//! T_BN,cmd = T_BK̄(α, β) · T_K̄K(μ) · T_KN(χ_a, γ_a) (eqs. 7–8) of the current air-relative
//! velocity, by the function the 3-DOF's attitude comes from ([`t_bn_from_flight_angles`]);
//! an error below [`AERO_HOLD_MIN_AIRSPEED_M_S`], where the flight path is undefined. Either
//! way a critically damped law on the error rotation, ω̇_cmd = ωₙ² φ − 2ωₙ ω_BN, and the
//! moment that makes eq. 22b deliver it, M_req = I ω̇_cmd + ω × Iω + İω − M_C2 (eqs. 22b, 24),
//! delivered by an ideal body moment ([`AttitudeHold::IdealMoment`],
//! ωₙ = [`ATTITUDE_HOLD_OMEGA_RAD_S`]), by gimballing the engines ([`AttitudeHold::Tvc`]), by
//! RCS thrusters ([`AttitudeHold::Rcs`]: the simulator allocates
//! [`SixDof::hold_moment_request`] to duty cycles once per step) or by the aerodynamic stage's
//! control surfaces ([`AttitudeHold::Surfaces`], ωₙ = [`SURFACE_HOLD_OMEGA_RAD_S`]): before
//! every evaluation, a pass through the environment and the forces at the scheduled
//! deflections gives the moment still missing, allocated by a weighted pseudo-inverse of the
//! exact effectiveness B = ∂M_A/∂δ (eqs. 33, 35, from one dual-number evaluation of the
//! database at the real parts, constant like İ), redistributed at the surfaces' stops
//! ([`surface_allocation`]); the evaluation then runs with the steered deflections and no hold
//! target ([`SixDof::hold_deflections`] gives them to the outputs). TVC and surfaces deliver
//! what they can: a moment beyond the gimbal or surface travel, or on an axis no surface
//! reaches, is not made up (TVC's roll channel is an ideal moment).
//!
//! **Cost.** [`SixDof::evaluate`] fills the whole [`Evaluation`] (outputs); the integrator
//! calls [`SixDof::evaluate_rates`] / [`ThreeDof::evaluate_rates`], which return bitwise the
//! same derivative without the output-only quantities (flight-path angles; without
//! aerodynamics the aerodynamic angles, Mach, q̄; λ and φ when no environment component needs
//! them). Within one evaluation the geodetic conversion's sines, cosines and radii of
//! curvature serve T_NE, the transport rate and ω_NI ([`crate::world::ellipsoid::GeodeticFix`]),
//! computed once; a body of one dry part skips the mass composition.
//!
//! All of it is generic over the scalar; the inertia rate İ and the propellant bookkeeping enter
//! at their real parts (their derivatives are not propagated, which optimization does not need).

use nalgebra::{Matrix3, SVector};

use crate::env::atmosphere::AtmosphereState;
use crate::env::environment::{Environment, EnvironmentError};
use crate::kinematics::angles::{AeroAngles, FlightPathAngles};
use crate::kinematics::attitude::EulerAngles;
use crate::kinematics::position::geodetic_rates;
use crate::kinematics::rates::omega_ni_ned;
use crate::kinematics::transforms::t_bn_from_flight_angles;
use crate::math::frames::{Body, Ecef, Eci, Ned};
use crate::math::{Quat, Rotation, Scalar, Vec3};
use crate::vehicle::aero::{AeroDatabase, AeroInput, AeroModel, AeroModelError, MAX_SURFACES};
use crate::vehicle::file::Stage;
use crate::vehicle::mass::{MassProperties, mass_rates};
use crate::vehicle::propulsion::EngineCommand;

/// Most RCS thrusters of one flying body that the controls address.
pub const MAX_RCS_THRUSTERS: usize = 16;

/// Most mass parts (stage structures plus loaded tanks) of one flying body.
pub const MAX_MASS_PARTS: usize = 16;

/// Failures inside one derivative evaluation (statuses for the simulator).
#[derive(Debug, thiserror::Error)]
pub enum DynamicsError {
    /// The environment failed (e.g. altitude below the atmosphere's floor).
    #[error("environment: {0}")]
    Environment(#[from] EnvironmentError),
    /// Aerodynamics failed (a table out of range under an `Error` policy).
    #[error("aerodynamics: {0}")]
    Aero(#[from] AeroModelError),
    /// Mass properties could not be formed.
    #[error("mass properties: {0}")]
    Mass(#[from] crate::vehicle::mass::MassError),
    /// `BodyConfig::loads_kg` has no entry for a tank of its stages.
    #[error("no propellant load given for tank {tank} of stage {stage}")]
    MissingLoad {
        /// Stage index.
        stage: usize,
        /// Tank index.
        tank: usize,
    },
    /// A body has more dry structures and loaded tanks than [`MAX_MASS_PARTS`].
    #[error("a flying body has more than {MAX_MASS_PARTS} mass parts (stages and loaded tanks)")]
    TooManyParts,
    /// RCS thrusters fire that draw from a tank which is not the burning tank (the single
    /// propellant state), so their consumption could not be booked.
    #[error(
        "RCS of stage {stage} draws from its tank {tank}, which is not the phase's burning tank: \
         make it the burning tank while the thrusters fire"
    )]
    RcsTankNotBurning {
        /// Stage index.
        stage: usize,
        /// Tank index in the stage.
        tank: usize,
    },
    /// An engine failed (a thrust or Isp table out of range).
    #[error("propulsion: {0}")]
    Propulsion(#[from] crate::vehicle::propulsion::PropulsionError),
    /// The commanded thrust axis is zero, not finite, or parallel to the Earth's axis (where
    /// [`t_bn_from_thrust_axis`] leaves the roll undefined).
    #[error(
        "commanded thrust axis (length {0}) is zero, not finite or parallel to the Earth's axis"
    )]
    ThrustAxis(f64),
    /// The attitude hold on aerodynamic angles needs the direction of the air-relative
    /// velocity (the flight path χ_a, γ_a of eqs. 7–8), which is undefined at (near) zero
    /// air-relative speed.
    #[error(
        "attitude hold on alpha/beta/mu: the air-relative flight path is undefined at an \
         air-relative speed of {0} m/s (below {AERO_HOLD_MIN_AIRSPEED_M_S} m/s)"
    )]
    FlightPathUndefined(f64),
    /// The controls ask the 6-DOF attitude hold to track both Euler angles and aerodynamic
    /// angles (`Controls::euler` and `Controls::hold_aero_angles`).
    #[error("attitude hold: both Euler angles and aerodynamic angles commanded; give one")]
    HoldTargetAmbiguous,
}

/// Commands to a flying body at one instant. Unused fields are ignored by the model that does
/// not need them (α, β, μ: 3-DOF, and 6-DOF with `hold_aero_angles`).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Controls<S: Scalar = f64> {
    /// Angle of attack α (rad): 3-DOF attitude, 6-DOF hold target with `hold_aero_angles`.
    pub alpha: S,
    /// Sideslip β (rad): 3-DOF attitude, 6-DOF hold target with `hold_aero_angles`.
    pub beta: S,
    /// Bank μ (rad): 3-DOF attitude, 6-DOF hold target with `hold_aero_angles`.
    pub mu: S,
    /// Throttle of the burning engines (fraction); 0 = off.
    pub throttle: S,
    /// Gimbal angles `[δ_p, δ_y]` (rad) applied to all burning engines.
    pub gimbal: [S; 2],
    /// Time since the burning engines' ignition (s): the phase time of a powered phase.
    pub burn_time_s: S,
    /// Aerodynamic surface deflections (rad).
    pub deflection: [S; MAX_SURFACES],
    /// External body moment about the CG (N·m), e.g. an ideal RCS (6-DOF).
    pub moment_b: Vec3<Body, S>,
    /// Commanded attitude as 3-2-1 Euler angles relative to NED (a launcher's pitch
    /// programme). 3-DOF: imposed instead of (α, β, μ), α and β then follow from v_air (needed
    /// at vertical lift-off, where the flight path is undefined). 6-DOF: tracked by the
    /// attitude hold ([`ATTITUDE_HOLD_OMEGA_RAD_S`]) through an ideal body moment.
    pub euler: Option<EulerAngles<S>>,
    /// Commanded direction of the body x axis (the thrust axis of a launcher), resolved in ECI
    /// (any length: it is normalized). 3-DOF only, imposed instead of `euler` and (α, β, μ):
    /// the singularity-free attitude control of ascent problems (Benson's Delta III uses the
    /// inertial thrust direction). The roll about the axis is fixed by keeping the body y axis
    /// perpendicular to the Earth's axis ([`t_bn_from_thrust_axis`]).
    pub thrust_axis_i: Option<Vec3<Eci, S>>,
    /// 6-DOF: the attitude hold tracks the aerodynamic angles (α, β, μ) instead of `euler`:
    /// the target is T_BN,cmd = T_BK̄(α, β) · T_K̄K(μ) · T_KN(χ_a, γ_a) (eqs. 7–8) from the
    /// current air-relative velocity, the 3-DOF's attitude (`t_bn_from_flight_angles`). An
    /// error with `euler` as well ([`DynamicsError::HoldTargetAmbiguous`]) and at an
    /// air-relative speed below [`AERO_HOLD_MIN_AIRSPEED_M_S`]
    /// ([`DynamicsError::FlightPathUndefined`]). Ignored by the 3-DOF, which imposes (α, β, μ)
    /// whenever `euler` and `thrust_axis_i` are `None`.
    pub hold_aero_angles: bool,
    /// How the 6-DOF attitude hold acts (ignored in 3-DOF and without a hold target).
    pub hold: AttitudeHold,
    /// RCS duty cycles in [0, 1] of the attached stages' thrusters, in stage then thruster
    /// order (at most [`MAX_RCS_THRUSTERS`]).
    pub rcs_duty: [S; MAX_RCS_THRUSTERS],
    /// Turbulence velocity held over the current step, resolved in N (m/s): a disturbance set
    /// by the simulator (Dryden, sample and hold), added to the environment's wind.
    pub gust_n: Vec3<Ned, S>,
}

/// The actuator of the 6-DOF attitude hold.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Default)]
pub enum AttitudeHold {
    /// An ideal body moment (a stand-in for RCS or any allocation).
    #[default]
    IdealMoment,
    /// Thrust vector control: pitch and yaw by gimballing the burning engines (within their
    /// gimbal limits), roll by an ideal moment (a single-nozzle stage cannot roll by TVC).
    Tvc,
    /// Reaction control: the moment the hold asks for ([`SixDof::hold_moment_request`], at
    /// natural frequency [`RCS_HOLD_OMEGA_RAD_S`]) is allocated to the attached stages'
    /// thrusters by the simulator once per step (least propellant, `Rcs::ideal_allocation`)
    /// and held as duty cycles over the step (`sim::run`). The derivative itself adds no hold
    /// moment: the thrusters' forces and moments come from `Controls::rcs_duty`.
    Rcs,
    /// Aerodynamic control surfaces: the hold's moment (natural frequency
    /// [`SURFACE_HOLD_OMEGA_RAD_S`]) is allocated to the aerodynamic stage's surface
    /// deflections by a weighted, redistributed pseudo-inverse of the exact effectiveness
    /// ∂M/∂δ within the limits of the surfaces ([`surface_allocation`]), before every
    /// derivative evaluation; `Controls::deflection` is the trim about which it deflects. Axes
    /// the surfaces cannot reach get the least-squares solution's moment (none beyond the
    /// aerodynamics').
    Surfaces,
}

impl<S: Scalar> Controls<S> {
    /// Everything zero: engines off, no deflection, zero attitude angles.
    pub fn zero() -> Self {
        let z = S::c(0.0);
        Self {
            alpha: z,
            beta: z,
            mu: z,
            throttle: z,
            gimbal: [z; 2],
            burn_time_s: z,
            deflection: [z; MAX_SURFACES],
            moment_b: Vec3::zeros(),
            euler: None,
            thrust_axis_i: None,
            hold_aero_angles: false,
            hold: AttitudeHold::IdealMoment,
            gust_n: Vec3::zeros(),
            rcs_duty: [z; MAX_RCS_THRUSTERS],
        }
    }
}

/// The configuration of one flying body during a phase: which stages fly together, which
/// tank feeds the burning engines, and the fixed loads of the other tanks.
#[derive(Clone, Debug)]
pub struct BodyConfig {
    /// The attached stages (bottom first).
    pub stages: Vec<Stage>,
    /// `(stage index, tank index)` of the tank whose propellant is the state `m_prop` and
    /// which feeds that stage's engines; `None` for an unpowered body.
    pub burning: Option<(usize, usize)>,
    /// Propellant in every tank `[stage][tank]` (kg); the burning tank's entry is ignored
    /// (the state holds it).
    pub loads_kg: Vec<Vec<f64>>,
    /// Index of the stage whose aerodynamics apply (usually the bottom stage of the stack).
    pub aero_stage: Option<usize>,
}

/// Everything computed in one evaluation, for the rates and for the outputs.
#[derive(Copy, Clone, Debug)]
pub struct Evaluation<S: Scalar = f64> {
    /// Geodetic latitude (rad), longitude (rad), altitude above the ellipsoid (m).
    pub lat: S,
    /// Longitude (rad).
    pub lon: S,
    /// Altitude above the ellipsoid (m).
    pub alt: S,
    /// Altitude used by atmosphere and wind (m).
    pub reference_altitude: S,
    /// Atmosphere at the position.
    pub atmosphere: AtmosphereState<S>,
    /// Wind in N (m/s).
    pub wind_n: Vec3<Ned, S>,
    /// T_BN.
    pub t_bn: Rotation<Ned, Body, S>,
    /// Earth-relative flight-path angles (speed, γ, χ).
    pub flight_path: FlightPathAngles<S>,
    /// Air-relative speed and effective α*, β*.
    pub aero_angles: AeroAngles<S>,
    /// Mach number.
    pub mach: S,
    /// Dynamic pressure (Pa).
    pub qbar: S,
    /// Total mass (kg).
    pub mass: S,
    /// Aerodynamic force in B (N).
    pub aero_force_b: Vec3<Body, S>,
    /// Aerodynamic coefficients (database order) if the body has aerodynamics.
    pub coefficients: [S; 6],
    /// Thrust force in B (N).
    pub thrust_b: Vec3<Body, S>,
    /// Propellant mass flow out of the burning tank (kg/s, ≥ 0): the engines', plus that of
    /// RCS thrusters fed by the same tank; the rate of the state `m_prop` is its negative.
    pub mass_flow: S,
    /// Gravitation in N (m/s²).
    pub gravitation_n: Vec3<Ned, S>,
    /// Specific non-gravitational force in N (m/s²).
    pub specific_force_n: Vec3<Ned, S>,
    /// Thrust moment about the CG in B (N·m) (eq. 28's M_T).
    pub thrust_moment_b: Vec3<Body, S>,
    /// Gimbal angles `[δ_p, δ_y]` applied (rad): commanded, or set by the TVC attitude hold.
    pub gimbal: [S; 2],
    /// RCS propellant flow (kg/s) of all firing thrusters; the part of RCS systems that name
    /// their tank is drawn from it (and included in `mass_flow`), the rest is reported only.
    pub rcs_mass_flow: S,
    /// Total moment about the CG in B (N·m) (6-DOF).
    pub moment_b: Vec3<Body, S>,
}

/// The output quantities an output evaluation ([`SixDof::evaluate_outputs`]) computes beyond
/// what the rates need: each flag is a group of [`Evaluation`] fields with work of its own.
/// A group left out is NaN, unless the rates compute it anyway (e.g. α, β for aerodynamics
/// that reads them, the atmosphere for a body that needs the air); a group computed is
/// bitwise that of the full evaluation ([`SixDof::evaluate`], [`OutputNeeds::ALL`]).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct OutputNeeds {
    /// Geodetic latitude and longitude (`lat`, `lon`: two `atan2`).
    pub lat_lon: bool,
    /// Flight-path angles (`flight_path`: speed, γ, χ).
    pub flight_path: bool,
    /// Airspeed (`aero_angles.airspeed`), and with `air` Mach and dynamic pressure.
    pub airspeed: bool,
    /// α and β (`aero_angles.alpha`, `.beta`: an `atan2` and an `asin`), with the airspeed.
    pub aero_angles: bool,
    /// The atmosphere state (`atmosphere`), and with the airspeed Mach and dynamic pressure.
    pub air: bool,
}

impl OutputNeeds {
    /// Every group: the full evaluation.
    pub const ALL: Self = Self {
        lat_lon: true,
        flight_path: true,
        airspeed: true,
        aero_angles: true,
        air: true,
    };
    /// No group beyond the rates' own quantities.
    pub const NONE: Self = Self {
        lat_lon: false,
        flight_path: false,
        airspeed: false,
        aero_angles: false,
        air: false,
    };

    /// The groups of both.
    pub fn union(self, o: Self) -> Self {
        Self {
            lat_lon: self.lat_lon || o.lat_lon,
            flight_path: self.flight_path || o.flight_path,
            airspeed: self.airspeed || o.airspeed,
            aero_angles: self.aero_angles || o.aero_angles,
            air: self.air || o.air,
        }
    }
}

/// `ω_E × v` for the Earth rate about z (resolved in E).
#[inline]
fn earth_cross<S: Scalar>(w: S, v: &Vec3<Ecef, S>) -> Vec3<Ecef, S> {
    Vec3::new(-w * v.y(), w * v.x(), S::c(0.0))
}

/// Translational rates shared by both models: `(ṙ_E, v̇_N)` for CG position `r_e`, velocity
/// `v_n`, at geodetic (lat, alt) with T_NE, given the specific force and gravitation in N.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn translational_rates<S: Scalar>(
    env: &Environment,
    r_e: &Vec3<Ecef, S>,
    v_n: &Vec3<Ned, S>,
    lat: S,
    alt: S,
    t_ne: &Rotation<Ecef, Ned, S>,
    specific_force_n: &Vec3<Ned, S>,
    gravitation_n: &Vec3<Ned, S>,
) -> (Vec3<Ecef, S>, Vec3<Ned, S>) {
    let pos = crate::world::ellipsoid::GeodeticPosition::new(lat, S::c(0.0), alt);
    let rates = geodetic_rates(&env.ellipsoid, &pos, v_n);
    let (sl, cl) = lat.sin_cos();
    let w_ne = Vec3::<Ned, S>::new(rates.lon_dot * cl, -rates.lat_dot, -rates.lon_dot * sl);
    translational_rates_with(env, r_e, v_n, t_ne, &w_ne, specific_force_n, gravitation_n)
}

/// [`translational_rates`] with the transport rate ω_NE^N already known.
#[inline]
fn translational_rates_with<S: Scalar>(
    env: &Environment,
    r_e: &Vec3<Ecef, S>,
    v_n: &Vec3<Ned, S>,
    t_ne: &Rotation<Ecef, Ned, S>,
    w_ne: &Vec3<Ned, S>,
    specific_force_n: &Vec3<Ned, S>,
    gravitation_n: &Vec3<Ned, S>,
) -> (Vec3<Ecef, S>, Vec3<Ned, S>) {
    let w = S::c(env.planet.rotation_rate_rad_s);
    let t_en = t_ne.transpose();
    let v_e = t_en * *v_n;
    let a_e = t_en * (*specific_force_n + *gravitation_n)
        - earth_cross(w, &v_e) * S::c(2.0)
        - earth_cross(w, &earth_cross(w, r_e));
    (v_e, *t_ne * a_e - w_ne.cross(v_n))
}

/// Angular rates of the NED frame at one environment sample, all resolved in N: the
/// transport rate ω_NE^N = [φ̇ cos λ, −λ̇, −φ̇ sin λ], the Earth rate ω_EI^N = ω_E [cos λ, 0,
/// −sin λ] and ω_NI^N = ω_NE^N + ω_EI^N (eq. 21's ω_NI). Uses the sines, cosines and radii of
/// curvature the ECEF → geodetic conversion already produced (no trigonometric call).
#[derive(Copy, Clone, Debug)]
struct FrameRates<S: Scalar> {
    w_ne: Vec3<Ned, S>,
    w_ei: Vec3<Ned, S>,
    w_ni: Vec3<Ned, S>,
}

#[inline]
fn frame_rates<S: Scalar>(
    env: &Environment,
    fix: &crate::world::ellipsoid::GeodeticFix<S>,
    v_n: &Vec3<Ned, S>,
) -> FrameRates<S> {
    let h = fix.position.alt;
    // Eq. 13 (geodetic λ̇, φ̇), as kinematics::position::geodetic_rates.
    let lat_dot = v_n.x() / (fix.meridian_radius(&env.ellipsoid) + h);
    let lon_dot = v_n.y() / ((fix.prime_vertical_radius + h) * fix.cos_lat);
    let (sl, cl) = (fix.sin_lat, fix.cos_lat);
    let we = S::c(env.planet.rotation_rate_rad_s);
    let w_ne = Vec3::<Ned, S>::new(lon_dot * cl, -lat_dot, -lon_dot * sl);
    let w_ei = Vec3::<Ned, S>::new(we * cl, S::c(0.0), -we * sl);
    FrameRates {
        w_ne,
        w_ei,
        w_ni: w_ne + w_ei,
    }
}

impl BodyConfig {
    /// Whether the forces read the air data (atmosphere state): the aerodynamic stage has an
    /// aerodynamic model, or a tank feeds engines (thrust depends on the ambient pressure).
    /// When not, derivative evaluations skip the atmosphere model
    /// ([`Environment::evaluate_for_rates`]).
    pub fn needs_air(&self) -> bool {
        self.burning.is_some()
            || self
                .aero_stage
                .and_then(|k| self.stages.get(k))
                .is_some_and(|st| st.aero.is_some())
    }

    /// The aerodynamic stage's coefficient build-up if it has control surfaces: what the
    /// surface attitude hold ([`AttitudeHold::Surfaces`]) steers.
    pub fn surface_database(&self) -> Option<&AeroDatabase> {
        match self
            .aero_stage
            .and_then(|k| self.stages.get(k))
            .and_then(|st| st.aero.as_ref())
        {
            Some(AeroModel::BuildUp(db)) if !db.surfaces.is_empty() => Some(db),
            _ => None,
        }
    }

    /// The dry structure of a body that is one stage without loaded tanks (a brick, a ball, a
    /// coasting stage), whose mass properties are its own.
    #[inline]
    fn lone_dry_structure(&self) -> Option<&MassProperties<f64>> {
        let [st] = self.stages.as_slice() else {
            return None;
        };
        let loaded = st.tanks.iter().enumerate().any(|(ti, _)| {
            self.burning == Some((0, ti))
                || self
                    .loads_kg
                    .first()
                    .and_then(|l| l.get(ti))
                    .is_none_or(|m| *m > 0.0)
        });
        (!loaded).then_some(&st.dry)
    }

    /// Propellant of tank `ti` of stage `si`: `m_prop` for the burning tank, else its load.
    fn tank_load<S: Scalar>(&self, si: usize, ti: usize, m_prop: S) -> Result<S, DynamicsError> {
        if self.burning == Some((si, ti)) {
            return Ok(m_prop);
        }
        self.loads_kg
            .get(si)
            .and_then(|l| l.get(ti))
            .copied()
            .map(S::c)
            .ok_or(DynamicsError::MissingLoad {
                stage: si,
                tank: ti,
            })
    }

    /// Mass properties at burning-tank propellant `m_prop` (kg).
    #[inline(always)]
    pub fn mass_properties<S: Scalar>(
        &self,
        m_prop: S,
    ) -> Result<MassProperties<S>, DynamicsError> {
        // A single dry structure without loaded tanks (a brick, a ball, a coasting stage):
        // its own properties, without composing (equal to the composite up to round-off).
        // Inlined, so that this common case costs no call and no copy of the result.
        if let Some(dry) = self.lone_dry_structure() {
            return Ok(lift_props(dry));
        }
        self.composite_mass_properties(m_prop)
    }

    /// [`BodyConfig::mass_properties`] of a body of several parts, composed.
    #[inline(never)]
    fn composite_mass_properties<S: Scalar>(
        &self,
        m_prop: S,
    ) -> Result<MassProperties<S>, DynamicsError> {
        // Allocation-free: parts on the stack (dry structures and loaded tanks).
        let mut parts: [MassProperties<S>; MAX_MASS_PARTS] =
            [lift_props(&MassProperties::<f64>::ZERO); MAX_MASS_PARTS];
        let mut n = 0;
        for (si, st) in self.stages.iter().enumerate() {
            if n == MAX_MASS_PARTS {
                return Err(DynamicsError::TooManyParts);
            }
            parts[n] = lift_props(&st.dry);
            n += 1;
            for (ti, t) in st.tanks.iter().enumerate() {
                let m = self.tank_load(si, ti, m_prop)?;
                if m.value() > 0.0 {
                    if n == MAX_MASS_PARTS {
                        return Err(DynamicsError::TooManyParts);
                    }
                    parts[n] = t.tank.propellant(m);
                    n += 1;
                }
            }
        }
        Ok(MassProperties::composite(&parts[..n])?)
    }

    /// The mass (kg) and CG (m, in B) of [`BodyConfig::mass_properties`], bitwise (the same
    /// parts summed in the same order as `MassProperties::composite`), without the inertia:
    /// what the point-mass model needs, without building the parts' inertia tensors (on
    /// dual numbers the parts array alone is kilobytes per evaluation).
    pub fn mass_and_cg<S: Scalar>(&self, m_prop: S) -> Result<(S, Vec3<Body, S>), DynamicsError> {
        if let Some(dry) = self.lone_dry_structure() {
            return Ok((S::c(dry.mass_kg), dry.cg_b.lift()));
        }
        let mut n = 0;
        let mut m = S::c(0.0);
        let mut moment = Vec3::<Body, S>::zeros();
        for (si, st) in self.stages.iter().enumerate() {
            if n == MAX_MASS_PARTS {
                return Err(DynamicsError::TooManyParts);
            }
            let dry_m = S::c(st.dry.mass_kg);
            m += dry_m;
            moment += st.dry.cg_b.lift::<S>() * dry_m;
            n += 1;
            for (ti, t) in st.tanks.iter().enumerate() {
                let mt = self.tank_load(si, ti, m_prop)?;
                if mt.value() > 0.0 {
                    if n == MAX_MASS_PARTS {
                        return Err(DynamicsError::TooManyParts);
                    }
                    let p = t.tank.propellant(mt);
                    m += p.mass_kg;
                    moment += p.cg_b * p.mass_kg;
                    n += 1;
                }
            }
        }
        if n == 0 {
            return Err(crate::vehicle::mass::MassError::Empty.into());
        }
        Ok((m, moment * m.recip()))
    }
}

fn lift_props<S: Scalar>(p: &MassProperties<f64>) -> MassProperties<S> {
    MassProperties {
        mass_kg: S::c(p.mass_kg),
        cg_b: p.cg_b.lift(),
        inertia_cg: crate::vehicle::mass::InertiaTensor(p.inertia_cg.0.map(S::c)),
    }
}

/// Forces on a body at a given attitude: shared by both models. With `OUT = false` (the
/// rates-only evaluations) quantities that only the outputs use are not computed and are NaN
/// in the [`Evaluation`]: the flight-path angles, and without aerodynamics the aerodynamic
/// angles, Mach and dynamic pressure. With `OUT = true` those of `needs` are computed.
#[allow(clippy::type_complexity)]
#[inline(always)]
fn forces<S: Scalar, const OUT: bool, const INERTIA: bool>(
    s: &crate::env::environment::EnvironmentSample<S>,
    body: &BodyConfig,
    v_n: &Vec3<Ned, S>,
    m_prop: S,
    attitude: Attitude<'_, S>,
    controls: &Controls<S>,
    omega_be_b: &Vec3<Body, S>,
    omega_bi_b: &Vec3<Body, S>,
    needs: OutputNeeds,
) -> Result<
    (
        Evaluation<S>,
        MassProperties<S>,
        Vec3<Body, S>,
        Vec3<Body, S>,
    ),
    DynamicsError,
> {
    let v_air_n = *v_n - s.wind_n;
    let t_bn = match attitude {
        Attitude::Imposed => match (&controls.thrust_axis_i, &controls.euler) {
            (Some(d_i), _) => {
                let t_ni = s.t_ne * s.t_ei();
                t_bn_from_thrust_axis(&(t_ni * *d_i), &s.t_ne)?
            }
            (None, Some(e)) => e.to_rotation(),
            (None, None) => {
                let fa = FlightPathAngles::from_v_ned(&v_air_n);
                t_bn_from_flight_angles(
                    fa.chi,
                    fa.gamma,
                    controls.mu,
                    controls.alpha,
                    controls.beta,
                )
            }
        },
        Attitude::State(t) => *t,
    };
    // The point-mass model needs no inertia (`INERTIA = false`): mass and CG only, and an
    // inertia of NaN in the returned properties.
    let props = if INERTIA {
        body.mass_properties(m_prop)?
    } else {
        let (mass_kg, cg_b) = body.mass_and_cg(m_prop)?;
        MassProperties {
            mass_kg,
            cg_b,
            inertia_cg: crate::vehicle::mass::InertiaTensor(nalgebra::Matrix3::from_element(S::c(
                f64::NAN,
            ))),
        }
    };
    let aero = body
        .aero_stage
        .and_then(|k| body.stages.get(k))
        .and_then(|st| st.aero.as_ref());
    let nan = S::c(f64::NAN);
    let v_air_b = t_bn * v_air_n;
    let aero_angles = match aero {
        _ if OUT && needs.aero_angles => AeroAngles::from_v_air_body(&v_air_b),
        Some(m) if m.reads_aero_angles() => AeroAngles::from_v_air_body(&v_air_b),
        // The aerodynamics (or the outputs) reads the airspeed only (T_BW comes from
        // `v_air_b` below): bitwise `from_v_air_body`'s airspeed, no `atan2`/`asin` for the
        // angles.
        Some(_) => AeroAngles {
            airspeed: v_air_b.norm(),
            alpha: nan,
            beta: nan,
        },
        None if OUT && needs.airspeed => AeroAngles {
            airspeed: v_air_b.norm(),
            alpha: nan,
            beta: nan,
        },
        None => AeroAngles {
            airspeed: nan,
            alpha: nan,
            beta: nan,
        },
    };
    let at = &s.atmosphere;
    let mach = aero_angles.airspeed / at.speed_of_sound;
    let qbar = at.density * aero_angles.airspeed * aero_angles.airspeed * 0.5;
    // The angles of the aerodynamics, and whether they are those of `v_air_b` (then T_BW is
    // built from the velocity components, not from the angles' sines and cosines).
    let (alpha, beta, from_v_air) = match attitude {
        // The commanded angles define the attitude; use them exactly (identical up to
        // round-off to those recomputed from v_air).
        Attitude::Imposed if controls.euler.is_none() && controls.thrust_axis_i.is_none() => {
            (controls.alpha, controls.beta, false)
        }
        Attitude::Imposed => (aero_angles.alpha, aero_angles.beta, true),
        Attitude::State(_) => (aero_angles.alpha, aero_angles.beta, true),
    };
    let mut aero_force_b = Vec3::zeros();
    let mut aero_moment_b = Vec3::zeros();
    let mut coefficients = [S::c(0.0); 6];
    if let Some(k) = body.aero_stage
        && let Some(model) = body.stages.get(k).and_then(|s| s.aero.as_ref())
        && aero_angles.airspeed.value() > 0.0
    {
        // Surface-position limits of the database (actuators saturate at their stops).
        let mut deflection = controls.deflection;
        if let crate::vehicle::aero::AeroModel::BuildUp(db) = model {
            for (d, surf) in deflection.iter_mut().zip(&db.surfaces) {
                *d = d.clamped(surf.limits_rad[0], surf.limits_rad[1]);
            }
        }
        let input = AeroInput {
            mach,
            alpha,
            beta,
            airspeed: aero_angles.airspeed,
            qbar,
            altitude: s.altitude,
            reynolds: S::c(0.0),
            omega_b: *omega_be_b,
            deflection,
        };
        let t_bw_given = if from_v_air {
            crate::kinematics::transforms::t_bw_from_v_air_body(&v_air_b)
        } else {
            None
        };
        let out = model.evaluate_in(&input, t_bw_given, &props.cg_b)?;
        aero_force_b = out.force_b;
        aero_moment_b = out.moment_cg_b;
        coefficients = out.coefficients;
    }
    let mut thrust_b = Vec3::zeros();
    let mut thrust_moment_b = Vec3::zeros();
    let mut mass_flow = S::c(0.0);
    // Jet damping M_C2 = −Σ ṁ_e r_e × (ω × r_e), r_e the nozzle rel. the CG (zero in 3-DOF,
    // where ω is not a state and zero is passed).
    let mut m_jet = Vec3::<Body, S>::zeros();
    if let Some((si, _)) = body.burning
        && m_prop.value() > 0.0
        && controls.throttle.value() > 0.0
        && let Some(stage) = body.stages.get(si)
    {
        let cmd = EngineCommand {
            throttle: controls.throttle,
            gimbal_rad: controls.gimbal,
            burn_time_s: controls.burn_time_s,
        };
        for fe in &stage.engines {
            let o = fe.engine.output(&cmd, at.pressure, &props.cg_b)?;
            thrust_b += o.force_b;
            thrust_moment_b += o.moment_cg_b;
            mass_flow += o.mass_flow_kg_s;
            let r = fe.engine.position_b.lift::<S>() - props.cg_b;
            m_jet -= r.cross(&omega_bi_b.cross(&r)) * o.mass_flow_kg_s;
        }
    }
    // Reaction control: duty cycles (fraction of full thrust averaged over the step) of the
    // attached stages' thrusters, in stage order. An RCS that names its tank draws its flow
    // through the propellant state: its tank must then be the burning tank (the state), and
    // the thrusters stop when it is empty; an RCS without a tank only reports its flow.
    let mut rcs_force_b = Vec3::<Body, S>::zeros();
    let mut rcs_moment_b = Vec3::<Body, S>::zeros();
    let mut rcs_mass_flow = S::c(0.0);
    let mut k = 0;
    for (si, st) in body.stages.iter().enumerate() {
        if let Some(rcs) = &st.rcs {
            let drawn = rcs.tank.map(|ti| (si, ti));
            let fed = match drawn {
                None => true,
                Some(tank) => body.burning == Some(tank),
            };
            for th in &rcs.thrusters {
                if let Some(d) = controls.rcs_duty.get(k) {
                    let d = d.clamped(0.0, 1.0);
                    if d.value() > 0.0 {
                        if !fed {
                            return Err(DynamicsError::RcsTankNotBurning {
                                stage: si,
                                tank: drawn.map_or(0, |t| t.1),
                            });
                        }
                        if drawn.is_some() && m_prop.value() <= 0.0 {
                            k += 1;
                            continue;
                        }
                        let f = th.direction_b.lift::<S>() * (d * th.thrust_n);
                        rcs_force_b += f;
                        rcs_moment_b += (th.position_b.lift::<S>() - props.cg_b).cross(&f);
                        let flow = d * (th.thrust_n / (th.isp_s * crate::vehicle::propulsion::G0));
                        rcs_mass_flow += flow;
                        if drawn.is_some() {
                            mass_flow += flow;
                        }
                    }
                }
                k += 1;
            }
        }
    }
    let force_b = aero_force_b + thrust_b + rcs_force_b;
    let specific_force_n = t_bn.transpose() * force_b * props.mass_kg.recip();
    let moment_b = aero_moment_b + thrust_moment_b + controls.moment_b + rcs_moment_b;
    let flight_path = if OUT && needs.flight_path {
        FlightPathAngles::from_v_ned(v_n)
    } else {
        FlightPathAngles {
            speed: nan,
            gamma: nan,
            chi: nan,
        }
    };
    let eval = Evaluation {
        lat: s.geodetic.lat,
        lon: s.geodetic.lon,
        alt: s.geodetic.alt,
        reference_altitude: s.altitude,
        atmosphere: s.atmosphere,
        wind_n: s.wind_n,
        t_bn,
        flight_path,
        aero_angles: AeroAngles {
            airspeed: aero_angles.airspeed,
            alpha,
            beta,
        },
        mach,
        qbar,
        mass: props.mass_kg,
        aero_force_b,
        coefficients,
        thrust_b,
        mass_flow,
        thrust_moment_b,
        gimbal: controls.gimbal,
        rcs_mass_flow,
        gravitation_n: s.gravitation_n,
        specific_force_n,
        moment_b,
    };
    Ok((eval, props, moment_b, m_jet))
}

/// Smallest sine of the angle between a commanded thrust axis and the Earth's axis: closer
/// to parallel, the roll reference of [`t_bn_from_thrust_axis`] (and its derivatives, which
/// grow as 1/sin) is ill-conditioned, so it is an error (0.06 mrad).
pub const THRUST_AXIS_MIN_SIN: f64 = 1e-6;

/// T_BN for a body x axis along `d_n` (resolved in N, any non-zero length), the body y axis
/// along `ẑ_E × x_B` (perpendicular to the Earth's axis ẑ_E, here `T_NE`'s third column) and
/// z completing the triad. Smooth except where the axis is parallel to the Earth's axis (an
/// error, not a silent choice); the roll this fixes is irrelevant to a point mass without lift.
pub fn t_bn_from_thrust_axis<S: Scalar>(
    d_n: &Vec3<Ned, S>,
    t_ne: &Rotation<Ecef, Ned, S>,
) -> Result<Rotation<Ned, Body, S>, DynamicsError> {
    let n = d_n.norm();
    let k = *t_ne * Vec3::<Ecef, S>::new(S::c(0.0), S::c(0.0), S::c(1.0));
    let y = k.cross(d_n);
    let ny = y.norm();
    // |ẑ_E × x̂_B| = sin of the angle between the axis and the Earth's axis.
    let regular = n.value() > 0.0 && ny.value() > THRUST_AXIS_MIN_SIN * n.value(); // false for NaN
    if !regular {
        return Err(DynamicsError::ThrustAxis(n.value()));
    }
    let x = *d_n * n.recip();
    let y = y * ny.recip();
    let z = x.cross(&y);
    Ok(Rotation::from_matrix_unchecked(nalgebra::Matrix3::new(
        x.x(),
        x.y(),
        x.z(),
        y.x(),
        y.y(),
        y.z(),
        z.x(),
        z.y(),
        z.z(),
    )))
}

#[derive(Copy, Clone)]
enum Attitude<'a, S: Scalar> {
    Imposed,
    State(&'a Rotation<Ned, Body, S>),
}

/// The 3-DOF point-mass model (7 states).
#[derive(Clone, Debug)]
pub struct ThreeDof {
    /// Environment.
    pub env: Environment,
    /// The flying body.
    pub body: BodyConfig,
}

impl ThreeDof {
    /// State derivative and the evaluation behind it.
    pub fn evaluate<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 7>,
        controls: &Controls<S>,
    ) -> Result<(SVector<S, 7>, Evaluation<S>), DynamicsError> {
        self.evaluate_impl::<S, true>(t, x, controls)
    }

    /// As [`ThreeDof::evaluate`] (bitwise the same derivative) for integration: quantities
    /// only outputs use are NaN in the evaluation (see [`SixDof::evaluate_rates`]).
    pub fn evaluate_rates<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 7>,
        controls: &Controls<S>,
    ) -> Result<(SVector<S, 7>, Evaluation<S>), DynamicsError> {
        self.evaluate_impl::<S, false>(t, x, controls)
    }

    /// The state derivative alone (bitwise that of [`ThreeDof::evaluate`]), for callers that
    /// need no evaluation: the optimizer's derivative passes, where the evaluation's many
    /// dual-number fields would only be built and copied.
    #[inline]
    pub fn rates<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 7>,
        controls: &Controls<S>,
    ) -> Result<SVector<S, 7>, DynamicsError> {
        self.evaluate_impl::<S, false>(t, x, controls)
            .map(|(dx, _)| dx)
    }

    #[inline]
    fn evaluate_impl<S: Scalar, const OUT: bool>(
        &self,
        t: S,
        x: &SVector<S, 7>,
        controls: &Controls<S>,
    ) -> Result<(SVector<S, 7>, Evaluation<S>), DynamicsError> {
        let r_e = Vec3::<Ecef, S>::new(x[0], x[1], x[2]);
        let v_n = Vec3::<Ned, S>::new(x[3], x[4], x[5]);
        let m_prop = x[6];
        let s = if OUT {
            self.env.evaluate(t, &r_e, None, &controls.gust_n)?
        } else {
            self.env
                .evaluate_for_rates(t, &r_e, None, &controls.gust_n, self.body.needs_air())?
        };
        let t_ne = s.t_ne;
        let (ev, _, _, _) = forces::<S, OUT, false>(
            &s,
            &self.body,
            &v_n,
            m_prop,
            Attitude::Imposed,
            controls,
            &Vec3::zeros(),
            &Vec3::zeros(),
            OutputNeeds::ALL,
        )?;
        let fr = frame_rates(&self.env, &s.fix, &v_n);
        let (r_dot, v_dot) = translational_rates_with(
            &self.env,
            &r_e,
            &v_n,
            &t_ne,
            &fr.w_ne,
            &ev.specific_force_n,
            &ev.gravitation_n,
        );
        let dx = SVector::<S, 7>::from([
            r_dot.x(),
            r_dot.y(),
            r_dot.z(),
            v_dot.x(),
            v_dot.y(),
            v_dot.z(),
            -ev.mass_flow,
        ]);
        Ok((dx, ev))
    }
}

/// Natural frequency of the 6-DOF attitude hold (rad/s): fast against a launcher's pitch
/// programme (tracking lag 2/ωₙ = 0.05 s), within RK4's stability at 0.05 s (ωₙ·h = 2 < 2.78).
pub const ATTITUDE_HOLD_OMEGA_RAD_S: f64 = 40.0;

/// Natural frequency of the attitude hold through TVC (rad/s): a launcher's gimbal authority
/// (a few degrees on a stack of ~1e8 kg·m²) supports a bandwidth of a few rad/s, not 40.
pub const TVC_HOLD_OMEGA_RAD_S: f64 = 2.0;

/// Natural frequency of the attitude hold through RCS (rad/s): thruster authority is small
/// (angular accelerations of ~0.1–1 rad/s²), and the duty cycles are held over a step, so the
/// bandwidth must stay well below 1/step (ωₙ h = 0.04 at 0.02 s).
pub const RCS_HOLD_OMEGA_RAD_S: f64 = 2.0;

/// Natural frequency of the attitude hold through aerodynamic surfaces (rad/s): surface
/// authority is moderate (the winged-cone's elevons give ~0.1 rad/s² per degree at q̄ ≈ 50 kPa,
/// a few rad/s² at their ±20° stops), and real surface actuators have bandwidths of ~10–20
/// rad/s, which the (here ideal) actuation must stay well below. 3 rad/s is a typical
/// short-period bandwidth; the tracking lag of a flight path turning at γ̇ is 2γ̇/ωₙ.
pub const SURFACE_HOLD_OMEGA_RAD_S: f64 = 3.0;

/// Smallest air-relative speed (m/s) at which the attitude hold on aerodynamic angles takes
/// its target from the air-relative flight path: below it the direction of v_air, and so the
/// target attitude, is set by round-off and the wind model rather than by the flight (the
/// flight path turns at ~g/V, beyond 1e4 rad/s), and the hold is an error
/// ([`DynamicsError::FlightPathUndefined`]) rather than a silent convention.
pub const AERO_HOLD_MIN_AIRSPEED_M_S: f64 = 1e-3;

/// Smallest singular value of the scaled surface effectiveness (see [`surface_allocation`]),
/// relative to the largest, that counts as a direction the surfaces control. The eigenvalues
/// σ² of the 3×3 Gram matrix carry round-off of ~1e-16 σ²_max (σ ~ 1e-8 σ_max), below this
/// floor; a direction with 1e-6 of the best authority would need 1e6 times the travel.
pub const SURFACE_RANK_RTOL: f64 = 1e-6;

/// The natural frequency of the hold through `hold` (rad/s).
fn hold_omega(hold: AttitudeHold) -> f64 {
    match hold {
        AttitudeHold::IdealMoment => ATTITUDE_HOLD_OMEGA_RAD_S,
        AttitudeHold::Tvc => TVC_HOLD_OMEGA_RAD_S,
        AttitudeHold::Rcs => RCS_HOLD_OMEGA_RAD_S,
        AttitudeHold::Surfaces => SURFACE_HOLD_OMEGA_RAD_S,
    }
}

/// The attitude T_BN,cmd the 6-DOF hold tracks, `None` without one: `controls.euler`, or with
/// `controls.hold_aero_angles` T_BK̄(α, β) · T_K̄K(μ) · T_KN(χ_a, γ_a) (eqs. 7–8) of the
/// air-relative velocity `v_n − wind_n` — the function and inputs the 3-DOF's attitude uses
/// ([`t_bn_from_flight_angles`]). Errors: both targets given; an air-relative speed below
/// [`AERO_HOLD_MIN_AIRSPEED_M_S`] (the 3-DOF instead takes the `atan2` convention χ = γ = 0
/// there, harmless for an attitude imposed for an instant, not for one a hold steers to).
/// At γ_a = ±90° χ_a is the `atan2` value (as in the 3-DOF; see `kinematics::angles`).
#[inline]
fn hold_target<S: Scalar>(
    controls: &Controls<S>,
    v_n: &Vec3<Ned, S>,
    wind_n: &Vec3<Ned, S>,
) -> Result<Option<Rotation<Ned, Body, S>>, DynamicsError> {
    match (&controls.euler, controls.hold_aero_angles) {
        (None, false) => Ok(None),
        (Some(e), false) => Ok(Some(e.to_rotation())),
        (None, true) => aero_hold_target(controls, v_n, wind_n).map(Some),
        (Some(_), true) => Err(DynamicsError::HoldTargetAmbiguous),
    }
}

/// The aerodynamic-angle target of [`hold_target`]. Out of line: inlined, its code made the
/// derivative of the other cases slower (by ~11 % in instructions on the NESC brick).
#[inline(never)]
fn aero_hold_target<S: Scalar>(
    controls: &Controls<S>,
    v_n: &Vec3<Ned, S>,
    wind_n: &Vec3<Ned, S>,
) -> Result<Rotation<Ned, Body, S>, DynamicsError> {
    let fa = FlightPathAngles::from_v_ned(&(*v_n - *wind_n));
    let v = fa.speed.value();
    // NaN is an error too.
    if v.is_nan() || v < AERO_HOLD_MIN_AIRSPEED_M_S {
        return Err(DynamicsError::FlightPathUndefined(v));
    }
    Ok(t_bn_from_flight_angles(
        fa.chi,
        fa.gamma,
        controls.mu,
        controls.alpha,
        controls.beta,
    ))
}

/// The moment about the CG (N·m, in B) for which eq. 22b gives the angular acceleration
/// `accel`: I·accel + ω × Iω + İω − M_C2 (eqs. 22b, 24; İ at its real part).
#[inline]
fn required_moment<S: Scalar>(
    inertia: &Matrix3<S>,
    i_dot: &Matrix3<f64>,
    w_bi: &Vec3<Body, S>,
    accel: &Vec3<Body, S>,
    m_jet: &Vec3<Body, S>,
) -> Vec3<Body, S> {
    let iw = Vec3::<Body, S>::from_raw(*inertia * w_bi.into_raw());
    Vec3::<Body, S>::from_raw(*inertia * accel.into_raw())
        + w_bi.cross(&iw)
        + Vec3::<Body, S>::from_raw(i_dot.map(S::c) * w_bi.into_raw())
        - *m_jet
}

/// The hold law: the commanded angular acceleration (rad/s², in B) that tracks `target`
/// critically damped at natural frequency `wn`. The error rotation
/// R = T_BN,cmd · T_BNᵀ ≈ I − [φ×] (passive) says the body must turn by φ (in B), so
/// ω̇_cmd = ωₙ² φ − 2ωₙ ω_BN, with ω_BN = ω_BI − T_BN ω_NI (eq. 21's rates relative to N).
#[inline]
fn hold_law<S: Scalar>(
    target: &Rotation<Ned, Body, S>,
    t_bn: &Rotation<Ned, Body, S>,
    w_bn: &Vec3<Body, S>,
    wn: f64,
) -> Vec3<Body, S> {
    let r = *target.matrix() * t_bn.matrix().transpose();
    let h = S::c(0.5);
    let phi = Vec3::<Body, S>::new(
        (r[(1, 2)] - r[(2, 1)]) * h,
        (r[(2, 0)] - r[(0, 2)]) * h,
        (r[(0, 1)] - r[(1, 0)]) * h,
    );
    let wn = S::c(wn);
    phi * (wn * wn) - *w_bn * (wn * S::c(2.0))
}

/// Surface deflections (rad) of the surface attitude hold: the scheduled deflections
/// δ₀ = `at.deflection` (at their limits) plus the allocation of the moment `need` (N·m, in B,
/// about the CG `cg_b`) still missing at δ₀,
/// δ = δ₀ + H (B H)⁺ ΔM, B = ∂M_aero/∂δ (eq. 33 with the MRP → CG transfer, through the
/// build-up of eq. 35) at `at`, H = diag of the surfaces' half travels (the weighting: each
/// surface moves in proportion to its travel). B is exact — the database evaluated once on
/// dual numbers seeded on the deflections, at the real parts of `at` — and enters as a
/// constant (its derivatives are not propagated, as for İ), while ΔM keeps those of the
/// scalar. The pseudo-inverse is taken through the 3×3 Gram matrix (B H)(B H)ᵀ, dropping
/// directions below [`SURFACE_RANK_RTOL`]: with rank < 3 (say an elevator alone) the
/// uncontrollable axes get what the least-squares solution gives (none of their moment), and
/// without authority (q̄ = 0) δ = δ₀. Limits by redistribution: surfaces the solution drives
/// past a stop are fixed there, their moment is taken off ΔM and the rest re-allocated to the
/// free surfaces (at most one round per surface). Allocation-free (stack arrays of
/// [`MAX_SURFACES`]).
///
/// # Errors
/// The database's evaluation errors ([`DynamicsError::Aero`]).
pub fn surface_allocation<S: Scalar>(
    db: &AeroDatabase,
    at: &AeroInput<S>,
    cg_b: &Vec3<Body, S>,
    need: &Vec3<Body, S>,
) -> Result<[S; MAX_SURFACES], DynamicsError> {
    let n = db.surfaces.len().min(MAX_SURFACES);
    let mut delta0 = at.deflection;
    for (d, surf) in delta0.iter_mut().zip(&db.surfaces) {
        *d = d.clamped(surf.limits_rad[0], surf.limits_rad[1]);
    }
    let b =
        surface_effectiveness(db, at, cg_b, &delta0).map_err(|e| DynamicsError::Aero(e.into()))?;
    // Scaled columns B H and the free (not yet saturated, movable) surfaces.
    let mut cols = [nalgebra::Vector3::<f64>::zeros(); MAX_SURFACES];
    let mut free = [false; MAX_SURFACES];
    for (i, surf) in db.surfaces.iter().enumerate().take(n) {
        let [lo, hi] = surf.limits_rad;
        let half = 0.5 * (hi - lo);
        cols[i] = nalgebra::Vector3::new(b[0][i], b[1][i], b[2][i]) * half;
        free[i] = half > 0.0;
    }
    let mut out = delta0;
    let mut rem = *need;
    for _ in 0..=n {
        let mut gram = Matrix3::<f64>::zeros();
        for (c, _) in cols.iter().zip(&free).take(n).filter(|(_, f)| **f) {
            gram += c * c.transpose();
        }
        if !gram.iter().all(|g| g.is_finite()) {
            // No silent trim: a non-finite effectiveness makes the deflections (and so the
            // aerodynamics' evaluation) fail explicitly.
            for (d, _) in out.iter_mut().zip(&free).take(n).filter(|(_, f)| **f) {
                *d = S::c(f64::NAN);
            }
            break;
        }
        let Some(gram_pinv) = psd3_pseudo_inverse(&gram) else {
            break; // no authority left: the free surfaces stay at δ₀
        };
        // Candidates of the free surfaces for the same request; then every one past a stop is
        // fixed there, its moment taken off the request, and the rest re-allocated.
        let mut stops = [None; MAX_SURFACES];
        for i in 0..n {
            if !free[i] {
                continue;
            }
            let [lo, hi] = db.surfaces[i].limits_rad;
            // Row i of H (B H)ᵀ ((B H)(B H)ᵀ)⁺ (rad per N·m).
            let p = gram_pinv * cols[i] * (0.5 * (hi - lo));
            let d = delta0[i] + rem.x() * p[0] + rem.y() * p[1] + rem.z() * p[2];
            out[i] = d;
            stops[i] = if d.value() > hi {
                Some(hi)
            } else if d.value() < lo {
                Some(lo)
            } else {
                None
            };
        }
        if stops.iter().all(Option::is_none) {
            break;
        }
        for i in 0..n {
            if let Some(stop) = stops[i] {
                out[i] = S::c(stop);
                free[i] = false;
                let dd = S::c(stop) - delta0[i];
                rem -= Vec3::new(dd * b[0][i], dd * b[1][i], dd * b[2][i]);
            } else if free[i] {
                out[i] = delta0[i];
            }
        }
    }
    Ok(out)
}

/// `B[axis][surface] = ∂M_cg/∂δ` (N·m/rad, axes of B) of the database at the real parts of
/// `at` with deflections `delta0`: one evaluation on dual numbers seeded on the deflections.
fn surface_effectiveness<S: Scalar>(
    db: &AeroDatabase,
    at: &AeroInput<S>,
    cg_b: &Vec3<Body, S>,
    delta0: &[S; MAX_SURFACES],
) -> Result<[[f64; MAX_SURFACES]; 3], crate::vehicle::aero::AeroError> {
    // As many derivative directions as the database has surfaces (the dual numbers' cost grows
    // with their width): the usual sets of one to four surfaces, else the most.
    match db.surfaces.len() {
        0 | 1 => surface_effectiveness_n::<S, 1>(db, at, cg_b, delta0),
        2 => surface_effectiveness_n::<S, 2>(db, at, cg_b, delta0),
        3 => surface_effectiveness_n::<S, 3>(db, at, cg_b, delta0),
        4 => surface_effectiveness_n::<S, 4>(db, at, cg_b, delta0),
        _ => surface_effectiveness_n::<S, MAX_SURFACES>(db, at, cg_b, delta0),
    }
}

/// [`surface_effectiveness`] on dual numbers of `N ≥ surfaces` derivative directions.
fn surface_effectiveness_n<S: Scalar, const N: usize>(
    db: &AeroDatabase,
    at: &AeroInput<S>,
    cg_b: &Vec3<Body, S>,
    delta0: &[S; MAX_SURFACES],
) -> Result<[[f64; MAX_SURFACES]; 3], crate::vehicle::aero::AeroError> {
    type D<const N: usize> = num_dual::DualSVec64<N>;
    let re = |x: S| D::<N>::from_re(x.value());
    let mut deflection = [D::<N>::from_re(0.0); MAX_SURFACES];
    for (i, (d, d0)) in deflection.iter_mut().zip(delta0).enumerate() {
        *d = if i < db.surfaces.len().min(N) {
            re(*d0).derivative(i)
        } else {
            re(*d0)
        };
    }
    let input = AeroInput {
        mach: re(at.mach),
        alpha: re(at.alpha),
        beta: re(at.beta),
        airspeed: re(at.airspeed),
        qbar: re(at.qbar),
        altitude: re(at.altitude),
        reynolds: re(at.reynolds),
        omega_b: at.omega_b.re().lift(),
        deflection,
    };
    let m = db.evaluate(&input, &cg_b.re().lift())?.moment_cg_b;
    let mut b = [[0.0; MAX_SURFACES]; 3];
    for (row, c) in b.iter_mut().zip([m.x(), m.y(), m.z()]) {
        if let Some(e) = &c.eps.0 {
            for (bij, eij) in row.iter_mut().zip(e.iter()) {
                *bij = *eij;
            }
        }
    }
    Ok(b)
}

/// Moore–Penrose pseudo-inverse of a symmetric positive semi-definite 3×3 matrix by its
/// eigen-decomposition, eigenvalues below `SURFACE_RANK_RTOL²` of the largest dropped; `None`
/// if the largest is not positive.
fn psd3_pseudo_inverse(a: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let eig = nalgebra::SymmetricEigen::new(*a);
    let max = eig.eigenvalues.max();
    if max.is_nan() || max <= 0.0 {
        return None;
    }
    let floor = SURFACE_RANK_RTOL * SURFACE_RANK_RTOL * max;
    let mut p = Matrix3::zeros();
    for k in 0..3 {
        let l = eig.eigenvalues[k];
        if l > floor {
            let v = eig.eigenvectors.column(k);
            p += v * v.transpose() / l;
        }
    }
    Some(p)
}

/// ω_NI^N at the evaluated state.
fn omega_ni_ned_now<S: Scalar>(
    env: &Environment,
    ev: &Evaluation<S>,
    v_n: &Vec3<Ned, S>,
) -> Vec3<Ned, S> {
    let rates = geodetic_rates(
        &env.ellipsoid,
        &crate::world::ellipsoid::GeodeticPosition::new(ev.lat, ev.lon, ev.alt),
        v_n,
    );
    omega_ni_ned(
        ev.lat,
        rates.lat_dot,
        rates.lon_dot,
        S::c(env.planet.rotation_rate_rad_s),
    )
}

/// The 6-DOF rigid-body model (14 states).
#[derive(Clone, Debug)]
pub struct SixDof {
    /// Environment.
    pub env: Environment,
    /// The flying body.
    pub body: BodyConfig,
}

impl SixDof {
    /// The gravity-gradient torque about the CG (N·m, in B) of the central term of the
    /// gravity field (applied when [`Environment::gravity_gradient_torque`] is set):
    /// `M = 3μ/|r|⁵ · r_B × (I r_B)`, `r_B` the position from the Earth's centre resolved in B
    /// (Markley & Crassidis, *Fundamentals of Spacecraft Attitude Determination and Control*,
    /// 2014, eq. 3.155, with the nadir vector −r/|r|; Wie, *Space Vehicle Dynamics and
    /// Control*, 2nd ed., Section 6.4). The first term of the expansion of the field over the
    /// body in (body size / |r|): the zonal terms' gradient torques are J₂ ≈ 1e-3 smaller, and
    /// the paper's equations (22b) have no gravity moment (the CG is the reference point).
    #[cold]
    #[inline(never)]
    fn gravity_gradient_moment<S: Scalar>(
        &self,
        r_e: &Vec3<Ecef, S>,
        t_ne: &Rotation<Ecef, Ned, S>,
        t_bn: &Rotation<Ned, Body, S>,
        inertia: &nalgebra::Matrix3<S>,
    ) -> Vec3<Body, S> {
        let r_b = *t_bn * (*t_ne * *r_e);
        let r2 = r_e.norm_squared();
        let k = S::c(3.0 * self.env.planet.mu_m3_s2) / (r2 * r2 * r2.sqrt());
        let i_r = Vec3::<Body, S>::from_raw(*inertia * r_b.into_raw());
        r_b.cross(&i_r) * k
    }

    /// State derivative and the evaluation behind it.
    #[inline]
    pub fn evaluate<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 14>,
        controls: &Controls<S>,
    ) -> Result<(SVector<S, 14>, Evaluation<S>), DynamicsError> {
        self.evaluate_outputs(t, x, controls, OutputNeeds::ALL)
    }

    /// As [`SixDof::evaluate`] (bitwise the same derivative), with of the output groups only
    /// those of `needs` computed (the others NaN, see [`OutputNeeds`]): for outputs that
    /// read part of the evaluation (the simulator's rows of selected signals).
    #[inline]
    pub fn evaluate_outputs<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 14>,
        controls: &Controls<S>,
        needs: OutputNeeds,
    ) -> Result<(SVector<S, 14>, Evaluation<S>), DynamicsError> {
        let steered;
        let controls = if controls.hold == AttitudeHold::Surfaces {
            steered = self.surface_hold_controls(t, x, controls)?;
            &steered
        } else {
            controls
        };
        self.evaluate_impl::<S, true>(t, x, controls, needs)
    }

    /// As [`SixDof::evaluate`], with bitwise the same derivative, for integration: quantities
    /// that only outputs use are not computed and are NaN in the evaluation — the flight-path
    /// angles; without aerodynamics the aerodynamic angles, Mach and dynamic pressure; and,
    /// when no environment component needs them ([`Environment::needs_angles`]), latitude and
    /// longitude (their sines and cosines are used). Altitude, forces, moments and mass are
    /// always there.
    #[inline(always)]
    pub fn evaluate_rates<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 14>,
        controls: &Controls<S>,
    ) -> Result<(SVector<S, 14>, Evaluation<S>), DynamicsError> {
        let steered;
        let controls = if controls.hold == AttitudeHold::Surfaces {
            steered = self.surface_hold_controls(t, x, controls)?;
            &steered
        } else {
            controls
        };
        self.evaluate_impl::<S, false>(t, x, controls, OutputNeeds::NONE)
    }

    /// The state derivative and the geodetic altitude (m) of [`SixDof::evaluate_rates`]
    /// (bitwise the same), and nothing else: what the simulator's integrator needs. The
    /// evaluation is inlined here, so the record's other fields are never stored.
    pub fn rates_with_altitude<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 14>,
        controls: &Controls<S>,
    ) -> Result<(SVector<S, 14>, S), DynamicsError> {
        self.evaluate_rates(t, x, controls)
            .map(|(dx, ev)| (dx, ev.alt))
    }

    /// The surface deflections (rad) flown at `(t, x)`: those the surface attitude hold
    /// ([`AttitudeHold::Surfaces`]) steers in [`SixDof::evaluate`] (within the surfaces'
    /// limits), `None` when that hold does not steer them (another actuator, no hold target,
    /// no surfaces or no airspeed): then the commanded `controls.deflection` (at the limits)
    /// are flown.
    ///
    /// # Errors
    /// Those of [`SixDof::evaluate`].
    pub fn hold_deflections(
        &self,
        t: f64,
        x: &SVector<f64, 14>,
        controls: &Controls<f64>,
    ) -> Result<Option<[f64; MAX_SURFACES]>, DynamicsError> {
        if controls.hold != AttitudeHold::Surfaces {
            return Ok(None);
        }
        self.surface_hold_deflections(t, x, controls)
    }

    /// The controls the derivative is evaluated with under the surface hold: the deflections
    /// it steers ([`SixDof::surface_hold_deflections`]) and no hold target left (the hold acts
    /// through the deflections alone). Out of line, before the evaluation: the derivative of
    /// every other case is compiled as it was (the hold's code inside it cost the NESC brick
    /// ~3 % in instructions).
    #[inline(never)]
    fn surface_hold_controls<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 14>,
        controls: &Controls<S>,
    ) -> Result<Controls<S>, DynamicsError> {
        let mut c = *controls;
        if let Some(d) = self.surface_hold_deflections(t, x, controls)? {
            c.deflection = d;
        }
        c.euler = None;
        c.hold_aero_angles = false;
        Ok(c)
    }

    /// The surface hold's deflections at `(t, x)`, `None` without a hold target, surfaces or
    /// airspeed: the moment the hold asks for (eq. 22b: I ω̇_cmd + ω × Iω + İω − M_C2) beyond
    /// what every source gives at the scheduled deflections `controls.deflection`, allocated
    /// by [`surface_allocation`] at this flight condition. The same environment, forces and
    /// hold law as the derivative (`evaluate_rates` computes bitwise the same forces).
    fn surface_hold_deflections<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 14>,
        controls: &Controls<S>,
    ) -> Result<Option<[S; MAX_SURFACES]>, DynamicsError> {
        let Some(db) = self.body.surface_database() else {
            return Ok(None);
        };
        let r_e = Vec3::<Ecef, S>::new(x[0], x[1], x[2]);
        let v_n = Vec3::<Ned, S>::new(x[3], x[4], x[5]);
        let q = Quat::<Ned, Body, S>::from_components_unchecked([x[6], x[7], x[8], x[9]]);
        let w_bi = Vec3::<Body, S>::new(x[10], x[11], x[12]);
        let m_prop = x[13];
        let t_bn = q.to_rotation();
        let s = self
            .env
            .evaluate_for_rates(t, &r_e, None, &controls.gust_n, true)?; // surfaces: air data needed
        let Some(target) = hold_target(controls, &v_n, &s.wind_n)? else {
            return Ok(None);
        };
        let fr = frame_rates(&self.env, &s.fix, &v_n);
        let w_be = w_bi - t_bn * fr.w_ei;
        let (ev, props, moment_b, m_jet) = forces::<S, false, true>(
            &s,
            &self.body,
            &v_n,
            m_prop,
            Attitude::State(&t_bn),
            controls,
            &w_be,
            &w_bi,
            OutputNeeds::NONE,
        )?;
        if ev.aero_angles.airspeed.value().is_nan() || ev.aero_angles.airspeed.value() <= 0.0 {
            return Ok(None);
        }
        let accel = hold_law(
            &target,
            &t_bn,
            &(w_bi - t_bn * fr.w_ni),
            hold_omega(controls.hold),
        );
        let i_dot = self.inertia_rate(m_prop.value(), -ev.mass_flow.value());
        let moment_b = if self.env.gravity_gradient_torque {
            moment_b + self.gravity_gradient_moment(&r_e, &s.t_ne, &t_bn, &props.inertia_cg.0)
        } else {
            moment_b
        };
        let need = required_moment(&props.inertia_cg.0, &i_dot, &w_bi, &accel, &m_jet) - moment_b;
        let at = AeroInput {
            mach: ev.mach,
            alpha: ev.aero_angles.alpha,
            beta: ev.aero_angles.beta,
            airspeed: ev.aero_angles.airspeed,
            qbar: ev.qbar,
            altitude: s.altitude,
            reynolds: S::c(0.0),
            omega_b: w_be,
            deflection: controls.deflection,
        };
        Ok(Some(surface_allocation(db, &at, &props.cg_b, &need)?))
    }

    /// The evaluation; with `OUT` the output groups of `needs` (ignored without `OUT`).
    #[inline(always)]
    fn evaluate_impl<S: Scalar, const OUT: bool>(
        &self,
        t: S,
        x: &SVector<S, 14>,
        controls: &Controls<S>,
        needs: OutputNeeds,
    ) -> Result<(SVector<S, 14>, Evaluation<S>), DynamicsError> {
        let r_e = Vec3::<Ecef, S>::new(x[0], x[1], x[2]);
        let v_n = Vec3::<Ned, S>::new(x[3], x[4], x[5]);
        let q = Quat::<Ned, Body, S>::from_components_unchecked([x[6], x[7], x[8], x[9]]);
        let w_bi = Vec3::<Body, S>::new(x[10], x[11], x[12]);
        let m_prop = x[13];
        let t_bn = q.to_rotation();
        let s = if OUT {
            self.env.evaluate_parts(
                t,
                &r_e,
                None,
                &controls.gust_n,
                needs.lat_lon,
                needs.air || self.body.needs_air(),
            )?
        } else {
            self.env
                .evaluate_for_rates(t, &r_e, None, &controls.gust_n, self.body.needs_air())?
        };
        let t_ne = s.t_ne;
        // Transport, Earth and NED-frame rates, once for the whole evaluation.
        let fr = frame_rates(&self.env, &s.fix, &v_n);
        // Earth rate in B, for the air-relative body rates used by damping derivatives.
        let w_ei_b = t_bn * fr.w_ei;
        let w_be = w_bi - w_ei_b;
        let (mut ev, mut props, mut moment_b, mut m_jet) = forces::<S, OUT, true>(
            &s,
            &self.body,
            &v_n,
            m_prop,
            Attitude::State(&t_bn),
            controls,
            &w_be,
            &w_bi,
            needs,
        )?;
        // The attitude hold's commanded angular acceleration (critically damped tracking of the
        // commanded T_BN: Euler angles, or (α, β, μ) on the air-relative flight path).
        let hold_accel = hold_target(controls, &v_n, &s.wind_n)?.map(|target| {
            hold_law(
                &target,
                &t_bn,
                &(w_bi - t_bn * fr.w_ni),
                hold_omega(controls.hold),
            )
        });
        let inertia0 = props.inertia_cg.0;
        let i_dot0 = self.inertia_rate(m_prop.value(), -ev.mass_flow.value());
        // Moment the hold asks for in total: I·accel + ω × Iω + İω − M_jet (so that eq. 22b
        // gives exactly the commanded acceleration).
        let required = |accel: &Vec3<Body, S>, m_jet: &Vec3<Body, S>| {
            required_moment(&inertia0, &i_dot0, &w_bi, accel, m_jet)
        };
        let mut roll_moment = S::c(0.0);
        if let (Some(accel), AttitudeHold::Tvc) = (&hold_accel, controls.hold)
            && let Some((si, _)) = self.body.burning
            && let Some(stage) = self.body.stages.get(si)
            && let Some(fe) = stage.engines.first()
            && ev.thrust_b.norm().value() > 0.0
        {
            // TVC: the pitch and yaw moments the thrust must supply, beyond what the other
            // forces give, from r × F ≈ (0, −r_x T sin δ_p, −r_x T sin δ_y) for nozzles on the
            // body x axis (r_x < 0 behind the CG); roll by an ideal moment.
            let m_req = required(accel, &m_jet);
            let other_forces = moment_b - ev.thrust_moment_b;
            let mut other = other_forces;
            if self.env.gravity_gradient_torque {
                other += self.gravity_gradient_moment(&r_e, &t_ne, &t_bn, &props.inertia_cg.0);
            }
            let need = m_req - other;
            let rx = S::c(fe.engine.position_b.x()) - props.cg_b.x();
            let thrust = ev.thrust_b.norm();
            let (lim_p, lim_y) = fe
                .engine
                .gimbal
                .as_ref()
                .map_or((0.0, 0.0), |g| (g.max_pitch_rad, g.max_yaw_rad));
            let dp = (-need.y() / (rx * thrust))
                .clamped(-1.0, 1.0)
                .asin()
                .clamped(-lim_p, lim_p);
            let dy = (-need.z() / (rx * thrust))
                .clamped(-1.0, 1.0)
                .asin()
                .clamped(-lim_y, lim_y);
            let mut steered = *controls;
            steered.gimbal = [dp, dy];
            (ev, props, moment_b, m_jet) = forces::<S, OUT, true>(
                &s,
                &self.body,
                &v_n,
                m_prop,
                Attitude::State(&t_bn),
                &steered,
                &w_be,
                &w_bi,
                needs,
            )?;
            roll_moment = need.x() - (moment_b - other_forces).x();
        }
        let (r_dot, v_dot) = translational_rates_with(
            &self.env,
            &r_e,
            &v_n,
            &t_ne,
            &fr.w_ne,
            &ev.specific_force_n,
            &ev.gravitation_n,
        );
        // Rotational dynamics (eq. 22b, 24): I ω̇ = M − ω × Iω − İω + M_jet.
        let inertia = props.inertia_cg.0;
        let iw = Vec3::<Body, S>::from_raw(inertia * w_bi.into_raw());
        let mut rhs = if self.body.burning.is_some() {
            let i_dot = self.inertia_rate(m_prop.value(), -ev.mass_flow.value());
            let idot_w = Vec3::<Body, S>::from_raw(i_dot.map(S::c) * w_bi.into_raw());
            moment_b - w_bi.cross(&iw) - idot_w + m_jet
        } else {
            // No burning tank: İ = 0 ([`SixDof::inertia_rate`]) and M_jet is +0 exactly (no
            // engine term), so the İω term is left out: a + (+0) is bitwise a − 0·ω + (+0)
            // for every a, signed zeros included.
            moment_b - w_bi.cross(&iw) + m_jet
        };
        // The gravity-gradient torque, when the environment asks for it (the holds count it
        // among the moments they do not supply: TVC above, RCS through the free acceleration,
        // surfaces in `surface_hold_deflections`).
        if self.env.gravity_gradient_torque {
            rhs += self.gravity_gradient_moment(&r_e, &t_ne, &t_bn, &inertia);
        }
        match (&hold_accel, controls.hold) {
            // Ideal moment: exactly the commanded angular acceleration.
            (Some(accel), AttitudeHold::IdealMoment) => {
                rhs = Vec3::<Body, S>::from_raw(inertia * accel.into_raw());
            }
            // TVC steered pitch and yaw above; the roll channel by an ideal moment.
            (Some(_), AttitudeHold::Tvc) => {
                rhs += Vec3::new(roll_moment, S::c(0.0), S::c(0.0));
            }
            // RCS: the thrusters' duty cycles (set by the simulator) are in `moment_b`.
            (Some(_), AttitudeHold::Rcs) => {}
            // Surfaces: steered before the evaluation, which then has no target left
            // (`surface_hold_controls`); the deflections' moment is in `moment_b`.
            (Some(_), AttitudeHold::Surfaces) => {}
            (None, _) => {}
        }
        let w_dot = match crate::math::inverse3(&inertia) {
            Some(inv) => Vec3::<Body, S>::from_raw(inv * rhs.into_raw()),
            None => {
                return Err(DynamicsError::Mass(
                    crate::vehicle::mass::MassError::NotPositiveDefinite {
                        what: "flying body".into(),
                        moments: [f64::NAN; 3],
                    },
                ));
            }
        };
        // Attitude kinematics: q̇ = ½ q ⊗ ω_BN, ω_BN = ω_BI − T_BN ω_NI.
        let w_bn = w_bi - t_bn * fr.w_ni;
        let qd = q.derivative(&w_bn);
        let dx = SVector::<S, 14>::from([
            r_dot.x(),
            r_dot.y(),
            r_dot.z(),
            v_dot.x(),
            v_dot.y(),
            v_dot.z(),
            qd[0],
            qd[1],
            qd[2],
            qd[3],
            w_dot.x(),
            w_dot.y(),
            w_dot.z(),
            -ev.mass_flow,
        ]);
        Ok((dx, ev))
    }

    /// The body moment about the CG (N·m), beyond every other source (aerodynamics, thrust,
    /// `controls.moment_b`, RCS duty cycles already commanded are left out), that makes
    /// eq. 22b give exactly the attitude hold's commanded angular acceleration for the
    /// commanded attitude (`controls.euler` or, with `hold_aero_angles`, (α, β, μ); critically
    /// damped, natural frequency by `controls.hold`); `None` without a commanded attitude.
    /// `I (ω̇_hold − ω̇_free)` with ω̇_hold the hold law's acceleration and ω̇_free that of
    /// eq. 22b without any hold and without RCS (so it is what an RCS allocation must deliver).
    ///
    /// # Errors
    /// Those of [`SixDof::evaluate`].
    pub fn hold_moment_request(
        &self,
        t: f64,
        x: &SVector<f64, 14>,
        controls: &Controls<f64>,
    ) -> Result<Option<Vec3<Body>>, DynamicsError> {
        if controls.euler.is_none() && !controls.hold_aero_angles {
            return Ok(None);
        }
        let accel = self.hold_acceleration(t, x, controls)?;
        let mut c = *controls;
        c.rcs_duty = [0.0; MAX_RCS_THRUSTERS];
        c.euler = None;
        c.hold_aero_angles = false;
        let (d_free, _) = self.evaluate_rates(t, x, &c)?;
        let inertia = self.body.mass_properties(x[13])?.inertia_cg.0;
        let dw = nalgebra::Vector3::new(
            accel.x() - d_free[10],
            accel.y() - d_free[11],
            accel.z() - d_free[12],
        );
        Ok(Some(Vec3::from_raw(inertia * dw)))
    }

    /// The hold law's commanded angular acceleration (rad/s², in B) at natural frequency of
    /// `controls.hold` (as in [`SixDof::evaluate`]).
    fn hold_acceleration(
        &self,
        t: f64,
        x: &SVector<f64, 14>,
        controls: &Controls<f64>,
    ) -> Result<Vec3<Body>, DynamicsError> {
        let r_e = Vec3::<Ecef>::new(x[0], x[1], x[2]);
        let v_n = Vec3::<Ned>::new(x[3], x[4], x[5]);
        let q = Quat::<Ned, Body>::from_components_unchecked([x[6], x[7], x[8], x[9]]);
        let w_bi = Vec3::<Body>::new(x[10], x[11], x[12]);
        let t_bn = q.to_rotation();
        let s =
            self.env
                .evaluate_for_rates(t, &r_e, None, &controls.gust_n, self.body.needs_air())?;
        let Some(target) = hold_target(controls, &v_n, &s.wind_n)? else {
            return Ok(Vec3::zeros());
        };
        let fr = frame_rates(&self.env, &s.fix, &v_n);
        Ok(hold_law(
            &target,
            &t_bn,
            &(w_bi - t_bn * fr.w_ni),
            hold_omega(controls.hold),
        ))
    }

    /// İ about the CG at `m_prop` for a propellant rate `m_prop_rate` (kg/s), by forward
    /// differentiation of the mass model (zero without a burning tank).
    fn inertia_rate(&self, m_prop: f64, m_prop_rate: f64) -> Matrix3<f64> {
        if self.body.burning.is_none() || m_prop_rate == 0.0 {
            return Matrix3::zeros();
        }
        let r = mass_rates(
            |m| {
                // A body without parts cannot be built (see `Simulation`); should it happen,
                // NaN makes the integrator stop with a non-finite status, not a silent value.
                self.body
                    .mass_properties(m)
                    .unwrap_or_else(|_| MassProperties {
                        mass_kg: num_dual::Dual64::from(f64::NAN),
                        cg_b: Vec3::zeros(),
                        inertia_cg: crate::vehicle::mass::InertiaTensor(Matrix3::from_element(
                            num_dual::Dual64::from(f64::NAN),
                        )),
                    })
            },
            m_prop,
            m_prop_rate,
        );
        r.inertia_rate
    }
}

/// The 6-DOF model with 3-2-1 Euler angles as attitude states (13 states):
/// `r_E · v_N · [Φ, Θ, Ψ] · ω_BI^B · m_prop` (eq. 15). Every force, moment and rate comes
/// from [`SixDof`] (the attitude is converted to its quaternion for the evaluation); only the
/// attitude kinematics differ: the Euler rates are eq. 20 inverted at ω_BN. Singular at
/// Θ = ±90° (the paper's reason to prefer quaternions there).
#[derive(Clone, Debug)]
pub struct SixDofEuler(pub SixDof);

impl SixDofEuler {
    /// State derivative and the evaluation behind it.
    pub fn evaluate<S: Scalar>(
        &self,
        t: S,
        x: &SVector<S, 13>,
        controls: &Controls<S>,
    ) -> Result<(SVector<S, 13>, Evaluation<S>), DynamicsError> {
        let e = EulerAngles::new(x[6], x[7], x[8]);
        let q = e.to_quat().components();
        let xq = SVector::<S, 14>::from([
            x[0], x[1], x[2], x[3], x[4], x[5], q[0], q[1], q[2], q[3], x[9], x[10], x[11], x[12],
        ]);
        let (d, ev) = self.0.evaluate(t, &xq, controls)?;
        let w_bi = Vec3::<Body, S>::new(x[9], x[10], x[11]);
        let v_n = Vec3::<Ned, S>::new(x[3], x[4], x[5]);
        let w_bn = w_bi - ev.t_bn * omega_ni_ned_now(&self.0.env, &ev, &v_n);
        let [fd, td, pd] = crate::kinematics::rates::euler_rates_from_body_rates(&e, &w_bn);
        Ok((
            SVector::<S, 13>::from([
                d[0], d[1], d[2], d[3], d[4], d[5], fd, td, pd, d[10], d[11], d[12], d[13],
            ]),
            ev,
        ))
    }

    /// [`SixDof::hold_deflections`] at the Euler-angle state.
    ///
    /// # Errors
    /// Those of [`SixDof::evaluate`].
    pub fn hold_deflections(
        &self,
        t: f64,
        x: &SVector<f64, 13>,
        controls: &Controls<f64>,
    ) -> Result<Option<[f64; MAX_SURFACES]>, DynamicsError> {
        let q = EulerAngles::new(x[6], x[7], x[8]).to_quat().components();
        let xq = SVector::<f64, 14>::from([
            x[0], x[1], x[2], x[3], x[4], x[5], q[0], q[1], q[2], q[3], x[9], x[10], x[11], x[12],
        ]);
        self.0.hold_deflections(t, &xq, controls)
    }
}
