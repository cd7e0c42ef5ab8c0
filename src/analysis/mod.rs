//! Closed-loop analysis that tells the truth about any gain on any plant: eigenvalues and
//! stability (`eigen`), PBH stabilizability (`stabilizability`), H2 and H∞ norms that are
//! finite only when they are (`h2_norm`, `hinf_norm`, `norm`), and the per-vertex verdict
//! over an uncertainty box (`report`); the worst case over the whole box, not only its vertices
//! (`worst_case`: multi-start search `box_search`, exact crossings `crossing`, analysis LMIs
//! `robust_lmi` checked in rounding-aware arithmetic `rounding`), and the largest box a gain
//! covers (`covered_box`).

pub(crate) mod affine_loop;
pub(crate) mod box_search;
pub(crate) mod covered_box;
pub(crate) mod crossing;
pub(crate) mod eigen;
pub(crate) mod error;
pub(crate) mod frequency_response;
pub(crate) mod h2_norm;
pub(crate) mod hinf_norm;
pub(crate) mod json;
pub(crate) mod norm;
pub(crate) mod report;
pub(crate) mod robust_lmi;
pub(crate) mod rounding;
pub(crate) mod stabilizability;
pub(crate) mod worst_case;

pub use covered_box::{box_gauge, covered_box, CoveredBox, CoveredBoxOptions};
pub use eigen::{Spectrum, Stability};
pub use error::AnalysisError;
pub use h2_norm::h2_norm;
pub use hinf_norm::{hinf_norm, HinfNorm};
pub use norm::{InfiniteReason, Method, Norm, NumericalFailure};
pub use report::{
    analyze_gain, analyze_gain_until, analyze_open_loop, GainAnalysis, OpenLoopAnalysis,
    PointAnalysis, Worst, WorstCase,
};
pub use robust_lmi::CertificateKind;
pub use stabilizability::{pbh_stabilizability, Stabilizability, UncontrollableMode};
pub use worst_case::{
    analyze_worst_case, AbscissaBounds, HinfBounds, ParameterVariation, Verdict, WorstCaseAnalysis,
    WorstCaseError, WorstCaseOptions, WorstCaseStats,
};
