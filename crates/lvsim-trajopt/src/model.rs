//! Point functions of a phase: the dynamics, path constraints and Lagrange integrand at one
//! collocation point, and their exact first and second derivatives.
//!
//! A [`PhaseModel`] is written once, generic over the scalar ([`lvsim::math::Scalar`]); this
//! module evaluates it on `f64` for values, on forward dual vectors ([`DualSVec64`]) for the
//! Jacobian and on second-order duals for the Hessian of a weighted sum of its outputs: the
//! reference [`PointFunctions::hessian`] on num-dual's [`Dual2SVec64`] over all inputs, the
//! fast [`PointFunctions::hessian_active`] (used by the transcription) on
//! [`sym2::Dual2Sym`] — packed lower-triangular storage, fused product and chain rules —
//! over the active inputs only. The inputs of one point are `z = [x (n_x), u (n_u), t]`, so one
//! evaluation gives a dense per-point block; the transcription places these blocks into the
//! sparse NLP structures. No finite differences anywhere.
//!
//! The dual types have a compile-time width; models are instantiated for a few widths
//! (4, 8, 10 and [`MAX_POINT_INPUTS`] = 16) and the smallest that fits `n_x + n_u + 1` (the
//! Jacobian) or the number of active inputs (the fast Hessian) is used, the unused seed slots
//! staying zero; the reference Hessian uses width 16 only. Every width is one more
//! compilation of the whole vehicle model at opt-level 2, so the list is kept short (with
//! seven widths per pass the test build took over 8 minutes on the CI machine).
//!
//! **Inert inputs.** The cost of a second-order pass grows with the square of the seeded
//! width, and many inputs do not influence the outputs at all (the propellant state of a
//! phase without a burning tank, time without a time-dependent environment or thrust law).
//! Forward duals give *exact* zeros for structural independence, so an input whose Jacobian
//! column is exactly zero is inert at that point. [`InputMask`] records the inputs seen to be
//! active ([`InputMask::from_jacobian`], united over many points by the transcription);
//! [`PointFunctions::hessian_active`] seeds only those, so the Dual2 width shrinks to the
//! number of active inputs, and the rows and columns of the inert ones are set to zero. A
//! column that is zero at one point by accident (not structurally) would make this wrong,
//! so the mask must be built over several points and the caller must keep checking the
//! excluded columns of every Jacobian it evaluates ([`InputMask::widen_from_jacobian`]) —
//! the transcription does both and widens the mask (back to the full pass) as soon as an
//! excluded column is non-zero. With the full mask the result is exactly the reference
//! [`PointFunctions::hessian`] (same operations in the same order).

use lvsim::math::Scalar;
use num_dual::{Dual2SVec64, DualSVec64};

/// Largest `n_x + n_u + 1` a phase model may have.
pub const MAX_POINT_INPUTS: usize = 16;

/// Failure of a point function.
#[derive(Debug, Clone, thiserror::Error)]
pub enum ModelError {
    /// The model itself failed (environment out of range, table error …).
    #[error("{0}")]
    Model(String),
    /// A value or derivative came out NaN or infinite.
    #[error("non-finite {what} at t = {t} s (output {index})")]
    NonFinite {
        /// Value, Jacobian or Hessian.
        what: &'static str,
        /// Time of the point (s).
        t: f64,
        /// Output index (or flattened derivative index).
        index: usize,
    },
    /// `n_x + n_u + 1` exceeds [`MAX_POINT_INPUTS`].
    #[error(
        "a phase model has {0} point inputs (states + controls + time); at most {MAX_POINT_INPUTS} are supported"
    )]
    TooManyInputs(usize),
}

/// A set of point inputs (bit `i` set: input `z_i` is active, i.e. seeded in the Hessian
/// pass). Holds up to [`MAX_POINT_INPUTS`] inputs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InputMask(pub(crate) u32);

impl InputMask {
    /// No input.
    pub const fn empty() -> Self {
        Self(0)
    }
    /// The first `nz` inputs (all inputs of a point).
    pub fn all(nz: usize) -> Self {
        let nz = nz.min(MAX_POINT_INPUTS);
        Self(((1u64 << nz) - 1) as u32)
    }
    /// Whether input `i` is in the set.
    pub fn contains(&self, i: usize) -> bool {
        i < MAX_POINT_INPUTS && self.0 & (1 << i) != 0
    }
    /// Adds input `i` (ignored beyond [`MAX_POINT_INPUTS`]).
    pub fn insert(&mut self, i: usize) {
        if i < MAX_POINT_INPUTS {
            self.0 |= 1 << i;
        }
    }
    /// Number of inputs in the set.
    pub fn count(&self) -> usize {
        self.0.count_ones() as usize
    }
    /// Union of two sets.
    pub fn union(self, other: Self) -> Self {
        Self(self.0 | other.0)
    }
    /// The inputs whose column of the row-major `nout × nz` Jacobian `jac` has a non-zero
    /// (or non-finite) entry.
    pub fn from_jacobian(d: Dims, jac: &[f64]) -> Self {
        let mut m = Self::empty();
        m.widen_from_jacobian(d, jac);
        m
    }
    /// Adds every input whose Jacobian column (row-major `nout × nz`) is not exactly zero;
    /// returns true if the set grew (an input believed inert is not).
    pub fn widen_from_jacobian(&mut self, d: Dims, jac: &[f64]) -> bool {
        let nz = d.nz();
        let before = *self;
        for row in jac.chunks_exact(nz).take(d.nout()) {
            for (c, v) in row.iter().enumerate() {
                // `!= 0.0` is true for NaN too: a non-finite entry never hides an input.
                if *v != 0.0 {
                    self.insert(c);
                }
            }
        }
        *self != before
    }
}

/// Sizes of a phase model.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Dims {
    /// States.
    pub nx: usize,
    /// Controls.
    pub nu: usize,
    /// Path-constraint functions.
    pub np: usize,
    /// Lagrange integrands (0 or 1).
    pub nl: usize,
}

impl Dims {
    /// Point inputs `n_x + n_u + 1`.
    pub fn nz(&self) -> usize {
        self.nx + self.nu + 1
    }
    /// Outputs `n_x + n_p + n_l` (dynamics, path, integrand).
    pub fn nout(&self) -> usize {
        self.nx + self.np + self.nl
    }
}

