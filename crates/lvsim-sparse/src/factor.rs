//! Numeric multifrontal factorization with threshold 1×1/2×2 pivoting and delayed pivots,
//! and the solve.

use crate::analysis::Analysis;
use crate::{DEFAULT_ZERO_TOL_REL, Inertia, LdlError, Stats};

const NONE: usize = usize::MAX;

/// Pivot kinds, one per eliminated variable.
const K_ZERO: u8 = 0;
const K_ONE: u8 = 1;
/// First and second variable of a 2×2 pivot.
const K_TWO_A: u8 = 2;
const K_TWO_B: u8 = 3;

/// A contribution block on the stack.
#[derive(Clone, Copy, Debug)]
struct Cb {
    /// Order of the block.
    size: usize,
    /// Its first `delayed` variables are delayed (not in the parent's static structure).
    delayed: usize,
    idx_off: usize,
    val_off: usize,
}

/// Pivot chosen in a front.
#[derive(Clone, Copy, Debug)]
enum Pivot {
    Zero(usize),
    /// Column and its largest off-diagonal magnitude (rows from the pivot position on).
    One(usize, f64),
    Two(usize, usize),
}

/// Where one supernode's factor is stored.
#[derive(Clone, Copy, Debug, Default)]
struct FrontRec {
    /// Front order and number of eliminated variables.
    nf: usize,
    ne: usize,
    /// Offsets of its indices, `L` columns and pivots in its store.
    idx_off: usize,
    l_off: usize,
    piv_off: usize,
    /// Which of [`Factor::stores`].
    store: u8,
}

/// The factors of a sequence of fronts.
#[derive(Clone, Debug, Default)]
struct Store {
    fr_idx: Vec<usize>,
    l_val: Vec<f64>,
    /// Per eliminated variable (in elimination order): kind and `D⁻¹` entries
    /// (1×1: `1/d`, -; 2×2 first: `(D⁻¹)₁₁`, `(D⁻¹)₂₁`; 2×2 second: `(D⁻¹)₂₂`, -).
    piv_kind: Vec<u8>,
    dinv_a: Vec<f64>,
    dinv_b: Vec<f64>,
}

impl Store {
    fn clear(&mut self) {
        self.fr_idx.clear();
        self.l_val.clear();
        self.piv_kind.clear();
        self.dinv_a.clear();
        self.dinv_b.clear();
    }
}

/// Workspace of one elimination task (kept across factorizations).
#[derive(Clone, Debug, Default)]
struct Work {
    front: Vec<f64>,
    fidx: Vec<usize>,
    map: Vec<usize>,
    cb_stack: Vec<Cb>,
    cb_idx: Vec<usize>,
    cb_val: Vec<f64>,
    /// `D` of the current front (not inverted): diagonal and sub-diagonal.
    d_diag: Vec<f64>,
    d_sub: Vec<f64>,
    /// `L D` of the current front's eliminated columns, rows `p..nf` (column-major, `nf − p`
    /// rows): the unscaled pivot columns, used by the contribution-block update.
    ubuf: Vec<f64>,
    /// Gross magnitude of each front variable's column: the largest of `|a_vv|` and of the
    /// bounds `max_i |l_i| · |w_v|` of the updates its remaining entries received
    /// (cancellation reference of the zero-pivot test); `cb_g` carries it on the
    /// contribution-block stack.
    gdiag: Vec<f64>,
    cb_g: Vec<f64>,
}

impl Work {
    fn clear(&mut self) {
        self.cb_stack.clear();
        self.cb_idx.clear();
        self.cb_val.clear();
        self.cb_g.clear();
    }
    /// Moves `other`'s contribution blocks on top of this stack (in their order).
    fn append_stack(&mut self, other: &mut Work) {
        let (io, vo) = (self.cb_idx.len(), self.cb_val.len());
        for cb in other.cb_stack.drain(..) {
            self.cb_stack.push(Cb {
                idx_off: cb.idx_off + io,
                val_off: cb.val_off + vo,
                ..cb
            });
        }
        self.cb_idx.append(&mut other.cb_idx);
        self.cb_g.append(&mut other.cb_g);
        self.cb_val.append(&mut other.cb_val);
    }
}

/// Numeric factor of a matrix with the pattern of an [`Analysis`], with its workspace
/// (kept across factorizations, so that repeated factorizations do not allocate once the
/// buffers have grown to their size).
#[derive(Clone, Debug)]
pub struct Factor {
    /// Per supernode: where its factor is (the last factorization).
    fronts: Vec<FrontRec>,
    /// Factor storage of the two tasks of a split analysis (only the first without a split).
    stores: [Store; 2],
    /// Their workspaces.
    works: [Work; 2],
    /// Factorize the two halves of a split analysis on two threads (see
    /// [`Factor::set_parallel`]).
    parallel: bool,
    /// Symmetric scaling `s` (per permuted variable): the factor is of `S K S`.
    scale: Vec<f64>,
    rowmax: Vec<f64>,
    /// Scaled values, in input order.
    sval: Vec<f64>,
    /// `None`: automatic (see [`Factor::factorize`]).
    scaling_sweeps: Option<usize>,
    /// Automatic scaling: factorizations in a row that were done scaled (0: the last one
    /// was not). While in `1..SCALED_PROBE`, the next factorization is scaled directly.
    scaled_streak: usize,
    x: Vec<f64>,
    xl: Vec<f64>,
    /// Solve buffers of the second half of a split analysis: its copy of the solution, the
    /// vector before the forward pass, its front buffer, and which variables it eliminates.
    xb: Vec<f64>,
    x0: Vec<f64>,
    xl2: Vec<f64>,
    b_own: Vec<bool>,
    // State.
    factorized: bool,
    inertia: Inertia,
    stats: Stats,
    zero_tol_rel: f64,
}

