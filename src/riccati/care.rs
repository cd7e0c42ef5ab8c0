//! The continuous algebraic Riccati equation with cross term,
//!
//! ```text
//!   Aᵀ P + P A − (P B + S) R⁻¹ (Bᵀ P + Sᵀ) + Q = 0,     R ≻ 0,   A − B K stable,
//!   K = R⁻¹ (Bᵀ P + Sᵀ)                                   (u = −K x),
//! ```
//! rewritten without the cross term as `Fᵀ P + P F − P G P + Q̂ = 0` with `F = A − B R⁻¹ Sᵀ`,
//! `G = B R⁻¹ Bᵀ`, `Q̂ = Q − S R⁻¹ Sᵀ` ([`ReducedCare`]) and solved by
//! [`solve_symmetric_riccati`]. R is factored by Cholesky, never inverted. The solution is then
//! refined by Newton steps on the equation as posed ([`refine_as_posed`]).

use super::hamiltonian::{solve_symmetric_riccati, RiccatiSolution};
use crate::linalg::LinalgError;
use nalgebra::{Cholesky, DMatrix, Dyn};
use num_complex::Complex64;

/// Why a Riccati equation has no (computable) stabilising solution.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CareError {
    /// An input matrix has the wrong shape (A, Q n × n; B n × m; R m × m; S n × m; or F, G, Q
    /// of the reduced equation n × n).
    #[error("{matrix} must be {expected_rows}x{expected_cols}, found {found_rows}x{found_cols}")]
    Dimension {
        /// Which matrix: `"A"`, `"B"`, `"Q"`, `"R"`, `"S"`, `"F"` or `"G"`.
        matrix: &'static str,
        /// The required number of rows.
        expected_rows: usize,
        /// The required number of columns.
        expected_cols: usize,
        /// The number of rows found.
        found_rows: usize,
        /// The number of columns found.
        found_cols: usize,
    },
    /// An input matrix has a NaN or infinite entry.
    #[error("{matrix} contains NaN or infinity")]
    NotFinite {
        /// Which matrix (as in `Dimension`).
        matrix: &'static str,
    },
    /// Q, R or G is not symmetric to `1e-10` relative (`‖M − Mᵀ‖_F / ‖M‖_F`).
    #[error("{matrix} is not symmetric (relative asymmetry {asymmetry:e})")]
    NotSymmetric {
        /// Which matrix: `"Q"`, `"R"` or `"G"`.
        matrix: &'static str,
        /// The relative asymmetry `‖M − Mᵀ‖_F / ‖M‖_F`.
        asymmetry: f64,
    },
    /// The Cholesky factorisation of (the symmetric part of) R failed: R is not positive
    /// definite.
    #[error("R is not positive definite (Cholesky factorisation failed)")]
    RNotPositiveDefinite,
    /// The ordered Schur form does not have exactly n stable eigenvalues, or the smallest
    /// `|Re λ(H)| / ‖H‖_F` is at most [`CareOptions::imaginary_axis_tol`].
    #[error(
        "the Hamiltonian has eigenvalues on or too near the imaginary axis \
         (min |Re λ| / ‖H‖ = {min_distance:e}): no stabilising solution"
    )]
    ImaginaryAxisEigenvalues {
        /// `min |Re λ(H)| / ‖H‖_F` of the (balanced) Hamiltonian (NaN when it could not be
        /// formed).
        min_distance: f64,
    },
    /// [`solve_care`] only: the Schur method failed (imaginary-axis eigenvalues or an
    /// ill-conditioned U11) and A has a mode with `Re λ ≥ 0` (to rounding) that B cannot move.
    #[error("(A, B) is not stabilisable: the mode {re} + {im}i is uncontrollable")]
    NotStabilizable {
        /// Real part of the uncontrollable eigenvalue λ of A.
        re: f64,
        /// Imaginary part of λ.
        im: f64,
    },
    /// U11 is singular or its condition number exceeds [`CareOptions::max_u11_condition`].
    #[error(
        "the stable invariant subspace is (nearly) not a graph: cond(U11) = {cond:e}; \
         no stabilising solution, or it is too large to compute"
    )]
    IllConditioned {
        /// The 2-norm condition number `σ_max / σ_min` of U11 (∞ when the solve with U11ᵀ failed).
        cond: f64,
    },
    /// The computed closed loop (`F − G P`, equivalently `A − B K`) has an eigenvalue with
    /// `Re λ ≥ 0`.
    #[error("the closed loop F − G P is not stable (max Re λ = {max_real_part:e})")]
    ClosedLoopUnstable {
        /// The largest real part of the closed-loop eigenvalues (may be NaN).
        max_real_part: f64,
    },
    /// The relative residual of the refined solution exceeds [`CareOptions::max_residual`].
    #[error("the computed solution is inaccurate: relative residual {residual:e} > {tolerance:e}")]
    Inaccurate {
        /// The relative Frobenius residual reached.
        residual: f64,
        /// The largest accepted residual, `max_residual`.
        tolerance: f64,
    },
    /// A linear-algebra routine failed: balancing, the ordered Schur form, or the closed-loop
    /// eigenvalues.
    #[error(transparent)]
    Linalg(#[from] LinalgError),
}

