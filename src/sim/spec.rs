//! Time-domain specifications of the paper's stabilisation test and the check of a run against
//! them.
//!
//! Defaults (seed paper, §5 and Fig. 8–10, state `[x, ẋ, ψ, ψ̇, φ, φ̇]` in m, rad):
//! `x0 = [0.1, 0, 0.05, 0, 0.01, 0]` (0.1 m, 2.865° yaw, 0.573° pitch), horizon 10 s, position,
//! yaw and pitch (states 0, 2, 4) settled into the 2 % band within 5 s, `|φ| ≤ 1°`. The paper
//! only says the torques stay "within the allowed range"; the default limit 0.5 per wheel (model
//! input units) is our assumption, 2.4× the largest demand of the paper's H2 gain (0.205).

use super::integrator::IntegratorConfig;
use super::metrics::{MetricSettings, RunMetrics};
use super::scenario::Scenario;
use serde::{Deserialize, Serialize};

/// Simulation settings and pass/fail limits of one verification run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimSpec {
    /// Initial state (default `[0.1, 0, 0.05, 0, 0.01, 0]`).
    pub x0: Vec<f64>,
    /// Horizon in s (default 10).
    pub horizon: f64,
    /// Output sample step in s (default 0.01).
    pub output_step: f64,
    /// Every checked channel must settle before this time, s (default 5).
    pub settle_time: f64,
    /// Settling band as a fraction of the channel's initial deviation (default 0.02).
    pub settle_band: f64,
    /// Absolute floor of the band, state units (default 1e-4).
    pub settle_floor: f64,
    /// States whose settling is checked (default `[0, 2, 4]`: position, yaw, pitch).
    pub channels: Vec<usize>,
    /// Index of the pitch state (default 4).
    pub pitch_state: usize,
    /// Largest allowed `|pitch|`, degrees (default 1).
    pub pitch_limit_deg: f64,
    /// Largest allowed demanded `|u_j|` per input (default 0.5).
    pub torque_limit: f64,
    /// Saturate the actuators at `torque_limit` during the run (default false: run unsaturated
    /// and only check the demand).
    pub saturate: bool,
    /// Integrator (default Dormand–Prince 5(4) with default tolerances).
    pub integrator: IntegratorConfig,
}

impl Default for SimSpec {
    fn default() -> Self {
        SimSpec {
            x0: vec![0.1, 0.0, 0.05, 0.0, 0.01, 0.0],
            horizon: 10.0,
            output_step: 0.01,
            settle_time: 5.0,
            settle_band: 0.02,
            settle_floor: 1e-4,
            channels: vec![0, 2, 4],
            pitch_state: 4,
            pitch_limit_deg: 1.0,
            torque_limit: 0.5,
            saturate: false,
            integrator: IntegratorConfig::default(),
        }
    }
}

/// A field of a [`SimSpec`] out of range for the system it is applied to.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SpecError {
    /// A value is NaN, infinite or outside its allowed range (including an `output_step`
    /// longer than the horizon).
    #[error("sim spec `{field}` must be {expected}, found {value}")]
    OutOfRange {
        /// The field, e.g. `"horizon"` or `"settle_band"`.
        field: &'static str,
        /// What it must be, e.g. `"positive and finite"`.
        expected: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The run would store more than `MAX_OUTPUT_SAMPLES` (1e6) output samples or take more
    /// than `MAX_FIXED_STEPS` (1e8) RK4 steps.
    #[error("sim spec `{field}`: the simulation would need {needed:.3e} {what}, at most {max} are allowed")]
    TooLong {
        /// The field to enlarge: `"output_step"` or `"integrator.step"`.
        field: &'static str,
        /// What is counted: `"output samples"` or `"RK4 steps"`.
        what: &'static str,
        /// How many would be needed: `horizon / output_step` or `horizon / step`.
        needed: f64,
        /// The allowed maximum.
        max: u64,
    },
    /// `x0` does not have one entry per state.
    #[error("sim spec `x0` must have {expected} entries, found {found}")]
    InitialStateLength {
        /// The number of states of the system.
        expected: usize,
        /// The number of entries of `x0`.
        found: usize,
    },
    /// `channels` or `pitch_state` names a state the system does not have.
    #[error("sim spec `{field}` names state {index}, but the system has {n_states} states")]
    StateIndex {
        /// `"channels"` or `"pitch_state"`.
        field: &'static str,
        /// The state index given.
        index: usize,
        /// The number of states of the system.
        n_states: usize,
    },
    /// An invalid integrator setting.
    #[error("sim spec `integrator`: {0}")]
    Integrator(#[from] super::integrator::InvalidSetting),
}

/// One failed requirement.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[serde(tag = "violation", rename_all = "snake_case")]
pub enum SpecViolation {
    /// The run diverged or the integrator failed.
    #[error("run did not complete stably: {status:?}")]
    NotStable {
        /// How the run ended.
        status: super::simulate::RunStatus,
    },
    /// A checked channel was still outside its band at the last sample (or the run was not
    /// stable).
    #[error("state {state} never settled into ±{band}")]
    NeverSettled {
        /// Index of the state.
        state: usize,
        /// The settling band half-width, state units.
        band: f64,
    },
    /// A checked channel settled, but after `settle_time`.
    #[error("state {state} settled at {time:.3} s, later than {limit} s")]
    SettledLate {
        /// Index of the state.
        state: usize,
        /// Its settling time, s from t = 0.
        time: f64,
        /// The spec's `settle_time`, s.
        limit: f64,
    },
    /// The largest `|pitch|` sample exceeded `pitch_limit_deg`.
    #[error("|pitch| reached {peak_deg:.3}°, limit {limit_deg}°")]
    PitchExceeded {
        /// The largest `|pitch|` sample, degrees.
        peak_deg: f64,
        /// The spec's `pitch_limit_deg`, degrees.
        limit_deg: f64,
    },
    /// An input's largest demanded `|v_j|` (before saturation) exceeded `torque_limit`.
    #[error("input {input} demanded |u| = {peak:.4}, limit {limit}")]
    TorqueExceeded {
        /// Index of the input.
        input: usize,
        /// The largest demanded `|v_j|`, model input units.
        peak: f64,
        /// The spec's `torque_limit`, model input units.
        limit: f64,
    },
}

/// Most output samples one simulation may store (`horizon / output_step`): 1e6 samples of a
/// 6-state TWIP are 48 MB per run.
pub const MAX_OUTPUT_SAMPLES: u64 = 1_000_000;

/// Most fixed RK4 steps one simulation may take (`horizon / step`).
pub const MAX_FIXED_STEPS: u64 = 100_000_000;

fn positive(field: &'static str, value: f64) -> Result<(), SpecError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(SpecError::OutOfRange {
            field,
            expected: "positive and finite",
            value,
        })
    }
}

