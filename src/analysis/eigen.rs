//! Eigenvalues of a real matrix, the spectral abscissa `α(A) = max_i Re λ_i(A)` and a stability
//! classification with an explicit tolerance.
//!
//! Each pole λ is judged against its own tolerance (all terms relative, so the verdict does not
//! change when time is rescaled):
//!
//! ```text
//!   τ(λ) = ε_ζ |λ| + min(ε_ρ ρ(A), ε_A ‖A‖_F κ(λ)) + ε_A ‖A‖_F      ρ(A) = max_i |λ_i|
//!   κ(λ) = ‖x‖ ‖y‖ / |yᴴ x|      (A x = λ x, yᴴ A = λ yᴴ: the eigenvalue's condition number)
//!   Re λ < −τ(λ)      stable mode
//!   |Re λ| ≤ τ(λ)     marginal mode (on the imaginary axis to working accuracy: NOT stable)
//!   Re λ > τ(λ)       unstable mode
//! ```
//! The first term treats a damping ratio below ε_ζ as zero. The other two are the absolute
//! accuracy of a computed eigenvalue: a backward-stable eigensolver returns the eigenvalues of
//! `A + E` with `‖E‖ ≈ ε‖A‖`, which moves a simple λ by about `κ(λ) ε ‖A‖` to first order, so
//! `ε_A ‖A‖_F κ(λ)` judges a well-conditioned pole to working accuracy even beside a pole many
//! orders of magnitude faster (the poles −1 and −1e10 of `diag(−1e10, −1)` are both stable, where
//! `ε_ρ ρ(A) = 1` alone would swallow −1). The first-order estimate fails for ill-conditioned and
//! defective eigenvalues (κ → ∞, and a Jordan block of size k moves by `(ε‖A‖)^{1/k}`): there the
//! minimum is the radius term `ε_ρ ρ(A)`, the tolerance this classification has always used for
//! them, so a Jordan block on the axis stays not stable. The last term, `ε_A ‖A‖_F`, is the floor
//! for non-normal A. κ comes from the left and right eigenvectors of LAPACK `dgeev` (for the
//! original A: dgeev back-transforms them through its balancing), and is +∞ when `yᴴx` vanishes.
//!
//! A matrix is unstable if any mode is, else marginal if any mode is, else stable. A Jordan block
//! on the axis splits into eigenvalues around the axis under round-off, at least one of which is
//! then not stable. An empty (0×0) matrix has no poles: α = −∞ and it is stable.

use crate::linalg::norm::frobenius;
use crate::linalg::LinalgError;
use nalgebra::{DMatrix, DVector};
use num_complex::Complex64;
use serde::Serialize;

/// ε_ζ: damping ratios below this count as zero.
pub const DAMPING_TOLERANCE: f64 = 1e-9;
/// ε_ρ: absolute tolerance near 0, relative to the spectral radius (ill-conditioned modes).
pub const RADIUS_TOLERANCE: f64 = 1e-10;
/// ε_A: first-order accuracy of a computed eigenvalue relative to `‖A‖_F κ(λ)`, and the absolute
/// floor relative to ‖A‖_F (round-off of non-normal matrices).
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
    /// κ(λ_i) of each eigenvalue, in the order of [`Spectrum::eigenvalues`] (+∞ when `yᴴx = 0`).
    pub conditions: Vec<f64>,
    /// τ(λ_i) of each eigenvalue (module docs), in the order of [`Spectrum::eigenvalues`].
    pub tolerances: Vec<f64>,
    /// `α = max Re λ` (−∞ for an empty matrix).
    pub abscissa: f64,
    /// The worst mode class.
    pub stability: Stability,
}

impl Spectrum {
    /// The spectrum of `a`, classified with the tolerances of the module docs.
    pub fn of(a: &DMatrix<f64>) -> Result<Self, LinalgError> {
        let mut modes = eigenvalues_with_conditions(a)?;
        modes.sort_by(|(x, _), (y, _)| display_order(x, y));
        let (eigenvalues, conditions): (Vec<Complex64>, Vec<f64>) = modes.into_iter().unzip();
        let abscissa = spectral_abscissa(&eigenvalues);
        let radius = eigenvalues.iter().map(|e| e.norm()).fold(0.0, f64::max);
        let norm = frobenius(a);
        let tolerances = eigenvalues
            .iter()
            .zip(&conditions)
            .map(|(lambda, &kappa)| mode_tolerance(lambda.norm(), kappa, radius, norm))
            .collect();
        let mut spectrum = Spectrum {
            eigenvalues,
            conditions,
            tolerances,
            abscissa,
            stability: Stability::Stable,
        };
        spectrum.stability = (0..spectrum.eigenvalues.len())
            .map(|i| spectrum.mode_stability(i))
            .max()
            .unwrap_or(Stability::Stable);
        Ok(spectrum)
    }

