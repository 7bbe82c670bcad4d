//! A recording scalar (operation tape) for exact first and second derivatives of the point
//! functions: [`crate::model::PointFunctions::hessian_active`] (the transcription's
//! Hessian), the tape Jacobian [`crate::model::PointFunctions::jacobian_tape`] (the same
//! result as the dual-number Jacobian; the transcription's, being 2× faster than the duals on the
//! Delta III model and within 8 % on the shuttle's) and the structural
//! sparsity
//! [`crate::model::PointFunctions::structure`].
//!
//! **Method.** The phase model is evaluated once on [`Ad`], a `Copy` scalar of a value and a
//! node index. Every operation on non-constant arguments appends one node to a thread-local
//! tape: its argument indices, its *local* first partials `φ_a, φ_b` and second partials
//! `φ_aa, φ_ab, φ_bb` evaluated at record time, and a structural flag of which second
//! partials are non-zero by the form of the operation (not by value: `x·y` has only
//! `φ_ab`, `x/y` has `φ_ab` and `φ_bb`, `x + y` none). Constants carry a sentinel index and
//! record nothing, so operations among constants and additions of a constant cost no node
//! (`x + c` keeps the node of `x`). The tape is the computational graph of Griewank &
//! Walther, *Evaluating Derivatives* (2nd ed., SIAM 2008), ch. 2–3, with the elemental
//! partials precomputed; the derivatives are then pure sweeps over it:
//!
//! * **Jacobian** — one forward vector sweep (ch. 3.1, tangent mode): each node's tangent row
//!   `ṫ_k = φ_a ṫ_a + φ_b ṫ_b`, width `n_z`, in one flat buffer. (Reverse sweeps per output,
//!   ch. 3.2, cost the same number of operations for this model, `n_out ≈ n_z`, but access
//!   the buffer with strided writes; the forward sweep was the faster of the two.)
//! * **Hessian** of the weighted sum `Φ = T·(w_fᵀ f + w_l·L) + w_pᵀ path` — forward over
//!   reverse (second-order adjoints, ch. 5.2–5.3, "tangents of adjoints"): the forward sweep
//!   gives the tangents `ṫ` of every node in the directions of the active inputs, then one
//!   reverse sweep carries the scalar adjoint `ā` and its tangent `ȧ` (width = active
//!   inputs): for node `k = φ(a, b)`,
//!   `ā_a += φ_a ā_k`, `ȧ_a += φ_a ȧ_k + ā_k (φ_aa ṫ_a + φ_ab ṫ_b)` (and symmetrically for
//!   `b`). At the inputs `ā` is `∇Φ` and the rows `ȧ_i` are `∇²Φ` (symmetrized). Cost: one
//!   recording plus `O(nodes × active)` — against `O(nodes × active²)` for second-order
//!   forward duals, whose 360-byte values the generic model code also copies around.
//! * **Structure** — dependency bit masks propagated forward (the inputs each node depends
//!   on) give the Jacobian sparsity; the nonlinear-interaction rule (Walther, "Computing
//!   sparse Hessians with automatic differentiation", ACM TOMS 34(1), 2008) — a node reached
//!   backwards from an output adds `dep(a)×dep(a)` if `φ_aa ≢ 0`, `dep(a)×dep(b)` if
//!   `φ_ab ≢ 0`, `dep(b)×dep(b)` if `φ_bb ≢ 0` — gives the Hessian sparsity. Both are
//!   structural for the branches the model takes at that point.
//!
//! **Why hand-written.** The model code is generic over `num-dual`'s `DualNum` (the one
//! `lvsim::math::Scalar` bound of every equation); a tape type only has to implement that
//! trait surface, and the sweeps are ~200 lines. Of the crates checked: `num-dual` is forward
//! mode only; `reverse` and `xad-rs` have their own scalar types and first-order reverse
//! (xad-rs' exact Hessian is a second-order forward jet); `ad_trait` (0.3) does offer
//! forward-over-reverse Hessians, through nested dual types of its own `AD` trait — using it
//! would change the scalar bound of all model code, and neither it nor the others gives the
//! structural sparsity below. The nightly `std::autodiff` (Enzyme) is not available on
//! stable Rust.
//!
//! **Vector instructions.** The two sweeps are fixed-width lane loops; they run through
//! `pulp`'s runtime dispatch, compiled once per instruction set (AVX2 where the CPU has it:
//! 4 `f64` lanes against SSE2's 2), with bitwise the same results (lane-wise IEEE operations,
//! no fused multiply-add). On Betts' shuttle N = 100 this took the whole solve from 2.62 to
//! 2.47 G instructions (cachegrind), Delta III HS 20 from 1.936 to 1.838 G.
//!
//! **Kept recordings.** IPOPT evaluates the constraint Jacobian and then the Hessian of the
//! Lagrangian at each new iterate. `jacobian_keep` records a point straight into a
//! per-point buffer ([`PointTape`], swapped in as the thread's tape, no copy), and
//! `hessian_from_tape` runs the Hessian's sweeps on it when the transcription sees the
//! same variables, bit for bit: one recording per point and iterate instead of two (the
//! recording is about a third of the Hessian pass). The kept tape has every input as an
//! independent variable; the forward sweep seeds only the active ones, and the nodes on the
//! others add exact zeros, so the result equals the Hessian recorded for the active inputs
//! (`tests/val_tape.rs` asserts equality).
//!
//! **Threads.** Each thread has its own tape (with `Transcription::parallel`, rayon evaluates points in parallel) and its own
//! sweep buffers; both keep their allocation between evaluations. A recording truncates the
//! tape back to where it started when it ends (also on an error or a panic of the model), so
//! a point's tape never sees another point's nodes.

use std::cell::RefCell;
use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};

use crate::model::{Dims, InputMask, MAX_POINT_INPUTS, ModelError, PhaseModel};

/// Index of a constant (no node).
const NONE: u32 = u32::MAX;

/// Structural flags of a node: `φ_aa`, `φ_ab`, `φ_bb` may be non-zero.
const NL_AA: u8 = 1;
const NL_AB: u8 = 2;
const NL_BB: u8 = 4;

/// One recorded operation `k = φ(a, b)` (`b = NONE` for a unary one, `a = NONE` for an
/// independent input).
#[derive(Clone, Copy, Debug)]
struct Node {
    a: u32,
    b: u32,
    nl: u8,
    da: f64,
    db: f64,
    daa: f64,
    dab: f64,
    dbb: f64,
}

impl Node {
    const INPUT: Self = Self {
        a: NONE,
        b: NONE,
        nl: 0,
        da: 0.0,
        db: 0.0,
        daa: 0.0,
        dab: 0.0,
        dbb: 0.0,
    };
}

thread_local! {
    static TAPE: RefCell<Vec<Node>> = const { RefCell::new(Vec::new()) };
    static WORK: RefCell<Work> = const { RefCell::new(Work::new()) };
}

#[inline]
fn push(n: Node) -> u32 {
    TAPE.with(|t| {
        let mut t = t.borrow_mut();
        let i = t.len();
        t.push(n);
        // A tape of 2³² nodes is refused before any sweep (`Recording::nodes`).
        i as u32
    })
}

/// The recording scalar: a value and the index of its node on this thread's tape (a
/// sentinel for constants). Comparisons use the value only, as for num-dual's types.
#[derive(Clone, Copy, Debug)]
pub struct Ad {
    v: f64,
    i: u32,
}

