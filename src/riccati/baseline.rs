//! The Riccati baseline of a nominal plant, verified with the analysis code: the result that
//! `lmisyn riccati` prints and `lmisyn compare` sets beside the LMI one.
//!
//! ```text
//!   H2:  P from the LQR CARE,  K = R⁻¹ (B2ᵀ P + D12ᵀ C1),  h2_optimum = √trace(B1ᵀ P B1);
//!        verified: A − B2 K stable and the Gramian H2 norm of the closed loop agrees with
//!        h2_optimum to H2_AGREEMENT;  gamma = the larger of the two, gamma_lower = h2_optimum.
//!   H∞:  γ* by bisection on the existence of the game-Riccati solution, the central gain at
//!        γ = (1 + backoff) γ*;  verified: A − B2 K stable and ‖T_zw‖∞ ≤ γ (the certified upper
//!        bound of the Hamiltonian iteration);  gamma = γ, gamma_lower = the largest γ refuted.
//! ```
//! A failure carries its [`FailureKind`]: the plant breaks the method's structural assumptions
//! (D11 ≠ 0, D12 rank deficient, imaginary-axis modes unobservable from z), no controller exists
//! ((A, B2) not stabilisable), or the numerics failed (including a gain that does not verify).

use super::care::{CareError, CareOptions};
use super::hinf::{hinf_state_feedback, HinfAssumption, HinfError, HinfOptions};
use super::lqr::{lqr, LqrError};
use crate::analysis::eigen::{Spectrum, Stability};
use crate::analysis::h2_norm::h2_norm_with_stability;
use crate::analysis::hinf_norm::{hinf_norm_with_spectrum, HinfNorm, RELATIVE_TOLERANCE};
use crate::analysis::json::{complex_pairs, finite_or_null};
use crate::analysis::{Method, Norm};
use crate::plant::Plant;
use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::{Serialize, Serializer};

/// Relative agreement required between `√trace(B1ᵀ P B1)` and the closed-loop Gramian H2 norm.
pub const H2_AGREEMENT: f64 = 1e-6;

/// How a failure maps onto the exit-code contract (docs/contracts.md#exit-codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    /// The plant violates a structural assumption of the Riccati route (exit 2).
    NotApplicable,
    /// Well-formed, but no stabilising controller exists (exit 1).
    Infeasible,
    /// The solver or the verification failed (exit 3).
    Numerical,
}

/// Why the baseline could not deliver a verified gain.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BaselineError {
    /// The H2 design: the LQR problem could not be solved.
    #[error("H2 Riccati route not applicable")]
    Lqr(#[from] LqrError),
    /// The H∞ design: the γ-iteration failed.
    #[error(transparent)]
    Hinf(#[from] HinfError),
    /// The H2 design: D11 ≠ 0, so `‖T_zw‖₂ = ∞` for every state feedback.
    #[error(
        "H2 Riccati route not applicable: D11 ≠ 0 (max |D11_ij| = {max_abs:e}) makes the H2 norm \
         infinite for every state feedback; use the H∞ LMI route (lmisyn synth)"
    )]
    H2Feedthrough {
        /// `max |D11_ij|`.
        max_abs: f64,
    },
    /// The gain was computed but the analysis code rejected it: closed loop not stable, norm not
    /// finite, H2 norm off `√trace(B1ᵀ P B1)` by more than `H2_AGREEMENT`, or H∞ bound above γ.
    #[error("the Riccati gain failed verification by the analysis code: {0}")]
    Unverified(String),
    /// The closed-loop eigenvalues of the gain could not be computed.
    #[error("the Riccati gain failed verification by the analysis code: closed-loop eigenvalues")]
    ClosedLoopEigenvalues(#[source] crate::linalg::LinalgError),
}

impl BaselineError {
    /// The exit-code class of this failure.
    pub fn kind(&self) -> FailureKind {
        use FailureKind::*;
        let care = |e: &CareError| match e {
            CareError::NotStabilizable { .. } => Infeasible,
            CareError::ImaginaryAxisEigenvalues { .. } => NotApplicable,
            CareError::Dimension { .. }
            | CareError::NotFinite { .. }
            | CareError::NotSymmetric { .. }
            | CareError::RNotPositiveDefinite => NotApplicable,
            _ => Numerical,
        };
        match self {
            BaselineError::Lqr(LqrError::NotFinite | LqrError::D12RankDeficient { .. }) => {
                NotApplicable
            }
            BaselineError::Lqr(LqrError::Care(e)) => care(e),
            BaselineError::H2Feedthrough { .. } => NotApplicable,
            BaselineError::Hinf(HinfError::Assumption(a)) => match a {
                HinfAssumption::NotStabilizable { .. } => Infeasible,
                HinfAssumption::NoLqrSolution(e) => care(e),
                _ => NotApplicable,
            },
            BaselineError::Hinf(HinfError::InvalidOption(_) | HinfError::InvalidGamma(_)) => {
                NotApplicable
            }
            BaselineError::Hinf(_)
            | BaselineError::Unverified(_)
            | BaselineError::ClosedLoopEigenvalues(_) => Numerical,
        }
    }
}

