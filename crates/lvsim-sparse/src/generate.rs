//! Test-matrix generators (used by the tests and the `ldl-bench` binary): random sparse
//! symmetric indefinite matrices, random KKT matrices and a collocation-like KKT matrix.
//! A tiny SplitMix64 generator keeps them deterministic without a dependency.

/// Symmetric matrix given by its upper triangle in CSR (the input format of
/// [`crate::Analysis::new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct UpperCsr {
    /// Order.
    pub n: usize,
    /// Row pointers (`n + 1`).
    pub row_ptr: Vec<usize>,
    /// Column indices (each `>= ` its row).
    pub cols: Vec<usize>,
    /// Values.
    pub vals: Vec<f64>,
}

impl UpperCsr {
    /// Builds from triplets `(i, j, v)` of either triangle (mapped to the upper one, kept in
    /// the given order within each row; duplicates kept).
    pub fn from_triplets(n: usize, trip: &[(usize, usize, f64)]) -> UpperCsr {
        let mut cnt = vec![0usize; n + 1];
        for &(i, j, _) in trip {
            cnt[i.min(j) + 1] += 1;
        }
        for i in 0..n {
            cnt[i + 1] += cnt[i];
        }
        let row_ptr = cnt.clone();
        let mut fill = cnt;
        let mut cols = vec![0usize; trip.len()];
        let mut vals = vec![0.0; trip.len()];
        for &(i, j, v) in trip {
            let r = i.min(j);
            cols[fill[r]] = i.max(j);
            vals[fill[r]] = v;
            fill[r] += 1;
        }
        UpperCsr {
            n,
            row_ptr,
            cols,
            vals,
        }
    }

    /// Dense full symmetric matrix, row-major (duplicates summed).
    pub fn to_dense(&self) -> Vec<f64> {
        let n = self.n;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for p in self.row_ptr[i]..self.row_ptr[i + 1] {
                let j = self.cols[p];
                a[i * n + j] += self.vals[p];
                if i != j {
                    a[j * n + i] += self.vals[p];
                }
            }
        }
        a
    }

    /// `y = A x` with the full symmetric matrix.
    pub fn matvec(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for i in 0..self.n {
            for p in self.row_ptr[i]..self.row_ptr[i + 1] {
                let j = self.cols[p];
                y[i] += self.vals[p] * x[j];
                if i != j {
                    y[j] += self.vals[p] * x[i];
                }
            }
        }
        y
    }

    /// Largest absolute row sum of the full symmetric matrix (the ∞-norm).
    pub fn norm_inf(&self) -> f64 {
        let mut s = vec![0.0; self.n];
        for i in 0..self.n {
            for p in self.row_ptr[i]..self.row_ptr[i + 1] {
                let j = self.cols[p];
                s[i] += self.vals[p].abs();
                if i != j {
                    s[j] += self.vals[p].abs();
                }
            }
        }
        s.into_iter().fold(0.0, f64::max)
    }
}

/// Parses a KKT dump: first line `n nnz`, then `nnz` lines `i j value` (0-based, upper
/// triangle). Returns a description of the first malformed line as the error.
pub fn parse_triplets(text: &str) -> Result<UpperCsr, String> {
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let head = lines.next().ok_or("empty file")?;
    let mut it = head.split_whitespace();
    let mut num = |what: &str| -> Result<usize, String> {
        it.next()
            .ok_or(format!("header lacks {what}"))?
            .parse::<usize>()
            .map_err(|e| format!("header {what}: {e}"))
    };
    let n = num("n")?;
    let nnz = num("nnz")?;
    let mut trip = Vec::with_capacity(nnz);
    for (k, line) in lines.enumerate() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() != 3 {
            return Err(format!("entry {k}: expected `i j value`, got {line:?}"));
        }
        let i: usize = f[0].parse().map_err(|e| format!("entry {k}: {e}"))?;
        let j: usize = f[1].parse().map_err(|e| format!("entry {k}: {e}"))?;
        let v: f64 = f[2].parse().map_err(|e| format!("entry {k}: {e}"))?;
        if i >= n || j >= n {
            return Err(format!("entry {k}: index out of range"));
        }
        trip.push((i, j, v));
    }
    if trip.len() != nnz {
        return Err(format!("{} entries, header says {nnz}", trip.len()));
    }
    Ok(UpperCsr::from_triplets(n, &trip))
}

/// SplitMix64 pseudo-random generator.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// Seeded generator.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in `[-1, 1)`.
    pub fn sym(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }
    /// Uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// Random sparse symmetric matrix: each upper off-diagonal entry present with probability
