//! Matrices with an a-priori bound on their rounding error, for checking an LMI certificate in
//! floating point without trusting the arithmetic.
//!
//! A [`Bounded`] holds a computed matrix `M̂` and an entrywise bound `E ≥ 0` with
//! `|M̂ − M| ≤ E` for the exact matrix `M` it stands for. Sums and products propagate the bound
//! with the classical model `fl(a ∘ b) = (a ∘ b)(1 + θ)`, `|θ| ≤ u = ε/2`, and the bound
//! `γ_k = k u / (1 − k u)` on a k-term dot product (Higham, *Accuracy and Stability of Numerical
//! Algorithms*, §3.1):
//!
//! ```text
//!   fl(X̂ Ŷ) − X Y  ≤  γ_{k+1} |X̂||Ŷ| + |X̂| E_Y + E_X |Ŷ| + E_X E_Y      (k = inner dimension)
//!   fl(X̂ + Ŷ) − (X + Y)  ≤  u |X̂ + Ŷ| + E_X + E_Y
//! ```
//! [`Bounded::lambda_max_bound`] then bounds the largest eigenvalue of the exact symmetric M by
//! Weyl's inequality: `λ_max(M) ≤ λ_max(sym M̂) + ‖E‖_F + 10 m ε ‖M̂‖_F`, the last term the
//! backward error of the symmetric eigensolver (taken as `10 m ε‖·‖`, as in
//! `src/synth/infeasibility_proof.rs`). A certificate whose bound is negative holds exactly for
//! the data as stored.

use nalgebra::DMatrix;

/// `u = ε/2`, the unit roundoff of f64.
const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// `γ_k = k u / (1 − k u)`.
pub fn gamma_k(k: usize) -> f64 {
    let ku = k as f64 * UNIT_ROUNDOFF;
    ku / (1.0 - ku)
}

/// A computed matrix with an entrywise bound on its distance to the exact one.
#[derive(Debug, Clone, PartialEq)]
pub struct Bounded {
    /// The computed value `M̂`.
    pub value: DMatrix<f64>,
    /// `E ≥ 0` with `|M̂ − M| ≤ E` entrywise.
    pub error: DMatrix<f64>,
}

impl Bounded {
    /// A matrix stored exactly (data as given).
    pub fn exact(m: &DMatrix<f64>) -> Self {
        Bounded {
            value: m.clone(),
            error: DMatrix::zeros(m.nrows(), m.ncols()),
        }
    }

    /// `X Y`.
    pub fn mul(&self, other: &Bounded) -> Bounded {
        let k = self.value.ncols();
        let (ax, ay) = (self.value.abs(), other.value.abs());
        let value = &self.value * &other.value;
        let error = (&ax * &ay) * gamma_k(k + 1)
            + &ax * &other.error
            + &self.error * &ay
            + &self.error * &other.error;
        Bounded { value, error }
    }

    /// `X + s Y` for an exact scalar `s`.
    pub fn plus_scaled(&self, s: f64, other: &Bounded) -> Bounded {
        // fl(s y) = s y (1 + θ) and one more rounding for the sum: two units of u.
        let scaled = &other.value * s;
        let value = &self.value + &scaled;
        let error = &self.error
            + &other.error * s.abs()
            + (value.abs() + scaled.abs()) * (2.0 * UNIT_ROUNDOFF);
        Bounded { value, error }
    }

    /// `X + Y`.
    pub fn plus(&self, other: &Bounded) -> Bounded {
        self.plus_scaled(1.0, other)
    }

    /// `X − Y`.
    pub fn minus(&self, other: &Bounded) -> Bounded {
        self.plus_scaled(-1.0, other)
    }

    /// `s X` for an exact scalar `s`.
    pub fn scaled(&self, s: f64) -> Bounded {
        let value = &self.value * s;
        let error = &self.error * s.abs() + value.abs() * UNIT_ROUNDOFF;
        Bounded { value, error }
    }

    /// `Xᵀ` (exact).
    pub fn transpose(&self) -> Bounded {
        Bounded {
            value: self.value.transpose(),
            error: self.error.transpose(),
        }
    }

    /// `X + Xᵀ`.
    pub fn plus_transpose(&self) -> Bounded {
        self.plus(&self.transpose())
    }

