//! What one closed-loop run does: initial state, horizon, output grid, references, disturbances,
//! actuator limits and the divergence test.
//!
//! Every exogenous signal is piecewise smooth and right-continuous; its switching times are the
//! [`Scenario::breakpoints`] at which the integrator restarts.

use serde::{Deserialize, Serialize};

/// Shape of a reference on one state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ReferenceShape {
    /// `r(t) = value` for `t ≥ at`, else 0.
    Step {
        /// Switching time, s (finite, ≥ 0).
        at: f64,
        /// Step height, in the units of the state.
        value: f64,
    },
    /// `r(t) = rate · (t − start)` for `t ≥ start`, else 0.
    Ramp {
        /// Start time, s (finite, ≥ 0).
        start: f64,
        /// Slope, state units per second.
        rate: f64,
    },
}

/// A reference added to `x_ref[state]`; several on one state add up.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// Index of the state the reference is added to.
    pub state: usize,
    /// The reference signal.
    #[serde(flatten)]
    pub shape: ReferenceShape,
}

impl Reference {
    /// `r(t)` on a segment that started at `segment_start`: a switch at exactly the segment start
    /// is on, one later is off (right-continuity).
    pub fn value(&self, t: f64, segment_start: f64) -> f64 {
        match self.shape {
            ReferenceShape::Step { at, value } if at <= segment_start => value,
            ReferenceShape::Ramp { start, rate } if start <= segment_start => rate * (t - start),
            _ => 0.0,
        }
    }

    fn switch_time(&self) -> f64 {
        match self.shape {
            ReferenceShape::Step { at, .. } => at,
            ReferenceShape::Ramp { start, .. } => start,
        }
    }
}

/// A disturbance entering through `B1` (or the dynamics' disturbance input).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Disturbance {
    /// `w = w0 δ(t)`: the initial state jumps by the dynamics' impulse response (`B1 w0`).
    Impulse {
        /// Impulse weights, one per disturbance input.
        w0: Vec<f64>,
    },
    /// `w(t) = w` for `t ≥ at`.
    Step {
        /// Switching time, s (finite, ≥ 0).
        at: f64,
        /// Step value, one per disturbance input.
        w: Vec<f64>,
    },
    /// Zero-order-hold Gaussian noise: `w(t) = σ ∘ n_j` for `t ∈ [j·hold, (j+1)·hold)`, `n_j`
    /// independent standard normal vectors from a ChaCha8 stream seeded with `seed`
    /// (band-limited to roughly `1/(2 hold)` Hz).
    Noise {
        /// Hold time of each sample, s (positive).
        hold: f64,
        /// Standard deviation σ, one per disturbance input (≥ 0).
        std_dev: Vec<f64>,
        /// Seed of the ChaCha8 stream.
        seed: u64,
    },
}

/// When a run is declared diverged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DivergenceTest {
    /// Stop early when `‖x − x_ref‖∞ > norm_factor · scale`, where `scale` is the largest of
    /// `‖x(0+) − x_ref(0)‖∞`, the reference step sizes and the disturbance amplitudes
    /// (default 1e4). A non-finite state always counts as diverged.
    pub norm_factor: f64,
    /// Catch growth that stays below the norm limit: the run is diverged when the growth rate
    /// of its tail (samples from `max(T/2, last switching time)` on), estimated by exact DMD of the increments
    /// ([`super::tail_growth_rate`]), exceeds this many 1/s (default 1e-5). For a linear loop
    /// with constant inputs that rate is the largest `Re λ(A − B2 K)` among the excited modes.
    /// Skipped for runs with noise; `None` disables it.
    pub growth_rate_tolerance: Option<f64>,
}

impl Default for DivergenceTest {
    fn default() -> Self {
        DivergenceTest {
            norm_factor: 1e4,
            growth_rate_tolerance: Some(1e-5),
        }
    }
}

