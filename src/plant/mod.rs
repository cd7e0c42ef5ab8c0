//! Linear plants, closed loops and plants that are affine in an uncertain parameter vector δ.
//!
//! ```text
//!   x' = A x + B1 w + B2 u,     z = C1 x + D11 w + D12 u,     u = -K x
//! ```
//! An [`UncertainPlant`] is `plant(δ) = nominal + Σ_i δ_i · direction_i` with each δ_i in a closed
//! interval; the box's 2^k vertices are enumerated lazily by [`UncertainPlant::vertex`].

pub(crate) mod balance;
pub mod examples;
pub(crate) mod uncertain;

pub use uncertain::{
    BoxPoint, PlantDirection, SampleIter, UncertainParameter, UncertainPlant, VertexIter,
    MAX_ENUMERATED_PARAMETERS, MAX_PARAMETERS,
};

use nalgebra::DMatrix;

/// A continuous-time generalized plant in state-feedback form.
#[derive(Debug, Clone, PartialEq)]
pub struct Plant {
    /// State matrix `A`, `n × n`.
    pub a: DMatrix<f64>,
    /// Disturbance input matrix `B1`, `n × nw`.
    pub b1: DMatrix<f64>,
    /// Control input matrix `B2`, `n × nu`.
    pub b2: DMatrix<f64>,
    /// Performance output matrix `C1`, `nz × n`.
    pub c1: DMatrix<f64>,
    /// Feedthrough `D11` from disturbance `w` to performance output `z`, `nz × nw`.
    pub d11: DMatrix<f64>,
    /// Feedthrough `D12` from control `u` to performance output `z`, `nz × nu`.
    pub d12: DMatrix<f64>,
}

/// A closed loop (or any) LTI system `x' = A x + B w`, `z = C x + D w`.
#[derive(Debug, Clone, PartialEq)]
pub struct StateSpace {
    /// State matrix, `n × n` (for a closed loop `A − B2 K`).
    pub a: DMatrix<f64>,
    /// Input matrix, `n × nw` (for a closed loop `B1`).
    pub b: DMatrix<f64>,
    /// Output matrix, `nz × n` (for a closed loop `C1 − D12 K`).
    pub c: DMatrix<f64>,
    /// Feedthrough, `nz × nw` (for a closed loop `D11`).
    pub d: DMatrix<f64>,
}

/// Inconsistent dimensions between the matrices of a plant or a gain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DimensionError {
    /// A plant matrix, a gain or an uncertainty direction does not have the shape the state,
    /// input and output counts fixed by `A`, `B1`, `B2` and `C1` imply.
    #[error("{matrix} must be {expected_rows}x{expected_cols}, found {found_rows}x{found_cols}")]
    WrongShape {
        /// The matrix: `"B1"`, `"B2"`, `"C1"`, `"D11"`, `"D12"`, `"K"`, or for a direction also
        /// `"A"`.
        matrix: &'static str,
        /// The number of rows it must have.
        expected_rows: usize,
        /// The number of columns it must have.
        expected_cols: usize,
        /// The number of rows found.
        found_rows: usize,
        /// The number of columns found.
        found_cols: usize,
    },
    /// The state matrix `A` of a plant is not square.
    #[error("A must be square, found {rows}x{cols}")]
    NotSquare {
        /// The number of rows found.
        rows: usize,
        /// The number of columns found.
        cols: usize,
    },
}

fn check_shape(
    matrix: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), DimensionError> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(DimensionError::WrongShape {
            matrix,
            expected_rows: rows,
            expected_cols: cols,
            found_rows: m.nrows(),
            found_cols: m.ncols(),
        })
    }
}

