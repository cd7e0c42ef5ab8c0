//! Affine matrix expressions `E(x) = E₀ + Σ_k x_k E_k`, stored as a dense grid of sparse scalar
//! [`AffineForm`]s (the grid is small — an LMI block — while each entry touches few unknowns).
//!
//! Enough algebra to write `A X + X A' + B2 Y + Y' B2'` and the bounded-real-lemma block matrix
//! directly: `C·E`, `E·C`, `E'`, `E + F`, `s E`, `t I`, and block assembly with zero blocks.

use super::affine_form::AffineForm;
use super::error::LmiError;
use nalgebra::DMatrix;

/// A `rows × cols` matrix of affine forms, column-major.
#[derive(Debug, Clone, PartialEq)]
pub struct AffineMatrix {
    rows: usize,
    cols: usize,
    entries: Vec<AffineForm>,
}

fn mismatch(operation: &'static str, l: &AffineMatrix, r: (usize, usize)) -> LmiError {
    LmiError::ShapeMismatch {
        operation,
        left_rows: l.rows,
        left_cols: l.cols,
        right_rows: r.0,
        right_cols: r.1,
    }
}

impl AffineMatrix {
    /// From column-major forms. Panics if `forms.len() != rows · cols` (internal constructor).
    pub fn from_forms(rows: usize, cols: usize, forms: Vec<AffineForm>) -> Self {
        assert_eq!(forms.len(), rows * cols, "AffineMatrix::from_forms size");
        AffineMatrix {
            rows,
            cols,
            entries: forms,
        }
    }

    /// The constant expression `M`.
    pub fn constant(m: &DMatrix<f64>) -> Self {
        let forms = m.iter().map(|&v| AffineForm::constant(v)).collect();
        AffineMatrix::from_forms(m.nrows(), m.ncols(), forms)
    }

    /// The `rows × cols` zero expression.
    pub fn zeros(rows: usize, cols: usize) -> Self {
        AffineMatrix::from_forms(rows, cols, vec![AffineForm::default(); rows * cols])
    }

    /// `t I_n` for a scalar form `t` (e.g. `γ I`).
    pub fn identity_times(n: usize, t: &AffineForm) -> Self {
        let mut m = AffineMatrix::zeros(n, n);
        for i in 0..n {
            m.entries[i + i * n] = t.clone();
        }
        m
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.rows
    }
    /// Number of columns.
    pub fn ncols(&self) -> usize {
        self.cols
    }

    /// Entry `(i, j)`.
    pub fn entry(&self, i: usize, j: usize) -> &AffineForm {
        &self.entries[i + j * self.rows]
    }

    /// The Frobenius inner product `⟨C, E⟩ = Σ_ij C_ij E_ij = trace(Cᵀ E)` with a constant C of
    /// the same shape.
    pub fn inner(&self, c: &DMatrix<f64>) -> Result<AffineForm, LmiError> {
        if c.shape() != (self.rows, self.cols) {
            return Err(mismatch("inner product", self, c.shape()));
        }
        Ok(AffineForm::combination(
            c.iter().copied().zip(self.entries.iter()),
        ))
    }

    /// `trace E = Σ_i E_ii` (of the leading square part).
    pub fn trace(&self) -> AffineForm {
        AffineForm::combination((0..self.rows.min(self.cols)).map(|i| (1.0, self.entry(i, i))))
    }

    /// `E'`.
    pub fn transpose(&self) -> Self {
        let forms = (0..self.rows * self.cols)
            .map(|k| self.entry(k / self.cols, k % self.cols).clone())
            .collect();
        AffineMatrix::from_forms(self.cols, self.rows, forms)
    }

    /// `s E`.
    pub fn scaled(&self, s: f64) -> Self {
        let forms = self.entries.iter().map(|f| f.scaled(s)).collect();
        AffineMatrix::from_forms(self.rows, self.cols, forms)
    }

    /// `E + s F`.
    pub fn plus_scaled(&self, s: f64, other: &AffineMatrix) -> Result<Self, LmiError> {
        if (self.rows, self.cols) != (other.rows, other.cols) {
            return Err(mismatch("sum", self, (other.rows, other.cols)));
        }
        let forms = self
            .entries
            .iter()
            .zip(&other.entries)
            .map(|(a, b)| AffineForm::combination([(1.0, a), (s, b)]))
            .collect();
        Ok(AffineMatrix::from_forms(self.rows, self.cols, forms))
    }

    /// `E + F`.
    pub fn plus(&self, other: &AffineMatrix) -> Result<Self, LmiError> {
        self.plus_scaled(1.0, other)
    }

    /// `E - F`.
    pub fn minus(&self, other: &AffineMatrix) -> Result<Self, LmiError> {
        self.plus_scaled(-1.0, other)
    }

    /// `E + E'` (the symmetric part times two, e.g. `A X + (A X)'`).
    pub fn plus_transpose(&self) -> Result<Self, LmiError> {
        self.plus(&self.transpose())
    }

