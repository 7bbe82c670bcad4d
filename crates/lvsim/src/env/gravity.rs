//! Gravity models (paper section 3.1, "world" component; eqs. 25–26) and the EGM96 geoid.
//!
//! The paper's *world* component supplies the gravity acceleration vector `g` that enters the
//! translational dynamics as `F_G = m g` resolved in N (eq. 26). Section 3.1 offers a point-mass
//! formulation, "more accurate" zonal models and EGM96; this module provides all of them behind
//! one trait, [`GravityModel`], and a statically dispatched enum, [`GravityField`], that a
//! configuration selects by name ([`GravityField::from_name`]).
//!
//! # Conventions
//! - *Gravitation* is the attraction of the planet's mass alone: `g_grav = ∇V` with the
//!   potential `V = μ/r + …` (positive, geodesy sign convention), resolved in E for a position
//!   `r_E` relative to the planet's centre of mass, resolved in E (m). This is what every
//!   [`GravityModel::gravitation`] returns and what the NESC check cases call `localGravity`.
//! - *Gravity* adds the centrifugal term of the rotating frame,
//!   `g = g_grav − ω_E × (ω_E × r_E)` with `ω_E = [0, 0, ω]` ([`centrifugal_acceleration`]),
//!   which is what a plumb line measures and what the geoid is an equipotential of. Use it in
//!   equations of motion written in the rotating frame E; in the inertial frame I use
//!   gravitation only (the centrifugal and Coriolis terms then come from the kinematics).
//! - Resolving in N uses `T_NE` from geodetic latitude and longitude (eq. 6b), resolving in I
//!   uses `T_EI` (eq. 6a) from the epoch's Earth rotation angle.
//! - All models are generic over [`Scalar`]: the same code gives `f64` values and exact
//!   derivatives (e.g. the gravity gradient `∂g/∂r` with `Dual64`).
//!
//! # Models
//! | model | type | name in configuration |
//! |---|---|---|
//! | point mass `−μ r/r³` | [`PointMass`] | `point_mass` |
//! | oblate planet, J2 closed form | [`ZonalJ2`] | `j2` |
//! | J2 + J3 + J4 closed forms | [`ZonalJ2J3J4`] | `j2j3j4` |
//! | fully normalized spherical harmonics (EGM96 `.cof`), Pines' algorithm | [`SphericalHarmonics`] | `spherical_harmonics` (alias `egm96`) |
//!
//! The spherical-harmonic model reads GMAT `.cof` coefficient files ([`GravityCoefficients`],
//! [`parse_cof_file`]); the repository ships EGM96 to degree and order 70 as
//! `data/gravity/EGM96low.cof`. [`Egm96Geoid`] computes the geoid undulation from the same
//! coefficients (Bruns' formula) and the altitude above mean sea level.
//!
//! # Example
//! ```
//! use lvsim::env::gravity::{Egm96Geoid, GravityField, GravityModel, parse_cof_file};
//! use lvsim::math::{Vec3, frames::Ecef};
//! use lvsim::world::{Planet, ellipsoid::GeodeticPosition};
//! # fn main() -> Result<(), lvsim::env::gravity::GravityError> {
//! let cof = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
//!     .join("../../data/gravity/EGM96low.cof");
//! let planet = Planet::WGS84;
//! // Selected by name, as a configuration would: EGM96 truncated to degree and order 8.
//! let egm = GravityField::from_name("egm96", &planet, Some(&cof), Some(8), None)?;
//! let j2 = GravityField::from_name("j2", &planet, None, None, None)?;
//! let r_e: Vec3<Ecef> = Vec3::new(6_378_137.0 + 10_000.0, 0.0, 0.0);
//! let dg = (egm.gravitation(&r_e) - j2.gravitation(&r_e)).norm();
//! assert!(dg < 1e-3); // higher harmonics: below 100 mGal
//! // Gravity (with centrifugal term) in NED at a geodetic position:
//! let pos = GeodeticPosition::new(0.5_f64, 0.2, 1000.0);
//! let g_n = egm.gravity_ned_at(&pos, &planet);
//! assert!((g_n.z() - 9.80).abs() < 0.02);
//! // Altitude above mean sea level from the geoid:
//! let geoid = Egm96Geoid::new(&parse_cof_file(&cof)?, 70)?;
//! let h_msl = geoid.altitude_msl(&pos);
//! assert!((h_msl - pos.alt).abs() < 120.0);
//! # Ok(())
//! # }
//! ```
//!
//! # Singularities and limits
//! Point-mass and zonal closed forms are singular only at `r = 0`. The spherical-harmonic
//! evaluation uses Cartesian direction cosines (Pines) and has **no** singularity at the poles;
//! it is valid outside the Brillouin sphere (`r ≥ R`; inside it the series is evaluated but does
//! not represent the field). Evaluating any model at `r = 0` returns non-finite values; callers
//! must not integrate through the centre of the planet.