impl Ad {
    /// A constant (records nothing).
    #[inline]
    pub const fn cst(v: f64) -> Self {
        Self { v, i: NONE }
    }
    /// The value.
    #[inline]
    pub fn value(&self) -> f64 {
        self.v
    }
    /// True for a constant (no node on the tape).
    #[inline]
    pub fn is_constant(&self) -> bool {
        self.i == NONE
    }
    /// `φ(self)` from `φ, φ', φ''` at the value; `nonlinear`: `φ''` is not identically zero.
    #[inline]
    fn unary(self, f0: f64, f1: f64, f2: f64, nonlinear: bool) -> Self {
        if self.i == NONE {
            return Self::cst(f0);
        }
        let i = push(Node {
            a: self.i,
            b: NONE,
            nl: if nonlinear { NL_AA } else { 0 },
            da: f1,
            db: 0.0,
            daa: f2,
            dab: 0.0,
            dbb: 0.0,
        });
        Self { v: f0, i }
    }
    /// `φ(self, o)` from the value and the local partials; `nl`: structural flags.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn binary(self, o: Self, f0: f64, da: f64, db: f64, d2: [f64; 3], nl: u8) -> Self {
        let [daa, dab, dbb] = d2;
        match (self.i == NONE, o.i == NONE) {
            (true, true) => Self::cst(f0),
            (false, true) => self.unary(f0, da, daa, nl & NL_AA != 0),
            (true, false) => o.unary(f0, db, dbb, nl & NL_BB != 0),
            (false, false) => {
                let i = push(Node {
                    a: self.i,
                    b: o.i,
                    nl,
                    da,
                    db,
                    daa,
                    dab,
                    dbb,
                });
                Self { v: f0, i }
            }
        }
    }
    /// `self · f` for a constant `f`. Multiplying by an exact 0 gives a constant (the value
    /// `self.v · 0`, so a NaN or an infinity stays one, and the sign of zero is IEEE's): its
    /// derivative is identically zero, so the dependency is structurally absent, not only
    /// zero at this point — the model code's `e² sin²λ` on a sphere (e² = 0) or the `sin φ`
    /// of a longitude held constant. By an exact 1 it is the same node (`x · 1 = x` bitwise).
    #[inline]
    fn scaled(self, f: f64) -> Self {
        if f == 0.0 {
            return Self::cst(self.v * f);
        }
        if f == 1.0 {
            return self;
        }
        self.unary(self.v * f, f, 0.0, false)
    }
    #[inline]
    fn add_impl(self, o: Self) -> Self {
        let v = self.v + o.v;
        match (self.i == NONE, o.i == NONE) {
            (_, true) => Self { v, i: self.i },
            (true, false) => Self { v, i: o.i },
            (false, false) => self.binary(o, v, 1.0, 1.0, [0.0; 3], 0),
        }
    }
    #[inline]
    fn sub_impl(self, o: Self) -> Self {
        let v = self.v - o.v;
        if o.i == NONE {
            Self { v, i: self.i }
        } else {
            self.binary(o, v, 1.0, -1.0, [0.0; 3], 0)
        }
    }
    #[inline]
    fn mul_impl(self, o: Self) -> Self {
        let (a, b) = (self.v, o.v);
        match (self.i == NONE, o.i == NONE) {
            (false, true) => self.scaled(b),
            (true, false) => o.scaled(a),
            _ => self.binary(o, a * b, b, a, [0.0, 1.0, 0.0], NL_AB),
        }
    }
    #[inline]
    fn div_impl(self, o: Self) -> Self {
        let (a, b) = (self.v, o.v);
        let q = a / b;
        let inv = b.recip();
        // ∂/∂b = −a/b², ∂²/∂a∂b = −1/b², ∂²/∂b² = 2a/b³.
        self.binary(
            o,
            q,
            inv,
            -q * inv,
            [0.0, -inv * inv, 2.0 * q * inv * inv],
            NL_AB | NL_BB,
        )
    }
    /// `a − trunc(a/b)·b` (the derivative of `%` where it is smooth).
    #[inline]
    fn rem_impl(self, o: Self) -> Self {
        let q = (self.v / o.v).trunc();
        self.binary(o, self.v % o.v, 1.0, -q, [0.0; 3], 0)
    }
    #[inline]
    fn recip_impl(self) -> Self {
        let f0 = self.v.recip();
        let f1 = -f0 * f0;
        self.unary(f0, f1, -2.0 * f1 * f0, true)
    }
    #[inline]
    fn chain(self, f0: f64, f1: f64, f2: f64) -> Self {
        self.unary(f0, f1, f2, true)
    }
}

macro_rules! binop {
    ($trt:ident, $m:ident, $imp:ident, $atrt:ident, $am:ident) => {
        impl $trt for Ad {
            type Output = Self;
            #[inline]
            fn $m(self, o: Self) -> Self {
                self.$imp(o)
            }
        }
        impl<'r> $trt<&'r Ad> for Ad {
            type Output = Self;
            #[inline]
            fn $m(self, o: &Self) -> Self {
                self.$imp(*o)
            }
        }
        impl $atrt for Ad {
            #[inline]
            fn $am(&mut self, o: Self) {
                *self = self.$imp(o);
            }
        }
    };
}
binop!(Add, add, add_impl, AddAssign, add_assign);
binop!(Sub, sub, sub_impl, SubAssign, sub_assign);
binop!(Mul, mul, mul_impl, MulAssign, mul_assign);
binop!(Div, div, div_impl, DivAssign, div_assign);
binop!(Rem, rem, rem_impl, RemAssign, rem_assign);

impl Add<f64> for Ad {
    type Output = Self;
    #[inline]
    fn add(self, o: f64) -> Self {
        Self {
            v: self.v + o,
            i: self.i,
        }
    }
}
impl Sub<f64> for Ad {
    type Output = Self;
    #[inline]
    fn sub(self, o: f64) -> Self {
        Self {
            v: self.v - o,
            i: self.i,
        }
    }
}
impl Mul<f64> for Ad {
    type Output = Self;
    #[inline]
    fn mul(self, o: f64) -> Self {
        self.scaled(o)
    }
}
impl Div<f64> for Ad {
    type Output = Self;
    #[inline]
    fn div(self, o: f64) -> Self {
        self.unary(self.v / o, o.recip(), 0.0, false)
    }
}
impl Rem<f64> for Ad {
    type Output = Self;
    #[inline]
    fn rem(self, o: f64) -> Self {
        self.rem_impl(Self::cst(o))
    }
}
impl AddAssign<f64> for Ad {
    #[inline]
    fn add_assign(&mut self, o: f64) {
        self.v += o;
    }
}
impl SubAssign<f64> for Ad {
    #[inline]
    fn sub_assign(&mut self, o: f64) {
        self.v -= o;
    }
}
impl MulAssign<f64> for Ad {
    #[inline]
    fn mul_assign(&mut self, o: f64) {
        *self = self.scaled(o);
    }
}
impl DivAssign<f64> for Ad {
    #[inline]
    fn div_assign(&mut self, o: f64) {
        *self = *self / o;
    }
}
impl RemAssign<f64> for Ad {
    #[inline]
    fn rem_assign(&mut self, o: f64) {
        *self = *self % o;
    }
}
impl Neg for Ad {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.unary(-self.v, -1.0, 0.0, false)
    }
}