/// One closed-loop run: `u = sat(−K (x − x_ref(t)) + u_ff)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Initial state x(0−) (before any impulse).
    pub x0: Vec<f64>,
    /// Final time T > 0.
    pub horizon: f64,
    /// Output grid step: samples at `0, dt, 2 dt, …, T` (the last one may be shorter).
    pub output_step: f64,
    /// References making up `x_ref(t)` (default none: regulation to 0).
    #[serde(default)]
    pub references: Vec<Reference>,
    /// Disturbances making up `w(t)`; simultaneous steps and noise add up (default none).
    #[serde(default)]
    pub disturbances: Vec<Disturbance>,
    /// Constant feedforward `u_ff` (one per input); `None` means zero.
    #[serde(default)]
    pub feedforward: Option<Vec<f64>>,
    /// Symmetric actuator limits `|u_i| ≤ limit_i` (one per input); `None` means unsaturated.
    #[serde(default)]
    pub input_limits: Option<Vec<f64>>,
    /// When the run is declared diverged (default [`DivergenceTest::default`]).
    #[serde(default)]
    pub divergence: DivergenceTest,
}

/// An inconsistent or out-of-range scenario (user input).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A vector field (`x0`, `feedforward`, `input_limits` or a disturbance vector) does not
    /// match the system's number of states, inputs or disturbances.
    #[error("scenario field `{field}` must have length {expected}, found {found}")]
    WrongLength {
        /// The field, e.g. `"x0"` or `"disturbances.w0"`.
        field: &'static str,
        /// The length it must have.
        expected: usize,
        /// The length found.
        found: usize,
    },
    /// A value is NaN, infinite or outside its allowed range.
    #[error("scenario field `{field}` must be {expected}, found {value}")]
    OutOfRange {
        /// The field, e.g. `"horizon"` or `"divergence.norm_factor"`.
        field: &'static str,
        /// What it must be, e.g. `"positive and finite"`.
        expected: &'static str,
        /// The first offending value.
        value: f64,
    },
    /// A reference names a state the system does not have.
    #[error("scenario field `{field}` names state {index}, but the system has {n_states} states")]
    StateIndex {
        /// The field (`"references.state"`).
        field: &'static str,
        /// The state index given.
        index: usize,
        /// The number of states of the system.
        n_states: usize,
    },
}

fn finite_all(field: &'static str, v: &[f64]) -> Result<(), ScenarioError> {
    match v.iter().find(|x| !x.is_finite()) {
        Some(&value) => Err(ScenarioError::OutOfRange {
            field,
            expected: "finite",
            value,
        }),
        None => Ok(()),
    }
}

fn length(field: &'static str, v: &[f64], expected: usize) -> Result<(), ScenarioError> {
    if v.len() == expected {
        finite_all(field, v)
    } else {
        Err(ScenarioError::WrongLength {
            field,
            expected,
            found: v.len(),
        })
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::OutOfRange {
            field,
            expected: "positive and finite",
            value,
        })
    }
}

fn time_in_horizon(field: &'static str, value: f64) -> Result<(), ScenarioError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(ScenarioError::OutOfRange {
            field,
            expected: "a finite time ≥ 0",
            value,
        })
    }
}

impl Scenario {
    /// A regulation run from `x0` over `[0, horizon]` sampled every `output_step`.
    pub fn regulation(x0: Vec<f64>, horizon: f64, output_step: f64) -> Self {
        Scenario {
            x0,
            horizon,
            output_step,
            references: Vec::new(),
            disturbances: Vec::new(),
            feedforward: None,
            input_limits: None,
            divergence: DivergenceTest::default(),
        }
    }

