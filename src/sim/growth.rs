//! The asymptotic growth rate of a sampled run, estimated from its tail by exact dynamic mode
//! decomposition (Tu et al., 2014) of the sample increments.
//!
//! After the last switching time a linear closed loop with constant exogenous inputs is affine,
//! `e_{k+1} = Φ e_k + c` with `Φ = exp(A_cl Δt)`, so the increments `d_k = e_{k+1} − e_k` obey
//! `d_{k+1} = Φ d_k` exactly (the constant cancels). With `D0 = [d_k0 … d_{N−2}]`,
//! `D1 = [d_k0+1 … d_{N−1}]` and the truncated SVD `D0 ≈ U_r Σ_r V_rᵀ`,
//! ```text
//!   Φ̃ = U_rᵀ D1 V_r Σ_r⁻¹,      rate = max_i ln|μ_i(Φ̃)| / Δt
//! ```
//! which equals the largest `Re λ(A_cl)` over the modes the run excites (up to integration
//! error). Modes below the truncation level are treated as absent.

use super::simulate::Trajectory;
use nalgebra::DMatrix;

/// Singular values below this fraction of the largest are dropped: 100x above the ~1e-7 relative
/// floor that adaptive steps leave in stiff, decayed components (so noise does not enter Φ̃).
const TRUNCATION: f64 = 1e-5;

/// Largest growth rate (1/s) of the excited modes over the samples from `tail_start` on, or
/// `None` when the tail is too short (fewer than `n + 3` uniform samples) or has converged to
/// rounding level (no increment above 1e-12 of the largest deviation of the run).
pub fn tail_growth_rate(traj: &Trajectory, tail_start: f64) -> Option<f64> {
    let nx = traj.n_states;
    let n = traj.len();
    let first = traj.times.iter().position(|&t| t >= tail_start)?;
    // Use only uniformly spaced samples: the last grid step may be shorter.
    let dt = traj.times.get(first + 1)? - traj.times[first];
    let mut last = n - 1;
    while last > first && ((traj.times[last] - traj.times[last - 1]) - dt).abs() > 1e-9 * dt {
        last -= 1;
    }
    let count = last - first; // number of increments
    if count < nx + 2 || nx == 0 || dt.is_nan() || dt <= 0.0 {
        return None;
    }
    let error = |k: usize, i: usize| traj.states[k * nx + i] - traj.references[k * nx + i];
    let inc = DMatrix::from_fn(nx, count, |i, j| {
        error(first + j + 1, i) - error(first + j, i)
    });
    let size = (0..n * nx)
        .map(|m| (traj.states[m] - traj.references[m]).abs())
        .fold(0.0, f64::max);
    if !inc.iter().all(|v| v.is_finite()) {
        return None;
    }
    if inc.amax() <= 1e-12 * size {
        return None;
    }
    let d0 = inc.columns(0, count - 1).into_owned();
    let d1 = inc.columns(1, count - 1).into_owned();
    let svd = d0.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let s = &svd.singular_values;
    let s_max = s.max();
    let kept: Vec<usize> = (0..s.len())
        .filter(|&i| s[i] > TRUNCATION * s_max)
        .collect();
    if kept.is_empty() {
        return None;
    }
    let u_r = u.select_columns(&kept);
    let v_r = v_t.select_rows(&kept).transpose();
    let mut phi = u_r.transpose() * d1 * v_r;
    for (j, &i) in kept.iter().enumerate() {
        phi.column_mut(j).scale_mut(1.0 / s[i]);
    }
    let rate = phi
        .complex_eigenvalues()
        .iter()
        .map(|mu| mu.norm().ln() / dt)
        .fold(f64::NEG_INFINITY, f64::max);
    rate.is_finite().then_some(rate)
}
