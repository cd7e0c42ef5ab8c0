//! H∞ norm `‖G‖∞ = sup_ω σ_max(G(jω))` by the Hamiltonian imaginary-axis test with the
//! Boyd–Balakrishnan / Bruinsma–Steinbuch two-step iteration (not by a frequency grid).
//!
//! For a stable A and `γ > σ_max(D)`, `γ` is a singular value of `G(jω)` iff `jω` is an eigenvalue of
//!
//! ```text
//!   H(γ) = [[ A + B R⁻¹ Dᵀ C,          B R⁻¹ Bᵀ           ],
//!           [ −Cᵀ (I + D R⁻¹ Dᵀ) C,    −(A + B R⁻¹ Dᵀ C)ᵀ ]],     R = γ² I − Dᵀ D.
//! ```
//! Iteration: start from the lower bound `γ_lb = max σ_max(G(jω))` over ω ∈ {0, ∞, |λ_i|, |Im λ_i|}
//! (λ_i the poles). Test `γ = (1 + 2ε) γ_lb`: if H(γ) has no imaginary-axis eigenvalue then
//! `γ_lb ≤ ‖G‖∞ ≤ γ` and we stop; otherwise the imaginary eigenvalues `jω_1 < … < jω_k` (ω ≥ 0)
//! bracket the frequency intervals where σ_max > γ, and `γ_lb` becomes the largest σ_max at the
//! interval midpoints. We also stop when no midpoint exceeds γ: each interval on which σ_max > γ
//! lies between two consecutive ω_i, so its midpoint would. The convergence is quadratic.
//!
//! Eigenvalues count as imaginary when `|Re λ| ≤ ε_axis · ‖H‖_F`. A spurious one only costs an
//! extra evaluation; a missed one could end the iteration early, so ε_axis is generous
//! ([`AXIS_TOLERANCE`]).
//!
//! The returned value is the attained `γ_lb` (a true lower bound, evaluated at
//! [`HinfNorm::peak_frequency`]); [`HinfNorm::upper_bound`] is the certified `(1 + 2ε) γ_lb`.

use super::eigen::{eigenvalues, Spectrum, Stability};
use super::frequency_response::{gain_at, sigma_max_real};
use super::norm::{InfiniteReason, Norm, NumericalFailure};
use crate::plant::StateSpace;
use nalgebra::DMatrix;

/// Default relative tolerance ε of the γ-iteration.
pub const RELATIVE_TOLERANCE: f64 = 1e-10;
/// Relative tolerance ε_axis for "this Hamiltonian eigenvalue lies on the imaginary axis".
pub const AXIS_TOLERANCE: f64 = 1e-8;
/// Iteration cap; the iteration converges quadratically, so this is never reached in practice.
pub const MAX_ITERATIONS: usize = 100;

/// The H∞ norm with where it is attained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HinfNorm {
    /// `‖G‖∞`: when finite, the attained lower bound `γ_lb` (see the module docs); +∞ for an
    /// unstable or marginal A; [`Norm::Failed`] when the iteration could not be completed.
    pub norm: Norm,
    /// Frequency (rad/s) at which σ_max(G(jω)) equals the returned value; `f64::INFINITY` when the
    /// supremum is `σ_max(D)`, approached as ω → ∞; `None` when the norm is not finite.
    pub peak_frequency: Option<f64>,
    /// The certified upper bound `(1 + 2ε) γ_lb` (`None` when the norm is not finite).
    pub upper_bound: Option<f64>,
    /// Number of Hamiltonian eigenvalue tests performed.
    pub iterations: usize,
}

impl HinfNorm {
    fn not_finite(norm: Norm, iterations: usize) -> Self {
        HinfNorm {
            norm,
            peak_frequency: None,
            upper_bound: None,
            iterations,
        }
    }
}

/// `‖G‖∞` with the default tolerance, classifying the stability of A itself.
pub fn hinf_norm(sys: &StateSpace) -> HinfNorm {
    match Spectrum::of(&sys.a) {
        Ok(spectrum) => hinf_norm_with_spectrum(sys, &spectrum, RELATIVE_TOLERANCE),
        Err(_) => HinfNorm::not_finite(Norm::Failed(NumericalFailure::Eigenvalues), 0),
    }
}

