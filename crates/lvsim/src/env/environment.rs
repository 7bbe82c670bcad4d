//! One environment evaluation: what the dynamics asks of the world at each derivative call.
//!
//! [`Environment`] bundles the paper's environment components (section 3.1): the planet and
//! its rotation (*world*), the gravity model, the atmosphere (*geosphere*) and the wind
//! (*current*). [`Environment::evaluate`] takes the time since the start epoch and the ECEF
//! position (and, when wind is wanted in body axes, the attitude T_BN) and returns gravity,
//! atmosphere and wind in one [`EnvironmentSample`], generic over the scalar. Each component is
//! chosen by configuration ([`super::config`]); static dispatch through enums, no boxing.
//!
//! Altitude for the atmosphere and the wind profiles is geometric altitude above the chosen
//! reference surface ([`AltitudeReference`]): the ellipsoid (what the NESC check cases use) or
//! the EGM96 geoid (mean sea level).
//!
//! Turbulence (Dryden) is a stateful random process stepped by the simulator once per
//! integration step (sample and hold); the sample it holds is passed in as `gust_n` so that this
//! evaluation stays a pure function of its inputs.

use crate::env::atmosphere::{
    Atmosphere, AtmosphereError, AtmosphereInput, AtmosphereModel, AtmosphereState,
};
use crate::env::gravity::Egm96Geoid;
use crate::env::gravity::{GravityField, GravityModel, centrifugal_acceleration};
use crate::env::wind::{WindComponent, WindError, WindField, WindInput, WindModel};
use crate::math::frames::{Body, Ecef, Eci, Ned};
use crate::math::{Rotation, Scalar, Vec3};
use crate::time::{EarthRotation, Epoch};
use crate::world::Planet;
use crate::world::ellipsoid::{Ellipsoid, GeodeticFix, GeodeticPosition};

/// Surface that altitudes for the atmosphere and wind are measured from.
#[derive(Clone, Debug)]
pub enum AltitudeReference {
    /// Height above the reference ellipsoid.
    Ellipsoid,
    /// Height above the EGM96 geoid (mean sea level), h − N.
    Geoid(Box<Egm96Geoid>),
}

