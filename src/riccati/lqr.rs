//! H2-optimal (LQR) state feedback for a plant `x' = A x + B1 w + B2 u`, `z = C1 x + D11 w + D12 u`:
//!
//! ```text
//!   Q = C1ᵀ C1,  S = C1ᵀ D12,  R = D12ᵀ D12 ≻ 0,
//!   Aᵀ P + P A − (P B2 + S) R⁻¹ (B2ᵀ P + Sᵀ) + Q = 0,   K = R⁻¹ (B2ᵀ P + D12ᵀ C1),  u = −K x,
//!   ‖T_zw‖₂ = √trace(B1ᵀ P B1)   (finite only when D11 = 0),
//! ```
//! since P is then also the observability Gramian of the closed loop `(A − B2 K, C1 − D12 K)`.

use super::care::{solve_care, CareError, CareOptions};
use crate::plant::Plant;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// Why the LQR problem of a plant cannot be solved.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LqrError {
    /// A plant matrix has a NaN or infinite entry.
    #[error("the plant contains NaN or infinity")]
    NotFinite,
    /// `R = D12ᵀ D12` would be singular: `σ_min(D12) ≤ max(rows, cols) · ε · σ_max(D12)` (or
    /// D12 has fewer rows than columns, or is zero).
    #[error(
        "D12 ({rows}x{cols}) is not of full column rank (σ_min = {sigma_min:e}, σ_max = {sigma_max:e}): \
         the control is not penalised; use the LMI route (lmisyn synth)"
    )]
    D12RankDeficient {
        /// Rows of D12 (the number of outputs z).
        rows: usize,
        /// Columns of D12 (the number of inputs u).
        cols: usize,
        /// The smallest singular value of D12 (0 when it has fewer rows than columns).
        sigma_min: f64,
        /// The largest singular value of D12.
        sigma_max: f64,
    },
    /// The CARE with `Q = C1ᵀ C1`, `S = C1ᵀ D12`, `R = D12ᵀ D12` has no computable stabilising
    /// solution.
    #[error("LQR Riccati equation: {0}")]
    Care(#[from] CareError),
}

/// The H2-optimal state feedback.
#[derive(Debug, Clone)]
pub struct Lqr {
    /// The stabilising solution P = Pᵀ of the LQR CARE, n × n.
    pub p: DMatrix<f64>,
    /// u = −K x.
    pub k: DMatrix<f64>,
    /// `√trace(B1ᵀ P B1)`, the optimal closed-loop H2 norm; `None` when D11 ≠ 0 (infinite).
    pub h2_norm: Option<f64>,
    /// Relative residual of the CARE.
    pub residual: f64,
    /// Eigenvalues of A − B2 K.
    pub closed_loop_eigenvalues: Vec<Complex64>,
}

/// Checks that D12 has full column rank by its singular values, with the usual numerical-rank
/// tolerance `max(rows, cols) · ε · σ_max`. Returns `(σ_min, σ_max)`.
pub(super) fn check_d12_rank(d12: &DMatrix<f64>) -> Result<(f64, f64), (f64, f64)> {
    let (rows, cols) = d12.shape();
    if cols == 0 {
        return Ok((0.0, 0.0));
    }
    let sv = d12.singular_values();
    let sigma_max = sv.max();
    let sigma_min = if rows < cols { 0.0 } else { sv.min() };
    let tol = rows.max(cols) as f64 * f64::EPSILON * sigma_max;
    if sigma_max > 0.0 && sigma_min > tol {
        Ok((sigma_min, sigma_max))
    } else {
        Err((sigma_min, sigma_max))
    }
}

/// The LQR / H2-optimal state feedback of `plant`.
pub fn lqr(plant: &Plant, options: &CareOptions) -> Result<Lqr, LqrError> {
    if !plant.is_finite() {
        return Err(LqrError::NotFinite);
    }
    check_d12_rank(&plant.d12).map_err(|(sigma_min, sigma_max)| LqrError::D12RankDeficient {
        rows: plant.d12.nrows(),
        cols: plant.d12.ncols(),
        sigma_min,
        sigma_max,
    })?;
    let c1t = plant.c1.transpose();
    let q = &c1t * &plant.c1;
    let s = &c1t * &plant.d12;
    let r = plant.d12.transpose() * &plant.d12;
    let sol = solve_care(&plant.a, &plant.b2, &q, &r, Some(&s), options)?;
    let h2_norm = plant.d11.iter().all(|&v| v == 0.0).then(|| {
        let b1tpb1 = plant.b1.transpose() * &sol.p * &plant.b1;
        b1tpb1.trace().max(0.0).sqrt()
    });
    Ok(Lqr {
        p: sol.p,
        k: sol.k,
        h2_norm,
        residual: sol.residual,
        closed_loop_eigenvalues: sol.closed_loop_eigenvalues,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::lyapunov::solve_lyapunov;
    use rand::{Rng, SeedableRng};

    /// x' = a x + w + u, z = [x; u] (see `plant::examples`).
    fn scalar_plant(a: f64) -> Plant {
        crate::plant::examples::scalar_plant(a, 1.0)
    }

    #[test]
    fn scalar_lqr_closed_form() {
        // 2 a P − P² + 1 = 0 → P = a + √(a² + 1) = 1 / (√(a² + 1) − a) = K, H2 norm √P
        // (the second form has no cancellation for a < 0).
        for a in [-3.0, -0.5, 0.0, 0.7, 4.0] {
            let sol = lqr(&scalar_plant(a), &CareOptions::default()).unwrap();
            let p = 1.0 / ((a * a + 1.0).sqrt() - a);
            assert!(
                (sol.p[(0, 0)] - p).abs() < 4.0 * f64::EPSILON * p,
                "a = {a}"
            );
            assert!((sol.k[(0, 0)] - p).abs() < 4.0 * f64::EPSILON * p);
            assert!((sol.h2_norm.unwrap() - p.sqrt()).abs() < 4.0 * f64::EPSILON * p);
        }
    }

    #[test]
    fn h2_norm_equals_closed_loop_gramian_norm() {
        // Second method: ‖T_zw‖₂² = trace(Cc Wc Ccᵀ), Wc from Ac Wc + Wc Acᵀ + B1 B1ᵀ = 0.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(41);
        let (n, nw, nu, nz) = (6, 2, 2, 4);
        let mut r = |rows, cols| DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0));
        let plant = Plant::new(r(n, n), r(n, nw), r(n, nu), r(nz, n), None, r(nz, nu)).unwrap();
        let sol = lqr(&plant, &CareOptions::default()).unwrap();
        let cl = plant.closed_loop(&sol.k);
        let wc = solve_lyapunov(&cl.a, &(&cl.b * cl.b.transpose())).unwrap();
        let h2 = (&cl.c * wc * cl.c.transpose()).trace().sqrt();
        let ours = sol.h2_norm.unwrap();
        assert!((ours - h2).abs() < 1e-10 * h2, "{ours} vs {h2}");
    }

    #[test]
    fn nonzero_d11_gives_a_gain_but_no_h2_norm() {
        let mut plant = scalar_plant(1.0);
        plant.d11[(0, 0)] = 0.5;
        let sol = lqr(&plant, &CareOptions::default()).unwrap();
        assert!(sol.h2_norm.is_none());
    }

    #[test]
    fn rank_deficient_d12_is_an_error() {
        let mut plant = scalar_plant(1.0);
        plant.d12[(1, 0)] = 0.0;
        let err = lqr(&plant, &CareOptions::default()).unwrap_err();
        assert!(matches!(err, LqrError::D12RankDeficient { .. }), "{err}");
    }
}
