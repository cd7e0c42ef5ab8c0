//! State-feedback synthesis by LMIs.
//!
//! [`formulation`] builds the SDPs (H-infinity bounded-real lemma, H2) over a list of vertex
//! plants with a common Lyapunov matrix; drivers (bisection, active vertices) build on it.

pub mod formulation;