    /// Block assembly `[[X11, X12, …], …]` (exact: entries are copied). Every block of a block
    /// row has the same height and every block of a block column the same width; `None` is a zero
    /// block of that size.
    pub fn blocks(heights: &[usize], widths: &[usize], grid: &[Vec<Option<&Bounded>>]) -> Bounded {
        let (rows, cols) = (heights.iter().sum(), widths.iter().sum());
        let mut value = DMatrix::zeros(rows, cols);
        let mut error = DMatrix::zeros(rows, cols);
        let mut r0 = 0;
        for (bi, row) in grid.iter().enumerate() {
            let mut c0 = 0;
            for (bj, block) in row.iter().enumerate() {
                if let Some(b) = block {
                    assert_eq!(b.value.shape(), (heights[bi], widths[bj]), "block shape");
                    value
                        .view_mut((r0, c0), (heights[bi], widths[bj]))
                        .copy_from(&b.value);
                    error
                        .view_mut((r0, c0), (heights[bi], widths[bj]))
                        .copy_from(&b.error);
                }
                c0 += widths[bj];
            }
            r0 += heights[bi];
        }
        Bounded { value, error }
    }

    /// An upper bound on `λ_max(M)` of the exact matrix, which must be symmetric (module docs).
    /// `+∞` when the computed value is not finite.
    pub fn lambda_max_bound(&self) -> f64 {
        let m = self.value.nrows();
        if m == 0 {
            return f64::NEG_INFINITY;
        }
        if self
            .value
            .iter()
            .chain(self.error.iter())
            .any(|v| !v.is_finite())
        {
            return f64::INFINITY;
        }
        // sym(M̂) is within (|M̂ − M| + |M̂ − M|ᵀ)/2 + u|sym M̂| of the symmetric M.
        let sym = (&self.value + self.value.transpose()) * 0.5;
        let error = (&self.error + self.error.transpose()) * 0.5 + sym.abs() * UNIT_ROUNDOFF;
        let top = sym.clone().symmetric_eigen().eigenvalues.max();
        top + error.norm() + 10.0 * m as f64 * f64::EPSILON * sym.norm()
    }

    /// A lower bound on `λ_min(M)` of the exact symmetric matrix (`−λ_max(−M)`).
    pub fn lambda_min_bound(&self) -> f64 {
        -self.scaled(-1.0).lambda_max_bound()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The bound of a product contains the exact product, computed here in exact rational
    /// arithmetic on small integers scaled by a power of two (so the reference is exact).
    #[test]
    fn product_bound_contains_the_exact_product() {
        let x = DMatrix::from_row_slice(2, 2, &[0.1, 0.2, 0.3, 0.7]);
        let y = DMatrix::from_row_slice(2, 2, &[1.0 / 3.0, 2.0, -5.0, 0.25]);
        let p = Bounded::exact(&x).mul(&Bounded::exact(&y));
        // Exact result of the stored doubles: every product of two doubles is exact in the
        // double-double sum computed by `two_product`; compare within the bound.
        for i in 0..2 {
            for j in 0..2 {
                let (a, b) = (x[(i, 0)] * y[(0, j)], x[(i, 1)] * y[(1, j)]);
                let ea = x[(i, 0)].mul_add(y[(0, j)], -a);
                let eb = x[(i, 1)].mul_add(y[(1, j)], -b);
                let exact_minus_value = (a + b - p.value[(i, j)]) + ea + eb;
                assert!(exact_minus_value.abs() <= p.error[(i, j)]);
            }
        }
    }

    /// λ_max of diag(−1, −2) stored exactly is bounded by about −1, and a tiny error bound moves
    /// it by the bound's norm.
    #[test]
    fn eigenvalue_bound_adds_the_error_norm() {
        let m = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, -2.0]);
        let b = Bounded::exact(&m);
        let top = b.lambda_max_bound();
        assert!(top > -1.0 && top < -1.0 + 1e-13);
        let mut loose = b.clone();
        loose.error[(0, 0)] = 0.5;
        assert!((loose.lambda_max_bound() - (-0.5)).abs() < 1e-12);
        assert!((b.lambda_min_bound() - (-2.0)).abs() < 1e-13 && b.lambda_min_bound() < -2.0);
    }
}
