//! Adaptive Dormand–Prince 5(4) (DOPRI5) with Hairer's error control, FSAL and dense output.
//!
//! Seven stages `k1..k7` (the last is `f` at the new point, reused as the next `k1`: FSAL). The
//! 5th-order solution advances; the embedded 4th-order one gives the error estimate
//! ```text
//!   err = sqrt( (1/n) Σ_i ( h Σ_j e_j k_j,i  /  (atol + rtol · max(|x_i|, |x_new,i|)) )^2 )
//! ```
//! and the step is accepted when `err ≤ 1`. New step (Hairer & Wanner, *Solving ODEs I*, §II.4,
//! with Lund stabilisation β):
//! ```text
//!   h_new = h · clamp( safety · err^-(1/5 - 0.75 β) · err_prev^β,  min_factor, max_factor )
//! ```
//! (no increase right after a rejection). Output times inside an accepted step are filled by the
//! method's 4th-order continuous extension (Hairer's `CONTD5`, coefficients `d1..d7`), so the
//! adaptive steps are never shortened to the output grid.

use super::integrator::{
    axpy_stages, positive, IntegratorError, InvalidSetting, Observe, OdeSystem, SegmentEnd,
};
use serde::{Deserialize, Serialize};

/// Error-control settings; the defaults are Hairer's `DOPRI5` defaults except the tolerances,
/// which are tightened so that linear runs match the matrix exponential to ~1e-8.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Tolerances {
    /// Relative tolerance (default 1e-9).
    pub rtol: f64,
    /// Absolute tolerance (default 1e-11).
    pub atol: f64,
    /// Safety factor on the optimal step (default 0.9).
    pub safety: f64,
    /// Smallest step ratio h_new / h (default 0.2).
    pub min_factor: f64,
    /// Largest step ratio h_new / h (default 10).
    pub max_factor: f64,
    /// Lund stabilisation exponent β (default 0.04).
    pub beta: f64,
    /// Largest step (default: unbounded).
    pub max_step: Option<f64>,
    /// Step budget per run (default 1,000,000).
    pub max_steps: usize,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-9,
            atol: 1e-11,
            safety: 0.9,
            min_factor: 0.2,
            max_factor: 10.0,
            beta: 0.04,
            max_step: None,
            max_steps: 1_000_000,
        }
    }
}

impl Tolerances {
    /// Checks that every setting is in range.
    pub fn validate(&self) -> Result<(), InvalidSetting> {
        positive("rtol", self.rtol)?;
        positive("atol", self.atol)?;
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return Err(InvalidSetting {
                name: "safety",
                expected: "in (0, 1)",
                value: self.safety,
            });
        }
        if !(self.min_factor > 0.0 && self.min_factor < 1.0) {
            return Err(InvalidSetting {
                name: "min_factor",
                expected: "in (0, 1)",
                value: self.min_factor,
            });
        }
        if !(self.max_factor > 1.0 && self.max_factor.is_finite()) {
            return Err(InvalidSetting {
                name: "max_factor",
                expected: "finite and > 1",
                value: self.max_factor,
            });
        }
        if !(0.0..0.2).contains(&self.beta) {
            return Err(InvalidSetting {
                name: "beta",
                expected: "in [0, 0.2)",
                value: self.beta,
            });
        }
        if let Some(h) = self.max_step {
            positive("max_step", h)?;
        }
        if self.max_steps == 0 {
            return Err(InvalidSetting {
                name: "max_steps",
                expected: "at least 1",
                value: 0.0,
            });
        }
        Ok(())
    }
}

// Butcher tableau of Dormand & Prince (1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error coefficients: 5th-order weights minus 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's DOPRI5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The DOPRI5 integrator with its workspace and step-size memory.
#[derive(Debug, Clone)]
pub struct DormandPrince {
    tol: Tolerances,
    k: [Vec<f64>; 7],
    stage: Vec<f64>,
    x_new: Vec<f64>,
    dense: [Vec<f64>; 5],
    out: Vec<f64>,
    h_next: Option<f64>,
    err_prev: f64,
    steps: usize,
    rejected: usize,
}