/// `‖G‖∞` to relative tolerance `tolerance` given the (already computed) spectrum of A.
pub fn hinf_norm_with_spectrum(sys: &StateSpace, spectrum: &Spectrum, tolerance: f64) -> HinfNorm {
    match spectrum.stability {
        Stability::Unstable => {
            return HinfNorm::not_finite(Norm::Infinite(InfiniteReason::Unstable), 0)
        }
        Stability::Marginal => {
            return HinfNorm::not_finite(Norm::Infinite(InfiniteReason::Marginal), 0)
        }
        Stability::Stable => {}
    }
    match iterate(sys, spectrum, tolerance) {
        Ok(result) => result,
        Err((failure, iterations)) => HinfNorm::not_finite(Norm::Failed(failure), iterations),
    }
}

/// Best of σ_max(G(jω)) over `frequencies`, starting from `(best, at)`.
fn best_gain(
    sys: &StateSpace,
    frequencies: impl IntoIterator<Item = f64>,
    mut best: (f64, f64),
) -> Result<(f64, f64), NumericalFailure> {
    for omega in frequencies {
        let g = gain_at(sys, omega)?;
        if g > best.0 {
            best = (g, omega);
        }
    }
    Ok(best)
}

fn iterate(
    sys: &StateSpace,
    spectrum: &Spectrum,
    tolerance: f64,
) -> Result<HinfNorm, (NumericalFailure, usize)> {
    let at_infinity = sigma_max_real(&sys.d).map_err(|f| (f, 0))?;
    let finished = |value: f64, peak: f64, upper: f64, iterations: usize| HinfNorm {
        norm: Norm::Finite(value),
        peak_frequency: Some(peak),
        upper_bound: Some(upper),
        iterations,
    };
    if sys.n_states() == 0 || sys.b.ncols() == 0 || sys.c.nrows() == 0 {
        return Ok(finished(at_infinity, f64::INFINITY, at_infinity, 0)); // G ≡ D
    }
    let poles = &spectrum.eigenvalues;
    let pole_frequencies = poles
        .iter()
        .flat_map(|p| [p.norm(), p.im.abs()])
        .filter(|w| *w > 0.0);
    let mut best = best_gain(
        sys,
        std::iter::once(0.0).chain(pole_frequencies),
        (at_infinity, f64::INFINITY),
    )
    .map_err(|f| (f, 0))?;
    if best.0 == 0.0 {
        // G vanishes at every test frequency so far: look once more on a log grid around the poles
        // before declaring G ≡ 0 (then ‖G‖∞ = 0 exactly).
        let moduli: Vec<f64> = poles.iter().map(|p| p.norm()).collect();
        let lo = moduli.iter().copied().fold(f64::INFINITY, f64::min) * 1e-3;
        let hi = moduli.iter().copied().fold(0.0, f64::max) * 1e3;
        let grid = (0..60).map(|i| lo * (hi / lo).powf(i as f64 / 59.0));
        best = best_gain(sys, grid, best).map_err(|f| (f, 0))?;
        if best.0 == 0.0 {
            return Ok(finished(0.0, 0.0, 0.0, 0));
        }
    }
    for iteration in 1..=MAX_ITERATIONS {
        let gamma = (1.0 + 2.0 * tolerance) * best.0;
        let h = hamiltonian(sys, gamma).map_err(|f| (f, iteration))?;
        let axis_tol = AXIS_TOLERANCE * h.norm();
        let mut crossings: Vec<f64> = eigenvalues(&h)
            .map_err(|_| (NumericalFailure::Eigenvalues, iteration))?
            .into_iter()
            .filter(|e| e.im >= 0.0 && e.re.abs() <= axis_tol)
            .map(|e| e.im)
            .collect();
        crossings.sort_by(f64::total_cmp);
        crossings.dedup();
        let tests: Vec<f64> = match crossings.len() {
            0 => return Ok(finished(best.0, best.1, gamma, iteration)),
            1 => crossings.clone(), // a tangency (or a spurious eigenvalue): test the point itself
            _ => crossings.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect(),
        };
        let next = best_gain(sys, tests, (0.0, 0.0)).map_err(|f| (f, iteration))?;
        if next.0 <= gamma {
            return Ok(finished(best.0, best.1, gamma, iteration));
        }
        best = next;
    }
    Err((NumericalFailure::NotConverged, MAX_ITERATIONS))
}

