//! The closed loop as an ODE: plant dynamics driven by saturated state feedback with references and
//! disturbances,
//! ```text
//!   v = −K (x − x_ref(t)) + u_ff,     u = sat(v),  sat(v)_i = clamp(v_i, −L_i, L_i),
//!   x' = f(t, x, u, w(t)).
//! ```
//! Exogenous signals are evaluated for the current smooth segment (set by
//! [`ClosedLoop::begin_segment`]), so a switch exactly at a segment boundary is unambiguous.

use super::dynamics::Dynamics;
use super::integrator::OdeSystem;
use super::noise::HeldNoise;
use super::scenario::{Disturbance, Reference, Scenario};
use nalgebra::DMatrix;

/// Plant + controller + exogenous signals, with scratch buffers (no allocation per evaluation).
pub struct ClosedLoop<'a, D: Dynamics + ?Sized> {
    dynamics: &'a D,
    gain: &'a DMatrix<f64>,
    references: &'a [Reference],
    feedforward: Vec<f64>,
    limits: Vec<f64>,
    disturbance_steps: Vec<(f64, &'a [f64])>,
    noise: Vec<HeldNoise>,
    segment_start: f64,
    w: Vec<f64>,
    x_ref: Vec<f64>,
    demand: Vec<f64>,
    u: Vec<f64>,
}

impl<'a, D: Dynamics + ?Sized> ClosedLoop<'a, D> {
    /// Assembles the loop; `scenario` and `gain` must already be checked against `dynamics`.
    pub fn new(dynamics: &'a D, gain: &'a DMatrix<f64>, scenario: &'a Scenario) -> Self {
        let (nx, nu, nw) = (
            dynamics.n_states(),
            dynamics.n_inputs(),
            dynamics.n_disturbances(),
        );
        let mut disturbance_steps = Vec::new();
        let mut noise = Vec::new();
        for d in &scenario.disturbances {
            match d {
                Disturbance::Step { at, w } => disturbance_steps.push((*at, w.as_slice())),
                Disturbance::Noise {
                    hold,
                    std_dev,
                    seed,
                } => noise.push(HeldNoise::new(*hold, std_dev, *seed, scenario.horizon)),
                Disturbance::Impulse { .. } => {}
            }
        }
        ClosedLoop {
            dynamics,
            gain,
            references: &scenario.references,
            feedforward: scenario
                .feedforward
                .clone()
                .unwrap_or_else(|| vec![0.0; nu]),
            limits: scenario
                .input_limits
                .clone()
                .unwrap_or_else(|| vec![f64::INFINITY; nu]),
            disturbance_steps,
            noise,
            segment_start: 0.0,
            w: vec![0.0; nw],
            x_ref: vec![0.0; nx],
            demand: vec![0.0; nu],
            u: vec![0.0; nu],
        }
    }

    /// Enters the smooth segment starting at `t`: fixes the held disturbance value there.
    pub fn begin_segment(&mut self, t: f64) {
        self.segment_start = t;
        self.w.fill(0.0);
        for (at, w) in &self.disturbance_steps {
            if *at <= t {
                for (wi, v) in self.w.iter_mut().zip(w.iter()) {
                    *wi += v;
                }
            }
        }
        for n in &self.noise {
            n.add_at(t, &mut self.w);
        }
    }

    /// Updates `x_ref(t)`, `v` and `u = sat(v)` in the scratch buffers.
    fn evaluate_control(&mut self, t: f64, x: &[f64]) {
        self.x_ref.fill(0.0);
        for r in self.references {
            self.x_ref[r.state] += r.value(t, self.segment_start);
        }
        let k = self.gain;
        let rows = k.nrows();
        self.demand.copy_from_slice(&self.feedforward);
        for (j, col) in k.as_slice().chunks_exact(rows.max(1)).enumerate() {
            let ej = x[j] - self.x_ref[j];
            if ej != 0.0 {
                for (vi, kij) in self.demand.iter_mut().zip(col) {
                    *vi -= kij * ej;
                }
            }
        }
        for ((ui, vi), li) in self.u.iter_mut().zip(&self.demand).zip(&self.limits) {
            *ui = vi.clamp(-li, *li);
        }
    }

    /// The reference, demanded input `v` and applied input `u` at `(t, x)` on this segment.
    pub fn control(&mut self, t: f64, x: &[f64]) -> (&[f64], &[f64], &[f64]) {
        self.evaluate_control(t, x);
        (&self.x_ref, &self.demand, &self.u)
    }

    /// The per-input limits (∞ where unlimited).
    pub fn limits(&self) -> &[f64] {
        &self.limits
    }
}

impl<D: Dynamics + ?Sized> OdeSystem for ClosedLoop<'_, D> {
    fn dim(&self) -> usize {
        self.dynamics.n_states()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.evaluate_control(t, x);
        self.dynamics.derivative(t, x, &self.u, &self.w, dx);
    }
}