/// The continuous functions of one phase, generic over the scalar.
///
/// `eval` writes the state rates `f` (length `n_x`), the path-constraint functions `path`
/// (length `n_p`) and, when `n_l = 1`, the Lagrange integrand `integrand[0]`.
pub trait PhaseModel: Send + Sync {
    /// Sizes.
    fn dims(&self) -> Dims;
    /// Names of the states (with unit suffixes).
    fn state_names(&self) -> Vec<String>;
    /// Names of the controls (with unit suffixes).
    fn control_names(&self) -> Vec<String>;
    /// Names of the path-constraint functions (with unit suffixes).
    fn path_names(&self) -> Vec<String>;
    /// States whose rate is identically zero by construction (whatever the inputs), e.g.
    /// the propellant of a phase without a burning tank. Where such a state is also fixed to
    /// one value at every point by its bounds, the transcription omits its defect rows (they
    /// would be `0 = 0` rows with no free variable: a rank-deficient constraint Jacobian that
    /// IPOPT has to regularize at every iteration). Default: none.
    fn constant_states(&self) -> Vec<bool> {
        vec![false; self.dims().nx]
    }
    /// Rates, path functions and integrand at `(t, x, u)`.
    fn eval<S: Scalar>(
        &self,
        t: S,
        x: &[S],
        u: &[S],
        f: &mut [S],
        path: &mut [S],
        integrand: &mut [S],
    ) -> Result<(), ModelError>;
}

/// Object-safe view of a [`PhaseModel`] with its derivatives (blanket-implemented).
pub trait PointFunctions: Send + Sync {
    /// Sizes.
    fn dims(&self) -> Dims;
    /// State names.
    fn state_names(&self) -> Vec<String>;
    /// Control names.
    fn control_names(&self) -> Vec<String>;
    /// Path-function names.
    fn path_names(&self) -> Vec<String>;
    /// States whose rate is identically zero ([`PhaseModel::constant_states`]).
    fn constant_states(&self) -> Vec<bool>;
    /// Outputs `[f; path; integrand]` at `z = [x, u, t]`.
    fn values(&self, z: &[f64], out: &mut [f64]) -> Result<(), ModelError>;
    /// Outputs and their Jacobian w.r.t. `z` (row-major, `nout × nz`).
    fn jacobian(&self, z: &[f64], out: &mut [f64], jac: &mut [f64]) -> Result<(), ModelError>;
    /// Second derivatives of `Φ = T·(w_fᵀ f + w_l·L) + w_pᵀ path` w.r.t. `z` (`hess`, dense
    /// row-major `nz × nz`), with the value and gradient of `φ_T = w_fᵀ f + w_l·L`
    /// (needed for the chain rule through the phase duration `T`).
    #[allow(clippy::too_many_arguments)]
    fn hessian(
        &self,
        z: &[f64],
        duration: f64,
        w_f: &[f64],
        w_l: f64,
        w_p: &[f64],
        phi_t: &mut f64,
        grad_phi_t: &mut [f64],
        hess: &mut [f64],
    ) -> Result<(), ModelError>;
    /// As [`PointFunctions::jacobian`], through the recording tape ([`crate::tape`]) instead
    /// of forward dual vectors: the same result to round-off and slightly slower on the
    /// shuttle model (4.3 µs against 4.0 µs per point), so [`PointFunctions::jacobian`]
    /// keeps the duals.
    fn jacobian_tape(&self, z: &[f64], out: &mut [f64], jac: &mut [f64]) -> Result<(), ModelError>;
    /// As [`PointFunctions::hessian_active`], through the recording tape
    /// ([`crate::tape`], forward over reverse): 7.6 µs against 26 µs per shuttle point, equal
    /// to the reference to round-off relative to the block (`tests/val_tape.rs`). Not yet the
    /// transcription's path: on entries that cancel to ~0 it differs from the reference by
    /// round-off of the block's scale, which `tests/hessian_active.rs` does not allow.
    #[allow(clippy::too_many_arguments)]
    fn hessian_active_tape(
        &self,
        active: InputMask,
        z: &[f64],
        duration: f64,
        w_f: &[f64],
        w_l: f64,
        w_p: &[f64],
        phi_t: &mut f64,
        grad_phi_t: &mut [f64],
        hess: &mut [f64],
    ) -> Result<(), ModelError>;
    /// Structural sparsity at `z` (see [`crate::tape::PointStructure`]): the inputs each
    /// output depends on and the Hessian entries that can be non-zero, for the branches the
    /// model takes at `z`.
    fn structure(&self, z: &[f64]) -> Result<crate::tape::PointStructure, ModelError>;
    /// As [`PointFunctions::hessian`], seeding only the inputs in `active` (see the module
    /// doc): the rows and columns of `hess` and the entries of `grad_phi_t` of the other
    /// inputs are set to zero. Exact (equal to [`PointFunctions::hessian`]) when the excluded
    /// inputs are structurally inert; with [`InputMask::all`] it is the full pass.
    #[allow(clippy::too_many_arguments)]
    fn hessian_active(
        &self,
        active: InputMask,
        z: &[f64],
        duration: f64,
        w_f: &[f64],
        w_l: f64,
        w_p: &[f64],
        phi_t: &mut f64,
        grad_phi_t: &mut [f64],
        hess: &mut [f64],
    ) -> Result<(), ModelError>;
}

fn check_finite(v: &[f64], what: &'static str, t: f64) -> Result<(), ModelError> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ModelError::NonFinite { what, t, index }),
        None => Ok(()),
    }
}

pub(crate) fn eval_split<M: PhaseModel + ?Sized, S: Scalar>(
    m: &M,
    d: Dims,
    zs: &[S],
    out: &mut [S],
) -> Result<(), ModelError> {
    let (x, rest) = zs.split_at(d.nx);
    let (u, t) = rest.split_at(d.nu);
    let (f, rest) = out.split_at_mut(d.nx);
    let (p, l) = rest.split_at_mut(d.np);
    m.eval(t[0], x, u, f, p, l)
}

