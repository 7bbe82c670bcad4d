//! The paper's transformation matrices (section 3.2, eqs. 6–8, 11).
//!
//! Each function returns a frame-typed [`Rotation`]; `t_xy` is the paper's `T_XY`, mapping
//! vectors resolved in Y to X. All angles in radians. Conventions (the paper's):
//! - latitude λ (geodetic or geocentric, the caller's choice; see [`t_ne`]), longitude φ east;
//! - flight-path azimuth χ from north towards east, flight-path angle γ positive up;
//! - aerodynamic bank μ, angle of attack α, sideslip β (eq. 8).

use crate::math::frames::{BankedFlightPath, Body, Ecef, Eci, FlightPath, Ned, Stability, Wind};
use crate::math::{Rotation, Scalar};

/// T_EI (eq. 6a): ECI → ECEF for the Earth rotation angle `alpha_e` (rad).
///
/// The angle comes from an epoch (see [`crate::time`]), never from elapsed time alone.
#[inline]
pub fn t_ei<S: Scalar>(alpha_e: S) -> Rotation<Eci, Ecef, S> {
    Rotation::about_z(alpha_e)
}

/// T_NE (eq. 6b): ECEF → local NED at latitude `lat` and longitude `lon` (rad).
///
/// With geodetic latitude, N's down axis is the ellipsoid normal (the NED frame the NESC check
/// cases and most tools use); with geocentric latitude it points to the Earth's centre. The
/// matrix is the same function of the angle; the caller picks which latitude (the typed
/// positions in [`crate::world::ellipsoid`] do this for you).
#[inline]
pub fn t_ne<S: Scalar>(lat: S, lon: S) -> Rotation<Ecef, Ned, S> {
    let (sl, cl) = lat.sin_cos();
    let (so, co) = lon.sin_cos();
    let z = S::c(0.0);
    Rotation::from_matrix_unchecked(nalgebra::Matrix3::new(
        -sl * co,
        -sl * so,
        cl,
        -so,
        co,
        z,
        -cl * co,
        -cl * so,
        -sl,
    ))
}

/// T_KN (eq. 7): NED → kinematic frame K for azimuth `chi` and flight-path angle `gamma` (rad).
///
/// `T_KN = T_y(γ) · T_z(χ)`, written out as in eq. 7.
#[inline]
pub fn t_kn<S: Scalar>(chi: S, gamma: S) -> Rotation<Ned, FlightPath, S> {
    let (sc, cc) = chi.sin_cos();
    let (sg, cg) = gamma.sin_cos();
    Rotation::from_matrix_unchecked(nalgebra::Matrix3::new(
        cg * cc,
        cg * sc,
        -sg,
        -sc,
        cc,
        S::c(0.0),
        sg * cc,
        sg * sc,
        cg,
    ))
}

/// T_K̄K (eq. 8a): K → K̄, rotation by the aerodynamic bank angle `mu` (rad) about x_K.
#[inline]
pub fn t_kbar_k<S: Scalar>(mu: S) -> Rotation<FlightPath, BankedFlightPath, S> {
    Rotation::about_x(mu)
}

/// T_BK̄ (eq. 8b): K̄ → body for angle of attack `alpha` and sideslip `beta` (rad).
///
/// `T_BK̄ = T_y(α) · T_z(−β)`, written out as in eq. 8b.
#[inline]
pub fn t_b_kbar<S: Scalar>(alpha: S, beta: S) -> Rotation<BankedFlightPath, Body, S> {
    Rotation::from_matrix_unchecked(ty_tz_neg(alpha, beta))
}

/// `T_y(α) · T_z(−β)` written out (eq. 8b): the matrix of both T_BK̄ and T_BW (eq. 11).
#[inline]
fn ty_tz_neg<S: Scalar>(alpha: S, beta: S) -> nalgebra::Matrix3<S> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    ty_tz_neg_trig(sa, ca, sb, cb)
}

/// [`ty_tz_neg`] from the sines and cosines of α and β.
#[inline]
fn ty_tz_neg_trig<S: Scalar>(sa: S, ca: S, sb: S, cb: S) -> nalgebra::Matrix3<S> {
    nalgebra::Matrix3::new(
        ca * cb,
        -ca * sb,
        -sa,
        sb,
        cb,
        S::c(0.0),
        sa * cb,
        -sa * sb,
        ca,
    )
}

