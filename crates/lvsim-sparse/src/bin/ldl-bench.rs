//! Factorize/solve timing of the multifrontal LDLᵀ on the collocation-like KKT generator.
//!
//! `[LDL_THREADS=k] ldl-bench [R] [N...]` or `ldl-bench R --dump FILE...` (KKT dumps `n nnz` + `i j v`
//! lines, upper triangle; the reference inertia is not known there, the backward error is
//! printed):  `R` factorizations and `R` solves (default 50) for each `N`
//! (default 100 200 400). `LDL_BENCH_SOLVES=S` sets the number of solves apart (e.g. 0 to
//! count the factorizations alone under cachegrind); `LDL_SWEEPS=k` fixes the equilibration sweeps (default automatic), `LDL_U` the threshold.
//! Instruction counts per factorization: run under `valgrind --tool=cachegrind
//! --cache-sim=no` with `R` and `2R` and divide the difference by `R`.

use std::time::Instant;

use lvsim_sparse::generate::{UpperCsr, collocation_kkt, parse_triplets};
use lvsim_sparse::{Analysis, Factor};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // `LDL_THREADS=k`: run inside a rayon pool of k threads (k ≥ 2 factorizes the two
    // halves of a split analysis in parallel); default: on the main thread, serially.
    if let Some(k) = std::env::var("LDL_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
    {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(k).build()?;
        return pool
            .install(|| main_inner().map_err(|e| e.to_string()))
            .map_err(Into::into);
    }
    main_inner()
}

fn main_inner() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let reps: usize = args.first().map(|s| s.parse()).transpose()?.unwrap_or(50);
    if args.get(1).map(String::as_str) == Some("--dump") {
        for path in &args[2..] {
            let a = parse_triplets(&std::fs::read_to_string(path)?)?;
            run(path, &a, reps)?;
        }
        return Ok(());
    }
    let ns: Vec<usize> = if args.len() > 1 {
        args[1..]
            .iter()
            .map(|s| s.parse())
            .collect::<Result<_, _>>()?
    } else {
        vec![100, 200, 400]
    };
    for &np in &ns {
        let a = collocation_kkt(np, 7);
        run(&format!("N={np}"), &a, reps)?;
    }
    Ok(())
}

fn run(label: &str, a: &UpperCsr, reps: usize) -> Result<(), Box<dyn std::error::Error>> {
    {
        let t0 = Instant::now();
        let an = Analysis::new(a.n, &a.row_ptr, &a.cols)?;
        let t_an = t0.elapsed();
        let mut f = Factor::new(&an);
        if let Ok(v) = std::env::var("LDL_SWEEPS") {
            f.set_scaling_sweeps(Some(v.parse()?));
        }
        let u: f64 = std::env::var("LDL_U")
            .ok()
            .map(|v| v.parse())
            .transpose()?
            .unwrap_or(0.01);
        let mut inertia = f.factorize(&an, &a.vals, u)?;
        let t1 = Instant::now();
        for _ in 0..reps {
            inertia = f.factorize(&an, &a.vals, u)?;
        }
        let t_f = t1.elapsed() / reps.max(1) as u32;
        let b: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.37).sin()).collect();
        let mut x = b.clone();
        f.solve(&an, &mut x)?;
        let solves: usize = match std::env::var("LDL_BENCH_SOLVES") {
            Ok(v) => v.parse()?,
            Err(_) => reps,
        };
        let t2 = Instant::now();
        for _ in 0..solves {
            x.copy_from_slice(&b);
            f.solve(&an, &mut x)?;
        }
        let t_s = t2.elapsed() / solves.max(1) as u32;
        let r = a.matvec(&x);
        let res = r
            .iter()
            .zip(&b)
            .map(|(r, b)| (r - b).abs())
            .fold(0.0, f64::max);
        let xn = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let bn = b.iter().map(|v| v.abs()).fold(0.0, f64::max);
        // Normwise backward error ‖r‖∞ / (‖K‖∞ ‖x‖∞ + ‖b‖∞).
        let res = res / (a.norm_inf() * xn + bn);
        // Componentwise (Oettli–Prager) backward error: max_i |r_i| / (|K| |x| + |b|)_i.
        let abs_a = UpperCsr {
            vals: a.vals.iter().map(|v| v.abs()).collect(),
            ..a.clone()
        };
        let ax = abs_a.matvec(&x.iter().map(|v| v.abs()).collect::<Vec<_>>());
        let cw = r
            .iter()
            .zip(&b)
            .zip(&ax)
            .map(|((r, b), d)| {
                let den = d + b.abs();
                if den > 0.0 { (r - b).abs() / den } else { 0.0 }
            })
            .fold(0.0, f64::max);
        let st = f.stats();
        println!(
            "{label} n={} nnz={} split={:?} fronts={} max_front={} analysis={:?} factorize={:?} solve={:?} rescaled={} flops={} L_nnz={} delayed={} 2x2={} forced={} inertia=({},{},{}) backward_err={:.2e} componentwise={:.2e}",
            a.n,
            a.cols.len(),
            an.split(),
            st.fronts,
            st.max_front,
            t_an,
            t_f,
            t_s,
            st.rescaled,
            st.flops,
            st.factor_nnz,
            st.delayed,
            st.two_by_two,
            st.forced_pivots,
            inertia.positive,
            inertia.negative,
            inertia.zero,
            res,
            cw
        );
    }
    Ok(())
}