mod cof;
mod geoid;
mod harmonics;
mod point_mass;
mod zonal;

use std::path::{Path, PathBuf};
use std::str::FromStr;

use crate::math::frames::{Ecef, Eci, Ned};
use crate::math::{Rotation, Scalar, Vec3};
use crate::world::Planet;
use crate::world::ellipsoid::{Ellipsoid, GeodeticPosition};

pub use cof::{GravityCoefficients, parse_cof_file, parse_cof_str};
pub use geoid::{EGM96_ZERO_DEGREE_TERM_M, Egm96Geoid, NormalGravityField};
pub use harmonics::{MAX_SUPPORTED_DEGREE, SphericalHarmonics};
pub use point_mass::PointMass;
pub use zonal::{ZonalJ2, ZonalJ2J3J4};

/// Errors of the gravity module: coefficient files, model construction and selection.
#[derive(Debug, thiserror::Error)]
pub enum GravityError {
    /// The coefficient file does not exist.
    #[error("gravity coefficient file not found: {path}")]
    FileNotFound {
        /// The path that was opened.
        path: PathBuf,
    },
    /// The coefficient file exists but could not be read.
    #[error("cannot read gravity coefficient file {path}: {source}")]
    Io {
        /// The path that was opened.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A line could not be parsed.
    #[error("{path}:{line}: malformed line: {what}")]
    MalformedLine {
        /// File (or source name) being parsed.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        what: String,
    },
    /// The file ends before all announced data were read (no `END` record, or coefficients
    /// missing for degrees/orders announced in the `POTFIELD` header).
    #[error("{path}: truncated coefficient file: {what}")]
    Truncated {
        /// File being parsed.
        path: PathBuf,
        /// What is missing.
        what: String,
    },
    /// A coefficient's degree or order lies outside the range the header announces
    /// (or `m > n`, or `n < 2`).
    #[error(
        "{path}:{line}: coefficient degree/order ({n}, {m}) out of range (header: degree {max_degree}, order {max_order}; need 2 <= n, m <= n)"
    )]
    DegreeOutOfRange {
        /// File being parsed.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Degree read.
        n: i64,
        /// Order read.
        m: i64,
        /// Maximum degree of the header.
        max_degree: usize,
        /// Maximum order of the header.
        max_order: usize,
    },
    /// A coefficient (or header constant) is NaN or infinite.
    #[error("{path}:{line}: non-finite {what}")]
    NonFinite {
        /// File being parsed.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Which value (e.g. `C(3,1)`, `GM`).
        what: String,
    },
    /// A required header record is missing (the `POTFIELD` line with μ and R).
    #[error("{path}: missing required header: {what}")]
    MissingHeader {
        /// File being parsed.
        path: PathBuf,
        /// Which header and why it is needed.
        what: String,
    },
    /// A model was requested to a higher degree/order than the coefficients provide (or than
    /// the evaluation supports).
    #[error(
        "requested degree {degree} / order {order} exceeds what is available (degree {available_degree}, order {available_order}) for {source_name}"
    )]
    DegreeTooHigh {
        /// Requested degree.
        degree: usize,
        /// Requested order.
        order: usize,
        /// Maximum available degree.
        available_degree: usize,
        /// Maximum available order.
        available_order: usize,
        /// Where the coefficients came from.
        source_name: String,
    },
    /// The requested order exceeds the requested degree.
    #[error("requested order {order} exceeds requested degree {degree}")]
    OrderAboveDegree {
        /// Requested degree.
        degree: usize,
        /// Requested order.
        order: usize,
    },
    /// A configuration names a model that does not exist.
    #[error(
        "unknown gravity model '{name}' (expected one of: point_mass, j2, j2j3j4, spherical_harmonics, egm96)"
    )]
    UnknownModel {
        /// The name given.
        name: String,
    },
    /// A spherical-harmonic model was selected without a coefficient file.
    #[error("gravity model '{name}' needs a coefficient file (.cof) but none was given")]
    MissingCoefficientFile {
        /// The model name given.
        name: String,
    },
}

/// A gravitational field of a planet, evaluated at ECEF positions.
///
/// Implementors provide the gravitation and its potential; the provided methods add the
/// centrifugal term and change the resolving frame. All methods are allocation-free.
///
/// The methods are generic over the scalar, so the trait is not object-safe by design (no
/// `dyn GravityModel`): select a model at run time with the enum [`GravityField`].
pub trait GravityModel {
    /// Gravitational acceleration `∇V` (m/s²) at `r_e`, the position relative to the planet's
    /// centre resolved in E (m); resolved in E. No centrifugal term.
    fn gravitation<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> Vec3<Ecef, S>;

