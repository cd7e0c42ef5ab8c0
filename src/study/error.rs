//! Why the paper study could not run to the end. Designs that are infeasible or fail
//! numerically are results (reported in the summary), not errors; these are the failures no
//! later stage can work around.

use crate::analysis::AnalysisError;
use crate::batch::BatchError;
use crate::sim::SimError;
use crate::synth::SynthError;
use crate::twip::TwipError;
use crate::verify::VerifyError;

/// Why the paper study stopped; `model` fields hold the model's key (`fitted`, `table21`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A model is not a `[twip]` problem (the study needs the TWIP structure).
    #[error("{0}: the paper study needs a [twip] problem")]
    NotTwip(String),
    /// A gain does not fit the TWIP (2 × 6).
    #[error("{name}: gain must be 2x6 (u = -K x), found {rows}x{cols}")]
    GainShape {
        /// The gain's key.
        name: String,
        /// Rows of the given gain.
        rows: usize,
        /// Columns of the given gain.
        cols: usize,
    },
    /// The analysis code failed on the open loop or on a paper gain.
    #[error("{model}, {stage}: {source}")]
    Analysis {
        /// Key of the model.
        model: String,
        /// The stage: `open loop` or `paper gains`.
        stage: &'static str,
        /// The analysis error.
        source: AnalysisError,
    },
    /// A robust design's synthesis returned an error (a rejected request, or the SDP could not
    /// be built).
    #[error("{model}, {stage}: {source}")]
    Synth {
        /// Key of the model.
        model: String,
        /// The stage (`robust designs`).
        stage: &'static str,
        /// The synthesis error.
        source: SynthError,
    },
    /// The nominal LMI design of the LMI-vs-Riccati comparison returned an error.
    #[error("{model}, nominal LMI design: {message}")]
    Compare {
        /// Key of the model.
        model: String,
        /// The design's error message.
        message: String,
    },
    /// The worst-case analysis of a gain over the box could not run.
    #[error(transparent)]
    WorstCase(Box<WorstCaseStageError>),
    /// The largest-box sweep could not run.
    #[error("{model}, largest box: {source}")]
    Sweep {
        /// Key of the model.
        model: String,
        /// The sweep's error.
        source: BatchError,
    },
    /// The simulator rejected a response run.
    #[error("{model}, {stage}: {source}")]
    Sim {
        /// Key of the model.
        model: String,
        /// The stage (`responses`).
        stage: &'static str,
        /// The simulation error.
        source: SimError,
    },
    /// The nonlinear TWIP model at the nominal point could not be built (responses stage).
    #[error("{model}, nonlinear model: {source}")]
    Twip {
        /// Key of the model.
        model: String,
        /// The TWIP error.
        source: TwipError,
    },
    /// The spec design's problem file is not the model's plant and box with other weights.
    #[error("{model}: the spec design's problem {problem} must have the model's coefficients and box ({what} differ)")]
    SpecDesignMismatch {
        /// Key of the model.
        model: String,
        /// Name of the spec design's problem.
        problem: String,
        /// What differs: `coefficients` or `box`.
        what: &'static str,
    },
    /// The verification spec could not be resolved, or a verification across the box failed.
    #[error("{model}, verification across the box: {source}")]
    Verify {
        /// Key of the model.
        model: String,
        /// The verification error.
        source: VerifyError,
    },
}

/// The worst-case analysis of a gain over the box could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{model}, worst case of {gain}: {source}")]
pub struct WorstCaseStageError {
    /// Key of the model.
    pub model: String,
    /// Key of the gain.
    pub gain: String,
    /// The analysis error.
    pub source: crate::analysis::WorstCaseError,
}

impl StudyError {
    /// True when the input (problem files, gains) is to blame rather than the numerics.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            StudyError::NotTwip(_)
                | StudyError::GainShape { .. }
                | StudyError::SpecDesignMismatch { .. }
        )
    }
}
