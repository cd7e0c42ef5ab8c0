//! A small LMI modelling layer over Clarabel.
//!
//! Decision variables ([`ScalarVar`], [`MatrixVar`], [`SymmetricVar`]) are handles into a flat
//! vector `x` of scalar unknowns. Affine matrix expressions ([`AffineMatrix`]) are built from
//! them with constant matrices; constraints `E ≻ 0` / `E ≺ 0` carry an explicit strictness
//! margin ε (`E − εI ⪰ 0`, resp. `−E − εI ⪰ 0`). An [`LmiProblem`] compiles to Clarabel's conic form
//! `min q'x s.t. Ax + s = b, s ∈ K` with PSD triangle cones through the single `svec` pair, and
//! a solve returns a [`Solution`] whose [`SolveStatus`] maps Clarabel's one-to-one.
//!
//! ```
//! use lmisyn::lmi::{AffineMatrix, LmiProblem, SolveStatus, SolverSettings, Variable};
//! use nalgebra::DMatrix;
//!
//! // λ_max(M) = min t s.t. t I − M ⪰ 0; M = [[2, 1], [1, 2]] has eigenvalues 1 and 3.
//! let m = DMatrix::from_row_slice(2, 2, &[2.0, 1.0, 1.0, 2.0]);
//! let mut p = LmiProblem::new();
//! let t = p.scalar();
//! p.add_positive(AffineMatrix::identity_times(2, &t.form()).minus(&AffineMatrix::constant(&m))?, 0.0)?;
//! p.minimize(t.form())?;
//! let sol = p.solve(&SolverSettings::default())?;
//! assert_eq!(sol.status, SolveStatus::Solved);
//! assert!((sol.scalar(&t) - 3.0).abs() < 1e-7);
//! # Ok::<(), lmisyn::lmi::LmiError>(())
//! ```

pub(crate) mod affine_form;
pub(crate) mod affine_matrix;
pub(crate) mod blas;
pub(crate) mod compile;
pub(crate) mod error;
pub(crate) mod problem;
pub(crate) mod settings;
pub(crate) mod solution;
pub(crate) mod solve;
pub(crate) mod status;
pub(crate) mod svec;
pub(crate) mod variable;

pub use affine_form::AffineForm;
pub use affine_matrix::AffineMatrix;
pub use blas::single_threaded_blas;
pub use compile::ConicProgram;
pub use error::{LmiError, Shared};
pub use problem::{Lmi, LmiId, LmiProblem, Sense, SYMMETRY_TOLERANCE};
pub use settings::{KktSolver, SolverSettings};
pub use solution::Solution;
pub use status::SolveStatus;
pub use variable::{MatrixVar, ScalarVar, SymmetricVar, Variable};

#[cfg(test)]
pub(crate) mod tests;
