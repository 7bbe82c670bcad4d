//! Benchmark runner for `bench/trajopt_compare.sh`: solves a problem file on the given meshes
//! and prints one JSON line per run: intervals, iterations, optimum, total time (problem file
//! load + transcription + derivative structures + solve) and solve-only time (in IPOPT,
//! including the derivative evaluations it calls), the NLP's Jacobian and Hessian non-zeros
//! (`jac_nnz`, `hess_nnz`, last pass) and whether a pass fell back to the dense structure
//! (`structure_fallback`). Of `--repeat` runs, the total time and the solve time are each the
//! best (as on the CasADi side); `--times` prints every run's to stderr. The NLP has the dense per-point structure
//! (the default) or, with `--tape`, the tape's (`--dense` is accepted too); `--parallel` /
//! `--serial` override the problem file's point evaluation (default parallel).
//!
//! `lvsim-trajopt-bench PROBLEM.toml [--method hs|radau:K] [--repeat R] [--times] [--dense|--tape] [--parallel|--serial] [--ipopt NAME=VALUE …] N [N …]`

use std::path::Path;
use std::time::Instant;

use lvsim_trajopt::collocation::Method;
use lvsim_trajopt::ipopt::OptionValue;
use lvsim_trajopt::ocp_file::load_problem;
use lvsim_trajopt::solve::optimize;
use lvsim_trajopt::transcription::Sparsity;

/// One run's figures.
struct Run {
    total: f64,
    solve: f64,
    it: usize,
    obj: f64,
    status: String,
    tf: f64,
    /// Jacobian and Hessian non-zeros of the last pass.
    nnz: (usize, usize),
    fallback: bool,
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(path) = args.first() else {
        eprintln!(
            "usage: lvsim-trajopt-bench PROBLEM.toml [--method hs|radau:K] [--repeat R] N [N ...]"
        );
        std::process::exit(2);
    };
    let mut method = None;
    let mut repeat = 3usize;
    let mut ns = Vec::new();
    let mut extra = Vec::new();
    let mut structure = Sparsity::Dense;
    let mut parallel = None;
    let mut times = false;
    let mut i = 1;
    while i < args.len() {
        match args[i].as_str() {
            "--method" => {
                i += 1;
                method = match args.get(i).map(String::as_str) {
                    Some("hs") => Some(Method::HermiteSimpson),
                    Some(m) if m.starts_with("radau:") => {
                        m[6..].parse().ok().map(|k| Method::Radau { degree: k })
                    }
                    _ => {
                        eprintln!("--method hs | radau:K");
                        std::process::exit(2);
                    }
                };
            }
            "--ipopt" => {
                // An IPOPT option for experiments: `name=value` (integer, number or string).
                i += 1;
                let Some((k, v)) = args.get(i).and_then(|a| a.split_once('=')) else {
                    eprintln!("--ipopt NAME=VALUE");
                    std::process::exit(2);
                };
                let value = if let Ok(n) = v.parse::<i32>() {
                    OptionValue::Int(n)
                } else if let Ok(x) = v.parse::<f64>() {
                    OptionValue::Num(x)
                } else {
                    OptionValue::Str(v.to_string())
                };
                extra.push((k.to_string(), value));
            }
            "--dense" => structure = Sparsity::Dense,
            "--tape" => structure = Sparsity::Tape,
            "--parallel" => parallel = Some(true),
            "--serial" => parallel = Some(false),
            "--times" => times = true,
            "--repeat" => {
                i += 1;
                repeat = args.get(i).and_then(|s| s.parse().ok()).unwrap_or(3);
            }
            n => match n.parse::<usize>() {
                Ok(n) => ns.push(n),
                Err(_) => {
                    eprintln!("not a number of intervals: {n}");
                    std::process::exit(2);
                }
            },
        }
        i += 1;
    }
    for n in ns {
        let mut best: Option<Run> = None;
        // The best solve time over the runs, taken on its own (as the CasADi side does).
        let mut best_solve = f64::INFINITY;
        for _ in 0..repeat.max(1) {
            let t0 = Instant::now();
            let case = match load_problem(Path::new(path)) {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("{e}");
                    std::process::exit(2);
                }
            };
            let mut opts = case.options.clone();
            opts.intervals = vec![n];
            if let Some(m) = method {
                opts.method = m;
            }
            opts.refine_tolerance = None;
            // `linear_solver` and `lvsim_pivot_tol` are lvsim's options (the "lvsim" solver is
            // plugged in by lvsim, not named to IPOPT directly); the rest go to IPOPT.
            for (k, v) in &extra {
                match (k.as_str(), v) {
                    ("linear_solver", OptionValue::Str(s)) => {
                        opts.ipopt.linear_solver.clone_from(s)
                    }
                    ("lvsim_pivot_tol", OptionValue::Num(u)) => opts.ipopt.lvsim_pivot_tol = *u,
                    _ => opts.ipopt.extra.push((k.clone(), v.clone())),
                }
            }
            opts.structure = structure;
            if let Some(p) = parallel {
                opts.parallel = p;
            }
            let r = match optimize(&case.problem, &opts, None) {
                Ok(r) => r,
                Err(e) => {
                    eprintln!("{e}");
                    std::process::exit(1);
                }
            };
            let total = t0.elapsed().as_secs_f64();
            let tf = r.phases.last().map_or(f64::NAN, |p| p.tf);
            let run = Run {
                total,
                solve: r.solve_s(),
                it: r.iterations(),
                obj: r.objective,
                status: format!("{:?}", r.status),
                tf,
                nnz: r
                    .passes
                    .last()
                    .map_or((0, 0), |p| (p.nlp_size.2, p.nlp_size.3)),
                fallback: !r.structure_fallbacks().is_empty(),
            };
            if times {
                eprintln!(
                    "N = {n}: total {:.4} s, solve {:.4} s, {} iterations",
                    run.total, run.solve, run.it
                );
            }
            best_solve = best_solve.min(run.solve);
            if best.as_ref().is_none_or(|b| run.total < b.total) {
                best = Some(run);
            }
        }
        if let Some(Run {
            total,
            it,
            obj,
            status,
            tf,
            nnz: (jnz, hnz),
            fallback,
            ..
        }) = best
        {
            println!(
                "{{\"intervals\": {n}, \"method\": \"{}\", \"iterations\": {it}, \"objective\": {obj:.12}, \"tf_s\": {tf:.9}, \"total_s\": {total:.6}, \"solve_s\": {best_solve:.6}, \"status\": \"{status}\", \"jac_nnz\": {jnz}, \"hess_nnz\": {hnz}, \"structure_fallback\": {fallback}}}",
                method
                    .map_or("file".to_string(), |m| format!("{m:?}"))
                    .replace('"', "")
            );
        }
    }
}
