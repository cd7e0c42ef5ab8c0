//! The two-wheeled inverted pendulum (TWIP) of the seed paper (Ali & Shareef 2018).
//!
//! State `[x, ẋ, ψ, ψ̇, φ, φ̇]` (position along the heading, yaw, pitch), input `[T1, T2]`
//! (right and left wheel torque). Linear model
//! `ẍ = −a1 φ + b1 T1 + b2 T2`, `ψ̈ = b3 T1 − b4 T2`, `φ̈ = a2 φ − b5 T1 − b6 T2`.
//!
//! - `physical` — Table 2.1 parameters → the eight coefficients by eqs. (8)–(10);
//! - `linear` — the coefficient model, `A`, `B2`;
//! - `nonlinear` — Lagrangian equations of motion (derivation in `docs/twip_dynamics.md`);
//! - `section` — the `[twip]` problem-file section → [`crate::plant::UncertainPlant`];
//! - `error` — [`TwipError`].

pub(crate) mod error;
pub(crate) mod linear;
pub(crate) mod nonlinear;
pub(crate) mod physical;
pub(crate) mod section;

pub use error::TwipError;
pub use linear::{TwipCoefficients, COEFFICIENT_NAMES, STATE_NAMES};
pub use nonlinear::TwipNonlinear;
pub use physical::TwipPhysical;
pub use section::{RelativeRanges, TwipSection, TwipUncertainty, TwipWeights};
