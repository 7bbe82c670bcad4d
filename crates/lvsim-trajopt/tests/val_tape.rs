//! The tape derivatives ([`lvsim_trajopt::tape`]: the Jacobian of the point functions and
//! the Hessian of their weighted sum) against the independent num-dual passes on the
//! benchmark problems' guess points (Betts shuttle entry, Delta III ascent: every phase),
//! and the structural sparsity the tape reports against the values of the reference.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

use lvsim_trajopt::model::InputMask;

/// Both passes apply the same derivative rules to the same model operations; they differ
/// in the order of the floating-point sums (forward vectors and second-order duals against
/// recorded local partials and a reverse sweep): round-off only, relative to the largest
/// entry of the row (Jacobian) or of the block (Hessian), where cancellation happens.
const REL_TOL: f64 = 1e-12;

/// Stack for the reference passes: the 16-wide Dual2 numbers are ~2 KiB each.
const STACK_BYTES: usize = 256 << 20;

fn load(name: &str) -> lvsim_trajopt::ocp_file::OcpCase {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt")
        .join(name);
    lvsim_trajopt::ocp_file::load_problem(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

/// Compares at every guess point of every phase; returns the structural-zero counts
/// `(jacobian zeros, jacobian entries, hessian zeros, hessian entries)` summed over points.
fn compare(name: &str) -> (usize, usize, usize, usize) {
    let case = load(name);
    let mut counts = (0, 0, 0, 0);
    for phase in &case.problem.phases {
        let m = &*phase.model;
        let d = m.dims();
        let (nz, no) = (d.nz(), d.nout());
        let g = &phase.guess;
        let w_f: Vec<f64> = (0..d.nx).map(|i| 0.3 - 0.1 * i as f64).collect();
        let w_p: Vec<f64> = (0..d.np).map(|i| 0.2 + 0.05 * i as f64).collect();
        let w_l = if d.nl > 0 { 0.7 } else { 0.0 };
        for i in 0..g.time_s.len() {
            let mut z = g.states[i].clone();
            z.extend(&g.controls[i]);
            z.push(g.time_s[i]);
            let (mut out, mut jac) = (vec![0.0; no], vec![0.0; no * nz]);
            let (mut out_r, mut jac_r) = (vec![0.0; no], vec![0.0; no * nz]);
            m.jacobian_tape(&z, &mut out, &mut jac).unwrap();
            m.jacobian(&z, &mut out_r, &mut jac_r).unwrap();
            let mut out_f = vec![0.0; no];
            m.values(&z, &mut out_f).unwrap();
            // The tape evaluates the model's operations with f64's formulas.
            assert_eq!(out, out_f, "{name} point {i}: values");
            for (a, r) in out.iter().zip(&out_r) {
                assert!(
                    (a - r).abs() <= REL_TOL * r.abs(),
                    "{name} point {i}: {a} vs {r}"
                );
            }
            let s = m.structure(&z).unwrap();
            for r in 0..no {
                let row = &jac[r * nz..(r + 1) * nz];
                let row_r = &jac_r[r * nz..(r + 1) * nz];
                let scale = max_abs(row_r);
                for c in 0..nz {
                    assert!(
                        (row[c] - row_r[c]).abs() <= REL_TOL * scale,
                        "{name} point {i}: J[{r}][{c}] = {} vs reference {}",
                        row[c],
                        row_r[c]
                    );
                    if !s.jacobian[r].contains(c) {
                        assert_eq!(row_r[c], 0.0, "{name} point {i}: J[{r}][{c}] structural");
                        counts.0 += 1;
                    }
                }
            }
            counts.1 += no * nz;
            let (mut p, mut gp, mut h) = (0.0, vec![0.0; nz], vec![0.0; nz * nz]);
            let (mut p_r, mut gp_r, mut h_r) = (0.0, vec![0.0; nz], vec![0.0; nz * nz]);
            m.hessian_active(
                InputMask::all(nz),
                &z,
                1800.0,
                &w_f,
                w_l,
                &w_p,
                &mut p,
                &mut gp,
                &mut h,
            )
            .unwrap();
            m.hessian(&z, 1800.0, &w_f, w_l, &w_p, &mut p_r, &mut gp_r, &mut h_r)
                .unwrap();
            assert!(
                (p - p_r).abs() <= REL_TOL * p_r.abs(),
                "{name} point {i}: φ_T"
            );
            let gscale = max_abs(&gp_r);
            for (a, r) in gp.iter().zip(&gp_r) {
                assert!(
                    (a - r).abs() <= REL_TOL * gscale,
                    "{name} point {i}: ∇φ_T {a} vs {r}"
                );
            }
            let hscale = max_abs(&h_r);
            for r in 0..nz {
                for c in 0..nz {
                    let (a, b) = (h[r * nz + c], h_r[r * nz + c]);
                    assert!(
                        (a - b).abs() <= REL_TOL * hscale,
                        "{name} point {i}: H[{r}][{c}] = {a} vs reference {b}"
                    );
                    if !s.hessian[r].contains(c) {
                        assert_eq!(b, 0.0, "{name} point {i}: H[{r}][{c}] structural");
                        counts.2 += 1;
                    }
                }
            }
            counts.3 += nz * nz;
            // The Hessian from the Jacobian's kept recording (what the transcription uses at
            // a point whose Jacobian it has just evaluated) equals the one recorded for it,
            // for every input set and for the structural active set: the kept tape's extra
            // nodes (on inputs not seeded) only add exact zeros.
            let mut keep = lvsim_trajopt::tape::PointTape::default();
            let (mut out_k, mut jac_k) = (vec![0.0; no], vec![0.0; no * nz]);
            m.jacobian_tape_keep(&z, &mut out_k, &mut jac_k, &mut keep)
                .unwrap();
            assert_eq!(
                (&out_k, &jac_k),
                (&out, &jac),
                "{name} point {i}: kept Jacobian"
            );
            let mut active = InputMask::empty();
            for r in 0..nz {
                if s.hessian[r].count() > 0 {
                    active.insert(r);
                }
            }
            for mask in [InputMask::all(nz), active] {
                let (mut pa, mut ga, mut ha) = (0.0, vec![0.0; nz], vec![0.0; nz * nz]);
                let (mut pk, mut gk, mut hk) = (0.0, vec![0.0; nz], vec![0.0; nz * nz]);
                m.hessian_active(mask, &z, 1800.0, &w_f, w_l, &w_p, &mut pa, &mut ga, &mut ha)
                    .unwrap();
                m.hessian_from_tape(
                    &keep, mask, &z, 1800.0, &w_f, w_l, &w_p, &mut pk, &mut gk, &mut hk,
                )
                .unwrap();
                assert_eq!(pa, pk, "{name} point {i}: kept φ_T");
                assert_eq!(ga, gk, "{name} point {i}: kept ∇φ_T");
                assert_eq!(ha, hk, "{name} point {i}: kept Hessian, mask {mask:?}");
            }
        }
    }
    eprintln!(
        "{name}: structural zeros: Jacobian {} of {} entries, Hessian {} of {}",
        counts.0, counts.1, counts.2, counts.3
    );
    counts
}

fn on_big_stack(f: fn()) {
    std::thread::Builder::new()
        .stack_size(STACK_BYTES)
        .spawn(f)
        .unwrap()
        .join()
        .unwrap();
}

#[test]
fn val_tape_equals_num_dual_on_shuttle() {
    on_big_stack(|| {
        let (jz, _, hz, _) = compare("betts-shuttle-crossrange.toml");
        // The shuttle glides: the propellant state influences nothing.
        assert!(jz > 0 && hz > 0);
    });
}

#[test]
fn val_tape_equals_num_dual_on_delta_iii() {
    on_big_stack(|| {
        compare("delta-iii-ascent.toml");
    });
}
