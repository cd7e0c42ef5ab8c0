//! Errors of the LMI modelling layer. A solver that returns a poor answer is not an error but a
//! [`super::SolveStatus`]; these are malformed models, bad settings and I/O failures.

/// What went wrong while building, compiling or handing a problem to Clarabel.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LmiError {
    /// An [`super::AffineMatrix`] sum, inner product or product with a constant got operands
    /// whose shapes do not fit together.
    #[error(
        "{operation}: shapes {left_rows}x{left_cols} and {right_rows}x{right_cols} do not agree"
    )]
    ShapeMismatch {
        /// The operation that failed: `"sum"`, `"inner product"`, `"constant * expression"` or
        /// `"expression * constant"`.
        operation: &'static str,
        /// Rows of the left operand (the constant `C` in `C E`, otherwise the expression).
        left_rows: usize,
        /// Columns of the left operand.
        left_cols: usize,
        /// Rows of the right operand.
        right_rows: usize,
        /// Columns of the right operand.
        right_cols: usize,
    },
    /// The expression of an LMI (or of a symmetry check) is not square.
    #[error("an LMI needs a square matrix, found {rows}x{cols}")]
    NotSquare {
        /// The number of rows found.
        rows: usize,
        /// The number of columns found.
        cols: usize,
    },
    /// The expression of an LMI is not symmetric as an affine map: `E_ij` and `E_ji` differ by
    /// more than [`super::SYMMETRY_TOLERANCE`] `· max(1, largest coefficient of E)`. Reported for
    /// the first such pair, scanning the upper triangle column by column.
    #[error("LMI matrix is not symmetric: entries ({row},{col}) and ({col},{row}) differ by {deviation:e}")]
    NotSymmetric {
        /// Row of the offending upper-triangle entry (`row < col`), zero-based.
        row: usize,
        /// Column of the offending upper-triangle entry, zero-based.
        col: usize,
        /// Largest absolute difference between the constants and coefficients of `E_ij` and
        /// `E_ji`.
        deviation: f64,
    },
    /// An LMI expression, equality constraint or objective has a NaN or infinite constant or
    /// coefficient.
    #[error("{what} contains a NaN or infinite value")]
    NonFinite {
        /// Which input: `"LMI expression"`, `"equality constraint"` or `"objective"`.
        what: &'static str,
    },
    /// The strictness margin ε passed with an LMI is negative, NaN or infinite; the field is the
    /// margin given.
    #[error("strictness margin must be finite and >= 0, found {0}")]
    InvalidMargin(f64),
    /// An LMI, equality or objective refers to an unknown the problem has not allocated (e.g. a
    /// variable of another [`super::LmiProblem`]).
    #[error("expression refers to unknown {index}, but the problem has only {count} unknowns")]
    UnknownVariable {
        /// The largest unknown index the expression refers to.
        index: usize,
        /// The number of unknowns the problem has allocated.
        count: usize,
    },
    /// [`super::AffineMatrix::blocks`] found a block row or block column made only of `None`
    /// (zero) blocks, so its size is unknown. Also returned, as a `"block row"`, for a block row
    /// whose number of blocks differs from the first row's.
    #[error("block matrix: {axis} {index} has no non-zero block to fix its size")]
    UnsizedBlock {
        /// `"block row"` or `"block column"`.
        axis: &'static str,
        /// Zero-based index of that block row or block column.
        index: usize,
    },
    /// A block given to [`super::AffineMatrix::blocks`] does not match the height of its block
    /// row or the width of its block column (both taken from the first non-zero block in them).
    #[error("block matrix: block ({row},{col}) is {found_rows}x{found_cols}, expected {expected_rows}x{expected_cols}")]
    BlockShape {
        /// Zero-based block row of the offending block.
        row: usize,
        /// Zero-based block column of the offending block.
        col: usize,
        /// Height of that block row.
        expected_rows: usize,
        /// Width of that block column.
        expected_cols: usize,
        /// The number of rows of the block.
        found_rows: usize,
        /// The number of columns of the block.
        found_cols: usize,
    },
    /// [`super::SolverSettings::validate`] rejected a field.
    #[error("invalid solver setting {field} = {value}: expected {expected}")]
    InvalidSetting {
        /// Name of the [`super::SolverSettings`] field.
        field: &'static str,
        /// The rejected value (`0` for `max_iterations = 0`).
        value: f64,
        /// What the field must be, e.g. `"a number in (0, 1)"`.
        expected: &'static str,
    },
    /// Clarabel's `DefaultSolver::new` refused the compiled data; the source is Clarabel's error.
    #[error("Clarabel rejected the problem")]
    SolverSetup(#[source] Shared<clarabel::solver::SolverError>),
    /// [`super::LmiProblem::solve_recording`] could not write the problem as JSON; the source is
    /// the `serde_json` error.
    #[error("could not write the SDP")]
    Dump(#[source] Shared<serde_json::Error>),
}

/// A foreign error kept as the typed source of an [`LmiError`]: shared, so that `LmiError` stays
/// `Clone`; equal only to itself (the same error value), so that it stays `PartialEq`.
#[derive(Debug)]
pub struct Shared<E>(pub std::sync::Arc<E>);

impl<E> Clone for Shared<E> {
    fn clone(&self) -> Self {
        Shared(std::sync::Arc::clone(&self.0))
    }
}

impl<E> Shared<E> {
    /// Wraps `error`.
    pub fn new(error: E) -> Self {
        Shared(std::sync::Arc::new(error))
    }
}

impl<E> PartialEq for Shared<E> {
    fn eq(&self, other: &Self) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl<E: std::fmt::Display> std::fmt::Display for Shared<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl<E: std::error::Error> std::error::Error for Shared<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}
