//! Checks before any SDP: finite data and PBH stabilisability of (A, B2) at every design point.
//! A point that no state feedback can stabilise makes the whole design infeasible. Also which
//! infeasibility verdicts of the SDPs stand against these checks ([`unproven_infeasibility`]).

use super::error::SynthError;
use super::result::Infeasibility;
use super::run::LevelOutcome;
use super::vertex_set::DesignPoints;
use crate::analysis::pbh_stabilizability;
use rayon::prelude::*;

/// Relative σ_min below which a PBH rank loss is beyond doubt.
pub const CLEAR_RANK_LOSS: f64 = 1e-10;

/// `Ok(None)` when every point is finite and stabilisable; `Ok(Some(reason))` for the first point
/// that is not stabilisable. Points reached after the deadline ([`DesignPoints::expired`]) are
/// skipped, so `Ok(None)` with the deadline passed proves nothing (the caller checks).
pub fn stabilizable_everywhere(points: &DesignPoints) -> Result<Option<Infeasibility>, SynthError> {
    let bad = (0..points.len())
        .into_par_iter()
        .map(|i| {
            if points.expired() {
                // Not checked: the caller sees the deadline and claims nothing.
                return Ok(None);
            }
            let p = points.point(i);
            if !p.plant.is_finite() {
                return Err(SynthError::NonFinitePlant {
                    point: points.describe(i),
                });
            }
            // Only a clear PBH rank loss blocks the design; a borderline one (relative σ_min between
            // 1e-10 and the PBH tolerance) is left to the SDP, whose certificate is the real proof.
            let ok = pbh_stabilizability(&p.plant.a, &p.plant.b2)
                .map(|s| s.stabilizable || s.worst_relative_sigma_min > CLEAR_RANK_LOSS)
                .unwrap_or(false);
            Ok(if ok { None } else { Some((i, p.delta)) })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(bad
        .into_iter()
        .flatten()
        .next()
        .map(|(i, delta)| Infeasibility {
            reason: format!(
                "(A, B2) is not stabilizable at {} (PBH test): no state feedback stabilises it",
                points.describe(i)
            ),
            vertex: if points.is_nominal() { None } else { Some(i) },
            delta: Some(delta),
        }))
}

/// The largest `σ_max(D11)` over the design points: every γ must exceed it.
pub fn feedthrough_floor(points: &DesignPoints) -> f64 {
    (0..points.len())
        .map(|i| {
            let d = points.plant(i).d11;
            if d.is_empty() {
                0.0
            } else {
                d.singular_values().max()
            }
        })
        .fold(0.0, f64::max)
}

/// Why an infeasibility verdict of the quadratic-stabilisability SDP proves nothing, if it does
/// not: without a proof that passed `super::infeasibility_proof`'s check, or for a
/// single plant that passed the PBH stabilisability test — a stabilisable plant always has a
/// Lyapunov certificate, so the SDP's verdict is then numerical (COMPleib AC10, 55 states:
/// "almost primal infeasible" after 15 failed levels). `None` when the verdict stands (or is no
/// infeasibility verdict).
pub fn unproven_infeasibility(
    points: &DesignPoints,
    outcome: &LevelOutcome,
    sdp: &str,
) -> Option<String> {
    match outcome {
        LevelOutcome::Infeasible { certified: false } => Some(format!("the {sdp} SDP's infeasibility verdict has no proof that survives the independent check (see the notes)")),
        LevelOutcome::Infeasible { certified: true } if points.len() == 1 => Some(format!("the {sdp} SDP claims infeasibility although the PBH test proved the plant stabilisable")),
        _ => None,
    }
}