impl Factor {
    /// Empty factor for matrices with the pattern of `analysis`.
    pub fn new(analysis: &Analysis) -> Factor {
        let ns = analysis.supernodes();
        let n = analysis.n;
        Factor {
            fronts: Vec::with_capacity(ns),
            stores: [Store::default(), Store::default()],
            works: [Work::default(), Work::default()],
            parallel: true,
            scale: Vec::new(),
            rowmax: Vec::new(),
            sval: Vec::new(),
            scaling_sweeps: None,
            scaled_streak: 0,
            x: vec![0.0; n],
            xl: Vec::new(),
            xb: Vec::new(),
            x0: Vec::new(),
            xl2: Vec::new(),
            b_own: Vec::new(),
            factorized: false,
            inertia: Inertia::default(),
            stats: Stats::default(),
            zero_tol_rel: DEFAULT_ZERO_TOL_REL,
        }
    }

    /// Sets the relative zero-pivot tolerance (see the crate documentation); `rel >= 0`.
    pub fn set_zero_tol_rel(&mut self, rel: f64) {
        self.zero_tol_rel = rel.max(0.0);
    }

    /// Sets the number of symmetric equilibration sweeps (Ruiz: `s_i ← s_i / √max_j |ã_ij|`)
    /// applied before every factorization (`Some(0)`: never scale), or `None` for the
    /// automatic choice described at [`Factor::factorize`] (the default).
    pub fn set_scaling_sweeps(&mut self, sweeps: Option<usize>) {
        self.scaling_sweeps = sweeps;
    }

    /// Whether the two halves of a split analysis ([`Analysis::split`]) are factorized on two
    /// threads (default `true`): with `rayon::join`, when called from a thread of a rayon
    /// pool (otherwise one after the other, on the calling thread). The factor is the same
    /// either way, bit for bit: the halves are independent and each is eliminated by one
    /// thread in the same order.
    pub fn set_parallel(&mut self, parallel: bool) {
        self.parallel = parallel;
    }

    /// Statistics of the last factorization.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Inertia of the last successful factorization.
    pub fn inertia(&self) -> Inertia {
        self.inertia
    }

    /// Factorizes the matrix whose upper-triangle entries are `values`, in the order of the
    /// `cols` given to [`Analysis::new`] (duplicates summed), with the pivot threshold
    /// `pivot_tol = u ∈ (0, 0.5]`. Returns the inertia; a singular matrix is not an error
    /// (`zero > 0`).
    ///
    /// Scaling (see [`Factor::set_scaling_sweeps`]): by default the matrix is factorized
    /// unscaled, and if the delayed pivots cascade (more than `n / 4` delays) the attempt is
    /// abandoned and the matrix refactorized after [`DEFAULT_SCALING_SWEEPS`] sweeps of
    /// symmetric equilibration ([`Stats::rescaled`] tells). Successive matrices of an
    /// optimizer are alike, so after an abandoned attempt the next factorizations are
    /// equilibrated directly, without the unscaled attempt, and every `SCALED_PROBE`-th (8th)
    /// one tries unscaled again ([`Stats::abandoned`] tells whether an attempt was
    /// abandoned).
    pub fn factorize(
        &mut self,
        analysis: &Analysis,
        values: &[f64],
        pivot_tol: f64,
    ) -> Result<Inertia, LdlError> {
        match self.scaling_sweeps {
            Some(k) => self
                .factorize_inner(analysis, values, pivot_tol, k, None)
                .map(|r| r.unwrap_or_default()),
            None => {
                let direct = self.scaled_streak > 0 && self.scaled_streak < SCALED_PROBE;
                if !direct {
                    let limit = (analysis.n / 4).max(1);
                    if let Some(inertia) =
                        self.factorize_inner(analysis, values, pivot_tol, 0, Some(limit))?
                    {
                        self.scaled_streak = 0;
                        return Ok(inertia);
                    }
                    self.scaled_streak = 0;
                }
                let r = self.factorize_inner(
                    analysis,
                    values,
                    pivot_tol,
                    DEFAULT_SCALING_SWEEPS,
                    None,
                )?;
                self.stats.rescaled = true;
                self.stats.abandoned = !direct;
                self.scaled_streak += 1;
                Ok(r.unwrap_or_default())
            }
        }
    }