impl SimSpec {
    /// Checks the spec against a system with `n_states` states.
    pub fn validate(&self, n_states: usize) -> Result<(), SpecError> {
        if self.x0.len() != n_states {
            return Err(SpecError::InitialStateLength {
                expected: n_states,
                found: self.x0.len(),
            });
        }
        if let Some(&value) = self.x0.iter().find(|v| !v.is_finite()) {
            return Err(SpecError::OutOfRange {
                field: "x0",
                expected: "finite",
                value,
            });
        }
        positive("horizon", self.horizon)?;
        positive("output_step", self.output_step)?;
        positive("settle_time", self.settle_time)?;
        positive("settle_floor", self.settle_floor)?;
        positive("pitch_limit_deg", self.pitch_limit_deg)?;
        positive("torque_limit", self.torque_limit)?;
        if !(self.settle_band > 0.0 && self.settle_band < 1.0) {
            return Err(SpecError::OutOfRange {
                field: "settle_band",
                expected: "in (0, 1)",
                value: self.settle_band,
            });
        }
        if self.output_step > self.horizon {
            return Err(SpecError::OutOfRange {
                field: "output_step",
                expected: "at most the horizon",
                value: self.output_step,
            });
        }
        // Time and memory bounded by the spec: the output grid is stored, and RK4 takes fixed steps.
        let samples = self.horizon / self.output_step;
        if samples > MAX_OUTPUT_SAMPLES as f64 {
            return Err(SpecError::TooLong {
                field: "output_step",
                what: "output samples",
                needed: samples,
                max: MAX_OUTPUT_SAMPLES,
            });
        }
        if let super::integrator::IntegratorConfig::Rk4 { step } = self.integrator {
            let steps = self.horizon / step;
            if steps > MAX_FIXED_STEPS as f64 {
                return Err(SpecError::TooLong {
                    field: "integrator.step",
                    what: "RK4 steps",
                    needed: steps,
                    max: MAX_FIXED_STEPS,
                });
            }
        }
        let indices = self.channels.iter().map(|&i| ("channels", i));
        for (field, index) in indices.chain([("pitch_state", self.pitch_state)]) {
            if index >= n_states {
                return Err(SpecError::StateIndex {
                    field,
                    index,
                    n_states,
                });
            }
        }
        self.integrator.validate()?;
        Ok(())
    }

    /// The regulation scenario from `x0` (saturated at the torque limit when `saturate`).
    pub fn scenario(&self, n_inputs: usize) -> Scenario {
        let mut s = Scenario::regulation(self.x0.clone(), self.horizon, self.output_step);
        if self.saturate {
            s.input_limits = Some(vec![self.torque_limit; n_inputs]);
        }
        s
    }

    /// The settling-band settings of the spec.
    pub fn metric_settings(&self) -> MetricSettings {
        MetricSettings {
            band_fraction: self.settle_band,
            band_floor: self.settle_floor,
        }
    }

    /// Every requirement the run misses (empty = pass).
    pub fn check(&self, metrics: &RunMetrics) -> Vec<SpecViolation> {
        let mut out = Vec::new();
        if !metrics.stable {
            out.push(SpecViolation::NotStable {
                status: metrics.status.clone(),
            });
        }
        for &state in &self.channels {
            let Some(c) = metrics.channel(state) else {
                continue;
            };
            match c.settling_time {
                None => out.push(SpecViolation::NeverSettled {
                    state,
                    band: c.band,
                }),
                Some(time) if time > self.settle_time => out.push(SpecViolation::SettledLate {
                    state,
                    time,
                    limit: self.settle_time,
                }),
                Some(_) => {}
            }
        }
        if let Some(p) = metrics.channel(self.pitch_state) {
            let peak_deg = p.min.abs().max(p.max.abs()).to_degrees();
            if peak_deg.is_nan() || peak_deg > self.pitch_limit_deg {
                out.push(SpecViolation::PitchExceeded {
                    peak_deg,
                    limit_deg: self.pitch_limit_deg,
                });
            }
        }
        for input in &metrics.inputs {
            if input.peak_demand.is_nan() || input.peak_demand > self.torque_limit {
                out.push(SpecViolation::TorqueExceeded {
                    input: input.input,
                    peak: input.peak_demand,
                    limit: self.torque_limit,
                });
            }
        }
        out
    }
}