impl Plant {
    /// Builds a plant, checking that all dimensions agree. `d11 = None` means zeros.
    pub fn new(
        a: DMatrix<f64>,
        b1: DMatrix<f64>,
        b2: DMatrix<f64>,
        c1: DMatrix<f64>,
        d11: Option<DMatrix<f64>>,
        d12: DMatrix<f64>,
    ) -> Result<Self, DimensionError> {
        if a.nrows() != a.ncols() {
            return Err(DimensionError::NotSquare {
                rows: a.nrows(),
                cols: a.ncols(),
            });
        }
        let n = a.nrows();
        check_shape("B1", &b1, n, b1.ncols())?;
        check_shape("B2", &b2, n, b2.ncols())?;
        check_shape("C1", &c1, c1.nrows(), n)?;
        let (nz, nw, nu) = (c1.nrows(), b1.ncols(), b2.ncols());
        let d11 = d11.unwrap_or_else(|| DMatrix::zeros(nz, nw));
        check_shape("D11", &d11, nz, nw)?;
        check_shape("D12", &d12, nz, nu)?;
        Ok(Plant {
            a,
            b1,
            b2,
            c1,
            d11,
            d12,
        })
    }

    /// Number of states n.
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
    /// Number of disturbance inputs (columns of B1).
    pub fn n_disturbances(&self) -> usize {
        self.b1.ncols()
    }
    /// Number of control inputs (columns of B2).
    pub fn n_inputs(&self) -> usize {
        self.b2.ncols()
    }
    /// Number of performance outputs (rows of C1).
    pub fn n_outputs(&self) -> usize {
        self.c1.nrows()
    }

    /// Checks that a gain has the shape `n_inputs × n_states`.
    pub fn check_gain(&self, k: &DMatrix<f64>) -> Result<(), DimensionError> {
        check_shape("K", k, self.n_inputs(), self.n_states())
    }

    /// The closed loop under `u = -K x`: `(A - B2 K, B1, C1 - D12 K, D11)`.
    ///
    /// Panics if `K` has the wrong shape; call [`Plant::check_gain`] on user input first.
    pub fn closed_loop(&self, k: &DMatrix<f64>) -> StateSpace {
        assert_eq!(
            (k.nrows(), k.ncols()),
            (self.n_inputs(), self.n_states()),
            "gain shape"
        );
        StateSpace {
            a: &self.a - &self.b2 * k,
            b: self.b1.clone(),
            c: &self.c1 - &self.d12 * k,
            d: self.d11.clone(),
        }
    }

    /// True when every entry of every matrix is finite.
    pub fn is_finite(&self) -> bool {
        [&self.a, &self.b1, &self.b2, &self.c1, &self.d11, &self.d12]
            .iter()
            .all(|m| m.iter().all(|v| v.is_finite()))
    }
}

impl StateSpace {
    /// Number of states n (rows of `A`).
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }
}

impl Plant {
    /// The plant with its performance output scaled, `z̃ = s z`: `(A, B1, B2, s C1, s D11,
    /// s D12)`. Every closed-loop norm from w to z scales by `s`.
    pub fn with_scaled_outputs(&self, s: f64) -> Plant {
        Plant {
            c1: &self.c1 * s,
            d11: &self.d11 * s,
            d12: &self.d12 * s,
            ..self.clone()
        }
    }

    /// The plant with its performance channel scaled, `w = r w̃` and `z̃ = r z`: `(A, r B1, B2,
    /// r C1, r² D11, r D12)`. Every closed-loop norm from w to z scales by `r²`, and a
    /// bounded-real certificate `(X, Y)` at γ for this plant is one at `r² γ` for the scaled
    /// plant (the congruence `diag(I, r I, r I)` of the bounded-real matrix).
    pub fn with_scaled_performance_channel(&self, r: f64) -> Plant {
        Plant {
            b1: &self.b1 * r,
            c1: &self.c1 * r,
            d11: &self.d11 * (r * r),
            d12: &self.d12 * r,
            ..self.clone()
        }
    }

    /// The plant in state coordinates `x̃ = T x`:
    /// `(T A T⁻¹, T B1, T B2, C1 T⁻¹, D11, D12)`, given `T` and `T⁻¹`. Closed-loop norms are
    /// invariant; a gain `K̃` for the transformed plant is `K = K̃ T` for this one.
    pub fn in_coordinates(&self, t: &DMatrix<f64>, t_inv: &DMatrix<f64>) -> Plant {
        Plant {
            a: t * &self.a * t_inv,
            b1: t * &self.b1,
            b2: t * &self.b2,
            c1: &self.c1 * t_inv,
            d11: self.d11.clone(),
            d12: self.d12.clone(),
        }
    }
}
