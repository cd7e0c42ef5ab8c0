//! Closed-loop analysis that tells the truth about any gain on any plant: eigenvalues and
//! stability (`eigen`), PBH stabilizability (`stabilizability`), H2 and H∞ norms that are
//! finite only when they are (`h2_norm`, `hinf_norm`, `norm`), and the per-vertex verdict
//! over an uncertainty box (`report`).

pub(crate) mod eigen;
pub(crate) mod error;
pub(crate) mod frequency_response;
pub(crate) mod h2_norm;
pub(crate) mod hinf_norm;
pub(crate) mod json;
pub(crate) mod norm;
pub(crate) mod report;
pub(crate) mod stabilizability;

pub use eigen::{Spectrum, Stability};
pub use error::AnalysisError;
pub use h2_norm::h2_norm;
pub use hinf_norm::{hinf_norm, HinfNorm};
pub use norm::{InfiniteReason, Method, Norm, NumericalFailure};
pub use report::{
    analyze_gain, analyze_gain_until, analyze_open_loop, GainAnalysis, OpenLoopAnalysis,
    PointAnalysis, Worst, WorstCase,
};
pub use stabilizability::{pbh_stabilizability, Stabilizability, UncontrollableMode};