impl From<f64> for Ad {
    #[inline]
    fn from(v: f64) -> Self {
        Self::cst(v)
    }
}
impl Zero for Ad {
    #[inline]
    fn zero() -> Self {
        Self::cst(0.0)
    }
    #[inline]
    fn is_zero(&self) -> bool {
        self.v.is_zero()
    }
}
impl One for Ad {
    #[inline]
    fn one() -> Self {
        Self::cst(1.0)
    }
}
impl Num for Ad {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
    fn from_str_radix(s: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        f64::from_str_radix(s, radix).map(Self::cst)
    }
}
impl Signed for Ad {
    #[inline]
    fn abs(&self) -> Self {
        if self.v.is_sign_positive() {
            *self
        } else {
            -*self
        }
    }
    #[inline]
    fn abs_sub(&self, other: &Self) -> Self {
        if self.v > other.v {
            *self - *other
        } else {
            Self::zero()
        }
    }
    #[inline]
    fn signum(&self) -> Self {
        // As num-dual's: +0.0 counts as positive.
        Self::cst(if self.v.is_sign_positive() {
            1.0
        } else if self.v == 0.0 {
            0.0
        } else {
            -1.0
        })
    }
    #[inline]
    fn is_positive(&self) -> bool {
        self.v.is_sign_positive()
    }
    #[inline]
    fn is_negative(&self) -> bool {
        self.v.is_sign_negative()
    }
}
impl Inv for Ad {
    type Output = Self;
    #[inline]
    fn inv(self) -> Self {
        self.recip_impl()
    }
}
impl Sum for Ad {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |a, b| a + b)
    }
}
impl Product for Ad {
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |a, b| a * b)
    }
}
impl FromPrimitive for Ad {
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
impl DualStruct for Ad {
    type Real = f64;
    type Inner = f64;
    #[inline]
    fn re(&self) -> f64 {
        self.v
    }
    #[inline]
    fn from_inner(inner: &f64) -> Self {
        Self::cst(*inner)
    }
}
impl Mappable<Self> for Ad {
    type Output<O> = O;
    fn map_dual<M: Fn(Self) -> O, O>(self, f: M) -> O {
        f(self)
    }
}
impl fmt::Display for Ad {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.i == NONE {
            write!(f, "{}", self.v)
        } else {
            write!(f, "{} @{}", self.v, self.i)
        }
    }
}
/// Comparisons use the value only (as num-dual's types): the code takes the same branches
/// as on `f64`.
impl PartialEq for Ad {
    fn eq(&self, o: &Self) -> bool {
        self.v == o.v
    }
}
impl PartialOrd for Ad {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        self.v.partial_cmp(&o.v)
    }
}
impl PartialEq<f64> for Ad {
    fn eq(&self, o: &f64) -> bool {
        self.v == *o
    }
}
impl PartialOrd<f64> for Ad {
    fn partial_cmp(&self, o: &f64) -> Option<std::cmp::Ordering> {
        self.v.partial_cmp(o)
    }
}

impl DualNum for Ad {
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
            2 => self.mul_impl(*self),
            _ => {
                let x = self.v;
                let p3 = x.powi(n - 3);
                let nf = f64::from(n);
                // The value as `f64::powi` (the f64 model evaluation), the derivatives as
                // num-dual's.
                self.chain(x.powi(n), p3 * x * x * nf, p3 * x * nf * (nf - 1.0))
            }
        }
    }
    /// `self·a + b` with the value fused as `f64::mul_add` (the f64 evaluation).
    #[inline]
    fn mul_add(&self, a: Self, b: Self) -> Self {
        let mut r = *self * a + b;
        r.v = self.v.mul_add(a.v, b.v);
        r
    }
    #[inline]
    fn powf(&self, n: f64) -> Self {
        if n == 0.0 {
            Self::one()
        } else if n == 1.0 {
            *self
        } else if (n - 2.0).abs() < f64::EPSILON {
            self.mul_impl(*self)
        } else {
            let x = self.v;
            let p3 = x.powf(n - 3.0);
            self.chain(x.powf(n), p3 * x * x * n, p3 * x * n * (n - 1.0))
        }
    }
    #[inline]
    fn sqrt(&self) -> Self {
        let rec = self.v.recip();
        let f0 = self.v.sqrt();
        let f1 = f0 * rec * 0.5;
        self.chain(f0, f1, -f1 * rec * 0.5)
    }
    #[inline]
    fn cbrt(&self) -> Self {
        let rec = self.v.recip();
        let f0 = self.v.cbrt();
        let f1 = f0 * rec / 3.0;
        self.chain(f0, f1, f1 * rec * (1.0 / 3.0 - 1.0))
    }
    #[inline]
    fn exp(&self) -> Self {
        let f = self.v.exp();
        self.chain(f, f, f)
    }
    #[inline]
    fn exp2(&self) -> Self {
        let l = std::f64::consts::LN_2;
        let f0 = self.v.exp2();
        self.chain(f0, f0 * l, f0 * l * l)
    }
    #[inline]
    fn exp_m1(&self) -> Self {
        let e = self.v.exp();
        self.chain(self.v.exp_m1(), e, e)
    }
    #[inline]
    fn ln(&self) -> Self {
        let rec = self.v.recip();
        self.chain(self.v.ln(), rec, -rec * rec)
    }
    #[inline]
    fn log(&self, base: f64) -> Self {
        let rec = self.v.recip();
        let f1 = rec / base.ln();
        self.chain(self.v.log(base), f1, -f1 * rec)
    }
    #[inline]
    fn log2(&self) -> Self {
        let rec = self.v.recip();
        let f1 = rec / std::f64::consts::LN_2;
        self.chain(self.v.log2(), f1, -f1 * rec)
    }
    #[inline]
    fn log10(&self) -> Self {
        let rec = self.v.recip();
        let f1 = rec / std::f64::consts::LN_10;
        self.chain(self.v.log10(), f1, -f1 * rec)
    }
    #[inline]
    fn ln_1p(&self) -> Self {
        let rec = (self.v + 1.0).recip();
        self.chain(self.v.ln_1p(), rec, -rec * rec)
    }
    #[inline]
    fn sin(&self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(s, c, -s)
    }
    #[inline]
    fn cos(&self) -> Self {
        let (s, c) = self.v.sin_cos();
        self.chain(c, -s, -c)
    }
    #[inline]
    fn tan(&self) -> Self {
        let t = self.v.tan();
        let f1 = 1.0 + t * t;
        self.chain(t, f1, 2.0 * t * f1)
    }
    #[inline]
    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.v.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }
    #[inline]
    fn asin(&self) -> Self {
        let x = self.v;
        let rec = (1.0 - x * x).recip();
        let f1 = rec.sqrt();
        self.chain(x.asin(), f1, x * f1 * rec)
    }
    #[inline]
    fn acos(&self) -> Self {
        let x = self.v;
        let rec = (1.0 - x * x).recip();
        let f1 = -rec.sqrt();
        self.chain(x.acos(), f1, x * f1 * rec)
    }
    #[inline]
    fn atan(&self) -> Self {
        let x = self.v;
        let rec = (1.0 + x * x).recip();
        self.chain(x.atan(), rec, -x * rec * rec * 2.0)
    }
    #[inline]
    fn atan2(&self, other: Self) -> Self {
        // θ = atan2(y, x), r² = x² + y²: θ_y = x/r², θ_x = −y/r², θ_yy = −2xy/r⁴,
        // θ_xx = 2xy/r⁴, θ_yx = (y² − x²)/r⁴ — well conditioned at x → 0 (no y/x).
        let (y, x) = (self.v, other.v);
        let inv = (x * x + y * y).recip();
        let inv2 = inv * inv;
        let xy2 = 2.0 * x * y * inv2;
        self.binary(
            other,
            y.atan2(x),
            x * inv,
            -y * inv,
            [-xy2, (y - x) * (y + x) * inv2, xy2],
            NL_AA | NL_AB | NL_BB,
        )
    }
    #[inline]
    fn sinh(&self) -> Self {
        let (s, c) = (self.v.sinh(), self.v.cosh());
        self.chain(s, c, s)
    }
    #[inline]
    fn cosh(&self) -> Self {
        let (s, c) = (self.v.sinh(), self.v.cosh());
        self.chain(c, s, c)
    }
    #[inline]
    fn tanh(&self) -> Self {
        let t = self.v.tanh();
        let f1 = 1.0 - t * t;
        self.chain(t, f1, -2.0 * t * f1)
    }
    #[inline]
    fn asinh(&self) -> Self {
        let x = self.v;
        let rec = (1.0 + x * x).recip();
        let f1 = rec.sqrt();
        self.chain(x.asinh(), f1, -x * f1 * rec)
    }
    #[inline]
    fn acosh(&self) -> Self {
        let x = self.v;
        let rec = (x * x - 1.0).recip();
        let f1 = rec.sqrt();
        self.chain(x.acosh(), f1, -x * f1 * rec)
    }
    #[inline]
    fn atanh(&self) -> Self {
        let x = self.v;
        let rec = (1.0 - x * x).recip();
        self.chain(x.atanh(), rec, 2.0 * x * rec * rec)
    }
    fn sph_j0(&self) -> Self {
        if self.v.abs() < f64::EPSILON {
            Self::one() - *self * *self / 6.0
        } else {
            self.sin() / *self
        }
    }
    fn sph_j1(&self) -> Self {
        if self.v.abs() < f64::EPSILON {
            *self / 3.0
        } else {
            let (s, c) = self.sin_cos();
            (s - *self * c) / (*self * *self)
        }
    }
    fn sph_j2(&self) -> Self {
        if self.v.abs() < f64::EPSILON {
            *self * *self / 15.0
        } else {
            let (s, c) = self.sin_cos();
            let s2 = *self * *self;
            ((s - *self * c) * 3.0 - s2 * s) / (s2 * *self)
        }
    }
}

