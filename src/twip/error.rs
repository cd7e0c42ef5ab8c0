//! Errors of the TWIP model: a bad problem section or a model that cannot be realised.
//!
//! Every variant names the field (as it is spelled in the problem file, e.g. `twip.physical.mb`)
//! and what was expected, so the CLI can print a one-line message and exit with code 2.

use crate::plant::DimensionError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TwipError {
    #[error("{field} must be a positive finite number, found {value}")]
    NotPositive { field: String, value: f64 },

    #[error("{field} must be a finite number >= 0, found {value}")]
    Negative { field: String, value: f64 },

    #[error("[twip] needs exactly one of `physical` and `coefficients`, found {found}")]
    ModelChoice { found: &'static str },

    #[error("{field} is a relative range and must be in [0, 1), found {value}")]
    UncertaintyOutOfRange { field: String, value: f64 },

    #[error("{field} must have {expected} entries, found {found}")]
    WrongLength {
        field: &'static str,
        expected: usize,
        found: usize,
    },

    #[error("twip.weights.disturbance: unknown state `{name}`, expected one of {expected}")]
    UnknownDisturbance { name: String, expected: String },

    #[error("twip.weights.disturbance: state `{name}` is listed twice")]
    DuplicateDisturbance { name: String },

    #[error("twip.weights.disturbance must name at least one state")]
    NoDisturbance,

    #[error("delta has {found} entries but the TWIP box has {expected} parameters")]
    DeltaLength { expected: usize, found: usize },

    /// The lumped nonlinear model is not physical (e.g. an indefinite mass matrix).
    #[error("nonlinear TWIP model: {quantity} = {value} but must be {expected}")]
    NotRealisable {
        quantity: &'static str,
        value: f64,
        expected: &'static str,
    },

    /// The state or input passed to the nonlinear model is not finite, or the mass matrix
    /// evaluated there is singular.
    #[error("nonlinear TWIP model: {what} at phi = {phi}")]
    Evaluation { what: &'static str, phi: f64 },

    #[error(transparent)]
    Dimension(#[from] DimensionError),
}

/// `Ok(value)` when `value` is finite and > 0, else [`TwipError::NotPositive`] naming `field`.
pub(crate) fn positive(field: &str, value: f64) -> Result<f64, TwipError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(TwipError::NotPositive {
            field: field.to_string(),
            value,
        })
    }
}

/// `Ok(value)` when `value` is finite and >= 0, else [`TwipError::Negative`] naming `field`.
pub(crate) fn non_negative(field: &str, value: f64) -> Result<f64, TwipError> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(TwipError::Negative {
            field: field.to_string(),
            value,
        })
    }
}
