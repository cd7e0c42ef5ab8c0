//! Closed-loop analysis that tells the truth about any gain on any plant: eigenvalues and
//! stability ([`eigen`]), PBH stabilizability ([`stabilizability`]), H2 and H∞ norms that are
//! finite only when they are ([`h2_norm`], [`hinf_norm`], [`norm`]), and the per-vertex verdict
//! over an uncertainty box ([`report`]).

pub mod eigen;
pub mod error;
pub mod frequency_response;
pub mod h2_norm;
pub mod hinf_norm;
pub mod json;
pub mod norm;
pub mod report;
pub mod stabilizability;

pub use eigen::{Spectrum, Stability};
pub use error::AnalysisError;
pub use h2_norm::h2_norm;
pub use hinf_norm::{hinf_norm, HinfNorm};
pub use norm::{InfiniteReason, Norm, NumericalFailure};
pub use report::{
    analyze_gain, analyze_open_loop, GainAnalysis, OpenLoopAnalysis, PointAnalysis, Worst,
    WorstCase,
};
pub use stabilizability::{pbh_stabilizability, Stabilizability, UncontrollableMode};