/// Settings: the Riccati solver's and the γ-iteration's (whose `backoff` is `--backoff`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BaselineOptions {
    /// Riccati solver settings, used by both designs (for H∞ they replace `hinf.care`).
    pub care: CareOptions,
    /// γ-iteration settings of the H∞ design (its `care` field is ignored: `care` above is used).
    pub hinf: HinfOptions,
}

/// The analysis code's verdict on the closed loop `(A − B2 K, B1, C1 − D12 K, D11)`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct NominalVerification {
    /// The spectral abscissa `max Re λ(A − B2 K)` (−∞ for n = 0, written as `null`).
    #[serde(serialize_with = "finite_or_null")]
    pub max_real_eig: f64,
    /// Stability class of `A − B2 K` (with the analysis code's tolerance).
    pub stability: Stability,
    /// `‖T_zw‖₂` of the closed loop (JSON: number or `null`).
    pub h2_norm: Norm,
    /// [`Norm::reason`] of `h2_norm`: `None` when finite.
    pub h2_norm_reason: Option<&'static str>,
    /// `‖T_zw‖∞` of the closed loop (the attained lower bound of the Hamiltonian iteration).
    pub hinf_norm: Norm,
    /// [`Norm::reason`] of `hinf_norm`: `None` when finite.
    pub hinf_norm_reason: Option<&'static str>,
    /// Certified upper bound on ‖T‖∞ from the Hamiltonian test.
    pub hinf_upper_bound: Option<f64>,
    /// Frequency (rad/s) of the H∞ peak; `f64::INFINITY` (JSON `"infinity"`) when the peak is
    /// `σ_max(D11)` at ω → ∞; `None` when the norm is not finite.
    #[serde(serialize_with = "finite_or_null_opt")]
    pub hinf_peak_frequency: Option<f64>,
}

/// A verified Riccati design (docs/contracts.md keys plus the Riccati specifics).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RiccatiResult {
    /// Always `"riccati"`.
    pub method: &'static str,
    /// Which design was run.
    pub objective: Method,
    /// Always `"optimal"`: the Riccati solution is the optimum (H∞: at the back-off above γ*).
    pub status: &'static str,
    /// H∞: the verified bound `(1 + backoff) γ*`; H2: the verified H2 norm of the closed loop.
    pub gamma: f64,
    /// H∞: the largest γ at which the double-precision existence test failed — *not* a
    /// certified lower bound: near γ* the test refuses some achievable levels (against the
    /// 50-digit reference `tests/data/compleib_hinf_highprec.csv` it lay up to 1.4e-6 above the
    /// true γ*, on COMPleib NN6). H2: the optimum itself (no gain does better).
    pub gamma_lower: Option<f64>,
    /// H∞: γ* (smallest γ found achievable, to `rel_tol`).
    pub gamma_star: Option<f64>,
    /// H∞: the relative back-off used for the gain.
    pub backoff: Option<f64>,
    /// `√trace(B1ᵀ P B1)` (the LQR optimum for H2; for H∞ the H2 norm bound is not reported).
    pub h2_optimum: Option<f64>,
    /// The gain K, nu × n, for `u = −K x` (JSON `"K"`, an array of rows).
    #[serde(rename = "K", serialize_with = "rows")]
    pub k: DMatrix<f64>,
    /// The Riccati solution P = Pᵀ, n × n (H∞: the game-Riccati P at the back-off level `gamma`)
    /// (JSON `"P"`, an array of rows).
    #[serde(rename = "P", serialize_with = "rows")]
    pub p: DMatrix<f64>,
    /// Relative residual of the (final) Riccati equation.
    pub residual: f64,
    /// Riccati solves (1 for H2).
    pub riccati_solves: usize,
    /// Eigenvalues of `A − B2 K` from the Riccati solver, sorted as the analysis code displays
    /// them (JSON `[[re, im]…]`).
    #[serde(serialize_with = "complex_pairs")]
    pub closed_loop_eigenvalues: Vec<Complex64>,
    /// The analysis code's verdict on the closed loop under `K`.
    pub verified: NominalVerification,
}

