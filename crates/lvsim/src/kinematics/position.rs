//! Position kinematics: geodetic/geocentric position rates from v_N, and ECEF/ECI position
//! and velocity (paper section 3.3.1, eqs. 12–14, with T_EI of eq. 6a and T_NE of eq. 6b).
//!
//! # Naming (Groves, *Principles of GNSS, Inertial, and Multisensor Integrated Navigation
//! Systems*, 2nd ed., section 2.1)
//! `x_ab_c` is quantity x of frame/point b *relative to* frame a, *resolved in* frame c; b is
//! the vehicle (its reference point). Frames: i = ECI (I), e = ECEF (E), n = local NED (N).
//! - `r_ib_i`: position of the vehicle relative to the Earth's centre, resolved in I (m);
//! - `r_eb_e`: the same point resolved in E (m) (the origins of I and E coincide);
//! - `v_ib_i`: inertial velocity (time derivative of r_ib_i in I), resolved in I (m/s);
//! - `v_eb_e`: Earth-relative velocity (time derivative of r_eb_e in E), resolved in E (m/s);
//! - `v_eb_n`: the Earth-relative velocity resolved in N: the paper's v_N (eq. 14) (m/s);
//! - `omega_ie`: Earth rotation rate ω_E (rad/s), about the common z axis of I and E.
//!
//! # Equations
//! Geodetic latitude λ, longitude φ, altitude h (N's down axis along the ellipsoid normal):
//! λ̇ = v_n / (M + h), φ̇ = v_e / ((N + h) cos λ), ḣ = −v_d, with the meridian and
//! prime-vertical radii M(λ), N(λ) ([`Ellipsoid`]); on a sphere M = N = R.
//!
//! Geocentric latitude ψ, longitude φ, radius r (N's down axis towards the centre):
//! ψ̇ = v_n / r, φ̇ = v_e / (r cos ψ), ṙ = −v_d. These are the kinematics of spherical
//! coordinates and hold exactly for any planet shape when v_N is resolved in the geocentric NED
//! frame; on a sphere they coincide with the geodetic ones (ψ = λ, r = R + h).
//!
//! ECEF/ECI: v_eb_e = T_NEᵀ v_eb_n; r_ib_i = T_IE r_eb_e and v_ib_i = T_IE (v_eb_e + ω_ie × r_eb_e)
//! with T_IE = T_EIᵀ (eq. 6a) and ω_ie = [0, 0, ω_E]; inversely r_eb_e = T_EI r_ib_i,
//! v_eb_e = T_EI v_ib_i − ω_ie × r_eb_e.
//!
//! # Singularities
//! φ̇ contains 1/cos λ (1/cos ψ): it is unbounded near a pole and not finite on the polar axis,
//! where longitude itself is undefined. The rate functions return the formula's value as is
//! (±inf or NaN exactly at a pole) — no clamping. Trajectories that pass over a pole must
//! integrate Cartesian position (r_ib_i or r_eb_e) and derive (λ, φ, h) from it, which is
//! regular everywhere except the axis itself; λ̇ and ḣ are regular at the poles. M + h and
//! r vanish only at or below the centre of curvature, far outside the supported range.
//!
//! # Consistency of ω_E
//! The rate passed to [`EcefState::to_eci`] must be the rate of the angle passed with it:
//! [`EarthRotation::rate_rad_s`] when α_E comes from [`EarthRotation::angle`] (the `_at`
//! variants do this). Mixing the IAU ERA rate with WGS84's ω_E = 7.292115e-5 rad/s makes
//! r and v inconsistent by 1.5e-13 rad/s (≈ 1e-6 m/s at GEO).

use crate::math::frames::{Ecef, Eci, Ned};
use crate::math::{Scalar, Vec3};
use crate::time::EarthRotation;
use crate::world::ellipsoid::{Ellipsoid, GeocentricPosition, GeodeticPosition};

use super::transforms::t_ei;

/// Time derivatives of a [`GeodeticPosition`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct GeodeticRates<S: Scalar = f64> {
    /// λ̇: geodetic latitude rate (rad/s).
    pub lat_dot: S,
    /// φ̇: longitude rate (rad/s); unbounded near the poles.
    pub lon_dot: S,
    /// ḣ: altitude rate (m/s).
    pub alt_dot: S,
}