fn jacobian_n<M: PhaseModel + ?Sized, const N: usize>(
    m: &M,
    z: &[f64],
    out: &mut [f64],
    jac: &mut [f64],
) -> Result<(), ModelError> {
    let d = m.dims();
    let nz = d.nz();
    let nout = d.nout();
    let mut zs = [DualSVec64::<N>::from_re(0.0); MAX_POINT_INPUTS];
    for (i, (zd, &zi)) in zs.iter_mut().zip(z).take(nz).enumerate() {
        *zd = DualSVec64::<N>::from_re(zi).derivative(i);
    }
    let mut o = [DualSVec64::<N>::from_re(0.0); 3 * MAX_POINT_INPUTS];
    if nout > o.len() {
        return Err(ModelError::TooManyInputs(nout));
    }
    eval_split(m, d, &zs[..nz], &mut o[..nout])?;
    for (r, or) in o[..nout].iter().enumerate() {
        out[r] = or.re;
        let row = &mut jac[r * nz..(r + 1) * nz];
        match &or.eps.0 {
            Some(e) => {
                for (c, v) in row.iter_mut().enumerate() {
                    *v = e[c];
                }
            }
            None => row.fill(0.0),
        }
    }
    Ok(())
}

/// `slot[i]`: the seed slot of input `i` (consecutive over the active inputs of the first
/// `nz`), `usize::MAX` for inert ones.
pub(crate) fn seed_slots(active: InputMask, nz: usize) -> [usize; MAX_POINT_INPUTS] {
    let mut slot = [usize::MAX; MAX_POINT_INPUTS];
    let mut k = 0;
    for (i, s) in slot.iter_mut().enumerate().take(nz) {
        if active.contains(i) {
            *s = k;
            k += 1;
        }
    }
    slot
}

/// `(φ_T, Φ)` from the outputs `o = [f; path; L]`: `φ_T = w_fᵀ f + w_l·L` and
/// `Φ = T·φ_T + w_pᵀ path` (the Lagrangian contribution of one point, see
/// [`PointFunctions::hessian`]); zero weights are skipped.
fn weighted_outputs<S: Scalar>(
    d: Dims,
    o: &[S],
    duration: f64,
    w_f: &[f64],
    w_l: f64,
    w_p: &[f64],
) -> (S, S) {
    let mut pt = S::c(0.0);
    for (oi, &w) in o[..d.nx].iter().zip(w_f) {
        if w != 0.0 {
            pt += *oi * w;
        }
    }
    if d.nl == 1 && w_l != 0.0 {
        pt += o[d.nx + d.np] * w_l;
    }
    let mut big = pt * duration;
    for (oi, &w) in o[d.nx..d.nx + d.np].iter().zip(w_p) {
        if w != 0.0 {
            big += *oi * w;
        }
    }
    (pt, big)
}

/// Second-order pass with the active inputs of `z` seeded in slots `0..k` of a width-`N`
/// Dual2 vector (`k = active.count() ≤ N`); the result is scattered into the full `nz × nz`
/// Hessian (zeros for inert inputs).
#[allow(clippy::too_many_arguments)]
fn hessian_n<M: PhaseModel + ?Sized, const N: usize>(
    m: &M,
    active: InputMask,
    z: &[f64],
    duration: f64,
    w_f: &[f64],
    w_l: f64,
    w_p: &[f64],
    phi_t: &mut f64,
    grad_phi_t: &mut [f64],
    hess: &mut [f64],
) -> Result<(), ModelError> {
    let d = m.dims();
    let nz = d.nz();
    let nout = d.nout();
    let zero = Dual2SVec64::<N>::from_re(0.0);
    let slot = seed_slots(active, nz);
    let mut zs = [zero; MAX_POINT_INPUTS];
    for ((zd, &zi), &sl) in zs.iter_mut().zip(z).zip(&slot).take(nz) {
        *zd = Dual2SVec64::<N>::from_re(zi);
        if sl != usize::MAX {
            *zd = zd.derivative(sl);
        }
    }
    let mut o = [zero; 3 * MAX_POINT_INPUTS];
    if nout > o.len() {
        return Err(ModelError::TooManyInputs(nout));
    }
    eval_split(m, d, &zs[..nz], &mut o[..nout])?;
    let (pt, big) = weighted_outputs(d, &o[..nout], duration, w_f, w_l, w_p);
    *phi_t = pt.re;
    match &pt.v1.0 {
        Some(g) => {
            for (v, &s) in grad_phi_t.iter_mut().zip(&slot).take(nz) {
                *v = if s == usize::MAX { 0.0 } else { g[s] };
            }
        }
        None => grad_phi_t[..nz].fill(0.0),
    }
    match &big.v2.0 {
        Some(h) => {
            for r in 0..nz {
                for c in 0..nz {
                    let (sr, sc) = (slot[r], slot[c]);
                    hess[r * nz + c] = if sr == usize::MAX || sc == usize::MAX {
                        0.0
                    } else {
                        h[(sr, sc)]
                    };
                }
            }
        }
        None => hess[..nz * nz].fill(0.0),
    }
    Ok(())
}

/// The fast pass: as [`hessian_n`] on the packed symmetric [`sym2::Dual2Sym`] (width `N`,
/// `P = N(N+1)/2`), with only the active inputs seeded.
#[allow(clippy::too_many_arguments)]
fn hessian_sym_n<M: PhaseModel + ?Sized, const N: usize, const P: usize>(
    m: &M,
    active: InputMask,
    z: &[f64],
    duration: f64,
    w_f: &[f64],
    w_l: f64,
    w_p: &[f64],
    phi_t: &mut f64,
    grad_phi_t: &mut [f64],
    hess: &mut [f64],
) -> Result<(), ModelError> {
    use sym2::Dual2Sym;
    let d = m.dims();
    let nz = d.nz();
    let nout = d.nout();
    let zero = Dual2Sym::<N, P>::cst(0.0);
    let slot = seed_slots(active, nz);
    let mut zs = [zero; MAX_POINT_INPUTS];
    for ((zd, &zi), &sl) in zs.iter_mut().zip(z).zip(&slot).take(nz) {
        *zd = if sl != usize::MAX {
            Dual2Sym::variable(zi, sl)
        } else {
            Dual2Sym::cst(zi)
        };
    }
    let mut o = [zero; 3 * MAX_POINT_INPUTS];
    if nout > o.len() {
        return Err(ModelError::TooManyInputs(nout));
    }
    eval_split(m, d, &zs[..nz], &mut o[..nout])?;
    let (pt, big) = weighted_outputs(d, &o[..nout], duration, w_f, w_l, w_p);
    *phi_t = pt.re;
    for (v, &s) in grad_phi_t.iter_mut().zip(&slot).take(nz) {
        *v = if s == usize::MAX { 0.0 } else { pt.g[s] };
    }
    for r in 0..nz {
        for c in 0..nz {
            let (sr, sc) = (slot[r], slot[c]);
            hess[r * nz + c] = if sr == usize::MAX || sc == usize::MAX {
                0.0
            } else {
                big.hess(sr, sc)
            };
        }
    }
    Ok(())
}