    /// One factorization attempt with `sweeps` equilibration sweeps; `Ok(None)` when more
    /// than `abort_delays` columns were delayed (the attempt is abandoned).
    fn factorize_inner(
        &mut self,
        analysis: &Analysis,
        values: &[f64],
        pivot_tol: f64,
        sweeps: usize,
        abort_delays: Option<usize>,
    ) -> Result<Option<Inertia>, LdlError> {
        self.factorized = false;
        if values.len() != analysis.nnz {
            return Err(LdlError::ValuesLength {
                got: values.len(),
                expected: analysis.nnz,
            });
        }
        // `!(u > 0 && u <= 0.5)` written without negation of a float comparison.
        let u_ok = pivot_tol > 0.0 && pivot_tol <= 0.5;
        if !u_ok {
            return Err(LdlError::PivotTol(pivot_tol));
        }
        // `v · 0` is 0 for finite `v`, NaN otherwise: one pass, four lanes (vectorizable).
        let mut mx = [0.0f64; 4];
        let mut poison = [0.0f64; 4];
        let mut chunks = values.chunks_exact(4);
        for ch in chunks.by_ref() {
            for t in 0..4 {
                let v = ch[t].abs();
                mx[t] = if v > mx[t] { v } else { mx[t] };
                poison[t] += ch[t] * 0.0;
            }
        }
        for &v in chunks.remainder() {
            mx[0] = if v.abs() > mx[0] { v.abs() } else { mx[0] };
            poison[0] += v * 0.0;
        }
        let amax = mx[0].max(mx[1]).max(mx[2]).max(mx[3]);
        if (poison[0] + poison[1] + poison[2] + poison[3]).is_nan() {
            let index = values.iter().position(|v| !v.is_finite()).unwrap_or(0);
            return Err(LdlError::NonFinite { index });
        }
        // Symmetric equilibration.
        let n = analysis.n;
        self.scale.clear();
        self.scale.resize(n, 1.0);
        self.sval.clear();
        let mut amax = amax;
        if sweeps > 0 {
            self.sval.resize(values.len(), 0.0);
            self.rowmax.resize(n, 0.0);
            amax = equilibrate(
                values,
                &analysis.ent_rc,
                sweeps,
                &mut self.scale,
                &mut self.rowmax,
                &mut self.sval,
            );
        }
        let values = if sweeps > 0 { &self.sval[..] } else { values };
        let zero = ZeroTest {
            rel: self.zero_tol_rel,
            global: self.zero_tol_rel * amax,
            values,
            var_ptr: &analysis.var_ptr,
            var_ent: &analysis.var_ent,
        };
        let u = pivot_tol;

        let mut stats = Stats::default();
        let mut inertia = Inertia::default();
        let ns = analysis.supernodes();
        stats.fronts = ns;
        self.fronts.clear();
        self.fronts.resize(ns, FrontRec::default());
        for st in &mut self.stores {
            st.clear();
        }
        for w in &mut self.works {
            w.clear();
        }
        let ok = match analysis.split {
            None => run_fronts(
                analysis,
                0..ns,
                values,
                &zero,
                u,
                &mut self.stores[0],
                0,
                &mut self.works[0],
                &mut self.fronts,
                &mut stats,
                &mut inertia,
                abort_delays,
            ),
            Some([_, r1, r2]) => {
                let (ra, rest) = self.fronts.split_at_mut(r1);
                let (rb, rc) = rest.split_at_mut(r2 - r1);
                let [st0, st1] = &mut self.stores;
                let [w0, w1] = &mut self.works;
                let (mut stats_b, mut inertia_b) = (Stats::default(), Inertia::default());
                let zr = &zero;
                macro_rules! task {
                    ($range:expr, $sto:expr, $id:expr, $w:expr, $recs:expr, $stats:expr, $inertia:expr) => {
                        run_fronts(
                            analysis,
                            $range,
                            values,
                            zr,
                            u,
                            $sto,
                            $id,
                            $w,
                            $recs,
                            $stats,
                            $inertia,
                            abort_delays,
                        )
                    };
                }
                let (ok_a, ok_b) = if self.parallel && rayon::current_thread_index().is_some() {
                    rayon::join(
                        || {
                            task!(
                                0..r1,
                                &mut *st0,
                                0,
                                &mut *w0,
                                &mut *ra,
                                &mut stats,
                                &mut inertia
                            )
                        },
                        || {
                            task!(
                                r1..r2,
                                &mut *st1,
                                1,
                                &mut *w1,
                                &mut *rb,
                                &mut stats_b,
                                &mut inertia_b
                            )
                        },
                    )
                } else {
                    (
                        task!(
                            0..r1,
                            &mut *st0,
                            0,
                            &mut *w0,
                            &mut *ra,
                            &mut stats,
                            &mut inertia
                        ),
                        task!(
                            r1..r2,
                            &mut *st1,
                            1,
                            &mut *w1,
                            &mut *rb,
                            &mut stats_b,
                            &mut inertia_b
                        ),
                    )
                };
                stats.add(&stats_b);
                inertia.positive += inertia_b.positive;
                inertia.negative += inertia_b.negative;
                inertia.zero += inertia_b.zero;
                let within = abort_delays.is_none_or(|lim| stats.delayed <= lim);
                if ok_a && ok_b && within {
                    w0.append_stack(w1);
                    run_fronts(
                        analysis,
                        r2..ns,
                        values,
                        &zero,
                        u,
                        st0,
                        0,
                        w0,
                        rc,
                        &mut stats,
                        &mut inertia,
                        abort_delays,
                    )
                } else {
                    false
                }
            }
        };
        if !ok {
            return Ok(None);
        }
        // The variables the second half eliminates (for the split solve).
        self.b_own.clear();
        self.b_own.resize(analysis.n, false);
        if let Some([_, r1, r2]) = analysis.split {
            for r in &self.fronts[r1..r2] {
                let st = &self.stores[usize::from(r.store)];
                for &g in &st.fr_idx[r.idx_off..r.idx_off + r.ne] {
                    self.b_own[g] = true;
                }
            }
        }
        stats.zero_pivots = inertia.zero;
        self.stats = stats;
        self.inertia = inertia;
        self.factorized = true;
        Ok(Some(inertia))
    }

    /// Solves `K x = b` in place (`b` is overwritten by `x`). Requires a successful,
    /// non-singular factorization.
    pub fn solve(&mut self, analysis: &Analysis, b: &mut [f64]) -> Result<(), LdlError> {
        if !self.factorized {
            return Err(LdlError::NotFactorized);
        }
        if self.inertia.zero > 0 {
            return Err(LdlError::Singular {
                zero: self.inertia.zero,
            });
        }
        let n = analysis.n;
        if b.len() != n {
            return Err(LdlError::RhsLength {
                got: b.len(),
                expected: n,
            });
        }
        self.x.resize(n, 0.0);
        for ((x, &pk), &sc) in self.x.iter_mut().zip(&analysis.perm).zip(&self.scale) {
            *x = b[pk] * sc;
        }
        let ns = self.fronts.len();
        let (fronts, stores) = (&self.fronts[..], &self.stores);
        match analysis.split {
            None => {
                forward(fronts, stores, 0..ns, &mut self.x, &mut self.xl);
                backward(fronts, stores, 0..ns, &mut self.x, &mut self.xl);
            }
            Some([_, r1, r2]) => {
                // The halves [0, r1) and [r1, r2) touch disjoint variables, and the second
                // half's own variables are marked in `b_own`; both add updates to the
                // separator's: the second half works on a copy `xb` and its updates are
                // added after (`x += xb − x0` off its own variables) — the same arithmetic
                // whether the halves run on two threads or one after the other.
                let par = self.parallel && rayon::current_thread_index().is_some();
                let (x, xb, x0) = (&mut self.x, &mut self.xb, &mut self.x0);
                let (xl, xl2) = (&mut self.xl, &mut self.xl2);
                let own = &self.b_own;
                x0.clear();
                x0.extend_from_slice(x);
                xb.clear();
                xb.extend_from_slice(x);
                let fa =
                    |x: &mut Vec<f64>, xl: &mut Vec<f64>| forward(fronts, stores, 0..r1, x, xl);
                let fb =
                    |x: &mut Vec<f64>, xl: &mut Vec<f64>| forward(fronts, stores, r1..r2, x, xl);
                if par {
                    rayon::join(|| fa(x, xl), || fb(xb, xl2));
                } else {
                    fa(x, xl);
                    fb(xb, xl2);
                }
                for (((xv, &bv), &v0), &o) in x.iter_mut().zip(xb.iter()).zip(x0.iter()).zip(own) {
                    *xv = if o { bv } else { *xv + (bv - v0) };
                }
                forward(fronts, stores, r2..ns, x, xl);
                backward(fronts, stores, r2..ns, x, xl);
                xb.clear();
                xb.extend_from_slice(x);
                let ba =
                    |x: &mut Vec<f64>, xl: &mut Vec<f64>| backward(fronts, stores, 0..r1, x, xl);
                let bb =
                    |x: &mut Vec<f64>, xl: &mut Vec<f64>| backward(fronts, stores, r1..r2, x, xl);
                if par {
                    rayon::join(|| ba(x, xl), || bb(xb, xl2));
                } else {
                    ba(x, xl);
                    bb(xb, xl2);
                }
                for ((xv, &bv), &o) in x.iter_mut().zip(xb.iter()).zip(own) {
                    if o {
                        *xv = bv;
                    }
                }
            }
        }
        for ((x, &pk), &sc) in self.x.iter().zip(&analysis.perm).zip(&self.scale) {
            b[pk] = *x * sc;
        }
        Ok(())
    }
}

