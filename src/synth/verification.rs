//! Closed-loop verification of a gain with the analysis code (eigenvalues, H2 and H∞ norms) at
//! the nominal point and, for robust designs, every vertex.

use super::result::Verification;
use super::vertex_set::DesignPoints;
use crate::analysis::{analyze_gain_until, AnalysisError, Norm};
use crate::plant::UncertainPlant;
use nalgebra::DMatrix;

fn at(points: &DesignPoints, vertex: u64, robust: bool) -> String {
    if robust {
        points.describe(vertex)
    } else {
        "the nominal plant".into()
    }
}

/// Analyses `k` at the design points; `certificate_residual` and `x_condition` come from the
/// caller's eigenvalue checks of the certificate. Fails with
/// [`AnalysisError::DeadlinePassed`] once the points' deadline has passed (a gain that was not
/// analysed everywhere is not verified).
pub fn verify_gain(
    points: &DesignPoints,
    k: &DMatrix<f64>,
    certificate_residual: f64,
    x: &DMatrix<f64>,
) -> Result<Verification, AnalysisError> {
    let robust = !points.is_nominal();
    let analyzed = if robust {
        analyze_gain_until(points.uncertain_plant(), k, points.check_deadline())?
    } else {
        analyze_gain_until(
            &UncertainPlant::certain(points.uncertain_plant().nominal.clone()),
            k,
            points.check_deadline(),
        )?
    };
    let all = std::iter::once(&analyzed.nominal).chain(analyzed.closed_loop.iter());
    let all_stable = all.clone().all(|p| p.spectrum.is_stable());
    let w = &analyzed.worst;
    // The nominal point is not a vertex, but it lies inside the box; include it in the maxima.
    let nominal = &analyzed.nominal;
    let (max_real_eig, max_real_eig_at) = if nominal.spectrum.abscissa > w.max_real_eig.value {
        (nominal.spectrum.abscissa, "the nominal plant".to_string())
    } else {
        (
            w.max_real_eig.value,
            at(points, w.max_real_eig.vertex, robust),
        )
    };
    let pick = |worst_vertex: Norm, vertex: u64, nominal: Norm| -> (Option<f64>, String) {
        if nominal.is_worse_than(&worst_vertex) {
            (nominal.value(), "the nominal plant".into())
        } else {
            (worst_vertex.value(), at(points, vertex, robust))
        }
    };
    let (hinf_norm, hinf_norm_at) = pick(
        w.hinf_norm.value.norm,
        w.hinf_norm.vertex,
        nominal.hinf.norm,
    );
    let (h2_norm, h2_norm_at) = pick(w.h2_norm.value, w.h2_norm.vertex, nominal.h2);
    let modulus = |p: &crate::analysis::PointAnalysis| {
        p.spectrum
            .eigenvalues
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max)
    };
    let (mut fastest_pole, mut fastest_pole_at) =
        (modulus(&analyzed.nominal), "the nominal plant".to_string());
    for (i, p) in analyzed.closed_loop.iter().enumerate() {
        let m = modulus(p);
        if m > fastest_pole {
            fastest_pole = m;
            fastest_pole_at = at(points, p.vertex.unwrap_or(i as u64), robust);
        }
    }
    let sv = k.clone().singular_values();
    let ev = ((x + x.transpose()) * 0.5).symmetric_eigen().eigenvalues;
    Ok(Verification {
        points_checked: 1 + if robust { points.len() } else { 0 },
        all_stable,
        max_real_eig,
        max_real_eig_at,
        hinf_norm,
        hinf_norm_at,
        h2_norm,
        h2_norm_at,
        certificate_residual,
        gain_norm: sv.max(),
        // λ_min(X) ≤ 0 at rounding level (a numerically singular certificate): infinite.
        x_condition: if ev.min() > 0.0 {
            ev.max() / ev.min()
        } else {
            f64::INFINITY
        },
        fastest_pole,
        fastest_pole_at,
    })
}
