//! Riccati-equation baselines: the continuous algebraic Riccati equation (CARE), the H2/LQR
//! state-feedback gain and the H∞ state-feedback game Riccati equation with γ-iteration.
//!
//! Everything reduces to one symmetric Riccati equation with a possibly indefinite quadratic term,
//!
//! ```text
//!   Fᵀ P + P F − P G P + Q = 0,      G = Gᵀ, Q = Qᵀ,   F − G P stable,
//! ```
//! solved by the Schur method on the Hamiltonian `H = [[F, −G], [−Q, −Fᵀ]]`
//! (`hamiltonian`), with symplectic balancing (`balance`) and Newton refinement (`refine`).
//! `care` maps the LQR form with cross term S onto it, `lqr` builds the H2 problem of a
//! [`crate::plant::Plant`], and `hinf` the H∞ problem with `G = B2 R⁻¹ B2ᵀ − γ⁻² B1 B1ᵀ`.
//! `baseline` runs either design on a nominal plant and verifies the gain with the analysis code.
//!
//! Sign convention: `u = −K x`.

pub(crate) mod balance;
pub(crate) mod baseline;
pub(crate) mod care;
pub(crate) mod hamiltonian;
pub(crate) mod hinf;
pub(crate) mod lqr;
pub(crate) mod refine;

#[cfg(test)]
pub(crate) mod carex_tests;
#[cfg(test)]
pub(crate) mod exact_residual;

pub use baseline::{
    riccati_baseline, BaselineError, BaselineOptions, FailureKind, NominalVerification,
    RiccatiResult,
};
pub use care::{solve_care, CareError, CareOptions, CareSolution};
pub use hamiltonian::{solve_symmetric_riccati, RiccatiSolution};
pub use hinf::{
    hinf_state_feedback, GammaObstruction, GammaTest, HinfAssumption, HinfError, HinfOptions,
    HinfProblem, HinfRiccati,
};
pub use lqr::{lqr, Lqr, LqrError};
