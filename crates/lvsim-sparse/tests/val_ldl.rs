#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
//! Validation of the multifrontal LDLᵀ against dense references (nalgebra's symmetric
//! eigenvalues for the inertia, the residual of the solve).

use lvsim_sparse::generate::{
    UpperCsr, collocation_kkt, parse_triplets, random_kkt, random_symmetric,
};
use lvsim_sparse::{Analysis, Factor, Inertia, LdlError};
use nalgebra::DMatrix;
use proptest::prelude::*;

/// Required backward error of the solve, `‖Kx − b‖∞ / (‖K‖∞‖x‖∞ + ‖b‖∞)` (a stable
/// factorization gives a small multiple of ε ≈ 2.2e-16; the brief asks for 1e-12).
const RESID_TOL: f64 = 1e-12;
/// An eigenvalue with `|λ| <= EIG_ZERO_REL · ‖K‖∞` counts as zero in the dense reference:
/// exact singularities leave rounding noise of order ε‖K‖, generic eigenvalues of the test
/// matrices are far above this.
const EIG_ZERO_REL: f64 = 1e-10;
/// Largest front expected on the equilibrated shuttle iterate (32 measured; the static
/// fronts are at most 30 wide, the cascade without scaling reached 258).
const MAX_FRONT_SCALED: usize = 64;
/// Default threshold (MA57's `u`).
const U: f64 = 0.01;

/// Sweeps of symmetric Ruiz equilibration applied before the dense eigenvalues.
const RUIZ_SWEEPS: usize = 20;

/// Inertia from nalgebra's symmetric eigenvalues of the Ruiz-equilibrated `D K D` (a
/// congruence, so the inertia is that of `K` by Sylvester's law; the equilibration makes
/// the zero threshold meaningful for IPOPT's matrices, whose barrier terms span decades).
fn dense_inertia(a: &UpperCsr) -> Inertia {
    dense_inertia_gap(a).0
}

