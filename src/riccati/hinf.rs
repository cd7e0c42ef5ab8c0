//! H∞ state feedback by the game Riccati equation and γ-iteration (D11 = 0, D12 of full column
//! rank, (A, B2) stabilisable):
//!
//! ```text
//!   Aᵀ P + P A + C1ᵀ C1 − (P B2 + S) R⁻¹ (B2ᵀ P + Sᵀ) + γ⁻² P B1 B1ᵀ P = 0,
//!   S = C1ᵀ D12,  R = D12ᵀ D12,   A − B2 K + γ⁻² B1 B1ᵀ P stable,   P ⪰ 0,
//!   K = R⁻¹ (B2ᵀ P + Sᵀ)  (central gain, u = −K x),  then ‖T_zw‖∞ < γ.
//! ```
//! In the symmetric form `Fᵀ P + P F − P G P + Q̂ = 0` of [`super::care::ReducedCare`] this is
//! `G(γ) = B2 R⁻¹ B2ᵀ − γ⁻² B1 B1ᵀ` (indefinite). Such a P exists exactly for γ > γ*, so γ* is
//! found by bracketing (halving / doubling from γ = 1) and bisection on existence; the gain is
//! then computed at the back-off `γ = (1 + backoff) γ*`, away from the blow-up of P at γ*.
//! Existence at γ means: no imaginary-axis Hamiltonian eigenvalue, U11 well conditioned, an
//! accurate stabilising solution, and `λ_min(P) ≥ −psd_tol · ‖P‖₂`.

use super::care::{uncontrollable_unstable_mode, CareError, CareOptions, ReducedCare};
use super::hamiltonian::{solve_symmetric_riccati, RiccatiSolution};
use super::lqr::check_d12_rank;
use crate::linalg::LinalgError;
use crate::plant::Plant;
use nalgebra::DMatrix;
use num_complex::Complex64;

/// A plant outside the Riccati route's assumptions.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HinfAssumption {
    /// A plant matrix has a NaN or infinite entry.
    #[error("the plant contains NaN or infinity")]
    NotFinite,
    /// D11 has a nonzero entry.
    #[error(
        "D11 ≠ 0 (max |D11_ij| = {max_abs:e}); the state-feedback Riccati equation assumes D11 = 0"
    )]
    D11Nonzero {
        /// `max |D11_ij|`.
        max_abs: f64,
    },
    /// `R = D12ᵀ D12` would be singular (the same numerical-rank test as the LQR route).
    #[error("D12 is not of full column rank (σ_min = {sigma_min:e}, σ_max = {sigma_max:e})")]
    D12RankDeficient {
        /// The smallest singular value of D12 (0 when it has fewer rows than columns).
        sigma_min: f64,
        /// The largest singular value of D12.
        sigma_max: f64,
    },
    /// A has a mode with `Re λ ≥ 0` (to rounding) at which `[A − λI, B2]` loses rank.
    #[error("(A, B2) is not stabilisable: the mode {re} + {im}i is uncontrollable")]
    NotStabilizable {
        /// Real part of the uncontrollable eigenvalue λ of A.
        re: f64,
        /// Imaginary part of λ.
        im: f64,
    },
    /// The LQR equation (`G = B2 R⁻¹ B2ᵀ`, the limit γ → ∞) could not be set up or solved, so no
    /// γ can be achievable.
    #[error("the LQR Riccati equation (γ = ∞) has no stabilising solution: {0}")]
    NoLqrSolution(CareError),
}

