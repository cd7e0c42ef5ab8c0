//! Residual of the symmetric Riccati equation and Newton (Kleinman) refinement of a solution.
//!
//! ```text
//!   Res(P) = Fᵀ P + P F − P G P + Q
//!   Res(P + Δ) = Res(P) + A_cᵀ Δ + Δ A_c − Δ G Δ,      A_c = F − G P,
//! ```
//! so a Newton step solves the Lyapunov equation `A_cᵀ Δ + Δ A_c + Res(P) = 0` (the
//! defect-correction form of Kleinman's iteration, which works for indefinite G too).

use crate::linalg::schur::RealSchur;
use nalgebra::DMatrix;

/// `Res(P) = Fᵀ P + P F − P G P + Q` and its size relative to the terms,
/// `‖Res‖_F / (‖Q‖_F + 2 ‖Fᵀ P‖_F + ‖P G₊ P‖_F + ‖P G₋ P‖_F)` (0 when every term is 0),
/// where `G = G₊ − G₋` splits G into its positive and negative semidefinite parts (by its
/// eigendecomposition). For G ⪰ 0 (LQR) this is the usual `‖P G P‖_F`. For the indefinite H∞
/// `G = B2 R⁻¹ B2ᵀ − γ⁻² B1 B1ᵀ` near γ*, P is large and the two parts of `P G P` cancel: scaling
/// by the cancelled `‖P G P‖_F` alone measured rounding as a relative residual of 1e-7 and
/// rejected accurate solutions (the TWIP γ* came out 0.2 % too high).
pub fn riccati_residual(
    f: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: &DMatrix<f64>,
) -> (DMatrix<f64>, f64) {
    let ftp = f.transpose() * p;
    let pgp = p * g * p;
    let res = &ftp + ftp.transpose() - &pgp + q;
    let scale = q.norm() + 2.0 * ftp.norm() + split_quadratic_norm(g, p).max(pgp.norm());
    let relative = if scale > 0.0 {
        res.norm() / scale
    } else {
        res.norm()
    };
    (res, relative)
}

/// `‖P G₊ P‖_F + ‖P G₋ P‖_F` with `G = V Λ Vᵀ`, `G± = Σ_{±λ_k > 0} |λ_k| v_k v_kᵀ`.
fn split_quadratic_norm(g: &DMatrix<f64>, p: &DMatrix<f64>) -> f64 {
    let n = g.nrows();
    let eig = g.clone().symmetric_eigen();
    if eig.eigenvalues.iter().all(|&l| l >= 0.0) {
        return (p * g * p).norm();
    }
    let w = p * &eig.eigenvectors;
    let mut plus = DMatrix::<f64>::zeros(n, n);
    let mut minus = DMatrix::<f64>::zeros(n, n);
    for (k, &l) in eig.eigenvalues.iter().enumerate() {
        let col = w.column(k);
        let target = if l > 0.0 { &mut plus } else { &mut minus };
        target.ger(l.abs(), &col, &col, 1.0);
    }
    plus.norm() + minus.norm()
}

/// A refined solution.
#[derive(Debug, Clone)]
pub struct Refined {
    pub p: DMatrix<f64>,
    pub residual: f64,
    /// Accepted Newton steps.
    pub steps: usize,
}

/// Applies up to `max_steps` Newton steps to `p`, keeping a step only if it lowers the relative
/// residual, and stopping when the decrease stalls (less than a factor 2), the residual reaches
/// `n ε`, or a Lyapunov solve is singular (closed loop too close to the imaginary axis).
pub fn newton_refine(
    f: &DMatrix<f64>,
    g: &DMatrix<f64>,
    q: &DMatrix<f64>,
    p: DMatrix<f64>,
    max_steps: usize,
) -> Refined {
    let floor = f.nrows() as f64 * f64::EPSILON;
    newton_steps(
        p,
        max_steps,
        floor,
        |p| riccati_residual(f, g, q, p),
        |p| f - g * p,
    )
}

