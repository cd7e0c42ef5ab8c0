//! The LQR LMI in the Riccati variable P, whose maximal solution is the stabilising CARE solution.
//!
//! With `Q = C1ᵀC1`, `S = C1ᵀD12` and `R = D12ᵀD12 ≻ 0` (the H2 cost `‖z‖² = ‖C1 x + D12 u‖²`),
//!
//! ```text
//!   M(P) = [[AᵀP + PA + Q,  PB2 + S],
//!           [B2ᵀP + Sᵀ,     R      ]]  ⪰ 0
//!   ⇔ (Schur complement in R)   Ric(P) = AᵀP + PA + Q − (PB2 + S) R⁻¹ (B2ᵀP + Sᵀ) ⪰ 0,
//! ```
//!
//! and for (A, B2) stabilisable every such P satisfies `P ⪯ P₊`, the stabilising solution of
//! `Ric(P) = 0` (Willems 1971, the dissipation inequality). So `max ⟨W, P⟩` subject to
//! `M(P) ⪰ 0` has the maximiser P₊ for every weight `W ≻ 0`, and the H2-optimal (LQR) gain is
//! `K = R⁻¹ (B2ᵀP₊ + Sᵀ)`. With `W = B1 B1ᵀ` this is the Lagrange dual of the H2 synthesis SDP
//! in (X, Y) — but that weight only fixes P on the states B1 excites. A weight `W ≻ 0` fixes it
//! everywhere, and to first order in the solver's gap: a feasible P has `P₊ − P ⪰ 0` with
//! `⟨W, P₊ − P⟩` at most the gap, so `‖W^{1/2} (P₊ − P) W^{1/2}‖₂ ≤` gap, where the primal H2 gain
//! `−Y X⁻¹` is only accurate to about √gap (the H2 cost is quadratic in the gain error).

use super::formulation::FormulationError;
use crate::lmi::{AffineMatrix, LmiProblem, SymmetricVar, Variable};
use crate::plant::Plant;
use nalgebra::DMatrix;

/// A built LQR LMI problem: `max ⟨W, P⟩` s.t. `M(P) ⪰ 0`.
#[derive(Debug, Clone)]
pub struct LqrLmi {
    pub problem: LmiProblem,
    pub p: SymmetricVar,
}

/// `M(P)` of the module docs.
pub fn lqr_matrix(plant: &Plant, p: &AffineMatrix) -> Result<AffineMatrix, FormulationError> {
    let q = plant.c1.transpose() * &plant.c1;
    let s = plant.c1.transpose() * &plant.d12;
    let r = plant.d12.transpose() * &plant.d12;
    let top_left = p
        .right_mul(&plant.a)?
        .plus_transpose()?
        .plus(&AffineMatrix::constant(&q))?;
    let top_right = p.right_mul(&plant.b2)?.plus(&AffineMatrix::constant(&s))?;
    let bottom_left = top_right.transpose();
    let bottom_right = AffineMatrix::constant(&r);
    Ok(AffineMatrix::blocks(&[
        vec![Some(&top_left), Some(&top_right)],
        vec![Some(&bottom_left), Some(&bottom_right)],
    ])?)
}

/// `max ⟨W, P⟩` (as `min −⟨W, P⟩`) subject to `M(P) ⪰ εI`, for a symmetric `weight` W ≻ 0 and
/// a strictness margin `ε ≥ 0` (ε > 0 trades a little of the optimum for a P that satisfies
/// `M(P) ⪰ 0` with room for rounding).
pub fn lqr_lmi(
    plant: &Plant,
    weight: &DMatrix<f64>,
    margin: f64,
) -> Result<LqrLmi, FormulationError> {
    let n = plant.n_states();
    if weight.shape() != (n, n) {
        return Err(FormulationError::Shape {
            what: "the LQR LMI's weight",
            expected_rows: n,
            expected_cols: n,
            found_rows: weight.nrows(),
            found_cols: weight.ncols(),
        });
    }
    if !plant.is_finite() {
        return Err(FormulationError::NonFiniteVertex { vertex: 0 });
    }
    let mut problem = LmiProblem::new();
    let p = problem.symmetric(n);
    let m = lqr_matrix(plant, &p.expr())?;
    problem.add_positive(m, margin)?;
    problem.minimize(p.expr().inner(weight)?.scaled(-1.0))?;
    Ok(LqrLmi { problem, p })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lmi::{SolveStatus, SolverSettings};
    use crate::plant::examples::scalar_plant;
    use crate::riccati::{lqr, CareOptions};
    use rand::{Rng, SeedableRng};

    fn maximizer(plant: &Plant, weight: &DMatrix<f64>) -> DMatrix<f64> {
        let lmi = lqr_lmi(plant, weight, 0.0).unwrap();
        let sol = lmi.problem.solve(&SolverSettings::default()).unwrap();
        assert_eq!(sol.status, SolveStatus::Solved);
        sol.value(&lmi.p)
    }

    /// `ẋ = x + u + w`, `z = (x, u)`: `Ric(p) = 2p + 1 − p² = 0`, stabilising root `1 + √2`.
    #[test]
    fn scalar_maximizer_is_the_closed_form_care_root() {
        let p = maximizer(&scalar_plant(1.0, 1.0), &DMatrix::identity(1, 1))[(0, 0)];
        let exact = 1.0 + 2f64.sqrt();
        assert!((p - exact).abs() < 1e-7 * exact, "{p} vs {exact}");
        // With a = −2, b = 3: p = (a + √(a² + b²)) / b².
        let p = maximizer(&scalar_plant(-2.0, 3.0), &DMatrix::identity(1, 1))[(0, 0)];
        let exact = (-2.0 + 13f64.sqrt()) / 9.0;
        assert!((p - exact).abs() < 1e-7 * exact, "{p} vs {exact}");
    }

    /// Seeded random plants with a cross term `C1ᵀD12 ≠ 0`: for two different weights W ≻ 0 the
    /// maximiser is the tool's Schur-based CARE solution (a second method), and every feasible
    /// P, the maximiser included, bounds the LQR cost from below.
    #[test]
    fn maximizer_is_the_stabilizing_care_solution_for_any_positive_weight() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(23);
        let (n, nu, nz) = (5, 2, 4);
        let mut r = |rows, cols| DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0));
        for _ in 0..3 {
            let plant = Plant::new(r(n, n), r(n, 2), r(n, nu), r(nz, n), None, r(nz, nu)).unwrap();
            let exact = lqr(&plant, &CareOptions::default()).unwrap();
            let g = r(n, n);
            for weight in [
                DMatrix::identity(n, n),
                &g * g.transpose() + DMatrix::identity(n, n),
            ] {
                let p = maximizer(&plant, &weight);
                let tol = 1e-6 * n as f64 * exact.p.norm();
                assert!(
                    (&p - &exact.p).norm() < tol,
                    "{} vs tol {tol}",
                    (&p - &exact.p).norm()
                );
                let cost = (plant.b1.transpose() * &p * &plant.b1).trace();
                let optimum = exact.h2_norm.unwrap().powi(2);
                assert!(cost <= optimum * (1.0 + 1e-7), "{cost} > {optimum}");
            }
        }
    }

    #[test]
    fn bad_weight_shape_is_an_error() {
        let e = lqr_lmi(&scalar_plant(1.0, 1.0), &DMatrix::identity(2, 2), 0.0).unwrap_err();
        assert!(matches!(
            e,
            FormulationError::Shape {
                expected_rows: 1,
                found_rows: 2,
                ..
            }
        ));
    }
}