    /// `C E` for a constant `C`: `(C E)_ij = Σ_l C_il E_lj`.
    pub fn left_mul(&self, c: &DMatrix<f64>) -> Result<Self, LmiError> {
        if c.ncols() != self.rows {
            return Err(LmiError::ShapeMismatch {
                operation: "constant * expression",
                left_rows: c.nrows(),
                left_cols: c.ncols(),
                right_rows: self.rows,
                right_cols: self.cols,
            });
        }
        let rows = c.nrows();
        let forms = (0..rows * self.cols)
            .map(|k| {
                let (i, j) = (k % rows, k / rows);
                AffineForm::combination((0..self.rows).map(|l| (c[(i, l)], self.entry(l, j))))
            })
            .collect();
        Ok(AffineMatrix::from_forms(rows, self.cols, forms))
    }

    /// `E C` for a constant `C`: `(E C)_ij = Σ_l E_il C_lj`.
    pub fn right_mul(&self, c: &DMatrix<f64>) -> Result<Self, LmiError> {
        if c.nrows() != self.cols {
            return Err(mismatch(
                "expression * constant",
                self,
                (c.nrows(), c.ncols()),
            ));
        }
        let cols = c.ncols();
        let forms = (0..self.rows * cols)
            .map(|k| {
                let (i, j) = (k % self.rows, k / self.rows);
                AffineForm::combination((0..self.cols).map(|l| (c[(l, j)], self.entry(i, l))))
            })
            .collect();
        Ok(AffineMatrix::from_forms(self.rows, cols, forms))
    }

    /// Block assembly `[[E11, E12, …], [E21, …], …]`; `None` is a zero block whose size is taken
    /// from the other blocks of its block row and block column.
    pub fn blocks(grid: &[Vec<Option<&AffineMatrix>>]) -> Result<Self, LmiError> {
        let n_block_cols = grid.first().map_or(0, |r| r.len());
        let mut heights = Vec::with_capacity(grid.len());
        for (bi, row) in grid.iter().enumerate() {
            if row.len() != n_block_cols {
                return Err(LmiError::UnsizedBlock {
                    axis: "block row",
                    index: bi,
                });
            }
            let h = row.iter().flatten().map(|b| b.rows).next();
            heights.push(h.ok_or(LmiError::UnsizedBlock {
                axis: "block row",
                index: bi,
            })?);
        }
        let mut widths = Vec::with_capacity(n_block_cols);
        for bj in 0..n_block_cols {
            let w = grid.iter().filter_map(|r| r[bj]).map(|b| b.cols).next();
            widths.push(w.ok_or(LmiError::UnsizedBlock {
                axis: "block column",
                index: bj,
            })?);
        }
        let (rows, cols) = (heights.iter().sum::<usize>(), widths.iter().sum::<usize>());
        let mut out = AffineMatrix::zeros(rows, cols);
        let mut r0 = 0;
        for (bi, row) in grid.iter().enumerate() {
            let mut c0 = 0;
            for (bj, block) in row.iter().enumerate() {
                if let Some(b) = block {
                    if (b.rows, b.cols) != (heights[bi], widths[bj]) {
                        return Err(LmiError::BlockShape {
                            row: bi,
                            col: bj,
                            expected_rows: heights[bi],
                            expected_cols: widths[bj],
                            found_rows: b.rows,
                            found_cols: b.cols,
                        });
                    }
                    for j in 0..b.cols {
                        for i in 0..b.rows {
                            out.entries[(r0 + i) + (c0 + j) * rows] = b.entry(i, j).clone();
                        }
                    }
                }
                c0 += widths[bj];
            }
            r0 += heights[bi];
        }
        Ok(out)
    }

    /// `E(x)`.
    pub fn evaluate(&self, x: &[f64]) -> DMatrix<f64> {
        DMatrix::from_fn(self.rows, self.cols, |i, j| self.entry(i, j).evaluate(x))
    }

    /// `E₀`, the value at `x = 0`.
    pub fn constant_part(&self) -> DMatrix<f64> {
        DMatrix::from_fn(self.rows, self.cols, |i, j| {
            self.entry(i, j).constant_part()
        })
    }

    /// Checks `E(x) = E(x)'` for every `x`, i.e. `E_ij = E_ji` as affine forms, up to
    /// `rel_tol · max(1, largest coefficient)` (rounding from different summation orders).
    pub fn check_symmetric(&self, rel_tol: f64) -> Result<(), LmiError> {
        if self.rows != self.cols {
            return Err(LmiError::NotSquare {
                rows: self.rows,
                cols: self.cols,
            });
        }
        let scale = self
            .entries
            .iter()
            .fold(1.0f64, |m, f| m.max(f.magnitude()));
        for j in 0..self.cols {
            for i in 0..j {
                let deviation = self.entry(i, j).distance(self.entry(j, i));
                if deviation > rel_tol * scale {
                    return Err(LmiError::NotSymmetric {
                        row: i,
                        col: j,
                        deviation,
                    });
                }
            }
        }
        Ok(())
    }

