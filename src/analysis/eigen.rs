//! Eigenvalues of a real matrix, the spectral abscissa `α(A) = max_i Re λ_i(A)` and a stability
//! classification with an explicit tolerance.
//!
//! Each pole λ is judged against its own tolerance (all terms relative, so the verdict does not
//! change when time is rescaled):
//!
//! ```text
//!   τ(λ) = ε_ζ |λ| + ε_ρ ρ(A) + ε_A ‖A‖_F          ρ(A) = max_i |λ_i|
//!   Re λ < −τ(λ)      stable mode
//!   |Re λ| ≤ τ(λ)     marginal mode (on the imaginary axis to working accuracy: NOT stable)
//!   Re λ > τ(λ)       unstable mode
//! ```
//! The first term treats a damping ratio below ε_ζ as zero; the other two are the absolute
//! accuracy of computed eigenvalues near 0 (balanced, and for non-normal A). A matrix is unstable if
//! any mode is, else marginal if any mode is, else stable. A Jordan block on the axis splits into
//! eigenvalues around the axis under round-off, at least one of which is then not stable.
//! An empty (0×0) matrix has no poles: α = −∞ and it is stable.

use crate::linalg::LinalgError;
use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::Serialize;

/// ε_ζ: damping ratios below this count as zero.
pub const DAMPING_TOLERANCE: f64 = 1e-9;
/// ε_ρ: absolute tolerance near 0, relative to the spectral radius.
pub const RADIUS_TOLERANCE: f64 = 1e-10;
/// ε_A: absolute tolerance near 0, relative to ‖A‖_F (round-off of non-normal matrices).
pub const NORM_TOLERANCE: f64 = 1e-14;

/// Where the spectrum (or one mode) lies relative to the imaginary axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// `Re λ < −τ(λ)`: strictly in the open left half plane (for a spectrum: every mode is).
    Stable,
    /// `|Re λ| ≤ τ(λ)`: on the imaginary axis to working accuracy; NOT stable (for a spectrum: no
    /// mode is unstable and at least one is marginal).
    Marginal,
    /// `Re λ > τ(λ)`: in the open right half plane (for a spectrum: at least one mode is).
    Unstable,
}

/// The eigenvalues of a real square matrix with its spectral abscissa and stability class.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum {
    /// Sorted for display: real part descending, then imaginary part descending (so a conjugate
    /// pair appears as `a + bi`, `a − bi`).
    pub eigenvalues: Vec<Complex64>,
    /// `α = max Re λ` (−∞ for an empty matrix).
    pub abscissa: f64,
    /// `ε_ρ ρ(A) + ε_A ‖A‖_F`, the part of τ(λ) common to all modes.
    pub absolute_tolerance: f64,
    /// The worst mode class.
    pub stability: Stability,
}

impl Spectrum {
    /// The spectrum of `a`, classified with the tolerances of the module docs.
    pub fn of(a: &DMatrix<f64>) -> Result<Self, LinalgError> {
        let mut eigenvalues = eigenvalues(a)?;
        sort_for_display(&mut eigenvalues);
        let abscissa = spectral_abscissa(&eigenvalues);
        let radius = eigenvalues.iter().map(|e| e.norm()).fold(0.0, f64::max);
        let absolute_tolerance = RADIUS_TOLERANCE * radius + NORM_TOLERANCE * a.norm();
        let mut spectrum = Spectrum {
            eigenvalues,
            abscissa,
            absolute_tolerance,
            stability: Stability::Stable,
        };
        spectrum.stability = spectrum
            .eigenvalues
            .iter()
            .map(|&l| spectrum.mode_stability(l))
            .max()
            .unwrap_or(Stability::Stable);
        Ok(spectrum)
    }

    /// The class of one mode λ (normally one of [`Spectrum::eigenvalues`]).
    pub fn mode_stability(&self, lambda: Complex64) -> Stability {
        let tolerance = DAMPING_TOLERANCE * lambda.norm() + self.absolute_tolerance;
        if lambda.re < -tolerance {
            Stability::Stable
        } else if lambda.re <= tolerance {
            Stability::Marginal
        } else {
            Stability::Unstable
        }
    }

    /// True when every mode is strictly stable ([`Stability::Stable`]); a marginal spectrum is not.
    pub fn is_stable(&self) -> bool {
        self.stability == Stability::Stable
    }
}

