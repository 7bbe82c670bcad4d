//! Geosphere: atmospheric state (pressure, density, temperature, speed of sound, viscosity) at a
//! position and time (paper section 3.1, "geosphere" component).
//!
//! The paper's *geosphere* component supplies "the absolute pressure p, absolute temperature T,
//! atmospheric density ρ and the corresponding speed of sound a" from which the Mach number is
//! formed, and ρ enters the wind force (paper eq. 5) and the aerodynamic force and moment
//! (eqs. 32–33). The paper names ISA and NRLMSISE-00 among the geosphere's models (section
//! 3.1). This module provides those quantities through one
//! trait, [`Atmosphere`], implemented by five replaceable models:
//!
//! | model | type | altitude range (geometric) | inputs used |
//! |---|---|---|---|
//! | U.S. Standard Atmosphere 1976 | [`Us76`] | −5 km … 1000 km | h |
//! | ISO 2533:1975 standard atmosphere (ISA) | [`Isa`] | −2 km … 80 km geopotential | h |
//! | exponential ρ = ρ₀ e^(−h/H) | [`ExponentialAtmosphere`] | user range (default unbounded) | h |
//! | NRLMSISE-00 | [`Nrlmsise00`] | 0 … 1000 km | h, latitude, longitude, epoch, space weather |
//! | user table from CSV | [`TabulatedAtmosphere`] | first … last row | h |
//!
//! [`AtmosphereModel`] is an enum over all five that dispatches statically, so configuration can
//! choose a model by name ([`AtmosphereModel::by_name`]) without boxing.
//!
//! # Conventions
//! - Input altitude `h` is geometric height above the reference surface in metres. The standard
//!   atmospheres are defined over a mean sea level of a spherical Earth; lvsim passes the height
//!   above the ellipsoid (the paper's geodetic altitude) and that is the documented
//!   approximation (geoid undulation, < 110 m, is ignored). NRLMSISE-00 is defined in geodetic
//!   altitude, latitude and longitude, which is what it receives.
//! - Angles in radians, SI units throughout: Pa, kg/m³, K, m/s, Pa·s, kg/mol.
//! - Temperature is the *kinetic* temperature. US76 computes with the molecular-scale
//!   temperature T_M = T·M₀/M; both are equal below 80 km, and
//!   [`AtmosphereState::mean_molar_mass`] gives M so that T_M can be recovered.
//! - Out-of-range altitudes follow the model's [`OutOfRange`] policy, chosen by the user at
//!   construction (default [`OutOfRange::Error`]). A non-finite altitude is always an error.
//!
//! # Derivatives
//! Every model is generic over [`Scalar`]: f64 for simulation, dual numbers for exact
//! derivatives. Branches (layer selection, table interval) are taken on the real part, so a
//! derivative is that of the branch taken; at layer boundaries and table nodes the second
//! derivative (and, for log-linear tables, the first) is discontinuous. NRLMSISE-00 is
//! differentiated *through* the model, since the `nrlmsise00` crate is itself generic over a
//! `num-dual` scalar (see [`Nrlmsise00`]). The epoch is a [`hifitime::Epoch`], not a scalar, so
//! no model propagates derivatives with respect to time.
//!
//! # Speed of sound and viscosity
//! a = √(γ R* T_M / M₀) (US76 eq. 50, γ = 1.4) and Sutherland's law
//! μ = β T^{3/2} / (T + S), β = 1.458·10⁻⁶ kg/(m·s·K^{1/2}), S = 110.4 K (US76 eq. 51). The
//! standard defines both only below 86 km, where the air is a continuum of constant composition;
//! above 86 km lvsim still reports a = √(γ p/ρ) (γ = 1.4) and Sutherland's μ for continuity,
//! but they are extrapolations without physical standing in the free-molecular regime.
//! NRLMSISE-00 computes γ from its composition (see [`Nrlmsise00`]).
//!
//! # Allocation
//! No evaluation allocates. [`TabulatedAtmosphere`] allocates its vectors once when loaded.

mod exponential;
mod layers;
mod nrlmsise;
mod tabulated;
mod us76;
mod us76_upper_table;

pub use exponential::ExponentialAtmosphere;
pub use nrlmsise::{GeomagneticActivity, Nrlmsise00, SpaceWeather};
pub use tabulated::{TableError, TabulatedAtmosphere};
pub use us76::{Isa, Us76};

use crate::math::Scalar;
use hifitime::Epoch;