/// The Hamiltonian `H(γ)` of the module docs (requires `γ > σ_max(D)`).
pub fn hamiltonian(sys: &StateSpace, gamma: f64) -> Result<DMatrix<f64>, NumericalFailure> {
    let (a, b, c, d) = (&sys.a, &sys.b, &sys.c, &sys.d);
    let n = a.nrows();
    let nw = b.ncols();
    let nz = c.nrows();
    let r = DMatrix::identity(nw, nw) * (gamma * gamma) - d.transpose() * d;
    let r_inv = r.cholesky().ok_or(NumericalFailure::IndefiniteR)?.inverse();
    let a_h = a + b * &r_inv * d.transpose() * c;
    let top_right = b * &r_inv * b.transpose();
    let bottom_left =
        -(c.transpose() * (DMatrix::identity(nz, nz) + d * &r_inv * d.transpose()) * c);
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(&a_h);
    h.view_mut((0, n), (n, n)).copy_from(&top_right);
    h.view_mut((n, 0), (n, n)).copy_from(&bottom_left);
    h.view_mut((n, n), (n, n)).copy_from(&(-a_h.transpose()));
    if h.iter().any(|v| !v.is_finite()) {
        return Err(NumericalFailure::IndefiniteR);
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    fn scalar(v: f64) -> DMatrix<f64> {
        DMatrix::from_element(1, 1, v)
    }

    use crate::plant::examples::second_order;

    fn value(sys: &StateSpace) -> f64 {
        hinf_norm(sys).norm.value().expect("finite H∞ norm")
    }

    #[test]
    fn first_order_closed_form() {
        // |b c / (jω + a)| peaks at ω = 0: ‖G‖∞ = |bc| / a.
        for (a, b, c) in [(1.0, 1.0, 1.0), (0.01, 3.0, -2.0), (250.0, -0.1, 7.0)] {
            let sys = StateSpace {
                a: scalar(-a),
                b: scalar(b),
                c: scalar(c),
                d: scalar(0.0),
            };
            let r = hinf_norm(&sys);
            let want = (b * c).abs() / a;
            let got = r.norm.value().unwrap();
            assert!((got - want).abs() <= 1e-12 * want, "a={a}: {got} vs {want}");
            assert_eq!(r.peak_frequency, Some(0.0));
        }
    }

    #[test]
    fn second_order_resonance_closed_form() {
        // ζ < 1/√2: peak 1/(2ζ√(1−ζ²)) at ω = ωn√(1−2ζ²); ζ ≥ 1/√2: peak 1 at ω = 0.
        for (zeta, wn) in [
            (0.1f64, 1.0f64),
            (0.3, 50.0),
            (1e-3, 10.0),
            (1e-3, 1e-2),
            (1e-5, 3.0),
            (0.9, 2.0),
            (3.0, 1.0),
        ] {
            let r = hinf_norm(&second_order(zeta, wn));
            let got = r.norm.value().unwrap();
            let (want, w_peak) = if zeta < 0.5f64.sqrt() {
                (
                    1.0 / (2.0 * zeta * (1.0 - zeta * zeta).sqrt()),
                    wn * (1.0 - 2.0 * zeta * zeta).sqrt(),
                )
            } else {
                (1.0, 0.0)
            };
            assert!(
                (got - want).abs() <= 1e-8 * want,
                "ζ={zeta}, ωn={wn}: {got} vs {want}"
            );
            assert!(r.upper_bound.unwrap() >= want * (1.0 - 1e-12));
            let peak = r.peak_frequency.unwrap();
            if w_peak > 0.0 {
                // The peak is flat: its location is known to about √ε relative.
                assert!(
                    (peak - w_peak).abs() <= 1e-4 * w_peak,
                    "peak {peak} vs {w_peak}"
                );
            }
        }
    }

    #[test]
    fn two_sharp_resonances_behind_orthogonal_mixing() {
        // G = U diag(g1, g2) V with U, V rotations: same singular values as diag(g1, g2), so
        // ‖G‖∞ = max of the two resonance peaks k_i / (2ζ_i√(1−ζ_i²)). The second peak is the
        // higher one but sits four decades away from the first.
        let (z1, w1, k1) = (2e-3, 1.0, 1.0);
        let (z2, w2, k2) = (1e-4, 1e4, 0.06);
        let peak = |z: f64, k: f64| k / (2.0 * z * (1.0 - z * z).sqrt());
        let want = peak(z1, k1).max(peak(z2, k2));
        assert!(peak(z2, k2) > peak(z1, k1));
        let mut a = DMatrix::zeros(4, 4);
        a.view_mut((0, 0), (2, 2))
            .copy_from(&second_order(z1, w1).a);
        a.view_mut((2, 2), (2, 2))
            .copy_from(&second_order(z2, w2).a);
        let rot = |t: f64| DMatrix::from_row_slice(2, 2, &[t.cos(), -t.sin(), t.sin(), t.cos()]);
        let mut b = DMatrix::zeros(4, 2);
        b[(1, 0)] = 1.0;
        b[(3, 1)] = 1.0;
        let mut c = DMatrix::zeros(2, 4);
        c[(0, 0)] = k1 * w1 * w1;
        c[(1, 2)] = k2 * w2 * w2;
        let sys = StateSpace {
            a,
            b: b * rot(0.7),
            c: rot(-1.1) * c,
            d: DMatrix::zeros(2, 2),
        };
        let r = hinf_norm(&sys);
        let got = r.norm.value().unwrap();
        assert!((got - want).abs() <= 1e-8 * want, "{got} vs {want}");
        let w_peak = w2 * (1.0 - 2.0 * z2 * z2).sqrt();
        assert!((r.peak_frequency.unwrap() - w_peak).abs() <= 1e-4 * w_peak);
    }

    /// Independent method: dense log-spaced sweep of σ_max(G(jω)), then golden-section refinement
    /// around the best grid points (and the values at 0 and ∞).
    fn sweep_and_refine(sys: &StateSpace) -> f64 {
        let scale = sys.a.norm().max(1e-3);
        let grid: Vec<f64> = (0..8001)
            .map(|i| scale * 1e-4 * 1e8f64.powf(i as f64 / 8000.0))
            .collect();
        let g = |w: f64| gain_at(sys, w).unwrap();
        let values: Vec<f64> = grid.iter().map(|&w| g(w)).collect();
        let mut best = g(0.0).max(g(f64::INFINITY));
        let mut maxima: Vec<usize> = (1..grid.len() - 1)
            .filter(|&i| values[i] >= values[i - 1] && values[i] >= values[i + 1])
            .collect();
        maxima.sort_by(|&i, &j| values[j].total_cmp(&values[i]));
        for &i in maxima.iter().take(6) {
            // Golden section on [ω_{i−1}, ω_{i+1}], maximising.
            let (mut lo, mut hi) = (grid[i - 1], grid[i + 1]);
            let phi = (5f64.sqrt() - 1.0) / 2.0;
            let (mut x1, mut x2) = (hi - phi * (hi - lo), lo + phi * (hi - lo));
            let (mut f1, mut f2) = (g(x1), g(x2));
            for _ in 0..200 {
                if f1 > f2 {
                    hi = x2;
                    x2 = x1;
                    f2 = f1;
                    x1 = hi - phi * (hi - lo);
                    f1 = g(x1);
                } else {
                    lo = x1;
                    x1 = x2;
                    f1 = f2;
                    x2 = lo + phi * (hi - lo);
                    f2 = g(x2);
                }
                if hi - lo <= 1e-15 * hi {
                    break;
                }
            }
            best = best.max(f1).max(f2).max(values[i]);
        }
        best
    }

    fn random_stable(
        rng: &mut impl Rng,
        n: usize,
        nw: usize,
        nz: usize,
        with_d: bool,
    ) -> StateSpace {
        // A = T J T⁻¹, J block diagonal with lightly damped pairs σ ± jω (σ ∈ [−0.3, −0.02],
        // ω log-uniform in [0.3, 10]) and one real pole when n is odd: resonant peaks inside
        // the frequency range, not only at ω = 0.
        let mut j = DMatrix::zeros(n, n);
        for k in 0..n / 2 {
            let (sigma, omega) = (
                -rng.gen_range(0.02..0.3),
                0.3 * rng.gen_range(0.0f64..3.5).exp(),
            );
            let i = 2 * k;
            j[(i, i)] = sigma;
            j[(i + 1, i + 1)] = sigma;
            j[(i, i + 1)] = omega;
            j[(i + 1, i)] = -omega;
        }
        if n % 2 == 1 {
            j[(n - 1, n - 1)] = -rng.gen_range(0.5..3.0);
        }
        let t = DMatrix::from_fn(n, n, |r, c| {
            rng.gen_range(-1.0..1.0) + if r == c { 2.0 } else { 0.0 }
        });
        let a = &t * j * t.clone().try_inverse().unwrap();
        let b = DMatrix::from_fn(n, nw, |_, _| rng.gen_range(-1.0..1.0));
        let c = DMatrix::from_fn(nz, n, |_, _| rng.gen_range(-1.0..1.0));
        let d = if with_d {
            DMatrix::from_fn(nz, nw, |_, _| rng.gen_range(-1.0..1.0))
        } else {
            DMatrix::zeros(nz, nw)
        };
        StateSpace { a, b, c, d }
    }

    #[test]
    fn random_mimo_agrees_with_sweep_and_refinement() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(77);
        let mut interior_peaks = 0;
        for n in 2..=12 {
            for with_d in [false, true] {
                let (nw, nz) = (rng.gen_range(1..4), rng.gen_range(1..4));
                let sys = random_stable(&mut rng, n, nw, nz, with_d);
                let r = hinf_norm(&sys);
                let got = r.norm.value().unwrap();
                let reference = sweep_and_refine(&sys);
                assert!(
                    (got - reference).abs() <= 1e-8 * reference,
                    "n={n}, D={with_d}: Hamiltonian {got} vs sweep {reference}"
                );
                assert!(reference <= r.upper_bound.unwrap() * (1.0 + 1e-12));
                // The value is attained at the reported frequency.
                let at_peak = gain_at(&sys, r.peak_frequency.unwrap()).unwrap();
                assert!((at_peak - got).abs() <= 1e-12 * got);
                let w = r.peak_frequency.unwrap();
                interior_peaks += usize::from(w > 0.0 && w.is_finite());
            }
        }
        // The systems are built resonant: most peaks must be interior, or the test is too easy.
        assert!(
            interior_peaks >= 18,
            "only {interior_peaks} of 22 peaks are interior"
        );
    }

    #[test]
    fn unstable_and_marginal_are_infinite() {
        let unstable = StateSpace {
            a: scalar(0.5),
            b: scalar(1.0),
            c: scalar(1.0),
            d: scalar(0.0),
        };
        assert_eq!(
            hinf_norm(&unstable).norm,
            Norm::Infinite(InfiniteReason::Unstable)
        );
        let integrator = StateSpace {
            a: scalar(0.0),
            b: scalar(1.0),
            c: scalar(1.0),
            d: scalar(0.0),
        };
        assert_eq!(
            hinf_norm(&integrator).norm,
            Norm::Infinite(InfiniteReason::Marginal)
        );
        let oscillator = hinf_norm(&second_order(0.0, 3.0));
        assert_eq!(oscillator.norm, Norm::Infinite(InfiniteReason::Marginal));
        assert_eq!(oscillator.peak_frequency, None);
    }

    #[test]
    fn pure_feedthrough_and_empty_systems() {
        // G = D exactly (no states): ‖G‖∞ = σ_max(D) = √45 for [[3, 0], [4, 5]].
        let d = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 4.0, 5.0]);
        let sys = StateSpace {
            a: DMatrix::zeros(0, 0),
            b: DMatrix::zeros(0, 2),
            c: DMatrix::zeros(2, 0),
            d,
        };
        let r = hinf_norm(&sys);
        assert!((r.norm.value().unwrap() - 45f64.sqrt()).abs() < 1e-14 * 7.0);
        assert_eq!(r.peak_frequency, Some(f64::INFINITY));
        // C = 0: G ≡ 0.
        let zero = StateSpace {
            a: scalar(-1.0),
            b: scalar(1.0),
            c: scalar(0.0),
            d: scalar(0.0),
        };
        assert_eq!(hinf_norm(&zero).norm, Norm::Finite(0.0));
        // High-pass 1 − 1/(s + 1) = s/(s + 1): sup is 1, approached as ω → ∞.
        let high_pass = StateSpace {
            a: scalar(-1.0),
            b: scalar(1.0),
            c: scalar(-1.0),
            d: scalar(1.0),
        };
        let r = hinf_norm(&high_pass);
        assert!((r.norm.value().unwrap() - 1.0).abs() <= 1e-12);
    }

    #[test]
    fn hamiltonian_has_jw_exactly_where_gamma_is_a_singular_value() {
        // First order: |G(jω)| = |bc|/√(a² + ω²) equals γ at ω = √((bc/γ)² − a²).
        let (a, bc, gamma) = (2.0, 10.0, 4.0);
        let sys = StateSpace {
            a: scalar(-a),
            b: scalar(bc),
            c: scalar(1.0),
            d: scalar(0.0),
        };
        let h = hamiltonian(&sys, gamma).unwrap();
        let w = ((bc / gamma).powi(2) - a * a).sqrt();
        let eigs = eigenvalues(&h).unwrap();
        assert!(eigs
            .iter()
            .any(|e| e.re.abs() < 1e-12 && (e.im.abs() - w).abs() < 1e-12));
        assert!(value(&sys) > gamma);
    }
}
