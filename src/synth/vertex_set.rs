//! The points an LMI design must hold at — the nominal plant, or every vertex of the box — and the
//! active subset that the SDPs actually carry.

use crate::plant::{BoxPoint, Plant, UncertainPlant};

/// How long after the deadline the checks and verification over the design points may still
/// run (see [`DesignPoints::expired`]): about one Clarabel iteration on the robust TWIP SDPs, the
/// overrun the deadline contract allows (`docs/contracts.md`).
pub const CHECK_GRACE: std::time::Duration = std::time::Duration::from_millis(100);

/// The design points: vertex `i` of the box, or only the nominal plant (`len() == 1`).
#[derive(Debug, Clone, Copy)]
pub struct DesignPoints<'a> {
    plant: &'a UncertainPlant,
    nominal_only: bool,
    deadline: Option<std::time::Instant>,
}

impl<'a> DesignPoints<'a> {
    /// The vertices of `plant`'s box, or just its nominal point.
    pub fn new(plant: &'a UncertainPlant, nominal_only: bool) -> Self {
        DesignPoints {
            plant,
            nominal_only: nominal_only || plant.n_parameters() == 0,
            deadline: None,
        }
    }

    /// The same points with the synthesis deadline, which every loop over them honours: a loop
    /// that finds it passed skips the points left (a check counts them as not holding, a
    /// verification fails), so no stage outlives the budget by more than one point's work.
    pub fn with_deadline(mut self, deadline: Option<std::time::Instant>) -> Self {
        self.deadline = deadline;
        self
    }

    /// When the loops over the points stop: the deadline plus [`CHECK_GRACE`], if any.
    pub fn check_deadline(&self) -> Option<std::time::Instant> {
        self.deadline.map(|d| d + CHECK_GRACE)
    }

    /// True once the deadline has passed by more than [`CHECK_GRACE`]: the loops over the
    /// points stop then. (The SDPs themselves are refused at the deadline; the grace lets a
    /// certificate solved just before it still be checked and verified when that is quick.)
    pub fn expired(&self) -> bool {
        self.check_deadline()
            .is_some_and(|d| std::time::Instant::now() >= d)
    }

    /// The plant whose points these are.
    pub fn uncertain_plant(&self) -> &'a UncertainPlant {
        self.plant
    }

    /// True when the design is for the nominal plant only.
    pub fn is_nominal(&self) -> bool {
        self.nominal_only
    }

    /// Number of design points (never 0).
    #[allow(clippy::len_without_is_empty)]
    pub fn len(&self) -> u64 {
        if self.nominal_only {
            1
        } else {
            self.plant.vertex_count()
        }
    }

    /// Design point `i` (the nominal point when nominal-only).
    pub fn point(&self, i: u64) -> BoxPoint {
        if self.nominal_only {
            self.plant.nominal_point()
        } else {
            self.plant.vertex(i)
        }
    }

    /// The plant at design point `i`.
    pub fn plant(&self, i: u64) -> Plant {
        self.point(i).plant
    }

    /// A readable name of point `i`: `nominal` or `vertex 17 (a1=+0.05, ...)`.
    pub fn describe(&self, i: u64) -> String {
        if self.nominal_only {
            "the nominal plant".into()
        } else {
            let p = self.point(i);
            format!("vertex {i} ({})", self.plant.describe_delta(&p.delta))
        }
    }
}

/// The subset of design points carried by the SDPs. Grows monotonically.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ActiveSet {
    indices: Vec<u64>,
}

impl ActiveSet {
    /// Every point (strategy "all").
    pub fn all(points: &DesignPoints) -> Self {
        ActiveSet {
            indices: (0..points.len()).collect(),
        }
    }

    /// A small starting set: the two opposite corners (all-low and all-high), or the one point.
    pub fn initial(points: &DesignPoints) -> Self {
        let last = points.len() - 1;
        let mut indices = vec![0];
        if last > 0 {
            indices.push(last);
        }
        ActiveSet { indices }
    }

    /// These points (an earlier run's active set), the duplicates left out; the initial set
    /// when `indices` holds none of the points.
    pub fn from_indices(points: &DesignPoints, indices: &[u64]) -> Self {
        let mut kept: Vec<u64> = Vec::new();
        for &i in indices {
            if i < points.len() && !kept.contains(&i) {
                kept.push(i);
            }
        }
        if kept.is_empty() {
            return Self::initial(points);
        }
        ActiveSet { indices: kept }
    }

    pub fn indices(&self) -> &[u64] {
        &self.indices
    }

    pub fn len(&self) -> usize {
        self.indices.len()
    }

    pub fn contains(&self, i: u64) -> bool {
        self.indices.contains(&i)
    }

    /// Adds the `batch` most violated points not yet active (`violations` sorted or not: pairs of
    /// index and residual, larger is worse); returns the added indices.
    pub fn add_worst(&mut self, violations: &[(u64, f64)], batch: usize) -> Vec<u64> {
        let mut candidates: Vec<(u64, f64)> = violations
            .iter()
            .copied()
            .filter(|(i, _)| !self.contains(*i))
            .collect();
        candidates.sort_by(|a, b| b.1.total_cmp(&a.1));
        let added: Vec<u64> = candidates.iter().take(batch).map(|(i, _)| *i).collect();
        self.indices.extend(&added);
        added
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn add_worst_takes_the_largest_new_violations() {
        let mut s = ActiveSet {
            indices: vec![0, 7],
        };
        let added = s.add_worst(&[(7, 9.0), (3, 1.0), (5, 4.0), (2, 2.0)], 2);
        assert_eq!(added, vec![5, 2]);
        assert_eq!(s.indices(), &[0, 7, 5, 2]);
    }
}
