//! The nonlinear TWIP as [`Dynamics`] for the simulator: an adapter over
//! [`TwipNonlinear::derivative`] with the disturbance entering through the plant's `B1`,
//! ```text
//!   x' = f_TWIP(x, u) + B1 w.
//! ```
//! An evaluation the model rejects (non-finite state, singular mass matrix) writes NaN into `dx`,
//! which the integrator reports as a non-finite state and the simulator classifies as diverged.

use crate::sim::Dynamics;
use crate::twip::TwipNonlinear;
use nalgebra::DMatrix;

/// The nonlinear TWIP at one box point with a disturbance map `B1` (6 × nw).
#[derive(Debug, Clone)]
pub struct TwipDynamics {
    /// The nonlinear TWIP equations of motion at the box point.
    pub model: TwipNonlinear,
    /// The disturbance input matrix `B1` (6 × nw).
    pub b1: DMatrix<f64>,
}

impl TwipDynamics {
    /// `b1` must have 6 rows (the TWIP state dimension).
    pub fn new(model: TwipNonlinear, b1: DMatrix<f64>) -> Self {
        debug_assert_eq!(b1.nrows(), 6);
        TwipDynamics { model, b1 }
    }
}

impl Dynamics for TwipDynamics {
    fn n_states(&self) -> usize {
        6
    }
    fn n_inputs(&self) -> usize {
        2
    }
    fn n_disturbances(&self) -> usize {
        self.b1.ncols()
    }
    fn derivative(&self, _t: f64, x: &[f64], u: &[f64], w: &[f64], dx: &mut [f64]) {
        let s: [f64; 6] = std::array::from_fn(|i| x[i]);
        let torque = [u[0], u[1]];
        match self.model.derivative(&s, &torque) {
            Ok(f) => dx.copy_from_slice(&f),
            Err(_) => {
                dx.fill(f64::NAN);
                return;
            }
        }
        let rows = self.b1.nrows();
        for (col, &wj) in self.b1.as_slice().chunks_exact(rows.max(1)).zip(w) {
            if wj != 0.0 {
                for (d, b) in dx.iter_mut().zip(col) {
                    *d += b * wj;
                }
            }
        }
    }
    /// `B1 w0` (the input map does not depend on the state).
    fn impulse_jump(&self, _t: f64, _x: &[f64], w0: &[f64], jump: &mut [f64]) {
        jump.fill(0.0);
        let rows = self.b1.nrows();
        for (col, &wj) in self.b1.as_slice().chunks_exact(rows.max(1)).zip(w0) {
            for (d, b) in jump.iter_mut().zip(col) {
                *d += b * wj;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::twip::{TwipCoefficients, TwipPhysical};

    #[test]
    fn matches_the_model_plus_b1_w_and_nan_on_rejection() {
        let c = TwipCoefficients::PAPER_RECOVERED;
        let model = TwipNonlinear::from_coefficients(&c, &TwipPhysical::TABLE_2_1).unwrap();
        let mut b1 = DMatrix::zeros(6, 2);
        b1[(1, 0)] = 1.0;
        b1[(5, 1)] = 1.0;
        let d = TwipDynamics::new(model, b1);
        let x = [0.1, 0.2, 0.3, -0.4, 0.2, 0.1];
        let (u, w) = ([0.05, -0.02], [0.7, -1.1]);
        let mut dx = [0.0; 6];
        d.derivative(0.0, &x, &u, &w, &mut dx);
        let f = model.derivative(&x, &u).unwrap();
        let expected = [f[0], f[1] + 0.7, f[2], f[3], f[4], f[5] - 1.1];
        for (a, b) in dx.iter().zip(expected) {
            assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()));
        }
        d.derivative(
            0.0,
            &[0.0, 0.0, 0.0, 0.0, f64::INFINITY, 0.0],
            &u,
            &w,
            &mut dx,
        );
        assert!(dx.iter().all(|v| v.is_nan()));
    }
}