/// Why the γ-iteration could not deliver a gain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum HinfError {
    /// The plant is outside the Riccati route's assumptions (checked by [`HinfProblem::new`]).
    #[error("H∞ Riccati route not applicable: {0}; use the LMI route (lmisyn synth)")]
    Assumption(HinfAssumption),
    /// An [`HinfOptions`] value is out of range; the message names the rule.
    #[error("invalid H∞ option: {0}")]
    InvalidOption(&'static str),
    /// [`HinfProblem::test_gamma`] was given a γ that is not positive and finite.
    #[error("γ must be positive and finite, got {0}")]
    InvalidGamma(f64),
    /// Doubling from γ = 1 reached `gamma_ceiling` without an achievable γ.
    #[error("no γ up to {gamma_max:e} admits a stabilising P ⪰ 0")]
    NoUpperBound {
        /// The largest γ tested (not achievable).
        gamma_max: f64,
    },
    /// A Riccati solve failed for a reason that says nothing about existence at γ (a
    /// [`CareError`] other than those mapped to a [`GammaObstruction`]).
    #[error("numerical failure of the Riccati solver at γ = {gamma}: {source}")]
    Numerical {
        /// The γ being tested.
        gamma: f64,
        /// The solver's error.
        source: CareError,
    },
    /// γ* was bracketed, but the final solve at `(1 + backoff) γ*` found no admissible P, or its
    /// gain did not give a stable `A − B2 K`.
    #[error("γ* ≤ {gamma_star} bracketed, but the solve at the back-off γ = {gamma} failed: {obstruction:?}")]
    BackoffFailed {
        /// The smallest γ found achievable.
        gamma_star: f64,
        /// The back-off level `(1 + backoff) · gamma_star`.
        gamma: f64,
        /// Why that level failed.
        obstruction: GammaObstruction,
    },
}

/// Settings of the γ-iteration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfOptions {
    /// Bisection stops when `γ_upper − γ_lower ≤ rel_tol · γ_upper`.
    pub rel_tol: f64,
    /// The gain is computed at `(1 + backoff) · γ*`.
    pub backoff: f64,
    /// P counts as ⪰ 0 when `λ_min(P) ≥ −psd_tol · ‖P‖₂`.
    pub psd_tol: f64,
    /// Bracketing stops at γ ∈ [gamma_floor, gamma_ceiling].
    pub gamma_floor: f64,
    /// Upper end of the bracketing range: doubling from γ = 1 stops (with
    /// [`HinfError::NoUpperBound`]) before exceeding it.
    pub gamma_ceiling: f64,
    /// Settings of each Riccati solve.
    pub care: CareOptions,
}

impl Default for HinfOptions {
    fn default() -> Self {
        HinfOptions {
            rel_tol: 1e-8,
            backoff: 1e-3,
            psd_tol: 1e-10,
            gamma_floor: 1e-12,
            gamma_ceiling: 1e15,
            care: CareOptions::default(),
        }
    }
}

/// Why no admissible P exists (or none could be certified) at a given γ.
#[derive(Debug, Clone, PartialEq)]
pub enum GammaObstruction {
    /// The Hamiltonian has eigenvalues on (or numerically at) the imaginary axis.
    ImaginaryAxisEigenvalues {
        /// `min |Re λ(H)| / ‖H‖_F` of the (balanced) Hamiltonian.
        min_distance: f64,
    },
    /// U11 is singular to working precision: P is unbounded (γ at or just below γ*).
    UnboundedSolution {
        /// The condition number of U11 (above `care.max_u11_condition`, or ∞).
        u11_condition: f64,
    },
    /// The stabilising solution exists but is not ⪰ 0 (`λ_min(P) / ‖P‖₂`).
    IndefiniteSolution {
        /// `λ_min(P) / ‖P‖₂`, below `−psd_tol`.
        relative_min_eigenvalue: f64,
    },
    /// The solver's answer failed verification (closed loop, residual, Schur reordering).
    Unreliable(CareError),
}

/// The outcome of the existence test at one γ.
#[derive(Debug, Clone)]
pub enum GammaTest {
    /// A stabilising P ⪰ 0 exists at γ: the solution of `Fᵀ P + P F − P G(γ) P + Q̂ = 0`.
    Achievable(Box<RiccatiSolution>),
    /// No admissible P at γ (or none could be certified), and why.
    NotAchievable(GammaObstruction),
}

/// The H∞ problem of a plant, reduced once for the γ-iteration.
#[derive(Debug, Clone)]
pub struct HinfProblem {
    a: DMatrix<f64>,
    b2: DMatrix<f64>,
    reduced: ReducedCare,
    /// B1 B1ᵀ.
    w: DMatrix<f64>,
}

