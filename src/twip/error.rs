//! Errors of the TWIP model: a bad problem section or a model that cannot be realised.
//!
//! Every variant names the field (as it is spelled in the problem file, e.g. `twip.physical.mb`)
//! and what was expected, so the CLI can print a one-line message and exit with code 2.

use crate::plant::DimensionError;

/// Why a `[twip]` section was rejected or the TWIP model could not be built or evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TwipError {
    /// A value that must be finite and > 0 is not (a coefficient, a mass, a length, `g`, an input
    /// weight `r`, or a derived quantity such as the mass-matrix determinant Δ).
    #[error("{field} must be a positive finite number, found {value}")]
    NotPositive {
        /// The field path, e.g. `twip.physical.mb` or `twip.weights.r[1]`.
        field: String,
        /// The value found.
        value: f64,
    },

    /// A value that must be finite and ≥ 0 is negative or not finite (a wheel mass, an inertia,
    /// a state weight `q`).
    #[error("{field} must be a finite number >= 0, found {value}")]
    Negative {
        /// The field path, e.g. `twip.physical.mw` or `twip.weights.q[0]`.
        field: String,
        /// The value found.
        value: f64,
    },

    /// The section gives both or neither of `physical` and `coefficients`.
    #[error("[twip] needs exactly one of `physical` and `coefficients`, found {found}")]
    ModelChoice {
        /// `"both"` or `"neither"`.
        found: &'static str,
    },

    /// A relative range ρ is not finite or not in `[0, 1)`.
    #[error("{field} is a relative range and must be in [0, 1), found {value}")]
    UncertaintyOutOfRange {
        /// `twip.uncertainty` (uniform ρ) or `twip.uncertainty.<coefficient>`.
        field: String,
        /// The ρ found.
        value: f64,
    },

    /// A weight vector has the wrong length.
    #[error("{field} must have {expected} entries, found {found}")]
    WrongLength {
        /// `"twip.weights.q"` or `"twip.weights.r"`.
        field: &'static str,
        /// The required length (6 states or 2 inputs).
        expected: usize,
        /// The length found.
        found: usize,
    },

    /// A name in `twip.weights.disturbance` is not one of [`super::STATE_NAMES`].
    #[error("twip.weights.disturbance: unknown state `{name}`, expected one of {expected}")]
    UnknownDisturbance {
        /// The name found.
        name: String,
        /// The allowed names, comma-separated.
        expected: String,
    },

    /// A state appears twice in `twip.weights.disturbance`.
    #[error("twip.weights.disturbance: state `{name}` is listed twice")]
    DuplicateDisturbance {
        /// The repeated state name.
        name: String,
    },

    /// `twip.weights.disturbance` is empty, so `B1` would have no columns.
    #[error("twip.weights.disturbance must name at least one state")]
    NoDisturbance,

    /// A box point δ passed to [`super::TwipSection::coefficients_at`] (or `nonlinear_at`) has the
    /// wrong length.
    #[error("delta has {found} entries but the TWIP box has {expected} parameters")]
    DeltaLength {
        /// The number of uncertain coefficients (those with ρ > 0).
        expected: usize,
        /// The length of the δ given.
        found: usize,
    },

    /// The lumped nonlinear model is not physical (e.g. an indefinite mass matrix).
    #[error("nonlinear TWIP model: {quantity} = {value} but must be {expected}")]
    NotRealisable {
        /// The lumped quantity that failed, e.g. `"m_x"`, `"J_phi"`, `"m_x J_phi - p^2"`.
        quantity: &'static str,
        /// Its value (NaN for a non-finite input matrix).
        value: f64,
        /// The requirement: `"finite and > 0"` or `"finite"`.
        expected: &'static str,
    },

    /// The state or input passed to the nonlinear model is not finite, or the mass matrix
    /// evaluated there is singular.
    #[error("nonlinear TWIP model: {what} at phi = {phi}")]
    Evaluation {
        /// `"non-finite state or input"` or `"singular mass matrix"`.
        what: &'static str,
        /// The pitch angle φ (rad) of the state evaluated.
        phi: f64,
    },

    /// The plant built from the section has inconsistent dimensions (an internal error: the TWIP
    /// matrices have fixed shapes).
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
