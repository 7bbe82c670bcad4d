//! The *aerodynamics* component (paper section 3.4.3, eqs. 32–38).
//!
//! An [`AeroDatabase`] is a coefficient build-up (eq. 35): each of the six coefficients is a
//! sum of [`Term`]s, each term a gridded table ([`AnyTable`]) over any subset of Mach, α, β,
//! altitude, Reynolds number and control-surface deflections, optionally multiplied by a
//! variable (β for sideslip derivatives, the normalized rates p̂, q̂, r̂ for damping
//! derivatives). Angles enter the tables in the unit the table was written in (degrees for
//! most databases): each table axis states its variable and unit ([`AxisInput`]).
//!
//! **Polynomial terms.** Instead of a table, a term may be a polynomial in one input,
//! `p(x) = c0 + c1 x + c2 x² + …` ([`Polynomial`], [`TermSource::Polynomial`]), the form in
//! which many optimal-control benchmarks state their aerodynamics (e.g. Betts' shuttle,
//! C_L and C_D in α̂ = α in degrees). It is evaluated by Horner's rule on the scalar type, so
//! its derivatives are exact and nothing is allocated. A polynomial is valid everywhere unless
//! it has a `valid_range`: then an input outside `[lo, hi]` (in the input's unit) is an error
//! ([`AeroError::OutOfValidRange`]), never an extrapolation. A non-finite input is always an
//! error ([`AeroError::NonFiniteInput`]), as it is for a table. `multiplier`, `factor` and the
//! flap modes apply to a polynomial exactly as to a table (for a flap mode, its input is the
//! flap slot).
//!
//! **Forces** (eq. 32): coefficients are given in one stated set of axes, [`ForceAxes`]: wind
//! axes (C_D, C_Y, C_L along −x_W, y_W, −z_W), stability axes (eq. 26's F_A resolved in S),
//! or body axes (C_X, C_Y, C_Z). They are turned into body axes with the stability/wind
//! frames of eq. 11 at the effective α*, β*.
//!
//! **Moments** (eq. 33) are about the moment reference point (MRP) in body axes, with **one
//! reference length per axis**: eq. 33 uses l_ref for roll and yaw and b_ref for pitch; here
//! `reference_length_m = [roll, pitch, yaw]` makes each explicit. They are transferred to the
//! current CG: `M_cg = M_mrp + (r_mrp − r_cg) × F_B`. The same per-axis lengths normalize the
//! damping rates: p̂ = p·l_roll/(2V), q̂ = q·l_pitch/(2V), r̂ = r·l_yaw/(2V).
//!
//! **Flap mixing** (eqs. 36–38): [`FlapMixer`] maps elevator/aileron commands to left/right
//! flap deflections, δ_fL = δ_e + δ_a, δ_fR = δ_e − δ_a (eq. 36), and back. For databases that
//! give the whole-vehicle coefficient with *both* flaps at one deflection (the paper's SART
//! data), a term in [`TermMode::FlapAverage`] is looked up once per flap and averaged (eq. 37),
//! and [`TermMode::FlapRoll`] computes the roll moment from the differential flap lift
//! (eq. 38). **Eq. 38 as printed sums the two flap lift increments,
//! `½ (b/l)((c_L,fL − c_L,δe) + (c_L,fR − c_L,δe))`, which is symmetric in δ_a and gives no
//! roll at all on a database linear in δ.** The moment of the two increments about the
//! centreline is their *difference*: with the left flap's lift increment at span −y_f and the
//! right flap's at +y_f, `l = y_f (ΔL_L − ΔL_R)`, i.e.
//! `c_l = ½ (y_f/l_ref)((c_L,fL − c_L,δe) − (c_L,fR − c_L,δe)) = ½ (y_f/l_ref)(c_L,fL − c_L,fR)`,
//! positive (right wing down) when the left flap lifts more. That corrected form is
//! implemented; `y_f` (the paper's b_ref in eq. 38: distance from the centreline to the flaps)
//! is the term's `flap_arm_m`.
//!
//! Everything is generic over the scalar: the same build-up runs on `f64` in simulation and on
//! dual numbers in optimization. Evaluation allocates nothing (inputs are fixed-size arrays).

use crate::kinematics::transforms::{t_bs, t_bw};
use crate::math::Rotation;
use crate::math::frames::{Body, Wind};
use crate::math::table::TableError;
use crate::math::table_io::AnyTable;
use crate::math::{Scalar, Vec3};