fn rows<S: Serializer>(m: &DMatrix<f64>, serializer: S) -> Result<S::Ok, S::Error> {
    let r: Vec<Vec<f64>> = m.row_iter().map(|r| r.iter().copied().collect()).collect();
    r.serialize(serializer)
}

fn finite_or_null_opt<S: Serializer>(v: &Option<f64>, serializer: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(v) if v.is_finite() => serializer.serialize_some(v),
        Some(_) => serializer.serialize_some("infinity"),
        None => serializer.serialize_none(),
    }
}

/// Closed-loop eigenvalues, H2 and H∞ norms of `plant` under `u = −K x`.
pub fn verify_gain(plant: &Plant, k: &DMatrix<f64>) -> Result<NominalVerification, BaselineError> {
    let sys = plant.closed_loop(k);
    let spectrum = Spectrum::of(&sys.a).map_err(BaselineError::ClosedLoopEigenvalues)?;
    let h2 = h2_norm_with_stability(&sys, spectrum.stability);
    let HinfNorm {
        norm,
        peak_frequency,
        upper_bound,
        ..
    } = hinf_norm_with_spectrum(&sys, &spectrum, RELATIVE_TOLERANCE);
    Ok(NominalVerification {
        max_real_eig: spectrum.abscissa,
        stability: spectrum.stability,
        h2_norm: h2,
        h2_norm_reason: h2.reason(),
        hinf_norm: norm,
        hinf_norm_reason: norm.reason(),
        hinf_upper_bound: upper_bound,
        hinf_peak_frequency: peak_frequency,
    })
}

fn require_stable(v: &NominalVerification) -> Result<(), BaselineError> {
    if v.stability == Stability::Stable {
        Ok(())
    } else {
        Err(BaselineError::Unverified(format!(
            "closed loop {:?} (max Re λ = {:e})",
            v.stability, v.max_real_eig
        )))
    }
}

/// The verified H2 (LQR) design of `plant`.
pub fn riccati_h2(
    plant: &Plant,
    options: &BaselineOptions,
) -> Result<RiccatiResult, BaselineError> {
    let max_abs = plant.d11.amax();
    if max_abs > 0.0 {
        return Err(BaselineError::H2Feedthrough { max_abs });
    }
    let sol = lqr(plant, &options.care).map_err(BaselineError::Lqr)?;
    let optimum = sol
        .h2_norm
        .ok_or(BaselineError::H2Feedthrough { max_abs })?;
    let verified = verify_gain(plant, &sol.k)?;
    require_stable(&verified)?;
    let h2 = match verified.h2_norm {
        Norm::Finite(v) => v,
        other => {
            return Err(BaselineError::Unverified(format!(
                "closed-loop H2 norm not finite ({})",
                other.reason().unwrap_or("?")
            )))
        }
    };
    if (h2 - optimum).abs() > H2_AGREEMENT * optimum.max(h2) + f64::MIN_POSITIVE {
        return Err(BaselineError::Unverified(format!(
            "closed-loop H2 norm {h2:e} differs from √trace(B1ᵀPB1) = {optimum:e}"
        )));
    }
    Ok(RiccatiResult {
        method: "riccati",
        objective: Method::H2,
        status: "optimal",
        gamma: h2.max(optimum),
        gamma_lower: Some(optimum),
        gamma_star: None,
        backoff: None,
        h2_optimum: Some(optimum),
        k: sol.k,
        p: sol.p,
        residual: sol.residual,
        riccati_solves: 1,
        closed_loop_eigenvalues: verified_order(sol.closed_loop_eigenvalues),
        verified,
    })
}

/// The verified H∞ design of `plant`: γ*, and the central gain at `(1 + backoff) γ*`.
pub fn riccati_hinf(
    plant: &Plant,
    options: &BaselineOptions,
) -> Result<RiccatiResult, BaselineError> {
    let hinf_options = HinfOptions {
        care: options.care,
        ..options.hinf
    };
    let sol = hinf_state_feedback(plant, &hinf_options).map_err(BaselineError::Hinf)?;
    let verified = verify_gain(plant, &sol.k)?;
    require_stable(&verified)?;
    let bound = match (verified.hinf_norm, verified.hinf_upper_bound) {
        (Norm::Finite(_), Some(upper)) => upper,
        (other, _) => {
            return Err(BaselineError::Unverified(format!(
                "closed-loop H∞ norm not finite ({})",
                other.reason().unwrap_or("?")
            )))
        }
    };
    if !(bound <= sol.gamma) {
        return Err(BaselineError::Unverified(format!(
            "closed-loop ‖T‖∞ ≤ {bound:e} exceeds the reported γ = {:e}",
            sol.gamma
        )));
    }
    Ok(RiccatiResult {
        method: "riccati",
        objective: Method::Hinf,
        status: "optimal",
        gamma: sol.gamma,
        gamma_lower: (sol.gamma_lower > 0.0).then_some(sol.gamma_lower),
        gamma_star: Some(sol.gamma_star),
        backoff: Some(hinf_options.backoff),
        h2_optimum: None,
        k: sol.k,
        p: sol.p,
        residual: sol.residual,
        riccati_solves: sol.iterations,
        closed_loop_eigenvalues: verified_order(sol.closed_loop_eigenvalues),
        verified,
    })
}