/// One evaluation's stretch of this thread's tape: from the length at [`Recording::begin`]
/// on. Dropping it truncates the tape back (the allocation stays).
struct Recording {
    start: usize,
    /// Truncate the tape back to `start` on drop (not for a recording into a kept tape).
    truncate: bool,
}

impl Recording {
    fn begin() -> Self {
        Self {
            start: TAPE.with(|t| t.borrow().len()),
            truncate: true,
        }
    }
    /// A new independent variable with value `v`.
    fn variable(&self, v: f64) -> Ad {
        Ad {
            v,
            i: push(Node::INPUT),
        }
    }
    /// Runs `f` on the nodes of this recording and their index offset.
    fn nodes<R>(&self, f: impl FnOnce(&[Node], u32) -> R) -> Result<R, ModelError> {
        TAPE.with(|t| {
            let t = t.borrow();
            if t.len() >= NONE as usize {
                return Err(ModelError::Model(format!(
                    "derivative tape overflow ({} operations)",
                    t.len()
                )));
            }
            Ok(f(&t[self.start..], self.start as u32))
        })
    }
}

impl Drop for Recording {
    fn drop(&mut self) {
        if self.truncate {
            TAPE.with(|t| t.borrow_mut().truncate(self.start));
        }
    }
}

/// Sweep buffers of one thread (kept between evaluations).
struct Work {
    /// Tangents, `nodes × width`.
    tan: Vec<f64>,
    /// Adjoints, `nodes`.
    adj: Vec<f64>,
    /// Second-order adjoints, `nodes × width`.
    sadj: Vec<f64>,
    /// Dependency masks / reachability.
    dep: Vec<u32>,
    live: Vec<bool>,
}

impl Work {
    const fn new() -> Self {
        Self {
            tan: Vec::new(),
            adj: Vec::new(),
            sadj: Vec::new(),
            dep: Vec::new(),
            live: Vec::new(),
        }
    }
}

/// The widest vector instruction set of this CPU that `pulp` dispatches to (detected once,
/// cached): the sweeps' fixed-width lane loops are compiled once per instruction set and run
/// in the widest (e.g. AVX2: 4 lanes of `f64` against SSE2's 2). Lane-wise IEEE operations
/// give bitwise the same results in every version (no fused multiply-add is formed).
#[inline]
fn simd() -> pulp::Arch {
    pulp::Arch::new()
}

/// [`forward`] as a `pulp` kernel (its body is inlined into each instruction set's version).
struct Forward<'a, const W: usize> {
    nodes: &'a [Node],
    base: u32,
    tan: &'a mut [[f64; W]],
    /// Lane of each independent variable (in recording order), `NO_LANE`: not seeded.
    lanes: &'a [usize],
}
impl<const W: usize> pulp::WithSimd for Forward<'_, W> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        forward(self.nodes, self.base, self.tan, self.lanes);
    }
}

/// [`reverse2`] as a `pulp` kernel.
struct Reverse2<'a, const W: usize> {
    nodes: &'a [Node],
    base: u32,
    tan: &'a [[f64; W]],
    adj: &'a mut [f64],
    sadj: &'a mut [[f64; W]],
    live: &'a mut [bool],
}
impl<const W: usize> pulp::WithSimd for Reverse2<'_, W> {
    type Output = ();
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _: S) {
        reverse2(
            self.nodes, self.base, self.tan, self.adj, self.sadj, self.live,
        );
    }
}

/// Local index of node argument `a` (absolute index minus the recording's offset).
#[inline]
fn loc(a: u32, base: u32) -> usize {
    (a - base) as usize
}

/// The first `n` rows of width `W` of `buf` (grown, never shrunk; contents unspecified).
fn rows<const W: usize>(buf: &mut Vec<f64>, n: usize) -> &mut [[f64; W]] {
    if buf.len() < n * W {
        buf.resize(n * W, 0.0);
    }
    buf[..n * W].as_chunks_mut::<W>().0
}

/// Lane of an independent variable that is not seeded ([`Forward::lanes`]).
const NO_LANE: usize = usize::MAX;

/// Lanes `0, 1, …`: every independent variable seeded, in recording order.
const IDENTITY_LANES: [usize; MAX_POINT_INPUTS] = {
    let mut l = [0usize; MAX_POINT_INPUTS];
    let mut i = 0;
    while i < MAX_POINT_INPUTS {
        l[i] = i;
        i += 1;
    }
    l
};

/// Forward vector sweep: `tan[k]` is the tangent of node `k` (lanes beyond the number of
/// seeded variables stay zero), the first nodes being the independent variables, the
/// `i`-th seeded with the unit vector of lane `lanes[i]` (none when `NO_LANE` or ≥ `W`).
/// The width is a compile-time constant so that each node's update is a fixed-length
/// vector operation.
#[inline(always)]
fn forward<const W: usize>(nodes: &[Node], base: u32, tan: &mut [[f64; W]], lanes: &[usize]) {
    for (k, nd) in nodes.iter().enumerate() {
        let (prev, cur) = tan.split_at_mut(k);
        let cur = &mut cur[0];
        if nd.a == NONE {
            *cur = [0.0; W];
            if let Some(&l) = lanes.get(k)
                && l < W
            {
                cur[l] = 1.0;
            }
            continue;
        }
        let ta = &prev[loc(nd.a, base)];
        if nd.b == NONE {
            let da = nd.da;
            *cur = std::array::from_fn(|j| da * ta[j]);
        } else {
            let tb = &prev[loc(nd.b, base)];
            let (da, db) = (nd.da, nd.db);
            *cur = std::array::from_fn(|j| da * ta[j] + db * tb[j]);
        }
    }
}

/// Reverse sweep of the scalar adjoints `adj` (seeded by the caller) and their tangents
/// `sadj` (zero on entry; from the forward tangents `tan`). Only nodes reached backwards
/// from a seeded node (`live`) are visited.
#[inline(always)]
fn reverse2<const W: usize>(
    nodes: &[Node],
    base: u32,
    tan: &[[f64; W]],
    adj: &mut [f64],
    sadj: &mut [[f64; W]],
    live: &mut [bool],
) {
    for k in (0..nodes.len()).rev() {
        let nd = &nodes[k];
        if !live[k] || nd.a == NONE {
            continue;
        }
        let ab = adj[k];
        let (prev, cur) = sadj.split_at_mut(k);
        let sk = &cur[0];
        let a = loc(nd.a, base);
        live[a] = true;
        adj[a] += nd.da * ab;
        let ta = &tan[a];
        let da = nd.da;
        if nd.b == NONE {
            let sa = &mut prev[a];
            if nd.nl == 0 {
                for (j, s) in sa.iter_mut().enumerate() {
                    *s += da * sk[j];
                }
            } else {
                let caa = ab * nd.daa;
                for (j, s) in sa.iter_mut().enumerate() {
                    *s += da * sk[j] + caa * ta[j];
                }
            }
            continue;
        }
        let b = loc(nd.b, base);
        live[b] = true;
        adj[b] += nd.db * ab;
        let db = nd.db;
        // a and b may be the same node (x·x): two separate updates.
        if nd.nl == 0 {
            for (j, s) in prev[a].iter_mut().enumerate() {
                *s += da * sk[j];
            }
            for (j, s) in prev[b].iter_mut().enumerate() {
                *s += db * sk[j];
            }
        } else {
            let tb = &tan[b];
            let (caa, cab, cbb) = (ab * nd.daa, ab * nd.dab, ab * nd.dbb);
            let ua: [f64; W] = std::array::from_fn(|j| da * sk[j] + caa * ta[j] + cab * tb[j]);
            let ub: [f64; W] = std::array::from_fn(|j| db * sk[j] + cab * ta[j] + cbb * tb[j]);
            for (s, u) in prev[a].iter_mut().zip(ua) {
                *s += u;
            }
            for (s, u) in prev[b].iter_mut().zip(ub) {
                *s += u;
            }
        }
    }
}