/// Largest number of control surfaces in one database.
pub const MAX_SURFACES: usize = 8;

/// Problems evaluating or building an aerodynamic database.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AeroError {
    /// A table lookup failed (out of range under an `Error` policy, or a non-finite input).
    #[error("aero database {database}, term {term}: {source}")]
    Lookup {
        /// Database name.
        database: String,
        /// Term name.
        term: String,
        /// The table error.
        source: TableError,
    },
    /// A polynomial term's input is outside the term's `valid_range`.
    #[error(
        "aero database {database}, term {term}: input {value} outside valid_range [{lo}, {hi}]"
    )]
    OutOfValidRange {
        /// Database name.
        database: String,
        /// Term name.
        term: String,
        /// The input, in the polynomial's unit.
        value: f64,
        /// Lower end of the valid range.
        lo: f64,
        /// Upper end of the valid range.
        hi: f64,
    },
    /// A polynomial term's input is NaN or infinite.
    #[error("aero database {database}, term {term}: input {value} is not finite")]
    NonFiniteInput {
        /// Database name.
        database: String,
        /// Term name.
        term: String,
        /// The input, in the polynomial's unit.
        value: f64,
    },
    /// The database definition is inconsistent.
    #[error("aero database {database}: {reason}")]
    Definition {
        /// Database name.
        database: String,
        /// What is wrong.
        reason: String,
    },
}

/// The six coefficients, in build-up order.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum Coefficient {
    /// Axial/drag force coefficient: C_D (wind, stability axes) or C_X (body axes).
    Drag,
    /// Side force coefficient C_Y (all axes).
    Side,
    /// Lift C_L (wind, stability axes) or normal C_Z (body axes).
    Lift,
    /// Rolling moment C_l.
    Roll,
    /// Pitching moment C_m.
    Pitch,
    /// Yawing moment C_n.
    Yaw,
}

impl Coefficient {
    /// Index into a coefficient array `[drag, side, lift, roll, pitch, yaw]`.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Axes in which the force coefficients are given.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum ForceAxes {
    /// Wind (air-path) axes: F_W = q̄S[−C_D, C_Y, −C_L].
    Wind,
    /// Stability axes (eq. 26): F_S = q̄S[−C_D, C_Y, −C_L].
    Stability,
    /// Body axes: F_B = q̄S[C_X, C_Y, C_Z].
    Body,
}

/// An aerodynamic input variable.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum AeroVar {
    /// Mach number.
    Mach,
    /// Effective angle of attack α* (rad).
    Alpha,
    /// Effective sideslip β* (rad).
    Beta,
    /// Altitude (m).
    Altitude,
    /// Reynolds number.
    Reynolds,
    /// Deflection of surface `i` (rad).
    Surface(usize),
    /// The flap slot of a [`TermMode::FlapAverage`] or [`TermMode::FlapRoll`] term: replaced
    /// by the left, then the right flap deflection (rad).
    Flap,
    /// p̂ = p·l_roll/(2V).
    PHat,
    /// q̂ = q·l_pitch/(2V).
    QHat,
    /// r̂ = r·l_yaw/(2V).
    RHat,
}

/// One table axis (or multiplier): which variable, times which factor (e.g. 180/π for an
/// axis in degrees).
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct AxisInput {
    /// The variable.
    pub var: AeroVar,
    /// Factor from the variable's SI value to the table's unit.
    pub scale: f64,
}

impl AxisInput {
    /// Variable in SI / radians.
    pub fn si(var: AeroVar) -> Self {
        Self { var, scale: 1.0 }
    }
    /// Angle variable tabulated in degrees.
    pub fn deg(var: AeroVar) -> Self {
        Self {
            var,
            scale: 180.0 / core::f64::consts::PI,
        }
    }
}

/// How a term combines its table.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum TermMode {
    /// `coefficient += factor · table(axes) · multiplier`.
    Direct,
    /// Eq. 37: `coefficient += factor · ½ (table(δ_fL) + table(δ_fR)) · multiplier`.
    FlapAverage {
        /// Left flap surface index.
        left: usize,
        /// Right flap surface index.
        right: usize,
    },
    /// Eq. 38 (corrected, see the module docs): `C_l += factor · ½ (y_f/l_roll)
    /// (table(δ_fL) − table(δ_fR))`, with the table a lift coefficient.
    FlapRoll {
        /// Left flap surface index.
        left: usize,
        /// Right flap surface index.
        right: usize,
        /// Spanwise distance y_f from the centreline to the flaps' centre of lift (m).
        flap_arm_m: f64,
    },
}