/// Calls `$f::<_, W>` with the smallest instantiated width `W ≥ $nz`.
macro_rules! by_width {
    ($nz:expr, $f:ident, $($a:expr),*) => {
        match $nz {
            0..=4 => $f::<_, 4>($($a),*),
            5..=8 => $f::<_, 8>($($a),*),
            9..=10 => $f::<_, 10>($($a),*),
            11..=MAX_POINT_INPUTS => $f::<_, MAX_POINT_INPUTS>($($a),*),
            n => Err(ModelError::TooManyInputs(n)),
        }
    };
}

/// Calls `$f::<_, W, W(W+1)/2>` with the smallest instantiated width `W ≥ $n`.
macro_rules! by_width_sym {
    ($n:expr, $f:ident, $($a:expr),*) => {
        match $n {
            0..=4 => $f::<_, 4, 10>($($a),*),
            5..=8 => $f::<_, 8, 36>($($a),*),
            9..=10 => $f::<_, 10, 55>($($a),*),
            11..=MAX_POINT_INPUTS => $f::<_, MAX_POINT_INPUTS, 136>($($a),*),
            n => Err(ModelError::TooManyInputs(n)),
        }
    };
}

impl<M: PhaseModel> PointFunctions for M {
    fn dims(&self) -> Dims {
        PhaseModel::dims(self)
    }
    fn state_names(&self) -> Vec<String> {
        PhaseModel::state_names(self)
    }
    fn control_names(&self) -> Vec<String> {
        PhaseModel::control_names(self)
    }
    fn path_names(&self) -> Vec<String> {
        PhaseModel::path_names(self)
    }
    fn constant_states(&self) -> Vec<bool> {
        PhaseModel::constant_states(self)
    }
    fn values(&self, z: &[f64], out: &mut [f64]) -> Result<(), ModelError> {
        let d = PhaseModel::dims(self);
        eval_split(self, d, z, out)?;
        check_finite(out, "value", z[d.nz() - 1])
    }
    fn jacobian(&self, z: &[f64], out: &mut [f64], jac: &mut [f64]) -> Result<(), ModelError> {
        let d = PhaseModel::dims(self);
        by_width!(d.nz(), jacobian_n, self, z, out, jac)?;
        let t = z[d.nz() - 1];
        check_finite(out, "value", t)?;
        check_finite(&jac[..d.nout() * d.nz()], "Jacobian", t)
    }
    fn jacobian_tape(&self, z: &[f64], out: &mut [f64], jac: &mut [f64]) -> Result<(), ModelError> {
        let d = PhaseModel::dims(self);
        crate::tape::jacobian(self, z, out, jac)?;
        let t = z[d.nz() - 1];
        check_finite(out, "value", t)?;
        check_finite(&jac[..d.nout() * d.nz()], "Jacobian", t)
    }
    fn hessian_active_tape(
        &self,
        active: InputMask,
        z: &[f64],
        duration: f64,
        w_f: &[f64],
        w_l: f64,
        w_p: &[f64],
        phi_t: &mut f64,
        grad_phi_t: &mut [f64],
        hess: &mut [f64],
    ) -> Result<(), ModelError> {
        let nz = PhaseModel::dims(self).nz();
        crate::tape::hessian_active(
            self, active, z, duration, w_f, w_l, w_p, phi_t, grad_phi_t, hess,
        )?;
        check_finite(&hess[..nz * nz], "Hessian", z[nz - 1])
    }
    fn structure(&self, z: &[f64]) -> Result<crate::tape::PointStructure, ModelError> {
        crate::tape::structure(self, z)
    }
    fn hessian(
        &self,
        z: &[f64],
        duration: f64,
        w_f: &[f64],
        w_l: f64,
        w_p: &[f64],
        phi_t: &mut f64,
        grad_phi_t: &mut [f64],
        hess: &mut [f64],
    ) -> Result<(), ModelError> {
        let nz = PhaseModel::dims(self).nz();
        if nz > MAX_POINT_INPUTS {
            return Err(ModelError::TooManyInputs(nz));
        }
        // The reference pass (tests, derivative checks): one width only, to keep the number
        // of instantiations of the model (and the build time) down.
        hessian_n::<_, MAX_POINT_INPUTS>(
            self,
            InputMask::all(nz),
            z,
            duration,
            w_f,
            w_l,
            w_p,
            phi_t,
            grad_phi_t,
            hess,
        )?;
        check_finite(&hess[..nz * nz], "Hessian", z[nz - 1])
    }
    fn hessian_active(
        &self,
        active: InputMask,
        z: &[f64],
        duration: f64,
        w_f: &[f64],
        w_l: f64,
        w_p: &[f64],
        phi_t: &mut f64,
        grad_phi_t: &mut [f64],
        hess: &mut [f64],
    ) -> Result<(), ModelError> {
        let nz = PhaseModel::dims(self).nz();
        if nz > MAX_POINT_INPUTS {
            return Err(ModelError::TooManyInputs(nz));
        }
        // Only inputs of this point can be active.
        let active = InputMask(active.0 & InputMask::all(nz).0);
        by_width_sym!(
            active.count(),
            hessian_sym_n,
            self,
            active,
            z,
            duration,
            w_f,
            w_l,
            w_p,
            phi_t,
            grad_phi_t,
            hess
        )?;
        check_finite(&hess[..nz * nz], "Hessian", z[nz - 1])
    }
}