/// Standard acceleration of gravity g₀ (US76 and ISO 2533), m/s² (also m²/(s²·m′) for
/// geopotential metres).
pub const G0: f64 = 9.806_65;
/// Universal gas constant as adopted by US76 (R* = 8314.32 J/(kmol·K)), in J/(mol·K).
pub const R_STAR: f64 = 8.314_32;
/// Sea-level mean molar mass of air M₀ (US76: 28.9644 kg/kmol), in kg/mol.
pub const M0: f64 = 0.028_964_4;
/// Ratio of specific heats of air γ (US76 and ISO 2533).
pub const GAMMA_AIR: f64 = 1.4;
/// Effective Earth radius r₀ for geometric ↔ geopotential conversion (US76, ISO 2533), m.
pub const R0_GEOPOTENTIAL: f64 = 6_356_766.0;
/// Sutherland's β (US76 eq. 51), kg/(m·s·K^{1/2}).
pub const SUTHERLAND_BETA: f64 = 1.458e-6;
/// Sutherland's constant S (US76 eq. 51), K.
pub const SUTHERLAND_S: f64 = 110.4;
/// Boltzmann constant (SI 2019, exact), J/K. Used for NRLMSISE-00's p = n k T.
pub const BOLTZMANN: f64 = 1.380_649e-23;
/// Avogadro constant (SI 2019, exact), 1/mol.
pub const AVOGADRO: f64 = 6.022_140_76e23;

/// Where and when the atmosphere is asked about.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtmosphereInput<S> {
    /// Geometric altitude above the reference ellipsoid (see module conventions), m.
    pub altitude: S,
    /// Geodetic position and epoch; required by NRLMSISE-00, ignored by the altitude-only
    /// models. `None` makes NRLMSISE-00 return [`AtmosphereError::MissingLocation`].
    pub location: Option<Location<S>>,
}

/// Geodetic latitude and longitude and the epoch (for models that vary with them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Location<S> {
    /// Geodetic latitude, rad (north positive).
    pub latitude: S,
    /// Longitude, rad (east positive).
    pub longitude: S,
    /// Epoch of evaluation (any time scale; converted to UTC where a model needs civil time).
    pub epoch: Epoch,
}

impl<S: Scalar> AtmosphereInput<S> {
    /// Altitude only: for the standard, exponential and tabulated atmospheres.
    pub fn altitude(altitude: S) -> Self {
        Self {
            altitude,
            location: None,
        }
    }

    /// Full position and epoch: altitude (m), geodetic latitude and longitude (rad), epoch.
    pub fn at(altitude: S, latitude: S, longitude: S, epoch: Epoch) -> Self {
        Self {
            altitude,
            location: Some(Location {
                latitude,
                longitude,
                epoch,
            }),
        }
    }
}

/// Atmospheric state at one point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtmosphereState<S> {
    /// Static pressure p, Pa.
    pub pressure: S,
    /// Mass density ρ, kg/m³.
    pub density: S,
    /// Kinetic temperature T, K.
    pub temperature: S,
    /// Speed of sound a, m/s (see the module docs for its validity above 86 km).
    pub speed_of_sound: S,
    /// Dynamic viscosity μ by Sutherland's law, Pa·s (valid in the continuum regime, below
    /// about 86 km).
    pub dynamic_viscosity: S,
    /// Mean molar mass M of the gas, kg/mol (M₀ = 0.0289644 kg/mol below 80 km in US76).
    pub mean_molar_mass: S,
}

/// What a model does with an altitude outside its supported range.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum OutOfRange {
    /// Return [`AtmosphereError::AltitudeOutOfRange`] (the default).
    #[default]
    Error,
    /// Evaluate at the nearest bound of the range. The result is the bound's state, constant in
    /// altitude (zero derivatives). Chosen explicitly by the user; never a default.
    Clamp,
}

/// Errors of the atmosphere models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AtmosphereError {
    /// Altitude outside the model's range under [`OutOfRange::Error`].
    #[error(
        "{model}: altitude {altitude_m} m is outside the supported range [{min_m}, {max_m}] m \
         (out-of-range policy: error)"
    )]
    AltitudeOutOfRange {
        /// Model name.
        model: &'static str,
        /// Altitude asked for, m.
        altitude_m: f64,
        /// Lower bound, m.
        min_m: f64,
        /// Upper bound, m.
        max_m: f64,
    },
    /// An input is NaN or infinite.
    #[error("{model}: input `{what}` is not finite ({value})")]
    NonFiniteInput {
        /// Model name.
        model: &'static str,
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The model needs latitude, longitude and epoch, and the input has none.
    #[error(
        "{model}: needs latitude, longitude and epoch (AtmosphereInput::at), got altitude only"
    )]
    MissingLocation {
        /// Model name.
        model: &'static str,
    },
    /// A model parameter is invalid.
    #[error("{model}: parameter `{name}` = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Model name.
        model: &'static str,
        /// Parameter name (with unit suffix where not SI).
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is wrong.
        reason: &'static str,
    },
    /// No model of that name, or the model needs parameters a name cannot give.
    #[error("atmosphere model `{name}`: {reason}")]
    UnknownModel {
        /// The name asked for.
        name: String,
        /// What is wrong, and the names that are known.
        reason: &'static str,
    },
    /// A tabulated atmosphere could not be loaded.
    #[error(transparent)]
    Table(#[from] TableError),
    /// A tabulated atmosphere's lookup failed (a non-finite altitude).
    #[error("tabulated atmosphere: {0}")]
    Lookup(Box<crate::math::table::TableError>),
}