impl DormandPrince {
    /// Settings must be valid (see [`Tolerances::validate`]).
    pub fn new(tol: Tolerances, dim: usize) -> Self {
        let v = || vec![0.0; dim];
        DormandPrince {
            tol,
            k: [v(), v(), v(), v(), v(), v(), v()],
            stage: v(),
            x_new: v(),
            dense: [v(), v(), v(), v(), v()],
            out: v(),
            h_next: None,
            err_prev: 1e-4,
            steps: 0,
            rejected: 0,
        }
    }

    /// Forgets the step-size history.
    pub fn reset(&mut self) {
        self.h_next = None;
        self.err_prev = 1e-4;
        self.steps = 0;
        self.rejected = 0;
    }

    /// Accepted steps so far.
    pub fn steps_taken(&self) -> usize {
        self.steps
    }

    /// Rejected steps so far.
    pub fn steps_rejected(&self) -> usize {
        self.rejected
    }

    /// Hairer's starting step (`HINIT`): `h0 = 0.01 ‖x‖/‖f‖`, then
    /// `h = min(100 h0, (0.01 / max(‖f'‖, ‖f‖))^(1/5))` with `‖f'‖` from one Euler step.
    /// Expects `k[0] = f(t, x)`; uses `k[1]` and `stage` as scratch.
    fn initial_step<S: OdeSystem>(&mut self, sys: &mut S, t: f64, x: &[f64], h_max: f64) -> f64 {
        let (mut dnf, mut dny) = (0.0, 0.0);
        for (xi, fi) in x.iter().zip(&self.k[0]) {
            let sk = self.tol.atol + self.tol.rtol * xi.abs();
            dnf += (fi / sk).powi(2);
            dny += (xi / sk).powi(2);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(h_max);
        axpy_stages(&mut self.stage, x, h, &[(1.0, &self.k[0][..])]);
        let (head, tail) = self.k.split_at_mut(1);
        sys.rhs(t + h, &self.stage, &mut tail[0]);
        let mut der2 = 0.0;
        for i in 0..x.len() {
            let sk = self.tol.atol + self.tol.rtol * x[i].abs();
            der2 += ((tail[0][i] - head[0][i]) / sk).powi(2);
        }
        let der2 = der2.sqrt() / h;
        let der12 = der2.max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(0.2)
        };
        (100.0 * h).min(h1).min(h_max)
    }

    /// Computes stages 2..7 and the 5th-order solution for step `h` from `(t, x)` with
    /// `k[0] = f(t, x)`; returns the scaled error norm.
    fn try_step<S: OdeSystem>(&mut self, sys: &mut S, t: f64, x: &[f64], h: f64) -> f64 {
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        axpy_stages(&mut self.stage, x, h, &[(A21, &k1[..])]);
        sys.rhs(t + C2 * h, &self.stage, k2);
        axpy_stages(&mut self.stage, x, h, &[(A31, &k1[..]), (A32, &k2[..])]);
        sys.rhs(t + C3 * h, &self.stage, k3);
        axpy_stages(
            &mut self.stage,
            x,
            h,
            &[(A41, &k1[..]), (A42, &k2[..]), (A43, &k3[..])],
        );
        sys.rhs(t + C4 * h, &self.stage, k4);
        axpy_stages(
            &mut self.stage,
            x,
            h,
            &[
                (A51, &k1[..]),
                (A52, &k2[..]),
                (A53, &k3[..]),
                (A54, &k4[..]),
            ],
        );
        sys.rhs(t + C5 * h, &self.stage, k5);
        axpy_stages(
            &mut self.stage,
            x,
            h,
            &[
                (A61, &k1[..]),
                (A62, &k2[..]),
                (A63, &k3[..]),
                (A64, &k4[..]),
                (A65, &k5[..]),
            ],
        );
        sys.rhs(t + h, &self.stage, k6);
        axpy_stages(
            &mut self.x_new,
            x,
            h,
            &[
                (A71, &k1[..]),
                (A73, &k3[..]),
                (A74, &k4[..]),
                (A75, &k5[..]),
                (A76, &k6[..]),
            ],
        );
        sys.rhs(t + h, &self.x_new, k7);
        let mut sum = 0.0;
        for i in 0..x.len() {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = self.tol.atol + self.tol.rtol * x[i].abs().max(self.x_new[i].abs());
            sum += (e / sk).powi(2);
        }
        (sum / x.len().max(1) as f64).sqrt()
    }