/// Symmetric Ruiz equilibration: `sweeps` times `s_i ← s_i / √max_j |v_ij| s_i s_j` (the
/// scaled magnitudes computed on the fly from `values`), then `sval = S K S` once; returns
/// `max |sval|`. `scale` starts at ones; `rowmax` is workspace of length `n`.
#[inline(never)]
fn equilibrate(
    values: &[f64],
    ent_rc: &[(u32, u32)],
    sweeps: usize,
    scale: &mut [f64],
    rowmax: &mut [f64],
    sval: &mut [f64],
) -> f64 {
    for _ in 0..sweeps {
        rowmax.fill(0.0);
        for (&v, &(r, c)) in values.iter().zip(ent_rc) {
            let (r, c) = (r as usize, c as usize);
            let a = v.abs() * scale[r] * scale[c];
            if a > rowmax[r] {
                rowmax[r] = a;
            }
            if a > rowmax[c] {
                rowmax[c] = a;
            }
        }
        for (sc, &m) in scale.iter_mut().zip(&*rowmax) {
            if m > 0.0 {
                *sc /= m.sqrt();
            }
        }
    }
    let mut amax = 0.0f64;
    for ((sv, &v), &(r, c)) in sval.iter_mut().zip(values).zip(ent_rc) {
        *sv = v * scale[r as usize] * scale[c as usize];
        amax = if sv.abs() > amax { sv.abs() } else { amax };
    }
    amax
}

/// Default number of equilibration sweeps (see [`Factor::set_scaling_sweeps`]).
pub const DEFAULT_SCALING_SWEEPS: usize = 3;

/// Automatic scaling: after an abandoned unscaled attempt, the next `SCALED_PROBE − 1`
/// factorizations are equilibrated directly, the one after tries unscaled again.
const SCALED_PROBE: usize = 8;

/// A column that cancelled to at most this fraction of its gross diagonal magnitude (see
/// [`ZeroTest`]) may be a zero pivot.
const CANCEL_REL: f64 = 1e-8;

/// Zero-pivot test. A fully summed column is a zero eigenvalue when its largest magnitude
/// `c` is (1) at most `rel · max_j |K_vj|` over its variable's row of the input matrix, and
/// (2) at most `CANCEL_REL · g`, `g` the gross magnitude of the column (the largest of
/// `|K_vv|` and of the bounds `max_i |l_i| · |w_v|` of the updates its remaining entries
/// received). (1) makes the test independent of other variables' scales (IPOPT's barrier
/// terms span decades); (2) tells cancellation (a dependent row: `c` ~ ε g) from a value
/// that is small without cancelling (a coupling `b` to a barrier term `Σ` leaves `−b²/Σ`,
/// exactly, with `c ≈ g`). The row maximum is computed only for columns already below
/// `rel · max |K|`.
struct ZeroTest<'a> {
    rel: f64,
    global: f64,
    values: &'a [f64],
    var_ptr: &'a [usize],
    var_ent: &'a [u32],
}

impl ZeroTest<'_> {
    fn negligible(&self, colmax: f64, gross: f64, var: usize) -> bool {
        if colmax > self.global || colmax > CANCEL_REL * gross {
            return false;
        }
        let ents = &self.var_ent[self.var_ptr[var]..self.var_ptr[var + 1]];
        let rowmax = ents
            .iter()
            .fold(0.0f64, |m, &e| m.max(self.values[e as usize].abs()));
        colmax <= self.rel * rowmax
    }
}

/// A front being eliminated: dense `nf × nf` column-major, the `p × p` fully summed block
/// kept as a full symmetric matrix, the rest as the lower triangle.
struct FrontState<'a> {
    a: &'a mut [f64],
    nf: usize,
    p: usize,
    fidx: &'a mut [usize],
    kinds: &'a mut Vec<u8>,
    d_diag: &'a mut Vec<f64>,
    d_sub: &'a mut Vec<f64>,
    ubuf: &'a mut Vec<f64>,
    gdiag: &'a mut [f64],
    zero: &'a ZeroTest<'a>,
    stats: &'a mut Stats,
}