/// Outputs `o` of the model at `z`, recorded with the inputs in `seed` (at most
/// [`MAX_POINT_INPUTS`]) as variables, in order, the other inputs as constants.
fn record<M: PhaseModel + ?Sized>(
    m: &M,
    rec: &Recording,
    seed: InputMask,
    z: &[f64],
    o: &mut [Ad],
) -> Result<(), ModelError> {
    let d = m.dims();
    let nz = d.nz();
    let mut zs = [Ad::cst(0.0); MAX_POINT_INPUTS];
    for (i, (zd, &zi)) in zs.iter_mut().zip(z).take(nz).enumerate() {
        *zd = if seed.contains(i) {
            rec.variable(zi)
        } else {
            Ad::cst(zi)
        };
    }
    crate::model::eval_split(m, d, &zs[..nz], o)
}

fn output_buffer(d: Dims) -> Result<[Ad; 3 * MAX_POINT_INPUTS], ModelError> {
    if d.nz() > MAX_POINT_INPUTS {
        return Err(ModelError::TooManyInputs(d.nz()));
    }
    if d.nout() > 3 * MAX_POINT_INPUTS {
        return Err(ModelError::TooManyInputs(d.nout()));
    }
    Ok([Ad::cst(0.0); 3 * MAX_POINT_INPUTS])
}

/// Calls `$f::<W>` with the smallest sweep width `W ≥ $n` (only the sweeps are
/// instantiated per width, not the model).
macro_rules! by_width {
    ($n:expr, $f:ident, $($a:expr),*) => {
        match $n {
            0..=4 => $f::<4>($($a),*),
            5..=8 => $f::<8>($($a),*),
            9..=10 => $f::<10>($($a),*),
            11..=12 => $f::<12>($($a),*),
            _ => $f::<MAX_POINT_INPUTS>($($a),*),
        }
    };
}

/// Outputs and their Jacobian w.r.t. `z` (row-major `nout × nz`), as
/// [`crate::model::PointFunctions::jacobian`] (without the finiteness check).
pub(crate) fn jacobian<M: PhaseModel + ?Sized>(
    m: &M,
    z: &[f64],
    out: &mut [f64],
    jac: &mut [f64],
) -> Result<(), ModelError> {
    let d = m.dims();
    let (nz, nout) = (d.nz(), d.nout());
    let mut o = output_buffer(d)?;
    let rec = Recording::begin();
    record(m, &rec, InputMask::all(nz), z, &mut o[..nout])?;
    rec.nodes(|nodes, base| by_width!(nz, jacobian_sweep, nodes, base, &o[..nout], out, jac))
}

/// A point's recording kept after its Jacobian
/// ([`PointFunctions::jacobian_tape_keep`](crate::model::PointFunctions::jacobian_tape_keep))
/// for the Hessian at the same inputs
/// ([`PointFunctions::hessian_from_tape`](crate::model::PointFunctions::hessian_from_tape)): the nodes (all inputs independent variables), their
/// index offset and the outputs.
#[derive(Clone, Debug, Default)]
pub struct PointTape {
    nodes: Vec<Node>,
    base: u32,
    outs: Vec<Ad>,
}

/// As [`jacobian`], keeping the recording in `keep`.
pub(crate) fn jacobian_keep<M: PhaseModel + ?Sized>(
    m: &M,
    z: &[f64],
    out: &mut [f64],
    jac: &mut [f64],
    keep: &mut PointTape,
) -> Result<(), ModelError> {
    let d = m.dims();
    let (nz, nout) = (d.nz(), d.nout());
    let mut o = output_buffer(d)?;
    // Record straight into `keep`'s buffer: it becomes this thread's tape for the recording
    // (no copy of the nodes afterwards), the thread's own tape is put back after.
    let guard = KeepTape::swap_in(&mut keep.nodes);
    let rec = Recording {
        start: 0,
        truncate: false,
    };
    record(m, &rec, InputMask::all(nz), z, &mut o[..nout])?;
    let r =
        rec.nodes(|nodes, base| by_width!(nz, jacobian_sweep, nodes, base, &o[..nout], out, jac));
    drop(guard);
    keep.base = 0;
    keep.outs.clear();
    keep.outs.extend_from_slice(&o[..nout]);
    r
}

/// While alive, a kept tape's buffer is this thread's tape (see [`jacobian_keep`]); on drop
/// (also on an error or a panic of the model) the buffer goes back to the kept tape and
/// the thread's own tape is restored.
struct KeepTape<'a> {
    keep: &'a mut Vec<Node>,
    outer: Vec<Node>,
}

impl<'a> KeepTape<'a> {
    fn swap_in(keep: &'a mut Vec<Node>) -> Self {
        keep.clear();
        let mine = std::mem::take(keep);
        let outer = TAPE.with(|t| std::mem::replace(&mut *t.borrow_mut(), mine));
        Self { keep, outer }
    }
}

impl Drop for KeepTape<'_> {
    fn drop(&mut self) {
        let outer = std::mem::take(&mut self.outer);
        *self.keep = TAPE.with(|t| std::mem::replace(&mut *t.borrow_mut(), outer));
    }
}

/// As [`hessian_active`] at the inputs `tape` was recorded at (by [`jacobian_keep`]): the
/// sweeps only, no recording. The recording has every input as an independent variable;
/// the forward sweep seeds only the active ones (the others' tangents are zero, so their
/// nodes add exact zeros).
#[allow(clippy::too_many_arguments)]
pub(crate) fn hessian_from_tape(
    tape: &PointTape,
    d: Dims,
    active: InputMask,
    duration: f64,
    w_f: &[f64],
    w_l: f64,
    w_p: &[f64],
    phi_t: &mut f64,
    grad_phi_t: &mut [f64],
    hess: &mut [f64],
) -> Result<(), ModelError> {
    let (nz, nout) = (d.nz(), d.nout());
    if nz > MAX_POINT_INPUTS || tape.outs.len() != nout {
        return Err(ModelError::Model(format!(
            "kept derivative tape has {} outputs for {nout}",
            tape.outs.len()
        )));
    }
    let active = InputMask(active.0 & InputMask::all(nz).0);
    let k = active.count();
    let o = &tape.outs[..];
    *phi_t = weighted_value(d, o, w_f, w_l);
    // Input `i` (node `i`) is lane `slot[i]`; slot `s` is node `node_of_slot[s]`.
    let slot = crate::model::seed_slots(active, nz);
    let mut lanes = [NO_LANE; MAX_POINT_INPUTS];
    let mut node_of_slot = [0usize; MAX_POINT_INPUTS];
    for i in 0..nz {
        if slot[i] != usize::MAX {
            lanes[i] = slot[i];
            node_of_slot[slot[i]] = i;
        }
    }
    let mut g = [0.0; MAX_POINT_INPUTS];
    let mut h = [0.0; MAX_POINT_INPUTS * MAX_POINT_INPUTS];
    let wts = Weights {
        duration,
        w_f,
        w_l,
        w_p,
    };
    by_width!(
        k,
        hessian_sweep,
        &tape.nodes,
        tape.base,
        d,
        o,
        &wts,
        &lanes[..nz],
        &node_of_slot[..k],
        &mut g,
        &mut h[..k * k]
    );
    scatter_hessian(active, nz, k, &g, &h, grad_phi_t, hess);
    Ok(())
}

fn jacobian_sweep<const W: usize>(
    nodes: &[Node],
    base: u32,
    o: &[Ad],
    out: &mut [f64],
    jac: &mut [f64],
) {
    let nz = jac.len() / o.len().max(1);
    WORK.with(|w| {
        let w = &mut *w.borrow_mut();
        let tan = rows::<W>(&mut w.tan, nodes.len());
        simd().dispatch(Forward {
            nodes,
            base,
            tan,
            lanes: &IDENTITY_LANES,
        });
        for (r, or) in o.iter().enumerate() {
            out[r] = or.v;
            let row = &mut jac[r * nz..(r + 1) * nz];
            if or.i == NONE {
                row.fill(0.0);
            } else {
                row.copy_from_slice(&tan[loc(or.i, base)][..nz]);
            }
        }
    });
}