/// A second-order forward dual number with a packed symmetric Hessian part, the scalar of
/// the fast per-point Hessian pass ([`PointFunctions::hessian_active`]).
///
/// num-dual's `Dual2SVec64<N>` stores the full `N × N` second-derivative matrix behind an
/// `Option` and builds every product rule from several nalgebra temporaries (outer products,
/// scaled copies, sums); profiling the shuttle model showed a fifth of the time in `memmove`
/// of those ~900-byte values and most of the rest in the matrix temporaries. This type
/// stores only the lower triangle (`P = N(N+1)/2` entries, row-major: entry `(i, j)`, `i ≥ j`,
/// at `i(i+1)/2 + j`) in plain arrays and applies each rule in one fused loop. A flag marks
/// constants (all derivatives zero) so operations with them cost only a scaling. The rules
/// are the usual second-order ones, for `y = φ(x)`: `∇y = φ'∇x`,
/// `∇²y = φ'∇²x + φ''∇x∇xᵀ`; for `a·b`: `∇²(ab) = a∇²b + b∇²a + ∇a∇bᵀ + ∇b∇aᵀ`
/// (num-dual's `impl_derivatives` and `Dual2Vec` give the same formulas; this is a
/// re-implementation for storage and speed, the results agree to round-off — see the tests).
///
/// Written by hand because num-dual has no symmetric-storage second-order type and its
/// macros are tied to its `Derivative` (nalgebra matrix) fields.
pub mod sym2 {
    use num_dual::{DualNum, DualStruct, Mappable};
    use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};
    use std::fmt;
    use std::iter::{Product, Sum};
    use std::ops::{
        Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
    };

    /// Value, gradient (`N`) and packed lower-triangular Hessian (`P = N(N+1)/2`).
    #[derive(Clone, Copy, Debug)]
    pub struct Dual2Sym<const N: usize, const P: usize> {
        /// Value.
        pub re: f64,
        /// False for a constant: then `g` and `h` are all zero (an invariant every operation
        /// keeps), and operations with it take the cheap path.
        pub active: bool,
        /// Gradient.
        pub g: [f64; N],
        /// Lower triangle of the Hessian, row-major.
        pub h: [f64; P],
    }

    impl<const N: usize, const P: usize> Dual2Sym<N, P> {
        /// A constant.
        #[inline]
        pub const fn cst(re: f64) -> Self {
            Self {
                re,
                active: false,
                g: [0.0; N],
                h: [0.0; P],
            }
        }
        /// The independent variable number `i` (gradient `e_i`) with value `re`.
        #[inline]
        pub fn variable(re: f64, i: usize) -> Self {
            let mut s = Self::cst(re);
            if i < N {
                s.g[i] = 1.0;
                s.active = true;
            }
            s
        }
        /// Hessian entry `(i, j)` (either order).
        #[inline]
        pub fn hess(&self, i: usize, j: usize) -> f64 {
            let (a, b) = if i >= j { (i, j) } else { (j, i) };
            self.h[a * (a + 1) / 2 + b]
        }
        /// `φ(self)` from `φ, φ', φ''` at the value.
        #[inline]
        fn chain(&self, f0: f64, f1: f64, f2: f64) -> Self {
            if !self.active {
                return Self::cst(f0);
            }
            let mut r = Self {
                re: f0,
                active: true,
                g: [0.0; N],
                h: [0.0; P],
            };
            // Same order of operations as num-dual's `Dual2Vec::chain_rule`.
            let mut p = 0;
            for i in 0..N {
                r.g[i] = self.g[i] * f1;
                for j in 0..=i {
                    r.h[p] = self.h[p] * f1 + self.g[i] * self.g[j] * f2;
                    p += 1;
                }
            }
            r
        }
        #[inline]
        fn scaled(mut self, f: f64) -> Self {
            self.re *= f;
            if self.active {
                for v in &mut self.g {
                    *v *= f;
                }
                for v in &mut self.h {
                    *v *= f;
                }
            }
            self
        }
        /// Derivative parts scaled by `f`, value `re`.
        #[inline]
        fn with_re_scaled(self, re: f64, f: f64) -> Self {
            let mut s = self.scaled(f);
            s.re = re;
            s
        }
        #[inline]
        fn add_impl(mut self, o: &Self) -> Self {
            self.re += o.re;
            if o.active {
                if self.active {
                    for (a, b) in self.g.iter_mut().zip(&o.g) {
                        *a += b;
                    }
                    for (a, b) in self.h.iter_mut().zip(&o.h) {
                        *a += b;
                    }
                } else {
                    self.g = o.g;
                    self.h = o.h;
                    self.active = true;
                }
            }
            self
        }
        #[inline]
        fn neg_impl(mut self) -> Self {
            self.re = -self.re;
            if self.active {
                for v in &mut self.g {
                    *v = -*v;
                }
                for v in &mut self.h {
                    *v = -*v;
                }
            }
            self
        }
        #[inline]
        fn sub_impl(mut self, o: &Self) -> Self {
            self.re -= o.re;
            if o.active {
                if self.active {
                    for (a, b) in self.g.iter_mut().zip(&o.g) {
                        *a -= b;
                    }
                    for (a, b) in self.h.iter_mut().zip(&o.h) {
                        *a -= b;
                    }
                } else {
                    for (a, b) in self.g.iter_mut().zip(&o.g) {
                        *a = -b;
                    }
                    for (a, b) in self.h.iter_mut().zip(&o.h) {
                        *a = -b;
                    }
                    self.active = true;
                }
            }
            self
        }
        #[inline]
        fn mul_impl(&self, o: &Self) -> Self {
            match (self.active, o.active) {
                (false, false) => Self::cst(self.re * o.re),
                (false, true) => o.scaled(self.re),
                (true, false) => self.scaled(o.re),
                (true, true) => {
                    let (a, b) = (self.re, o.re);
                    let mut r = Self {
                        re: a * b,
                        active: true,
                        g: [0.0; N],
                        h: [0.0; P],
                    };
                    let mut p = 0;
                    for i in 0..N {
                        r.g[i] = o.g[i] * a + self.g[i] * b;
                        let (sgi, ogi) = (self.g[i], o.g[i]);
                        for j in 0..=i {
                            // num-dual's order: o∇²·a + ∇a∇bᵀ + ∇b∇aᵀ + s∇²·b.
                            r.h[p] = o.h[p] * a + sgi * o.g[j] + ogi * self.g[j] + self.h[p] * b;
                            p += 1;
                        }
                    }
                    r
                }
            }
        }
        /// Quotient rule in num-dual's form (`Dual2Vec`'s `Div`), not `a · (1/b)`: near
        /// `b → 0` (e.g. `atan2(v_e, v_n)` at a heading of exactly 90°) the latter loses all
        /// digits to cancellation between `a ∇²(1/b)` and the cross terms.
        #[inline]
        fn div_impl(&self, o: &Self) -> Self {
            if !o.active {
                return self.with_re_scaled(self.re / o.re, o.re.recip());
            }
            let (a, b) = (self.re, o.re);
            let inv = b.recip();
            let inv2 = inv * inv;
            let c2 = 2.0 * a * inv2 * inv;
            let mut r = Self {
                re: a * inv,
                active: true,
                g: [0.0; N],
                h: [0.0; P],
            };
            let mut p = 0;
            for i in 0..N {
                r.g[i] = (self.g[i] * b - o.g[i] * a) * inv2;
                let (sgi, ogi) = (self.g[i], o.g[i]);
                for j in 0..=i {
                    r.h[p] = self.h[p] * inv - (o.h[p] * a + sgi * o.g[j] + ogi * self.g[j]) * inv2
                        + ogi * o.g[j] * c2;
                    p += 1;
                }
            }
            r
        }
        #[inline]
        fn recip_impl(&self) -> Self {
            let f0 = self.re.recip();
            let f1 = -f0 * f0;
            self.chain(f0, f1, -2.0 * f1 * f0)
        }
    }

    macro_rules! binop {
        ($trt:ident, $m:ident, $imp:ident, $atrt:ident, $am:ident) => {
            impl<const N: usize, const P: usize> $trt for Dual2Sym<N, P> {
                type Output = Self;
                #[inline]
                fn $m(self, o: Self) -> Self {
                    self.$imp(&o)
                }
            }
            impl<'r, const N: usize, const P: usize> $trt<&'r Dual2Sym<N, P>> for Dual2Sym<N, P> {
                type Output = Self;
                #[inline]
                fn $m(self, o: &Self) -> Self {
                    self.$imp(o)
                }
            }
            impl<const N: usize, const P: usize> $atrt for Dual2Sym<N, P> {
                #[inline]
                fn $am(&mut self, o: Self) {
                    *self = self.$imp(&o);
                }
            }
        };
    }
    binop!(Add, add, add_impl, AddAssign, add_assign);
    binop!(Sub, sub, sub_impl, SubAssign, sub_assign);
    binop!(Mul, mul, mul_impl, MulAssign, mul_assign);
    binop!(Div, div, div_impl, DivAssign, div_assign);
    binop!(Rem, rem, rem_impl, RemAssign, rem_assign);

    impl<const N: usize, const P: usize> Dual2Sym<N, P> {
        /// `a − trunc(a/b)·b` (the derivative of `%` where it is smooth).
        #[inline]
        fn rem_impl(&self, o: &Self) -> Self {
            let q = (self.re / o.re).trunc();
            let mut r = self.sub_impl(&o.scaled(q));
            r.re = self.re % o.re;
            r
        }
    }

    impl<const N: usize, const P: usize> Add<f64> for Dual2Sym<N, P> {
        type Output = Self;
        #[inline]
        fn add(mut self, o: f64) -> Self {
            self.re += o;
            self
        }
    }
    impl<const N: usize, const P: usize> Sub<f64> for Dual2Sym<N, P> {
        type Output = Self;
        #[inline]
        fn sub(mut self, o: f64) -> Self {
            self.re -= o;
            self
        }
    }
    impl<const N: usize, const P: usize> Mul<f64> for Dual2Sym<N, P> {
        type Output = Self;
        #[inline]
        fn mul(self, o: f64) -> Self {
            self.scaled(o)
        }
    }
    impl<const N: usize, const P: usize> Div<f64> for Dual2Sym<N, P> {
        type Output = Self;
        #[inline]
        fn div(self, o: f64) -> Self {
            self.with_re_scaled(self.re / o, o.recip())
        }
    }
    impl<const N: usize, const P: usize> Rem<f64> for Dual2Sym<N, P> {
        type Output = Self;
        #[inline]
        fn rem(self, o: f64) -> Self {
            self.rem_impl(&Self::cst(o))
        }
    }
    impl<const N: usize, const P: usize> AddAssign<f64> for Dual2Sym<N, P> {
        #[inline]
        fn add_assign(&mut self, o: f64) {
            self.re += o;
        }
    }
    impl<const N: usize, const P: usize> SubAssign<f64> for Dual2Sym<N, P> {
        #[inline]
        fn sub_assign(&mut self, o: f64) {
            self.re -= o;
        }
    }
    impl<const N: usize, const P: usize> MulAssign<f64> for Dual2Sym<N, P> {
        #[inline]
        fn mul_assign(&mut self, o: f64) {
            *self = self.scaled(o);
        }
    }
    impl<const N: usize, const P: usize> DivAssign<f64> for Dual2Sym<N, P> {
        #[inline]
        fn div_assign(&mut self, o: f64) {
            *self = *self / o;
        }
    }
    impl<const N: usize, const P: usize> RemAssign<f64> for Dual2Sym<N, P> {
        #[inline]
        fn rem_assign(&mut self, o: f64) {
            *self = *self % o;
        }
    }
    impl<const N: usize, const P: usize> Neg for Dual2Sym<N, P> {
        type Output = Self;
        #[inline]
        fn neg(self) -> Self {
            self.neg_impl()
        }
    }

    impl<const N: usize, const P: usize> From<f64> for Dual2Sym<N, P> {
        #[inline]
        fn from(v: f64) -> Self {
            Self::cst(v)
        }
    }
    impl<const N: usize, const P: usize> Zero for Dual2Sym<N, P> {
        #[inline]
        fn zero() -> Self {
            Self::cst(0.0)
        }
        #[inline]
        fn is_zero(&self) -> bool {
            self.re.is_zero()
        }
    }
    impl<const N: usize, const P: usize> One for Dual2Sym<N, P> {
        #[inline]
        fn one() -> Self {
            Self::cst(1.0)
        }
    }
    impl<const N: usize, const P: usize> Num for Dual2Sym<N, P> {
        type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
        fn from_str_radix(s: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
            f64::from_str_radix(s, radix).map(Self::cst)
        }
    }
    impl<const N: usize, const P: usize> Signed for Dual2Sym<N, P> {
        #[inline]
        fn abs(&self) -> Self {
            if self.re.is_sign_positive() {
                *self
            } else {
                -*self
            }
        }
        #[inline]
        fn abs_sub(&self, other: &Self) -> Self {
            if self.re > other.re {
                *self - *other
            } else {
                Self::zero()
            }
        }
        #[inline]
        fn signum(&self) -> Self {
            // As num-dual's: +0.0 counts as positive.
            Self::cst(if self.re.is_sign_positive() {
                1.0
            } else if self.re == 0.0 {
                0.0
            } else {
                -1.0
            })
        }
        #[inline]
        fn is_positive(&self) -> bool {
            self.re.is_sign_positive()
        }
        #[inline]
        fn is_negative(&self) -> bool {
            self.re.is_sign_negative()
        }
    }
    impl<const N: usize, const P: usize> Inv for Dual2Sym<N, P> {
        type Output = Self;
        #[inline]
        fn inv(self) -> Self {
            self.recip_impl()
        }
    }
    impl<const N: usize, const P: usize> Sum for Dual2Sym<N, P> {
        fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
            iter.fold(Self::zero(), |a, b| a + b)
        }
    }
    impl<const N: usize, const P: usize> Product for Dual2Sym<N, P> {
        fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
            iter.fold(Self::one(), |a, b| a * b)
        }
    }
    impl<const N: usize, const P: usize> FromPrimitive for Dual2Sym<N, P> {
        fn from_i64(n: i64) -> Option<Self> {
            f64::from_i64(n).map(Self::cst)
        }
        fn from_u64(n: u64) -> Option<Self> {
            f64::from_u64(n).map(Self::cst)
        }
        fn from_f64(n: f64) -> Option<Self> {
            Some(Self::cst(n))
        }
    }
    impl<const N: usize, const P: usize> DualStruct for Dual2Sym<N, P> {
        type Real = f64;
        type Inner = f64;
        #[inline]
        fn re(&self) -> f64 {
            self.re
        }
        #[inline]
        fn from_inner(inner: &f64) -> Self {
            Self::cst(*inner)
        }
    }
    impl<const N: usize, const P: usize> Mappable<Self> for Dual2Sym<N, P> {
        type Output<O> = O;
        fn map_dual<M: Fn(Self) -> O, O>(self, f: M) -> O {
            f(self)
        }
    }
    impl<const N: usize, const P: usize> fmt::Display for Dual2Sym<N, P> {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            write!(f, "{} + {:?}ε", self.re, self.g)
        }
    }
    /// Comparisons use the value only (as num-dual's types): the code takes the same
    /// branches as on `f64`.
    impl<const N: usize, const P: usize> PartialEq for Dual2Sym<N, P> {
        fn eq(&self, o: &Self) -> bool {
            self.re == o.re
        }
    }
    impl<const N: usize, const P: usize> PartialOrd for Dual2Sym<N, P> {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            self.re.partial_cmp(&o.re)
        }
    }
    impl<const N: usize, const P: usize> PartialEq<f64> for Dual2Sym<N, P> {
        fn eq(&self, o: &f64) -> bool {
            self.re == *o
        }
    }
    impl<const N: usize, const P: usize> PartialOrd<f64> for Dual2Sym<N, P> {
        fn partial_cmp(&self, o: &f64) -> Option<std::cmp::Ordering> {
            self.re.partial_cmp(o)
        }
    }

    impl<const N: usize, const P: usize> DualNum for Dual2Sym<N, P> {
        type Primitive = f64;
        const NDERIV: usize = 2;
        type InnerDual = f64;
        #[inline]
        fn from_re(re: f64) -> Self {
            Self::cst(re)
        }
        #[inline]
        fn scale(self, factor: &f64) -> Self {
            self.scaled(*factor)
        }
        #[inline]
        fn recip(&self) -> Self {
            self.recip_impl()
        }
        #[inline]
        fn powi(&self, n: i32) -> Self {
            match n {
                0 => Self::one(),
                1 => *self,
                2 => self.mul_impl(self),
                _ => {
                    let x = self.re;
                    let p3 = x.powi(n - 3);
                    let nf = f64::from(n);
                    self.chain(p3 * x * x * x, p3 * x * x * nf, p3 * x * nf * (nf - 1.0))
                }
            }
        }
        #[inline]
        fn powf(&self, n: f64) -> Self {
            if n == 0.0 {
                Self::one()
            } else if n == 1.0 {
                *self
            } else if (n - 2.0).abs() < f64::EPSILON {
                self.mul_impl(self)
            } else {
                let x = self.re;
                let p3 = x.powf(n - 3.0);
                self.chain(p3 * x * x * x, p3 * x * x * n, p3 * x * n * (n - 1.0))
            }
        }
        #[inline]
        fn sqrt(&self) -> Self {
            let rec = self.re.recip();
            let f0 = self.re.sqrt();
            let f1 = f0 * rec * 0.5;
            self.chain(f0, f1, -f1 * rec * 0.5)
        }
        #[inline]
        fn cbrt(&self) -> Self {
            let rec = self.re.recip();
            let f0 = self.re.cbrt();
            let f1 = f0 * rec / 3.0;
            self.chain(f0, f1, f1 * rec * (1.0 / 3.0 - 1.0))
        }
        #[inline]
        fn exp(&self) -> Self {
            let f = self.re.exp();
            self.chain(f, f, f)
        }
        #[inline]
        fn exp2(&self) -> Self {
            let l = std::f64::consts::LN_2;
            let f0 = self.re.exp2();
            self.chain(f0, f0 * l, f0 * l * l)
        }
        #[inline]
        fn exp_m1(&self) -> Self {
            let e = self.re.exp();
            self.chain(self.re.exp_m1(), e, e)
        }
        #[inline]
        fn ln(&self) -> Self {
            let rec = self.re.recip();
            self.chain(self.re.ln(), rec, -rec * rec)
        }
        #[inline]
        fn log(&self, base: f64) -> Self {
            let rec = self.re.recip();
            let f1 = rec / base.ln();
            self.chain(self.re.log(base), f1, -f1 * rec)
        }
        #[inline]
        fn log2(&self) -> Self {
            let rec = self.re.recip();
            let f1 = rec / std::f64::consts::LN_2;
            self.chain(self.re.log2(), f1, -f1 * rec)
        }
        #[inline]
        fn log10(&self) -> Self {
            let rec = self.re.recip();
            let f1 = rec / std::f64::consts::LN_10;
            self.chain(self.re.log10(), f1, -f1 * rec)
        }
        #[inline]
        fn ln_1p(&self) -> Self {
            let rec = (self.re + 1.0).recip();
            self.chain(self.re.ln_1p(), rec, -rec * rec)
        }
        #[inline]
        fn sin(&self) -> Self {
            let (s, c) = self.re.sin_cos();
            self.chain(s, c, -s)
        }
        #[inline]
        fn cos(&self) -> Self {
            let (s, c) = self.re.sin_cos();
            self.chain(c, -s, -c)
        }
        #[inline]
        fn tan(&self) -> Self {
            let (s, c) = self.sin_cos();
            s / c
        }
        #[inline]
        fn sin_cos(&self) -> (Self, Self) {
            let (s, c) = self.re.sin_cos();
            (self.chain(s, c, -s), self.chain(c, -s, -c))
        }
        #[inline]
        fn asin(&self) -> Self {
            let x = self.re;
            let rec = (1.0 - x * x).recip();
            let f1 = rec.sqrt();
            self.chain(x.asin(), f1, x * f1 * rec)
        }
        #[inline]
        fn acos(&self) -> Self {
            let x = self.re;
            let rec = (1.0 - x * x).recip();
            let f1 = -rec.sqrt();
            self.chain(x.acos(), f1, x * f1 * rec)
        }
        #[inline]
        fn atan(&self) -> Self {
            let x = self.re;
            let rec = (1.0 + x * x).recip();
            self.chain(x.atan(), rec, -x * rec * rec * 2.0)
        }
        #[inline]
        fn atan2(&self, other: Self) -> Self {
            // As num-dual: the derivatives of atan(y/x) equal those of atan2(y, x).
            let mut r = self.div_impl(&other).atan();
            r.re = self.re.atan2(other.re);
            r
        }
        #[inline]
        fn sinh(&self) -> Self {
            let (s, c) = (self.re.sinh(), self.re.cosh());
            self.chain(s, c, s)
        }
        #[inline]
        fn cosh(&self) -> Self {
            let (s, c) = (self.re.sinh(), self.re.cosh());
            self.chain(c, s, c)
        }
        #[inline]
        fn tanh(&self) -> Self {
            self.sinh() / self.cosh()
        }
        #[inline]
        fn asinh(&self) -> Self {
            let x = self.re;
            let rec = (1.0 + x * x).recip();
            let f1 = rec.sqrt();
            self.chain(x.asinh(), f1, -x * f1 * rec)
        }
        #[inline]
        fn acosh(&self) -> Self {
            let x = self.re;
            let rec = (x * x - 1.0).recip();
            let f1 = rec.sqrt();
            self.chain(x.acosh(), f1, -x * f1 * rec)
        }
        #[inline]
        fn atanh(&self) -> Self {
            let x = self.re;
            let rec = (1.0 - x * x).recip();
            self.chain(x.atanh(), rec, 2.0 * x * rec * rec)
        }
        fn sph_j0(&self) -> Self {
            if self.re.abs() < f64::EPSILON {
                Self::one() - *self * *self / 6.0
            } else {
                self.sin() / *self
            }
        }
        fn sph_j1(&self) -> Self {
            if self.re.abs() < f64::EPSILON {
                *self / 3.0
            } else {
                let (s, c) = self.sin_cos();
                (s - *self * c) / (*self * *self)
            }
        }
        fn sph_j2(&self) -> Self {
            if self.re.abs() < f64::EPSILON {
                *self * *self / 15.0
            } else {
                let (s, c) = self.sin_cos();
                let s2 = *self * *self;
                ((s - *self * c) * 3.0 - s2 * s) / (s2 * *self)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::sym2::Dual2Sym;
    use lvsim::math::Scalar;
    use num_dual::{Dual2SVec64, DualNum};

    /// Agreement of the packed type with num-dual's Dual2SVec64: the same rules in a
    /// different order of floating-point operations, so round-off only.
    const REL_TOL: f64 = 1e-13;

    /// Exercises every rule the models use (and the rarer ones) on three variables.
    fn f<S: Scalar>(x: &[S; 3]) -> [S; 6] {
        let [a, b, c] = *x;
        let two = S::c(2.0);
        [
            a * b - c / a + (b - a) * S::c(0.5) + two,
            a.sin() * b.cos() + c.sin_cos().0 * a.tan() - b.atan2(c) + (a / c).atan2(-b),
            (a * a + b * b + c * c).sqrt() + a.exp() * b.ln() - c.powi(3) + a.powi(-2),
            b.powf(1.7) + c.cbrt() + a.asin() + (a * 0.5).acos() + b.sinh() * c.cosh(),
            (a * b).tanh() + (b + 1.0).asinh() + (c + 2.0).acosh() + (a * 0.3).atanh(),
            a.recip() * b.exp2() + c.log10() + b.log2() + c.log(3.0) + a.ln_1p() + b.exp_m1()
                - (a - c).abs() * c.signum()
                + (a * b * c) / 4.0
                - S::c(1.0) / (b * c),
        ]
    }

    #[test]
    fn dual2sym_matches_num_dual_dual2() {
        for x in [[0.3, 1.4, 2.2], [-0.6, 0.8, 1.1], [0.9, 2.5, 0.4]] {
            let xr: [Dual2SVec64<3>; 3] =
                std::array::from_fn(|i| Dual2SVec64::from_re(x[i]).derivative(i));
            let xs: [Dual2Sym<3, 6>; 3] = std::array::from_fn(|i| Dual2Sym::variable(x[i], i));
            for (r, s) in f(&xr).iter().zip(f(&xs).iter()) {
                let g = r.v1.0.expect("gradient");
                let h = r.v2.0.expect("Hessian");
                let close = |a: f64, b: f64| (a - b).abs() <= REL_TOL * b.abs().max(1.0);
                assert!(close(s.re, r.re), "value {} vs {}", s.re, r.re);
                for i in 0..3 {
                    assert!(close(s.g[i], g[i]), "gradient {i}: {} vs {}", s.g[i], g[i]);
                    for j in 0..3 {
                        assert!(
                            close(s.hess(i, j), h[(i, j)]),
                            "H({i},{j}): {} vs {}",
                            s.hess(i, j),
                            h[(i, j)]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn dual2sym_constants_stay_constant() {
        let c = Dual2Sym::<2, 3>::from_re(1.5);
        let x = Dual2Sym::<2, 3>::variable(0.5, 1);
        let y = (c * c).sin() + c / 3.0 - c;
        assert!(!y.active && y.g == [0.0; 2] && y.h == [0.0; 3]);
        let z = c * x * x;
        assert!(z.active);
        assert_eq!(z.g, [0.0, 1.5]);
        assert_eq!(z.h, [0.0, 0.0, 3.0]);
    }
}