impl FrontState<'_> {
    /// Threshold pivoting from position `q`; returns the number of variables eliminated
    /// when no remaining fully summed column is acceptable.
    #[inline(never)]
    fn eliminate(&mut self, mut q: usize, u: f64) -> usize {
        let (nf, p) = (self.nf, self.p);
        while q < p {
            let mut chosen = None;
            for cand in q..p {
                let col = &self.a[cand * nf..(cand + 1) * nf];
                let diag = col[cand].abs();
                // Largest off-diagonal magnitude of the column (rows q.., the diagonal skipped).
                let amax = absmax(&col[q..cand]).max(absmax(&col[cand + 1..]));
                if self
                    .zero
                    .negligible(amax.max(diag), self.gdiag[cand], self.fidx[cand])
                {
                    chosen = Some(Pivot::Zero(cand));
                    break;
                }
                if diag >= u * amax {
                    chosen = Some(Pivot::One(cand, amax));
                    break;
                }
                // Largest off-diagonal entry among the fully summed rows: the 2×2 partner.
                let mut rmax = 0.0f64;
                let mut r = NONE;
                for (i, &v) in col[..p].iter().enumerate().skip(q) {
                    let v = v.abs();
                    if i != cand && v > rmax {
                        rmax = v;
                        r = i;
                    }
                }
                if r != NONE {
                    let colr = &self.a[r * nf..(r + 1) * nf];
                    let (acc, arr, arc) = (col[cand], colr[r], col[r]);
                    let mut gc = 0.0f64;
                    let mut gr = 0.0f64;
                    for (i, (&vc, &vr)) in col.iter().zip(colr).enumerate().skip(q) {
                        if i != cand && i != r {
                            gc = gc.max(vc.abs());
                            gr = gr.max(vr.abs());
                        }
                    }
                    let det = acc * arr - arc * arc;
                    let adet = det.abs();
                    if adet > 0.0
                        && (arr.abs() * gc + arc.abs() * gr) * u <= adet
                        && (arc.abs() * gc + acc.abs() * gr) * u <= adet
                    {
                        chosen = Some(Pivot::Two(cand, r));
                        break;
                    }
                }
            }
            match chosen {
                None => break,
                Some(piv) => q = self.apply(q, piv),
            }
        }
        q
    }

    /// Complete (Bunch–Parlett) pivoting step on the remaining fully summed block of a root
    /// front; all remaining columns become zero pivots when the block is negligible.
    fn forced(&mut self, q: usize) -> usize {
        let (nf, p) = (self.nf, self.p);
        let mut dmax = 0.0f64;
        let mut dk = q;
        let mut omax = 0.0f64;
        let mut oc = (q, q);
        for j in q..p {
            let col = &self.a[j * nf..(j + 1) * nf];
            // A negligible column (the whole remaining row of the Schur complement) is a zero
            // eigenvalue.
            if self
                .zero
                .negligible(absmax(&col[q..p]), self.gdiag[j], self.fidx[j])
            {
                self.stats.forced_pivots += 1;
                return self.apply(q, Pivot::Zero(j));
            }
            if col[j].abs() > dmax {
                dmax = col[j].abs();
                dk = j;
            }
            for (i, &v) in col.iter().enumerate().take(p).skip(j + 1) {
                if v.abs() > omax {
                    omax = v.abs();
                    oc = (j, i);
                }
            }
        }
        self.stats.forced_pivots += 1;
        if dmax >= 0.5 * omax {
            let col = &self.a[dk * nf..(dk + 1) * nf];
            let amax = absmax(&col[q..dk]).max(absmax(&col[dk + 1..]));
            self.apply(q, Pivot::One(dk, amax))
        } else {
            self.apply(q, Pivot::Two(oc.0, oc.1))
        }
    }

    /// Symmetric swap of fully summed positions `x` and `y`.
    fn swap(&mut self, x: usize, y: usize) {
        if x == y {
            return;
        }
        let (x, y) = if x < y { (x, y) } else { (y, x) };
        let nf = self.nf;
        let (lo, hi) = self.a.split_at_mut(y * nf);
        lo[x * nf..(x + 1) * nf].swap_with_slice(&mut hi[..nf]);
        for c in 0..self.p {
            self.a.swap(c * nf + x, c * nf + y);
        }
        self.fidx.swap(x, y);
        self.gdiag.swap(x, y);
    }

    /// Moves the pivot to position `q`, eliminates it; returns the next position.
    #[inline(never)]
    fn apply(&mut self, q: usize, piv: Pivot) -> usize {
        let (nf, p) = (self.nf, self.p);
        match piv {
            Pivot::Zero(c) => {
                self.swap(q, c);
                for v in &mut self.a[q * nf + q + 1..(q + 1) * nf] {
                    *v = 0.0;
                }
                self.ubuf.resize(self.ubuf.len() + (nf - p), 0.0);
                self.kinds.push(K_ZERO);
                self.d_diag.push(0.0);
                self.d_sub.push(0.0);
                q + 1
            }
            Pivot::One(c, amax) => {
                self.swap(q, c);
                let d = self.a[q * nf + q];
                let (left, right) = self.a.split_at_mut((q + 1) * nf);
                let pc = &mut left[q * nf..];
                // Gross magnitude of the update of each remaining fully summed column.
                let lmax = amax / d.abs();
                for (g, &a) in self.gdiag[q + 1..p].iter_mut().zip(&pc[q + 1..p]) {
                    *g = g.max(a.abs() * lmax);
                }
                rank1_update(
                    &pc[q + 1..nf],
                    &mut right[..(p - q - 1) * nf],
                    nf,
                    q + 1,
                    1.0 / d,
                );
                self.ubuf.extend_from_slice(&pc[p..]);
                let dinv = 1.0 / d;
                for v in &mut pc[q + 1..] {
                    *v *= dinv;
                }
                self.stats.flops += (2 * (nf - q - 1) * (p - q - 1) + (nf - q - 1)) as u64;
                self.kinds.push(K_ONE);
                self.d_diag.push(d);
                self.d_sub.push(0.0);
                q + 1
            }
            Pivot::Two(c, r) => {
                self.swap(q, c);
                let r = if r == q { c } else { r };
                self.swap(q + 1, r);
                let a = self.a[q * nf + q];
                let b = self.a[q * nf + q + 1];
                let cc = self.a[(q + 1) * nf + q + 1];
                let det = a * cc - b * b;
                let (i11, i12, i22) = (cc / det, -b / det, a / det);
                let (left, right) = self.a.split_at_mut((q + 2) * nf);
                let (p0, p1) = left[q * nf..].split_at_mut(nf);
                let (m0, m1) = (absmax(&p0[q + 2..]), absmax(&p1[q + 2..]));
                for (t, colc) in right.chunks_exact_mut(nf).take(p - q - 2).enumerate() {
                    let row = q + 2 + t;
                    let (w0, w1) = (p0[row], p1[row]);
                    let v0 = i11 * w0 + i12 * w1;
                    let v1 = i12 * w0 + i22 * w1;
                    let g = m0 * v0.abs() + m1 * v1.abs();
                    self.gdiag[row] = self.gdiag[row].max(g);
                    for ((x, &l0), &l1) in
                        colc[q + 2..].iter_mut().zip(&p0[q + 2..]).zip(&p1[q + 2..])
                    {
                        *x -= l0 * v0 + l1 * v1;
                    }
                }
                self.ubuf.extend_from_slice(&p0[p..]);
                self.ubuf.extend_from_slice(&p1[p..]);
                for (x0, x1) in p0[q + 2..].iter_mut().zip(p1[q + 2..].iter_mut()) {
                    let (w0, w1) = (*x0, *x1);
                    *x0 = i11 * w0 + i12 * w1;
                    *x1 = i12 * w0 + i22 * w1;
                }
                p0[q + 1] = 0.0;
                self.stats.flops += (4 * (nf - q - 2) * (p - q - 2) + 6 * (nf - q - 2)) as u64;
                self.stats.two_by_two += 1;
                self.kinds.push(K_TWO_A);
                self.kinds.push(K_TWO_B);
                self.d_diag.push(a);
                self.d_diag.push(cc);
                self.d_sub.push(b);
                self.d_sub.push(0.0);
                q + 2
            }
        }
    }
}