/// `α = max_i Re λ_i`; −∞ for no eigenvalues.
pub fn spectral_abscissa(eigenvalues: &[Complex64]) -> f64 {
    eigenvalues
        .iter()
        .map(|e| e.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Sorts eigenvalues by real part descending, then imaginary part descending.
pub fn sort_for_display(eigenvalues: &mut [Complex64]) {
    eigenvalues.sort_by(|x, y| y.re.total_cmp(&x.re).then(y.im.total_cmp(&x.im)));
}

/// Eigenvalues of a real square matrix by LAPACK `dgeev` (no eigenvectors), in LAPACK's order.
/// Complex eigenvalues come in exact conjugate pairs.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex64>, LinalgError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LinalgError::NotSquare {
            rows: n,
            cols: a.ncols(),
        });
    }
    if a.iter().any(|v| !v.is_finite()) {
        return Err(LinalgError::NotFinite);
    }
    if n == 0 {
        return Ok(Vec::new());
    }
    let ni = n as i32;
    let mut work_matrix = a.clone(); // column-major, overwritten by dgeev
    let mut wr = vec![0.0; n];
    let mut wi = vec![0.0; n];
    let mut unused = [0.0f64; 1];
    let mut unused_r = [0.0f64; 1];
    let mut info = 0i32;
    let mut query = [0.0f64];
    // SAFETY: a is n×n column-major with lda = n; wr, wi have length n; no eigenvectors are
    // requested so vl/vr are not referenced (ldvl = ldvr = 1 is allowed); lwork = -1 is a query.
    unsafe {
        lapack::dgeev(
            b'N',
            b'N',
            ni,
            work_matrix.as_mut_slice(),
            ni,
            &mut wr,
            &mut wi,
            &mut unused,
            1,
            &mut unused_r,
            1,
            &mut query,
            -1,
            &mut info,
        );
    }
    if info != 0 {
        return Err(LinalgError::Lapack {
            routine: "dgeev",
            info,
        });
    }
    let lwork = (query[0] as usize).max(3 * n);
    let mut work = vec![0.0; lwork];
    // SAFETY: as above, with a workspace of the queried size.
    unsafe {
        lapack::dgeev(
            b'N',
            b'N',
            ni,
            work_matrix.as_mut_slice(),
            ni,
            &mut wr,
            &mut wi,
            &mut unused,
            1,
            &mut unused_r,
            1,
            &mut work,
            lwork as i32,
            &mut info,
        );
    }
    if info != 0 {
        return Err(LinalgError::Lapack {
            routine: "dgeev",
            info,
        });
    }
    Ok(wr
        .iter()
        .zip(&wi)
        .map(|(&r, &i)| Complex64::new(r, i))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn companion_matrix_has_the_polynomial_roots() {
        // (s + 1)(s + 2)(s² + 2s + 5): roots −1, −2, −1 ± 2i. Coefficients s⁴ + 5s³ + 13s² + 19s + 10.
        let a = DMatrix::from_row_slice(
            4,
            4,
            &[
                0., 1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., -10., -19., -13., -5.,
            ],
        );
        let s = Spectrum::of(&a).unwrap();
        let expected = [
            Complex64::new(-1.0, 2.0),
            Complex64::new(-1.0, 0.0),
            Complex64::new(-1.0, -2.0),
            Complex64::new(-2.0, 0.0),
        ];
        // −1 ± 2i and −1 share a real part, so round-off decides their display order: match as sets.
        assert_eq!(s.eigenvalues.len(), 4);
        for want in expected {
            assert!(
                s.eigenvalues.iter().any(|got| (got - want).norm() < 1e-12),
                "{want} missing"
            );
        }
        assert!((s.eigenvalues[3] - expected[3]).norm() < 1e-12);
        assert!((s.abscissa + 1.0).abs() < 1e-12);
        assert_eq!(s.stability, Stability::Stable);
    }

    #[test]
    fn imaginary_axis_poles_are_marginal_not_stable() {
        // Undamped oscillator ±3i and an integrator.
        let osc = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -9.0, 0.0]);
        assert_eq!(Spectrum::of(&osc).unwrap().stability, Stability::Marginal);
        let integrator = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -1.0]);
        assert_eq!(
            Spectrum::of(&integrator).unwrap().stability,
            Stability::Marginal
        );
        let unstable = DMatrix::from_row_slice(2, 2, &[0.1, 1.0, -9.0, 0.1]);
        let s = Spectrum::of(&unstable).unwrap();
        assert_eq!(s.stability, Stability::Unstable);
        assert!((s.abscissa - 0.1).abs() < 1e-12);
    }

    #[test]
    fn tolerance_is_relative_to_each_mode() {
        // Companion blocks of s² + 2ζωn s + ωn²: a slow lightly damped mode (ωn = 1, ζ = 2e-3)
        // next to a fast one (ωn = 1e4) makes ‖A‖_F ≈ 1e8, yet Re λ = −2e-3 is clearly stable.
        let block = |z: f64, w: f64| [0.0, 1.0, -w * w, -2.0 * z * w];
        let mut a = DMatrix::zeros(4, 4);
        a.view_mut((0, 0), (2, 2))
            .copy_from(&DMatrix::from_row_slice(2, 2, &block(2e-3, 1.0)));
        a.view_mut((2, 2), (2, 2))
            .copy_from(&DMatrix::from_row_slice(2, 2, &block(1e-4, 1e4)));
        let s = Spectrum::of(&a).unwrap();
        assert_eq!(s.stability, Stability::Stable);
        assert!((s.abscissa + 2e-3).abs() < 1e-12);
        // A damping ratio of 1e-10 is below ε_ζ: on the axis.
        let barely = DMatrix::from_row_slice(2, 2, &block(1e-10, 5.0));
        assert_eq!(
            Spectrum::of(&barely).unwrap().stability,
            Stability::Marginal
        );
        let clearly = DMatrix::from_row_slice(2, 2, &block(1e-7, 5.0));
        assert_eq!(Spectrum::of(&clearly).unwrap().stability, Stability::Stable);
    }

    #[test]
    fn similarity_transform_preserves_the_spectrum() {
        // Eigenvalues of T D T⁻¹ with D block diagonal are known exactly.
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let n = 7;
        let mut d = DMatrix::<f64>::zeros(n, n);
        let real = [-0.5, -3.0, 2.0];
        for (i, &r) in real.iter().enumerate() {
            d[(i, i)] = r;
        }
        // Two 2×2 blocks [[σ, ω], [−ω, σ]] with eigenvalues σ ± iω.
        for (k, &(sig, om)) in [(-1.5, 4.0), (0.25, 0.5)].iter().enumerate() {
            let i = 3 + 2 * k;
            d[(i, i)] = sig;
            d[(i + 1, i + 1)] = sig;
            d[(i, i + 1)] = om;
            d[(i + 1, i)] = -om;
        }
        let t = DMatrix::from_fn(n, n, |i, j| {
            rng.gen_range(-1.0..1.0) + if i == j { 3.0 } else { 0.0 }
        });
        let a = &t * d * t.clone().try_inverse().unwrap();
        let s = Spectrum::of(&a).unwrap();
        let mut want = vec![
            Complex64::new(-0.5, 0.0),
            Complex64::new(-3.0, 0.0),
            Complex64::new(2.0, 0.0),
            Complex64::new(-1.5, 4.0),
            Complex64::new(-1.5, -4.0),
            Complex64::new(0.25, 0.5),
            Complex64::new(0.25, -0.5),
        ];
        sort_for_display(&mut want);
        for (got, w) in s.eigenvalues.iter().zip(&want) {
            assert!((got - w).norm() < 1e-10 * a.norm(), "{got} vs {w}");
        }
        assert!((s.abscissa - 2.0).abs() < 1e-10 * a.norm());
        assert_eq!(s.stability, Stability::Unstable);
    }

    #[test]
    fn empty_matrix_and_bad_input() {
        let s = Spectrum::of(&DMatrix::zeros(0, 0)).unwrap();
        assert!(s.eigenvalues.is_empty());
        assert_eq!(s.abscissa, f64::NEG_INFINITY);
        assert_eq!(s.stability, Stability::Stable);
        let mut nan = DMatrix::<f64>::identity(2, 2);
        nan[(0, 1)] = f64::NAN;
        assert_eq!(eigenvalues(&nan), Err(LinalgError::NotFinite));
        assert!(matches!(
            eigenvalues(&DMatrix::zeros(2, 3)),
            Err(LinalgError::NotSquare { .. })
        ));
    }
}