/// `density`, values uniform in `[-1, 1)`; each diagonal entry present with probability
/// `diag_density`.
pub fn random_symmetric(n: usize, density: f64, diag_density: f64, seed: u64) -> UpperCsr {
    let mut rng = Rng::new(seed);
    let mut trip = Vec::new();
    for i in 0..n {
        if rng.uniform() < diag_density {
            trip.push((i, i, rng.sym()));
        }
        for j in i + 1..n {
            if rng.uniform() < density {
                trip.push((i, j, rng.sym()));
            }
        }
    }
    UpperCsr::from_triplets(n, &trip)
}

/// Random KKT matrix `[[H, Jᵀ], [J, 0]]`: `H` (`nh × nh`) sparse symmetric indefinite with
/// density `density`, `J` (`m × nh`, `m <= nh`) sparse with density `density` plus one entry
/// of magnitude in `[1, 2)` at column `π(i)` of each row `i` for a random injection `π`
/// (so `J` has full row rank generically). The (2,2) block has no stored entries; the
/// constraint rows come first when `constraints_first`.
pub fn random_kkt(
    nh: usize,
    m: usize,
    density: f64,
    constraints_first: bool,
    seed: u64,
) -> UpperCsr {
    let mut rng = Rng::new(seed);
    let n = nh + m;
    let (hoff, coff) = if constraints_first { (m, 0) } else { (0, nh) };
    let mut trip = Vec::new();
    for i in 0..nh {
        trip.push((hoff + i, hoff + i, 2.0 * rng.sym()));
        for j in i + 1..nh {
            if rng.uniform() < density {
                trip.push((hoff + i, hoff + j, rng.sym()));
            }
        }
    }
    let mut cols: Vec<usize> = (0..nh).collect();
    for i in (1..nh).rev() {
        let j = rng.below(i + 1);
        cols.swap(i, j);
    }
    for (i, &pc) in cols.iter().enumerate().take(m) {
        let s = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        trip.push((coff + i, hoff + pc, s * (1.0 + rng.uniform())));
        for j in 0..nh {
            if j != pc && rng.uniform() < density {
                trip.push((coff + i, hoff + j, rng.sym()));
            }
        }
    }
    UpperCsr::from_triplets(n, &trip)
}

/// Number of states and controls per collocation point.
pub const COLLOC_STATES: usize = 6;
/// Controls per collocation point.
pub const COLLOC_CONTROLS: usize = 2;

/// Collocation-like KKT matrix (Hermite–Simpson, separated form): `n_points` nodes and
/// `n_points − 1` midpoints, each with 6 states and 2 controls; the Hessian is a dense
/// symmetric indefinite 8×8 block per point plus a positive barrier diagonal; per interval
/// 12 defect rows (6 Simpson, 6 Hermite interpolation) each coupling all 24 variables of the
/// node `k`, the midpoint and the node `k + 1`. Variables of each point are followed by the
/// defect rows of the interval that starts there, as a transcription lays them out.
pub fn collocation_kkt(n_points: usize, seed: u64) -> UpperCsr {
    let mut rng = Rng::new(seed);
    let nv = COLLOC_STATES + COLLOC_CONTROLS;
    let npts = 2 * n_points - 1;
    let nint = n_points - 1;
    let nrow = 2 * COLLOC_STATES;
    let n = npts * nv + nint * nrow;
    // Offsets: point q (0..npts) variables; interval k's rows after its midpoint's variables.
    // Layout per interval k: node 2k, midpoint 2k + 1, the 12 defect rows; then the last node.
    let stride = 2 * nv + nrow;
    let var_off = |q: usize| -> usize { (q / 2) * stride + (q % 2) * nv };
    let row_off = |k: usize| -> usize { k * stride + 2 * nv };
    let mut trip = Vec::new();
    for q in 0..npts {
        let o = var_off(q);
        for i in 0..nv {
            trip.push((o + i, o + i, 2.0 * rng.sym() + 0.5 + rng.uniform()));
            for j in i + 1..nv {
                trip.push((o + i, o + j, rng.sym()));
            }
        }
    }
    for k in 0..nint {
        let r0 = row_off(k);
        let pts = [2 * k, 2 * k + 1, 2 * k + 2];
        for r in 0..nrow {
            for &q in &pts {
                let o = var_off(q);
                for i in 0..nv {
                    // Identity-like coupling on the states plus dense dynamics terms.
                    let mut v = 0.3 * rng.sym();
                    if i == r % COLLOC_STATES {
                        v += if q == 2 * k + 1 { 1.0 } else { -0.5 };
                    }
                    trip.push((o + i, r0 + r, v));
                }
            }
        }
    }
    UpperCsr::from_triplets(n, &trip)
}