/// Numerical settings of the Schur method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CareOptions {
    /// Symplectic balancing of the Hamiltonian before the Schur form.
    pub balance: bool,
    /// Hamiltonian eigenvalues with `|Re λ| ≤ imaginary_axis_tol · ‖H‖_F` count as imaginary.
    /// Default 1e-14 (≈ 50 ε): CAREX 14 has a legitimate closed-loop pair at 8e-14 · ‖H‖_F.
    pub imaginary_axis_tol: f64,
    /// Largest accepted condition number of U11 (the solution is `P = U21 U11⁻¹`).
    pub max_u11_condition: f64,
    /// Newton refinement steps at most (each one Lyapunov solve); 0 disables refinement.
    pub max_refinement_steps: usize,
    /// Largest accepted relative residual of the returned solution.
    pub max_residual: f64,
}

impl Default for CareOptions {
    fn default() -> Self {
        CareOptions {
            balance: true,
            imaginary_axis_tol: 1e-14,
            max_u11_condition: 1e12,
            max_refinement_steps: 4,
            max_residual: 1e-9,
        }
    }
}

/// The stabilising solution of the CARE and its gain.
#[derive(Debug, Clone)]
pub struct CareSolution {
    /// P = Pᵀ.
    pub p: DMatrix<f64>,
    /// K = R⁻¹ (Bᵀ P + Sᵀ), for u = −K x.
    pub k: DMatrix<f64>,
    /// Relative Frobenius residual of the equation as posed (see `ReducedCare::posed_residual`).
    pub residual: f64,
    /// Eigenvalues of A − B K.
    pub closed_loop_eigenvalues: Vec<Complex64>,
    /// Condition number of U11 in the Schur method.
    pub u11_condition: f64,
    /// Accepted Newton refinement steps.
    pub refinement_steps: usize,
}

/// The CARE data with the cross term eliminated: `F = A − B R⁻¹ Sᵀ`, `G = B R⁻¹ Bᵀ`,
/// `Q̂ = Q − S R⁻¹ Sᵀ`, with the Cholesky factor of R kept for the gain.
#[derive(Debug, Clone)]
pub struct ReducedCare {
    /// A and Q as posed (with the cross term), for [`refine_as_posed`].
    a: DMatrix<f64>,
    q_posed: DMatrix<f64>,
    pub f: DMatrix<f64>,
    pub g: DMatrix<f64>,
    pub q: DMatrix<f64>,
    /// Bᵀ and Sᵀ, the two terms of the gain's right-hand side `Bᵀ P + Sᵀ`.
    b_t: DMatrix<f64>,
    s_t: DMatrix<f64>,
    r: Cholesky<f64, Dyn>,
}

impl ReducedCare {
    /// Checks shapes, finiteness and symmetry of Q and R, factors R, and eliminates S
    /// (`None` means S = 0).
    pub fn new(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        q: &DMatrix<f64>,
        r: &DMatrix<f64>,
        s: Option<&DMatrix<f64>>,
    ) -> Result<Self, CareError> {
        let n = a.nrows();
        let m = b.ncols();
        check_shape("A", a, n, n)?;
        check_shape("B", b, n, m)?;
        check_shape("Q", q, n, n)?;
        check_shape("R", r, m, m)?;
        if let Some(s) = s {
            check_shape("S", s, n, m)?;
        }
        check_finite("A", a)?;
        check_finite("B", b)?;
        check_finite("Q", q)?;
        check_finite("R", r)?;
        if let Some(s) = s {
            check_finite("S", s)?;
        }
        check_symmetric("Q", q)?;
        check_symmetric("R", r)?;
        let r_chol = Cholesky::new(symmetric_part(r)).ok_or(CareError::RNotPositiveDefinite)?;
        let b_t = b.transpose();
        let s_t = s.map_or_else(|| DMatrix::zeros(m, n), |s| s.transpose());
        let rinv_bt = r_chol.solve(&b_t);
        let mut g = b * &rinv_bt;
        super::refine::symmetrize(&mut g);
        let (f, q_hat) = match s {
            None => (a.clone(), symmetric_part(q)),
            Some(s) => {
                let rinv_st = r_chol.solve(&s_t);
                let mut q_hat = q - s * &rinv_st;
                super::refine::symmetrize(&mut q_hat);
                (a - b * rinv_st, q_hat)
            }
        };
        Ok(ReducedCare {
            a: a.clone(),
            q_posed: symmetric_part(q),
            f,
            g,
            q: q_hat,
            b_t,
            s_t,
            r: r_chol,
        })
    }

