//! U.S. Standard Atmosphere 1976 and ISO 2533:1975 (ISA).
//!
//! Source: *U.S. Standard Atmosphere, 1976*, NOAA/NASA/USAF, NOAA-S/T 76-1562 (NASA-TM-X-74335),
//! referred to as "US76"; equation and table numbers below are the standard's.
//!
//! # Below 86 km (US76 section 1.2)
//! Seven layers linear in geopotential height H = r₀h/(r₀+h) (eq. 18, r₀ = 6 356 766 m), lapse
//! rates (K/km′) −6.5, 0, +1.0, +2.8, 0, −2.8, −2.0 with bases at 0, 11, 20, 32, 47, 51,
//! 71 km′ (Table 4), T₀ = 288.15 K and p₀ = 101 325 Pa; constants g₀ = 9.80665 m/s²,
//! R* = 8314.32 J/(kmol·K), M₀ = 28.9644 kg/kmol, γ = 1.4. The layer machinery is in
//! `layers.rs` and shared with ISA. Density ρ = p M₀/(R* T_M) (eq. 42), speed of sound
//! a = √(γ R* T_M/M₀) (eq. 50), viscosity by Sutherland's law of the kinetic T (eq. 51).
//!
//! Between 80 and 86 km the kinetic temperature differs from the molecular-scale temperature:
//! T = T_M · M/M₀ with the ratio M/M₀ of Table 8 (every 0.5 km, 1.000000 at 80 km to
//! 0.999579 at 86 km), linearly interpolated in geometric altitude.
//!
//! The standard's extension below sea level (to −5 km geometric) is the first layer continued.
//!
//! # Above 86 km (US76 section 1.3), to 1000 km
//! The temperature is the standard's analytic profile in geometric altitude Z: isothermal
//! 186.8673 K for 86–91 km, the ellipse T = T_c + A√(1 − ((Z − 91)/a)²) for
//! 91–110 km (T_c = 263.1905 K, A = −76.3232 K, a = −19.9429 km), linear +12 K/km for
//! 110–120 km, and T = T∞ − (T∞ − T₁₀) e^(−λξ), ξ = (Z − 120)(r₀ + 120)/(r₀ + Z),
//! T∞ = 1000 K, λ = 0.01875 /km for 120–1000 km (section 1.3 of the standard).
//! With the standard's rounded ellipse constants T is 239.9996 K at the top of the ellipse and
//! 240 K at the base of the linear segment: a 4·10⁻⁴ K step at 110 km, kept as published.
//!
//! Pressure and density above 86 km come in the standard from integrating the diffusion
//! equations of six species (section 1.3); lvsim does **not** integrate them. It interpolates
//! the standard's own tabulated values (Table I, geometric altitude) at the 18 levels where
//! both p and ρ are printed (86, 100, 110, 115, 130, 150, 160, 175, 200, 250, 300, 400, …,
//! 1000 km; `tests/data/atmosphere/us76_table1_upper.csv`, table generated into
//! `us76_upper_table.rs` by `gen_us76_upper.py`):
//! - ln p by cubic Hermite polynomials whose node slopes are the hydrostatic
//!   d ln p/dZ = −g(Z) ρ/p (g = g₀ (r₀/(r₀+Z))², eq. 17);
//! - the mean molar mass M = ρ R* T/p at the nodes (T analytic), ln M by a not-a-knot cubic
//!   spline (evaluated as Hermite polynomials with the spline's node slopes);
//! - ρ = p M/(R* T), so that p, ρ, T and M satisfy the ideal-gas law exactly at every altitude.
//!
//! At 86 km the node is the lower part's own p and ρ (which Table I prints rounded, 0.37338 Pa
//! and 6.958·10⁻⁶ kg/m³), so p and ρ are continuous where the two parts meet; T steps by 1·10⁻⁴ K
//! there (186.8672 K from T_M·M/M₀ vs the standard's T₇ = 186.8673 K).
//! The result is C¹ in altitude above 86 km (continuous density derivative) and reproduces
//! Table I at the other nodes exactly; at the standard's printed levels *not* used as nodes it is within
//! 0.2 % in density and 0.6 % in pressure (measured in `tests/val_atmosphere.rs`). The mean molar
//! mass above 86 km is therefore a smooth interpolant of the standard's, not its species sum.
//! a and μ above 86 km are extrapolations (see the parent module docs).
//!
//! # ISA (ISO 2533:1975)
//! ISO 2533:1975 uses the same constants as US76 (g₀, r₀, γ, T₀, p₀, Sutherland's β and S)
//! except its adopted specific gas constant R = 287.05287 J/(kg·K) (US76: R*/M₀ = 287.05307,
//! a 7·10⁻⁷ difference that reaches 8·10⁻⁶ in pressure at 80 km′), and the same temperature
//! layers as US76: the two are identical with the ICAO standard
//! atmosphere up to 32 km′, and US76 adopted the ISO layers above, so the layer table is shared
//! up to ISA's top. ISA is evaluated here from −2 km′ (ISO 2533's lower limit) to 80 km′ (the top
//! of ISO's layer table with its 71–80 km′ layer at −2.0 K/km′), by the same layer machinery,
//! without a second copy of the equations. It has no M/M₀ correction (below 80 km′, ≈ 81 km
//! geometric, the kinetic and molecular temperatures of US76 differ by ≤ 1.1·10⁻⁵).

