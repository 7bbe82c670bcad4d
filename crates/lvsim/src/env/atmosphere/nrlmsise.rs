//! NRLMSISE-00 (Picone, Hedin, Drob, Aikin: *NRLMSISE-00 empirical model of the atmosphere:
//! Statistical comparisons and scientific issues*, J. Geophys. Res. 107(A12), 1468, 2002),
//! through the `nrlmsise00` crate 0.2 (a port bit-exact at f64 to Brodowski's C translation of
//! the NRL Fortran; its own fixtures are re-run through this interface in
//! `tests/val_atmosphere.rs`).
//!
//! # Inputs
//! Geodetic altitude (m → km), geodetic latitude and longitude (rad → deg), and the epoch,
//! converted to UTC for the day of the year and the seconds of the day. The local solar time is
//! derived as UT/3600 + longitude/15 h (the model's documented relation), unless fixed with
//! [`Nrlmsise00::with_local_solar_time_h`] (only to reproduce published cases that break the
//! relation). Space weather is explicit ([`SpaceWeather`]): F10.7 of the *previous* day, its
//! 81-day centred average, and the daily Ap or the model's seven-element Ap history. The model's
//! own notes recommend F10.7 = F10.7a = 150 and Ap = 4 below 80 km
//! ([`SpaceWeather::MODERATE`]).
//!
//! # Outputs
//! - ρ: the model's `gtd7d` total mass density, which includes anomalous oxygen (the
//!   "effective" density for drag; up to ~20 % of the mass at 1000 km).
//! - T: the model's temperature at the altitude.
//! - p = n k T with n the sum of the number densities of the thermalized species (He, O, N₂,
//!   O₂, Ar, H, N; anomalous oxygen is hot, not at T, and is left out).
//! - M = ρ_th N_A / n, with ρ_th the mass of those species (the model's nucleon mass 1.66e-27 kg
//!   times mass numbers).
//! - γ from the composition: monatomic species (He, O, Ar, H, N) have c_v = 3/2 R, diatomic
//!   (N₂, O₂) 5/2 R, so γ = 1 + 1/Σ xᵢ fᵢ/2 with fᵢ = 3 or 5 (1.4 below 72.5 km, tending to 5/3
//!   where atomic oxygen and helium dominate); a = √(γ p / ρ_th).
//! - μ by Sutherland's law at T (meaningful only in the continuum regime, below ~86 km).
//!
//! # Derivatives
//! The `nrlmsise00` crate is generic over a `num-dual` scalar (contrary to a plain C port), so
//! lvsim passes its scalar straight through: derivatives of ρ, T, p, a with respect to altitude,
//! latitude and longitude are exact derivatives of the model's own arithmetic, not finite
//! differences. The model is not continuous in altitude everywhere (steps at 72.5 km,
//! 123.435 km and a few species cut-off heights, per the crate's documentation); at those
//! points the derivative is that of the branch taken. The epoch carries no derivative.
//!
//! # Range
//! 0 to 1000 km geodetic altitude, outside which the [`OutOfRange`] policy applies.

use super::{
    AVOGADRO, Atmosphere, AtmosphereError, AtmosphereInput, AtmosphereState, BOLTZMANN, OutOfRange,
    apply_range, sutherland_viscosity,
};
use crate::math::Scalar;
use nrlmsise00::{Input, MagneticActivity, Model};

/// Model's mass of a nucleon, kg (1.66e-24 g in the reference code).
const NUCLEON_MASS_KG: f64 = 1.66e-27;
/// Lowest altitude, m.
const MIN_M: f64 = 0.0;
/// Highest altitude, m.
const MAX_M: f64 = 1_000_000.0;

