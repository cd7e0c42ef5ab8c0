//! Decision variables: handles into the flat vector `x` of scalar unknowns of a
//! [`super::LmiProblem`]. Each handle knows where its unknowns live and how to read them back.

use super::affine_form::AffineForm;
use super::affine_matrix::AffineMatrix;
use super::svec::{triangle_index, triangle_len};
use nalgebra::DMatrix;

/// A scalar unknown `t = x[index]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScalarVar {
    pub(super) index: usize,
}

/// A full `rows × cols` matrix unknown, stored column-major: `Y_ij = x[offset + i + j·rows]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MatrixVar {
    pub(super) rows: usize,
    pub(super) cols: usize,
    pub(super) offset: usize,
}

/// A symmetric `n × n` matrix unknown with `n(n+1)/2` scalar unknowns, the upper triangle column
/// by column: `X_ij = X_ji = x[offset + triangle_index(min(i,j), max(i,j))]` (unscaled entries).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SymmetricVar {
    pub(super) n: usize,
    pub(super) offset: usize,
}

/// Anything whose value can be read back from a primal vector as a matrix.
pub trait Variable {
    /// Number of scalar unknowns the variable occupies.
    fn len(&self) -> usize;
    /// The affine expression `V` (every entry a single unknown).
    fn expr(&self) -> AffineMatrix;
    /// The value of `V` at the primal vector `x`.
    fn value(&self, x: &[f64]) -> DMatrix<f64>;
    /// Whether the variable occupies no scalar unknown (a 0×0 matrix).
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl ScalarVar {
    /// The scalar form `t`.
    pub fn form(&self) -> AffineForm {
        AffineForm::unknown(self.index, 1.0)
    }
}

impl Variable for ScalarVar {
    fn len(&self) -> usize {
        1
    }
    fn expr(&self) -> AffineMatrix {
        AffineMatrix::from_forms(1, 1, vec![self.form()])
    }
    fn value(&self, x: &[f64]) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, x[self.index])
    }
}

impl MatrixVar {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }
    /// Number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }
}

impl Variable for MatrixVar {
    fn len(&self) -> usize {
        self.rows * self.cols
    }
    fn expr(&self) -> AffineMatrix {
        let forms = (0..self.len())
            .map(|k| AffineForm::unknown(self.offset + k, 1.0))
            .collect();
        AffineMatrix::from_forms(self.rows, self.cols, forms)
    }
    fn value(&self, x: &[f64]) -> DMatrix<f64> {
        DMatrix::from_column_slice(
            self.rows,
            self.cols,
            &x[self.offset..self.offset + self.len()],
        )
    }
}

impl SymmetricVar {
    /// The order `n` of the `n × n` matrix.
    pub fn size(&self) -> usize {
        self.n
    }
    fn unknown_of(&self, i: usize, j: usize) -> usize {
        self.offset + triangle_index(i.min(j), i.max(j))
    }
}

impl Variable for SymmetricVar {
    fn len(&self) -> usize {
        triangle_len(self.n)
    }
    fn expr(&self) -> AffineMatrix {
        let n = self.n;
        let forms = (0..n * n)
            .map(|k| AffineForm::unknown(self.unknown_of(k % n, k / n), 1.0))
            .collect();
        AffineMatrix::from_forms(n, n, forms)
    }
    fn value(&self, x: &[f64]) -> DMatrix<f64> {
        DMatrix::from_fn(self.n, self.n, |i, j| x[self.unknown_of(i, j)])
    }
}
