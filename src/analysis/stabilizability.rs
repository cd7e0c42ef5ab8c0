//! Stabilizability of (A, B) by the Popov–Belevitch–Hautus test:
//!
//! ```text
//!   (A, B) stabilizable  ⇔  rank [A − λI, B] = n  for every eigenvalue λ of A with Re λ ≥ 0.
//! ```
//! "Re λ ≥ 0" uses the stability tolerance of [`super::eigen`]: every eigenvalue that is not
//! strictly stable is tested (so marginal modes must be controllable too). The rank is numerical:
//! `rank < n` when the n-th singular value of the complex matrix `[A − λI, B]` is at most
//! `ε_rank · σ_1` ([`RANK_TOLERANCE`]). ε_rank is √ε-sized because eigenvalues of defective
//! (Jordan) modes, such as a double integrator, are only accurate to about √ε.
//! Only one eigenvalue of each conjugate pair (Im λ ≥ 0) is tested: the ranks agree.
//!
//! The test is made scale-aware by scaling B up to the size of A, `B̂ = B · max(1, ‖A‖_F/‖B‖_F)`:
//! the rank of `[A − λI, B]` does not change under column scaling of B, but its relative
//! σ_min does. Without it a controllable plant whose A dwarfs B reads as uncontrollable: with
//! `A = [[1e5, 1], [2, −1]]`, `B = [0; 1]` the rows of `[A − λI, B]` at λ ≈ 1e5 are parallel to
//! 1e-10 relative, although the mode is reached through `A₁₂ = 1`; with B̂ they are not.

use super::eigen::{Spectrum, Stability};
use super::error::AnalysisError;
use crate::linalg::norm::frobenius;
use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::Serialize;

/// Default relative rank tolerance ε_rank of the PBH test.
pub const RANK_TOLERANCE: f64 = 1e-7;

/// A mode that is not strictly stable and fails the PBH rank test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct UncontrollableMode {
    /// The eigenvalue λ as `[re, im]`.
    #[serde(serialize_with = "super::json::complex_pair")]
    pub eigenvalue: Complex64,
    /// `σ_n([A − λI, B]) / σ_1([A − λI, B])`.
    pub relative_sigma_min: f64,
}

/// Result of the PBH test.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stabilizability {
    /// True when every tested (not strictly stable) eigenvalue passes the rank test, i.e. when
    /// `uncontrollable_unstable_modes` is empty.
    pub stabilizable: bool,
    /// The non-stable eigenvalues that failed the rank test (empty iff stabilizable).
    pub uncontrollable_unstable_modes: Vec<UncontrollableMode>,
    /// Smallest `σ_n/σ_1` over all tested eigenvalues (1 when none was tested): how close the
    /// pair is to losing stabilizability.
    pub worst_relative_sigma_min: f64,
}

/// PBH stabilizability test with the default tolerances.
pub fn pbh_stabilizability(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
) -> Result<Stabilizability, AnalysisError> {
    pbh_stabilizability_with(a, b, RANK_TOLERANCE)
}