/// The result of the γ-iteration.
#[derive(Debug, Clone)]
pub struct HinfRiccati {
    /// Smallest γ found achievable (γ* to within `rel_tol`, from above).
    pub gamma_star: f64,
    /// Largest γ found not achievable (0 when even `gamma_floor` was achievable).
    pub gamma_lower: f64,
    /// Why `gamma_lower` failed (`None` when `gamma_lower` = 0).
    pub lower_obstruction: Option<GammaObstruction>,
    /// The γ at which the gain was computed, `(1 + backoff) · gamma_star`.
    pub gamma: f64,
    /// The stabilising game-Riccati solution P ⪰ 0 at `gamma`, n × n.
    pub p: DMatrix<f64>,
    /// Central gain K = R⁻¹ (B2ᵀ P + Sᵀ), u = −K x.
    pub k: DMatrix<f64>,
    /// Riccati solves used (bracketing, bisection and the final one).
    pub iterations: usize,
    /// Relative residual of the final Riccati solve.
    pub residual: f64,
    /// Eigenvalues of A − B2 K.
    pub closed_loop_eigenvalues: Vec<Complex64>,
}

impl HinfProblem {
    /// Checks the assumptions: finite data, D11 = 0, D12 of full column rank, (A, B2)
    /// stabilisable with a stabilising LQR solution (γ = ∞).
    pub fn new(plant: &Plant, care: &CareOptions) -> Result<Self, HinfError> {
        let fail = |a| Err(HinfError::Assumption(a));
        if !plant.is_finite() {
            return fail(HinfAssumption::NotFinite);
        }
        let max_abs = plant.d11.amax();
        if max_abs > 0.0 {
            return fail(HinfAssumption::D11Nonzero { max_abs });
        }
        if let Err((sigma_min, sigma_max)) = check_d12_rank(&plant.d12) {
            return fail(HinfAssumption::D12RankDeficient {
                sigma_min,
                sigma_max,
            });
        }
        if let Some(mode) = uncontrollable_unstable_mode(&plant.a, &plant.b2) {
            return fail(HinfAssumption::NotStabilizable {
                re: mode.re,
                im: mode.im,
            });
        }
        let c1t = plant.c1.transpose();
        let q = &c1t * &plant.c1;
        let s = &c1t * &plant.d12;
        let r = plant.d12.transpose() * &plant.d12;
        let reduced = ReducedCare::new(&plant.a, &plant.b2, &q, &r, Some(&s))
            .map_err(|e| HinfError::Assumption(HinfAssumption::NoLqrSolution(e)))?;
        if let Err(e) = solve_symmetric_riccati(&reduced.f, &reduced.g, &reduced.q, care) {
            return fail(HinfAssumption::NoLqrSolution(e));
        }
        let w = &plant.b1 * plant.b1.transpose();
        Ok(HinfProblem {
            a: plant.a.clone(),
            b2: plant.b2.clone(),
            reduced,
            w,
        })
    }

    /// `G(γ) = B2 R⁻¹ B2ᵀ − γ⁻² B1 B1ᵀ`.
    pub fn quadratic_term(&self, gamma: f64) -> DMatrix<f64> {
        &self.reduced.g - &self.w * gamma.powi(-2)
    }

    /// Central gain `K = R⁻¹ (B2ᵀ P + Sᵀ)`.
    pub fn gain(&self, p: &DMatrix<f64>) -> DMatrix<f64> {
        self.reduced.gain(p)
    }

