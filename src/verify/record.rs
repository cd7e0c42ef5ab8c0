//! What one verification run reports: which box point, the run's status, the per-channel and
//! per-input figures, and the spec violations.
//!
//! Figures (with `e_i = x_i − x_ref,i`, see [`crate::sim::RunMetrics`] for settling and overshoot):
//! settling time, overshoot and final error on each checked channel, min/max pitch, and per input
//! the peak applied `|u_j|`, the peak demanded `|v_j|` and the time in saturation
//! `∫ 1{|v_j(t)| > L} dt` with `L` the spec's torque limit (`v_j` linear between samples) — the
//! time the actuator saturates when the spec saturates, else the time it would.

use crate::sim::{time_positive, RunMetrics, RunStatus, SimSpec, SpecViolation, Trajectory};
use serde::Serialize;

/// Where a run sits in the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PointKind {
    /// The nominal point δ = 0.
    Nominal,
    /// A vertex of the box.
    Vertex,
    /// A seeded uniform sample of the box.
    Sample,
}

/// A run's identity: kind and index (vertex bit mask, or sample number; 0 for the nominal point).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
pub struct RunId {
    /// Nominal point, vertex or sample.
    pub kind: PointKind,
    /// Vertex bit mask, or sample number; 0 for the nominal point.
    pub index: u64,
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.kind {
            PointKind::Nominal => write!(f, "nominal"),
            PointKind::Vertex => write!(f, "vertex {}", self.index),
            PointKind::Sample => write!(f, "sample {}", self.index),
        }
    }
}

/// Figures of one checked state channel.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelRecord {
    pub state: usize,
    /// `None`: never settled (or the run did not complete).
    pub settling_time: Option<f64>,
    pub overshoot: Option<f64>,
    pub final_error: f64,
}

/// Figures of one input.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InputRecord {
    pub input: usize,
    pub peak_abs: f64,
    pub peak_demand: f64,
    pub time_saturated: f64,
}

/// One run of the verification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunRecord {
    /// The box point (serialised as its `kind` and `index` keys).
    #[serde(flatten)]
    pub id: RunId,
    /// The parameter values δ of the box point, one per uncertain parameter.
    pub delta: Vec<f64>,
    /// How the simulation ended (completed, diverged, or integrator failure).
    pub status: RunStatus,
    /// True when the run completed without divergence.
    pub stable: bool,
    /// True when the run met every requirement (no `violations`).
    pub pass: bool,
    /// Time the run reached, s (the horizon unless it stopped early).
    pub end_time: f64,
    /// Figures of each checked channel, in the spec's order.
    pub channels: Vec<ChannelRecord>,
    /// Smallest and largest pitch sample (rad).
    pub pitch_min: f64,
    /// Largest pitch sample (rad for the TWIP; state units for a generic plant).
    pub pitch_max: f64,
    /// Figures of each input.
    pub inputs: Vec<InputRecord>,
    /// The requirements the run missed (empty when it passed).
    pub violations: Vec<SpecViolation>,
}

impl RunRecord {
    /// The record of `traj` (with its `metrics`) at box point `id`, `delta`, judged by `spec`.
    pub fn new(
        id: RunId,
        delta: Vec<f64>,
        traj: &Trajectory,
        metrics: &RunMetrics,
        spec: &SimSpec,
    ) -> Self {
        let channels = spec
            .channels
            .iter()
            .filter_map(|&s| metrics.channel(s))
            .map(|c| ChannelRecord {
                state: c.state,
                settling_time: c.settling_time,
                overshoot: c.overshoot,
                final_error: c.final_error,
            })
            .collect();
        let (pitch_min, pitch_max) = metrics
            .channel(spec.pitch_state)
            .map_or((f64::NAN, f64::NAN), |c| (c.min, c.max));
        let inputs = metrics
            .inputs
            .iter()
            .map(|m| {
                let g: Vec<f64> = traj
                    .demand_series(m.input)
                    .map(|v| v.abs() - spec.torque_limit)
                    .collect();
                InputRecord {
                    input: m.input,
                    peak_abs: m.peak_abs,
                    peak_demand: m.peak_demand,
                    time_saturated: time_positive(&traj.times, &g),
                }
            })
            .collect();
        let violations = spec.check(metrics);
        RunRecord {
            id,
            delta,
            status: metrics.status.clone(),
            stable: metrics.stable,
            pass: violations.is_empty(),
            end_time: metrics.end_time,
            channels,
            pitch_min,
            pitch_max,
            inputs,
            violations,
        }
    }

    /// True when the run stopped as diverged (or the integrator failed).
    pub fn diverged(&self) -> bool {
        !self.stable
    }
}

/// Short machine name of a violation (its serde tag) with its channel, e.g. `settled_late(0)`.
pub fn violation_key(v: &SpecViolation) -> (&'static str, Option<usize>) {
    match v {
        SpecViolation::NotStable { .. } => ("not_stable", None),
        SpecViolation::NeverSettled { state, .. } => ("never_settled", Some(*state)),
        SpecViolation::SettledLate { state, .. } => ("settled_late", Some(*state)),
        SpecViolation::PitchExceeded { .. } => ("pitch_exceeded", None),
        SpecViolation::TorqueExceeded { input, .. } => ("torque_exceeded", Some(*input)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_positive_interpolates_crossings() {
        // g = t − 0.25 on [0, 1]: positive for 0.75 s; a triangle 0 → 1 → −1 is positive for 1.5 of 2 s
        // by linear interpolation (crossing at t = 1.5).
        let t = [0.0, 0.5, 1.0];
        assert!((time_positive(&t, &[-0.25, 0.25, 0.75]) - 0.75).abs() < 1e-15);
        let t = [0.0, 1.0, 2.0];
        assert!((time_positive(&t, &[0.0, 1.0, -1.0]) - 1.5).abs() < 1e-15);
        assert_eq!(time_positive(&t, &[-1.0, -1.0, -1.0]), 0.0);
    }
}
