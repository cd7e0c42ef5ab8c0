//! Dense linear-algebra building blocks the rest of lmisyn shares: the real Schur form (LAPACK
//! `dgees`), the continuous Lyapunov / Sylvester solvers built on it (Bartels–Stewart) and an
//! overflow-free Frobenius norm.

pub(crate) mod lyapunov;
pub(crate) mod norm;
pub(crate) mod rows;
pub(crate) mod schur;

pub use lyapunov::solve_lyapunov;

/// A LAPACK routine reported failure (`info ≠ 0`), or its input was not finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LinalgError {
    /// A LAPACK routine returned `info ≠ 0` (for `dtrsyl`: `info < 0`, an illegal argument).
    #[error("LAPACK {routine} failed with info = {info}")]
    Lapack {
        /// The LAPACK routine, e.g. `"dgees"`, `"dtrsyl"`, `"dgeev"`, `"dgebal"`.
        routine: &'static str,
        /// LAPACK's `info` output: `< 0` an illegal argument, `> 0` a routine-specific failure
        /// (for `dgees`, `n + 2` means the reordering failed on close eigenvalues).
        info: i32,
    },
    /// A matrix that must be square is not.
    #[error("matrix is not square: {rows}x{cols}")]
    NotSquare {
        /// The number of rows found.
        rows: usize,
        /// The number of columns found.
        cols: usize,
    },
    /// The operands' shapes do not fit together.
    #[error("dimension mismatch: {what}")]
    Dimension {
        /// The shape rule that was broken, e.g. `"Q must be the size of A"`.
        what: &'static str,
    },
    /// An input matrix has a NaN or infinite entry.
    #[error("input contains NaN or infinity")]
    NotFinite,
    /// `dtrsyl` could not solve `A X + X B = C` accurately: `A` and `−B` have (nearly) common
    /// eigenvalues (`info = 1`, LAPACK perturbed them), or it returned `scale = 0`.
    #[error("the Lyapunov/Sylvester equation is singular or nearly so (eigenvalues of A and -A' are too close; scale = {scale:e})")]
    Singular {
        /// The scale factor `dtrsyl` returned (it solves `T_A Y + Y T_B = scale · C`; `≤ 1`).
        scale: f64,
    },
}
