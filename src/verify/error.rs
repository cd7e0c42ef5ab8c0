//! Errors of a verification job (bad input, or a failure of the record sink).

use crate::sim::{SimError, SpecError};
use crate::twip::TwipError;

/// Why a verification could not run. Failing runs are results, not errors.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error(
        "--model nonlinear needs a problem with a [twip] section (this one is a generic plant)"
    )]
    NonlinearNeedsTwip,
    #[error("a generic plant needs a [specs] section (at least x0, channels and pitch_state); only [twip] problems default to the paper's specs")]
    SpecRequired,
    #[error("invalid [specs] for this plant: {0}")]
    Spec(#[from] SpecError),
    #[error("the box has {parameters} parameters (2^{parameters} vertices); verify enumerates every vertex and allows at most {max}")]
    TooManyVertices { parameters: usize, max: usize },
    #[error("gain must be {rows}x{cols} (inputs x states), found {found_rows}x{found_cols}")]
    GainShape {
        rows: usize,
        cols: usize,
        found_rows: usize,
        found_cols: usize,
    },
    #[error("gain entry ({row}, {col}) is {value}, expected a finite number")]
    NonFiniteGain { row: usize, col: usize, value: f64 },
    #[error("nonlinear TWIP model: {0}")]
    Twip(#[from] TwipError),
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
    #[error("writing run records: {0}")]
    Sink(#[from] std::io::Error),
}
