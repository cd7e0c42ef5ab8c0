//! The envelope of many runs on a shared output grid: at every output time `t_k` and for every
//! signal `s` (the n states, then the nu applied inputs),
//! ```text
//!   lo[k][s] = min over runs r of s_r(t_k),    hi[k][s] = max over runs r of s_r(t_k).
//! ```
//! Memory is O(grid × signals), independent of the number of runs; envelopes of disjoint run
//! sets merge by elementwise min/max.

use crate::sim::Trajectory;

/// Elementwise min/max of the states and inputs over the runs added so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    /// The shared output grid `t_k`, s.
    pub times: Vec<f64>,
    /// Number of states n (the first n signals).
    pub n_states: usize,
    /// Number of applied inputs nu (the last nu signals).
    pub n_inputs: usize,
    /// Sample-major: `lo[k * (n + nu) + s]`.
    pub lo: Vec<f64>,
    /// The pointwise maxima, laid out like `lo` (−∞ where no run reached a sample).
    pub hi: Vec<f64>,
    /// Number of runs added.
    pub runs: usize,
}

impl Envelope {
    /// An empty envelope (lo = +∞, hi = −∞) over `times`.
    pub fn new(times: Vec<f64>, n_states: usize, n_inputs: usize) -> Self {
        let len = times.len() * (n_states + n_inputs);
        Envelope {
            times,
            n_states,
            n_inputs,
            lo: vec![f64::INFINITY; len],
            hi: vec![f64::NEG_INFINITY; len],
            runs: 0,
        }
    }

    fn width(&self) -> usize {
        self.n_states + self.n_inputs
    }

    /// Adds a run; samples beyond the grid are ignored, a shorter run covers only its prefix.
    pub fn add(&mut self, traj: &Trajectory) {
        let w = self.width();
        let samples = traj.len().min(self.times.len());
        for k in 0..samples {
            let row = k * w;
            let signals = traj.state(k).iter().chain(traj.input(k));
            for (s, &v) in signals.enumerate() {
                self.lo[row + s] = self.lo[row + s].min(v);
                self.hi[row + s] = self.hi[row + s].max(v);
            }
        }
        self.runs += 1;
    }

    /// Merges another envelope on the same grid.
    pub fn merge(&mut self, other: &Envelope) {
        for (a, b) in self.lo.iter_mut().zip(&other.lo) {
            *a = a.min(*b);
        }
        for (a, b) in self.hi.iter_mut().zip(&other.hi) {
            *a = a.max(*b);
        }
        self.runs += other.runs;
    }

    /// The `(lo, hi)` series of signal `s` (states first, then inputs).
    pub fn series(&self, s: usize) -> (Vec<f64>, Vec<f64>) {
        let w = self.width();
        let pick = |v: &Vec<f64>| v.iter().skip(s).step_by(w.max(1)).copied().collect();
        (pick(&self.lo), pick(&self.hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::RunStatus;

    fn traj(states: Vec<f64>, inputs: Vec<f64>) -> Trajectory {
        let n = states.len() / 2;
        Trajectory {
            n_states: n,
            n_inputs: inputs.len() / 2,
            times: vec![0.0, 1.0],
            references: vec![0.0; states.len()],
            demands: inputs.clone(),
            input_limits: vec![f64::INFINITY; inputs.len() / 2],
            states,
            inputs,
            status: RunStatus::Completed,
            steps: 0,
        }
    }

    #[test]
    fn envelope_is_pointwise_min_max_and_merges() {
        let a = traj(vec![1.0, -2.0, 3.0, 0.0], vec![0.5, -0.5]);
        let b = traj(vec![-1.0, 2.0, 4.0, -1.0], vec![0.1, 0.9]);
        let mut e = Envelope::new(vec![0.0, 1.0], 2, 1);
        e.add(&a);
        let mut f = Envelope::new(vec![0.0, 1.0], 2, 1);
        f.add(&b);
        e.merge(&f);
        assert_eq!(e.runs, 2);
        assert_eq!(e.series(0), (vec![-1.0, 3.0], vec![1.0, 4.0]));
        assert_eq!(e.series(1), (vec![-2.0, -1.0], vec![2.0, 0.0]));
        assert_eq!(e.series(2), (vec![0.1, -0.5], vec![0.5, 0.9]));
    }
}
