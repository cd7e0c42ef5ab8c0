//! Time integration of `x' = f(t, x)` over one smooth segment, reporting the state at a list of
//! output times.
//!
//! Why our own integrators rather than a crate: the two methods we need (classical RK4 and
//! Dormand–Prince 5(4) with Hairer's step control and 4th-order dense output) are ~250 lines,
//! have no dependencies, run allocation-free after construction (all stage vectors live in a
//! workspace sized once per run), and give exactly the interface the simulator needs: integrate a
//! segment on which the right-hand side is smooth (the driver cuts the horizon at every reference
//! step, disturbance switch and noise hold boundary) and emit the state at a fixed output grid,
//! by landing on it (RK4) or by dense output between adaptive steps (DP5).

use super::dormand_prince::{DormandPrince, Tolerances};
use super::rk4::Rk4;
use serde::{Deserialize, Serialize};

/// A first-order system `x' = f(t, x)`. `rhs` takes `&mut self` so that implementations can keep
/// scratch buffers (no allocation per evaluation).
pub trait OdeSystem {
    /// The state dimension n.
    fn dim(&self) -> usize;
    /// Writes `f(t, x)` into `dx` (both of length n).
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
}

/// What an observer of output samples asks the integrator to do next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observe {
    /// Keep integrating.
    Continue,
    /// Stop at this sample; the segment ends with [`SegmentEnd::Stopped`].
    Stop,
}

/// How a segment ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SegmentEnd {
    /// The segment end `t1` was reached; the state holds `x(t1)`.
    Reached,
    /// The observer asked to stop at an output sample.
    Stopped,
}

/// A numerical failure of an integrator (a status of the run, never a panic).
#[derive(Debug, Clone, PartialEq, thiserror::Error, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum IntegratorError {
    /// Dormand–Prince: the step size fell to rounding level, `0.1 h ≤ ε · max(|t|, segment
    /// length)` with ε the machine epsilon.
    #[error("step size underflow at t = {t}: h = {h:e}")]
    StepSizeUnderflow {
        /// Time reached, s.
        t: f64,
        /// The step size that underflowed, s.
        h: f64,
    },
    /// A step produced a NaN or infinite state (either integrator). The simulator reports it
    /// as a divergence, not as an integrator failure.
    #[error("non-finite state at t = {t}")]
    NonFiniteState {
        /// End time of the step that produced it, s.
        t: f64,
    },
    /// Dormand–Prince: accepted plus rejected steps reached the budget
    /// [`Tolerances::max_steps`] before the segment end.
    #[error("more than {max_steps} steps before t = {t}")]
    TooManySteps {
        /// Time reached when the budget ran out, s.
        t: f64,
        /// The step budget.
        max_steps: usize,
    },
}

/// An invalid integrator setting (user input).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("integrator setting `{name}` must be {expected}, found {value}")]
pub struct InvalidSetting {
    /// The setting, e.g. `"step"` (RK4) or `"rtol"`, `"max_steps"` (a [`Tolerances`] field).
    pub name: &'static str,
    /// What it must be, e.g. `"positive and finite"`.
    pub expected: &'static str,
    /// The rejected value (`0` for `max_steps = 0`).
    pub value: f64,
}

/// Which integrator to run, with its settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum IntegratorConfig {
    /// Classical fixed-step Runge–Kutta of order 4; the step is shortened so that every output
    /// time and segment end is hit exactly.
    Rk4 {
        /// The largest step, s (positive and finite).
        step: f64,
    },
    /// Adaptive Dormand–Prince 5(4) with error control and dense output.
    DormandPrince(Tolerances),
}

impl Default for IntegratorConfig {
    fn default() -> Self {
        IntegratorConfig::DormandPrince(Tolerances::default())
    }
}

impl IntegratorConfig {
    /// Checks the settings (positive, finite, consistent).
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        match self {
            IntegratorConfig::Rk4 { step } => positive("step", *step),
            IntegratorConfig::DormandPrince(tol) => tol.validate(),
        }
    }

    /// Builds the integrator with its workspace for systems of dimension `dim`.
    pub fn build(&self, dim: usize) -> Result<Integrator, InvalidSetting> {
        self.validate()?;
        Ok(match self {
            IntegratorConfig::Rk4 { step } => Integrator::Rk4(Rk4::new(*step, dim)),
            IntegratorConfig::DormandPrince(tol) => {
                Integrator::DormandPrince(Box::new(DormandPrince::new(*tol, dim)))
            }
        })
    }
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<(), InvalidSetting> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(InvalidSetting {
            name,
            expected: "positive and finite",
            value,
        })
    }
}

/// A ready-to-run integrator with its workspace.
#[derive(Debug, Clone)]
pub enum Integrator {
    /// Fixed-step RK4 (from [`IntegratorConfig::Rk4`]).
    Rk4(Rk4),
    /// Adaptive Dormand–Prince 5(4) (from [`IntegratorConfig::DormandPrince`]), boxed.
    DormandPrince(Box<DormandPrince>),
}

impl Integrator {
    /// Integrates `x` from `t0` to `t1` (on which `sys` must be smooth), calling
    /// `observe(sys, j, outputs[j], x(outputs[j]))` for each output time in order.
    /// `outputs` must be sorted and lie in `(t0, t1]`.
    pub fn integrate<S, F>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        x: &mut [f64],
        outputs: &[f64],
        observe: F,
    ) -> Result<SegmentEnd, IntegratorError>
    where
        S: OdeSystem,
        F: FnMut(&mut S, usize, f64, &[f64]) -> Observe,
    {
        match self {
            Integrator::Rk4(m) => m.integrate(sys, t0, t1, x, outputs, observe),
            Integrator::DormandPrince(m) => m.integrate(sys, t0, t1, x, outputs, observe),
        }
    }

    /// Forgets step-size history (call before an unrelated run).
    pub fn reset(&mut self) {
        if let Integrator::DormandPrince(m) = self {
            m.reset();
        }
    }

    /// Accepted steps since construction or the last reset.
    pub fn steps_taken(&self) -> usize {
        match self {
            Integrator::Rk4(m) => m.steps_taken(),
            Integrator::DormandPrince(m) => m.steps_taken(),
        }
    }
}

/// `y = x + h Σ c_j k_j` over the given stages, allocation-free.
#[inline]
pub(crate) fn axpy_stages(y: &mut [f64], x: &[f64], h: f64, stages: &[(f64, &[f64])]) {
    for (i, yi) in y.iter_mut().enumerate() {
        let mut s = 0.0;
        for (c, k) in stages {
            s += c * k[i];
        }
        *yi = x[i] + h * s;
    }
}
