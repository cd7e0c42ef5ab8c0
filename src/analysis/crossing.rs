//! The exact stability limit along a segment of the box, from a matrix pencil.
//!
//! Along `A(t) = A₀ + t D` (a segment in δ: A is affine in δ), an eigenvalue reaches the imaginary
//! axis exactly where the Lyapunov operator `L_t(X) = A(t) X + X A(t)ᵀ` on symmetric matrices
//! becomes singular: its eigenvalues are the sums `λ_i + λ_j` (i ≤ j) of eigenvalues of A(t) —
//! the operator is the Kronecker sum `A ⊕ A` restricted to symmetric X, of order n(n+1)/2 — and a
//! real eigenvalue at 0 gives `2λ = 0`, a pair `±iω` gives `λ + λ̄ = 0`. If A₀ is stable, every
//! sum has a negative real part, `L₀` is invertible and
//!
//! ```text
//!   L_t = L₀ + t L_D  singular   ⇔   −L₀⁻¹ L_D v = (1/t) v,
//! ```
//! so the candidates are `t = 1/μ` for the real positive eigenvalues μ of `−L₀⁻¹ L_D`. At the
//! smallest one, `t*`, all eigenvalues were in the open left half plane for `t < t*` (an
//! earlier crossing would have made the operator singular earlier), so the two eigenvalues
//! whose sum vanishes both have zero real part: `t*` is the first t at which A(t) is not
//! asymptotically stable. Each candidate is confirmed by the spectral abscissa of A(t), which
//! must be zero to `1e-6 (1 + ‖A(t)‖_F)`; a candidate that is not is skipped.

use super::eigen::{eigenvalues, spectral_abscissa};
use crate::linalg::LinalgError;
use nalgebra::DMatrix;

/// Largest state dimension for which the pencil (order n(n+1)/2) is formed.
pub const MAX_CROSSING_STATES: usize = 40;

/// The index of the symmetric coordinate `(i, j)`, `i ≤ j`, in a row-by-row upper triangle.
fn sym_index(n: usize, i: usize, j: usize) -> usize {
    let (i, j) = if i <= j { (i, j) } else { (j, i) };
    i * n - i * (i + 1) / 2 + j
}

/// The matrix of `X ↦ A X + X Aᵀ` on symmetric X in the coordinates `X_ij`, `i ≤ j`.
pub fn lyapunov_operator(a: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    let m = n * (n + 1) / 2;
    let mut l = DMatrix::zeros(m, m);
    // (A X + X Aᵀ)_kl = Σ_r A_kr X_rl + X_kr A_lr with X_rl = X_lr.
    for k in 0..n {
        for l_ in k..n {
            let row = sym_index(n, k, l_);
            for r in 0..n {
                l[(row, sym_index(n, r, l_))] += a[(k, r)];
                l[(row, sym_index(n, k, r))] += a[(l_, r)];
            }
        }
    }
    l
}

/// The first `t ∈ (0, t_max]` at which `A₀ + t D` has an eigenvalue on the imaginary axis, for a
/// stable `A₀` (module docs); `None` when there is none (or `A₀` is not stable, or n is above
/// [`MAX_CROSSING_STATES`]).
pub fn first_crossing(
    a0: &DMatrix<f64>,
    d: &DMatrix<f64>,
    t_max: f64,
) -> Result<Option<f64>, LinalgError> {
    let n = a0.nrows();
    if n == 0 || n > MAX_CROSSING_STATES || !(t_max > 0.0) {
        return Ok(None);
    }
    if spectral_abscissa(&eigenvalues(a0)?) >= 0.0 {
        return Ok(None);
    }
    let l0 = lyapunov_operator(a0);
    let ld = lyapunov_operator(d);
    let Some(solved) = l0.lu().solve(&ld) else {
        return Ok(None);
    };
    let m = -solved;
    if m.iter().any(|v| !v.is_finite()) {
        return Ok(None);
    }
    let mut candidates: Vec<f64> = eigenvalues(&m)?
        .into_iter()
        .filter(|mu| mu.re > 0.0 && mu.im.abs() <= 1e-6 * mu.re)
        .map(|mu| 1.0 / mu.re)
        .filter(|t| *t <= t_max)
        .collect();
    candidates.sort_by(f64::total_cmp);
    for t in candidates {
        let at = a0 + d * t;
        let alpha = spectral_abscissa(&eigenvalues(&at)?);
        if alpha.abs() <= 1e-6 * (1.0 + at.norm()) {
            return Ok(Some(t));
        }
    }
    Ok(None)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The operator's eigenvalues are the sums λ_i + λ_j, i ≤ j: for diag(−1, −2, −5) those are
    /// −2, −3, −6, −4, −7, −10.
    #[test]
    fn lyapunov_operator_has_the_pairwise_sums() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.3, 0.0, 0.0, -2.0, 0.7, 0.0, 0.0, -5.0]);
        let mut ev: Vec<f64> = eigenvalues(&lyapunov_operator(&a))
            .unwrap()
            .iter()
            .map(|e| e.re)
            .collect();
        ev.sort_by(f64::total_cmp);
        for (got, want) in ev.iter().zip([-10.0, -7.0, -6.0, -4.0, -3.0, -2.0]) {
            assert!((got - want).abs() < 1e-12, "{ev:?}");
        }
    }

    /// A Hopf crossing: A(t) = [[t − 1, 2], [−2, t − 1]] has eigenvalues t − 1 ± 2i, on the axis
    /// at t = 1; a real crossing: A(t) = [[−1, 1 + t], [0.5 + t, −1]] has eigenvalues
    /// −1 ± √((1 + t)(0.5 + t)), at 0 where (1 + t)(0.5 + t) = 1, t = (√17 − 3)/4.
    #[test]
    fn crossings_match_their_closed_forms() {
        let a0 = DMatrix::from_row_slice(2, 2, &[-1.0, 2.0, -2.0, -1.0]);
        let t = first_crossing(&a0, &DMatrix::identity(2, 2), 10.0)
            .unwrap()
            .unwrap();
        assert!((t - 1.0).abs() < 1e-12, "{t}");
        assert_eq!(
            first_crossing(&a0, &DMatrix::identity(2, 2), 0.5).unwrap(),
            None
        );
        let a0 = DMatrix::from_row_slice(2, 2, &[-1.0, 1.0, 0.5, -1.0]);
        let d = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1.0, 0.0]);
        let t = first_crossing(&a0, &d, 10.0).unwrap().unwrap();
        let exact = (17f64.sqrt() - 3.0) / 4.0;
        assert!((t - exact).abs() < 1e-12, "{t} vs {exact}");
    }
}