use super::layers::LayerTable;
use super::us76_upper_table as upper;
use super::{
    Atmosphere, AtmosphereError, AtmosphereInput, AtmosphereState, G0, GAMMA_AIR, M0, OutOfRange,
    R_STAR, R0_GEOPOTENTIAL, apply_range, geometric_height, geopotential_height,
    sutherland_viscosity,
};
use crate::math::Scalar;

/// US76 / ISO 2533 layer bases (geopotential m′) and lapse rates (K/m′), Table 4 of US76.
const LAYERS: [(f64, f64); 7] = [
    (0.0, -6.5e-3),
    (11_000.0, 0.0),
    (20_000.0, 1.0e-3),
    (32_000.0, 2.8e-3),
    (47_000.0, 0.0),
    (51_000.0, -2.8e-3),
    (71_000.0, -2.0e-3),
];
/// Sea-level temperature T₀, K.
const T0: f64 = 288.15;
/// Sea-level pressure p₀, Pa.
const P0: f64 = 101_325.0;

/// Lowest US76 altitude (the standard's extension below sea level), geometric m.
const US76_MIN_M: f64 = -5_000.0;
/// Boundary between the lower (layered) and upper (tabulated) parts, geometric m.
const US76_86KM_M: f64 = 86_000.0;
/// Highest US76 altitude, geometric m.
const US76_MAX_M: f64 = 1_000_000.0;

/// US76 Table 8: M/M₀ at geometric 80.0, 80.5, …, 86.0 km.
const MOLAR_MASS_RATIO: [f64; 13] = [
    1.000_000, 0.999_996, 0.999_989, 0.999_971, 0.999_941, 0.999_909, 0.999_870, 0.999_829,
    0.999_786, 0.999_741, 0.999_694, 0.999_641, 0.999_579,
];
/// First altitude of Table 8, geometric m.
const RATIO_START_M: f64 = 80_000.0;
/// Spacing of Table 8, m.
const RATIO_STEP_M: f64 = 500.0;

// Upper temperature profile constants (US76 section 1.3), geometric altitude.
/// Temperature at 86 km (= at 91 km), K.
const T7: f64 = 186.8673;
/// Top of the isothermal layer, m.
const Z8: f64 = 91_000.0;
/// Top of the elliptical layer, m.
const Z9: f64 = 110_000.0;
/// Top of the linear layer, m.
const Z10: f64 = 120_000.0;
/// Ellipse centre temperature T_c, K.
const TC: f64 = 263.1905;
/// Ellipse amplitude A, K.
const A_ELLIPSE: f64 = -76.3232;
/// Ellipse semi-axis a, m.
const A_AXIS: f64 = -19_942.9;
/// Temperature at 110 km, K.
const T9: f64 = 240.0;
/// Lapse rate of the 110-120 km layer, K/m.
const L9: f64 = 0.012;
/// Temperature at 120 km, K.
const T10: f64 = 360.0;
/// Exospheric temperature T∞, K.
const T_INF: f64 = 1000.0;
/// λ of the 120-1000 km temperature profile, 1/m.
const LAMBDA: f64 = 1.875e-5;

