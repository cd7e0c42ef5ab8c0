//! Errors of the LMI modelling layer. A solver that returns a poor answer is not an error but a
//! [`super::SolveStatus`]; these are malformed models, bad settings and I/O failures.

/// What went wrong while building, compiling or handing a problem to Clarabel.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LmiError {
    #[error(
        "{operation}: shapes {left_rows}x{left_cols} and {right_rows}x{right_cols} do not agree"
    )]
    ShapeMismatch {
        operation: &'static str,
        left_rows: usize,
        left_cols: usize,
        right_rows: usize,
        right_cols: usize,
    },
    #[error("an LMI needs a square matrix, found {rows}x{cols}")]
    NotSquare { rows: usize, cols: usize },
    #[error("LMI matrix is not symmetric: entries ({row},{col}) and ({col},{row}) differ by {deviation:e}")]
    NotSymmetric {
        row: usize,
        col: usize,
        deviation: f64,
    },
    #[error("{what} contains a NaN or infinite value")]
    NonFinite { what: &'static str },
    #[error("strictness margin must be finite and >= 0, found {0}")]
    InvalidMargin(f64),
    #[error("expression refers to unknown {index}, but the problem has only {count} unknowns")]
    UnknownVariable { index: usize, count: usize },
    #[error("block matrix: {axis} {index} has no non-zero block to fix its size")]
    UnsizedBlock { axis: &'static str, index: usize },
    #[error("block matrix: block ({row},{col}) is {found_rows}x{found_cols}, expected {expected_rows}x{expected_cols}")]
    BlockShape {
        row: usize,
        col: usize,
        expected_rows: usize,
        expected_cols: usize,
        found_rows: usize,
        found_cols: usize,
    },
    #[error("invalid solver setting {field} = {value}: expected {expected}")]
    InvalidSetting {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("Clarabel rejected the problem: {0}")]
    SolverSetup(String),
    #[error("could not write the SDP: {0}")]
    Dump(String),
}
