//! The stabilising solution of `Fᵀ P + P F − P G P + Q = 0` (G, Q symmetric, G possibly
//! indefinite) by the Schur method (Laub, IEEE TAC 24, 1979):
//!
//! ```text
//!   H = [[F, −G], [−Q, −Fᵀ]] = U T Uᵀ,   T11 holding the n stable eigenvalues,
//!   P = U21 U11⁻¹,                        eig(F − G P) = eig(T11).
//! ```
//! The columns `[U11; U21]` span the stable invariant subspace; it is a graph (U11 invertible)
//! exactly when the stabilising solution exists. Steps: symplectic balancing ([`super::balance`]),
//! ordered real Schur form, the imaginary-axis test, a solve with U11ᵀ (never an inverse) after
//! checking its condition number, symmetrisation, Newton refinement ([`super::refine`]), and
//! verification of the closed loop and the residual.

use super::balance::symplectic_scaling;
use super::care::{check_finite, check_shape, check_symmetric, CareError, CareOptions};
use super::refine::{newton_refine, symmetrize};
use crate::linalg::schur::{Ordering, RealSchur};
use nalgebra::DMatrix;
use num_complex::Complex64;

/// The stabilising solution with its diagnostics.
#[derive(Debug, Clone)]
pub struct RiccatiSolution {
    /// P = Pᵀ.
    pub p: DMatrix<f64>,
    /// `F − G P`.
    pub closed_loop: DMatrix<f64>,
    /// Eigenvalues of `F − G P` (computed from it, after refinement).
    pub closed_loop_eigenvalues: Vec<Complex64>,
    /// Relative Frobenius residual (see `riccati_residual` in `src/riccati/refine.rs`).
    pub residual: f64,
    /// Condition number of U11.
    pub u11_condition: f64,
    /// `min |Re λ(H)| / ‖H‖_F` of the (balanced) Hamiltonian.
    pub imaginary_axis_distance: f64,
    /// Accepted Newton refinement steps.
    pub refinement_steps: usize,
}

/// Solves `Fᵀ P + P F − P G P + Q = 0` for the P that makes `F − G P` stable.
pub fn solve_symmetric_riccati(
    f: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    options: &CareOptions,
) -> Result<RiccatiSolution, CareError> {
    let n = f.nrows();
    check_shape("F", f, n, n)?;
    check_shape("G", g, n, n)?;
    check_shape("Q", q, n, n)?;
    check_finite("F", f)?;
    check_finite("G", g)?;
    check_finite("Q", q)?;
    check_symmetric("G", g)?;
    check_symmetric("Q", q)?;
    if n == 0 {
        return Ok(RiccatiSolution {
            p: DMatrix::zeros(0, 0),
            closed_loop: DMatrix::zeros(0, 0),
            closed_loop_eigenvalues: vec![],
            residual: 0.0,
            u11_condition: 1.0,
            imaginary_axis_distance: f64::INFINITY,
            refinement_steps: 0,
        });
    }

    let mut h = DMatrix::<f64>::zeros(2 * n, 2 * n);
    for j in 0..n {
        for i in 0..n {
            h[(i, j)] = f[(i, j)];
            h[(i, n + j)] = -0.5 * (g[(i, j)] + g[(j, i)]);
            h[(n + i, j)] = -0.5 * (q[(i, j)] + q[(j, i)]);
            h[(n + i, n + j)] = -f[(j, i)];
        }
    }
    // T⁻¹ H T with T = diag(D, D⁻¹): entry (i, j) is scaled by t_j / t_i (exact: powers of 2).
    let d = if options.balance {
        Some(symplectic_scaling(&h)?)
    } else {
        None
    };
    if let Some(d) = &d {
        let t = |i: usize| if i < n { d[i] } else { 1.0 / d[i - n] };
        for j in 0..2 * n {
            for i in 0..2 * n {
                h[(i, j)] *= t(j) / t(i);
            }
        }
    }

    let (schur, stable) = RealSchur::new_ordered(&h, Ordering::StableFirst)?;
    let h_norm = h.norm();
    let distance = schur
        .eigenvalues
        .iter()
        .map(|e| e.re.abs())
        .fold(f64::INFINITY, f64::min)
        / h_norm;
    if stable != n || distance.is_nan() || distance <= options.imaginary_axis_tol {
        return Err(CareError::ImaginaryAxisEigenvalues {
            min_distance: distance,
        });
    }

    let u11 = schur.u.view((0, 0), (n, n)).into_owned();
    let u21 = schur.u.view((n, 0), (n, n));
    let sv = u11.singular_values();
    let cond = sv.max() / sv.min();
    if cond.is_nan() || cond > options.max_u11_condition {
        return Err(CareError::IllConditioned { cond });
    }
    // P U11 = U21  ⇔  U11ᵀ Pᵀ = U21ᵀ.
    let lu = u11.transpose().lu();
    let mut p = lu
        .solve(&u21.transpose())
        .ok_or(CareError::IllConditioned {
            cond: f64::INFINITY,
        })?
        .transpose();
    if let Some(d) = &d {
        // P = D⁻¹ P̃ D⁻¹.
        for j in 0..n {
            for i in 0..n {
                p[(i, j)] /= d[i] * d[j];
            }
        }
    }
    symmetrize(&mut p);

    let refined = newton_refine(f, g, q, p, options.max_refinement_steps);
    let closed_loop = f - g * &refined.p;
    // LAPACK dgeev: nalgebra's Schur iteration has no iteration cap and was seen to hang on
    // some COMPleib closed loops.
    let closed_loop_eigenvalues: Vec<Complex64> =
        crate::analysis::eigen::eigenvalues(&closed_loop)?;
    check_accepted(
        &closed_loop_eigenvalues,
        refined.residual,
        options.max_residual,
    )?;
    Ok(RiccatiSolution {
        p: refined.p,
        closed_loop,
        closed_loop_eigenvalues,
        residual: refined.residual,
        u11_condition: cond,
        imaginary_axis_distance: distance,
        refinement_steps: refined.steps,
    })
}

/// The acceptance test of a computed solution: a stable closed loop, and a relative residual
/// within `max_residual`.
pub(super) fn check_accepted(
    closed_loop_eigenvalues: &[Complex64],
    residual: f64,
    max_residual: f64,
) -> Result<(), CareError> {
    let max_real_part = closed_loop_eigenvalues
        .iter()
        .map(|e| e.re)
        .fold(f64::MIN, f64::max);
    if max_real_part.is_nan() || max_real_part >= 0.0 {
        return Err(CareError::ClosedLoopUnstable { max_real_part });
    }
    if residual.is_nan() || residual > max_residual {
        return Err(CareError::Inaccurate {
            residual,
            tolerance: max_residual,
        });
    }
    Ok(())
}