    /// Gravitational potential `V` (m²/s², positive: `V = μ/r` for a point mass) at `r_e`.
    fn potential<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> S;

    /// Gravity in E: gravitation plus the centrifugal acceleration of the planet's rotation
    /// (`planet.rotation_rate_rad_s` about z_E), `g = ∇V − ω × (ω × r)` (m/s²).
    #[inline]
    fn gravity<S: Scalar>(&self, r_e: &Vec3<Ecef, S>, planet: &Planet) -> Vec3<Ecef, S> {
        self.gravitation(r_e) + centrifugal_acceleration(r_e, planet.rotation_rate_rad_s)
    }

    /// Gravitation resolved in N: `T_NE ∇V`, with `t_ne` from geodetic latitude/longitude
    /// (eq. 6b; e.g. [`GeodeticPosition::t_ne`]).
    #[inline]
    fn gravitation_ned<S: Scalar>(
        &self,
        r_e: &Vec3<Ecef, S>,
        t_ne: &Rotation<Ecef, Ned, S>,
    ) -> Vec3<Ned, S> {
        t_ne.apply(&self.gravitation(r_e))
    }

    /// Gravity (with centrifugal term) resolved in N: `T_NE g` (the paper's `g` of eq. 26 for
    /// equations of motion relative to the rotating Earth).
    #[inline]
    fn gravity_ned<S: Scalar>(
        &self,
        r_e: &Vec3<Ecef, S>,
        t_ne: &Rotation<Ecef, Ned, S>,
        planet: &Planet,
    ) -> Vec3<Ned, S> {
        t_ne.apply(&self.gravity(r_e, planet))
    }

    /// Gravity (with centrifugal term) in N at a geodetic position on `planet`'s ellipsoid:
    /// computes `r_E` (eq. 3) and `T_NE` (eq. 6b) from latitude, longitude and altitude.
    #[inline]
    fn gravity_ned_at<S: Scalar>(
        &self,
        pos: &GeodeticPosition<S>,
        planet: &Planet,
    ) -> Vec3<Ned, S> {
        let r_e = pos.to_ecef(&Ellipsoid::of(planet));
        self.gravity_ned(&r_e, &pos.t_ne(), planet)
    }

    /// Gravitation resolved in I for an inertial position `r_i` (m): `T_EIᵀ ∇V(T_EI r_i)`,
    /// with `t_ei` the Earth rotation at the epoch (eq. 6a, [`crate::kinematics::transforms::t_ei`]).
    #[inline]
    fn gravitation_eci<S: Scalar>(
        &self,
        r_i: &Vec3<Eci, S>,
        t_ei: &Rotation<Eci, Ecef, S>,
    ) -> Vec3<Eci, S> {
        let r_e = t_ei.apply(r_i);
        t_ei.transpose().apply(&self.gravitation(&r_e))
    }
}

/// Centrifugal acceleration `−ω × (ω × r)` (m/s²) of a frame rotating at `omega_rad_s` about
/// z_E, at `r_e` (m): `ω² [x, y, 0]`, resolved in E.
#[inline]
pub fn centrifugal_acceleration<S: Scalar>(r_e: &Vec3<Ecef, S>, omega_rad_s: f64) -> Vec3<Ecef, S> {
    let w2 = omega_rad_s * omega_rad_s;
    Vec3::new(r_e.x() * w2, r_e.y() * w2, S::c(0.0))
}

/// The paper's simplified option (section 3.4.1): keep only the down component of a
/// NED-resolved gravity vector, `[0, 0, g_z]`.
#[inline]
pub fn down_only<S: Scalar>(g_n: &Vec3<Ned, S>) -> Vec3<Ned, S> {
    Vec3::new(S::c(0.0), S::c(0.0), g_n.z())
}

/// Names of the selectable gravity models (the configuration vocabulary).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum GravityKind {
    /// `point_mass`: [`PointMass`].
    PointMass,
    /// `j2`: [`ZonalJ2`].
    J2,
    /// `j2j3j4`: [`ZonalJ2J3J4`].
    J2J3J4,
    /// `spherical_harmonics` or `egm96`: [`SphericalHarmonics`] from a `.cof` file.
    SphericalHarmonics,
}

impl GravityKind {
    /// The canonical configuration name.
    pub fn name(self) -> &'static str {
        match self {
            GravityKind::PointMass => "point_mass",
            GravityKind::J2 => "j2",
            GravityKind::J2J3J4 => "j2j3j4",
            GravityKind::SphericalHarmonics => "spherical_harmonics",
        }
    }
}

