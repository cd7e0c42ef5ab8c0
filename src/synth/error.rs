//! Errors of the synthesis drivers: bad requests. Numerical outcomes are statuses in
//! [`super::SynthResult`], not errors.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SynthError {
    #[error("option {field} = {value}: expected {expected}")]
    InvalidOption {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("H2 synthesis needs D11 = 0 at every point of the box; {point} has max |D11| = {max_abs} (use --method hinf)")]
    H2NeedsZeroD11 { point: String, max_abs: f64 },
    #[error("the plant contains NaN or infinite entries at {point}")]
    NonFinitePlant { point: String },
    #[error("the box has {parameters} parameters (2^{parameters} vertices); robust synthesis checks every vertex and allows at most {max} (design for --nominal, or merge parameters)")]
    TooManyVertices { parameters: usize, max: usize },
    #[error("solver settings: {0}")]
    Solver(String),
    #[error("building the SDP failed: {0}")]
    Formulation(String),
}