/// An atmosphere model: the geosphere component's interface.
///
/// Generic over the scalar so that derivatives flow through dual numbers; not dyn-compatible by
/// design (choose a model by generics or through [`AtmosphereModel`]).
pub trait Atmosphere {
    /// Atmospheric state at `input`.
    ///
    /// # Errors
    /// Out-of-range altitude under [`OutOfRange::Error`], non-finite input, or missing location
    /// for a model that needs one.
    fn eval<S: Scalar>(
        &self,
        input: &AtmosphereInput<S>,
    ) -> Result<AtmosphereState<S>, AtmosphereError>;

    /// Short model name (as accepted by [`AtmosphereModel::by_name`] where applicable).
    fn name(&self) -> &'static str;

    /// Supported geometric altitude range `(min, max)`, m.
    fn altitude_range(&self) -> (f64, f64);

    /// What the model does outside [`Atmosphere::altitude_range`].
    fn policy(&self) -> OutOfRange;

    /// The range check of [`Atmosphere::eval`] alone: the error `eval` would give for this
    /// altitude (non-finite, or out of range under [`OutOfRange::Error`]), without computing
    /// the state. For evaluations that need no air data but must fail where `eval` fails.
    ///
    /// # Errors
    /// As [`Atmosphere::eval`] for the altitude.
    fn check_altitude<S: Scalar>(&self, altitude: S) -> Result<(), AtmosphereError> {
        apply_range(self.name(), altitude, self.altitude_range(), self.policy()).map(|_| ())
    }
}

/// Sutherland's law μ = β T^{3/2}/(T + S) (US76 eq. 51), Pa·s. Valid for the continuum regime;
/// the standard uses it below 86 km.
#[inline]
pub fn sutherland_viscosity<S: Scalar>(temperature: S) -> S {
    temperature * temperature.sqrt() * SUTHERLAND_BETA / (temperature + SUTHERLAND_S)
}

/// Geopotential height H = r₀ h/(r₀ + h) (US76 eq. 18) from geometric height h, both in m.
#[inline]
pub fn geopotential_height<S: Scalar>(geometric: S) -> S {
    geometric * R0_GEOPOTENTIAL / (geometric + R0_GEOPOTENTIAL)
}

/// Geometric height h = r₀ H/(r₀ − H) from geopotential height H, both in m (inverse of
/// [`geopotential_height`]).
#[inline]
pub fn geometric_height(geopotential: f64) -> f64 {
    R0_GEOPOTENTIAL * geopotential / (R0_GEOPOTENTIAL - geopotential)
}

/// Applies a range policy: the altitude itself inside `[lo, hi]`, the constant bound under
/// [`OutOfRange::Clamp`], or an error.
#[inline]
pub(crate) fn apply_range<S: Scalar>(
    model: &'static str,
    altitude: S,
    (lo, hi): (f64, f64),
    policy: OutOfRange,
) -> Result<S, AtmosphereError> {
    let h = altitude.value();
    if !h.is_finite() {
        return Err(AtmosphereError::NonFiniteInput {
            model,
            what: "altitude",
            value: h,
        });
    }
    if h >= lo && h <= hi {
        return Ok(altitude);
    }
    match policy {
        OutOfRange::Clamp => Ok(S::c(if h < lo { lo } else { hi })),
        OutOfRange::Error => Err(AtmosphereError::AltitudeOutOfRange {
            model,
            altitude_m: h,
            min_m: lo,
            max_m: hi,
        }),
    }
}