/// A polynomial in one input, `p(x) = Σ c_k x^k`, `x` the input in its stated unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomial {
    /// Coefficients `[c0, c1, c2, …]`, constant term first (at least one, all finite).
    pub coefficients: Vec<f64>,
    /// The input `x` (variable and unit).
    pub input: AxisInput,
    /// `[lo, hi]` (in the input's unit, lo < hi): outside it evaluation is an error. `None`:
    /// valid everywhere.
    pub valid_range: Option<[f64; 2]>,
}

impl Polynomial {
    /// `p(x)` by Horner's rule, `(…(c_n x + c_{n−1}) x + …) x + c0`: n multiplications and
    /// additions on the scalar type, exact derivatives, no allocation. No range check (see
    /// [`AeroDatabase::coefficients`] for the checked use); an empty coefficient list is 0.
    #[inline]
    pub fn eval<S: Scalar>(&self, x: S) -> S {
        let mut rev = self.coefficients.iter().rev();
        let Some(&last) = rev.next() else {
            return S::c(0.0);
        };
        rev.fold(S::c(last), |acc, &c| acc * x + c)
    }

    /// The definition's problems, if any: no coefficients, a non-finite coefficient, or a
    /// valid range that is not finite with lo < hi.
    pub fn check(&self) -> Result<(), String> {
        if self.coefficients.is_empty() {
            return Err("polynomial needs at least one coefficient".into());
        }
        if let Some((k, c)) = self
            .coefficients
            .iter()
            .enumerate()
            .find(|(_, c)| !c.is_finite())
        {
            return Err(format!("polynomial coefficient c{k} = {c} is not finite"));
        }
        if let Some([lo, hi]) = self.valid_range
            && !(lo.is_finite() && hi.is_finite() && lo < hi)
        {
            return Err(format!(
                "valid_range [{lo}, {hi}] must be finite with lo < hi"
            ));
        }
        Ok(())
    }
}

/// Where a term's value comes from.
#[derive(Clone, Debug, PartialEq)]
#[allow(
    clippy::large_enum_variant,
    reason = "terms are built once and stored in a Vec; boxing the table would add an \
              indirection to every lookup for no memory that matters"
)]
pub enum TermSource {
    /// A gridded table and what feeds each of its axes.
    Table {
        /// The table.
        table: AnyTable,
        /// What feeds each table axis, in axis order.
        axes: Vec<AxisInput>,
    },
    /// A polynomial in one input.
    Polynomial(Polynomial),
}

/// One term of the build-up.
#[derive(Clone, Debug, PartialEq)]
pub struct Term {
    /// Name, for outputs and errors (e.g. `"CL_elevon_left"`).
    pub name: String,
    /// Which coefficient it adds to.
    pub coefficient: Coefficient,
    /// Table or polynomial.
    pub source: TermSource,
    /// Optional multiplier (β, p̂, q̂, r̂, …).
    pub multiplier: Option<AxisInput>,
    /// Constant factor (1 for most terms; −1 to reuse a table with opposite sign).
    pub factor: f64,
    /// How the table (or polynomial) is combined.
    pub mode: TermMode,
}

impl Term {
    /// The inputs feeding the source: the table's axes in order, or the polynomial's one input.
    pub fn inputs(&self) -> &[AxisInput] {
        match &self.source {
            TermSource::Table { axes, .. } => axes,
            TermSource::Polynomial(p) => core::slice::from_ref(&p.input),
        }
    }
}

/// A control surface.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// Name (e.g. `"elevon_left"`); signal `delta_<name>_deg`.
    pub name: String,
    /// Deflection limits `[min, max]` (rad).
    pub limits_rad: [f64; 2],
}

impl Surface {
    /// The deflection the surface can reach for a command (position limit).
    pub fn limit(&self, command_rad: f64) -> f64 {
        command_rad.clamp(self.limits_rad[0], self.limits_rad[1])
    }
}

/// Flap mixing of eq. 36 for a left/right flap pair.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct FlapMixer {
    /// Left flap surface index.
    pub left: usize,
    /// Right flap surface index.
    pub right: usize,
}