/// Inertia as [`dense_inertia`] and the smallest |eigenvalue| of the equilibrated matrix
/// relative to its norm.
fn dense_inertia_gap(a: &UpperCsr) -> (Inertia, f64) {
    let n = a.n;
    let mut d = a.to_dense();
    for _ in 0..RUIZ_SWEEPS {
        let r: Vec<f64> = (0..n)
            .map(|i| {
                let m = d[i * n..(i + 1) * n]
                    .iter()
                    .fold(0.0f64, |m, v| m.max(v.abs()));
                if m > 0.0 { 1.0 / m.sqrt() } else { 1.0 }
            })
            .collect();
        for i in 0..n {
            for j in 0..n {
                d[i * n + j] *= r[i] * r[j];
            }
        }
    }
    let norm = (0..n)
        .map(|i| d[i * n..(i + 1) * n].iter().map(|v| v.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let m = DMatrix::from_row_slice(n, n, &d);
    let tol = EIG_ZERO_REL * norm.max(f64::MIN_POSITIVE);
    let mut out = Inertia::default();
    let mut gap = f64::INFINITY;
    for &l in m.symmetric_eigenvalues().iter() {
        gap = gap.min(l.abs() / norm.max(f64::MIN_POSITIVE));
        if l > tol {
            out.positive += 1;
        } else if l < -tol {
            out.negative += 1;
        } else {
            out.zero += 1;
        }
    }
    (out, gap)
}

/// Smallest relative |eigenvalue| (after equilibration) for which a test asserts an exact
/// inertia of a matrix built with huge barrier terms; below it the inertia is not
/// determined in floating point.
const GAP_MIN: f64 = 1e-8;

/// Smallest |eigenvalue| relative to ‖K‖∞.
fn min_rel_eig(a: &UpperCsr) -> f64 {
    let n = a.n;
    let m = DMatrix::from_row_slice(n, n, &a.to_dense());
    let ev = m.symmetric_eigenvalues();
    ev.iter().map(|l| l.abs()).fold(f64::INFINITY, f64::min) / a.norm_inf()
}

fn backward_error(a: &UpperCsr, x: &[f64], b: &[f64]) -> f64 {
    let r = a.matvec(x);
    let rn = r
        .iter()
        .zip(b)
        .map(|(r, b)| (r - b).abs())
        .fold(0.0, f64::max);
    let xn = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let bn = b.iter().map(|v| v.abs()).fold(0.0, f64::max);
    rn / (a.norm_inf() * xn + bn)
}

/// Factorizes, checks the inertia against the eigenvalues and the solve's backward error;
/// returns the factor's statistics.
fn check(a: &UpperCsr, label: &str) -> lvsim_sparse::Stats {
    let an = Analysis::new(a.n, &a.row_ptr, &a.cols).unwrap();
    let mut f = Factor::new(&an);
    let inertia = f.factorize(&an, &a.vals, U).unwrap();
    let reference = dense_inertia(a);
    assert_eq!(inertia, reference, "{label}: inertia");
    if reference.zero == 0 {
        let b: Vec<f64> = (0..a.n).map(|i| ((i * 7 + 3) as f64).sin()).collect();
        let mut x = b.clone();
        f.solve(&an, &mut x).unwrap();
        let be = backward_error(a, &x, &b);
        assert!(be < RESID_TOL, "{label}: backward error {be:e}");
    }
    f.stats()
}

#[test]
fn val_random_symmetric_inertia_and_solve() {
    let mut two = 0;
    for seed in 0..40u64 {
        let n = 5 + (seed as usize * 7) % 60;
        let density = 0.05 + 0.02 * (seed % 8) as f64;
        // Missing diagonals (probability 0.4) force 2×2 pivots and delays.
        let a = random_symmetric(n, density, 0.6, seed);
        let st = check(&a, &format!("random n={n} seed={seed}"));
        two += st.two_by_two;
    }
    assert!(two > 0, "the random family should need 2×2 pivots");
}

#[test]
fn val_random_kkt_inertia_and_solve() {
    for seed in 0..30u64 {
        let nh = 10 + (seed as usize * 5) % 40;
        let m = 1 + (seed as usize * 3) % nh;
        for &cf in &[false, true] {
            let a = random_kkt(nh, m, 0.08, cf, seed);
            let reference = dense_inertia(&a);
            // A KKT matrix with J of full row rank has at least m negative and m positive
            // eigenvalues; our reference must see no zero ones.
            assert_eq!(reference.zero, 0);
            assert!(reference.negative >= m && reference.positive >= m);
            check(&a, &format!("kkt nh={nh} m={m} cf={cf} seed={seed}"));
        }
    }
}

#[test]
fn val_collocation_kkt_small() {
    for np in [3usize, 10, 25] {
        let a = collocation_kkt(np, 11 + np as u64);
        check(&a, &format!("collocation N={np}"));
    }
}

/// KKT matrix with badly scaled constraint rows: a row's coefficients span 4 decades so the
/// variable the ordering pairs it with is often a poor 2×2 partner, forcing delays.
fn scaled_kkt(nh: usize, m: usize, seed: u64) -> UpperCsr {
    let mut a = random_kkt(nh, m, 0.1, false, seed);
    let mut rng = lvsim_sparse::generate::Rng::new(seed ^ 0xDEAD);
    for i in 0..a.n {
        for p in a.row_ptr[i]..a.row_ptr[i + 1] {
            if a.cols[p] >= nh {
                a.vals[p] *= 10f64.powf(-4.0 * rng.uniform());
            }
        }
    }
    a
}

#[test]
fn val_delayed_pivots_happen_and_are_right() {
    let mut delayed = 0;
    let mut two = 0;
    for seed in 0..30u64 {
        let a = scaled_kkt(40, 25, seed);
        let st = check(&a, &format!("scaled kkt seed={seed}"));
        delayed += st.delayed;
        two += st.two_by_two;
    }
    assert!(delayed > 0, "no delayed pivot in the scaled KKT family");
    assert!(two > 0, "no 2×2 pivot in the scaled KKT family");
}

/// A zero-diagonal constraint row coupled weakly (1e-6) to one variable and strongly (1) to a
/// distant one: the variables form a periodic band (half-bandwidth 3, degree 6) so AMD eliminates the
/// constraint (degree 2) first; its front cannot pivot on it (zero diagonal, and the 2×2 with
/// the weak partner fails the threshold test), so it must be delayed.
#[test]
fn val_constraint_row_eliminated_first_is_delayed() {
    let l = 400;
    let c = l;
    let mut trip = Vec::new();
    for i in 0..l {
        trip.push((i, i, 8.0));
        for d in 1..4 {
            trip.push((i, (i + d) % l, 1.0));
        }
    }
    trip.push((0, c, 1e-6));
    trip.push((l / 2, c, 1.0));
    let a = UpperCsr::from_triplets(l + 1, &trip);
    let st = check(&a, "weak constraint");
    assert_eq!(
        dense_inertia(&a),
        Inertia {
            positive: l,
            negative: 1,
            zero: 0
        }
    );
    assert!(st.delayed > 0, "stats {st:?}");
}

#[test]
fn val_zero_diagonal_needs_two_by_two() {
    // [[0, 1], [1, 0]] ⊕ [[0, 2], [2, 0]] in an interleaved order: every diagonal is zero, so
    // every pivot must be 2×2 (or delayed to where one is possible).
    let trip = vec![(0, 2, 1.0), (1, 3, 2.0), (0, 0, 0.0), (1, 1, 0.0)];
    let a = UpperCsr::from_triplets(4, &trip);
    let st = check(&a, "zero diagonal");
    assert_eq!(st.two_by_two, 2);
    assert_eq!(
        dense_inertia(&a),
        Inertia {
            positive: 2,
            negative: 2,
            zero: 0
        }
    );
}

#[test]
fn val_singular_duplicate_constraint_rows() {
    for seed in 0..10u64 {
        let nh = 20;
        let m = 8;
        let a = random_kkt(nh, m, 0.1, false, seed);
        // Copy constraint row 0 (original index nh) into a new row m: duplicate the column
        // entries of row nh (the entries (j, nh) with j < nh are stored in rows j).
        let n = nh + m + 1;
        let mut trip = Vec::new();
        for i in 0..a.n {
            for p in a.row_ptr[i]..a.row_ptr[i + 1] {
                let j = a.cols[p];
                trip.push((i, j, a.vals[p]));
                if j == nh && i < nh {
                    trip.push((i, n - 1, a.vals[p]));
                }
            }
        }
        let b = UpperCsr::from_triplets(n, &trip);
        let reference = dense_inertia(&b);
        assert_eq!(reference.zero, 1, "seed {seed}");
        let an = Analysis::new(b.n, &b.row_ptr, &b.cols).unwrap();
        let mut f = Factor::new(&an);
        let inertia = f.factorize(&an, &b.vals, U).unwrap();
        assert_eq!(inertia, reference, "seed {seed}");
        let mut x = vec![1.0; n];
        assert!(matches!(
            f.solve(&an, &mut x),
            Err(LdlError::Singular { zero: 1 })
        ));
    }
}

#[test]
fn val_singular_zero_row_and_rank_one_block() {
    // Variable 2 has no entries at all; [[1, 1], [1, 1]] on 0, 1 is singular; 3 is regular.
    let trip = vec![
        (0, 0, 1.0),
        (0, 1, 1.0),
        (1, 1, 1.0),
        (3, 3, -2.0),
        (1, 3, 0.5),
        (0, 3, 0.5),
    ];
    let a = UpperCsr::from_triplets(4, &trip);
    let reference = dense_inertia(&a);
    assert_eq!(reference.zero, 2);
    let an = Analysis::new(a.n, &a.row_ptr, &a.cols).unwrap();
    let mut f = Factor::new(&an);
    let inertia = f.factorize(&an, &a.vals, U).unwrap();
    assert_eq!(inertia, reference);
    assert_eq!(f.stats().zero_pivots, 2);
    let mut x = vec![1.0; 4];
    assert!(matches!(
        f.solve(&an, &mut x),
        Err(LdlError::Singular { .. })
    ));
}

/// Zero pivots are judged per variable (against its own row of K), as IPOPT's matrices need:
/// a barrier term `Σ = 1e16` on some variables (active bounds) puts `1e-14 · max |K|` at 100,
/// above every entry of the other variables' rows, although the matrix is far from singular.
/// Reference: the eigenvalues of the congruent, well-scaled `D K D` (`D = 1e-8` on the `Σ`
/// variables), whose inertia is that of `K` (Sylvester).
#[test]
fn val_large_barrier_terms_do_not_make_zero_pivots() {
    let mut checked = 0;
    for seed in 0..10u64 {
        let nh = 30;
        let mut input = random_kkt(nh, 12, 0.1, false, seed);
        let big = |i: usize| i < nh && i % 5 == 1;
        let d = |k: usize| if big(k) { 1e-8 } else { 1.0 };
        let mut scaled_ref = input.clone();
        for i in 0..input.n {
            for p in input.row_ptr[i]..input.row_ptr[i + 1] {
                let j = input.cols[p];
                // random_kkt stores every diagonal of H, so Σ lands on stored entries.
                if i == j && big(i) {
                    input.vals[p] += 1e16;
                }
                scaled_ref.vals[p] = d(i) * d(j) * input.vals[p];
            }
        }
        // A seed whose constraint rows lose rank without the Σ variables (an eigenvalue
        // ~1e-16 relative: inertia not determined in floating point) is skipped.
        let (reference, gap) = dense_inertia_gap(&scaled_ref);
        if gap < GAP_MIN {
            continue;
        }
        checked += 1;
        let an = Analysis::new(input.n, &input.row_ptr, &input.cols).unwrap();
        let mut f = Factor::new(&an);
        assert_eq!(
            f.factorize(&an, &input.vals, U).unwrap(),
            reference,
            "seed {seed}"
        );
        let b: Vec<f64> = (0..input.n).map(|i| (i as f64).sin()).collect();
        let mut x = b.clone();
        f.solve(&an, &mut x).unwrap();
        let be = backward_error(&input, &x, &b);
        assert!(be < RESID_TOL, "seed {seed}: backward error {be:e}");
    }
    assert!(checked >= 5, "only {checked} seeds checked");
}

#[test]
fn val_refactorize_reuses_workspace_and_matches() {
    let a = collocation_kkt(20, 3);
    let an = Analysis::new(a.n, &a.row_ptr, &a.cols).unwrap();
    let mut f = Factor::new(&an);
    let b: Vec<f64> = (0..a.n).map(|i| (i as f64).cos()).collect();
    let i1 = f.factorize(&an, &a.vals, U).unwrap();
    let mut x1 = b.clone();
    f.solve(&an, &mut x1).unwrap();
    // A different matrix with the same pattern, then the first again: identical answer.
    let shifted: Vec<f64> = a.vals.iter().map(|v| v * 1.5 - 0.1).collect();
    f.factorize(&an, &shifted, U).unwrap();
    let i3 = f.factorize(&an, &a.vals, U).unwrap();
    let mut x3 = b.clone();
    f.solve(&an, &mut x3).unwrap();
    assert_eq!(i1, i3);
    assert_eq!(x1, x3);
}

/// Real IPOPT KKT matrices (shuttle, Hermite–Simpson N = 20, first and 50th factorization,
/// dumped through the Pardiso slot): inertia against the dense eigenvalues, backward error.
#[test]
fn val_ipopt_kkt_dumps() {
    for name in ["kkt-n568-1.txt", "kkt-n568-50.txt"] {
        let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        let a = parse_triplets(&text).unwrap();
        assert_eq!(a.n, 568);
        let st = check(&a, name);
        assert!(st.fronts > 1, "{name}: {st:?}");
        if name == "kkt-n568-50.txt" {
            // Unscaled, its delays cascade (4,337 delays, a 258-wide root front): the
            // automatic equilibration must have refactorized it, with small fronts.
            assert!(st.rescaled, "{name}: {st:?}");
            assert!(st.max_front <= MAX_FRONT_SCALED, "{name}: {st:?}");
        }
    }
}

/// Automatic scaling across factorizations: the cascading shuttle iterate is abandoned
/// unscaled once, then factorized equilibrated directly (same inertia, same solution bits as
/// the scaled refactorization, no abandoned attempt) until the 8th scaled one in a row, after
/// which the unscaled attempt is made again.
#[test]
fn val_scaling_is_kept_across_factorizations() {
    let read = |name: &str| {
        let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
        parse_triplets(&std::fs::read_to_string(&path).unwrap()).unwrap()
    };
    let (a50, a1) = (read("kkt-n568-50.txt"), read("kkt-n568-1.txt"));
    let an = Analysis::new(a50.n, &a50.row_ptr, &a50.cols).unwrap();
    assert_eq!(
        (a1.row_ptr.clone(), a1.cols.clone()),
        (a50.row_ptr.clone(), a50.cols.clone())
    );
    let reference = dense_inertia(&a50);
    let b: Vec<f64> = (0..a50.n).map(|i| ((i * 7 + 3) as f64).sin()).collect();
    let mut f = Factor::new(&an);
    let mut first = Vec::new();
    for k in 0..10 {
        let inertia = f.factorize(&an, &a50.vals, U).unwrap();
        assert_eq!(inertia, reference, "factorization {k}");
        let st = f.stats();
        assert!(st.rescaled, "factorization {k}: {st:?}");
        // Abandoned: the first, and the 9th (the probe after 8 scaled in a row).
        assert_eq!(st.abandoned, k == 0 || k == 8, "factorization {k}: {st:?}");
        let mut x = b.clone();
        f.solve(&an, &mut x).unwrap();
        if k == 0 {
            first = x;
        } else {
            assert_eq!(x, first, "factorization {k}: the same scaled factor");
        }
    }
    // Within a scaled run (the 10th was the 2nd of a new run), an iterate that would not
    // need it is equilibrated too; on its own it is factorized unscaled.
    f.factorize(&an, &a1.vals, U).unwrap();
    assert!(
        f.stats().rescaled && !f.stats().abandoned,
        "{:?}",
        f.stats()
    );
    let mut g = Factor::new(&an);
    g.factorize(&an, &a1.vals, U).unwrap();
    assert!(!g.stats().rescaled, "{:?}", g.stats());
}

#[test]
fn input_errors() {
    // Column below the diagonal.
    assert!(matches!(
        Analysis::new(2, &[0, 1, 2], &[0, 0]),
        Err(LdlError::LowerEntry { row: 1, col: 0 })
    ));
    // Column out of range.
    assert!(matches!(
        Analysis::new(2, &[0, 1, 2], &[0, 2]),
        Err(LdlError::ColumnOutOfRange {
            row: 1,
            col: 2,
            n: 2
        })
    ));
    // Non-monotone row_ptr.
    assert!(matches!(
        Analysis::new(3, &[0, 2, 1, 3], &[0, 1, 2]),
        Err(LdlError::RowPtrNotMonotone { row: 1 })
    ));
    // Wrong lengths.
    assert!(matches!(
        Analysis::new(2, &[0, 1], &[0]),
        Err(LdlError::RowPtrLength { .. })
    ));
    assert!(matches!(
        Analysis::new(2, &[0, 1, 3], &[0, 1]),
        Err(LdlError::RowPtrBounds { .. })
    ));
    let an = Analysis::new(2, &[0, 2, 3], &[0, 1, 1]).unwrap();
    let mut f = Factor::new(&an);
    let mut b = vec![1.0, 2.0];
    assert!(matches!(f.solve(&an, &mut b), Err(LdlError::NotFactorized)));
    assert!(matches!(
        f.factorize(&an, &[1.0, f64::NAN, 1.0], U),
        Err(LdlError::NonFinite { index: 1 })
    ));
    assert!(matches!(
        f.factorize(&an, &[1.0, 2.0, f64::INFINITY], U),
        Err(LdlError::NonFinite { index: 2 })
    ));
    assert!(matches!(
        f.factorize(&an, &[1.0, 2.0], U),
        Err(LdlError::ValuesLength { .. })
    ));
    assert!(matches!(
        f.factorize(&an, &[1.0, 2.0, 3.0], 0.0),
        Err(LdlError::PivotTol(_))
    ));
    assert!(matches!(
        f.factorize(&an, &[1.0, 2.0, 3.0], 0.7),
        Err(LdlError::PivotTol(_))
    ));
    // After a failed factorization there is nothing to solve with.
    assert!(matches!(f.solve(&an, &mut b), Err(LdlError::NotFactorized)));
    f.factorize(&an, &[1.0, 2.0, 3.0], U).unwrap();
    assert!(matches!(
        f.solve(&an, &mut [1.0]),
        Err(LdlError::RhsLength { .. })
    ));
    // [[1, 2], [2, 3]] x = [1, 2] -> x = [1, 0].
    f.solve(&an, &mut b).unwrap();
    assert!((b[0] - 1.0).abs() < 1e-15 && b[1].abs() < 1e-15, "{b:?}");
}

#[test]
fn duplicates_are_summed_and_empty_matrix() {
    // Entry (0, 1) given twice: 0.5 + 1.5 = 2.
    let an = Analysis::new(2, &[0, 3, 4], &[0, 1, 1, 1]).unwrap();
    let mut f = Factor::new(&an);
    let inertia = f.factorize(&an, &[1.0, 0.5, 1.5, 1.0], U).unwrap();
    // [[1, 2], [2, 1]]: eigenvalues 3 and -1.
    assert_eq!(
        inertia,
        Inertia {
            positive: 1,
            negative: 1,
            zero: 0
        }
    );
    let an0 = Analysis::new(0, &[0], &[]).unwrap();
    let mut f0 = Factor::new(&an0);
    assert_eq!(f0.factorize(&an0, &[], U).unwrap(), Inertia::default());
    f0.solve(&an0, &mut []).unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn prop_small_random_matches_dense(
        n in 1usize..14,
        density in 0.1f64..0.7,
        diag in 0.0f64..1.0,
        seed in any::<u64>(),
        u in 1e-4f64..0.5,
    ) {
        let a = random_symmetric(n, density, diag, seed);
        // Skip matrices whose inertia is ill-determined in floating point.
        let mre = min_rel_eig(&a);
        prop_assume!(mre > 1e-8 || mre == 0.0);
        let an = Analysis::new(a.n, &a.row_ptr, &a.cols).unwrap();
        let mut f = Factor::new(&an);
        let inertia = f.factorize(&an, &a.vals, u).unwrap();
        prop_assert_eq!(inertia, dense_inertia(&a));
        if inertia.zero == 0 {
            let b: Vec<f64> = (0..n).map(|i| 1.0 + i as f64).collect();
            let mut x = b.clone();
            f.solve(&an, &mut x).unwrap();
            // Small random matrices can be moderately ill-conditioned: the backward error
            // still has to be at rounding level.
            prop_assert!(backward_error(&a, &x, &b) < RESID_TOL);
        }
    }
}

/// The two-way split of the elimination chain (`Analysis::split`): found on the IPOPT KKT
/// matrices and the collocation generator; factorizing the two halves on two threads (in a
/// rayon pool) gives the same factor, bit for bit, as one after the other, with the dense
/// reference's inertia and a backward error at rounding level.
#[test]
fn val_parallel_halves_same_factor_as_serial() {
    let mut mats = Vec::new();
    for name in ["kkt-n568-1.txt", "kkt-n568-50.txt"] {
        let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
        mats.push((
            name.to_owned(),
            parse_triplets(&std::fs::read_to_string(&path).unwrap()).unwrap(),
        ));
    }
    mats.push(("collocation 60".to_owned(), collocation_kkt(60, 7)));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    for (name, a) in &mats {
        let an = Analysis::new(a.n, &a.row_ptr, &a.cols).unwrap();
        let [_, r1, r2] = an.split().unwrap_or_else(|| panic!("{name}: no split"));
        let ns = an.supernodes();
        assert!(
            0 < r1 && r1 < r2 && r2 < ns,
            "{name}: split {r1} {r2} of {ns}"
        );
        let b: Vec<f64> = (0..a.n).map(|i| (i as f64 * 0.37).sin()).collect();
        let run = |parallel: bool| {
            pool.install(|| {
                let mut f = Factor::new(&an);
                f.set_parallel(parallel);
                let inertia = f.factorize(&an, &a.vals, U).unwrap();
                let mut x = b.clone();
                f.solve(&an, &mut x).unwrap();
                (inertia, x, f.stats())
            })
        };
        let (ip, xp, sp) = run(true);
        let (is, xs, ss) = run(false);
        assert_eq!(ip, is, "{name}");
        assert_eq!(xp, xs, "{name}: solution bits");
        assert_eq!(
            (sp.flops, sp.delayed, sp.factor_nnz),
            (ss.flops, ss.delayed, ss.factor_nnz),
            "{name}"
        );
        assert_eq!(
            ip,
            dense_inertia(a),
            "{name}: inertia against the dense eigenvalues"
        );
        assert!(backward_error(a, &xp, &b) < RESID_TOL, "{name}");
    }
}
