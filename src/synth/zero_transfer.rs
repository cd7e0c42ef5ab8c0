//! Designs whose closed-loop transfer `w → z` is zero for every gain: no output
//! (`C1 = D12 = D11 = 0` on the whole box) or no disturbance (`B1 = D11 = 0`). Then
//! `‖T_zw‖ = 0` for every stabilising gain, so the optimum is γ = 0 (H∞ and H2 alike) and any
//! gain that stabilises every vertex with a common Lyapunov matrix is optimal: that of the
//! quadratic-stabilisability margin SDP (`max t`, `L_i ⪯ −tI`, `X ⪰ tI`, `tr X = 1`), whose
//! optimum is well inside the stable set (`min tr X` would put it on the edge: ‖K‖ 4e5,
//! max Re λ −3e-6 on a two-vertex box). Without this case the γ search approaches 0 without end.

use super::error::SynthError;
use super::formulation::gain_from_xy;
use super::observer::SynthObserver;
use super::options::SynthOptions;
use super::result::{SynthResult, SynthStatus};
use super::run::{LevelOutcome, Run};
use super::verification::verify_gain;
use super::vertex_set::DesignPoints;
use super::{empty_result, not_quadratically_stabilizable};
use crate::plant::UncertainPlant;
use nalgebra::DMatrix;
use std::time::Instant;

fn zero(m: &DMatrix<f64>) -> bool {
    m.iter().all(|v| *v == 0.0)
}

fn zero_or_none(m: &Option<DMatrix<f64>>) -> bool {
    m.as_ref().is_none_or(zero)
}

/// Whether `T_zw` vanishes for every gain on the whole box (see the module docs).
pub fn transfer_is_zero(plant: &UncertainPlant) -> bool {
    let p = &plant.nominal;
    let dirs = || plant.parameters.iter().map(|q| &q.direction);
    let d11 = zero(&p.d11) && dirs().all(|d| zero_or_none(&d.d11));
    let no_output =
        zero(&p.c1) && zero(&p.d12) && dirs().all(|d| zero_or_none(&d.c1) && zero_or_none(&d.d12));
    let no_disturbance = zero(&p.b1) && dirs().all(|d| zero_or_none(&d.b1));
    d11 && (no_output || no_disturbance)
}

/// The design of a zero transfer: a verified common-Lyapunov stabilising gain with γ = 0, the
/// infeasibility of the box, or a numerical failure.
pub fn design(
    points: DesignPoints,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    let started = Instant::now();
    let mut run = Run::new(points, options, observer);
    let outcome = run.quadratic_stabilizability_margin()?;
    let r = match outcome {
        LevelOutcome::Feasible(cert) => {
            let mut r = empty_result(options, &run.points, SynthStatus::Optimal, String::new());
            r.alpha = options.decay_rate;
            let verified = gain_from_xy(&cert.x, &cert.y).ok().and_then(|k| {
                verify_gain(&run.points, &k, cert.worst_residual, &cert.x)
                    .ok()
                    .map(|v| (k, v))
            });
            match verified {
                Some((k, v))
                    if v.all_stable
                        && (options.decay_rate == 0.0
                            || v.max_real_eig <= -options.decay_rate * (1.0 - 1e-6)) =>
                {
                    r.gamma = Some(0.0);
                    r.gamma_best = Some(0.0);
                    r.gamma_lower = Some(0.0);
                    r.gamma_certificate = Some(0.0);
                    r.backoff = Some(0.0);
                    r.message = format!(
                        "the transfer w -> z is zero for every gain (no output or no disturbance reaches it): gamma = 0, with a common-Lyapunov stabilising gain verified at {} point(s)",
                        v.points_checked
                    );
                    r.k = Some(k);
                    r.x = Some(cert.x);
                    r.verified = Some(v);
                }
                other => {
                    r.status = SynthStatus::NumericalFailure;
                    r.message = "the transfer w -> z is zero, but the stabilising certificate did not survive verification".into();
                    r.verified = other.map(|(_, v)| v);
                }
            }
            r
        }
        LevelOutcome::Infeasible { certified: true }
            if run.points.len() > 1 && run.stabilizability_proof.is_some() =>
        {
            not_quadratically_stabilizable(
                options,
                &run.points,
                run.stabilizability_proof.expect("checked in the guard"),
                Default::default(),
                started,
            )
        }
        other => {
            let mut r = empty_result(
                options,
                &run.points,
                SynthStatus::NumericalFailure,
                format!("the transfer w -> z is zero, but the stabilisability SDP did not give a verified gain ({other:?})"),
            );
            r.alpha = options.decay_rate;
            r
        }
    };
    Ok(super::run::with_run_facts(r, run, started))
}
