//! Classical fixed-step Runge–Kutta of order 4.
//!
//! ```text
//!   k1 = f(t, x)            k2 = f(t + h/2, x + h/2 k1)
//!   k3 = f(t + h/2, x + h/2 k2)   k4 = f(t + h, x + h k3)
//!   x(t + h) ≈ x + h/6 (k1 + 2 k2 + 2 k3 + k4)       (local error O(h^5))
//! ```
//! Between consecutive output times (or segment ends) the interval is split into
//! `ceil(len / step)` equal steps, so every output time is hit exactly and the step never exceeds
//! the requested one.

use super::integrator::{axpy_stages, IntegratorError, Observe, OdeSystem, SegmentEnd};

/// Fixed-step RK4 with its stage workspace.
#[derive(Debug, Clone)]
pub struct Rk4 {
    step: f64,
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
    steps: usize,
}

impl Rk4 {
    /// `step` must be positive (checked by [`super::IntegratorConfig::validate`]).
    pub fn new(step: f64, dim: usize) -> Self {
        Rk4 {
            step,
            k1: vec![0.0; dim],
            k2: vec![0.0; dim],
            k3: vec![0.0; dim],
            k4: vec![0.0; dim],
            stage: vec![0.0; dim],
            steps: 0,
        }
    }

    /// Accepted steps so far.
    pub fn steps_taken(&self) -> usize {
        self.steps
    }

    /// One RK4 step of size `h` from `(t, x)`, in place.
    fn step_once<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64, x: &mut [f64]) {
        sys.rhs(t, x, &mut self.k1);
        axpy_stages(&mut self.stage, x, 0.5 * h, &[(1.0, &self.k1[..])]);
        sys.rhs(t + 0.5 * h, &self.stage, &mut self.k2);
        axpy_stages(&mut self.stage, x, 0.5 * h, &[(1.0, &self.k2[..])]);
        sys.rhs(t + 0.5 * h, &self.stage, &mut self.k3);
        axpy_stages(&mut self.stage, x, h, &[(1.0, &self.k3[..])]);
        sys.rhs(t + h, &self.stage, &mut self.k4);
        let h6 = h / 6.0;
        for (i, xi) in x.iter_mut().enumerate() {
            *xi += h6 * (self.k1[i] + 2.0 * self.k2[i] + 2.0 * self.k3[i] + self.k4[i]);
        }
        self.steps += 1;
    }

    /// Steps from `ta` to `tb` exactly, in `ceil((tb - ta) / step)` equal steps.
    fn advance<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        ta: f64,
        tb: f64,
        x: &mut [f64],
    ) -> Result<(), IntegratorError> {
        let len = tb - ta;
        if len <= 0.0 {
            return Ok(());
        }
        // The 1e-9 guard keeps an interval that is a whole multiple of the step (up to rounding)
        // from gaining an extra tiny step.
        let n = ((len / self.step) * (1.0 - 1e-9)).ceil().max(1.0) as usize;
        let h = len / n as f64;
        for j in 0..n {
            let t = ta + j as f64 * h;
            self.step_once(sys, t, h, x);
            if x.iter().any(|v| !v.is_finite()) {
                return Err(IntegratorError::NonFiniteState { t: t + h });
            }
        }
        Ok(())
    }

    /// See [`super::Integrator::integrate`].
    pub fn integrate<S, F>(
        &mut self,
        sys: &mut S,
        t0: f64,
        t1: f64,
        x: &mut [f64],
        outputs: &[f64],
        mut observe: F,
    ) -> Result<SegmentEnd, IntegratorError>
    where
        S: OdeSystem,
        F: FnMut(&mut S, usize, f64, &[f64]) -> Observe,
    {
        let mut t = t0;
        for (j, &t_out) in outputs.iter().enumerate() {
            self.advance(sys, t, t_out, x)?;
            t = t_out;
            if observe(sys, j, t_out, x) == Observe::Stop {
                return Ok(SegmentEnd::Stopped);
            }
        }
        self.advance(sys, t, t1, x)?;
        Ok(SegmentEnd::Reached)
    }
}
