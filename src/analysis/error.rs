//! Errors of the analysis module: bad user input (a gain of the wrong shape, NaN/Inf) and the rare
//! numerical failure that leaves no meaningful answer (an eigenvalue routine that did not converge).
//! Norms that cannot be computed are not errors but statuses ([`super::Norm::Failed`]).

use crate::linalg::LinalgError;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    #[error("the box has {parameters} parameters (2^{parameters} vertices); the analysis enumerates every vertex and allows at most {max}")]
    TooManyVertices { parameters: usize, max: usize },
    #[error("gain K must be {}x{} (inputs x states), found {}x{}", expected.0, expected.1, found.0, found.1)]
    WrongGainShape {
        expected: (usize, usize),
        found: (usize, usize),
    },
    #[error("gain K has a non-finite entry {value} at row {row}, column {col}")]
    NonFiniteGain { row: usize, col: usize, value: f64 },
    #[error("the plant has a NaN or infinite entry")]
    NonFinitePlant,
    #[error("matrix dimensions disagree: {what}")]
    Dimension { what: &'static str },
    #[error("eigenvalues at {point} could not be computed: {source}")]
    Eigenvalues { point: String, source: LinalgError },
    #[error(
        "the singular value decomposition in the PBH test did not converge at λ = {re}{im:+}i"
    )]
    SingularValues { re: f64, im: f64 },
}
