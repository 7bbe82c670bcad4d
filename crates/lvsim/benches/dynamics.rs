//! Cost of one 6-DOF derivative evaluation, `lvsim::sim::dynamics::SixDof::evaluate::<f64>`
//! (and `evaluate_rates`, the integrator's path that skips output-only quantities, and
//! `rates_with_altitude`, what the simulator's integrator calls: derivative and altitude only),
//! on the two problems of the JSBSim comparison (`bench/jsbsim_compare.sh`): the NESC tumbling
//! brick (case 2: rotating WGS-84, J2 gravity, US76 atmosphere, no aerodynamics) and JSBSim's
//! `ball` (same environment plus one aerodynamic table term, C_D(Mach) = 0). Each is built from
//! its shipped case file and evaluated at its initial state, so the figure is the bare model
//! cost without the integrator, event detection and output recording that `lvsim-bench`
//! includes.
#![allow(clippy::unwrap_used, clippy::expect_used)] // benchmark setup may unwrap

use std::hint::black_box;
use std::path::PathBuf;

use criterion::{Criterion, criterion_group, criterion_main};
use lvsim::sim::case::load_case;
use lvsim::sim::dynamics::{Controls, SixDof};
use lvsim::sim::run::Mission;
use nalgebra::SVector;

fn model(case: &str) -> (SixDof, SVector<f64, 14>) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(case);
    let m: Mission = load_case(&path).unwrap();
    let x = m.initial.state_6dof();
    let sys = SixDof {
        env: m.env.clone(),
        body: m.phases[0].body.clone(),
    };
    (sys, x)
}

fn bench(c: &mut Criterion) {
    let controls = Controls::<f64>::zero();
    for (name, case) in [
        (
            "six_dof_evaluate/nesc_brick",
            "nesc/atmos_02_tumbling_brick.toml",
        ),
        ("six_dof_evaluate/jsbsim_ball", "jsbsim-ball.toml"),
    ] {
        let (sys, x) = model(case);
        // Fails loudly here, not inside the timing loop, if the state is outside the models.
        sys.evaluate(0.0, &x, &controls).unwrap();
        c.bench_function(name, |b| {
            b.iter(|| {
                black_box(&sys)
                    .evaluate(black_box(0.0), black_box(&x), &controls)
                    .map(|(dx, _)| dx)
            })
        });
        // The integrator's path: the same derivative without the output-only quantities.
        c.bench_function(&name.replace("evaluate", "evaluate_rates"), |b| {
            b.iter(|| {
                black_box(&sys)
                    .evaluate_rates(black_box(0.0), black_box(&x), &controls)
                    .map(|(dx, _)| dx)
            })
        });
        // What the simulator's integrator calls: derivative and altitude only.
        c.bench_function(&name.replace("evaluate", "rates_with_altitude"), |b| {
            b.iter(|| black_box(&sys).rates_with_altitude(black_box(0.0), black_box(&x), &controls))
        });
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