/// The Riccati design for `objective`.
///
/// ```
/// use lmisyn::prelude::*;
/// use lmisyn::plant::examples::scalar_plant;
///
/// // x' = x + w + u, z = [x; u]: the CARE gives P = 1 + √2, the LQR gain K = b P, ‖T‖₂ = √P.
/// let r = riccati_baseline(&scalar_plant(1.0, 1.0), Method::H2, &BaselineOptions::default())?;
/// let p = 1.0 + 2f64.sqrt();
/// assert!((r.k[(0, 0)] - p).abs() < 1e-12 * p);
/// assert!((r.gamma - p.sqrt()).abs() < 1e-9);
/// # Ok::<(), lmisyn::riccati::BaselineError>(())
/// ```
pub fn riccati_baseline(
    plant: &Plant,
    objective: Method,
    options: &BaselineOptions,
) -> Result<RiccatiResult, BaselineError> {
    match objective {
        Method::H2 => riccati_h2(plant, options),
        Method::Hinf => riccati_hinf(plant, options),
    }
}

/// Eigenvalues sorted as the analysis code displays them.
fn verified_order(mut e: Vec<Complex64>) -> Vec<Complex64> {
    crate::analysis::eigen::sort_for_display(&mut e);
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    /// x' = a x + w + u, z = [x; u] (see `plant::examples`).
    fn scalar_plant(a: f64) -> Plant {
        crate::plant::examples::scalar_plant(a, 1.0)
    }

    #[test]
    fn scalar_h2_and_hinf_closed_forms() {
        let a = 0.5f64;
        let o = BaselineOptions::default();
        let h2 = riccati_h2(&scalar_plant(a), &o).unwrap();
        let p = a + (a * a + 1.0).sqrt();
        assert!((h2.k[(0, 0)] - p).abs() < 1e-12 * p);
        assert!((h2.gamma - p.sqrt()).abs() < 1e-9 * p.sqrt());
        assert!((h2.verified.max_real_eig + (a * a + 1.0).sqrt()).abs() < 1e-12);
        // γ* = 1 for a ≥ 0 (see hinf.rs); the central gain at γ is K = P with
        // P = 1 / (√(a² + c) − a), c = 1 − γ⁻², so T(s) = [1; −P] / (s + P − a) and
        // ‖T‖∞ = √(1 + P²) / (P − a) (at ω = 0).
        let hi = riccati_hinf(&scalar_plant(a), &o).unwrap();
        assert!((hi.gamma_star.unwrap() - 1.0).abs() < 1e-7);
        let g = hi.gamma;
        assert!((g - (1.0 + o.hinf.backoff) * hi.gamma_star.unwrap()).abs() < 1e-15);
        let c = 1.0 - g.powi(-2);
        let p = 1.0 / ((a * a + c).sqrt() - a);
        let norm = (1.0 + p * p).sqrt() / (p - a);
        let got = hi.verified.hinf_norm.value().unwrap();
        assert!((got - norm).abs() < 1e-8 * norm, "{got} vs {norm}");
        assert!(norm < g);
    }

    #[test]
    fn failures_are_classified() {
        let o = BaselineOptions::default();
        let mut d11 = scalar_plant(1.0);
        d11.d11[(0, 0)] = 0.1;
        for obj in [Method::H2, Method::Hinf] {
            let e = riccati_baseline(&d11, obj, &o).unwrap_err();
            assert_eq!(e.kind(), FailureKind::NotApplicable, "{e}");
            assert!(e.to_string().contains("lmisyn synth"), "{e}");
        }
        let unstab = Plant::new(
            DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -1.0]),
            DMatrix::from_column_slice(2, 1, &[1.0, 1.0]),
            DMatrix::from_column_slice(2, 1, &[0.0, 1.0]),
            DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
            None,
            DMatrix::from_column_slice(3, 1, &[0.0, 0.0, 1.0]),
        )
        .unwrap();
        for obj in [Method::H2, Method::Hinf] {
            let e = riccati_baseline(&unstab, obj, &o).unwrap_err();
            assert_eq!(e.kind(), FailureKind::Infeasible, "{e}");
        }
    }
}
