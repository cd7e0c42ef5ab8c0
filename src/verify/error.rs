//! Errors of a verification job (bad input, or a failure of the record sink).

use crate::sim::{SimError, SpecError};
use crate::twip::TwipError;

/// Why a verification could not run. Failing runs are results, not errors.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VerifyError {
    /// `Model::Nonlinear` was requested for a problem without a `[twip]` section.
    #[error(
        "--model nonlinear needs a problem with a [twip] section (this one is a generic plant)"
    )]
    NonlinearNeedsTwip,
    /// A generic plant (no `[twip]` section) has no `[specs]` section to verify against.
    #[error("a generic plant needs a [specs] section (at least x0, channels and pitch_state); only [twip] problems default to the paper's specs")]
    SpecRequired,
    /// The resolved spec does not fit the plant (`SimSpec::validate`).
    #[error("invalid [specs] for this plant: {0}")]
    Spec(#[from] SpecError),
    /// The box has more uncertain parameters than verify enumerates the vertices of.
    #[error("the box has {parameters} parameters (2^{parameters} vertices); verify enumerates every vertex and allows at most {max}")]
    TooManyVertices {
        /// Number of uncertain parameters k.
        parameters: usize,
        /// The largest k allowed (`MAX_VERTEX_PARAMETERS`).
        max: usize,
    },
    /// The gain is not `inputs × states`.
    #[error("gain must be {rows}x{cols} (inputs x states), found {found_rows}x{found_cols}")]
    GainShape {
        /// Expected number of rows (control inputs).
        rows: usize,
        /// Expected number of columns (states).
        cols: usize,
        /// Rows of the given gain.
        found_rows: usize,
        /// Columns of the given gain.
        found_cols: usize,
    },
    /// A gain entry is NaN or infinite (the first one in column-major order).
    #[error("gain entry ({row}, {col}) is {value}, expected a finite number")]
    NonFiniteGain {
        /// Row of the entry (0-based).
        row: usize,
        /// Column of the entry (0-based).
        col: usize,
        /// The entry's value.
        value: f64,
    },
    /// The nonlinear TWIP model could not be built at a box point.
    #[error("nonlinear TWIP model: {0}")]
    Twip(#[from] TwipError),
    /// The simulator rejected a run's setup (scenario, integrator settings or gain shape).
    #[error("simulation: {0}")]
    Sim(#[from] SimError),
    /// The record sink returned an I/O error.
    #[error("writing run records: {0}")]
    Sink(#[from] std::io::Error),
}