/// T_BN for wind-free flight from flight-path and aerodynamic angles:
/// `T_BN = T_BK̄ · T_K̄K · T_KN` (eqs. 7–8).
#[inline]
pub fn t_bn_from_flight_angles<S: Scalar>(
    chi: S,
    gamma: S,
    mu: S,
    alpha: S,
    beta: S,
) -> Rotation<Ned, Body, S> {
    // T_BN = T_y(α)·T_z(−β)·T_x(μ)·T_KN(χ, γ). Each elementary rotation is applied to the
    // rows it mixes (a plane rotation: 4 products and 2 sums per column) instead of a full
    // 3×3 product (27 and 18): the same matrix up to round-off, at a third of the cost on
    // the second-order duals of the optimizer's Hessian (where each product is ~100 flops).
    let k = t_kn(chi, gamma);
    let km = k.matrix();
    // Columns of T_KN (each column is rotated independently).
    let mut cols = [0, 1, 2].map(|c| [km[(0, c)], km[(1, c)], km[(2, c)]]);
    let (sm, cm) = mu.sin_cos();
    let (sb, cb) = beta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    for col in &mut cols {
        // T_x(μ) = [[1,0,0],[0,c,s],[0,−s,c]]: rows 1, 2.
        let (r1, r2) = (col[1], col[2]);
        col[1] = r1 * cm + r2 * sm;
        col[2] = r2 * cm - r1 * sm;
        // T_z(−β) = [[c,−s,0],[s,c,0],[0,0,1]]: rows 0, 1.
        let (r0, r1) = (col[0], col[1]);
        col[0] = r0 * cb - r1 * sb;
        col[1] = r0 * sb + r1 * cb;
        // T_y(α) = [[c,0,−s],[0,1,0],[s,0,c]]: rows 0, 2.
        let (r0, r2) = (col[0], col[2]);
        col[0] = r0 * ca - r2 * sa;
        col[2] = r0 * sa + r2 * ca;
    }
    let [c0, c1, c2] = cols;
    Rotation::from_matrix_unchecked(nalgebra::Matrix3::new(
        c0[0], c1[0], c2[0], c0[1], c1[1], c2[1], c0[2], c1[2], c2[2],
    ))
}

/// T_BS: stability → body for the effective angle of attack `alpha` (rad): `T_y(α)` (eq. 11).
///
/// The stability frame's x axis is the projection of v_air onto the body x–z plane.
#[inline]
pub fn t_bs<S: Scalar>(alpha: S) -> Rotation<Stability, Body, S> {
    Rotation::about_y(alpha)
}

/// T_SW: wind → stability for the effective sideslip `beta` (rad): `T_z(−β)` (eq. 11).
#[inline]
pub fn t_sw<S: Scalar>(beta: S) -> Rotation<Wind, Stability, S> {
    Rotation::about_z(-beta)
}

/// T_BW = T_BS · T_SW: wind (air-path) → body for effective α*, β* (eq. 11). Same form as
/// T_BK̄ (eq. 8b); aerodynamic coefficients given as (C_D, C_Y, C_L) act along −x_W, y_W, −z_W.
#[inline]
pub fn t_bw<S: Scalar>(alpha: S, beta: S) -> Rotation<Wind, Body, S> {
    // T_BS(α)·T_SW(β) = T_y(α)·T_z(−β), written out (the product's zero terms dropped).
    Rotation::from_matrix_unchecked(ty_tz_neg(alpha, beta))
}

