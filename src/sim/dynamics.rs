//! Open-loop plant dynamics `x' = f(t, x, u, w)` seen by the simulator: the linear plant at any δ
//! ([`LinearDynamics`]) and, through the same trait, the nonlinear TWIP equations.

use crate::plant::Plant;
use nalgebra::DMatrix;

/// Open-loop dynamics `x' = f(t, x, u, w)` with control `u` and disturbance `w`.
///
/// Implementations must not allocate in [`Dynamics::derivative`]: it runs in the integrator's
/// inner loop. Slices have the lengths returned by the three dimension methods.
pub trait Dynamics {
    /// Number of states n.
    fn n_states(&self) -> usize;
    /// Number of control inputs (length of `u`).
    fn n_inputs(&self) -> usize;
    /// Number of disturbance inputs (length of `w`).
    fn n_disturbances(&self) -> usize;
    /// Writes `f(t, x, u, w)` into `dx`.
    fn derivative(&self, t: f64, x: &[f64], u: &[f64], w: &[f64], dx: &mut [f64]);

    /// The state jump caused by an impulse `w(t) = w0 δ(t)`, written into `jump`.
    ///
    /// For dynamics affine in `w` with a state-independent input map `G`,
    /// `x' = f0(t, x, u) + G w`, the jump is `G w0 = f(t, x, 0, w0) − f(t, x, 0, 0)` exactly; that is
    /// the default. Override it when `G` depends on `x`.
    fn impulse_jump(&self, t: f64, x: &[f64], w0: &[f64], jump: &mut [f64]) {
        let u = vec![0.0; self.n_inputs()];
        let w_zero = vec![0.0; self.n_disturbances()];
        let mut f0 = vec![0.0; self.n_states()];
        self.derivative(t, x, &u, w0, jump);
        self.derivative(t, x, &u, &w_zero, &mut f0);
        for (j, f) in jump.iter_mut().zip(&f0) {
            *j -= f;
        }
    }
}

/// `x' = A x + B1 w + B2 u` of a [`Plant`] (the performance output is not simulated).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearDynamics {
    /// State matrix `A`, `n × n`.
    pub a: DMatrix<f64>,
    /// Disturbance input matrix `B1`, `n × nw`.
    pub b1: DMatrix<f64>,
    /// Control input matrix `B2`, `n × nu`.
    pub b2: DMatrix<f64>,
}

impl LinearDynamics {
    /// The state equation of `plant` (already dimension-checked by [`Plant::new`]).
    pub fn new(plant: &Plant) -> Self {
        LinearDynamics {
            a: plant.a.clone(),
            b1: plant.b1.clone(),
            b2: plant.b2.clone(),
        }
    }
}

impl From<&Plant> for LinearDynamics {
    fn from(plant: &Plant) -> Self {
        LinearDynamics::new(plant)
    }
}

/// `y += M v` on nalgebra's column-major storage, allocation-free.
#[inline]
fn add_mat_vec(m: &DMatrix<f64>, v: &[f64], y: &mut [f64]) {
    let rows = m.nrows();
    for (col, &vj) in m.as_slice().chunks_exact(rows).zip(v) {
        if vj != 0.0 {
            for (yi, mij) in y.iter_mut().zip(col) {
                *yi += mij * vj;
            }
        }
    }
}

impl Dynamics for LinearDynamics {
    fn n_states(&self) -> usize {
        self.a.nrows()
    }
    fn n_inputs(&self) -> usize {
        self.b2.ncols()
    }
    fn n_disturbances(&self) -> usize {
        self.b1.ncols()
    }
    fn derivative(&self, _t: f64, x: &[f64], u: &[f64], w: &[f64], dx: &mut [f64]) {
        dx.fill(0.0);
        add_mat_vec(&self.a, x, dx);
        add_mat_vec(&self.b2, u, dx);
        add_mat_vec(&self.b1, w, dx);
    }
    /// `B1 w0`.
    fn impulse_jump(&self, _t: f64, _x: &[f64], w0: &[f64], jump: &mut [f64]) {
        jump.fill(0.0);
        add_mat_vec(&self.b1, w0, jump);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DVector;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random(rows: usize, cols: usize, rng: &mut ChaCha8Rng) -> DMatrix<f64> {
        DMatrix::from_fn(rows, cols, |_, _| rng.gen_range(-1.0..1.0))
    }

    #[test]
    fn linear_derivative_matches_nalgebra_products() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let (n, nw, nu) = (5, 2, 3);
        let dynamics = LinearDynamics {
            a: random(n, n, &mut rng),
            b1: random(n, nw, &mut rng),
            b2: random(n, nu, &mut rng),
        };
        let x = DVector::from_fn(n, |_, _| rng.gen_range(-1.0..1.0));
        let u = DVector::from_fn(nu, |_, _| rng.gen_range(-1.0..1.0));
        let w = DVector::from_fn(nw, |_, _| rng.gen_range(-1.0..1.0));
        let expected = &dynamics.a * &x + &dynamics.b1 * &w + &dynamics.b2 * &u;
        let mut dx = vec![0.0; n];
        dynamics.derivative(0.0, x.as_slice(), u.as_slice(), w.as_slice(), &mut dx);
        for i in 0..n {
            assert!((dx[i] - expected[i]).abs() <= 1e-14 * n as f64);
        }
        // The trait's generic impulse rule (difference of derivatives) equals B1 w0 here.
        struct Generic<'a>(&'a LinearDynamics);
        impl Dynamics for Generic<'_> {
            fn n_states(&self) -> usize {
                self.0.n_states()
            }
            fn n_inputs(&self) -> usize {
                self.0.n_inputs()
            }
            fn n_disturbances(&self) -> usize {
                self.0.n_disturbances()
            }
            fn derivative(&self, t: f64, x: &[f64], u: &[f64], w: &[f64], dx: &mut [f64]) {
                self.0.derivative(t, x, u, w, dx)
            }
        }
        let b1w = &dynamics.b1 * &w;
        let mut jump = vec![0.0; n];
        Generic(&dynamics).impulse_jump(0.0, x.as_slice(), w.as_slice(), &mut jump);
        for i in 0..n {
            assert!((jump[i] - b1w[i]).abs() <= 1e-14 * n as f64);
        }
    }
}