    /// Coefficients of the continuous extension over the accepted step `(t, x) → (t + h, x_new)`.
    fn prepare_dense(&mut self, x: &[f64], h: f64) {
        let [k1, _, k3, k4, k5, k6, k7] = &self.k;
        let [r1, r2, r3, r4, r5] = &mut self.dense;
        for i in 0..x.len() {
            let diff = self.x_new[i] - x[i];
            let bspl = h * k1[i] - diff;
            r1[i] = x[i];
            r2[i] = diff;
            r3[i] = bspl;
            r4[i] = diff - h * k7[i] - bspl;
            r5[i] =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
        }
    }

    /// `x(t + θ h) = r1 + θ (r2 + (1-θ) (r3 + θ (r4 + (1-θ) r5)))` into `self.out`.
    fn dense_at(&mut self, theta: f64) {
        let th1 = 1.0 - theta;
        let [r1, r2, r3, r4, r5] = &self.dense;
        for (i, o) in self.out.iter_mut().enumerate() {
            *o = r1[i] + theta * (r2[i] + th1 * (r3[i] + theta * (r4[i] + th1 * r5[i])));
        }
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
        let span = t1 - t0;
        if span <= 0.0 {
            return Ok(SegmentEnd::Reached);
        }
        let h_max = self.tol.max_step.unwrap_or(f64::INFINITY).min(span);
        // The right-hand side may jump at a segment start: FSAL restarts here.
        sys.rhs(t0, x, &mut self.k[0]);
        let mut h = match self.h_next {
            Some(h) => h.min(h_max),
            None => self.initial_step(sys, t0, x, h_max),
        };
        let mut t = t0;
        let mut next_out = 0;
        let mut just_rejected = false;
        let expo = 0.2 - 0.75 * self.tol.beta;
        while t < t1 {
            if 0.1 * h <= t.abs().max(span) * f64::EPSILON {
                return Err(IntegratorError::StepSizeUnderflow { t, h });
            }
            if self.steps + self.rejected >= self.tol.max_steps {
                return Err(IntegratorError::TooManySteps {
                    t,
                    max_steps: self.tol.max_steps,
                });
            }
            // Land on t1 exactly; absorb a remainder smaller than 1e-10 of the span.
            let unclipped = h;
            let last = t + h >= t1 - 1e-10 * span;
            if last {
                h = t1 - t;
            }
            let err = self.try_step(sys, t, x, h);
            if err.is_finite() && err <= 1.0 {
                let factor = (self.tol.safety
                    * err.max(1e-16).powf(-expo)
                    * self.err_prev.powf(self.tol.beta))
                .clamp(self.tol.min_factor, self.tol.max_factor);
                let factor = if just_rejected {
                    factor.min(1.0)
                } else {
                    factor
                };
                self.err_prev = err.max(1e-4);
                let t_new = if last { t1 } else { t + h };
                let mut dense_ready = false;
                while next_out < outputs.len() && outputs[next_out] <= t_new {
                    let t_out = outputs[next_out];
                    let stop = if t_out == t_new {
                        observe(sys, next_out, t_out, &self.x_new)
                    } else {
                        if !dense_ready {
                            self.prepare_dense(x, h);
                            dense_ready = true;
                        }
                        self.dense_at((t_out - t) / h);
                        observe(sys, next_out, t_out, &self.out)
                    };
                    next_out += 1;
                    if stop == Observe::Stop {
                        x.copy_from_slice(&self.x_new);
                        return Ok(SegmentEnd::Stopped);
                    }
                }
                x.copy_from_slice(&self.x_new);
                if x.iter().any(|v| !v.is_finite()) {
                    return Err(IntegratorError::NonFiniteState { t: t_new });
                }
                self.k.swap(0, 6);
                self.steps += 1;
                t = t_new;
                // After a clipped last step keep the unclipped proposal for the next segment.
                let base = if last { unclipped.max(h) } else { h };
                h = (base * factor).min(h_max);
                self.h_next = Some(h);
                just_rejected = false;
            } else {
                self.rejected += 1;
                let factor = if err.is_finite() {
                    (self.tol.safety * err.powf(-expo)).clamp(self.tol.min_factor, 1.0)
                } else {
                    self.tol.min_factor
                };
                h *= factor;
                just_rejected = true;
            }
        }
        Ok(SegmentEnd::Reached)
    }
}