/// `A[p.., p..] -= L[p.., ..e] (L D)[p.., ..e]ᵀ` on the lower triangle of the contribution
/// block; `u` holds `L D` (rows `p..nf`, column-major, `nf − p` rows). Register-blocked:
/// 4 rows × 2 columns of the block accumulate over the `e` pivots at a time (the fronts are
/// small, so loop overhead, not memory, bounds the plain column updates); the entry above
/// the diagonal that a pair of columns computes lands in the unused upper triangle.
/// Largest magnitude in `x` (0 for an empty slice); four lanes so that it vectorizes.
fn absmax(x: &[f64]) -> f64 {
    let mut m = [0.0f64; 4];
    let mut ch = x.chunks_exact(4);
    for c in ch.by_ref() {
        for t in 0..4 {
            let v = c[t].abs();
            m[t] = if v > m[t] { v } else { m[t] };
        }
    }
    for &v in ch.remainder() {
        let v = v.abs();
        m[0] = if v > m[0] { v } else { m[0] };
    }
    m[0].max(m[1]).max(m[2]).max(m[3])
}

/// Rank-1 update of the fully summed columns in `cols` (each `nf` long, rows `r0..nf`):
/// `cols[c][r0 + i] -= l[i] · l[c] · dinv` with `l` the unscaled pivot column (rows `r0..`);
/// two columns at a time so that each load of `l` serves two updates.
#[allow(clippy::needless_range_loop)] // equal-length slices indexed together vectorize best
fn rank1_update(l: &[f64], cols: &mut [f64], nf: usize, r0: usize, dinv: f64) {
    let len = l.len();
    let mut pairs = cols.chunks_exact_mut(2 * nf);
    let mut c = 0;
    for pair in pairs.by_ref() {
        let (a0, a1) = pair.split_at_mut(nf);
        let (w0, w1) = (l[c] * dinv, l[c + 1] * dinv);
        let x0 = &mut a0[r0..r0 + len];
        let x1 = &mut a1[r0..r0 + len];
        for i in 0..len {
            x0[i] -= l[i] * w0;
            x1[i] -= l[i] * w1;
        }
        c += 2;
    }
    let rest = pairs.into_remainder();
    if !rest.is_empty() {
        let w0 = l[c] * dinv;
        let x0 = &mut rest[r0..r0 + len];
        for i in 0..len {
            x0[i] -= l[i] * w0;
        }
    }
}

#[inline(never)]
fn schur_update(
    a: &mut [f64],
    nf: usize,
    p: usize,
    e: usize,
    u: &[f64],
    gdiag: &mut [f64],
    stats: &mut Stats,
) {
    if e == 0 || nf == p {
        return;
    }
    let m = nf - p;
    let (l, cb) = a.split_at_mut(p * nf);
    // Gross magnitude of the updates of each contribution-block column.
    for q in 0..e {
        let lmax = absmax(&l[q * nf + p..(q + 1) * nf]);
        for (g, &w) in gdiag[p..nf].iter_mut().zip(&u[q * m..(q + 1) * m]) {
            let t = w.abs() * lmax;
            *g = if t > *g { t } else { *g };
        }
    }
    let mut jj = 0;
    while jj < m {
        let two = jj + 1 < m;
        let j = p + jj;
        // Start the 4-row blocks up to 3 rows above the diagonal so that they end exactly at
        // `nf` (no scalar tail): rows above the diagonal of a contribution-block column are
        // never read.
        let r = (nf - j) % 4;
        let mut i = if r == 0 || j + r < 4 { j } else { j + r - 4 };
        while i + 4 <= nf {
            let mut c0 = [0.0f64; 4];
            let mut c1 = [0.0f64; 4];
            for q in 0..e {
                let lq = &l[q * nf + i..q * nf + i + 4];
                let w0 = u[q * m + jj];
                let w1 = if two { u[q * m + jj + 1] } else { 0.0 };
                for r in 0..4 {
                    c0[r] += lq[r] * w0;
                    c1[r] += lq[r] * w1;
                }
            }
            let col0 = &mut cb[jj * nf + i..jj * nf + i + 4];
            for r in 0..4 {
                col0[r] -= c0[r];
            }
            if two {
                let col1 = &mut cb[(jj + 1) * nf + i..(jj + 1) * nf + i + 4];
                for r in 0..4 {
                    col1[r] -= c1[r];
                }
            }
            i += 4;
        }
        while i < nf {
            let mut s0 = 0.0;
            let mut s1 = 0.0;
            for q in 0..e {
                let lv = l[q * nf + i];
                s0 += lv * u[q * m + jj];
                if two {
                    s1 += lv * u[q * m + jj + 1];
                }
            }
            cb[jj * nf + i] -= s0;
            if two {
                cb[(jj + 1) * nf + i] -= s1;
            }
            i += 1;
        }
        jj += 2;
    }
    let m = m as u64;
    stats.flops += (e as u64) * m * (m + 1);
}

