//! Per-point cost of the model derivatives on the Betts shuttle entry problem
//! (flight-path states, α and bank controls: n_z = 10): values, Jacobian (forward duals, and
//! through the tape), the reference Hessian (full Dual2 pass over all inputs), the Hessian
//! over the active inputs only (the transcription's path: packed Dual2, and the tape), both
//! over all inputs, the tape's structural sparsity, the kept recording (Jacobian recorded into a
//! per-point buffer, Hessian sweeps on it, hot and over 801 kept tapes); and the Delta III ascent.

#![allow(clippy::unwrap_used, clippy::panic)] // benchmark set-up may unwrap

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use lvsim_trajopt::model::InputMask;

/// A problem file's first phase, the point `z = [x, u, t]` in the middle of its guess, and the
/// active inputs over all guess points (as the transcription finds them).
fn setup(name: &str) -> (lvsim_trajopt::ocp_file::OcpCase, Vec<f64>, InputMask) {
    let file = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/trajopt")
        .join(name);
    let case = lvsim_trajopt::ocp_file::load_problem(&file).unwrap_or_else(|e| panic!("{e}"));
    let phase = &case.problem.phases[0];
    let (m, g) = (&phase.model, &phase.guess);
    let d = m.dims();
    let point = |i: usize| {
        let mut z = g.states[i].clone();
        z.extend(&g.controls[i]);
        z.push(g.time_s[i]);
        z
    };
    let mut out = vec![0.0; d.nout()];
    let mut jac = vec![0.0; d.nout() * d.nz()];
    let mut active = InputMask::empty();
    for i in 0..g.time_s.len() {
        m.jacobian(&point(i), &mut out, &mut jac).unwrap();
        active.widen_from_jacobian(d, &jac);
    }
    let z = point(g.time_s.len() / 2);
    eprintln!(
        "{name}: n_z = {}, active inputs = {}, tape: {} nodes",
        d.nz(),
        active.count(),
        m.structure(&z).unwrap().tape_nodes
    );
    (case, z, active)
}

/// Outputs, Jacobian, weights and Hessian buffers of one point.
struct Buffers {
    out: Vec<f64>,
    jac: Vec<f64>,
    w_f: Vec<f64>,
    w_p: Vec<f64>,
    phi: f64,
    gp: Vec<f64>,
    h: Vec<f64>,
}

impl Buffers {
    fn new(d: lvsim_trajopt::model::Dims) -> Self {
        Self {
            out: vec![0.0; d.nout()],
            jac: vec![0.0; d.nout() * d.nz()],
            w_f: vec![0.3; d.nx],
            w_p: vec![0.1; d.np],
            phi: 0.0,
            gp: vec![0.0; d.nz()],
            h: vec![0.0; d.nz() * d.nz()],
        }
    }
}

