//! Dense linear-algebra building blocks the rest of lmisyn shares: the real Schur form (LAPACK
//! `dgees`) and the continuous Lyapunov / Sylvester solvers built on it (Bartels–Stewart).

pub(crate) mod lyapunov;
pub(crate) mod rows;
pub(crate) mod schur;

pub use lyapunov::solve_lyapunov;

/// A LAPACK routine reported failure (`info ≠ 0`), or its input was not finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinalgError {
    #[error("LAPACK {routine} failed with info = {info}")]
    Lapack { routine: &'static str, info: i32 },
    #[error("matrix is not square: {rows}x{cols}")]
    NotSquare { rows: usize, cols: usize },
    #[error("dimension mismatch: {what}")]
    Dimension { what: &'static str },
    #[error("input contains NaN or infinity")]
    NotFinite,
    #[error("the Lyapunov/Sylvester equation is singular or nearly so (eigenvalues of A and -A' are too close; scale = {scale:e})")]
    Singular { scale: f64 },
}