impl FromStr for GravityKind {
    type Err = GravityError;
    fn from_str(s: &str) -> Result<Self, GravityError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "point_mass" => Ok(GravityKind::PointMass),
            "j2" => Ok(GravityKind::J2),
            "j2j3j4" => Ok(GravityKind::J2J3J4),
            "spherical_harmonics" | "egm96" => Ok(GravityKind::SphericalHarmonics),
            _ => Err(GravityError::UnknownModel { name: s.to_owned() }),
        }
    }
}

/// Every gravity model, dispatched statically (a `match`, no boxing): what a simulation holds
/// when the model is chosen by configuration.
#[derive(Clone, Debug)]
pub enum GravityField {
    /// Point mass.
    PointMass(PointMass),
    /// J2 closed form.
    J2(ZonalJ2),
    /// J2, J3, J4 closed forms.
    J2J3J4(ZonalJ2J3J4),
    /// Spherical harmonics (Pines).
    SphericalHarmonics(SphericalHarmonics),
}

impl GravityField {
    /// Builds the model `name` (see [`GravityKind`]) for `planet`. The spherical-harmonic model
    /// reads `cof_path` and is truncated to `degree`/`order` (`None`: the file's maximum); the
    /// closed-form models ignore these arguments and take μ, a and J_n from `planet`.
    pub fn from_name(
        name: &str,
        planet: &Planet,
        cof_path: Option<&Path>,
        degree: Option<usize>,
        order: Option<usize>,
    ) -> Result<Self, GravityError> {
        let kind: GravityKind = name.parse()?;
        Ok(match kind {
            GravityKind::PointMass => GravityField::PointMass(PointMass::of(planet)),
            GravityKind::J2 => GravityField::J2(ZonalJ2::of(planet)),
            GravityKind::J2J3J4 => GravityField::J2J3J4(ZonalJ2J3J4::of(planet)),
            GravityKind::SphericalHarmonics => {
                let path = cof_path.ok_or_else(|| GravityError::MissingCoefficientFile {
                    name: name.to_owned(),
                })?;
                let coeffs = parse_cof_file(path)?;
                let degree = degree.unwrap_or(coeffs.max_degree());
                let order = order.unwrap_or(degree.min(coeffs.max_order()));
                GravityField::SphericalHarmonics(SphericalHarmonics::new(&coeffs, degree, order)?)
            }
        })
    }

    /// Which kind of model this is.
    pub fn kind(&self) -> GravityKind {
        match self {
            GravityField::PointMass(_) => GravityKind::PointMass,
            GravityField::J2(_) => GravityKind::J2,
            GravityField::J2J3J4(_) => GravityKind::J2J3J4,
            GravityField::SphericalHarmonics(_) => GravityKind::SphericalHarmonics,
        }
    }
}

impl GravityModel for GravityField {
    // Inlined into the environment evaluation (so into the derivative) with the zonal
    // models below: no call per evaluation.
    #[inline(always)]
    fn gravitation<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> Vec3<Ecef, S> {
        match self {
            GravityField::PointMass(m) => m.gravitation(r_e),
            GravityField::J2(m) => m.gravitation(r_e),
            GravityField::J2J3J4(m) => m.gravitation(r_e),
            GravityField::SphericalHarmonics(m) => m.gravitation(r_e),
        }
    }

    #[inline]
    fn potential<S: Scalar>(&self, r_e: &Vec3<Ecef, S>) -> S {
        match self {
            GravityField::PointMass(m) => m.potential(r_e),
            GravityField::J2(m) => m.potential(r_e),
            GravityField::J2J3J4(m) => m.potential(r_e),
            GravityField::SphericalHarmonics(m) => m.potential(r_e),
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in [
            GravityKind::PointMass,
            GravityKind::J2,
            GravityKind::J2J3J4,
            GravityKind::SphericalHarmonics,
        ] {
            assert_eq!(k.name().parse::<GravityKind>().unwrap(), k);
        }
        assert_eq!(
            "EGM96".parse::<GravityKind>().unwrap(),
            GravityKind::SphericalHarmonics
        );
        assert!(matches!(
            "j5".parse::<GravityKind>(),
            Err(GravityError::UnknownModel { .. })
        ));
        assert!(matches!(
            GravityField::from_name("egm96", &Planet::WGS84, None, None, None),
            Err(GravityError::MissingCoefficientFile { .. })
        ));
    }

    #[test]
    fn centrifugal_is_minus_omega_cross_omega_cross_r() {
        let w = 7.292115e-5;
        let r = Vec3::<Ecef>::new(4.0e6, -3.0e6, 2.0e6);
        let om = Vec3::<Ecef>::new(0.0, 0.0, w);
        let expected = -om.cross(&om.cross(&r));
        let got = centrifugal_acceleration(&r, w);
        // |a| ≈ 0.03 m/s²: a few ulp.
        assert!((got - expected).norm() < 1e-16);
    }
}
