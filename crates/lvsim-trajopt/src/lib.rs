//! Multi-phase trajectory optimization on lvsim's own 3-DOF model (the paper's trajOpt,
//! section 4.1).
//!
//! The optimizer discretizes the *same* generic model code the simulator integrates
//! (`lvsim::sim::dynamics::ThreeDof::evaluate`), evaluated on `num-dual` numbers for exact
//! sparse Jacobians and Hessians, and hands the nonlinear program to IPOPT — the only C
//! dependency of the workspace, confined to this crate.

// `!(a <= b)` is deliberate: it also rejects NaN, which `a > b` would let through.
#![allow(clippy::neg_cmp_op_on_partial_ord)]
// Collocation code indexes several parallel arrays by state/point index; iterators obscure it.
#![allow(clippy::needless_range_loop)]

pub mod check;
pub mod collocation;
pub mod endpoint;
pub mod ipopt;
pub mod linsolve;
pub mod model;
pub mod nlp;
pub mod ocp_file;
pub mod problem;
pub mod refine;
pub mod resim;
pub mod solve;
pub mod tape;
pub mod three_dof;
pub mod transcription;