/// Eliminates the supernodes of `range` in order (a postordered range whose children's
/// contribution blocks are on `w`'s stack, or inside the range), storing their factors in
/// `sto` and their records in `recs` (indexed from `range.start`). Returns `false` when more
/// than `abort_delays` columns were delayed in this range (the attempt is abandoned).
#[allow(clippy::too_many_arguments)]
fn run_fronts(
    analysis: &Analysis,
    range: std::ops::Range<usize>,
    values: &[f64],
    zero: &ZeroTest<'_>,
    u: f64,
    sto: &mut Store,
    store_id: u8,
    w: &mut Work,
    recs: &mut [FrontRec],
    stats: &mut Stats,
    inertia: &mut Inertia,
    abort_delays: Option<usize>,
) -> bool {
    for s in range.clone() {
        let f0 = analysis.sn_first[s];
        let k = analysis.sn_first[s + 1] - f0;
        let st = &analysis.st_idx[analysis.st_ptr[s]..analysis.st_ptr[s + 1]];
        let m = st.len() - k;
        let (c0, c1) = (analysis.ch_ptr[s], analysis.ch_ptr[s + 1]);
        let nch = c1 - c0;
        let first_cb = w.cb_stack.len() - nch;
        let d: usize = w.cb_stack[first_cb..].iter().map(|c| c.delayed).sum();
        let p = k + d;
        let nf = p + m;
        stats.max_front = stats.max_front.max(nf);

        // Front indices: own columns, delayed, static rows below.
        w.fidx.clear();
        w.fidx.extend_from_slice(&st[..k]);
        w.fidx.resize(p, NONE);
        w.fidx.extend_from_slice(&st[k..]);

        let front = &mut w.front;
        if front.len() < nf * nf {
            front.resize(nf * nf, 0.0);
        }
        // Zero what is read: the fully summed columns, the lower triangle of the rest.
        for j in 0..nf {
            let from = if j < p { 0 } else { j };
            front[j * nf + from..(j + 1) * nf].fill(0.0);
        }
        // Original entries.
        let (a0, a1) = (analysis.am_ptr[s], analysis.am_ptr[s + 1]);
        let am = analysis.am_val[a0..a1].iter().zip(&analysis.am_pos[a0..a1]);
        if d == 0 {
            for (&e, &pos) in am {
                front[pos as usize] += values[e as usize];
            }
        } else {
            let nfs = k + m;
            for (&e, &pos) in am {
                let (lc, lr) = (pos as usize / nfs, pos as usize % nfs);
                let r = if lr < k { lr } else { lr + d };
                front[lc * nf + r] += values[e as usize];
            }
        }
        // Gross diagonals: the assembled original diagonal of the own columns.
        w.gdiag.clear();
        w.gdiag.resize(nf, 0.0);
        for t in 0..k {
            w.gdiag[t] = front[t * nf + t].abs();
        }
        // Children's contribution blocks.
        let mut dslot = k;
        for (ci, &child) in analysis.ch_idx[c0..c1].iter().enumerate() {
            let cb = w.cb_stack[first_cb + ci];
            let rel = &analysis.rel_idx[analysis.rel_ptr[child]..analysis.rel_ptr[child + 1]];
            w.map.clear();
            for t in 0..cb.delayed {
                w.fidx[dslot + t] = w.cb_idx[cb.idx_off + t];
                w.map.push(dslot + t);
            }
            dslot += cb.delayed;
            w.map
                .extend(rel.iter().map(|&r| if r < k { r } else { r + d }));
            for (&pt, &g) in w.map.iter().zip(&w.cb_g[cb.idx_off..cb.idx_off + cb.size]) {
                w.gdiag[pt] = w.gdiag[pt].max(g);
            }
            let vals = &w.cb_val[cb.val_off..];
            let mut off = 0;
            if cb.delayed == 0 {
                // The map is increasing: the lower triangle maps to the lower triangle.
                for tj in 0..cb.size {
                    let col = &mut front[w.map[tj] * nf..];
                    let len = cb.size - tj;
                    for (&pi, &v) in w.map[tj..].iter().zip(&vals[off..off + len]) {
                        col[pi] += v;
                    }
                    off += len;
                }
            } else {
                for tj in 0..cb.size {
                    let pj = w.map[tj];
                    let len = cb.size - tj;
                    for (&pi, &v) in w.map[tj..].iter().zip(&vals[off..off + len]) {
                        let (hi, lo) = if pi >= pj { (pi, pj) } else { (pj, pi) };
                        front[lo * nf + hi] += v;
                    }
                    off += len;
                }
            }
        }
        if nch > 0 {
            let cb = w.cb_stack[first_cb];
            w.cb_idx.truncate(cb.idx_off);
            w.cb_g.truncate(cb.idx_off);
            w.cb_val.truncate(cb.val_off);
            w.cb_stack.truncate(first_cb);
        }
        // Fully summed block: mirror the lower triangle.
        for j in 0..p {
            for i in j + 1..p {
                front[i * nf + j] = front[j * nf + i];
            }
        }

        // Eliminate.
        w.d_diag.clear();
        w.d_sub.clear();
        w.ubuf.clear();
        let is_root = analysis.sn_parent[s] == NONE;
        let mut fs = FrontState {
            a: front,
            nf,
            p,
            fidx: &mut w.fidx,
            kinds: &mut sto.piv_kind,
            d_diag: &mut w.d_diag,
            d_sub: &mut w.d_sub,
            ubuf: &mut w.ubuf,
            gdiag: &mut w.gdiag,
            zero,
            stats: &mut *stats,
        };
        let mut q = fs.eliminate(0, u);
        if is_root {
            while q < p {
                q = fs.forced(q);
                q = fs.eliminate(q, u);
            }
        }
        let e = q;
        fs.stats.delayed += p - e;
        // Contribution block update: lower triangle of A[p.., p..] -= L D Lᵀ.
        schur_update(front, nf, p, e, &w.ubuf, &mut w.gdiag, stats);

        // Store L and the pivots.
        recs[s - range.start] = FrontRec {
            nf,
            ne: e,
            idx_off: sto.fr_idx.len(),
            l_off: sto.l_val.len(),
            piv_off: sto.dinv_a.len(),
            store: store_id,
        };
        sto.fr_idx.extend_from_slice(&w.fidx);
        sto.l_val.extend_from_slice(&front[..e * nf]);
        stats.factor_nnz += e * nf - e * (e + 1) / 2 + e;
        let kinds_start = sto.piv_kind.len() - e;
        let mut t = 0;
        while t < e {
            match sto.piv_kind[kinds_start + t] {
                K_ONE => {
                    let dv = w.d_diag[t];
                    sto.dinv_a.push(1.0 / dv);
                    sto.dinv_b.push(0.0);
                    if dv > 0.0 {
                        inertia.positive += 1;
                    } else {
                        inertia.negative += 1;
                    }
                    t += 1;
                }
                K_TWO_A => {
                    let (a, b, c) = (w.d_diag[t], w.d_sub[t], w.d_diag[t + 1]);
                    let det = a * c - b * b;
                    sto.dinv_a.push(c / det);
                    sto.dinv_b.push(-b / det);
                    sto.dinv_a.push(a / det);
                    sto.dinv_b.push(0.0);
                    if det < 0.0 {
                        inertia.positive += 1;
                        inertia.negative += 1;
                    } else if a + c > 0.0 {
                        inertia.positive += 2;
                    } else {
                        inertia.negative += 2;
                    }
                    t += 2;
                }
                _ => {
                    sto.dinv_a.push(0.0);
                    sto.dinv_b.push(0.0);
                    inertia.zero += 1;
                    t += 1;
                }
            }
        }
        // Push the contribution block.
        if nf > e {
            let size = nf - e;
            let cb = Cb {
                size,
                delayed: p - e,
                idx_off: w.cb_idx.len(),
                val_off: w.cb_val.len(),
            };
            w.cb_idx.extend_from_slice(&w.fidx[e..]);
            w.cb_g.extend_from_slice(&w.gdiag[e..nf]);
            for j in e..nf {
                w.cb_val.extend_from_slice(&front[j * nf + j..(j + 1) * nf]);
            }
            w.cb_stack.push(cb);
        }
        if abort_delays.is_some_and(|lim| stats.delayed > lim) {
            return false;
        }
    }
    true
}

