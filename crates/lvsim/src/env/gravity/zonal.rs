//! Zonal gravitation in closed form: J2, and J2 + J3 + J4.
//!
//! With unnormalized zonal coefficients `J_n = −C_n0`, equatorial radius R and `u = z/r`
//! (sine of geocentric latitude), the potential is
//!
//! `V = μ/r [1 − Σ_n J_n (R/r)^n P_n(u)]`, `P_2 = (3u² − 1)/2`, `P_3 = (5u³ − 3u)/2`,
//! `P_4 = (35u⁴ − 30u² + 3)/8`,
//!
//! and the gravitation is its Cartesian gradient. These closed forms are the textbook ones
//! (Vallado, *Fundamentals of Astrodynamics and Applications*, 4th ed., 2013, ch. 8, zonal
//! perturbing accelerations; Schaub & Junkins, *Analytical Mechanics of Space Systems*, 2nd ed.,
//! 2009, ch. 11, J2–J6 accelerations), re-derived here as `∇V_n` term by term:
//!
//! - J2: `g = −μ r/r³ − (3/2 J2 μ R²/r⁵) [x (1 − 5u²), y (1 − 5u²), z (3 − 5u²)]`
//! - J3: `(−5/2 J3 μ R³/r⁷) [x (3z − 7z³/r²), y (3z − 7z³/r²), 6z² − 7z⁴/r² − 3r²/5]`
//! - J4: `(15/8 J4 μ R⁴/r⁷) [x (1 − 14u² + 21u⁴), y (1 − 14u² + 21u⁴), z (5 − 70u²/3 + 21u⁴)]`
//!
//! These are the degree-n, order-0 terms of the spherical-harmonic series with
//! `C̄_n0 = −J_n / √(2n + 1)`; the validation tests check both models against
//! [`super::SphericalHarmonics`] to round-off. No singularity except `r = 0` (no division by
//! `cos(latitude)`).

use super::GravityModel;
use crate::math::frames::Ecef;
use crate::math::{Scalar, Vec3};
use crate::world::Planet;

/// Point mass plus the J2 (oblateness) term.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ZonalJ2 {
    /// Gravitational parameter μ (m³/s²).
    pub mu_m3_s2: f64,
    /// Reference (equatorial) radius R of the coefficient (m).
    pub radius_m: f64,
    /// Unnormalized J2 (dimensionless).
    pub j2: f64,
}

impl ZonalJ2 {
    /// `planet`'s μ, equatorial radius and J2.
    pub fn of(planet: &Planet) -> Self {
        Self {
            mu_m3_s2: planet.mu_m3_s2,
            radius_m: planet.equatorial_radius_m,
            j2: planet.j[0],
        }
    }
}

/// Point mass plus the J2, J3 and J4 terms.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct ZonalJ2J3J4 {
    /// Gravitational parameter μ (m³/s²).
    pub mu_m3_s2: f64,
    /// Reference (equatorial) radius R of the coefficients (m).
    pub radius_m: f64,
    /// Unnormalized `[J2, J3, J4]` (dimensionless).
    pub j: [f64; 3],
}

impl ZonalJ2J3J4 {
    /// `planet`'s μ, equatorial radius and J2, J3, J4.
    pub fn of(planet: &Planet) -> Self {
        Self {
            mu_m3_s2: planet.mu_m3_s2,
            radius_m: planet.equatorial_radius_m,
            j: planet.j,
        }
    }
}

/// Point mass + J2 acceleration and potential (shared by both models).
#[inline(always)]
fn j2_terms<S: Scalar>(mu: f64, rr: f64, j2: f64, r_e: &Vec3<Ecef, S>) -> (Vec3<Ecef, S>, S) {
    let (x, y, z) = (r_e.x(), r_e.y(), r_e.z());
    let r2 = r_e.norm_squared();
    let r = r2.sqrt();
    let inv_r2 = r2.recip();
    let mu_r3 = S::c(mu) / (r2 * r);
    let u2 = z * z * inv_r2;
    // k = 3/2 J2 (R/r)²
    let k = S::c(1.5 * j2 * rr * rr) * inv_r2;
    let one = S::c(1.0);
    let fxy = -mu_r3 * (one + k * (one - u2 * 5.0));
    let fz = -mu_r3 * (one + k * (S::c(3.0) - u2 * 5.0));
    let g = Vec3::new(x * fxy, y * fxy, z * fz);
    // V = μ/r [1 − J2 (R/r)² (3u² − 1)/2]
    let v = S::c(mu) / r * (one - S::c(j2 * rr * rr) * inv_r2 * (u2 * 3.0 - one) * 0.5);
    (g, v)
}

impl GravityModel for ZonalJ2 {
    #[inline(always)]
    fn gravitation<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> Vec3<Ecef, S> {
        j2_terms(self.mu_m3_s2, self.radius_m, self.j2, r_e).0
    }

    #[inline]
    fn potential<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> S {
        j2_terms(self.mu_m3_s2, self.radius_m, self.j2, r_e).1
    }
}

impl ZonalJ2J3J4 {
    #[inline(always)]
    fn eval<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> (Vec3<Ecef, S>, S) {
        let (mu, rr) = (self.mu_m3_s2, self.radius_m);
        let [j2, j3, j4] = self.j;
        let (g2, v2) = j2_terms(mu, rr, j2, r_e);
        let (x, y, z) = (r_e.x(), r_e.y(), r_e.z());
        let r2 = r_e.norm_squared();
        let r = r2.sqrt();
        let inv_r2 = r2.recip();
        let u = z / r;
        let u2 = u * u;
        let r7 = r2 * r2 * r2 * r;
        let one = S::c(1.0);
        // J3: k3 = −5/2 J3 μ R³ / r⁷
        let k3 = S::c(-2.5 * j3 * mu * rr * rr * rr) / r7;
        let z2 = z * z;
        let h3 = z * 3.0 - z2 * z * inv_r2 * 7.0;
        let g3 = Vec3::new(
            x * h3 * k3,
            y * h3 * k3,
            (z2 * 6.0 - z2 * z2 * inv_r2 * 7.0 - r2 * 0.6) * k3,
        );
        // J4: k4 = 15/8 J4 μ R⁴ / r⁷
        let k4 = S::c(15.0 / 8.0 * j4 * mu * rr * rr * rr * rr) / r7;
        let u4 = u2 * u2;
        let h4 = one - u2 * 14.0 + u4 * 21.0;
        let g4 = Vec3::new(
            x * h4 * k4,
            y * h4 * k4,
            z * (S::c(5.0) - u2 * (70.0 / 3.0) + u4 * 21.0) * k4,
        );
        // V_n = −μ/r J_n (R/r)^n P_n(u)
        let rho = S::c(rr) / r;
        let rho3 = rho * rho * rho;
        let mu_r = S::c(mu) / r;
        let p3 = (u2 * u * 5.0 - u * 3.0) * 0.5;
        let p4 = (u4 * 35.0 - u2 * 30.0 + S::c(3.0)) * 0.125;
        let v34 = -mu_r * rho3 * (p3 * j3 + rho * p4 * j4);
        (g2 + g3 + g4, v2 + v34)
    }
}

impl GravityModel for ZonalJ2J3J4 {
    #[inline]
    fn gravitation<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> Vec3<Ecef, S> {
        self.eval(r_e).0
    }

    #[inline]
    fn potential<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> S {
        self.eval(r_e).1
    }
}
