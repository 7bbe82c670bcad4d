//! Point functions of a phase: the dynamics, path constraints and Lagrange integrand at one
//! collocation point, and their exact first and second derivatives.
//!
//! A [`PhaseModel`] is written once, generic over the scalar ([`lvsim::math::Scalar`]); this
//! module evaluates it on `f64` for values, on forward dual vectors ([`DualSVec64`]) for the
//! Jacobian and on second-order duals for the Hessian of a weighted sum of its outputs: the
//! reference [`PointFunctions::hessian`] on num-dual's [`Dual2SVec64`] over all inputs, the
//! fast [`PointFunctions::hessian_active`] (used by the transcription) by forward-over-reverse
//! sweeps of a recording of the model's operations ([`crate::tape`]; 3.4× faster than the
//! packed second-order dual type it replaced, 7.6 against 26 µs per shuttle point) over the
//! active inputs only. The inputs of one point are `z = [x (n_x), u (n_u), t]`, so one
//! evaluation gives a dense per-point block; the transcription places these blocks into the
//! sparse NLP structures. No finite differences anywhere.
//!
//! The dual types have a compile-time width; models are instantiated for a few widths
//! (4, 8, 10 and [`MAX_POINT_INPUTS`] = 16) and the smallest that fits `n_x + n_u + 1` (the
//! Jacobian) is used, the unused seed slots staying zero; the reference Hessian uses width 16
//! only. Every width is one more compilation of the whole vehicle model at opt-level 2, so the
//! list is kept short (with seven widths per pass the test build took over 8 minutes on the
//! CI machine); the tape records the model once on its own scalar, whatever the width (only
//! its sweeps are instantiated per width).
//!
//! **Inert inputs.** The cost of a second-order pass grows with the square of the seeded
//! width, and many inputs do not influence the outputs at all (the propellant state of a
//! phase without a burning tank, time without a time-dependent environment or thrust law).
//! Forward duals give *exact* zeros for structural independence, so an input whose Jacobian
//! column is exactly zero is inert at that point. [`InputMask`] records the inputs seen to be
//! active ([`InputMask::from_jacobian`], united over many points by the transcription);
//! [`PointFunctions::hessian_active`] seeds only those, so the tangent width shrinks to the
//! number of active inputs, and the rows and columns of the inert ones are set to zero. A
//! column that is zero at one point by accident (not structurally) would make this wrong,
//! so the mask must be built over several points and the caller must keep checking the
//! excluded columns of every Jacobian it evaluates ([`InputMask::widen_from_jacobian`]) —
//! the transcription does both and widens the mask (back to the full pass) as soon as an
//! excluded column is non-zero. With the full mask the result equals the reference
//! [`PointFunctions::hessian`] to round-off relative to the block (`tests/val_tape.rs`,
//! `tests/hessian_active.rs`).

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
    /// of forward dual vectors: the same result to round-off. The transcription's Jacobian:
    /// per point 8.9 µs against the duals' 19.0 µs on the Delta III model, 4.3 against 4.0 µs
    /// on the shuttle's (`cargo bench -p lvsim-trajopt --bench point`).
    fn jacobian_tape(&self, z: &[f64], out: &mut [f64], jac: &mut [f64]) -> Result<(), ModelError>;
    /// Structural sparsity at `z` (see [`crate::tape::PointStructure`]): the inputs each
    /// output depends on and the Hessian entries that can be non-zero, for the branches the
    /// model takes at `z`.
    fn structure(&self, z: &[f64]) -> Result<crate::tape::PointStructure, ModelError>;
    /// As [`PointFunctions::jacobian_tape`], keeping the recording for
    /// [`PointFunctions::hessian_from_tape`] at the same `z`.
    fn jacobian_tape_keep(
        &self,
        z: &[f64],
        out: &mut [f64],
        jac: &mut [f64],
        keep: &mut crate::tape::PointTape,
    ) -> Result<(), ModelError>;
    /// As [`PointFunctions::hessian_active`] at the `z` the kept `tape` was recorded at
    /// (the sweeps only). `z` is passed for the error report.
    #[allow(clippy::too_many_arguments)]
    fn hessian_from_tape(
        &self,
        tape: &crate::tape::PointTape,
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
    fn structure(&self, z: &[f64]) -> Result<crate::tape::PointStructure, ModelError> {
        crate::tape::structure(self, z)
    }
    fn jacobian_tape_keep(
        &self,
        z: &[f64],
        out: &mut [f64],
        jac: &mut [f64],
        keep: &mut crate::tape::PointTape,
    ) -> Result<(), ModelError> {
        let d = PhaseModel::dims(self);
        crate::tape::jacobian_keep(self, z, out, jac, keep)?;
        let t = z[d.nz() - 1];
        check_finite(out, "value", t)?;
        check_finite(&jac[..d.nout() * d.nz()], "Jacobian", t)
    }
    fn hessian_from_tape(
        &self,
        tape: &crate::tape::PointTape,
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
        let d = PhaseModel::dims(self);
        let nz = d.nz();
        crate::tape::hessian_from_tape(
            tape, d, active, duration, w_f, w_l, w_p, phi_t, grad_phi_t, hess,
        )?;
        check_finite(&hess[..nz * nz], "Hessian", z[nz - 1])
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
        crate::tape::hessian_active(
            self, active, z, duration, w_f, w_l, w_p, phi_t, grad_phi_t, hess,
        )?;
        check_finite(&hess[..nz * nz], "Hessian", z[nz - 1])
    }
}
