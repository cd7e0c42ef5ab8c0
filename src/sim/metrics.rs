//! Per-run figures of merit from a sampled [`Trajectory`].
//!
//! With `e_i = x_i − x_ref,i` and the channel's scale `s_i` (the larger of `|e_i(0+)|` and the
//! net reference step on `i`), the settling band is `b_i = max(fraction · s_i, floor)` and
//! ```text
//!   settling time  t_s = inf { t : |e_i(τ)| ≤ b_i for all τ ≥ t }   (linear interpolation of e_i
//!                                                                    at the last band crossing)
//!   overshoot      max(0, max_t d·e_i(t)) / s,   d = sign of the step (tracking) or
//!                                                −sign e_i(0) (regulation)
//!   time saturated ∫ 1{|v_j(t)| > L_j} dt          (v_j linear between samples)
//! ```
//! "Never settled" (last sample outside the band, or a run that did not complete) is `None`.

use super::scenario::{ReferenceShape, Scenario};
use super::simulate::{RunStatus, Trajectory};
use serde::{Deserialize, Serialize};

/// How the settling band is built.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetricSettings {
    /// Band as a fraction of the channel scale (default 0.02, the 2 % criterion).
    pub band_fraction: f64,
    /// Absolute lower bound on the band, in state units (default 1e-4).
    pub band_floor: f64,
}

impl Default for MetricSettings {
    fn default() -> Self {
        MetricSettings {
            band_fraction: 0.02,
            band_floor: 1e-4,
        }
    }
}

/// Figures of one state channel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChannelMetrics {
    /// Index `i` of the state.
    pub state: usize,
    /// The settling band half-width `b_i`.
    pub band: f64,
    /// Settling time from t = 0; `None` = never settled.
    pub settling_time: Option<f64>,
    /// Smallest sample of `x_i` (NaN samples are skipped).
    pub min: f64,
    /// Largest sample of `x_i` (NaN samples are skipped).
    pub max: f64,
    /// Overshoot as a fraction of the scale; `None` when the channel had nothing to settle.
    pub overshoot: Option<f64>,
    /// `e_i` at the last sample.
    pub final_error: f64,
}

/// Figures of one input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputMetrics {
    /// Index `j` of the input.
    pub input: usize,
    /// Largest applied `|u_j|`.
    pub peak_abs: f64,
    /// Largest demanded `|v_j|` (before saturation).
    pub peak_demand: f64,
    /// Total time with `|v_j| > L_j`.
    pub time_saturated: f64,
}

/// Everything reported about one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// How the run ended (copied from the trajectory).
    pub status: RunStatus,
    /// True when the run completed without divergence.
    pub stable: bool,
    /// Time reached.
    pub end_time: f64,
    /// One entry per state, in state order.
    pub channels: Vec<ChannelMetrics>,
    /// One entry per control input, in input order.
    pub inputs: Vec<InputMetrics>,
}

/// Net reference step on `state` and the time of its last step, if any.
fn net_step(scenario: &Scenario, state: usize) -> Option<(f64, f64)> {
    let mut found = None;
    for r in scenario.references.iter().filter(|r| r.state == state) {
        if let ReferenceShape::Step { at, value } = r.shape {
            let (sum, last) = found.unwrap_or((0.0, 0.0));
            found = Some((sum + value, f64::max(last, at)));
        }
    }
    found
}

/// Settling time of the samples `e` at `times` in band `b` (see module docs).
pub fn settling_time(times: &[f64], e: &[f64], band: f64) -> Option<f64> {
    let last_out = e.iter().rposition(|v| v.abs() > band || !v.is_finite());
    match last_out {
        None => Some(0.0),
        Some(k) if k + 1 >= e.len() => None,
        Some(k) => {
            let (e0, e1) = (e[k], e[k + 1]);
            let target = band.copysign(e0);
            let theta = ((e0 - target) / (e0 - e1)).clamp(0.0, 1.0);
            Some(times[k] + theta * (times[k + 1] - times[k]))
        }
    }
}

/// `∫ 1{g > 0} dt`: the time with `g > 0` for `g` linear between samples.
pub fn time_positive(times: &[f64], g: &[f64]) -> f64 {
    let mut total = 0.0;
    for k in 0..g.len().min(times.len()).saturating_sub(1) {
        let (g0, g1, dt) = (g[k], g[k + 1], times[k + 1] - times[k]);
        total += match (g0 > 0.0, g1 > 0.0) {
            (true, true) => dt,
            (false, false) => 0.0,
            (true, false) => dt * g0 / (g0 - g1),
            (false, true) => dt * g1 / (g1 - g0),
        };
    }
    total
}

impl RunMetrics {
    /// Computes the metrics of `traj`, produced from `scenario`.
    pub fn from_trajectory(
        traj: &Trajectory,
        scenario: &Scenario,
        settings: &MetricSettings,
    ) -> Self {
        let stable = traj.status.is_stable();
        let channels = (0..traj.n_states)
            .map(|i| {
                let e: Vec<f64> = traj.error_series(i).collect();
                let e0 = e.first().copied().unwrap_or(0.0);
                let step = net_step(scenario, i);
                let scale = e0.abs().max(step.map_or(0.0, |(v, _)| v.abs()));
                let band = (settings.band_fraction * scale).max(settings.band_floor);
                let (direction, from_time) = match step {
                    Some((v, at)) if v != 0.0 => (v.signum(), at),
                    _ => (-e0.signum(), 0.0),
                };
                let overshoot = (scale > 0.0 && direction != 0.0).then(|| {
                    let peak = traj
                        .times
                        .iter()
                        .zip(&e)
                        .filter(|(t, _)| **t >= from_time)
                        .map(|(_, v)| direction * v)
                        .fold(0.0, f64::max);
                    peak / scale
                });
                let (min, max) = traj
                    .state_series(i)
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(v), hi.max(v))
                    });
                ChannelMetrics {
                    state: i,
                    band,
                    settling_time: if stable {
                        settling_time(&traj.times, &e, band)
                    } else {
                        None
                    },
                    min,
                    max,
                    overshoot,
                    final_error: e.last().copied().unwrap_or(0.0),
                }
            })
            .collect();
        let inputs = (0..traj.n_inputs)
            .map(|j| {
                let limit = traj.input_limits[j];
                let g: Vec<f64> = traj.demand_series(j).map(|v| v.abs() - limit).collect();
                InputMetrics {
                    input: j,
                    peak_abs: traj.input_series(j).map(f64::abs).fold(0.0, f64::max),
                    peak_demand: traj.demand_series(j).map(f64::abs).fold(0.0, f64::max),
                    time_saturated: if limit.is_finite() {
                        time_positive(&traj.times, &g)
                    } else {
                        0.0
                    },
                }
            })
            .collect();
        RunMetrics {
            status: traj.status.clone(),
            stable,
            end_time: traj.end_time(),
            channels,
            inputs,
        }
    }

    /// The metrics of state channel `i`.
    pub fn channel(&self, i: usize) -> Option<&ChannelMetrics> {
        self.channels.iter().find(|c| c.state == i)
    }
}