/// Geomagnetic activity input of NRLMSISE-00.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GeomagneticActivity {
    /// Daily Ap index (reference switch 9 = 1).
    Daily {
        /// Daily Ap.
        ap: f64,
    },
    /// The seven-element Ap history (reference switch 9 = −1): daily Ap; 3-hour ap for the
    /// current interval and 3, 6, 9 h before; mean of the eight 3-hour values 12–33 h before;
    /// mean of the eight 36–57 h before.
    History {
        /// The seven values, in that order.
        ap: [f64; 7],
    },
}

/// Solar and geomagnetic drivers of NRLMSISE-00.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpaceWeather {
    /// F10.7 solar radio flux of the previous day, sfu (10⁻²² W/(m²·Hz)).
    pub f107_previous_day: f64,
    /// 81-day average of F10.7 centred on the day, sfu.
    pub f107_81day_average: f64,
    /// Geomagnetic activity.
    pub ap: GeomagneticActivity,
}

impl SpaceWeather {
    /// F10.7 = F10.7a = 150, Ap = 4: the model's recommended values below 80 km and its
    /// standard test baseline.
    pub const MODERATE: Self = Self {
        f107_previous_day: 150.0,
        f107_81day_average: 150.0,
        ap: GeomagneticActivity::Daily { ap: 4.0 },
    };

    fn validate(&self) -> Result<(), AtmosphereError> {
        let check = |name: &'static str, value: f64| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(AtmosphereError::InvalidParameter {
                    model: "nrlmsise00",
                    name,
                    value,
                    reason: "must be finite and non-negative",
                })
            }
        };
        check("f107_previous_day", self.f107_previous_day)?;
        check("f107_81day_average", self.f107_81day_average)?;
        match self.ap {
            GeomagneticActivity::Daily { ap } => check("ap", ap),
            GeomagneticActivity::History { ap } => ap.iter().try_for_each(|&a| check("ap", a)),
        }
    }
}

/// NRLMSISE-00 with given space weather.
#[derive(Clone, Debug)]
pub struct Nrlmsise00 {
    model: Model,
    weather: SpaceWeather,
    policy: OutOfRange,
    local_solar_time_h: Option<f64>,
}

impl Nrlmsise00 {
    /// The model (all variations on, SI units) with the given drivers and range policy.
    ///
    /// # Errors
    /// [`AtmosphereError::InvalidParameter`] if a driver is negative or not finite.
    pub fn new(weather: SpaceWeather, policy: OutOfRange) -> Result<Self, AtmosphereError> {
        weather.validate()?;
        Ok(Self {
            model: Model::new(),
            weather,
            policy,
            local_solar_time_h: None,
        })
    }

    /// Fixes the local solar time (h) instead of deriving it from UT and longitude. Only for
    /// reproducing published cases that set it independently; physically it is
    /// UT/3600 + longitude/15.
    ///
    /// # Errors
    /// [`AtmosphereError::InvalidParameter`] if not finite.
    pub fn with_local_solar_time_h(mut self, hours: f64) -> Result<Self, AtmosphereError> {
        if !hours.is_finite() {
            return Err(AtmosphereError::InvalidParameter {
                model: "nrlmsise00",
                name: "local_solar_time_h",
                value: hours,
                reason: "must be finite",
            });
        }
        self.local_solar_time_h = Some(hours);
        Ok(self)
    }

    /// The drivers.
    pub fn weather(&self) -> SpaceWeather {
        self.weather
    }
}

/// Day of the year (1 = 1 January) of a Gregorian date.
fn day_of_year(year: i32, month: u8, day: u8) -> i32 {
    const CUMULATIVE: [i32; 12] = [0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334];
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    let m = usize::from(month.clamp(1, 12)) - 1;
    CUMULATIVE[m] + i32::from(day) + i32::from(leap && m >= 2)
}

