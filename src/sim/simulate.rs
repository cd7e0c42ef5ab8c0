//! The simulation driver: integrates the closed loop segment by segment over the horizon,
//! records the output grid, and classifies the run (completed / diverged / integrator failure).

use super::closed_loop::ClosedLoop;
use super::dynamics::Dynamics;
use super::growth::tail_growth_rate;
use super::integrator::{IntegratorConfig, IntegratorError, InvalidSetting, Observe};
use super::scenario::{Disturbance, Scenario, ScenarioError};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Why a run was declared diverged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "cause", rename_all = "snake_case")]
pub enum DivergenceCause {
    /// `‖x − x_ref‖∞` passed the limit of the scenario's [`super::DivergenceTest`].
    NormLimit {
        /// `‖x − x_ref‖∞` at the sample that passed the limit, state units.
        norm: f64,
        /// The limit `norm_factor · scale` it passed.
        limit: f64,
    },
    /// The state became NaN or infinite.
    NonFinite,
    /// Still growing at the end: the tail's estimated growth rate (1/s).
    TailGrowth {
        /// The estimated growth rate, 1/s (above the scenario's `growth_rate_tolerance`).
        rate: f64,
    },
}

/// How a run ended. Failures are statuses, not errors.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum RunStatus {
    /// The run reached the horizon and passed the divergence test.
    Completed,
    /// The run was declared diverged (and, unless by tail growth, stopped there).
    Diverged {
        /// When: the sample or step time at which the state passed the limit or became
        /// non-finite, or the end time for [`DivergenceCause::TailGrowth`], s.
        time: f64,
        /// Why.
        divergence: DivergenceCause,
    },
    /// The integrator failed (step-size underflow or step budget exhausted); the run stopped.
    IntegratorFailed {
        /// The integrator's error.
        error: IntegratorError,
    },
}

impl RunStatus {
    /// True for a run that completed without divergence.
    pub fn is_stable(&self) -> bool {
        matches!(self, RunStatus::Completed)
    }
}

/// Bad input to [`simulate`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// The scenario does not fit the dynamics or has an out-of-range value.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// An invalid integrator setting.
    #[error(transparent)]
    Integrator(#[from] InvalidSetting),
    /// The gain `K` (in `u = −K x`) is not `n_inputs × n_states`.
    #[error("gain must be {expected_rows}x{expected_cols}, found {rows}x{cols}")]
    GainShape {
        /// The number of control inputs.
        expected_rows: usize,
        /// The number of states.
        expected_cols: usize,
        /// The number of rows found.
        rows: usize,
        /// The number of columns found.
        cols: usize,
    },
}

/// Samples of one run on the output grid (sample-major: sample `k` of an n-vector signal is
/// `signal[k*n .. (k+1)*n]`). At a switching time the sample is the left limit, except at t = 0
/// which is `x(0+)` (after any impulse).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Number of states n.
    pub n_states: usize,
    /// Number of control inputs nu.
    pub n_inputs: usize,
    /// Sample times, s, from 0 up to the horizon or the time the run stopped.
    pub times: Vec<f64>,
    /// States `x(t_k)`, n per sample.
    pub states: Vec<f64>,
    /// References `x_ref(t_k)`, n per sample.
    pub references: Vec<f64>,
    /// Applied inputs `u = sat(v)`.
    pub inputs: Vec<f64>,
    /// Demanded inputs `v` before saturation.
    pub demands: Vec<f64>,
    /// Per-input limits (∞ where unlimited).
    pub input_limits: Vec<f64>,
    /// How the run ended.
    pub status: RunStatus,
    /// Accepted integrator steps.
    pub steps: usize,
}

impl Trajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.times.len()
    }
    /// True when no sample was recorded.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }
    /// `x(t_k)`.
    pub fn state(&self, k: usize) -> &[f64] {
        &self.states[k * self.n_states..(k + 1) * self.n_states]
    }
    /// `x_ref(t_k)`.
    pub fn reference(&self, k: usize) -> &[f64] {
        &self.references[k * self.n_states..(k + 1) * self.n_states]
    }
    /// `u(t_k)`.
    pub fn input(&self, k: usize) -> &[f64] {
        &self.inputs[k * self.n_inputs..(k + 1) * self.n_inputs]
    }
    /// The time series of state `i`.
    pub fn state_series(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        self.states
            .iter()
            .skip(i)
            .step_by(self.n_states.max(1))
            .copied()
    }
    /// The time series of the tracking error `x_i − x_ref,i`.
    pub fn error_series(&self, i: usize) -> impl Iterator<Item = f64> + '_ {
        self.state_series(i)
            .zip(self.references.iter().skip(i).step_by(self.n_states.max(1)))
            .map(|(x, r)| x - r)
    }
    /// The time series of applied input `j`.
    pub fn input_series(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        self.inputs
            .iter()
            .skip(j)
            .step_by(self.n_inputs.max(1))
            .copied()
    }
    /// The time series of demanded input `j`.
    pub fn demand_series(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        self.demands
            .iter()
            .skip(j)
            .step_by(self.n_inputs.max(1))
            .copied()
    }
    /// The time the run reached (the horizon unless it stopped early).
    pub fn end_time(&self) -> f64 {
        self.times.last().copied().unwrap_or(0.0)
    }
}