    /// Does a stabilising P ⪰ 0 exist at γ?
    pub fn test_gamma(&self, gamma: f64, options: &HinfOptions) -> Result<GammaTest, HinfError> {
        if !(gamma > 0.0 && gamma.is_finite()) {
            return Err(HinfError::InvalidGamma(gamma));
        }
        let g = self.quadratic_term(gamma);
        let not = |o| Ok(GammaTest::NotAchievable(o));
        match solve_symmetric_riccati(&self.reduced.f, &g, &self.reduced.q, &options.care) {
            Ok(sol) => {
                let eig = sol.p.symmetric_eigenvalues();
                let norm = eig.amax();
                let min = eig.min();
                if norm > 0.0 && min < -options.psd_tol * norm {
                    not(GammaObstruction::IndefiniteSolution {
                        relative_min_eigenvalue: min / norm,
                    })
                } else {
                    Ok(GammaTest::Achievable(Box::new(sol)))
                }
            }
            Err(CareError::ImaginaryAxisEigenvalues { min_distance }) => {
                not(GammaObstruction::ImaginaryAxisEigenvalues { min_distance })
            }
            Err(CareError::IllConditioned { cond }) => not(GammaObstruction::UnboundedSolution {
                u11_condition: cond,
            }),
            Err(
                e @ (CareError::ClosedLoopUnstable { .. }
                | CareError::Inaccurate { .. }
                | CareError::Linalg(LinalgError::Lapack { .. } | LinalgError::Singular { .. })),
            ) => not(GammaObstruction::Unreliable(e)),
            Err(source) => Err(HinfError::Numerical { gamma, source }),
        }
    }
}