impl FlapMixer {
    /// Eq. 36: `(δ_fL, δ_fR) = (δ_e + δ_a, δ_e − δ_a)`.
    #[inline]
    pub fn mix<S: Scalar>(elevator: S, aileron: S) -> (S, S) {
        (elevator + aileron, elevator - aileron)
    }
    /// Inverse of eq. 36: `(δ_e, δ_a) = ((δ_fL + δ_fR)/2, (δ_fL − δ_fR)/2)`.
    #[inline]
    pub fn unmix<S: Scalar>(left: S, right: S) -> (S, S) {
        ((left + right) * 0.5, (left - right) * 0.5)
    }
}

/// The aerodynamic state a database is evaluated at.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct AeroInput<S: Scalar = f64> {
    /// Mach number.
    pub mach: S,
    /// Effective angle of attack α* (rad), eq. 11a.
    pub alpha: S,
    /// Effective sideslip β* (rad), eq. 11b.
    pub beta: S,
    /// Airspeed V_air (m/s), eq. 11.
    pub airspeed: S,
    /// Dynamic pressure q̄ = ½ρV_air² (Pa).
    pub qbar: S,
    /// Altitude (m).
    pub altitude: S,
    /// Reynolds number (per reference length; 0 if unused).
    pub reynolds: S,
    /// Body rates used for damping (rad/s), in B: relative to the air mass, which is the
    /// inertial or Earth-relative rate when the wind is steady (the caller's choice, stated).
    pub omega_b: Vec3<Body, S>,
    /// Surface deflections (rad), indexed as the database's surfaces.
    pub deflection: [S; MAX_SURFACES],
}

/// Coefficients and the resulting wrench.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct AeroOutput<S: Scalar = f64> {
    /// `[drag/axial, side, lift/normal, roll, pitch, yaw]` coefficients in the database's axes.
    pub coefficients: [S; 6],
    /// Aerodynamic force in B (N).
    pub force_b: Vec3<Body, S>,
    /// Aerodynamic moment about the CG in B (N·m).
    pub moment_cg_b: Vec3<Body, S>,
}

/// A coefficient build-up with reference geometry.
#[derive(Clone, Debug, PartialEq)]
pub struct AeroDatabase {
    /// Name.
    pub name: String,
    /// Axes of the force coefficients.
    pub force_axes: ForceAxes,
    /// Reference area S_ref (m²).
    pub reference_area_m2: f64,
    /// Reference lengths `[roll, pitch, yaw]` (m) for eq. 33 and the rate normalization.
    pub reference_length_m: [f64; 3],
    /// Moment reference point relative to the body reference point, in B (m).
    pub moment_reference_b: Vec3<Body>,
    /// Control surfaces.
    pub surfaces: Vec<Surface>,
    /// The terms.
    pub terms: Vec<Term>,
}

