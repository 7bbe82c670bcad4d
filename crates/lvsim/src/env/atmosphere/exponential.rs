//! Exponential (isothermal) atmosphere ρ = ρ₀ exp(−h/H).
//!
//! The density is the user's exponential profile. The gas is taken as isothermal at a given
//! temperature T with molar mass M (default M₀ of air), so
//! p = ρ R* T / M (ideal gas), a = √(γ R* T / M), μ by Sutherland's law at T.
//! The pressure is hydrostatically consistent with the density only when
//! T = g₀ H M / R* (the isothermal scale height); [`ExponentialAtmosphere::isothermal`] picks
//! that temperature, [`ExponentialAtmosphere::new`] takes any T.
//!
//! Preset [`ExponentialAtmosphere::betts_shuttle`]: ρ₀ = 0.002378 slug/ft³, H = 23 800 ft —
//! J. T. Betts, *Practical Methods for Optimal Control and Estimation Using Nonlinear
//! Programming*, 2nd ed., SIAM 2010, section 6.1 (space shuttle reentry), converted exactly to
//! SI (1 ft = 0.3048 m, 1 slug = 14.593 902 937 206 364 kg), isothermal temperature.

use super::{
    Atmosphere, AtmosphereError, AtmosphereInput, AtmosphereState, G0, GAMMA_AIR, M0, OutOfRange,
    R_STAR, apply_range, sutherland_viscosity,
};
use crate::math::Scalar;

/// Metres per foot (exact).
const M_PER_FT: f64 = 0.3048;
/// Kilograms per slug (= lbf·s²/ft, exact from the pound-mass and g₀).
const KG_PER_SLUG: f64 = 0.453_592_37 * G0 / M_PER_FT;

/// ρ = ρ₀ exp(−h/H) with an isothermal gas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExponentialAtmosphere {
    rho0: f64,
    scale_height: f64,
    temperature: f64,
    molar_mass: f64,
    range: (f64, f64),
    policy: OutOfRange,
}

impl ExponentialAtmosphere {
    /// ρ₀ (kg/m³, at h = 0), scale height H (m), temperature T (K); molar mass M₀, unbounded
    /// altitude range.
    ///
    /// # Errors
    /// [`AtmosphereError::InvalidParameter`] unless all three are finite and positive.
    pub fn new(rho0: f64, scale_height: f64, temperature: f64) -> Result<Self, AtmosphereError> {
        for (name, value) in [
            ("rho0", rho0),
            ("scale_height", scale_height),
            ("temperature", temperature),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(AtmosphereError::InvalidParameter {
                    model: "exponential",
                    name,
                    value,
                    reason: "must be finite and positive",
                });
            }
        }
        Ok(Self {
            rho0,
            scale_height,
            temperature,
            molar_mass: M0,
            range: (f64::NEG_INFINITY, f64::INFINITY),
            policy: OutOfRange::Error,
        })
    }

    /// ρ₀ and H with the hydrostatically consistent temperature T = g₀ H M₀ / R*.
    ///
    /// # Errors
    /// As [`ExponentialAtmosphere::new`].
    pub fn isothermal(rho0: f64, scale_height: f64) -> Result<Self, AtmosphereError> {
        Self::new(rho0, scale_height, G0 * scale_height * M0 / R_STAR)
    }

    /// Betts' shuttle-reentry atmosphere: ρ₀ = 0.002378 slug/ft³ (1.2255 kg/m³),
    /// H = 23 800 ft (7254.24 m), isothermal T = g₀ H M₀/R* ≈ 247.8 K.
    pub fn betts_shuttle() -> Self {
        Self {
            rho0: 0.002_378 * KG_PER_SLUG / (M_PER_FT * M_PER_FT * M_PER_FT),
            scale_height: 23_800.0 * M_PER_FT,
            temperature: G0 * 23_800.0 * M_PER_FT * M0 / R_STAR,
            molar_mass: M0,
            range: (f64::NEG_INFINITY, f64::INFINITY),
            policy: OutOfRange::Error,
        }
    }

    /// Restricts the altitude range to `[min_m, max_m]` with the given policy outside it.
    ///
    /// # Errors
    /// [`AtmosphereError::InvalidParameter`] if `min_m > max_m` or either is NaN.
    pub fn with_range(
        mut self,
        min_m: f64,
        max_m: f64,
        policy: OutOfRange,
    ) -> Result<Self, AtmosphereError> {
        if min_m.is_nan() || max_m.is_nan() || min_m > max_m {
            return Err(AtmosphereError::InvalidParameter {
                model: "exponential",
                name: "min_m",
                value: min_m,
                reason: "range must satisfy min_m <= max_m (no NaN)",
            });
        }
        self.range = (min_m, max_m);
        self.policy = policy;
        Ok(self)
    }

    /// Same model with another out-of-range policy.
    pub fn with_policy(mut self, policy: OutOfRange) -> Self {
        self.policy = policy;
        self
    }

    /// Density at h = 0, kg/m³.
    pub fn rho0(&self) -> f64 {
        self.rho0
    }

    /// Scale height H, m.
    pub fn scale_height(&self) -> f64 {
        self.scale_height
    }

    /// Isothermal temperature, K.
    pub fn temperature(&self) -> f64 {
        self.temperature
    }
}

impl Atmosphere for ExponentialAtmosphere {
    #[inline]
    fn eval<S: Scalar>(
        &self,
        input: &AtmosphereInput<S>,
    ) -> Result<AtmosphereState<S>, AtmosphereError> {
        let h = apply_range(self.name(), input.altitude, self.range, self.policy)?;
        let density = (h * (-1.0 / self.scale_height)).exp() * self.rho0;
        let t = S::c(self.temperature);
        Ok(AtmosphereState {
            pressure: density * (R_STAR * self.temperature / self.molar_mass),
            density,
            temperature: t,
            speed_of_sound: S::c((GAMMA_AIR * R_STAR * self.temperature / self.molar_mass).sqrt()),
            dynamic_viscosity: sutherland_viscosity(t),
            mean_molar_mass: S::c(self.molar_mass),
        })
    }

    fn name(&self) -> &'static str {
        "exponential"
    }

    fn altitude_range(&self) -> (f64, f64) {
        self.range
    }

    fn policy(&self) -> OutOfRange {
        self.policy
    }
}