    /// The class of the mode `eigenvalues[i]` against its tolerance `tolerances[i]`.
    pub fn mode_stability(&self, i: usize) -> Stability {
        let (re, tolerance) = (self.eigenvalues[i].re, self.tolerances[i]);
        if re < -tolerance {
            Stability::Stable
        } else if re <= tolerance {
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

/// `τ(λ) = ε_ζ |λ| + min(ε_ρ ρ(A), ε_A ‖A‖_F κ(λ)) + ε_A ‖A‖_F` (module docs) from `|λ|`,
/// `κ(λ)`, `ρ(A)` and `‖A‖_F`; an infinite (or NaN) κ selects the radius term.
fn mode_tolerance(modulus: f64, kappa: f64, radius: f64, norm: f64) -> f64 {
    let first_order = NORM_TOLERANCE * norm * kappa;
    let accuracy = if first_order.is_finite() {
        first_order.min(RADIUS_TOLERANCE * radius)
    } else {
        RADIUS_TOLERANCE * radius
    };
    DAMPING_TOLERANCE * modulus + accuracy + NORM_TOLERANCE * norm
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
    eigenvalues.sort_by(display_order);
}

fn display_order(x: &Complex64, y: &Complex64) -> std::cmp::Ordering {
    y.re.total_cmp(&x.re).then(y.im.total_cmp(&x.im))
}

/// Eigenvalues of a real square matrix by LAPACK `dgeev` (no eigenvectors), in LAPACK's order.
/// Complex eigenvalues come in exact conjugate pairs.
pub fn eigenvalues(a: &DMatrix<f64>) -> Result<Vec<Complex64>, LinalgError> {
    let d = dgeev(a, false)?;
    Ok(d.wr
        .iter()
        .zip(&d.wi)
        .map(|(&r, &i)| Complex64::new(r, i))
        .collect())
}

/// Eigenvalues with their condition numbers `κ(λ) = ‖x‖ ‖y‖ / |yᴴ x|` (x right, y left
/// eigenvector; +∞ when `yᴴ x = 0`), by LAPACK `dgeev` with both eigenvector sets, in LAPACK's
/// order. A conjugate pair has one κ: its vectors are `v_j ± i v_{j+1}` from columns j, j+1.
pub fn eigenvalues_with_conditions(a: &DMatrix<f64>) -> Result<Vec<(Complex64, f64)>, LinalgError> {
    let d = dgeev(a, true)?;
    let n = d.wr.len();
    let mut out = Vec::with_capacity(n);
    let mut j = 0;
    while j < n {
        let lambda = Complex64::new(d.wr[j], d.wi[j]);
        if d.wi[j] == 0.0 || j + 1 == n {
            let (x, y) = (d.vr.column(j), d.vl.column(j));
            out.push((lambda, condition(x.norm(), y.norm(), x.dot(&y).abs())));
            j += 1;
        } else {
            // x = xr + i xi, y = yr + i yi:  yᴴ x = (yr·xr + yi·xi) + i (yr·xi − yi·xr).
            let (xr, xi) = (d.vr.column(j), d.vr.column(j + 1));
            let (yr, yi) = (d.vl.column(j), d.vl.column(j + 1));
            let inner = Complex64::new(yr.dot(&xr) + yi.dot(&xi), yr.dot(&xi) - yi.dot(&xr));
            let x_norm = (xr.norm_squared() + xi.norm_squared()).sqrt();
            let y_norm = (yr.norm_squared() + yi.norm_squared()).sqrt();
            let kappa = condition(x_norm, y_norm, inner.norm());
            out.push((lambda, kappa));
            out.push((Complex64::new(d.wr[j + 1], d.wi[j + 1]), kappa));
            j += 2;
        }
    }
    Ok(out)
}

/// An eigenvalue λ with its right and left eigenvectors `(λ, x, y)`.
pub type RightmostMode = (Complex64, DVector<Complex64>, DVector<Complex64>);

/// The rightmost eigenvalue λ (largest real part; for a conjugate pair the one with `Im λ ≥ 0`)
/// with its right and left eigenvectors `x`, `y` (`A x = λ x`, `yᴴ A = λ yᴴ`), by LAPACK `dgeev`.
/// `None` for an empty matrix.
pub fn rightmost_mode(a: &DMatrix<f64>) -> Result<Option<RightmostMode>, LinalgError> {
    let d = dgeev(a, true)?;
    let n = d.wr.len();
    let Some(j) = (0..n).max_by(|&i, &k| {
        d.wr[i]
            .total_cmp(&d.wr[k])
            .then(d.wi[i].total_cmp(&d.wi[k]))
    }) else {
        return Ok(None);
    };
    let lambda = Complex64::new(d.wr[j], d.wi[j]);
    // Ties in Re λ go to the larger Im λ, so a conjugate pair is represented by its first
    // member (Im λ > 0): dgeev stores its vectors as v_j + i v_{j+1} in columns j, j+1.
    let pair = d.wi[j] > 0.0 && j + 1 < n;
    let column = |m: &DMatrix<f64>| {
        DVector::from_fn(n, |r, _| {
            Complex64::new(m[(r, j)], if pair { m[(r, j + 1)] } else { 0.0 })
        })
    };
    let (x, y) = (column(&d.vr), column(&d.vl));
    Ok(Some((lambda, x, y)))
}

/// `‖x‖ ‖y‖ / |yᴴx|`, +∞ for a vanishing (or non-finite) denominator.
fn condition(x_norm: f64, y_norm: f64, inner: f64) -> f64 {
    let kappa = x_norm * y_norm / inner;
    if kappa.is_finite() {
        kappa
    } else {
        f64::INFINITY
    }
}

/// What `dgeev` returns: eigenvalues `wr + i wi`, and with `vectors` the left (VL) and right
/// (VR) eigenvectors as columns (1×1 placeholders without).
struct Dgeev {
    wr: Vec<f64>,
    wi: Vec<f64>,
    vl: DMatrix<f64>,
    vr: DMatrix<f64>,
}

/// LAPACK `dgeev` on a copy of `a` (square and finite), with or without eigenvectors.
fn dgeev(a: &DMatrix<f64>, vectors: bool) -> Result<Dgeev, LinalgError> {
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
        return Ok(Dgeev {
            wr: Vec::new(),
            wi: Vec::new(),
            vl: DMatrix::zeros(0, 0),
            vr: DMatrix::zeros(0, 0),
        });
    }
    // Without eigenvectors VL and VR are not referenced: 1×1 placeholders with ldv = 1.
    let (job, ldv) = if vectors { (b'V', n) } else { (b'N', 1) };
    let mut result = Dgeev {
        wr: vec![0.0; n],
        wi: vec![0.0; n],
        vl: DMatrix::zeros(ldv, ldv),
        vr: DMatrix::zeros(ldv, ldv),
    };
    let ni = n as i32;
    let mut work_matrix = a.clone(); // column-major, overwritten by dgeev
    let mut info = 0i32;
    let mut query = [0.0f64];
    // SAFETY: a is n×n column-major with lda = n; wr, wi have length n; vl/vr are ldv×ldv
    // column-major: n×n when eigenvectors are requested, else 1×1 and not referenced (ldv = 1
    // is allowed then); lwork = -1 is a workspace query.
    unsafe {
        lapack::dgeev(
            job,
            job,
            ni,
            work_matrix.as_mut_slice(),
            ni,
            &mut result.wr,
            &mut result.wi,
            result.vl.as_mut_slice(),
            ldv as i32,
            result.vr.as_mut_slice(),
            ldv as i32,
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
    let lwork = (query[0] as usize).max(if vectors { 4 * n } else { 3 * n });
    let mut work = vec![0.0; lwork];
    // SAFETY: as above, with a workspace of the queried size (at least dgeev's minimum).
    unsafe {
        lapack::dgeev(
            job,
            job,
            ni,
            work_matrix.as_mut_slice(),
            ni,
            &mut result.wr,
            &mut result.wi,
            result.vl.as_mut_slice(),
            ldv as i32,
            result.vr.as_mut_slice(),
            ldv as i32,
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
    Ok(result)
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
    fn a_well_conditioned_pole_beside_a_stiff_one_is_judged_to_working_accuracy() {
        // diag(−1e10, −1): two stable modes. ε_ρ ρ(A) = 1e-10 · 1e10 = 1 would call −1 marginal;
        // both eigenvalues are perfectly conditioned (κ = 1: A is normal), so each is judged by
        // ε_A ‖A‖_F κ = 1e-4 instead.
        let a = DMatrix::from_row_slice(2, 2, &[-1e10, 0.0, 0.0, -1.0]);
        let s = Spectrum::of(&a).unwrap();
        assert_eq!(s.stability, Stability::Stable);
        assert_eq!(
            s.eigenvalues,
            [Complex64::new(-1.0, 0.0), Complex64::new(-1e10, 0.0)]
        );
        assert_eq!(s.conditions, [1.0, 1.0]);
        for i in 0..2 {
            assert_eq!(s.mode_stability(i), Stability::Stable);
        }
        // The same pole at −1e-5 (well inside ε_A ‖A‖_F κ = 1e-4 of the axis) is not stable.
        let near = DMatrix::from_row_slice(2, 2, &[-1e10, 0.0, 0.0, -1e-5]);
        assert_eq!(Spectrum::of(&near).unwrap().stability, Stability::Marginal);
    }

    #[test]
    fn entries_beyond_the_square_root_of_the_largest_float_do_not_overflow_the_tolerance() {
        // diag(−1e300, −3e299): ‖A‖_F ≈ 1.04e300 is representable, but the plain √Σa² is
        // +∞ (every square overflows), which made τ = +∞ and every mode marginal.
        let a = DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(&[-1e300, -3e299]));
        let s = Spectrum::of(&a).unwrap();
        assert_eq!(s.stability, Stability::Stable);
        assert!(
            s.tolerances.iter().all(|t| t.is_finite()),
            "{:?}",
            s.tolerances
        );
        let mut b = a.clone();
        b[(1, 1)] = 2e299;
        assert_eq!(Spectrum::of(&b).unwrap().stability, Stability::Unstable);
    }

    #[test]
    fn defective_and_ill_conditioned_modes_keep_the_radius_term() {
        // A Jordan block at −1e-9 beside −1e10: exactly stable, but within round-off of the
        // axis at this scale (a perturbation of size ε‖A‖ ≈ 1e-6 moves a double eigenvalue by
        // √1e-6 = 1e-3). κ = ∞ (yᴴx = 0), so the radius term ε_ρ ρ(A) = 1 applies: marginal.
        let a = DMatrix::from_row_slice(3, 3, &[-1e-9, 1.0, 0.0, 0.0, -1e-9, 0.0, 0.0, 0.0, -1e10]);
        let s = Spectrum::of(&a).unwrap();
        assert_eq!(s.stability, Stability::Marginal);
        // The same beside −1e10 after a similarity transform (no triangular structure for dgeev
        // to read the eigenvalues off): still not stable.
        let t = DMatrix::from_row_slice(3, 3, &[2.0, 0.5, -0.3, 0.1, 1.5, 0.4, -0.2, 0.7, 1.0]);
        let dense = &t * &a * t.clone().try_inverse().unwrap();
        assert!(!Spectrum::of(&dense).unwrap().is_stable());
        // A Jordan block at 0 under a small perturbation: [[−δ, 1], [0, −δ]] with δ = 1e-15 below
        // ε_A ‖A‖_F, and [[0, 1], [−δ², 0]] (eigenvalues ±iδ), are not stable.
        for a in [
            DMatrix::from_row_slice(2, 2, &[-1e-15, 1.0, 0.0, -1e-15]),
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -1e-30, 0.0]),
            DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 1e-30, 0.0]),
        ] {
            assert!(!Spectrum::of(&a).unwrap().is_stable(), "{a}");
        }
    }

    #[test]
    fn condition_numbers_have_their_closed_forms() {
        // [[1, t], [0, 2]]: x = e1, y = (1, −t) for λ = 1 and x = (t, 1), y = e2 for λ = 2, so
        // κ = √(1 + t²) for both.
        for t in [0.0f64, 1.0, 1e3] {
            let a = DMatrix::from_row_slice(2, 2, &[1.0, t, 0.0, 2.0]);
            let want = (1.0 + t * t).sqrt();
            for (lambda, kappa) in eigenvalues_with_conditions(&a).unwrap() {
                assert!(
                    (kappa - want).abs() <= 1e-12 * want,
                    "t={t} λ={lambda}: {kappa}"
                );
            }
        }
        // [[0, 1], [−9, 0]], λ = ±3i: x = (1, ±3i), y = (±3i, 1)‾, |yᴴx| = 6, ‖x‖ = ‖y‖ = √10:
        // κ = 10/6. A rotation block is normal: κ = 1.
        for (a, want) in [
            (
                DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -9.0, 0.0]),
                10.0 / 6.0,
            ),
            (DMatrix::from_row_slice(2, 2, &[-0.5, 2.0, -2.0, -0.5]), 1.0),
        ] {
            let modes = eigenvalues_with_conditions(&a).unwrap();
            assert_eq!(modes.len(), 2);
            for (lambda, kappa) in modes {
                assert!(lambda.im != 0.0);
                assert!(
                    (kappa - want).abs() <= 1e-12 * want,
                    "{a} λ={lambda}: {kappa}"
                );
            }
        }
        // An exact Jordan block: x ∥ e1, y ∥ e2, yᴴx = 0.
        let jordan = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        for (_, kappa) in eigenvalues_with_conditions(&jordan).unwrap() {
            assert!(kappa > 1e12, "{kappa}");
        }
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