    /// `K = R⁻¹ (Bᵀ P + Sᵀ)`.
    pub fn gain(&self, p: &DMatrix<f64>) -> DMatrix<f64> {
        self.r.solve(&(&self.b_t * p + &self.s_t))
    }

    /// The residual of the equation as posed, `Aᵀ P + P A − (P B + S) K + Q` with
    /// `K = R⁻¹ (Bᵀ P + Sᵀ)` by a Cholesky solve, and its size relative to the terms,
    /// `‖Res‖_F / (‖Q‖_F + 2 ‖Aᵀ P‖_F + ‖(P B + S) K‖_F)`.
    pub fn posed_residual(&self, p: &DMatrix<f64>) -> (DMatrix<f64>, f64) {
        let rhs = &self.b_t * p + &self.s_t;
        let k = self.r.solve(&rhs);
        let atp = self.a.transpose() * p;
        let quad = rhs.transpose() * k;
        let mut res = &atp + atp.transpose() - &quad + &self.q_posed;
        super::refine::symmetrize(&mut res);
        let scale = self.q_posed.norm() + 2.0 * atp.norm() + quad.norm();
        let relative = if scale > 0.0 {
            res.norm() / scale
        } else {
            res.norm()
        };
        (res, relative)
    }
}

/// Newton steps on the equation as posed: `(A − B K)ᵀ Δ + Δ (A − B K) + Res(P) = 0` with the
/// residual of [`ReducedCare::posed_residual`], keeping a step only while it lowers the relative
/// residual. The reduced form's explicit `G = B R⁻¹ Bᵀ` carries the rounding of an
/// ill-conditioned R into every residual it computes, so refinement on it stalls where the
/// equation itself is still far from solved to working precision (CAREX 8, cond R ≈ 4e6: the
/// reduced form stalls at max |Res| ≈ 6e-7 of the posed equation; these steps reach 1e-10).
pub fn refine_as_posed(
    reduced: &ReducedCare,
    p: DMatrix<f64>,
    max_steps: usize,
) -> super::refine::Refined {
    super::refine::newton_steps(
        p,
        max_steps,
        0.0,
        |p| reduced.posed_residual(p),
        |p| &reduced.a - reduced.b_t.transpose() * reduced.gain(p),
    )
}

/// Solves the CARE `Aᵀ P + P A − (P B + S) R⁻¹ (Bᵀ P + Sᵀ) + Q = 0` for its stabilising
/// solution (`s = None` means S = 0). A singular U11 or imaginary-axis eigenvalues caused by an
/// uncontrollable mode with `Re λ ≥ 0` are reported as [`CareError::NotStabilizable`].
pub fn solve_care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
    s: Option<&DMatrix<f64>>,
    options: &CareOptions,
) -> Result<CareSolution, CareError> {
    let reduced = ReducedCare::new(a, b, q, r, s)?;
    // The accuracy test applies to the equation as posed, after [`refine_as_posed`].
    let inner = CareOptions {
        max_residual: f64::INFINITY,
        ..*options
    };
    let solution = match solve_symmetric_riccati(&reduced.f, &reduced.g, &reduced.q, &inner) {
        Ok(sol) => sol,
        Err(
            err @ (CareError::IllConditioned { .. } | CareError::ImaginaryAxisEigenvalues { .. }),
        ) => {
            return Err(match uncontrollable_unstable_mode(a, b) {
                Some(mode) => CareError::NotStabilizable {
                    re: mode.re,
                    im: mode.im,
                },
                None => err,
            })
        }
        Err(err) => return Err(err),
    };
    let RiccatiSolution {
        p,
        u11_condition,
        refinement_steps,
        ..
    } = solution;
    let posed = refine_as_posed(&reduced, p, options.max_refinement_steps);
    let (p, residual) = (posed.p, posed.residual);
    let refinement_steps = refinement_steps + posed.steps;
    let k = reduced.gain(&p);
    let closed_loop_eigenvalues =
        crate::analysis::eigen::eigenvalues(&(a - b * &k)).map_err(CareError::Linalg)?;
    super::hamiltonian::check_accepted(&closed_loop_eigenvalues, residual, options.max_residual)?;
    Ok(CareSolution {
        p,
        k,
        residual,
        closed_loop_eigenvalues,
        u11_condition,
        refinement_steps,
    })
}

