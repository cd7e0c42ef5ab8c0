//! The scale grid of a sweep: `START:STOP:STEPS` is `STEPS` equally spaced scales from START to
//! STOP inclusive, `s_i = START + (STOP − START) · i / (STEPS − 1)`; `STEPS = 1` is the single
//! scale START (= STOP). Scales multiply every uncertainty range about zero, so they must be ≥ 0.

use super::error::BatchError;
use std::str::FromStr;

/// The scales of a sweep: `steps` equally spaced scales from `start` to `stop` inclusive
/// (`START:STOP:STEPS` on the command line); the factors multiply every uncertainty range.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaleGrid {
    /// The first (smallest) scale; finite and ≥ 0.
    pub start: f64,
    /// The last (largest) scale; finite, ≥ `start`, and equal to it when `steps` is 1.
    pub stop: f64,
    /// Number of scales (≥ 1).
    pub steps: usize,
}

impl ScaleGrid {
    /// Checks and builds the grid: [`BatchError::BadGrid`] unless `0 ≤ start ≤ stop` are finite,
    /// `steps ≥ 1`, and `start = stop` when `steps` is 1.
    pub fn new(start: f64, stop: f64, steps: usize) -> Result<ScaleGrid, BatchError> {
        let ok = start.is_finite()
            && stop.is_finite()
            && start >= 0.0
            && stop >= start
            && steps >= 1
            && (steps > 1 || start == stop);
        if !ok {
            return Err(BatchError::BadGrid(format!("{start}:{stop}:{steps}")));
        }
        Ok(ScaleGrid { start, stop, steps })
    }

    /// The scales, increasing.
    pub fn scales(&self) -> Vec<f64> {
        if self.steps == 1 {
            return vec![self.start];
        }
        let n = (self.steps - 1) as f64;
        (0..self.steps)
            .map(|i| {
                if i + 1 == self.steps {
                    self.stop
                } else {
                    self.start + (self.stop - self.start) * i as f64 / n
                }
            })
            .collect()
    }
}

impl FromStr for ScaleGrid {
    type Err = BatchError;
    fn from_str(s: &str) -> Result<ScaleGrid, BatchError> {
        let bad = || BatchError::BadGrid(s.to_string());
        let parts: Vec<&str> = s.split(':').map(str::trim).collect();
        let [a, b, n] = parts.as_slice() else {
            return Err(bad());
        };
        let (a, b, n) = (
            a.parse::<f64>().map_err(|_| bad())?,
            b.parse::<f64>().map_err(|_| bad())?,
            n.parse::<usize>().map_err(|_| bad())?,
        );
        ScaleGrid::new(a, b, n).map_err(|_| bad())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_is_inclusive_linspace() {
        let g: ScaleGrid = "0.2:1.4:4".parse().unwrap();
        let s = g.scales();
        assert_eq!(s.len(), 4);
        for (got, want) in s.iter().zip([0.2, 0.6, 1.0, 1.4]) {
            assert!((got - want).abs() < 1e-15, "{s:?}");
        }
        assert_eq!(*s.last().unwrap(), 1.4);
        assert_eq!("1:1:1".parse::<ScaleGrid>().unwrap().scales(), vec![1.0]);
    }

    #[test]
    fn bad_grids_are_rejected() {
        for bad in [
            "1:0:3", "-1:1:3", "0:1:0", "0:1:1", "0:1", "0:x:3", "0:inf:3", "0:1:2:3",
        ] {
            assert!(bad.parse::<ScaleGrid>().is_err(), "{bad}");
        }
    }
}
