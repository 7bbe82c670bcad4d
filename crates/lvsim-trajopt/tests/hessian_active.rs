//! The Hessian over the active inputs only ([`PointFunctions::hessian_active`]) against the
//! reference full second-order pass ([`PointFunctions::hessian`]) on the Betts shuttle entry
//! model, and the inert-input detection that feeds it.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

use lvsim_trajopt::model::{Dims, InputMask};

/// Agreement of the reduced pass (the tape's forward-over-reverse sweeps over the active
/// inputs) with the full num-dual Dual2 pass, relative to the block's largest entry: two
/// independent orders of the same floating-point operations, so round-off of the block's
/// scale (entries that cancel to ~0 come out as ±1e-14 of it in one and 1e-19 in the other).
const REL_TOL: f64 = 1e-12;

fn shuttle() -> lvsim_trajopt::ocp_file::OcpCase {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt/betts-shuttle-crossrange.toml");
    lvsim_trajopt::ocp_file::load_problem(&file).unwrap_or_else(|e| panic!("{e}"))
}

/// Stack for the comparison: unoptimized (test-profile) builds of the full model on the
/// reference 10-wide Dual2 type (~900 bytes per number) overflow the default 2 MiB.
const STACK_BYTES: usize = 256 << 20;

#[test]
fn active_hessian_equals_reference_on_shuttle() {
    std::thread::Builder::new()
        .stack_size(STACK_BYTES)
        .spawn(compare_on_shuttle)
        .unwrap()
        .join()
        .unwrap();
}

fn compare_on_shuttle() {
    let case = shuttle();
    let phase = &case.problem.phases[0];
    let m = &phase.model;
    let d = m.dims();
    let g = &phase.guess;
    let n = g.time_s.len();
    let point = |i: usize| {
        let mut z = g.states[i].clone();
        z.extend(&g.controls[i]);
        z.push(g.time_s[i]);
        z
    };
    let mut out = vec![0.0; d.nout()];
    let mut jac = vec![0.0; d.nout() * d.nz()];
    let mut active = InputMask::empty();
    for i in 0..n {
        m.jacobian(&point(i), &mut out, &mut jac).unwrap();
        active.widen_from_jacobian(d, &jac);
    }
    // The shuttle glides: the propellant state has no influence (no burning tank), so the
    // reduced pass is really exercised.
    assert!(!active.contains(6), "propellant should be inert");
    assert!(active.count() < d.nz());
    let w_f: Vec<f64> = (0..d.nx).map(|i| 0.3 - 0.1 * i as f64).collect();
    let w_p: Vec<f64> = (0..d.np).map(|i| 0.2 + 0.05 * i as f64).collect();
    let nz = d.nz();
    for i in [0, n / 4, n / 2, 3 * n / 4, n - 1] {
        let z = point(i);
        let (mut phi_r, mut phi_a) = (0.0, 0.0);
        let (mut g_r, mut g_a) = (vec![0.0; nz], vec![0.0; nz]);
        let (mut h_r, mut h_a) = (vec![0.0; nz * nz], vec![0.0; nz * nz]);
        m.hessian(&z, 1800.0, &w_f, 0.7, &w_p, &mut phi_r, &mut g_r, &mut h_r)
            .unwrap();
        m.hessian_active(
            active, &z, 1800.0, &w_f, 0.7, &w_p, &mut phi_a, &mut g_a, &mut h_a,
        )
        .unwrap();
        // Point 0 has a heading of exactly 90° (v_n ≈ 0 inside atan2(v_e, v_n)): a near-singular
        // point where the result depends on the order of the floating-point operations.
        let scale = h_r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        assert!(scale > 0.0);
        for (k, (a, r)) in h_a.iter().zip(&h_r).enumerate() {
            assert!(
                (a - r).abs() <= REL_TOL * r.abs().max(scale),
                "point {i}: H[{}][{}] = {a} vs reference {r}",
                k / nz,
                k % nz
            );
        }
        let gscale = g_r.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        for (a, r) in g_a.iter().zip(&g_r) {
            assert!((a - r).abs() <= REL_TOL * gscale, "gradient {a} vs {r}");
        }
        assert!((phi_a - phi_r).abs() <= REL_TOL * phi_r.abs());
        // Inert rows/columns of the reference are exactly zero too.
        for r in (0..nz).filter(|&r| !active.contains(r)) {
            assert!((0..nz).all(|c| h_r[r * nz + c] == 0.0 && h_r[c * nz + r] == 0.0));
        }
    }
}

#[test]
fn mask_widens_on_nonzero_excluded_column() {
    let d = Dims {
        nx: 2,
        nu: 0,
        np: 0,
        nl: 0,
    };
    // nz = 3, nout = 2: column 1 zero, column 2 only NaN.
    let jac = [1.0, 0.0, 0.0, 0.5, 0.0, f64::NAN];
    let mut m = InputMask::from_jacobian(d, &jac);
    assert!(m.contains(0) && !m.contains(1) && m.contains(2));
    assert_eq!(m.count(), 2);
    assert!(!m.widen_from_jacobian(d, &jac));
    assert!(m.widen_from_jacobian(d, &[0.0, -1e-300, 0.0, 0.0, 0.0, 0.0]));
    assert_eq!(m, InputMask::all(3));
}