/// Time derivatives of a [`GeocentricPosition`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct GeocentricRates<S: Scalar = f64> {
    /// ψ̇: geocentric latitude rate (rad/s).
    pub lat_dot: S,
    /// φ̇: longitude rate (rad/s); unbounded near the poles.
    pub lon_dot: S,
    /// ṙ: radius rate (m/s).
    pub radius_dot: S,
}

/// Geodetic position rates from the Earth-relative velocity `v_eb_n` resolved in the geodetic
/// NED frame of `pos`: λ̇ = v_n/(M + h), φ̇ = v_e/((N + h) cos λ), ḣ = −v_d.
///
/// Sphere: pass an ellipsoid with f = 0. φ̇ is not finite at a pole (see the module docs).
#[inline]
pub fn geodetic_rates<S: Scalar>(
    e: &Ellipsoid,
    pos: &GeodeticPosition<S>,
    v_eb_n: &Vec3<Ned, S>,
) -> GeodeticRates<S> {
    let m = e.meridian_radius(pos.lat);
    let n = e.prime_vertical_radius(pos.lat);
    GeodeticRates {
        lat_dot: v_eb_n.x() / (m + pos.alt),
        lon_dot: v_eb_n.y() / ((n + pos.alt) * pos.lat.cos()),
        alt_dot: -v_eb_n.z(),
    }
}

/// Geocentric position rates from the Earth-relative velocity `v_eb_n` resolved in the
/// geocentric NED frame of `pos` (down to the centre): ψ̇ = v_n/r, φ̇ = v_e/(r cos ψ), ṙ = −v_d.
///
/// Exact for any planet shape (these are spherical-coordinate kinematics); on a sphere they
/// equal [`geodetic_rates`] with h = r − R. φ̇ is not finite at a pole.
#[inline]
pub fn geocentric_rates<S: Scalar>(
    pos: &GeocentricPosition<S>,
    v_eb_n: &Vec3<Ned, S>,
) -> GeocentricRates<S> {
    GeocentricRates {
        lat_dot: v_eb_n.x() / pos.radius,
        lon_dot: v_eb_n.y() / (pos.radius * pos.lat.cos()),
        radius_dot: -v_eb_n.z(),
    }
}

/// ω_ie × r for ω_ie = [0, 0, ω] (the same components in I and E).
#[inline]
pub fn earth_rate_cross<F: crate::math::Frame, S: Scalar>(
    omega_ie: S,
    r: &Vec3<F, S>,
) -> Vec3<F, S> {
    Vec3::new(-omega_ie * r.y(), omega_ie * r.x(), S::c(0.0))
}

/// Vehicle position and Earth-relative velocity in ECEF.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct EcefState<S: Scalar = f64> {
    /// r_eb_e: position relative to the Earth's centre, resolved in E (m).
    pub r_eb_e: Vec3<Ecef, S>,
    /// v_eb_e: velocity relative to E, resolved in E (m/s).
    pub v_eb_e: Vec3<Ecef, S>,
}

/// Vehicle position and inertial velocity in ECI.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct EciState<S: Scalar = f64> {
    /// r_ib_i: position relative to the Earth's centre, resolved in I (m).
    pub r_ib_i: Vec3<Eci, S>,
    /// v_ib_i: velocity relative to I, resolved in I (m/s).
    pub v_ib_i: Vec3<Eci, S>,
}

impl<S: Scalar> EcefState<S> {
    /// From a geodetic position and the Earth-relative velocity in its (geodetic) NED frame:
    /// r_eb_e from [`GeodeticPosition::to_ecef`], v_eb_e = T_NEᵀ v_eb_n.
    pub fn from_geodetic(e: &Ellipsoid, pos: &GeodeticPosition<S>, v_eb_n: &Vec3<Ned, S>) -> Self {
        Self {
            r_eb_e: pos.to_ecef(e),
            v_eb_e: pos.t_ne().transpose() * *v_eb_n,
        }
    }

    /// From a geocentric position and the Earth-relative velocity in its (geocentric) NED
    /// frame: v_eb_e = T_NEᵀ(ψ, φ) v_eb_n.
    pub fn from_geocentric(pos: &GeocentricPosition<S>, v_eb_n: &Vec3<Ned, S>) -> Self {
        Self {
            r_eb_e: pos.to_ecef(),
            v_eb_e: pos.t_ne().transpose() * *v_eb_n,
        }
    }

