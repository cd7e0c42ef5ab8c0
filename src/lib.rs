//! # lmisyn
//!
//! Robust state-feedback H2 and H-infinity controller synthesis with linear matrix inequalities,
//! solved by Clarabel, with every gain verified a posteriori across the uncertainty box.
//!
//! Data flows one way: problem file → [`plant`] → ([`synth`] | [`riccati`]) → gain →
//! ([`analysis`], [`sim`]) → [`report`]. Only the binary opens files for writing or talks to the
//! terminal.
//!
//! Sign convention everywhere: `u = -K x`.

// Clarabel's PSD cone calls BLAS/LAPACK; this links the system OpenBLAS.
extern crate openblas_src;

pub mod analysis;
pub mod batch;
pub mod compare;
pub mod linalg;
pub mod lmi;
pub mod plant;
pub mod problem;
pub mod report;
pub mod riccati;
pub mod sim;
pub mod study;
pub mod synth;
pub mod twip;
pub mod verify;