/// Problems during an environment evaluation.
#[derive(Debug, thiserror::Error)]
pub enum EnvironmentError {
    /// The atmosphere model failed (e.g. altitude out of range under an `Error` policy).
    #[error("atmosphere: {0}")]
    Atmosphere(#[from] AtmosphereError),
    /// The wind model failed.
    #[error("wind: {0}")]
    Wind(#[from] WindError),
}

/// The environment components.
#[derive(Clone, Debug)]
pub struct Environment {
    /// Planet constants.
    pub planet: Planet,
    /// Its ellipsoid (from `planet`).
    pub ellipsoid: Ellipsoid,
    /// Earth rotation angle model (eq. 6a), from an epoch or linear.
    pub rotation: EarthRotation,
    /// Start epoch of the simulation (t = 0), used by NRLMSISE-00.
    pub start_epoch: Epoch,
    /// Gravity model.
    pub gravity: GravityField,
    /// Atmosphere model.
    pub atmosphere: AtmosphereModel,
    /// Altitude reference for atmosphere and wind.
    pub altitude_reference: AltitudeReference,
    /// Deterministic wind (sum of profiles and gusts).
    pub wind: WindField,
    /// Dryden turbulence parameters and seed, stepped by the simulator (sample and hold) and
    /// passed to [`Environment::evaluate`] as `gust_n`; `None` for none.
    pub turbulence: Option<(crate::env::wind::DrydenParams, u64)>,
    /// Whether the 6-DOF model applies the gravity-gradient torque of the central term
    /// (`gravity = { …, gradient_torque = true }`; off by default, as in the NASA NESC check
    /// cases' models). The 3-DOF model has no moments.
    pub gravity_gradient_torque: bool,
}

/// Everything the dynamics needs from the environment at one point and time.
#[derive(Copy, Clone, Debug)]
pub struct EnvironmentSample<S: Scalar = f64> {
    /// Earth rotation angle α_E (rad), eq. 6a (T_EI from [`EnvironmentSample::t_ei`]).
    pub earth_rotation_angle: S,
    /// Geodetic position.
    pub geodetic: GeodeticPosition<S>,
    /// The same with sin/cos of latitude and longitude and the prime-vertical radius, as the
    /// ECEF → geodetic conversion produced them (for T_NE and the transport rate without
    /// further trigonometry).
    pub fix: GeodeticFix<S>,
    /// T_NE at the position (eq. 6b, geodetic latitude).
    pub t_ne: Rotation<Ecef, Ned, S>,
    /// Altitude used for atmosphere and wind (m), per [`AltitudeReference`].
    pub altitude: S,
    /// Gravitational acceleration (no centrifugal term), resolved in N (m/s²).
    pub gravitation_n: Vec3<Ned, S>,
    /// Gravity (gravitation + centrifugal −ω×(ω×r)), resolved in N (m/s²).
    pub gravity_n: Vec3<Ned, S>,
    /// Atmosphere state.
    pub atmosphere: AtmosphereState<S>,
    /// Wind velocity relative to the Earth, resolved in N (m/s), including the held gust.
    pub wind_n: Vec3<Ned, S>,
    /// The same resolved in B (eq. 10 needs it), when an attitude was given.
    pub wind_b: Option<Vec3<Body, S>>,
}

impl<S: Scalar> EnvironmentSample<S> {
    /// T_EI (eq. 6a) at this sample's Earth rotation angle. A method rather than a stored
    /// field: the dynamics works in E and does not need it, so the sine and cosine are not
    /// computed on every derivative evaluation.
    pub fn t_ei(&self) -> Rotation<Eci, Ecef, S> {
        crate::kinematics::transforms::t_ei(self.earth_rotation_angle)
    }
}

impl Environment {
    /// Evaluates every component at time `t_s` since the start epoch and ECEF position `r_e`
    /// (m). `t_bn` resolves the wind in body axes; `gust_n` is the turbulence sample held over
    /// the current step (zero without turbulence).
    pub fn evaluate<S: Scalar>(
        &self,
        t_s: S,
        r_e: &Vec3<Ecef, S>,
        t_bn: Option<&Rotation<Ned, Body, S>>,
        gust_n: &Vec3<Ned, S>,
    ) -> Result<EnvironmentSample<S>, EnvironmentError> {
        self.evaluate_impl::<S, true, true>(t_s, r_e, t_bn, gust_n, true)
    }

    /// Whether every component is unchanged by a rotation about the polar axis, so that the
    /// Earth-relative motion (the 3-DOF and 6-DOF rates in ECEF/NED, and any Earth-relative
    /// quantity) does not depend on the longitude: the ellipsoid and the Earth rate are
    /// symmetric about z by construction; the gravity field must be zonal (point mass, J2,
    /// J2–J4, or spherical harmonics of order 0); the atmosphere must depend on altitude only
    /// (US76, ISA, exponential, tabulated — not NRLMSISE-00, which depends on local solar
    /// time and position); the altitude reference must be the ellipsoid (not the geoid); no
    /// turbulence. The wind components are profiles in NED over altitude and time (none reads
    /// the position, [`crate::env::wind::WindInput::geodetic`]), so any wind is symmetric.
    ///
    /// The optimizer's flight-path state form uses it to evaluate the model at longitude 0,
    /// which removes the longitude from the derivatives' structure
    /// (`lvsim_trajopt::three_dof::StateForm::FlightPath`).
    pub fn longitude_symmetric(&self) -> bool {
        let gravity = match &self.gravity {
            GravityField::PointMass(_) | GravityField::J2(_) | GravityField::J2J3J4(_) => true,
            GravityField::SphericalHarmonics(h) => h.order() == 0,
        };
        // Exhaustive matches: a new component kind must be classified here.
        let atmosphere = match self.atmosphere {
            AtmosphereModel::Us76(_)
            | AtmosphereModel::Isa(_)
            | AtmosphereModel::Exponential(_)
            | AtmosphereModel::Tabulated(_) => true,
            AtmosphereModel::Nrlmsise00(_) => false,
        };
        let wind = self.wind.components().iter().all(|c| match c {
            WindComponent::Constant(_)
            | WindComponent::LogBoundaryLayer(_)
            | WindComponent::PowerLaw(_)
            | WindComponent::Tabulated(_)
            | WindComponent::Gust(_) => true,
        });
        let altitude = match self.altitude_reference {
            AltitudeReference::Ellipsoid => true,
            AltitudeReference::Geoid(_) => false,
        };
        gravity && atmosphere && wind && altitude && self.turbulence.is_none()
    }

    /// Whether any component needs the latitude and longitude angles (not only their sines
    /// and cosines): NRLMSISE-00, the geoid altitude reference, or any wind component.
    pub fn needs_angles(&self) -> bool {
        matches!(self.atmosphere, AtmosphereModel::Nrlmsise00(_))
            || matches!(self.altitude_reference, AltitudeReference::Geoid(_))
            || !self.wind.components().is_empty()
    }

    /// As [`Environment::evaluate`], for derivative evaluations: when no component needs
    /// them ([`Environment::needs_angles`]), the angles `geodetic.lat`, `geodetic.lon` (and
    /// `fix.position.lat/lon`) are NaN instead of computed (two `atan2` fewer); without `air`
    /// (a body with neither aerodynamics nor engines that can burn: nothing reads the air
    /// data) the atmosphere state is NaN and only its range check is made
    /// ([`Atmosphere::check_altitude`], so the evaluation fails where `evaluate` would);
    /// `gravity_n` (gravitation plus the centrifugal term, which the dynamics forms itself
    /// in E) is NaN; everything else is identical.
    ///
    /// Inlined into the derivative: the sample is then built where it is used instead of
    /// being returned (and copied) through memory on every evaluation.
    #[inline(always)]
    pub fn evaluate_for_rates<S: Scalar>(
        &self,
        t_s: S,
        r_e: &Vec3<Ecef, S>,
        t_bn: Option<&Rotation<Ned, Body, S>>,
        gust_n: &Vec3<Ned, S>,
        air: bool,
    ) -> Result<EnvironmentSample<S>, EnvironmentError> {
        self.evaluate_parts(t_s, r_e, t_bn, gust_n, false, air)
    }

    /// As [`Environment::evaluate_for_rates`], with the latitude and longitude angles also
    /// computed when `angles` is set: for evaluations whose outputs need only some of the
    /// sample (the simulator's rows of selected signals). What is computed is bitwise
    /// [`Environment::evaluate`]'s; `gravity_n` is NaN.
    #[inline(always)]
    pub fn evaluate_parts<S: Scalar>(
        &self,
        t_s: S,
        r_e: &Vec3<Ecef, S>,
        t_bn: Option<&Rotation<Ned, Body, S>>,
        gust_n: &Vec3<Ned, S>,
        angles: bool,
        air: bool,
    ) -> Result<EnvironmentSample<S>, EnvironmentError> {
        if angles || self.needs_angles() {
            self.evaluate_impl::<S, true, false>(t_s, r_e, t_bn, gust_n, air)
        } else {
            self.evaluate_impl::<S, false, false>(t_s, r_e, t_bn, gust_n, air)
        }
    }

    // Inlined into its callers (the derivative's, through `evaluate_for_rates`): the sample
    // is built in place rather than returned through memory.
    #[inline(always)]
    fn evaluate_impl<S: Scalar, const ANGLES: bool, const GRAVITY: bool>(
        &self,
        t_s: S,
        r_e: &Vec3<Ecef, S>,
        t_bn: Option<&Rotation<Ned, Body, S>>,
        gust_n: &Vec3<Ned, S>,
        air: bool,
    ) -> Result<EnvironmentSample<S>, EnvironmentError> {
        let alpha_e = self.rotation.angle(t_s);
        let fix = if ANGLES {
            GeodeticFix::from_ecef(r_e, &self.ellipsoid)
        } else {
            GeodeticFix::from_ecef_without_angles(r_e, &self.ellipsoid)
        };
        let geodetic = fix.position;
        let t_ne = fix.t_ne();
        let altitude = match &self.altitude_reference {
            AltitudeReference::Ellipsoid => geodetic.alt,
            AltitudeReference::Geoid(g) => g.altitude_msl(&geodetic),
        };
        let gravitation_e = self.gravity.gravitation(r_e);
        // Only NRLMSISE-00 varies with position and epoch; the epoch arithmetic (hifitime) is
        // skipped for the altitude-only models, which ignore the location.
        let atmosphere = if air {
            let input = match &self.atmosphere {
                AtmosphereModel::Nrlmsise00(_) => AtmosphereInput::at(
                    altitude,
                    geodetic.lat,
                    geodetic.lon,
                    self.start_epoch + crate::time::Duration::from_seconds(t_s.value()),
                ),
                _ => AtmosphereInput::altitude(altitude),
            };
            self.atmosphere.eval(&input)?
        } else {
            self.atmosphere.check_altitude(altitude)?;
            let nan = S::c(f64::NAN);
            AtmosphereState {
                pressure: nan,
                density: nan,
                temperature: nan,
                speed_of_sound: nan,
                dynamic_viscosity: nan,
                mean_molar_mass: nan,
            }
        };
        // Without components the field's sum is its zero start (no call).
        let wind_n = if self.wind.components().is_empty() {
            Vec3::zeros()
        } else {
            self.wind.wind_ned(&WindInput::with_position(
                altitude,
                t_s,
                geodetic.lat,
                geodetic.lon,
            ))?
        } + *gust_n;
        Ok(EnvironmentSample {
            earth_rotation_angle: alpha_e,
            geodetic,
            fix,
            t_ne,
            altitude,
            gravitation_n: t_ne * gravitation_e,
            gravity_n: if GRAVITY {
                t_ne * (gravitation_e
                    + centrifugal_acceleration(r_e, self.planet.rotation_rate_rad_s))
            } else {
                Vec3::new(S::c(f64::NAN), S::c(f64::NAN), S::c(f64::NAN))
            },
            atmosphere,
            wind_n,
            wind_b: t_bn.map(|t| *t * wind_n),
        })
    }
}