/// The Newton loop for any form of the Riccati residual: `residual(P)` gives `(Res(P), relative
/// size)`, `closed_loop(P)` the `A_c` of the step `A_cᵀ Δ + Δ A_c + Res(P) = 0`. A step is kept
/// only if it lowers the relative residual; the loop stops when the decrease stalls (less than a
/// factor 2), the residual reaches ε (or `floor`), or a Lyapunov solve is singular.
pub fn newton_steps(
    p: DMatrix<f64>,
    max_steps: usize,
    floor: f64,
    residual: impl Fn(&DMatrix<f64>) -> (DMatrix<f64>, f64),
    closed_loop: impl Fn(&DMatrix<f64>) -> DMatrix<f64>,
) -> Refined {
    let (mut res, mut rel) = residual(&p);
    let mut best = Refined {
        p,
        residual: rel,
        steps: 0,
    };
    for _ in 0..max_steps {
        if rel.is_nan() || rel <= f64::EPSILON {
            break;
        }
        let Some(delta) = solve_lyapunov_transposed(&closed_loop(&best.p), &res) else {
            break;
        };
        let mut candidate = &best.p + delta;
        symmetrize(&mut candidate);
        let (cand_res, cand_rel) = residual(&candidate);
        if cand_rel.is_nan() || cand_rel >= rel {
            break;
        }
        let stalled = cand_rel > 0.5 * rel || cand_rel <= floor;
        best = Refined {
            p: candidate,
            residual: cand_rel,
            steps: best.steps + 1,
        };
        res = cand_res;
        rel = cand_rel;
        if stalled {
            break;
        }
    }
    best
}

/// Replaces `m` by `(m + mᵀ) / 2`.
pub fn symmetrize(m: &mut DMatrix<f64>) {
    let n = m.nrows();
    for j in 0..n {
        for i in (j + 1)..n {
            let v = 0.5 * (m[(i, j)] + m[(j, i)]);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
}

/// Solves `A_cᵀ X + X A_c + C = 0` with one real Schur form `A_cᵀ = U T Uᵀ`:
/// `T Y + Y Tᵀ = −Uᵀ C U` (LAPACK `dtrsyl`), `X = U Y Uᵀ`. `None` if the equation is singular
/// to working precision or LAPACK fails.
pub(super) fn solve_lyapunov_transposed(
    ac: &DMatrix<f64>,
    c: &DMatrix<f64>,
) -> Option<DMatrix<f64>> {
    let n = ac.nrows();
    let schur = RealSchur::new(&ac.transpose()).ok()?;
    let mut y = -(schur.u.transpose() * c * &schur.u);
    let mut scale = [1.0f64];
    let mut info = 0i32;
    let ni = n as i32;
    // SAFETY: T is n×n and Y n×n, column-major with leading dimension n.
    unsafe {
        lapack::dtrsyl(
            b'N',
            b'T',
            &[1],
            ni,
            ni,
            schur.t.as_slice(),
            ni,
            schur.t.as_slice(),
            ni,
            y.as_mut_slice(),
            ni,
            &mut scale,
            &mut info,
        );
    }
    if info != 0 || scale[0].is_nan() || scale[0] <= 0.0 {
        return None;
    }
    y /= scale[0];
    let mut x = &schur.u * y * schur.u.transpose();
    symmetrize(&mut x);
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn newton_converges_quadratically_from_a_perturbed_solution() {
        // Scalar: 2 f p − g p² + q = 0, f = 1, g = 1, q = 1 → p = 1 + √2.
        let one = DMatrix::from_element(1, 1, 1.0);
        let exact = 1.0 + 2f64.sqrt();
        let start = DMatrix::from_element(1, 1, exact * (1.0 + 1e-3));
        let refined = newton_refine(&one, &one, &one, start, 5);
        assert!((refined.p[(0, 0)] - exact).abs() < 4.0 * f64::EPSILON * exact);
        assert!(refined.steps >= 2, "steps = {}", refined.steps);
    }

    #[test]
    fn lyapunov_transposed_solves_the_observability_form() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let n = 5;
        let m = DMatrix::from_fn(n, n, |_, _| rng.gen_range(-1.0..1.0));
        let shift = m
            .complex_eigenvalues()
            .iter()
            .map(|e| e.re)
            .fold(f64::MIN, f64::max);
        let ac = &m - DMatrix::identity(n, n) * (shift + 0.3);
        let c = DMatrix::from_fn(n, n, |i, j| (i + j) as f64 / 3.0);
        let x = solve_lyapunov_transposed(&ac, &c).unwrap();
        // Second method: the library's Bartels–Stewart on (A_cᵀ, C).
        let x2 = crate::linalg::lyapunov::solve_lyapunov(&ac.transpose(), &c).unwrap();
        assert!((&x - &x2).norm() < 1e-11 * x2.norm());
        let res = ac.transpose() * &x + &x * &ac + &c;
        assert!(res.norm() < 1e-12 * (2.0 * ac.norm() * x.norm() + c.norm()));
    }
}
