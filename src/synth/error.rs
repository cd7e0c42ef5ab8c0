//! Errors of the synthesis drivers: bad requests. Numerical outcomes are statuses in
//! [`super::SynthResult`], not errors.

use super::formulation::FormulationError;
use crate::lmi::LmiError;

/// Why a synthesis request could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SynthError {
    /// An option of [`super::SynthOptions`] is out of its range.
    #[error("option {field} = {value}: expected {expected}")]
    InvalidOption {
        /// The option's name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The accepted range, in words.
        expected: &'static str,
    },
    /// H2 synthesis was asked for a plant with a direct feedthrough `D11 ≠ 0` somewhere.
    #[error("H2 synthesis needs D11 = 0 at every point of the box; {point} has max |D11| = {max_abs} (use --method hinf)")]
    H2NeedsZeroD11 {
        /// The design point (`nominal` or `vertex i`).
        point: String,
        /// The largest `|D11|` entry there.
        max_abs: f64,
    },
    /// A design point's matrices contain NaN or ±∞.
    #[error("the plant contains NaN or infinite entries at {point}")]
    NonFinitePlant {
        /// The design point (`nominal` or `vertex i`).
        point: String,
    },
    /// A robust design over more vertices than are enumerated.
    #[error("the box has {parameters} parameters (2^{parameters} vertices); robust synthesis checks every vertex and allows at most {max} (design for --nominal, or merge parameters)")]
    TooManyVertices {
        /// Number of uncertain parameters.
        parameters: usize,
        /// The largest number allowed ([`crate::plant::MAX_ENUMERATED_PARAMETERS`]).
        max: usize,
    },
    /// Two options that do not combine.
    #[error("{option} cannot be combined with {with}: {why}")]
    IncompatibleOptions {
        /// The option asked for.
        option: &'static str,
        /// The option it conflicts with.
        with: &'static str,
        /// Why, in words.
        why: &'static str,
    },
    /// A pole region is malformed.
    #[error("invalid pole region")]
    Region(#[source] super::region::RegionError),
    /// A second (H2) output channel does not fit the plant.
    #[error("the H2 channel (C2, D22) does not fit the plant: {why}")]
    ChannelMismatch {
        /// What does not fit.
        why: String,
    },
    /// The solver settings are invalid.
    #[error("invalid solver settings")]
    SolverSettings(#[source] LmiError),
    /// An SDP could not be built (a programming error or malformed data the checks let through).
    #[error("building the SDP failed")]
    Formulation(#[from] FormulationError),
    /// An SDP of the multi-objective driver could not be built.
    #[error("building the SDP failed")]
    Lmi(#[from] LmiError),
    /// Clarabel refused an SDP that was built (a setup error, not a numerical outcome: those are
    /// statuses).
    #[error("handing the SDP to Clarabel failed")]
    Solve(#[source] LmiError),
    /// The observer cancelled the run ([`super::SynthObserver::cancelled`]): no result.
    #[error("the synthesis was cancelled")]
    Cancelled,
}
