//! A-posteriori checks of an LMI certificate `(X, Y[, γ])` at every design point, by
//! eigenvalue tests in the original coordinates — independent of what the solver claimed.
//!
//! Because the plant is affine in δ and each LMI is affine in the plant, the LMIs holding at every
//! vertex certify the whole box (quadratic stability with a common X).

use super::formulation::{h2_lyapunov_matrix, h2_output_cost, hinf_residual};
use super::vertex_set::DesignPoints;
use crate::lmi::AffineMatrix;
use nalgebra::DMatrix;
use rayon::prelude::*;

/// The largest eigenvalue of the H∞ LMI at every design point (`< 0`: holds), in parallel;
/// `+∞` (not holding) at the points reached after the deadline.
pub fn hinf_residuals(
    points: &DesignPoints,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    gamma: f64,
    decay_rate: f64,
) -> Vec<(u64, f64)> {
    (0..points.len())
        .into_par_iter()
        .map(|i| {
            if points.expired() {
                return (i, f64::INFINITY);
            }
            let r =
                hinf_residual(&points.plant(i), x, y, gamma, decay_rate).unwrap_or(f64::INFINITY);
            (i, if r.is_nan() { f64::INFINITY } else { r })
        })
        .collect()
}

/// The points where the H∞ LMI fails (`residual ≥ 0`), worst first.
pub fn violations(residuals: &[(u64, f64)]) -> Vec<(u64, f64)> {
    let mut v: Vec<(u64, f64)> = residuals
        .iter()
        .copied()
        .filter(|(_, r)| *r >= 0.0)
        .collect();
    v.sort_by(|a, b| b.1.total_cmp(&a.1));
    v
}

/// The worst residual.
pub fn worst(residuals: &[(u64, f64)]) -> (u64, f64) {
    residuals
        .iter()
        .copied()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, f64::INFINITY))
}

/// The smallest γ (to relative 1e-10) at which the fixed `(X, Y)` satisfy the H∞ LMI at every
/// design point, searched below `gamma_hi` (at which it must hold).
///
/// Per point, with `L = A X + X Aᵀ + 2αX + B2 Y + Yᵀ B2ᵀ ≺ 0` and `Z = C1 X + D12 Y`, the Schur
/// complement of L gives the exact level
/// `γ_i = λ_max([[0, D11ᵀ], [D11, 0]] + [B1ᵀ; Z] (−L)⁻¹ [B1, Zᵀ])` (the LMI is
/// `M₀ − γ·diag(0, I, I) ≺ 0`); the largest over the points, raised by 1e-10 relative, is then
/// confirmed by the eigenvalue test at every point. Where rounding spoils that confirmation, the
/// level is found by bisection on the eigenvalue test (whose largest eigenvalue decreases in γ).
pub fn certified_gamma(
    points: &DesignPoints,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    gamma_hi: f64,
    decay_rate: f64,
) -> Option<f64> {
    let holds = |g: f64| {
        hinf_residuals(points, x, y, g, decay_rate)
            .iter()
            .all(|(_, r)| *r < 0.0)
    };
    if !holds(gamma_hi) {
        return None;
    }
    let exact = (0..points.len())
        .into_par_iter()
        .map(|i| {
            if points.expired() {
                return None;
            }
            schur_level(&points.plant(i), x, y, decay_rate)
        })
        .try_reduce(|| 0.0, |a, b| Some(a.max(b)));
    if let Some(level) = exact {
        let candidate = (level * (1.0 + 1e-10)).max(f64::MIN_POSITIVE);
        if candidate <= gamma_hi && holds(candidate) {
            return Some(candidate);
        }
    }
    if points.expired() {
        return None;
    }
    let mut hi = gamma_hi;
    let mut lo = gamma_hi * 0.5;
    while holds(lo) {
        hi = lo;
        lo *= 0.5;
        if lo < 1e-300 {
            return Some(hi);
        }
    }
    while hi / lo - 1.0 > 1e-10 {
        let mid = (lo * hi).sqrt();
        if holds(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// `λ_max(Bᵀ (−L)⁻¹ B)` (at least 0) for `L ≺ 0`: by the Schur complement, the smallest c with
/// `c L + B Bᵀ ≺ 0`. `None` unless `L ≺ 0` (Cholesky of the symmetrised −L).
pub(super) fn schur_scale(l: &DMatrix<f64>, b: &DMatrix<f64>) -> Option<f64> {
    let chol = ((l + l.transpose()) * -0.5).cholesky()?;
    let w = chol.l().solve_lower_triangular(b)?;
    let top = (w.transpose() * &w).symmetric_eigen().eigenvalues.max();
    top.is_finite().then_some(top.max(0.0))
}

/// The exact H∞ level of `(X, Y)` at one plant (see [`certified_gamma`]); `None` when the
/// Lyapunov block is not negative definite.
pub(super) fn schur_level(
    plant: &crate::plant::Plant,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    decay_rate: f64,
) -> Option<f64> {
    let ax = &plant.a * x;
    let by = &plant.b2 * y;
    let l = &ax + ax.transpose() + &by + by.transpose() + x * (2.0 * decay_rate);
    let neg = ((&l + l.transpose()) * -0.5).cholesky()?;
    let z = &plant.c1 * x + &plant.d12 * y;
    let (nw, nz) = (plant.n_disturbances(), plant.n_outputs());
    let mut b = DMatrix::zeros(x.nrows(), nw + nz);
    b.columns_mut(0, nw).copy_from(&plant.b1);
    b.columns_mut(nw, nz).copy_from(&z.transpose());
    let mut m = b.transpose() * neg.solve(&b);
    for r in 0..nz {
        for c in 0..nw {
            m[(nw + r, c)] += plant.d11[(r, c)];
            m[(c, nw + r)] += plant.d11[(r, c)];
        }
    }
    let top = ((&m + m.transpose()) * 0.5)
        .symmetric_eigen()
        .eigenvalues
        .max();
    top.is_finite().then_some(top.max(0.0))
}

/// The H2 certificate's residuals at every point: `λ_max(A X + X Aᵀ + 2αX + B2 Y + Yᵀ B2ᵀ + B1 B1ᵀ)`
/// (must be `< 0`) and the squared bound `trace(Z X⁻¹ Zᵀ)` with `Z = C1 X + D12 Y` that X
/// certifies there (infinite if X is not positive definite).
pub fn h2_residuals(
    points: &DesignPoints,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
    decay_rate: f64,
) -> Vec<(u64, f64, f64)> {
    (0..points.len())
        .into_par_iter()
        .map(|i| {
            if points.expired() {
                return (i, f64::INFINITY, f64::INFINITY);
            }
            let plant = points.plant(i);
            let c = AffineMatrix::constant;
            let Ok(lyap) = h2_lyapunov_matrix(&plant, &c(x), &c(y), decay_rate) else {
                return (i, f64::INFINITY, f64::INFINITY);
            };
            let lyap = lyap.constant_part();
            let lyap_max = ((&lyap + lyap.transpose()) * 0.5)
                .symmetric_eigen()
                .eigenvalues
                .max();
            let cost = h2_output_cost(&plant, x, y).unwrap_or(f64::INFINITY);
            let nan_to_inf = |v: f64| if v.is_nan() { f64::INFINITY } else { v };
            (i, nan_to_inf(lyap_max), cost)
        })
        .collect()
}