/// U.S. Standard Atmosphere 1976, −5 km to 1000 km geometric altitude.
///
/// ```
/// use lvsim::env::atmosphere::{Atmosphere, AtmosphereInput, OutOfRange, Us76};
/// let us76 = Us76::new(OutOfRange::Error);
/// let s = us76.eval(&AtmosphereInput::altitude(0.0_f64)).unwrap();
/// assert!((s.density - 1.2250).abs() < 1e-4);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Us76 {
    layers: LayerTable<7>,
    policy: OutOfRange,
}

impl Us76 {
    /// The standard with the given out-of-range policy.
    pub fn new(policy: OutOfRange) -> Self {
        Self {
            layers: LayerTable::new(LAYERS, T0, P0, G0 * M0 / R_STAR),
            policy,
        }
    }

    /// Base temperature (K) and pressure (Pa) of the seven layers as computed (Table 4 of the
    /// standard lists the same values).
    pub fn layer_bases(&self) -> [(f64, f64, f64); 7] {
        self.layers.layers().map(|l| (l.h_base, l.t_base, l.p_base))
    }

    /// Kinetic temperature in the upper part (Z ≥ 86 km, geometric m), US76 section 1.3.
    #[inline]
    fn upper_temperature<S: Scalar>(z: S) -> S {
        let zv = z.value();
        if zv <= Z8 {
            S::c(T7)
        } else if zv <= Z9 {
            let x = (z - Z8) * (1.0 / A_AXIS);
            (S::c(1.0) - x * x).sqrt() * A_ELLIPSE + TC
        } else if zv <= Z10 {
            (z - Z9) * L9 + T9
        } else {
            let xi = (z - Z10) * (R0_GEOPOTENTIAL + Z10) / (z + R0_GEOPOTENTIAL);
            S::c(T_INF) - (xi * (-LAMBDA)).exp() * (T_INF - T10)
        }
    }

    /// M/M₀ of Table 8 at geometric altitude z (m), 1 below 80 km.
    #[inline]
    fn molar_mass_ratio<S: Scalar>(z: S) -> S {
        let zv = z.value();
        if zv <= RATIO_START_M {
            return S::c(1.0);
        }
        let last = MOLAR_MASS_RATIO.len() - 2;
        let k = (((zv - RATIO_START_M) / RATIO_STEP_M) as usize).min(last);
        let z_k = RATIO_START_M + RATIO_STEP_M * k as f64;
        let t = (z - z_k) * (1.0 / RATIO_STEP_M);
        t * (MOLAR_MASS_RATIO[k + 1] - MOLAR_MASS_RATIO[k]) + MOLAR_MASS_RATIO[k]
    }

    /// Upper part: T analytic; ln p and ln M by cubic Hermite on the Table I nodes;
    /// ρ = p M/(R* T).
    #[inline]
    fn upper<S: Scalar>(z: S) -> AtmosphereState<S> {
        let zv = z.value();
        let i = upper::ALTITUDE_M
            .partition_point(|&a| a <= zv)
            .saturating_sub(1)
            .min(upper::N - 2);
        let pressure = hermite(i, z, &upper::LN_PRESSURE, &upper::D_LN_PRESSURE).exp();
        let mean_molar_mass = hermite(i, z, &upper::LN_MOLAR_MASS, &upper::D_LN_MOLAR_MASS).exp();
        let temperature = Self::upper_temperature(z);
        let density = pressure * mean_molar_mass / (temperature * R_STAR);
        AtmosphereState {
            pressure,
            density,
            temperature,
            speed_of_sound: (pressure * GAMMA_AIR / density).sqrt(),
            dynamic_viscosity: sutherland_viscosity(temperature),
            mean_molar_mass,
        }
    }
}