/// Any of the atmosphere models, dispatched statically (no boxing): what a configuration file
/// selects by name.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)]
pub enum AtmosphereModel {
    /// U.S. Standard Atmosphere 1976.
    Us76(Us76),
    /// ISO 2533:1975 standard atmosphere.
    Isa(Isa),
    /// Exponential density profile.
    Exponential(ExponentialAtmosphere),
    /// NRLMSISE-00 with given space weather.
    Nrlmsise00(Nrlmsise00),
    /// User table from CSV.
    Tabulated(TabulatedAtmosphere),
}

impl AtmosphereModel {
    /// Names accepted by [`AtmosphereModel::by_name`].
    pub const NAMES: [&'static str; 3] = ["us76", "isa", "exponential_betts_shuttle"];

    /// The parameter-free models by name: `us76`, `isa`, `exponential_betts_shuttle`
    /// ([`ExponentialAtmosphere::betts_shuttle`]), each with the given out-of-range policy.
    ///
    /// # Errors
    /// [`AtmosphereError::UnknownModel`] for any other name, including `nrlmsise00` (needs
    /// space weather: build [`Nrlmsise00::new`]) and `tabulated` (needs a file:
    /// [`TabulatedAtmosphere::from_csv_path`]).
    pub fn by_name(name: &str, policy: OutOfRange) -> Result<Self, AtmosphereError> {
        match name {
            "us76" => Ok(Self::Us76(Us76::new(policy))),
            "isa" => Ok(Self::Isa(Isa::new(policy))),
            "exponential_betts_shuttle" => Ok(Self::Exponential(
                ExponentialAtmosphere::betts_shuttle().with_policy(policy),
            )),
            "nrlmsise00" => Err(AtmosphereError::UnknownModel {
                name: name.to_owned(),
                reason: "needs space-weather inputs; construct Nrlmsise00::new(weather, policy)",
            }),
            "tabulated" => Err(AtmosphereError::UnknownModel {
                name: name.to_owned(),
                reason: "needs a CSV file; construct TabulatedAtmosphere::from_csv_path(path, policy)",
            }),
            _ => Err(AtmosphereError::UnknownModel {
                name: name.to_owned(),
                reason: "known names: us76, isa, exponential_betts_shuttle (nrlmsise00 and \
                         tabulated need parameters)",
            }),
        }
    }
}

impl Atmosphere for AtmosphereModel {
    // Inlined into the environment evaluation: the dispatch costs no call per evaluation.
    #[inline(always)]
    fn eval<S: Scalar>(
        &self,
        input: &AtmosphereInput<S>,
    ) -> Result<AtmosphereState<S>, AtmosphereError> {
        match self {
            Self::Us76(m) => m.eval(input),
            Self::Isa(m) => m.eval(input),
            Self::Exponential(m) => m.eval(input),
            Self::Nrlmsise00(m) => m.eval(input),
            Self::Tabulated(m) => m.eval(input),
        }
    }

    fn name(&self) -> &'static str {
        match self {
            Self::Us76(m) => m.name(),
            Self::Isa(m) => m.name(),
            Self::Exponential(m) => m.name(),
            Self::Nrlmsise00(m) => m.name(),
            Self::Tabulated(m) => m.name(),
        }
    }

    fn altitude_range(&self) -> (f64, f64) {
        match self {
            Self::Us76(m) => m.altitude_range(),
            Self::Isa(m) => m.altitude_range(),
            Self::Exponential(m) => m.altitude_range(),
            Self::Nrlmsise00(m) => m.altitude_range(),
            Self::Tabulated(m) => m.altitude_range(),
        }
    }

    fn policy(&self) -> OutOfRange {
        match self {
            Self::Us76(m) => m.policy(),
            Self::Isa(m) => m.policy(),
            Self::Exponential(m) => m.policy(),
            Self::Nrlmsise00(m) => m.policy(),
            Self::Tabulated(m) => m.policy(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn geopotential_round_trip() {
        for h in [-5000.0, 0.0, 11_000.0, 86_000.0, 1.0e6] {
            let back = geometric_height(geopotential_height(h));
            assert!((back - h).abs() < 1e-8 * (1.0 + h.abs()));
        }
    }

    #[test]
    fn range_policy() {
        let r = (0.0, 10.0);
        assert_eq!(apply_range("t", 5.0, r, OutOfRange::Error), Ok(5.0));
        assert_eq!(apply_range("t", 11.0, r, OutOfRange::Clamp), Ok(10.0));
        assert!(matches!(
            apply_range("t", -1.0, r, OutOfRange::Error),
            Err(AtmosphereError::AltitudeOutOfRange { .. })
        ));
        assert!(matches!(
            apply_range("t", f64::NAN, r, OutOfRange::Clamp),
            Err(AtmosphereError::NonFiniteInput { .. })
        ));
    }
}