impl AeroDatabase {
    /// Checks consistency: positive reference values, axis counts matching the tables,
    /// surface indices in range, flap modes with a flap slot, limits ordered.
    pub fn validate(&self) -> Result<(), AeroError> {
        let err = |reason: String| {
            Err(AeroError::Definition {
                database: self.name.clone(),
                reason,
            })
        };
        if !(self.reference_area_m2.is_finite() && self.reference_area_m2 > 0.0) {
            return err(format!(
                "reference_area_m2 = {} must be positive",
                self.reference_area_m2
            ));
        }
        for (k, l) in ["roll", "pitch", "yaw"].iter().zip(self.reference_length_m) {
            if !(l.is_finite() && l > 0.0) {
                return err(format!("reference length ({k}) = {l} must be positive"));
            }
        }
        if self.surfaces.len() > MAX_SURFACES {
            return err(format!(
                "{} surfaces; at most {MAX_SURFACES}",
                self.surfaces.len()
            ));
        }
        for s in &self.surfaces {
            let [lo, hi] = s.limits_rad;
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return err(format!(
                    "surface {}: limits [{lo}, {hi}] not ordered/finite",
                    s.name
                ));
            }
        }
        let n = self.surfaces.len();
        for t in &self.terms {
            match &t.source {
                TermSource::Table { table, axes } => {
                    if axes.len() != table.dims() {
                        return err(format!(
                            "term {}: {} axis inputs for a {}-D table",
                            t.name,
                            axes.len(),
                            table.dims()
                        ));
                    }
                }
                TermSource::Polynomial(p) => {
                    if let Err(reason) = p.check() {
                        return err(format!("term {}: {reason}", t.name));
                    }
                }
            }
            if !t.factor.is_finite() {
                return err(format!(
                    "term {}: factor {} is not finite",
                    t.name, t.factor
                ));
            }
            let flap_slots = t.inputs().iter().filter(|a| a.var == AeroVar::Flap).count();
            let uses = t.inputs().iter().chain(t.multiplier.iter());
            for a in uses {
                if let AeroVar::Surface(i) = a.var
                    && i >= n
                {
                    return err(format!("term {}: surface index {i} out of range", t.name));
                }
            }
            match t.mode {
                TermMode::Direct => {
                    if flap_slots != 0 {
                        return err(format!("term {}: flap slot in a direct term", t.name));
                    }
                }
                TermMode::FlapAverage { left, right } | TermMode::FlapRoll { left, right, .. } => {
                    if flap_slots != 1 || left >= n || right >= n {
                        return err(format!(
                            "term {}: flap terms need exactly one flap axis and valid flap surfaces",
                            t.name
                        ));
                    }
                    if let TermMode::FlapRoll { flap_arm_m, .. } = t.mode
                        && (t.coefficient != Coefficient::Roll || !flap_arm_m.is_finite())
                    {
                        return err(format!(
                            "term {}: flap roll term must add to Roll with a finite arm",
                            t.name
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// Whether the build-up reads the aerodynamic angles α*, β* of its [`AeroInput`]: a
    /// table axis, polynomial input or multiplier is `alpha` or `beta`, or the force
    /// coefficients are in stability axes (T_BS(α)). When not (e.g. a drag coefficient over
    /// Mach alone, in wind axes with T_BW given), the angles may be NaN in the input: the
    /// rates-only evaluation then skips their `atan2` and `asin`.
    pub fn reads_aero_angles(&self) -> bool {
        self.force_axes == ForceAxes::Stability
            || self.terms.iter().any(|t| {
                t.inputs()
                    .iter()
                    .chain(t.multiplier.iter())
                    .any(|a| matches!(a.var, AeroVar::Alpha | AeroVar::Beta))
            })
    }

    #[inline]
    fn var<S: Scalar>(&self, v: AeroVar, i: &AeroInput<S>, flap: S) -> S {
        let two_v = i.airspeed * 2.0;
        match v {
            AeroVar::Mach => i.mach,
            AeroVar::Alpha => i.alpha,
            AeroVar::Beta => i.beta,
            AeroVar::Altitude => i.altitude,
            AeroVar::Reynolds => i.reynolds,
            AeroVar::Surface(k) => i.deflection[k],
            AeroVar::Flap => flap,
            AeroVar::PHat => i.omega_b.x() * self.reference_length_m[0] / two_v,
            AeroVar::QHat => i.omega_b.y() * self.reference_length_m[1] / two_v,
            AeroVar::RHat => i.omega_b.z() * self.reference_length_m[2] / two_v,
        }
    }

    #[inline(always)]
    fn lookup<S: Scalar>(&self, t: &Term, i: &AeroInput<S>, flap: S) -> Result<S, AeroError> {
        match &t.source {
            TermSource::Table { table, axes } => {
                // Only the table's own coordinates are computed (no loop over the axes, in
                // which the compiler would compute every variable for every axis).
                let x = |k: usize| {
                    axes.get(k)
                        .map_or(S::c(0.0), |a| self.var(a.var, i, flap) * a.scale)
                };
                table.eval_with(x).map_err(|source| AeroError::Lookup {
                    database: self.name.clone(),
                    term: t.name.clone(),
                    source,
                })
            }
            TermSource::Polynomial(p) => {
                let x = self.var(p.input.var, i, flap) * p.input.scale;
                let v = x.value();
                if !v.is_finite() {
                    return Err(AeroError::NonFiniteInput {
                        database: self.name.clone(),
                        term: t.name.clone(),
                        value: v,
                    });
                }
                if let Some([lo, hi]) = p.valid_range
                    && !(lo <= v && v <= hi)
                {
                    return Err(AeroError::OutOfValidRange {
                        database: self.name.clone(),
                        term: t.name.clone(),
                        value: v,
                        lo,
                        hi,
                    });
                }
                Ok(p.eval(x))
            }
        }
    }

    /// Build-up of the six coefficients (eq. 35, with eqs. 37–38 for flap terms). Inlined
    /// into [`AeroDatabase::evaluate_in`] (and so into the derivative).
    #[inline(always)]
    pub fn coefficients<S: Scalar>(&self, i: &AeroInput<S>) -> Result<[S; 6], AeroError> {
        let mut c = [S::c(0.0); 6];
        let zero = S::c(0.0);
        for t in &self.terms {
            let value = match t.mode {
                TermMode::Direct => self.lookup(t, i, zero)?,
                TermMode::FlapAverage { left, right } => {
                    (self.lookup(t, i, i.deflection[left])?
                        + self.lookup(t, i, i.deflection[right])?)
                        * 0.5
                }
                TermMode::FlapRoll {
                    left,
                    right,
                    flap_arm_m,
                } => {
                    (self.lookup(t, i, i.deflection[left])?
                        - self.lookup(t, i, i.deflection[right])?)
                        * (0.5 * flap_arm_m / self.reference_length_m[0])
                }
            };
            let m = match t.multiplier {
                Some(a) => self.var(a.var, i, zero) * a.scale,
                None => S::c(1.0),
            };
            c[t.coefficient.index()] += value * m * t.factor;
        }
        Ok(c)
    }

    /// Coefficients, force in B (eq. 32 through the stability/wind frames of eq. 11) and
    /// moment about the CG `cg_b` (eq. 33 plus the MRP → CG transfer).
    pub fn evaluate<S: Scalar>(
        &self,
        i: &AeroInput<S>,
        cg_b: &Vec3<Body, S>,
    ) -> Result<AeroOutput<S>, AeroError> {
        self.evaluate_in(i, None, cg_b)
    }

    /// As [`AeroDatabase::evaluate`], with T_BW given (`Some`: the wind frame of `i.alpha`,
    /// `i.beta`, e.g. from [`crate::kinematics::transforms::t_bw_from_v_air_body`]) instead of
    /// built from the angles. Inlined into the derivative (no copy of the output through
    /// memory per evaluation).
    #[inline(always)]
    pub fn evaluate_in<S: Scalar>(
        &self,
        i: &AeroInput<S>,
        t_bw_given: Option<Rotation<Wind, Body, S>>,
        cg_b: &Vec3<Body, S>,
    ) -> Result<AeroOutput<S>, AeroError> {
        let c = self.coefficients(i)?;
        let (alpha, beta) = (i.alpha, i.beta);
        Ok(wrench_in_wind_frame(
            self.force_axes,
            self.reference_area_m2,
            self.reference_length_m,
            &self.moment_reference_b,
            c,
            i.qbar,
            alpha,
            || t_bw_given.unwrap_or_else(|| t_bw(alpha, beta)),
            cg_b,
        ))
    }

    /// Registers this database's signals: `CD CY CL Cl Cm Cn` (or `CX CY CZ …` in body axes),
    /// `mach`, `alpha_deg`, `beta_deg`, `qbar_Pa` and `delta_<surface>_deg`, prefixed by
    /// `prefix` (e.g. `"first."`, or `""` for a single-body vehicle).
    pub fn register_signals(
        &self,
        prefix: &str,
        catalogue: &mut crate::output::Catalogue,
    ) -> Result<AeroSignals, crate::output::SignalError> {
        let names: [&str; 6] = match self.force_axes {
            ForceAxes::Body => ["CX", "CY", "CZ", "Cl", "Cm", "Cn"],
            _ => ["CD", "CY", "CL", "Cl", "Cm", "Cn"],
        };
        let mut coefficients = [crate::output::SignalId(0); 6];
        for (slot, n) in coefficients.iter_mut().zip(names) {
            *slot = catalogue.register(&format!("{prefix}{n}"))?;
        }
        let mut surfaces = Vec::new();
        for s in &self.surfaces {
            surfaces.push(catalogue.register(&format!("{prefix}delta_{}_deg", s.name))?);
        }
        Ok(AeroSignals {
            coefficients,
            mach: catalogue.register(&format!("{prefix}mach"))?,
            alpha_deg: catalogue.register(&format!("{prefix}alpha_deg"))?,
            beta_deg: catalogue.register(&format!("{prefix}beta_deg"))?,
            qbar_pa: catalogue.register(&format!("{prefix}qbar_Pa"))?,
            surfaces,
        })
    }

    /// Index of the surface called `name`.
    pub fn surface_index(&self, name: &str) -> Option<usize> {
        self.surfaces.iter().position(|s| s.name == name)
    }
}

/// Signal ids of one aerodynamics component (see [`AeroDatabase::register_signals`]).
#[derive(Clone, Debug, PartialEq)]
pub struct AeroSignals {
    /// Coefficients in build-up order.
    pub coefficients: [crate::output::SignalId; 6],
    /// Mach number.
    pub mach: crate::output::SignalId,
    /// α* (deg).
    pub alpha_deg: crate::output::SignalId,
    /// β* (deg).
    pub beta_deg: crate::output::SignalId,
    /// Dynamic pressure (Pa).
    pub qbar_pa: crate::output::SignalId,
    /// Surface deflections (deg), in surface order.
    pub surfaces: Vec<crate::output::SignalId>,
}

impl AeroSignals {
    /// Writes one evaluation's signals.
    pub fn publish(
        &self,
        input: &AeroInput<f64>,
        out: &AeroOutput<f64>,
        rec: &mut crate::output::Record,
    ) {
        for (id, c) in self.coefficients.iter().zip(out.coefficients) {
            rec.set(*id, c);
        }
        rec.set(self.mach, input.mach);
        rec.set(self.alpha_deg, input.alpha.to_degrees());
        rec.set(self.beta_deg, input.beta.to_degrees());
        rec.set(self.qbar_pa, input.qbar);
        for (id, d) in self.surfaces.iter().zip(input.deflection) {
            rec.set(*id, d.to_degrees());
        }
    }
}

/// Force and moment from the six coefficients `[drag/axial, side, lift/normal, roll, pitch,
/// yaw]` given in `force_axes`: force in B by eq. 32 through the stability/wind frames of
/// eq. 11 at α*, β* (`alpha`, `beta`, rad), moment about the MRP by eq. 33 with one reference
/// length per axis (`reference_length_m = [roll, pitch, yaw]`), transferred to the CG:
/// `M_cg = M_mrp + (r_mrp − r_cg) × F_B`. Positions are relative to the body reference point,
/// in B (m); `qbar` in Pa. Shared by [`AeroDatabase::evaluate`] and other coefficient sources
/// (e.g. DAVE-ML models, [`crate::vehicle::daveml`]).
#[inline]
pub fn wrench_from_coefficients<S: Scalar>(
    force_axes: ForceAxes,
    reference_area_m2: f64,
    reference_length_m: [f64; 3],
    moment_reference_b: &Vec3<Body>,
    coefficients: [S; 6],
    qbar: S,
    alpha: S,
    beta: S,
    cg_b: &Vec3<Body, S>,
) -> AeroOutput<S> {
    wrench_in_wind_frame(
        force_axes,
        reference_area_m2,
        reference_length_m,
        moment_reference_b,
        coefficients,
        qbar,
        alpha,
        || t_bw(alpha, beta),
        cg_b,
    )
}

/// [`wrench_from_coefficients`] with T_BW from `t_bw_of` (called only for wind-axes
/// coefficients). Inlined into the derivative (no call, no copy of the output through memory).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn wrench_in_wind_frame<S: Scalar, F: FnOnce() -> Rotation<Wind, Body, S>>(
    force_axes: ForceAxes,
    reference_area_m2: f64,
    reference_length_m: [f64; 3],
    moment_reference_b: &Vec3<Body>,
    coefficients: [S; 6],
    qbar: S,
    alpha: S,
    t_bw_of: F,
    cg_b: &Vec3<Body, S>,
) -> AeroOutput<S> {
    let c = coefficients;
    let qs = qbar * reference_area_m2;
    let force_b = match force_axes {
        ForceAxes::Wind => t_bw_of() * Vec3::new(-c[0] * qs, c[1] * qs, -c[2] * qs),
        ForceAxes::Stability => t_bs(alpha) * Vec3::new(-c[0] * qs, c[1] * qs, -c[2] * qs),
        ForceAxes::Body => Vec3::new(c[0] * qs, c[1] * qs, c[2] * qs),
    };
    let [lr, lp, ly] = reference_length_m;
    let m_mrp = Vec3::new(c[3] * qs * lr, c[4] * qs * lp, c[5] * qs * ly);
    let arm = moment_reference_b.lift::<S>() - *cg_b;
    AeroOutput {
        coefficients: c,
        force_b,
        moment_cg_b: m_mrp + arm.cross(&force_b),
    }
}

/// The aerodynamics of a stage: a coefficient build-up from tables, or a DAVE-ML model. Both
/// produce coefficients in the same order and the same wrench through
/// [`wrench_from_coefficients`].
#[derive(Clone, Debug, PartialEq)]
pub enum AeroModel {
    /// Build-up over gridded tables (eq. 35).
    BuildUp(AeroDatabase),
    /// A DAVE-ML (AIAA S-119) model.
    DaveMl(Box<crate::vehicle::daveml::DaveAero>),
}

impl AeroModel {
    /// Whether the model reads α*, β* ([`AeroDatabase::reads_aero_angles`]; a DAVE-ML model
    /// is taken to read them).
    pub fn reads_aero_angles(&self) -> bool {
        match self {
            AeroModel::BuildUp(db) => db.reads_aero_angles(),
            AeroModel::DaveMl(_) => true,
        }
    }

    /// Coefficients, force in B and moment about the CG.
    pub fn evaluate<S: Scalar>(
        &self,
        i: &AeroInput<S>,
        cg_b: &Vec3<Body, S>,
    ) -> Result<AeroOutput<S>, AeroModelError> {
        self.evaluate_in(i, None, cg_b)
    }

    /// As [`AeroModel::evaluate`], with T_BW given for a build-up
    /// ([`AeroDatabase::evaluate_in`]; a DAVE-ML model builds its own). Inlined into the
    /// derivative (no copy of the output through memory per evaluation).
    #[inline(always)]
    pub fn evaluate_in<S: Scalar>(
        &self,
        i: &AeroInput<S>,
        t_bw_given: Option<Rotation<Wind, Body, S>>,
        cg_b: &Vec3<Body, S>,
    ) -> Result<AeroOutput<S>, AeroModelError> {
        match self {
            AeroModel::BuildUp(db) => Ok(db.evaluate_in(i, t_bw_given, cg_b)?),
            AeroModel::DaveMl(d) => Ok(d.evaluate(i, cg_b)?),
        }
    }
}

/// Evaluation failure of an [`AeroModel`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AeroModelError {
    /// From a table build-up.
    #[error(transparent)]
    BuildUp(#[from] AeroError),
    /// From a DAVE-ML model.
    #[error(transparent)]
    DaveMl(#[from] crate::vehicle::daveml::DaveEvalError),
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A one-term database `C_D = p(input)` (a constant polynomial) with an optional
    /// multiplier, in `axes`.
    fn db(input: AeroVar, multiplier: Option<AeroVar>, axes: ForceAxes) -> AeroDatabase {
        AeroDatabase {
            name: "t".into(),
            force_axes: axes,
            reference_area_m2: 1.0,
            reference_length_m: [1.0; 3],
            moment_reference_b: Vec3::zeros(),
            surfaces: Vec::new(),
            terms: vec![Term {
                name: "CD".into(),
                coefficient: Coefficient::Drag,
                source: TermSource::Polynomial(Polynomial {
                    coefficients: vec![0.1],
                    input: AxisInput::si(input),
                    valid_range: None,
                }),
                multiplier: multiplier.map(AxisInput::si),
                factor: 1.0,
                mode: TermMode::Direct,
            }],
        }
    }

    /// The angles are read through an input, a multiplier or stability axes, and only then.
    #[test]
    fn reads_aero_angles_through_inputs_multipliers_and_stability_axes() {
        use AeroVar::{Alpha, Beta, Mach, QHat};
        assert!(!db(Mach, None, ForceAxes::Wind).reads_aero_angles());
        assert!(!db(Mach, Some(QHat), ForceAxes::Body).reads_aero_angles());
        assert!(db(Alpha, None, ForceAxes::Wind).reads_aero_angles());
        assert!(db(Mach, Some(Beta), ForceAxes::Wind).reads_aero_angles());
        assert!(db(Mach, None, ForceAxes::Stability).reads_aero_angles());
        assert!(AeroModel::BuildUp(db(Beta, None, ForceAxes::Body)).reads_aero_angles());
        assert!(!AeroModel::BuildUp(db(Mach, None, ForceAxes::Body)).reads_aero_angles());
    }
}
