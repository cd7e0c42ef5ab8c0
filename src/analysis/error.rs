//! Errors of the analysis module: bad user input (a gain of the wrong shape, NaN/Inf) and the rare
//! numerical failure that leaves no meaningful answer (an eigenvalue routine that did not converge).
//! Norms that cannot be computed are not errors but statuses ([`super::Norm::Failed`]).

use crate::linalg::LinalgError;

/// Why a gain or open-loop analysis could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AnalysisError {
    /// The deadline of [`super::analyze_gain_until`] passed before every point was analysed.
    #[error(
        "the time budget ran out before the closed loop was analysed at all {points} vertices"
    )]
    DeadlinePassed {
        /// The number of vertices to analyse.
        points: u64,
    },
    /// The box has more parameters than the vertex enumeration allows
    /// ([`crate::plant::MAX_ENUMERATED_PARAMETERS`]); checked before any work is done.
    #[error("the box has {parameters} parameters (2^{parameters} vertices); the analysis enumerates every vertex and allows at most {max}")]
    TooManyVertices {
        /// The number of uncertain parameters of the box.
        parameters: usize,
        /// The largest number of parameters allowed.
        max: usize,
    },
    /// The gain `K` is not `nu × n` (inputs × states).
    #[error("gain K must be {}x{} (inputs x states), found {}x{}", expected.0, expected.1, found.0, found.1)]
    WrongGainShape {
        /// The required shape `(nu, n)` as (rows, columns).
        expected: (usize, usize),
        /// The shape of the given gain as (rows, columns).
        found: (usize, usize),
    },
    /// The gain `K` has a NaN or infinite entry (the first one in column-major order is reported).
    #[error("gain K has a non-finite entry {value} at row {row}, column {col}")]
    NonFiniteGain {
        /// Zero-based row of the entry.
        row: usize,
        /// Zero-based column of the entry.
        col: usize,
        /// The offending value (NaN or ±∞).
        value: f64,
    },
    /// A plant matrix (at the nominal point or at a vertex) has a NaN or infinite entry; in the PBH
    /// test, a non-finite entry of `B`.
    #[error("the plant has a NaN or infinite entry")]
    NonFinitePlant,
    /// The matrices given to the PBH test have incompatible shapes.
    #[error("matrix dimensions disagree: {what}")]
    Dimension {
        /// Which requirement failed, e.g. `"A must be square"`.
        what: &'static str,
    },
    /// The eigenvalue routine failed on the (open- or closed-loop) state matrix at one point.
    #[error("eigenvalues at {point} could not be computed: {source}")]
    Eigenvalues {
        /// Where: `"the nominal point"`, `"vertex <i>"` or `"the nominal A"`.
        point: String,
        /// The underlying linear-algebra error.
        source: LinalgError,
    },
    /// The SVD of `[A − λI, B]` did not converge for one tested eigenvalue λ of the PBH test.
    #[error(
        "the singular value decomposition in the PBH test did not converge at λ = {re}{im:+}i"
    )]
    SingularValues {
        /// Real part of λ.
        re: f64,
        /// Imaginary part of λ.
        im: f64,
    },
}