    /// Geodetic position and v_eb_n resolved in the geodetic NED frame (inverse of
    /// [`EcefState::from_geodetic`]).
    pub fn to_geodetic(&self, e: &Ellipsoid) -> (GeodeticPosition<S>, Vec3<Ned, S>) {
        let pos = GeodeticPosition::from_ecef(&self.r_eb_e, e);
        let v_eb_n = pos.t_ne() * self.v_eb_e;
        (pos, v_eb_n)
    }

    /// Geocentric position and v_eb_n resolved in the geocentric NED frame (inverse of
    /// [`EcefState::from_geocentric`]).
    pub fn to_geocentric(&self) -> (GeocentricPosition<S>, Vec3<Ned, S>) {
        let pos = GeocentricPosition::from_ecef(&self.r_eb_e);
        let v_eb_n = pos.t_ne() * self.v_eb_e;
        (pos, v_eb_n)
    }

    /// ECI state for Earth rotation angle `alpha_e` (rad) and rate `omega_ie` (rad/s):
    /// r_ib_i = T_IE r_eb_e, v_ib_i = T_IE (v_eb_e + ω_ie × r_eb_e).
    pub fn to_eci(&self, alpha_e: S, omega_ie: S) -> EciState<S> {
        let t_ie = t_ei(alpha_e).transpose();
        EciState {
            r_ib_i: t_ie * self.r_eb_e,
            v_ib_i: t_ie * (self.v_eb_e + earth_rate_cross(omega_ie, &self.r_eb_e)),
        }
    }

    /// [`EcefState::to_eci`] with the angle and rate of `rotation` at `t_since_start_s`.
    pub fn to_eci_at(&self, rotation: &EarthRotation, t_since_start_s: S) -> EciState<S> {
        self.to_eci(rotation.angle(t_since_start_s), S::c(rotation.rate_rad_s()))
    }
}

impl<S: Scalar> EciState<S> {
    /// ECEF state for Earth rotation angle `alpha_e` (rad) and rate `omega_ie` (rad/s):
    /// r_eb_e = T_EI r_ib_i, v_eb_e = T_EI v_ib_i − ω_ie × r_eb_e (inverse of
    /// [`EcefState::to_eci`]).
    pub fn to_ecef(&self, alpha_e: S, omega_ie: S) -> EcefState<S> {
        let t = t_ei(alpha_e);
        let r_eb_e = t * self.r_ib_i;
        EcefState {
            r_eb_e,
            v_eb_e: t * self.v_ib_i - earth_rate_cross(omega_ie, &r_eb_e),
        }
    }

    /// [`EciState::to_ecef`] with the angle and rate of `rotation` at `t_since_start_s`.
    pub fn to_ecef_at(&self, rotation: &EarthRotation, t_since_start_s: S) -> EcefState<S> {
        self.to_ecef(rotation.angle(t_since_start_s), S::c(rotation.rate_rad_s()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Round-off for O(1e7) m vectors through a few rotations (relative 1e-15).
    const ROUNDOFF_M: f64 = 1e-8;

    #[test]
    fn eci_ecef_round_trip() {
        let e = Ellipsoid::WGS84;
        let pos = GeodeticPosition::new(0.5, -1.9, 12_000.0);
        let v = Vec3::<Ned>::new(120.0, -40.0, -300.0);
        let s = EcefState::from_geodetic(&e, &pos, &v);
        let back = s.to_eci(2.1, 7.29e-5).to_ecef(2.1, 7.29e-5);
        assert!((back.r_eb_e - s.r_eb_e).norm() < ROUNDOFF_M);
        assert!((back.v_eb_e - s.v_eb_e).norm() < 1e-12);
        let (p2, v2) = back.to_geodetic(&e);
        assert!((p2.alt - pos.alt).abs() < ROUNDOFF_M && (v2 - v).norm() < 1e-12);
    }

    #[test]
    fn earth_fixed_point_moves_eastward_in_eci() {
        // A point at rest on the equator at lon 0, α_E = 0: v_ib_i = ω a ŷ.
        let e = Ellipsoid::WGS84;
        let s = EcefState::from_geodetic(&e, &GeodeticPosition::new(0.0, 0.0, 0.0), &Vec3::zeros());
        let i = s.to_eci(0.0, 7.292_115e-5);
        let want = Vec3::<Eci>::new(0.0, 7.292_115e-5 * e.a, 0.0);
        assert!((i.v_ib_i - want).norm() < 1e-12);
    }
}