/// Weights of the Hessian pass.
struct Weights<'a> {
    duration: f64,
    w_f: &'a [f64],
    w_l: f64,
    w_p: &'a [f64],
}

/// As [`crate::model::PointFunctions::hessian_active`] (without the finiteness check):
/// forward tangents over the active inputs, one second-order reverse sweep.
#[allow(clippy::too_many_arguments)]
pub(crate) fn hessian_active<M: PhaseModel + ?Sized>(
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
    let (nz, nout) = (d.nz(), d.nout());
    let mut o = output_buffer(d)?;
    let active = InputMask(active.0 & InputMask::all(nz).0);
    let k = active.count();
    let rec = Recording::begin();
    record(m, &rec, active, z, &mut o[..nout])?;
    *phi_t = weighted_value(d, &o, w_f, w_l);
    let mut g = [0.0; MAX_POINT_INPUTS];
    let mut h = [0.0; MAX_POINT_INPUTS * MAX_POINT_INPUTS];
    let wts = Weights {
        duration,
        w_f,
        w_l,
        w_p,
    };
    rec.nodes(|nodes, base| {
        by_width!(
            k,
            hessian_sweep,
            nodes,
            base,
            d,
            &o[..nout],
            &wts,
            &IDENTITY_LANES,
            &IDENTITY_LANES,
            &mut g,
            &mut h[..k * k]
        )
    })?;
    scatter_hessian(active, nz, k, &g, &h, grad_phi_t, hess);
    Ok(())
}

/// `φ_T = w_fᵀ f + w_l·L` from the recorded outputs `o = [f; path; L]`, in the order of
/// `model::weighted_outputs` (zero weights skipped).
fn weighted_value(d: Dims, o: &[Ad], w_f: &[f64], w_l: f64) -> f64 {
    let mut pt = 0.0;
    for (oi, &w) in o[..d.nx].iter().zip(w_f) {
        if w != 0.0 {
            pt += oi.v * w;
        }
    }
    if d.nl == 1 && w_l != 0.0 {
        pt += o[d.nx + d.np].v * w_l;
    }
    pt
}

/// The `k × k` Hessian `h` and gradient `g` over the active inputs, written as the dense
/// `nz × nz` Hessian (symmetrized) and `nz` gradient (zero rows/columns for the others).
fn scatter_hessian(
    active: InputMask,
    nz: usize,
    k: usize,
    g: &[f64; MAX_POINT_INPUTS],
    h: &[f64],
    grad_phi_t: &mut [f64],
    hess: &mut [f64],
) {
    let slot = crate::model::seed_slots(active, nz);
    for (v, &s) in grad_phi_t.iter_mut().zip(&slot).take(nz) {
        *v = if s == usize::MAX { 0.0 } else { g[s] };
    }
    for r in 0..nz {
        for c in 0..nz {
            let (sr, sc) = (slot[r], slot[c]);
            hess[r * nz + c] = if sr == usize::MAX || sc == usize::MAX {
                0.0
            } else {
                0.5 * (h[sr * k + sc] + h[sc * k + sr])
            };
        }
    }
}

/// The sweeps of [`hessian_active`] at width `W ≥ k` (`h`: `k × k`, row-major).
#[allow(clippy::too_many_arguments)]
fn hessian_sweep<const W: usize>(
    nodes: &[Node],
    base: u32,
    d: Dims,
    o: &[Ad],
    wts: &Weights<'_>,
    lanes: &[usize],
    node_of_slot: &[usize],
    g: &mut [f64; MAX_POINT_INPUTS],
    h: &mut [f64],
) {
    let k = h.len().isqrt();
    WORK.with(|wk| {
        let wk = &mut *wk.borrow_mut();
        let n = nodes.len();
        let tan = rows::<W>(&mut wk.tan, n);
        simd().dispatch(Forward {
            nodes,
            base,
            tan,
            lanes,
        });
        let sadj = rows::<W>(&mut wk.sadj, n);
        sadj.fill([0.0; W]);
        wk.adj.clear();
        wk.adj.resize(n, 0.0);
        wk.live.clear();
        wk.live.resize(n, false);
        // Adjoint seeds `wa` (the weights of Φ) and ∇φ_T = Σ w_f ṫ(f) + w_l ṫ(L) from the
        // tangents (`wg`); zero weights are skipped, as in `model::weighted_outputs`.
        let mut gw = [0.0; W];
        let mut seed = |o: &Ad, wa: f64, wg: f64| {
            if o.i == NONE {
                return;
            }
            let j = loc(o.i, base);
            if wa != 0.0 {
                wk.adj[j] += wa;
                wk.live[j] = true;
            }
            if wg != 0.0 {
                for (s, t) in gw.iter_mut().zip(&tan[j]) {
                    *s += wg * t;
                }
            }
        };
        for (oi, &w) in o[..d.nx].iter().zip(wts.w_f) {
            if w != 0.0 {
                seed(oi, wts.duration * w, w);
            }
        }
        if d.nl == 1 && wts.w_l != 0.0 {
            seed(&o[d.nx + d.np], wts.duration * wts.w_l, wts.w_l);
        }
        for (oi, &w) in o[d.nx..d.nx + d.np].iter().zip(wts.w_p) {
            seed(oi, w, 0.0);
        }
        simd().dispatch(Reverse2 {
            nodes,
            base,
            tan,
            adj: &mut wk.adj,
            sadj,
            live: &mut wk.live,
        });
        g[..k].copy_from_slice(&gw[..k]);
        for (r, row) in h.chunks_exact_mut(k.max(1)).enumerate().take(k) {
            row.copy_from_slice(&sadj[node_of_slot[r]][..k]);
        }
    });
}

/// Structural sparsity of one point: which inputs each output depends on, and which
/// second derivatives of the outputs (of any weighted sum of them) can be non-zero — for
/// the branches the model takes at that point.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PointStructure {
    /// Per output (`[f; path; L]`): the inputs of its Jacobian row that can be non-zero.
    pub jacobian: Vec<InputMask>,
    /// Per input `i` (row of the `nz × nz` Hessian): the inputs `j` with `∂²/∂z_i∂z_j`
    /// possibly non-zero (symmetric).
    pub hessian: Vec<InputMask>,
    /// Number of nodes the recording left on the tape (inputs included).
    pub tape_nodes: usize,
}

impl PointStructure {
    /// Structurally non-zero entries of the dense `nout × nz` Jacobian.
    pub fn jacobian_nonzeros(&self) -> usize {
        self.jacobian.iter().map(InputMask::count).sum()
    }
    /// Structurally non-zero entries of the dense `nz × nz` Hessian (both triangles).
    pub fn hessian_nonzeros(&self) -> usize {
        self.hessian.iter().map(InputMask::count).sum()
    }
}