/// γ* by bracketing and bisection, and the central gain at `(1 + backoff) γ*`.
pub fn hinf_state_feedback(plant: &Plant, options: &HinfOptions) -> Result<HinfRiccati, HinfError> {
    let o = options;
    if !(o.rel_tol > 0.0 && o.rel_tol < 1.0) {
        return Err(HinfError::InvalidOption("rel_tol must lie in (0, 1)"));
    }
    if !(o.backoff > 0.0 && o.backoff.is_finite()) {
        return Err(HinfError::InvalidOption("backoff must be positive"));
    }
    if !(o.gamma_floor > 0.0 && o.gamma_floor < 1.0 && o.gamma_ceiling > 1.0) {
        return Err(HinfError::InvalidOption(
            "need 0 < gamma_floor < 1 < gamma_ceiling",
        ));
    }
    let problem = HinfProblem::new(plant, &o.care)?;
    let mut iterations = 0usize;
    let mut test = |gamma: f64| {
        iterations += 1;
        problem.test_gamma(gamma, o)
    };

    // Bracket: upper = achievable, lower = not achievable (or 0 below the floor).
    let mut upper: f64;
    let mut lower: f64 = 0.0;
    let mut lower_obstruction = None;
    match test(1.0)? {
        GammaTest::Achievable(_) => {
            upper = 1.0;
            while upper / 2.0 >= o.gamma_floor {
                match test(upper / 2.0)? {
                    GammaTest::Achievable(_) => upper /= 2.0,
                    GammaTest::NotAchievable(ob) => {
                        lower = upper / 2.0;
                        lower_obstruction = Some(ob);
                        break;
                    }
                }
            }
        }
        GammaTest::NotAchievable(ob) => {
            lower = 1.0;
            lower_obstruction = Some(ob);
            loop {
                let gamma = 2.0 * lower;
                if gamma > o.gamma_ceiling {
                    return Err(HinfError::NoUpperBound { gamma_max: lower });
                }
                match test(gamma)? {
                    GammaTest::Achievable(_) => {
                        upper = gamma;
                        break;
                    }
                    GammaTest::NotAchievable(ob) => {
                        lower = gamma;
                        lower_obstruction = Some(ob);
                    }
                }
            }
        }
    }
    // Bisection on existence (only when a lower bound was found).
    while lower > 0.0 && upper - lower > o.rel_tol * upper {
        let mid = 0.5 * (lower + upper);
        match test(mid)? {
            GammaTest::Achievable(_) => upper = mid,
            GammaTest::NotAchievable(ob) => {
                lower = mid;
                lower_obstruction = Some(ob);
            }
        }
    }

    let gamma = (1.0 + o.backoff) * upper;
    let backoff_failed = |obstruction| HinfError::BackoffFailed {
        gamma_star: upper,
        gamma,
        obstruction,
    };
    let sol = match test(gamma)? {
        GammaTest::Achievable(sol) => sol,
        GammaTest::NotAchievable(ob) => return Err(backoff_failed(ob)),
    };
    let k = problem.gain(&sol.p);
    let closed_loop_eigenvalues =
        crate::analysis::eigen::eigenvalues(&(&problem.a - &problem.b2 * &k))
            .map_err(|e| backoff_failed(GammaObstruction::Unreliable(CareError::Linalg(e))))?;
    let max_real_part = closed_loop_eigenvalues
        .iter()
        .map(|e| e.re)
        .fold(f64::MIN, f64::max);
    if max_real_part.is_nan() || max_real_part >= 0.0 {
        let e = CareError::ClosedLoopUnstable { max_real_part };
        return Err(backoff_failed(GammaObstruction::Unreliable(e)));
    }
    Ok(HinfRiccati {
        gamma_star: upper,
        gamma_lower: lower,
        lower_obstruction,
        gamma,
        p: sol.p.clone(),
        k,
        iterations,
        residual: sol.residual,
        closed_loop_eigenvalues,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// x' = a x + w + u, z = [x; u] (see `plant::examples`).
    fn scalar_plant(a: f64) -> Plant {
        crate::plant::examples::scalar_plant(a, 1.0)
    }

    /// Scalar game Riccati `c P² − 2 a P − 1 = 0`, `c = 1 − γ⁻²`: the stabilising root is
    /// `P = 1 / (√(a² + c) − a)` (closed loop `−√(a² + c)`), real and positive iff `a² + c > 0`
    /// and `√(a² + c) > a`. Hence `γ* = 1` for `a ≥ 0` and `γ* = 1/√(1 + a²)` for `a < 0`.
    /// Just below γ*, for `a > 0` P turns hugely negative (it passes through ∞ at γ* = 1); for
    /// `a ≤ 0` the Hamiltonian eigenvalues `±√(a² + c)` are on the imaginary axis.
    #[test]
    fn scalar_gamma_star_closed_form() {
        for a in [2.0f64, 0.5, 0.0, -0.5, -2.0] {
            let gamma_star = if a >= 0.0 {
                1.0
            } else {
                1.0 / (1.0 + a * a).sqrt()
            };
            let sol = hinf_state_feedback(&scalar_plant(a), &HinfOptions::default()).unwrap();
            let err = (sol.gamma_star - gamma_star).abs() / gamma_star;
            assert!(
                err < 2e-8,
                "a = {a}: γ* = {} vs {gamma_star}, rel err {err:e}",
                sol.gamma_star
            );
            assert!(sol.gamma_lower <= gamma_star * (1.0 + 1e-12));
            let expected_obstruction = match sol.lower_obstruction {
                Some(GammaObstruction::ImaginaryAxisEigenvalues { .. }) => a <= 0.0,
                Some(GammaObstruction::UnboundedSolution { .. })
                | Some(GammaObstruction::IndefiniteSolution { .. }) => a > 0.0,
                _ => false,
            };
            assert!(expected_obstruction, "a = {a}: {:?}", sol.lower_obstruction);
            let c = 1.0 - sol.gamma.powi(-2);
            let p = 1.0 / ((a * a + c).sqrt() - a);
            assert!(
                (sol.p[(0, 0)] - p).abs() < 1e-12 * p,
                "a = {a}: P = {} vs {p}",
                sol.p[(0, 0)]
            );
            assert!((sol.k[(0, 0)] - p).abs() < 1e-12 * p);
        }
    }

    /// ‖C (jωI − A)⁻¹ B‖₂ maximised over a dense log grid, then refined by golden section
    /// around the best grid point (an independent lower estimate of the H∞ norm).
    fn hinf_norm_by_sweep(a: &DMatrix<f64>, b: &DMatrix<f64>, c: &DMatrix<f64>) -> f64 {
        let n = a.nrows();
        let sigma = |w: f64| {
            let m = DMatrix::<Complex64>::from_fn(n, n, |i, j| {
                Complex64::new(-a[(i, j)], if i == j { w } else { 0.0 })
            });
            let bc = b.map(|v| Complex64::new(v, 0.0));
            let x = m.lu().solve(&bc).unwrap();
            let t = c.map(|v| Complex64::new(v, 0.0)) * x;
            t.singular_values().max()
        };
        let grid: Vec<f64> = std::iter::once(0.0)
            .chain((0..6000).map(|i| 10f64.powf(-4.0 + 8.0 * i as f64 / 5999.0)))
            .collect();
        let (best, _) = grid
            .iter()
            .enumerate()
            .map(|(i, &w)| (i, sigma(w)))
            .fold((0, f64::MIN), |acc, x| if x.1 > acc.1 { x } else { acc });
        let (mut lo, mut hi) = (
            grid[best.saturating_sub(1)],
            grid[(best + 1).min(grid.len() - 1)],
        );
        let phi = 0.5 * (5f64.sqrt() - 1.0);
        for _ in 0..100 {
            let (x1, x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
            if sigma(x1) > sigma(x2) {
                hi = x2
            } else {
                lo = x1
            }
        }
        sigma(0.5 * (lo + hi)).max(sigma(grid[best]))
    }

    #[test]
    fn random_plant_central_gain_meets_gamma_and_below_gamma_star_nothing_exists() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2024);
        let (n, nw, nu, nz) = (6, 2, 2, 4);
        let mut r = |rows, cols| DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0));
        let plant = Plant::new(r(n, n), r(n, nw), r(n, nu), r(nz, n), None, r(nz, nu)).unwrap();
        let o = HinfOptions::default();
        let sol = hinf_state_feedback(&plant, &o).unwrap();
        assert!(sol.gamma_star > 0.0 && sol.gamma_lower > 0.0);
        let cl = plant.closed_loop(&sol.k);
        let max_re =
            cl.a.complex_eigenvalues()
                .iter()
                .map(|e| e.re)
                .fold(f64::MIN, f64::max);
        assert!(max_re < 0.0, "closed loop unstable: {max_re}");
        let norm = hinf_norm_by_sweep(&cl.a, &cl.b, &cl.c);
        assert!(norm < sol.gamma, "‖T‖∞ ≈ {norm} ≥ γ = {}", sol.gamma);
        // No controller beats γ*: the norm of this one is at least γ* up to the bisection width.
        assert!(
            norm > sol.gamma_star * (1.0 - 1e-3),
            "‖T‖∞ ≈ {norm} below γ* = {}",
            sol.gamma_star
        );
        let problem = HinfProblem::new(&plant, &o.care).unwrap();
        assert!(matches!(
            problem.test_gamma(1.001 * sol.gamma_star, &o).unwrap(),
            GammaTest::Achievable(_)
        ));
        match problem.test_gamma(0.999 * sol.gamma_star, &o).unwrap() {
            GammaTest::NotAchievable(_) => {}
            GammaTest::Achievable(s) => {
                panic!("P found below γ*: λ = {:?}", s.p.symmetric_eigenvalues())
            }
        }
    }

    #[test]
    fn plants_outside_the_assumptions_point_to_the_lmi_route() {
        let o = HinfOptions::default();
        let mut d11 = scalar_plant(1.0);
        d11.d11[(0, 0)] = 0.1;
        let mut d12 = scalar_plant(1.0);
        d12.d12[(1, 0)] = 0.0;
        let unstab = Plant::new(
            DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]),
            DMatrix::from_column_slice(2, 1, &[1.0, 1.0]),
            DMatrix::from_column_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
            None,
            DMatrix::from_column_slice(3, 1, &[0.0, 0.0, 1.0]),
        )
        .unwrap();
        for (plant, what) in [(d11, "D11"), (d12, "D12"), (unstab, "stabilisable")] {
            let err = hinf_state_feedback(&plant, &o).unwrap_err();
            let msg = err.to_string();
            assert!(matches!(err, HinfError::Assumption(_)), "{msg}");
            assert!(msg.contains(what) && msg.contains("lmisyn synth"), "{msg}");
        }
    }
}
