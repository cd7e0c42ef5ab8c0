//! Why the paper study could not run to the end. Designs that are infeasible or fail
//! numerically are results (reported in the summary), not errors; these are the failures no
//! later stage can work around.

use crate::analysis::AnalysisError;
use crate::batch::BatchError;
use crate::sim::SimError;
use crate::synth::SynthError;
use crate::twip::TwipError;
use crate::verify::VerifyError;

#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    /// A model is not a `[twip]` problem (the study needs the TWIP structure).
    #[error("{0}: the paper study needs a [twip] problem")]
    NotTwip(String),
    /// A gain does not fit the TWIP (2 × 6).
    #[error("{name}: gain must be 2x6 (u = -K x), found {rows}x{cols}")]
    GainShape {
        name: String,
        rows: usize,
        cols: usize,
    },
    #[error("{model}, {stage}: {source}")]
    Analysis {
        model: String,
        stage: &'static str,
        source: AnalysisError,
    },
    #[error("{model}, {stage}: {source}")]
    Synth {
        model: String,
        stage: &'static str,
        source: SynthError,
    },
    #[error("{model}, nominal LMI design: {message}")]
    Compare { model: String, message: String },
    #[error("{model}, largest box: {source}")]
    Sweep { model: String, source: BatchError },
    #[error("{model}, {stage}: {source}")]
    Sim {
        model: String,
        stage: &'static str,
        source: SimError,
    },
    #[error("{model}, nonlinear model: {source}")]
    Twip { model: String, source: TwipError },
    #[error("{model}, verification across the box: {source}")]
    Verify { model: String, source: VerifyError },
}

impl StudyError {
    /// True when the input (problem files, gains) is to blame rather than the numerics.
    pub fn is_bad_input(&self) -> bool {
        matches!(self, StudyError::NotTwip(_) | StudyError::GainShape { .. })
    }
}