/// Forward substitution and the diagonal solve over the fronts of `range` (in order).
fn forward(
    fronts: &[FrontRec],
    stores: &[Store; 2],
    range: std::ops::Range<usize>,
    x: &mut [f64],
    xl: &mut Vec<f64>,
) {
    for r in &fronts[range] {
        let (nf, e) = (r.nf, r.ne);
        if e == 0 {
            continue;
        }
        let st = &stores[usize::from(r.store)];
        let idx = &st.fr_idx[r.idx_off..r.idx_off + nf];
        let l = &st.l_val[r.l_off..r.l_off + e * nf];
        xl.clear();
        xl.extend(idx.iter().map(|&g| x[g]));
        for q in 0..e {
            let xq = xl[q];
            if xq != 0.0 {
                let col = &l[q * nf..(q + 1) * nf];
                for (xi, &li) in xl[q + 1..].iter_mut().zip(&col[q + 1..]) {
                    *xi -= li * xq;
                }
            }
        }
        let po = r.piv_off;
        let mut q = 0;
        while q < e {
            if st.piv_kind[po + q] == K_TWO_A {
                let (x0, x1) = (xl[q], xl[q + 1]);
                let (a, b2, c) = (st.dinv_a[po + q], st.dinv_b[po + q], st.dinv_a[po + q + 1]);
                xl[q] = a * x0 + b2 * x1;
                xl[q + 1] = b2 * x0 + c * x1;
                q += 2;
            } else {
                xl[q] *= st.dinv_a[po + q];
                q += 1;
            }
        }
        for (&g, &v) in idx.iter().zip(xl.iter()) {
            x[g] = v;
        }
    }
}

/// Backward substitution over the fronts of `range` (in reverse order).
fn backward(
    fronts: &[FrontRec],
    stores: &[Store; 2],
    range: std::ops::Range<usize>,
    x: &mut [f64],
    xl: &mut Vec<f64>,
) {
    for r in fronts[range].iter().rev() {
        let (nf, e) = (r.nf, r.ne);
        if e == 0 {
            continue;
        }
        let st = &stores[usize::from(r.store)];
        let idx = &st.fr_idx[r.idx_off..r.idx_off + nf];
        let l = &st.l_val[r.l_off..r.l_off + e * nf];
        xl.clear();
        xl.extend(idx.iter().map(|&g| x[g]));
        for q in (0..e).rev() {
            let col = &l[q * nf..(q + 1) * nf];
            let s: f64 = xl[q + 1..]
                .iter()
                .zip(&col[q + 1..])
                .map(|(x, l)| x * l)
                .sum();
            xl[q] -= s;
        }
        for (&g, &v) in idx[..e].iter().zip(xl.iter()) {
            x[g] = v;
        }
    }
}