/// An eigenvalue λ of A with `Re λ ≥ 0` (up to rounding) at which the PBH matrix `[A − λI, B]`
/// loses rank, i.e. an unstable mode that B cannot move.
pub fn uncontrollable_unstable_mode(a: &DMatrix<f64>, b: &DMatrix<f64>) -> Option<Complex64> {
    let n = a.nrows();
    let scale = a.norm() + b.norm();
    let tol = 1e-10 * scale.max(f64::MIN_POSITIVE);
    crate::analysis::eigen::eigenvalues(a)
        .unwrap_or_default()
        .iter()
        .filter(|l| l.re >= -1e-10 * scale)
        .find(|&&lambda| {
            let pbh = DMatrix::<Complex64>::from_fn(n, n + b.ncols(), |i, j| {
                if j < n {
                    Complex64::new(a[(i, j)], 0.0)
                        - if i == j {
                            lambda
                        } else {
                            Complex64::new(0.0, 0.0)
                        }
                } else {
                    Complex64::new(b[(i, j - n)], 0.0)
                }
            });
            pbh.singular_values().min() <= tol
        })
        .copied()
}

pub(super) fn check_shape(
    matrix: &'static str,
    m: &DMatrix<f64>,
    rows: usize,
    cols: usize,
) -> Result<(), CareError> {
    if m.nrows() == rows && m.ncols() == cols {
        Ok(())
    } else {
        Err(CareError::Dimension {
            matrix,
            expected_rows: rows,
            expected_cols: cols,
            found_rows: m.nrows(),
            found_cols: m.ncols(),
        })
    }
}

pub(super) fn check_finite(matrix: &'static str, m: &DMatrix<f64>) -> Result<(), CareError> {
    if m.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(CareError::NotFinite { matrix })
    }
}

/// Accepts asymmetry up to `1e-10 · ‖M‖_F` (rounding in products such as CᵀC).
pub(super) fn check_symmetric(matrix: &'static str, m: &DMatrix<f64>) -> Result<(), CareError> {
    let asymmetry = (m - m.transpose()).norm() / m.norm().max(f64::MIN_POSITIVE);
    if asymmetry <= 1e-10 {
        Ok(())
    } else {
        Err(CareError::NotSymmetric { matrix, asymmetry })
    }
}