fn error_inf_norm(x: &[f64], r: &[f64]) -> f64 {
    x.iter()
        .zip(r)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, |m, v| if v.is_nan() { v } else { m.max(v) })
}

/// Simulates `x' = f(t, x, sat(−K(x − x_ref) + u_ff), w)` over the scenario.
///
/// Cuts the horizon at every switching time, so each integrator call sees a smooth right-hand
/// side (up to saturation kinks); records the output grid; stops early at divergence. The run is
/// classified by [`super::DivergenceTest`].
pub fn simulate<D: Dynamics + ?Sized>(
    dynamics: &D,
    gain: &DMatrix<f64>,
    scenario: &Scenario,
    integrator: &IntegratorConfig,
) -> Result<Trajectory, SimError> {
    let (nx, nu, nw) = (
        dynamics.n_states(),
        dynamics.n_inputs(),
        dynamics.n_disturbances(),
    );
    scenario.validate(nx, nu, nw)?;
    if gain.nrows() != nu || gain.ncols() != nx {
        return Err(SimError::GainShape {
            expected_rows: nu,
            expected_cols: nx,
            rows: gain.nrows(),
            cols: gain.ncols(),
        });
    }
    let mut integrator = integrator.build(nx)?;
    let times = scenario.output_times();
    let mut segments = vec![0.0];
    segments.extend(scenario.breakpoints());
    segments.push(scenario.horizon);

    let mut x = scenario.x0.clone();
    let mut jump = vec![0.0; nx];
    for d in &scenario.disturbances {
        if let Disturbance::Impulse { w0 } = d {
            dynamics.impulse_jump(0.0, &x, w0, &mut jump);
            x.iter_mut().zip(&jump).for_each(|(xi, ji)| *xi += ji);
        }
    }

    let mut system = ClosedLoop::new(dynamics, gain, scenario);
    system.begin_segment(0.0);
    let samples = times.len();
    let mut traj = Trajectory {
        n_states: nx,
        n_inputs: nu,
        times: Vec::with_capacity(samples),
        states: Vec::with_capacity(samples * nx),
        references: Vec::with_capacity(samples * nx),
        inputs: Vec::with_capacity(samples * nu),
        demands: Vec::with_capacity(samples * nu),
        input_limits: system.limits().to_vec(),
        status: RunStatus::Completed,
        steps: 0,
    };

    // Records sample (t, x); returns the divergence it shows, if any.
    let record =
        |traj: &mut Trajectory, sys: &mut ClosedLoop<'_, D>, t: f64, x: &[f64], limit: f64| {
            let (r, v, u) = sys.control(t, x);
            traj.times.push(t);
            traj.states.extend_from_slice(x);
            traj.references.extend_from_slice(r);
            traj.demands.extend_from_slice(v);
            traj.inputs.extend_from_slice(u);
            let norm = error_inf_norm(x, r);
            if !norm.is_finite() {
                Some(DivergenceCause::NonFinite)
            } else if norm > limit {
                Some(DivergenceCause::NormLimit { norm, limit })
            } else {
                None
            }
        };

    let first = record(&mut traj, &mut system, 0.0, &x, f64::INFINITY);
    let scale = error_inf_norm(&x, traj.reference(0)).max(scenario.excitation_scale());
    let limit = scenario.divergence.norm_factor * scale.max(f64::MIN_POSITIVE);
    if let Some(cause) = first {
        traj.status = RunStatus::Diverged {
            time: 0.0,
            divergence: cause,
        };
        return Ok(traj);
    }

    let mut next = 1;
    for pair in segments.windows(2) {
        let (ta, tb) = (pair[0], pair[1]);
        system.begin_segment(ta);
        let count = times[next..].iter().take_while(|&&t| t <= tb).count();
        let outputs = &times[next..next + count];
        let mut divergence = None;
        let result =
            integrator.integrate(
                &mut system,
                ta,
                tb,
                &mut x,
                outputs,
                |sys, _, t, xs| match record(&mut traj, sys, t, xs, limit) {
                    Some(cause) => {
                        divergence = Some((t, cause));
                        Observe::Stop
                    }
                    None => Observe::Continue,
                },
            );
        next += count;
        traj.steps = integrator.steps_taken();
        match result {
            Err(IntegratorError::NonFiniteState { t }) => {
                traj.status = RunStatus::Diverged {
                    time: t,
                    divergence: DivergenceCause::NonFinite,
                };
                return Ok(traj);
            }
            Err(error) => {
                traj.status = RunStatus::IntegratorFailed { error };
                return Ok(traj);
            }
            Ok(_) => {}
        }
        if let Some((time, cause)) = divergence {
            traj.status = RunStatus::Diverged {
                time,
                divergence: cause,
            };
            return Ok(traj);
        }
    }

    if let (Some(tolerance), false) = (
        scenario.divergence.growth_rate_tolerance,
        scenario.has_noise(),
    ) {
        // The tail must lie after the last switch, where the loop is autonomous (affine).
        let last_switch = segments[segments.len() - 2];
        let tail_start = (0.5 * scenario.horizon).max(last_switch);
        if let Some(rate) = tail_growth_rate(&traj, tail_start) {
            if rate > tolerance {
                traj.status = RunStatus::Diverged {
                    time: traj.end_time(),
                    divergence: DivergenceCause::TailGrowth { rate },
                };
            }
        }
    }
    Ok(traj)
}
