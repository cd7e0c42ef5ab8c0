//! The study's CSV tables (to any writer):
//!
//! - `metrics.csv`, one row per simulated response: `model, gain, run (stabilise|track), dynamics
//!   (linear|nonlinear), stable, settle_position_s, settle_yaw_s, settle_pitch_s` (empty: never
//!   settled or not excited), `pitch_min_deg, pitch_max_deg, pitch_rebound_deg, peak_T1, peak_T2`
//!   (largest demanded |T|);
//! - `verification.csv`, one row per gain and dynamics verified across the box: `model, gain,
//!   dynamics, runs, passed, failed, diverged, worst_settle_position_s, worst_settle_yaw_s,
//!   worst_settle_pitch_s` (empty: some run never settled), `worst_pitch_min_deg,
//!   worst_pitch_max_deg, worst_peak_T1, worst_peak_T2`.

use super::figures::{kind_key, model_key};
use super::paper::{BoxVerification, PaperStudy};
use std::io::{self, Write};

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
}

/// Writes `metrics.csv`: the header, then one row per simulated response of every model (columns
/// in the module documentation).
pub fn write_metrics_csv(w: &mut dyn Write, study: &PaperStudy) -> io::Result<()> {
    writeln!(w, "model,gain,run,dynamics,stable,settle_position_s,settle_yaw_s,settle_pitch_s,pitch_min_deg,pitch_max_deg,pitch_rebound_deg,peak_T1,peak_T2")?;
    for m in &study.models {
        for r in &m.responses {
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{}",
                m.key,
                r.gain,
                kind_key(r.kind),
                model_key(r.model),
                r.stable,
                opt(r.settling[0]),
                opt(r.settling[1]),
                opt(r.settling[2]),
                r.pitch_min_deg,
                r.pitch_max_deg,
                opt(r.pitch_rebound_deg),
                r.peak_torque[0],
                r.peak_torque[1]
            )?;
        }
    }
    Ok(())
}

/// The worst settling time of `state` over the box: `Some(None)` when some run never settled.
pub fn worst_settling(v: &BoxVerification, state: usize) -> Option<Option<f64>> {
    v.aggregates
        .worst
        .settling_time
        .iter()
        .find(|w| w.index == state)
        .map(|w| w.worst.value)
}

/// The worst peak demanded |u_j| over the box.
pub fn worst_peak(v: &BoxVerification, input: usize) -> Option<f64> {
    v.aggregates
        .worst
        .peak_u
        .iter()
        .find(|w| w.index == input)
        .and_then(|w| w.worst.value)
}

/// Worst pitch minimum and maximum over the box, degrees.
pub fn worst_pitch_deg(v: &BoxVerification) -> (Option<f64>, Option<f64>) {
    let deg = 180.0 / std::f64::consts::PI;
    let w = &v.aggregates.worst;
    (
        w.pitch_min.as_ref().and_then(|p| p.value).map(|x| x * deg),
        w.pitch_max.as_ref().and_then(|p| p.value).map(|x| x * deg),
    )
}

/// Writes `verification.csv`: the header, then one row per gain and dynamics verified across the
/// box of every model (columns in the module documentation).
pub fn write_verification_csv(w: &mut dyn Write, study: &PaperStudy) -> io::Result<()> {
    writeln!(w, "model,gain,dynamics,runs,passed,failed,diverged,worst_settle_position_s,worst_settle_yaw_s,worst_settle_pitch_s,worst_pitch_min_deg,worst_pitch_max_deg,worst_peak_T1,worst_peak_T2")?;
    for m in &study.models {
        for v in &m.verification {
            let a = &v.aggregates;
            let settle = |s| opt(worst_settling(v, s).flatten());
            let (pmin, pmax) = worst_pitch_deg(v);
            writeln!(
                w,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                m.key,
                v.gain,
                model_key(v.model),
                a.runs,
                a.passed,
                a.failed,
                a.diverged,
                settle(0),
                settle(2),
                settle(4),
                opt(pmin),
                opt(pmax),
                opt(worst_peak(v, 0)),
                opt(worst_peak(v, 1))
            )?;
        }
    }
    Ok(())
}
