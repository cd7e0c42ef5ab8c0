//! LMI versus Riccati on the nominal plant: both designs, each verified, side by side.
//!
//! * H2: the LQR gain `K = R⁻¹(B2ᵀP + D12ᵀC1)` is the optimal state feedback, and the LMI route
//!   reads it from the LQR LMI's maximal P (the stabilising CARE solution, unique), so the LMI
//!   and Riccati gains must coincide in every entry, with H2 norms equal to `√trace(B1ᵀPB1)`
//!   and the LMI's certified lower bound below it. Where that LMI fails and the gain comes from
//!   the (X, Y) SDP, it is only fixed on the states the disturbance excites: the H2 norm does not
//!   see the others.
//! * H∞: sub-optimal gains are not unique — any gain with `‖T‖∞ < γ` is as good — so the gains'
//!   entries need not agree; compare γ and the verified closed-loop norms instead.

use crate::linalg::rows::serialize_optional_rows;
use crate::report::format::error_chain;
use crate::riccati::baseline::{riccati_baseline, BaselineOptions, RiccatiResult};
use crate::synth::{synthesize, Method, Silent, SynthOptions, SynthResult};
use nalgebra::DMatrix;
use serde::Serialize;
use std::time::Instant;

/// One method's side-by-side comparison.
#[derive(Debug, Clone, Serialize)]
pub struct Comparison {
    /// The objective both designs were run for (H2 or H∞).
    pub method: Method,
    /// The LMI design (nominal), or why there is none.
    pub lmi: Option<SynthResult>,
    /// The message of the LMI synthesis error, `None` when it succeeded.
    pub lmi_error: Option<String>,
    /// Wall-clock seconds spent in the LMI synthesis (`synthesize`, nominal only).
    pub lmi_seconds: f64,
    /// The Riccati design, or why there is none.
    pub riccati: Option<RiccatiResult>,
    /// The message of the Riccati baseline error, `None` when it succeeded.
    pub riccati_error: Option<String>,
    /// Wall-clock seconds spent in the Riccati baseline.
    pub riccati_seconds: f64,
    /// Closed-loop eigenvalues of the LMI gain at the nominal point (`[re, im]` pairs).
    #[serde(serialize_with = "crate::analysis::json::complex_pairs")]
    pub lmi_closed_loop_eigenvalues: Vec<num_complex::Complex64>,
    /// `K_lmi − K_riccati`.
    #[serde(serialize_with = "serialize_optional_rows")]
    pub gain_difference: Option<DMatrix<f64>>,
    /// `‖K_lmi − K_riccati‖_F / ‖K_riccati‖_F`.
    pub gain_relative_difference: Option<f64>,
    /// `(γ_lmi − γ_riccati) / γ_riccati` of the reported (verified) bounds.
    pub gamma_relative_difference: Option<f64>,
    /// H∞: `(γ_best − γ*) / γ*`, the LMI bisection's best level against the Riccati optimum.
    pub gamma_best_relative_difference: Option<f64>,
    /// A fixed note, per method, on which quantities are expected to agree and why.
    pub explanation: &'static str,
}

const H2_NOTE: &str = "H2: the optimal gain is the LQR gain R^-1 (B2'P + D12'C1), P the stabilising CARE solution; the LMI route reads it from the LQR LMI max trace(P) s.t. [[A'P + PA + C1'C1, PB2 + C1'D12], [B2'P + D12'C1, D12'D12]] >= 0, whose maximiser is that P, so where the LMI's notes say its gain came from that LMI the two gains must coincide in every entry, with H2 norms equal to sqrt(trace(B1'PB1)); gamma_lower is the LMI's certified lower bound. Where the LQR LMI fails (no strictly feasible P, e.g. lightly damped modes C1 does not see) the gain comes from the (X, Y) SDP, which fixes it only on the states the disturbance excites: columns of the others may differ without changing the H2 norm.";
const HINF_NOTE: &str = "H-infinity: sub-optimal gains are not unique - every gain with ||T||inf < gamma is equally valid - so compare gamma and the verified closed-loop norms, not the gains' entries. The LMI gain sits at a back-off above its best gamma to keep it well conditioned; the Riccati central gain at its own back-off above gamma*.";

/// Runs both designs for `method` on the nominal plant of `plant`.
///
/// ```
/// use lmisyn::prelude::*;
/// use lmisyn::plant::examples::scalar_plant;
///
/// // The H2 optimum is the LQR gain, which both routes must find: K = P = 1 + √2.
/// let plant = UncertainPlant::certain(scalar_plant(1.0, 1.0));
/// let c = compare(&plant, Method::H2, &SynthOptions::default(), &BaselineOptions::default());
/// let difference = c.gain_difference.unwrap();
/// assert!(difference.amax() < 1e-6, "{difference}");
/// ```
pub fn compare(
    plant: &crate::plant::UncertainPlant,
    method: Method,
    synth_options: &SynthOptions,
    riccati_options: &BaselineOptions,
) -> Comparison {
    let options = SynthOptions {
        method,
        nominal: true,
        ..synth_options.clone()
    };
    let t = Instant::now();
    let lmi = synthesize(plant, &options, &mut Silent);
    let lmi_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let riccati = riccati_baseline(&plant.nominal, method, riccati_options);
    let riccati_seconds = t.elapsed().as_secs_f64();
    let (lmi, lmi_error) = match lmi {
        Ok(r) => (Some(r), None),
        Err(e) => (None, Some(error_chain(&e))),
    };
    let (riccati, riccati_error) = match riccati {
        Ok(r) => (Some(r), None),
        Err(e) => (None, Some(error_chain(&e))),
    };
    let lmi_k = lmi.as_ref().and_then(|r| r.k.clone());
    let lmi_closed_loop_eigenvalues = lmi_k
        .as_ref()
        .and_then(|k| crate::analysis::Spectrum::of(&plant.nominal.closed_loop(k).a).ok())
        .map(|s| s.eigenvalues)
        .unwrap_or_default();
    let gain_difference = match (&lmi_k, &riccati) {
        (Some(k), Some(r)) => Some(k - &r.k),
        _ => None,
    };
    let gain_relative_difference = gain_difference
        .as_ref()
        .zip(riccati.as_ref())
        .map(|(d, r)| d.norm() / r.k.norm().max(f64::MIN_POSITIVE));
    let lmi_gamma = lmi.as_ref().and_then(|r| r.gamma);
    let gamma_relative_difference = lmi_gamma
        .zip(riccati.as_ref())
        .map(|(g, r)| (g - r.gamma) / r.gamma);
    let gamma_best_relative_difference = lmi
        .as_ref()
        .and_then(|r| r.gamma_best)
        .zip(riccati.as_ref().and_then(|r| r.gamma_star))
        .map(|(g, s)| (g - s) / s);
    Comparison {
        method,
        lmi,
        lmi_error,
        lmi_seconds,
        riccati,
        riccati_error,
        riccati_seconds,
        lmi_closed_loop_eigenvalues,
        gain_difference,
        gain_relative_difference,
        gamma_relative_difference,
        gamma_best_relative_difference,
        explanation: match method {
            Method::H2 => H2_NOTE,
            Method::Hinf => HINF_NOTE,
        },
    }
}