/// T_BW (eq. 11) straight from the air-relative velocity in B, `v = [u, v, w]`, without the
/// angles: with `V = |v|` and `V_xz = √(u² + w²)`, `cos α = u/V_xz`, `sin α = w/V_xz`,
/// `cos β = V_xz/V`, `sin β = v/V` — the sines and cosines of the α = atan2(w, u) and
/// β = asin(v/V) of [`crate::kinematics::angles::AeroAngles::from_v_air_body`], to round-off,
/// for one square root and four divisions instead of two `sin_cos`. At `V_xz = 0` (β = ±90°)
/// α is atan2(0, 0) = 0 as there. `None` for `V = 0` (the angles are undefined).
#[inline]
pub fn t_bw_from_v_air_body<S: Scalar>(
    v_air_b: &crate::math::Vec3<Body, S>,
) -> Option<Rotation<Wind, Body, S>> {
    let (u, v, w) = (v_air_b.x(), v_air_b.y(), v_air_b.z());
    let v_xz = (u * u + w * w).sqrt();
    let speed = v_air_b.norm();
    if speed.value() <= 0.0 {
        return None;
    }
    let (sa, ca) = if v_xz.value() > 0.0 {
        (w / v_xz, u / v_xz)
    } else {
        (S::c(0.0), S::c(1.0))
    };
    let sb = (v / speed).clamped(-1.0, 1.0);
    let cb = v_xz / speed;
    Some(Rotation::from_matrix_unchecked(ty_tz_neg_trig(
        sa, ca, sb, cb,
    )))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;

    /// Round-off bound for products of a few 3×3 f64 matrices.
    const ROUNDOFF: f64 = 1e-14;

    /// T_BW from the velocity components equals T_BW of the angles of
    /// `AeroAngles::from_v_air_body` (and maps x_W onto the velocity direction), including
    /// tail-first flight and β = ±90°; none at rest.
    #[test]
    fn t_bw_from_v_air_body_equals_t_bw_of_the_angles() {
        use crate::kinematics::angles::AeroAngles;
        for v in [
            [250.0, 12.0, 30.0],
            [-80.0, -40.0, 15.0],
            [3.0, -900.0, -2.0],
            [0.0, 5.0, 0.0],
            [0.0, -5.0, 0.0],
            [1e-3, 0.0, -7.0],
        ] {
            let v_b = Vec3::<Body>::new(v[0], v[1], v[2]);
            let a = AeroAngles::from_v_air_body(&v_b);
            let fast = t_bw_from_v_air_body(&v_b).unwrap();
            let e = (fast.matrix() - t_bw(a.alpha, a.beta).matrix()).abs().max();
            assert!(e < ROUNDOFF, "{v:?}: {e:e}");
            let x_w = fast * Vec3::<Wind>::new(a.airspeed, 0.0, 0.0);
            assert!((x_w - v_b).norm() < ROUNDOFF * a.airspeed, "{v:?}");
        }
        assert!(t_bw_from_v_air_body(&Vec3::<Body>::new(0.0, 0.0, 0.0)).is_none());
    }

    #[test]
    fn t_bn_and_t_bw_equal_the_products_of_their_factors() {
        for (i, &(chi, gamma, mu, alpha, beta)) in [
            (0.7, -0.3, 0.2, 0.1, -0.05),
            (-2.9, 1.4, -1.2, 0.9, 0.6),
            (3.1, -1.5, 3.0, -1.4, -1.3),
        ]
        .iter()
        .enumerate()
        {
            let fast = t_bn_from_flight_angles(chi, gamma, mu, alpha, beta);
            let product = t_b_kbar(alpha, beta) * t_kbar_k(mu) * t_kn(chi, gamma);
            let e = (fast.matrix() - product.matrix()).abs().max();
            assert!(e < ROUNDOFF, "case {i}: |ΔT_BN| = {e:e}");
            let bw = t_bw(alpha, beta);
            let product = t_bs(alpha) * t_sw(beta);
            let e = (bw.matrix() - product.matrix()).abs().max();
            assert!(e < ROUNDOFF, "case {i}: |ΔT_BW| = {e:e}");
        }
    }

    #[test]
    fn t_kn_matches_eq7_elementwise() {
        let (chi, gamma) = (0.7_f64, -0.3_f64);
        let t = t_kn(chi, gamma);
        let (sc, cc) = chi.sin_cos();
        let (sg, cg) = gamma.sin_cos();
        let eq7 = [
            [cg * cc, cg * sc, -sg],
            [-sc, cc, 0.0],
            [sg * cc, sg * sc, cg],
        ];
        for (i, row) in eq7.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert!((t.at(i, j) - v).abs() < ROUNDOFF, "T_KN[{i}][{j}]");
            }
        }
    }

    #[test]
    fn t_b_kbar_matches_eq8b_elementwise() {
        let (a, b) = (0.2_f64, -0.15_f64);
        let t = t_b_kbar(a, b);
        let (sa, ca) = a.sin_cos();
        let (sb, cb) = b.sin_cos();
        let eq8b = [
            [ca * cb, -ca * sb, -sa],
            [sb, cb, 0.0],
            [sa * cb, -sa * sb, ca],
        ];
        for (i, row) in eq8b.iter().enumerate() {
            for (j, v) in row.iter().enumerate() {
                assert!((t.at(i, j) - v).abs() < ROUNDOFF, "T_BK̄[{i}][{j}]");
            }
        }
        // Stability/wind chain has the same form.
        assert!(
            t_bw(a, b)
                .matrix()
                .relative_eq(t.matrix(), ROUNDOFF, ROUNDOFF)
        );
    }

    #[test]
    fn t_ne_down_points_to_centre_on_sphere() {
        // At geocentric (lat, lon), down in N is −r̂ in E.
        let (lat, lon) = (0.6_f64, -1.2_f64);
        let r_e = Vec3::<Ecef>::new(lat.cos() * lon.cos(), lat.cos() * lon.sin(), lat.sin());
        let d = t_ne(lat, lon) * r_e;
        assert!((d.z() + 1.0).abs() < ROUNDOFF && d.x().abs() < ROUNDOFF);
    }
}