/// Cubic Hermite interpolation on interval `i` of the upper table at `z`, node values `y` and
/// node slopes `dy` (per metre).
#[inline]
fn hermite<S: Scalar>(i: usize, z: S, y: &[f64; upper::N], dy: &[f64; upper::N]) -> S {
    let x = &upper::ALTITUDE_M;
    let h = x[i + 1] - x[i];
    let t = (z - x[i]) * (1.0 / h);
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = t3 * 2.0 - t2 * 3.0 + 1.0;
    let h10 = t3 - t2 * 2.0 + t;
    let h01 = t2 * 3.0 - t3 * 2.0;
    let h11 = t3 - t2;
    h00 * y[i] + h10 * (h * dy[i]) + h01 * y[i + 1] + h11 * (h * dy[i + 1])
}

impl Atmosphere for Us76 {
    #[inline]
    fn eval<S: Scalar>(
        &self,
        input: &AtmosphereInput<S>,
    ) -> Result<AtmosphereState<S>, AtmosphereError> {
        let z = apply_range(
            self.name(),
            input.altitude,
            self.altitude_range(),
            self.policy,
        )?;
        if z.value() > US76_86KM_M {
            return Ok(Self::upper(z));
        }
        let (t_m, pressure) = self.layers.eval(geopotential_height(z));
        let ratio = Self::molar_mass_ratio(z);
        let temperature = t_m * ratio;
        Ok(AtmosphereState {
            pressure,
            density: pressure * (M0 / R_STAR) / t_m,
            temperature,
            speed_of_sound: (t_m * (GAMMA_AIR * R_STAR / M0)).sqrt(),
            dynamic_viscosity: sutherland_viscosity(temperature),
            mean_molar_mass: ratio * M0,
        })
    }

    fn name(&self) -> &'static str {
        "us76"
    }

    fn altitude_range(&self) -> (f64, f64) {
        (US76_MIN_M, US76_MAX_M)
    }

    fn policy(&self) -> OutOfRange {
        self.policy
    }
}

/// ISO 2533:1975 standard atmosphere, −2 km′ to 80 km′ geopotential altitude (input is
/// geometric; the range in geometric metres is [`Atmosphere::altitude_range`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Isa {
    layers: LayerTable<7>,
    policy: OutOfRange,
}

/// Specific gas constant of air adopted by ISO 2533:1975, J/(kg·K) (US76's R*/M₀ is
/// 287.05307, 7·10⁻⁷ larger).
const ISA_R: f64 = 287.052_87;
/// Molar mass of air adopted by ISO 2533:1975, kg/mol.
const ISA_M: f64 = 0.028_964_42;

/// ISA lower bound, geopotential m′.
const ISA_MIN_GEOPOTENTIAL: f64 = -2_000.0;
/// ISA upper bound, geopotential m′.
const ISA_MAX_GEOPOTENTIAL: f64 = 80_000.0;

impl Isa {
    /// ISA with the given out-of-range policy.
    pub fn new(policy: OutOfRange) -> Self {
        Self {
            layers: LayerTable::new(LAYERS, T0, P0, G0 / ISA_R),
            policy,
        }
    }
}

impl Atmosphere for Isa {
    fn eval<S: Scalar>(
        &self,
        input: &AtmosphereInput<S>,
    ) -> Result<AtmosphereState<S>, AtmosphereError> {
        let z = apply_range(
            self.name(),
            input.altitude,
            self.altitude_range(),
            self.policy,
        )?;
        let (temperature, pressure) = self.layers.eval(geopotential_height(z));
        Ok(AtmosphereState {
            pressure,
            density: pressure * (1.0 / ISA_R) / temperature,
            temperature,
            speed_of_sound: (temperature * (GAMMA_AIR * ISA_R)).sqrt(),
            dynamic_viscosity: sutherland_viscosity(temperature),
            mean_molar_mass: S::c(ISA_M),
        })
    }

    fn name(&self) -> &'static str {
        "isa"
    }

    fn altitude_range(&self) -> (f64, f64) {
        (
            geometric_height(ISA_MIN_GEOPOTENTIAL),
            geometric_height(ISA_MAX_GEOPOTENTIAL),
        )
    }

    fn policy(&self) -> OutOfRange {
        self.policy
    }
}