impl Atmosphere for Nrlmsise00 {
    fn eval<S: Scalar>(
        &self,
        input: &AtmosphereInput<S>,
    ) -> Result<AtmosphereState<S>, AtmosphereError> {
        let name = self.name();
        let location = input
            .location
            .ok_or(AtmosphereError::MissingLocation { model: name })?;
        let h = apply_range(name, input.altitude, self.altitude_range(), self.policy)?;
        for (what, v) in [
            ("latitude", location.latitude.value()),
            ("longitude", location.longitude.value()),
        ] {
            if !v.is_finite() {
                return Err(AtmosphereError::NonFiniteInput {
                    model: name,
                    what,
                    value: v,
                });
            }
        }
        let (year, month, day, hour, minute, second, nanos) = location.epoch.to_gregorian_utc();
        let seconds_of_day = f64::from(hour) * 3600.0
            + f64::from(minute) * 60.0
            + f64::from(second)
            + f64::from(nanos) * 1e-9;
        let to_deg = 180.0 / core::f64::consts::PI;
        let latitude_deg = location.latitude * to_deg;
        let longitude_deg = location.longitude * to_deg;
        let seconds = S::c(seconds_of_day);
        let local_solar_time_h = match self.local_solar_time_h {
            Some(lst) => S::c(lst),
            None => seconds * (1.0 / 3600.0) + longitude_deg * (1.0 / 15.0),
        };
        let magnetic = match self.weather.ap {
            GeomagneticActivity::Daily { ap } => MagneticActivity::Daily { ap: S::c(ap) },
            GeomagneticActivity::History { ap } => MagneticActivity::History { ap: ap.map(S::c) },
        };
        let out = self.model.gtd7d(&Input {
            day_of_year: day_of_year(year, month, day),
            seconds_of_day: seconds,
            altitude_km: h * 1e-3,
            latitude_deg,
            longitude_deg,
            local_solar_time_h,
            f107_average: S::c(self.weather.f107_81day_average),
            f107: S::c(self.weather.f107_previous_day),
            magnetic,
        });
        // Thermalized species: number density, mass number, degrees of freedom.
        let species = [
            (out.helium, 4.0, 3.0),
            (out.atomic_oxygen, 16.0, 3.0),
            (out.molecular_nitrogen, 28.0, 5.0),
            (out.molecular_oxygen, 32.0, 5.0),
            (out.argon, 40.0, 3.0),
            (out.hydrogen, 1.0, 3.0),
            (out.atomic_nitrogen, 14.0, 3.0),
        ];
        let mut n = S::c(0.0);
        let mut mass_numbers = S::c(0.0);
        let mut dof = S::c(0.0);
        for (ni, a, f) in species {
            n += ni;
            mass_numbers += ni * a;
            dof += ni * f;
        }
        let temperature = out.temperature;
        let pressure = n * temperature * BOLTZMANN;
        let rho_thermal = mass_numbers * NUCLEON_MASS_KG;
        // γ = c_p/c_v = 1 + R/c_v with c_v = (Σ nᵢ fᵢ / n) R/2.
        let gamma = n * 2.0 / dof + 1.0;
        Ok(AtmosphereState {
            pressure,
            density: out.total_mass,
            temperature,
            speed_of_sound: (gamma * pressure / rho_thermal).sqrt(),
            dynamic_viscosity: sutherland_viscosity(temperature),
            mean_molar_mass: rho_thermal * AVOGADRO / n,
        })
    }

    fn name(&self) -> &'static str {
        "nrlmsise00"
    }

    fn altitude_range(&self) -> (f64, f64) {
        (MIN_M, MAX_M)
    }

    fn policy(&self) -> OutOfRange {
        self.policy
    }
}

#[cfg(test)]
mod tests {
    use super::day_of_year;

    #[test]
    fn day_of_year_known_dates() {
        assert_eq!(day_of_year(2021, 1, 1), 1);
        assert_eq!(day_of_year(2021, 6, 21), 172);
        assert_eq!(day_of_year(2020, 6, 20), 172);
        assert_eq!(day_of_year(2020, 12, 31), 366);
        assert_eq!(day_of_year(2100, 3, 1), 60);
    }
}
