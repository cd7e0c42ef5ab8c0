//! Seeded zero-order-hold Gaussian noise: `w(t) = σ ∘ n_j` on `[j·hold, (j+1)·hold)`.
//!
//! The normal draws use the Box–Muller transform `n = sqrt(−2 ln u1) · cos(2π u2)` (and the sine
//! for the second of each pair) on a ChaCha8 stream, so a seed gives the same signal on every
//! machine. All values are drawn before the run; reading one is an index computation.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A pre-drawn held noise sequence.
#[derive(Debug, Clone, PartialEq)]
pub struct HeldNoise {
    hold: f64,
    width: usize,
    values: Vec<f64>,
}

/// `count` independent standard normal numbers from `rng` (Box–Muller).
pub fn standard_normals(rng: &mut ChaCha8Rng, count: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(count + 1);
    while out.len() < count {
        // u1 in (0, 1]: ln(u1) finite.
        let u1: f64 = 1.0 - rng.gen::<f64>();
        let u2: f64 = rng.gen::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let phase = std::f64::consts::TAU * u2;
        out.push(r * phase.cos());
        out.push(r * phase.sin());
    }
    out.truncate(count);
    out
}

impl HeldNoise {
    /// Draws enough holds to cover `[0, horizon]`; `hold > 0` (checked by the scenario).
    pub fn new(hold: f64, std_dev: &[f64], seed: u64, horizon: f64) -> Self {
        let holds = (horizon / hold).ceil() as usize + 1;
        let width = std_dev.len();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut values = standard_normals(&mut rng, holds * width);
        for (v, s) in values.iter_mut().zip(std_dev.iter().cycle()) {
            *v *= s;
        }
        HeldNoise {
            hold,
            width,
            values,
        }
    }

    /// Adds `w(t)` for a segment that starts at `segment_start` (the hold containing it) to `w`.
    pub fn add_at(&self, segment_start: f64, w: &mut [f64]) {
        let holds = self.values.len() / self.width.max(1);
        // Segment starts sit on hold boundaries j·hold; the small guard absorbs rounding of j·hold.
        let j = ((segment_start / self.hold) * (1.0 + 1e-12) + 1e-12).floor() as usize;
        let j = j.min(holds.saturating_sub(1));
        let row = &self.values[j * self.width..(j + 1) * self.width];
        for (wi, v) in w.iter_mut().zip(row) {
            *wi += v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_have_unit_moments() {
        // Sample mean and variance of N(0,1): standard errors 1/sqrt(n) and sqrt(2/n).
        let n = 200_000;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let z = standard_normals(&mut rng, n);
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        let se = 1.0 / (n as f64).sqrt();
        assert!(mean.abs() < 5.0 * se, "mean {mean}");
        assert!((var - 1.0).abs() < 5.0 * 2f64.sqrt() * se, "var {var}");
    }

    #[test]
    fn held_values_are_constant_within_a_hold_and_seeded() {
        let a = HeldNoise::new(0.1, &[2.0, 0.0], 9, 1.0);
        let b = HeldNoise::new(0.1, &[2.0, 0.0], 9, 1.0);
        assert_eq!(a, b);
        let at = |t: f64| {
            let mut w = [0.0, 0.0];
            a.add_at(t, &mut w);
            w
        };
        assert_eq!(at(0.3), at(3.0 * 0.1));
        assert_ne!(at(0.3)[0], at(0.4)[0]);
        assert_eq!(at(0.7)[1], 0.0);
    }
}