fn bench(c: &mut Criterion) {
    let (case, z, active) = setup("betts-shuttle-crossrange.toml");
    let m = &case.problem.phases[0].model;
    let d = m.dims();
    let Buffers {
        mut out,
        mut jac,
        w_f,
        w_p,
        mut phi,
        mut gp,
        mut h,
    } = Buffers::new(d);
    let mut grp = c.benchmark_group("shuttle_point");
    grp.bench_function("values", |b| {
        b.iter(|| m.values(black_box(&z), &mut out).unwrap())
    });
    grp.bench_function("jacobian", |b| {
        b.iter(|| m.jacobian(black_box(&z), &mut out, &mut jac).unwrap())
    });
    grp.bench_function("hessian_reference", |b| {
        b.iter(|| {
            m.hessian(
                black_box(&z),
                2000.0,
                &w_f,
                0.0,
                &w_p,
                &mut phi,
                &mut gp,
                &mut h,
            )
            .unwrap()
        })
    });
    grp.bench_function("hessian_active", |b| {
        b.iter(|| {
            m.hessian_active(
                active,
                black_box(&z),
                2000.0,
                &w_f,
                0.0,
                &w_p,
                &mut phi,
                &mut gp,
                &mut h,
            )
            .unwrap()
        })
    });
    // The packed type and the tape over all inputs (no inert-input reduction), to separate
    // the two gains.
    let all = InputMask::all(d.nz());
    grp.bench_function("jacobian_tape", |b| {
        b.iter(|| m.jacobian_tape(black_box(&z), &mut out, &mut jac).unwrap())
    });
    grp.bench_function("hessian_tape_all_inputs", |b| {
        b.iter(|| {
            m.hessian_active(
                all,
                black_box(&z),
                2000.0,
                &w_f,
                0.0,
                &w_p,
                &mut phi,
                &mut gp,
                &mut h,
            )
            .unwrap()
        })
    });
    grp.bench_function("structure", |b| {
        b.iter(|| m.structure(black_box(&z)).unwrap())
    });
    // The transcription's path: the Jacobian recording kept per point, the Hessian's sweeps
    // on it — one point (tape in cache), and 801 points in turn (as at N = 400 Hermite–
    // Simpson, where the kept tapes do not fit in the L2 cache).
    let mut keep = lvsim_trajopt::tape::PointTape::default();
    grp.bench_function("jacobian_tape_keep", |b| {
        b.iter(|| {
            m.jacobian_tape_keep(black_box(&z), &mut out, &mut jac, &mut keep)
                .unwrap()
        })
    });
    let hess_kept = |b: &mut criterion::Bencher<'_>, tapes: &[lvsim_trajopt::tape::PointTape]| {
        let (mut phi, mut gp, mut h) = (0.0, vec![0.0; d.nz()], vec![0.0; d.nz() * d.nz()]);
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) % tapes.len();
            m.hessian_from_tape(
                &tapes[i],
                active,
                black_box(&z),
                2000.0,
                &w_f,
                0.0,
                &w_p,
                &mut phi,
                &mut gp,
                &mut h,
            )
            .unwrap()
        })
    };
    grp.bench_function("hessian_from_tape", |b| {
        hess_kept(b, std::slice::from_ref(&keep))
    });
    let many: Vec<_> = (0..801)
        .map(|_| {
            let mut t = lvsim_trajopt::tape::PointTape::default();
            m.jacobian_tape_keep(&z, &mut out, &mut jac, &mut t)
                .unwrap();
            t
        })
        .collect();
    grp.bench_function("hessian_from_tape_801_points", |b| hess_kept(b, &many));
    grp.finish();
    delta3(c);
}

/// The Delta III ascent (ECI states, thrust-axis controls, first phase: n_z = 11): values,
/// the dual and the tape Jacobian, the tape Hessian over the active inputs.
fn delta3(c: &mut Criterion) {
    let (case, z, active) = setup("delta-iii-ascent-eci.toml");
    let m = &case.problem.phases[0].model;
    let d = m.dims();
    let Buffers {
        mut out,
        mut jac,
        w_f,
        w_p,
        mut phi,
        mut gp,
        mut h,
    } = Buffers::new(d);
    let mut grp = c.benchmark_group("delta3_point");
    grp.bench_function("values", |b| {
        b.iter(|| m.values(black_box(&z), &mut out).unwrap())
    });
    grp.bench_function("jacobian", |b| {
        b.iter(|| m.jacobian(black_box(&z), &mut out, &mut jac).unwrap())
    });
    grp.bench_function("jacobian_tape", |b| {
        b.iter(|| m.jacobian_tape(black_box(&z), &mut out, &mut jac).unwrap())
    });
    grp.bench_function("hessian_active", |b| {
        b.iter(|| {
            m.hessian_active(
                active,
                black_box(&z),
                900.0,
                &w_f,
                0.0,
                &w_p,
                &mut phi,
                &mut gp,
                &mut h,
            )
            .unwrap()
        })
    });
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