fn symmetric_part(m: &DMatrix<f64>) -> DMatrix<f64> {
    let mut s = m.clone();
    super::refine::symmetrize(&mut s);
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linalg::lyapunov::solve_lyapunov;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(rng: &mut ChaCha8Rng, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0))
    }

    /// Bass's stabilising gain: with β > max(0, −min Re λ(A)), `(A + βI) W + W (A + βI)ᵀ = 2 B Bᵀ`
    /// gives W ≻ 0 and `(A − B K) W + W (A − B K)ᵀ = −2β W` for `K = Bᵀ W⁻¹`.
    fn bass_gain(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
        let n = a.nrows();
        let min_re = a
            .complex_eigenvalues()
            .iter()
            .map(|e| e.re)
            .fold(f64::MAX, f64::min);
        let beta = (-min_re).max(0.0) + 1.0;
        let minus_shifted = -(a + DMatrix::identity(n, n) * beta);
        let w = solve_lyapunov(&minus_shifted, &(b * b.transpose() * 2.0)).unwrap();
        w.cholesky().unwrap().solve(b).transpose()
    }

    /// Second method: Kleinman's iteration from a stabilising K0 (Lyapunov solves only),
    /// `(A − BK)ᵀ P + P (A − BK) + Q − S K − Kᵀ Sᵀ + Kᵀ R K = 0`, `K ← R⁻¹ (Bᵀ P + Sᵀ)`.
    fn kleinman(
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        q: &DMatrix<f64>,
        r: &DMatrix<f64>,
        s: &DMatrix<f64>,
    ) -> DMatrix<f64> {
        let mut k = bass_gain(a, b);
        let mut p = DMatrix::zeros(a.nrows(), a.nrows());
        for _ in 0..100 {
            let ac = a - b * &k;
            let qk = q - s * &k - k.transpose() * s.transpose() + k.transpose() * r * &k;
            let next = solve_lyapunov(&ac.transpose(), &qk).unwrap();
            let change = (&next - &p).norm();
            p = next;
            k = r
                .clone()
                .lu()
                .solve(&(b.transpose() * &p + s.transpose()))
                .unwrap();
            if change <= 1e-15 * p.norm() {
                break;
            }
        }
        p
    }

    #[test]
    fn random_stabilizable_systems_match_kleinman() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for (n, m) in [(2usize, 1usize), (4, 2), (6, 2), (10, 3)] {
            let a = random(&mut rng, n, n) * 2.0;
            let b = random(&mut rng, n, m);
            let c = random(&mut rng, n + 1, n);
            let d = random(&mut rng, n + 1, m);
            let q = c.transpose() * &c;
            let s = c.transpose() * &d;
            let r = d.transpose() * &d + DMatrix::identity(m, m);
            let sol = solve_care(&a, &b, &q, &r, Some(&s), &CareOptions::default()).unwrap();
            let p = &sol.p;
            // Residual of the original equation, computed here.
            let pbs = p * &b + &s;
            let res = a.transpose() * p + p * &a + &q
                - &pbs * r.clone().lu().solve(&pbs.transpose()).unwrap();
            let scale = q.norm() + 2.0 * (a.transpose() * p).norm();
            assert!(
                res.norm() < 1e-13 * n as f64 * scale,
                "n={n}: residual {:e}",
                res.norm() / scale
            );
            assert!(sol.residual < 1e-14 * n as f64);
            assert_eq!(p, &p.transpose());
            assert!(p.symmetric_eigenvalues().min() > 0.0);
            let cl = (&a - &b * &sol.k).complex_eigenvalues();
            assert!(cl.iter().all(|e| e.re < 0.0));
            let pk = kleinman(&a, &b, &q, &r, &s);
            let diff = (p - &pk).norm() / pk.norm();
            assert!(
                diff < 1e-9,
                "n={n}: Schur vs Kleinman relative difference {diff:e}"
            );
        }
    }

    #[test]
    fn errors_are_reported_with_their_cause() {
        let o = CareOptions::default();
        let eye = DMatrix::<f64>::identity(2, 2);
        let b = DMatrix::from_column_slice(2, 1, &[0.0, 1.0]);
        let one = DMatrix::from_element(1, 1, 1.0);
        // R indefinite.
        let r_bad = DMatrix::from_element(1, 1, -1.0);
        assert_eq!(
            solve_care(&eye, &b, &eye, &r_bad, None, &o).unwrap_err(),
            CareError::RNotPositiveDefinite
        );
        // Unstable mode 1 uncontrollable.
        let a = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]);
        match solve_care(&a, &b, &eye, &one, None, &o).unwrap_err() {
            CareError::NotStabilizable { re, im } => assert!((re - 1.0).abs() < 1e-12 && im == 0.0),
            e => panic!("expected NotStabilizable, got {e}"),
        }
        // Undamped oscillator not seen by Q = 0: Hamiltonian eigenvalues ±i (double).
        let osc = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1.0, 0.0]);
        let zero = DMatrix::zeros(2, 2);
        assert!(matches!(
            solve_care(&osc, &b, &zero, &one, None, &o).unwrap_err(),
            CareError::ImaginaryAxisEigenvalues { .. }
        ));
        // Shapes, NaN, asymmetry.
        let b3 = DMatrix::zeros(3, 1);
        assert!(matches!(
            solve_care(&eye, &b3, &eye, &one, None, &o),
            Err(CareError::Dimension { matrix: "B", .. })
        ));
        let mut a_nan = eye.clone();
        a_nan[(0, 1)] = f64::NAN;
        assert_eq!(
            solve_care(&a_nan, &b, &eye, &one, None, &o).unwrap_err(),
            CareError::NotFinite { matrix: "A" }
        );
        let q_asym = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 0.0, 1.0]);
        assert!(matches!(
            solve_care(&eye, &b, &q_asym, &one, None, &o),
            Err(CareError::NotSymmetric { matrix: "Q", .. })
        ));
    }
}