    /// True if every constant and coefficient is finite.
    pub fn is_finite(&self) -> bool {
        self.entries.iter().all(AffineForm::is_finite)
    }

    /// Largest unknown index referenced, if any.
    pub fn max_index(&self) -> Option<usize> {
        self.entries.iter().filter_map(AffineForm::max_index).max()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lmi::{LmiProblem, Variable};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(r: usize, c: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
        DMatrix::from_fn(r, c, |_, _| rng.gen_range(-1.0..1.0))
    }

    /// `⟨C, E⟩` and `trace E` evaluated symbolically equal `trace(Cᵀ E)` and `trace E` computed
    /// with nalgebra at a random point; a shape mismatch is an error.
    #[test]
    fn inner_product_and_trace_match_nalgebra() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut p = LmiProblem::new();
        let y = p.matrix(3, 4);
        let x = p.symmetric(4);
        let point: Vec<f64> = (0..p.unknowns())
            .map(|_| rng.gen_range(-1.0..1.0))
            .collect();
        let c = random(3, 4, &mut rng);
        let (yv, xv) = (y.value(&point), x.value(&point));
        let inner = y.expr().inner(&c).unwrap().evaluate(&point);
        assert!((inner - (c.transpose() * &yv).trace()).abs() < 1e-12);
        assert!((x.expr().trace().evaluate(&point) - xv.trace()).abs() < 1e-12);
        assert!(y.expr().inner(&random(4, 3, &mut rng)).is_err());
    }

    /// `A X + X A' + B Y + Y' B'` built symbolically equals the same formula evaluated with
    /// nalgebra at a random point; the block matrix places every block where it belongs.
    #[test]
    fn lyapunov_expression_and_blocks_match_numeric_evaluation() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (n, m) = (4, 2);
        let mut p = LmiProblem::new();
        let xv = p.symmetric(n);
        let yv = p.matrix(m, n);
        let a = random(n, n, &mut rng);
        let b = random(n, m, &mut rng);
        let by = yv.expr().left_mul(&b).unwrap();
        let lyap = xv.expr().left_mul(&a).unwrap().plus_transpose().unwrap();
        let lyap = lyap.plus(&by).unwrap().plus(&by.transpose()).unwrap();
        let xr = by.transpose().right_mul(&b).unwrap(); // Y' B' B
        let x: Vec<f64> = (0..p.unknowns())
            .map(|_| rng.gen_range(-1.0..1.0))
            .collect();
        let (xm, ym) = (xv.value(&x), yv.value(&x));
        let expected = &a * &xm + &xm * a.transpose() + &b * &ym + ym.transpose() * b.transpose();
        assert!((lyap.evaluate(&x) - &expected).amax() < 1e-14 * 8.0);
        assert!((xr.evaluate(&x) - ym.transpose() * b.transpose() * &b).amax() < 1e-14 * 8.0);
        lyap.check_symmetric(1e-12).unwrap();
        assert!(matches!(
            yv.expr().check_symmetric(1e-12),
            Err(LmiError::NotSquare { .. })
        ));

        let top = lyap.clone();
        let c = AffineMatrix::constant(&b);
        let big = AffineMatrix::blocks(&[
            vec![Some(&top), Some(&c)],
            vec![None, Some(&c.transpose().right_mul(&b).unwrap())],
        ])
        .unwrap();
        let v = big.evaluate(&x);
        assert_eq!((v.nrows(), v.ncols()), (n + m, n + m));
        assert!((v.view((0, 0), (n, n)) - &expected).amax() < 1e-13);
        assert_eq!(v.view((0, n), (n, m)), b);
        assert_eq!(v.view((n, 0), (m, n)), DMatrix::<f64>::zeros(m, n));
        assert!((v.view((n, n), (m, m)) - b.transpose() * &b).amax() < 1e-14);
    }

    #[test]
    fn shape_errors_are_reported_not_panicked() {
        let mut p = LmiProblem::new();
        let y = p.matrix(2, 3);
        assert!(matches!(
            y.expr().left_mul(&DMatrix::zeros(2, 3)),
            Err(LmiError::ShapeMismatch { .. })
        ));
        assert!(matches!(
            y.expr().plus(&y.expr().transpose()),
            Err(LmiError::ShapeMismatch { .. })
        ));
        let e = y.expr();
        assert!(matches!(
            AffineMatrix::blocks(&[vec![None, Some(&e)], vec![None, Some(&e)]]),
            Err(LmiError::UnsizedBlock {
                axis: "block column",
                index: 0
            })
        ));
        let t = AffineMatrix::zeros(3, 3);
        assert!(matches!(
            AffineMatrix::blocks(&[vec![Some(&e), Some(&t)]]),
            Err(LmiError::BlockShape { .. })
        ));
    }
}