/// The structural sparsity at `z` ([`crate::model::PointFunctions::structure`]).
pub(crate) fn structure<M: PhaseModel + ?Sized>(
    m: &M,
    z: &[f64],
) -> Result<PointStructure, ModelError> {
    let d = m.dims();
    let (nz, nout) = (d.nz(), d.nout());
    let mut o = output_buffer(d)?;
    let rec = Recording::begin();
    record(m, &rec, InputMask::all(nz), z, &mut o[..nout])?;
    rec.nodes(|nodes, base| {
        WORK.with(|wk| {
            let wk = &mut *wk.borrow_mut();
            let n = nodes.len();
            let dep = &mut wk.dep;
            dep.clear();
            dep.resize(n, 0);
            for k in 0..n {
                let nd = &nodes[k];
                dep[k] = if nd.a == NONE {
                    1 << k
                } else if nd.b == NONE {
                    dep[loc(nd.a, base)]
                } else {
                    dep[loc(nd.a, base)] | dep[loc(nd.b, base)]
                };
            }
            let dep_of = |o: &Ad| if o.i == NONE { 0 } else { dep[loc(o.i, base)] };
            let jacobian = o[..nout].iter().map(|v| InputMask(dep_of(v))).collect();
            let live = &mut wk.live;
            live.clear();
            live.resize(n, false);
            for v in o[..nout].iter().filter(|v| v.i != NONE) {
                live[loc(v.i, base)] = true;
            }
            let mut rows = [0u32; MAX_POINT_INPUTS];
            let mut pairs = |p: u32, q: u32| {
                for (i, r) in rows.iter_mut().enumerate() {
                    if p & (1 << i) != 0 {
                        *r |= q;
                    }
                    if q & (1 << i) != 0 {
                        *r |= p;
                    }
                }
            };
            for k in (0..n).rev() {
                let nd = &nodes[k];
                if !live[k] || nd.a == NONE {
                    continue;
                }
                let a = loc(nd.a, base);
                live[a] = true;
                if nd.b == NONE {
                    if nd.nl & NL_AA != 0 {
                        pairs(dep[a], dep[a]);
                    }
                    continue;
                }
                let b = loc(nd.b, base);
                live[b] = true;
                if nd.nl & NL_AA != 0 {
                    pairs(dep[a], dep[a]);
                }
                if nd.nl & NL_AB != 0 {
                    pairs(dep[a], dep[b]);
                }
                if nd.nl & NL_BB != 0 {
                    pairs(dep[b], dep[b]);
                }
            }
            PointStructure {
                jacobian,
                hessian: rows[..nz].iter().map(|&r| InputMask(r)).collect(),
                tape_nodes: n,
            }
        })
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
    use super::*;
    use crate::model::PointFunctions;
    use lvsim::math::Scalar;
    use num_dual::Dual2SVec64;

    /// Agreement with num-dual's Dual2SVec64: the same derivative rules, accumulated in a
    /// different order (reverse instead of forward, local partials instead of propagated
    /// second-order parts), so round-off only — a few ulps of the largest term.
    const REL_TOL: f64 = 1e-13;

    /// Every rule the models use (and the rarer ones) on three variables, including
    /// repeated arguments (`a·a`), constants on either side and constant-only subterms.
    fn f<S: Scalar>(x: &[S; 3]) -> [S; 8] {
        let [a, b, c] = *x;
        let two = S::c(2.0);
        [
            a * b - c / a + (b - a) * S::c(0.5) + two - (S::c(3.0) - b) + S::c(1.0) / c,
            a.sin() * b.cos() + c.sin_cos().0 * a.tan() - b.atan2(c) + (a / c).atan2(-b),
            (a * a + b * b + c * c).sqrt() + a.exp() * b.ln() - c.powi(3) + a.powi(-2),
            b.powf(1.7) + c.cbrt() + a.asin() + (a * 0.5).acos() + b.sinh() * c.cosh(),
            (a * b).tanh() + (b + 1.0).asinh() + (c + 2.0).acosh() + (a * 0.3).atanh(),
            a.recip() * b.exp2() + c.log10() + b.log2() + c.log(3.0) + a.ln_1p() + b.exp_m1()
                - (a - c).abs() * c.signum()
                + (a * b * c) / 4.0
                - S::c(1.0) / (b * c),
            -(-a) * S::c(2.0).powf(0.5)
                + c.powf(2.0) * b.powi(2)
                + a.atan()
                + (b / 5.0).sph_j0()
                + c.sph_j1()
                + a.sph_j2()
                + a.mul_add(b, c)
                + (S::c(4.0) * S::c(0.25)).sin() * a,
            {
                let mut y = a;
                y += b;
                y -= c * 0.1;
                y *= a;
                y /= c;
                y += 1.5;
                y -= 0.5;
                y *= 3.0;
                y /= 2.0;
                [a, b, c, y].iter().copied().sum::<S>() + [a, b, y].iter().copied().product::<S>()
            },
        ]
    }

    /// Value, gradient and Hessian of each output of `f` through the tape (unit adjoint
    /// seed per output).
    fn tape_derivatives(x: [f64; 3]) -> Vec<(f64, [f64; 3], [[f64; 3]; 3])> {
        let rec = Recording::begin();
        let xs: [Ad; 3] = std::array::from_fn(|i| rec.variable(x[i]));
        let ys = f(&xs);
        rec.nodes(|nodes, base| {
            let n = nodes.len();
            let mut tan = vec![[0.0; 3]; n];
            forward(nodes, base, &mut tan, &IDENTITY_LANES);
            ys.iter()
                .map(|y| {
                    let mut adj = vec![0.0; n];
                    let mut sadj = vec![[0.0; 3]; n];
                    let mut live = vec![false; n];
                    let mut g = [0.0; 3];
                    let mut h = [[0.0; 3]; 3];
                    if !y.is_constant() {
                        let j = loc(y.i, base);
                        adj[j] = 1.0;
                        live[j] = true;
                        reverse2(nodes, base, &tan, &mut adj, &mut sadj, &mut live);
                        for i in 0..3 {
                            g[i] = adj[i];
                            for c in 0..3 {
                                h[i][c] = sadj[i][c];
                            }
                        }
                        // The forward tangent of the output is the same gradient.
                        for i in 0..3 {
                            let gf = tan[j][i];
                            assert!((gf - g[i]).abs() <= REL_TOL * g[i].abs().max(1.0));
                        }
                    }
                    (y.v, g, h)
                })
                .collect()
        })
        .unwrap()
    }

    /// The sweeps run through `pulp`'s dispatch (the widest instruction set of the CPU) give
    /// bitwise the results of the same sweeps compiled for the baseline instruction set.
    #[test]
    fn dispatched_sweeps_are_bitwise_the_baseline_ones() {
        let x = [0.3, 1.4, 2.2];
        let rec = Recording::begin();
        let xs: [Ad; 3] = std::array::from_fn(|i| rec.variable(x[i]));
        let ys = f(&xs);
        rec.nodes(|nodes, base| {
            let n = nodes.len();
            let (mut t0, mut t1) = (vec![[0.0; 4]; n], vec![[0.0; 4]; n]);
            forward(nodes, base, &mut t0, &IDENTITY_LANES);
            simd().dispatch(Forward {
                nodes,
                base,
                tan: &mut t1,
                lanes: &IDENTITY_LANES,
            });
            assert!(
                t0.iter()
                    .flatten()
                    .zip(t1.iter().flatten())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
            let run = |dispatched: bool| {
                let (mut adj, mut sadj, mut live) =
                    (vec![0.0; n], vec![[0.0; 4]; n], vec![false; n]);
                for y in ys.iter().filter(|y| !y.is_constant()) {
                    let j = loc(y.i, base);
                    adj[j] += 0.7;
                    live[j] = true;
                }
                if dispatched {
                    simd().dispatch(Reverse2 {
                        nodes,
                        base,
                        tan: &t0,
                        adj: &mut adj,
                        sadj: &mut sadj,
                        live: &mut live,
                    });
                } else {
                    reverse2(nodes, base, &t0, &mut adj, &mut sadj, &mut live);
                }
                (adj, sadj)
            };
            let ((a0, s0), (a1, s1)) = (run(false), run(true));
            assert!(a0.iter().zip(&a1).all(|(a, b)| a.to_bits() == b.to_bits()));
            assert!(
                s0.iter()
                    .flatten()
                    .zip(s1.iter().flatten())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
            assert!(
                s0.iter().flatten().any(|v| *v != 0.0),
                "a second-order result to compare"
            );
        })
        .unwrap();
    }

    #[test]
    fn tape_matches_num_dual_dual2() {
        for x in [[0.3, 1.4, 2.2], [-0.6, 0.8, 1.1], [0.9, 2.5, 0.4]] {
            let xr: [Dual2SVec64<3>; 3] =
                std::array::from_fn(|i| Dual2SVec64::from_re(x[i]).derivative(i));
            for (r, (v, g, h)) in f(&xr).iter().zip(tape_derivatives(x)) {
                let gr = r.v1.0.expect("gradient");
                let hr = r.v2.0.expect("Hessian");
                let scale = (0..9).fold(1.0f64, |m, k| m.max(hr[(k / 3, k % 3)].abs()));
                let close = |a: f64, b: f64, s: f64| (a - b).abs() <= REL_TOL * s;
                assert!(close(v, r.re, r.re.abs().max(1.0)), "value {v} vs {}", r.re);
                for i in 0..3 {
                    assert!(
                        close(g[i], gr[i], gr[i].abs().max(1.0)),
                        "∇{i}: {} vs {}",
                        g[i],
                        gr[i]
                    );
                    for j in 0..3 {
                        assert!(
                            close(h[i][j], hr[(i, j)], scale),
                            "x = {x:?}: H({i},{j}): {} vs {}",
                            h[i][j],
                            hr[(i, j)]
                        );
                    }
                }
            }
        }
    }

    /// num-dual has no `%` on its duals: the rule against its definition
    /// `a − trunc(a/b)·b` (first partials 1 and −trunc(a/b), no second ones).
    #[test]
    fn rem_rule() {
        let rec = Recording::begin();
        let (a, b) = (rec.variable(7.3), rec.variable(2.0));
        let mut y = a % b + (a * 2.0) % 3.0;
        y %= Ad::cst(100.0);
        assert_eq!(y.v, 7.3 % 2.0 + 14.6 % 3.0);
        let (g, h) = rec
            .nodes(|nodes, base| {
                let n = nodes.len();
                let mut tan = vec![[0.0; 2]; n];
                forward(nodes, base, &mut tan, &IDENTITY_LANES);
                let (mut adj, mut sadj, mut live) =
                    (vec![0.0; n], vec![[0.0; 2]; n], vec![false; n]);
                let j = loc(y.i, base);
                adj[j] = 1.0;
                live[j] = true;
                reverse2(nodes, base, &tan, &mut adj, &mut sadj, &mut live);
                (
                    [adj[0], adj[1]],
                    [sadj[0][0], sadj[0][1], sadj[1][0], sadj[1][1]],
                )
            })
            .unwrap();
        assert_eq!(g, [1.0 + 2.0, -3.0]);
        assert_eq!(h, [0.0; 4]);
    }

    fn tape_len() -> usize {
        TAPE.with(|t| t.borrow().len())
    }

    #[test]
    fn constants_record_nothing() {
        let rec = Recording::begin();
        let c = Ad::cst(1.5);
        let y = (c * c).sin() + c / 3.0 - c + c.atan2(Ad::cst(2.0)) + c.sqrt().powi(3);
        assert!(y.is_constant());
        assert_eq!(rec.nodes(|n, _| n.len()).unwrap(), 0);
        // Adding a constant to a variable keeps its node; scaling records one.
        let x = rec.variable(0.5);
        let x2 = x + c - 2.0;
        assert_eq!(x2.i, x.i);
        assert_eq!((x2.v - (0.5 + 1.5 - 2.0)).abs(), 0.0);
        let _ = x * c;
        assert_eq!(rec.nodes(|n, _| n.len()).unwrap(), 2);
    }

    /// A toy phase model: `f = [x0·x1, sin(x2) + u], path = [x0 / t], L = [u²]`.
    struct Toy;
    impl PhaseModel for Toy {
        fn dims(&self) -> Dims {
            Dims {
                nx: 3,
                nu: 1,
                np: 1,
                nl: 1,
            }
        }
        fn state_names(&self) -> Vec<String> {
            vec!["a".into(), "b".into(), "c".into()]
        }
        fn control_names(&self) -> Vec<String> {
            vec!["u".into()]
        }
        fn path_names(&self) -> Vec<String> {
            vec!["p".into()]
        }
        fn eval<S: Scalar>(
            &self,
            t: S,
            x: &[S],
            u: &[S],
            f: &mut [S],
            path: &mut [S],
            integrand: &mut [S],
        ) -> Result<(), ModelError> {
            f[0] = x[0] * x[1];
            f[1] = x[2].sin() + u[0];
            f[2] = S::c(4.0);
            path[0] = x[0] / t;
            integrand[0] = u[0] * u[0];
            Ok(())
        }
    }

    #[test]
    fn tape_is_cleared_between_evaluations() {
        let z = [0.5, 1.5, 0.2, -0.3, 2.0];
        let (mut out, mut jac) = ([0.0; 6], [0.0; 30]);
        let before = tape_len();
        Toy.jacobian_tape(&z, &mut out, &mut jac).unwrap();
        assert_eq!(tape_len(), before);
        let first = jac;
        Toy.jacobian_tape(&z, &mut out, &mut jac).unwrap();
        assert_eq!(tape_len(), before);
        assert_eq!(first, jac);
        // Nodes: 5 inputs, x0·x1, sin, + u, x0/t, u·u.
        assert_eq!(Toy.structure(&z).unwrap().tape_nodes, 10);
        assert_eq!(tape_len(), before);
    }

    #[test]
    fn structure_of_toy_model() {
        let s = Toy.structure(&[0.5, 1.5, 0.2, -0.3, 2.0]).unwrap();
        let m = |v: &[usize]| {
            let mut m = InputMask::empty();
            v.iter().for_each(|&i| m.insert(i));
            m
        };
        assert_eq!(
            s.jacobian,
            vec![m(&[0, 1]), m(&[2, 3]), m(&[]), m(&[0, 4]), m(&[3])]
        );
        assert_eq!(
            s.hessian,
            vec![m(&[1, 4]), m(&[0]), m(&[2]), m(&[3]), m(&[0, 4])]
        );
        assert_eq!(s.jacobian_nonzeros(), 7);
        assert_eq!(s.hessian_nonzeros(), 7);
    }

    /// The tape and the num-dual reference agree to round-off (sums in a different order).
    const MODEL_REL_TOL: f64 = 1e-13;

    fn check_toy(z: &[f64; 5]) {
        let (mut out, mut jac) = ([0.0; 5], [0.0; 25]);
        let (mut out_r, mut jac_r) = ([0.0; 5], [0.0; 25]);
        Toy.jacobian_tape(z, &mut out, &mut jac).unwrap();
        Toy.jacobian(z, &mut out_r, &mut jac_r).unwrap();
        let mut out_f = [0.0; 5];
        Toy.values(z, &mut out_f).unwrap();
        assert_eq!(out, out_f, "tape values are the f64 values");
        for (a, r) in out.iter().zip(&out_r).chain(jac.iter().zip(&jac_r)) {
            assert!((a - r).abs() <= MODEL_REL_TOL * r.abs().max(1.0));
        }
        let (w_f, w_p) = ([0.3, -0.7, 2.0], [1.1]);
        let (mut pa, mut ga, mut ha) = (0.0, [0.0; 5], [0.0; 25]);
        let (mut pr, mut gr, mut hr) = (0.0, [0.0; 5], [0.0; 25]);
        Toy.hessian_active(
            InputMask::all(5),
            z,
            3.0,
            &w_f,
            0.4,
            &w_p,
            &mut pa,
            &mut ga,
            &mut ha,
        )
        .unwrap();
        Toy.hessian(z, 3.0, &w_f, 0.4, &w_p, &mut pr, &mut gr, &mut hr)
            .unwrap();
        assert_eq!(pa, pr);
        for (a, r) in ga.iter().zip(&gr).chain(ha.iter().zip(&hr)) {
            assert!(
                (a - r).abs() <= MODEL_REL_TOL * r.abs().max(1.0),
                "{a} vs {r}"
            );
        }
    }

    #[test]
    fn toy_model_matches_reference() {
        check_toy(&[0.5, 1.5, 0.2, -0.3, 2.0]);
    }

    #[test]
    fn works_from_several_threads() {
        let handles: Vec<_> = (0..4)
            .map(|k| {
                std::thread::spawn(move || {
                    for j in 0..50 {
                        let s = 0.1 * f64::from(k) + 0.01 * f64::from(j);
                        check_toy(&[0.5 + s, 1.5 - s, 0.2 * s, -0.3, 2.0 + s]);
                    }
                    tape_len()
                })
            })
            .collect();
        for h in handles {
            assert_eq!(h.join().unwrap(), 0);
        }
    }
}