    /// Checks the scenario against a system with the given dimensions.
    pub fn validate(
        &self,
        n_states: usize,
        n_inputs: usize,
        n_disturbances: usize,
    ) -> Result<(), ScenarioError> {
        length("x0", &self.x0, n_states)?;
        positive("horizon", self.horizon)?;
        positive("output_step", self.output_step)?;
        for r in &self.references {
            if r.state >= n_states {
                return Err(ScenarioError::StateIndex {
                    field: "references.state",
                    index: r.state,
                    n_states,
                });
            }
            time_in_horizon("references.at/start", r.switch_time())?;
            match r.shape {
                ReferenceShape::Step { value, .. } => finite_all("references.value", &[value])?,
                ReferenceShape::Ramp { rate, .. } => finite_all("references.rate", &[rate])?,
            }
        }
        for d in &self.disturbances {
            match d {
                Disturbance::Impulse { w0 } => length("disturbances.w0", w0, n_disturbances)?,
                Disturbance::Step { at, w } => {
                    time_in_horizon("disturbances.at", *at)?;
                    length("disturbances.w", w, n_disturbances)?;
                }
                Disturbance::Noise { hold, std_dev, .. } => {
                    positive("disturbances.hold", *hold)?;
                    length("disturbances.std_dev", std_dev, n_disturbances)?;
                    if let Some(&value) = std_dev.iter().find(|s| **s < 0.0) {
                        return Err(ScenarioError::OutOfRange {
                            field: "disturbances.std_dev",
                            expected: "≥ 0",
                            value,
                        });
                    }
                }
            }
        }
        if let Some(ff) = &self.feedforward {
            length("feedforward", ff, n_inputs)?;
        }
        if let Some(limits) = &self.input_limits {
            if limits.len() != n_inputs {
                return Err(ScenarioError::WrongLength {
                    field: "input_limits",
                    expected: n_inputs,
                    found: limits.len(),
                });
            }
            for &l in limits {
                if l.is_nan() || l <= 0.0 {
                    return Err(ScenarioError::OutOfRange {
                        field: "input_limits",
                        expected: "positive (may be infinite)",
                        value: l,
                    });
                }
            }
        }
        positive("divergence.norm_factor", self.divergence.norm_factor)?;
        if let Some(r) = self.divergence.growth_rate_tolerance {
            if !(r.is_finite() && r >= 0.0) {
                return Err(ScenarioError::OutOfRange {
                    field: "divergence.growth_rate_tolerance",
                    expected: "finite and ≥ 0",
                    value: r,
                });
            }
        }
        Ok(())
    }

    /// The output grid `0, dt, …, T` (T always included; a final gap below 1e-9 dt is merged).
    pub fn output_times(&self) -> Vec<f64> {
        let n = (self.horizon / self.output_step * (1.0 - 1e-9)).ceil() as usize;
        let mut times: Vec<f64> = (0..n).map(|k| k as f64 * self.output_step).collect();
        times.push(self.horizon);
        times
    }

    /// Sorted, distinct switching times in `(0, T)`: reference switches, disturbance steps and
    /// noise hold boundaries.
    pub fn breakpoints(&self) -> Vec<f64> {
        let mut b: Vec<f64> = self.references.iter().map(Reference::switch_time).collect();
        for d in &self.disturbances {
            match d {
                Disturbance::Step { at, .. } => b.push(*at),
                Disturbance::Noise { hold, .. } => {
                    let n = (self.horizon / hold).ceil() as usize;
                    b.extend((1..n).map(|j| j as f64 * hold));
                }
                Disturbance::Impulse { .. } => {}
            }
        }
        b.retain(|&t| t > 0.0 && t < self.horizon);
        b.sort_by(f64::total_cmp);
        b.dedup();
        b
    }

    /// True when some disturbance is noise.
    pub fn has_noise(&self) -> bool {
        self.disturbances
            .iter()
            .any(|d| matches!(d, Disturbance::Noise { .. }))
    }

    /// Largest magnitude of any commanded change (reference steps and rates, disturbance
    /// amplitudes): the scale below which a deviation is "small".
    pub fn excitation_scale(&self) -> f64 {
        let refs = self.references.iter().map(|r| match r.shape {
            ReferenceShape::Step { value, .. } => value.abs(),
            ReferenceShape::Ramp { rate, .. } => rate.abs(),
        });
        let dist = self.disturbances.iter().flat_map(|d| match d {
            Disturbance::Impulse { w0 } => w0.clone(),
            Disturbance::Step { w, .. } => w.clone(),
            Disturbance::Noise { std_dev, .. } => std_dev.clone(),
        });
        refs.chain(dist.map(f64::abs)).fold(0.0, f64::max)
    }
}