/// PBH stabilizability test with relative rank tolerance `rank_tolerance`.
pub fn pbh_stabilizability_with(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    rank_tolerance: f64,
) -> Result<Stabilizability, AnalysisError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(AnalysisError::Dimension {
            what: "A must be square",
        });
    }
    if b.nrows() != n {
        return Err(AnalysisError::Dimension {
            what: "B must have as many rows as A",
        });
    }
    if b.iter().any(|v| !v.is_finite()) {
        return Err(AnalysisError::NonFinitePlant);
    }
    let spectrum = Spectrum::of(a).map_err(|source| AnalysisError::Eigenvalues {
        point: "the nominal A".into(),
        source,
    })?;
    let m = b.ncols();
    let (norm_a, norm_b) = (frobenius(a), frobenius(b));
    let b_scale = if norm_b > 0.0 && norm_a > norm_b {
        norm_a / norm_b
    } else {
        1.0
    };
    let mut modes = Vec::new();
    let mut worst = 1.0f64;
    for (i, &lambda) in spectrum.eigenvalues.iter().enumerate() {
        if spectrum.mode_stability(i) == Stability::Stable || lambda.im < 0.0 {
            continue;
        }
        let pencil = DMatrix::from_fn(n, n + m, |i, j| {
            if j < n {
                let shift = if i == j {
                    lambda
                } else {
                    Complex64::new(0.0, 0.0)
                };
                Complex64::from(a[(i, j)]) - shift
            } else {
                Complex64::from(b[(i, j - n)] * b_scale)
            }
        });
        // σ_n/σ_1 does not change when the pencil is divided by its largest entry, which keeps
        // the SVD's sums of squares from overflowing (entries beyond about 1e154; their NaN
        // singular values made nalgebra panic).
        let failed = AnalysisError::SingularValues {
            re: lambda.re,
            im: lambda.im,
        };
        let largest_entry = pencil.iter().fold(0.0f64, |s, z| s.max(z.norm()));
        if !largest_entry.is_finite() {
            return Err(failed);
        }
        let pencil = if largest_entry > 0.0 {
            pencil.unscale(largest_entry)
        } else {
            pencil
        };
        let svd = nalgebra::SVD::try_new(pencil, false, false, f64::EPSILON, 1000).ok_or(failed)?;
        let sigma = &svd.singular_values; // length n = min(n, n + m)
        let largest = sigma.iter().copied().fold(0.0, f64::max);
        let smallest = sigma.iter().copied().fold(f64::INFINITY, f64::min);
        let relative = if largest > 0.0 {
            smallest / largest
        } else {
            0.0
        };
        worst = worst.min(relative);
        if relative <= rank_tolerance {
            modes.push(UncontrollableMode {
                eigenvalue: lambda,
                relative_sigma_min: relative,
            });
        }
    }
    Ok(Stabilizability {
        stabilizable: modes.is_empty(),
        uncontrollable_unstable_modes: modes,
        worst_relative_sigma_min: worst,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Scale: a controllable pair whose A dwarfs B stays stabilizable (controllability matrix
    /// `[B, AB] = [[0, 1], [1, −1]]` has full rank for every a₀₀), and an exactly uncontrollable
    /// unstable mode is still found at that scale (issue 18, D5: at a₀₀ = 1e4 and 1e5 the plain
    /// test said "not stabilizable"). Beyond about 1e7 the mode's coupling is below the rank
    /// tolerance relative to its size, and the test reports it uncontrollable.
    /// Entries beyond 1e154: `[A − λI, B]` is divided by its largest entry before the SVD, whose
    /// sums of squares overflowed (NaN singular values, and nalgebra panicked), and ‖A‖_F, ‖B‖_F
    /// do not overflow. The answers are those of the unscaled pairs: `A = s·diag(1, −1)` is
    /// stabilisable through `B = s·e1` and not through `B = s·e2`.
    #[test]
    fn huge_entries_neither_overflow_nor_panic() {
        for s in [1.0, 1e160, 1e300] {
            let a = DMatrix::from_row_slice(2, 2, &[s, 0.0, 0.0, -s]);
            let through_e1 = DMatrix::from_row_slice(2, 1, &[s, 0.0]);
            let r = pbh_stabilizability(&a, &through_e1).unwrap();
            assert!(r.stabilizable, "s = {s}: {r:?}");
            let through_e2 = DMatrix::from_row_slice(2, 1, &[0.0, s]);
            let r = pbh_stabilizability(&a, &through_e2).unwrap();
            assert!(!r.stabilizable, "s = {s}: {r:?}");
            assert_eq!(r.uncontrollable_unstable_modes.len(), 1);
        }
    }

    #[test]
    fn the_test_is_scale_aware() {
        for a00 in [1e3, 1e4, 1e5, 1e6] {
            let a = DMatrix::from_row_slice(2, 2, &[a00, 1.0, 2.0, -1.0]);
            let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
            let s = pbh_stabilizability(&a, &b).unwrap();
            assert!(s.stabilizable, "a00 = {a00}: {s:?}");
            // Decoupled: the mode at a00 has no input and no coupling.
            let a = DMatrix::from_row_slice(2, 2, &[a00, 0.0, 2.0, -1.0]);
            let s = pbh_stabilizability(&a, &b).unwrap();
            assert!(!s.stabilizable, "a00 = {a00}: uncontrollable mode missed");
        }
    }

    /// A = T diag(…) T⁻¹, B = T B̂: a mode is uncontrollable exactly when its row of B̂ is zero.
    fn hidden_modes(diag: &[f64], b_hat: &DMatrix<f64>, seed: u64) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = diag.len();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let t = DMatrix::from_fn(n, n, |i, j| {
            rng.gen_range(-1.0..1.0) + if i == j { 3.0 } else { 0.0 }
        });
        let t_inv = t.clone().try_inverse().unwrap();
        (
            &t * DMatrix::from_diagonal(&nalgebra::DVector::from_row_slice(diag)) * t_inv,
            &t * b_hat,
        )
    }

    #[test]
    fn uncontrollable_unstable_mode_is_not_stabilizable() {
        // Modes 2 (unstable), −1, −3; B̂ has no entry on mode 2.
        let b_hat = DMatrix::from_row_slice(3, 1, &[0.0, 1.0, 1.0]);
        let (a, b) = hidden_modes(&[2.0, -1.0, -3.0], &b_hat, 5);
        let r = pbh_stabilizability(&a, &b).unwrap();
        assert!(!r.stabilizable);
        assert_eq!(r.uncontrollable_unstable_modes.len(), 1);
        let mode = r.uncontrollable_unstable_modes[0];
        assert!((mode.eigenvalue - Complex64::new(2.0, 0.0)).norm() < 1e-10);
    }

    #[test]
    fn uncontrollable_stable_mode_is_fine() {
        // Mode −1 hidden from B, the unstable modes 2 and 0.5 are reachable.
        let b_hat = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 0.0, 0.3, 1.0]);
        let (a, b) = hidden_modes(&[2.0, -1.0, 0.5], &b_hat, 6);
        let r = pbh_stabilizability(&a, &b).unwrap();
        assert!(r.stabilizable, "{r:?}");
        assert!(r.worst_relative_sigma_min > 1e-3);
    }

    #[test]
    fn marginal_modes_must_be_controllable_and_double_integrator_is() {
        // Double integrator x'' = u (defective eigenvalue 0): controllable.
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        assert!(pbh_stabilizability(&a, &b).unwrap().stabilizable);
        // Oscillator ±2i with an input that only drives a separate stable state.
        let a = DMatrix::from_row_slice(3, 3, &[0.0, 2.0, 0.0, -2.0, 0.0, 0.0, 0.0, 0.0, -1.0]);
        let b = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0]);
        let r = pbh_stabilizability(&a, &b).unwrap();
        assert!(!r.stabilizable);
        let lambda = r.uncontrollable_unstable_modes[0].eigenvalue;
        assert!((lambda - Complex64::new(0.0, 2.0)).norm() < 1e-12);
    }

    #[test]
    fn empty_and_inputless_plants() {
        let r = pbh_stabilizability(&DMatrix::zeros(0, 0), &DMatrix::zeros(0, 1)).unwrap();
        assert!(r.stabilizable);
        let stable = DMatrix::from_row_slice(1, 1, &[-1.0]);
        assert!(
            pbh_stabilizability(&stable, &DMatrix::zeros(1, 0))
                .unwrap()
                .stabilizable
        );
        let unstable = DMatrix::from_row_slice(1, 1, &[1.0]);
        assert!(
            !pbh_stabilizability(&unstable, &DMatrix::zeros(1, 0))
                .unwrap()
                .stabilizable
        );
        assert!(pbh_stabilizability(&unstable, &DMatrix::zeros(2, 1)).is_err());
    }
}
