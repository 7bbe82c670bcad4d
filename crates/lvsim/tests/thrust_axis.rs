//! The thrust-axis attitude of the 3-DOF model (`Controls::thrust_axis_i`): T_BN is a proper
//! rotation whose body x axis is the commanded direction and whose body y axis is
//! perpendicular to the Earth's axis; degenerate axes are errors.

#![allow(clippy::unwrap_used)] // tests may unwrap

use lvsim::kinematics::transforms::t_ne;
use lvsim::math::Vec3;
use lvsim::math::frames::{Ecef, Ned};
use lvsim::sim::dynamics::t_bn_from_thrust_axis;

/// Round-off of a handful of products, norms and divisions of O(1) numbers.
const ROUNDOFF: f64 = 1e-14;

#[test]
fn thrust_axis_attitude_is_a_rotation_with_body_x_along_the_axis() {
    let d2r = std::f64::consts::PI / 180.0;
    for &(lat, lon) in &[(28.5, 0.0), (-60.0, 135.0), (89.0, -10.0), (0.0, 200.0)] {
        let tne = t_ne(lat * d2r, lon * d2r);
        let k_n = tne * Vec3::<Ecef>::new(0.0, 0.0, 1.0);
        for d in [
            Vec3::<Ned>::new(0.0, 0.0, -1.0), // vertical up: the lift-off case
            Vec3::<Ned>::new(3.0, -4.0, 1.0),
            Vec3::<Ned>::new(-0.2, 1e-3, 0.9),
        ] {
            let t = t_bn_from_thrust_axis(&d, &tne).unwrap();
            let m = t.matrix();
            let e = (m * m.transpose() - nalgebra::Matrix3::identity())
                .abs()
                .max();
            assert!(e < ROUNDOFF, "not orthonormal: {e:e}");
            assert!((m.determinant() - 1.0).abs() < ROUNDOFF, "not proper");
            let dn = d.raw() / d.norm();
            let x = m.row(0).transpose();
            assert!((x - dn).abs().max() < ROUNDOFF, "body x not along the axis");
            let y = m.row(1).transpose();
            assert!(y.dot(k_n.raw()).abs() < ROUNDOFF, "body y not ⟂ Earth axis");
        }
        // Along the Earth's axis, zero or NaN: errors, not a silent roll.
        assert!(t_bn_from_thrust_axis(&k_n, &tne).is_err());
        assert!(t_bn_from_thrust_axis(&(k_n * -2.0), &tne).is_err());
        assert!(t_bn_from_thrust_axis(&Vec3::<Ned>::zeros(), &tne).is_err());
        assert!(t_bn_from_thrust_axis(&Vec3::<Ned>::new(f64::NAN, 0.0, 1.0), &tne).is_err());
    }
}
