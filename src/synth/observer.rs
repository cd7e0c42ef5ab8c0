//! Observers of a synthesis run (argmin style: the driver owns the loop, observers watch it):
//! progress display, logs, and recording of the exact SDPs given to Clarabel.

use crate::lmi::{LmiProblem, SolveStatus, SolverSettings};

/// Callbacks from the synthesis driver. Every method has an empty default.
pub trait SynthObserver {
    /// Called before each SDP solve with the problem exactly as it will be compiled for Clarabel.
    fn before_solve(&mut self, _label: &str, _problem: &LmiProblem, _settings: &SolverSettings) {}
    /// Called after each SDP solve.
    fn after_solve(&mut self, _label: &str, _status: SolveStatus, _iterations: u32, _seconds: f64) {
    }
    /// The γ bracket changed: `lo` not achieved (or infeasible), `hi` verified feasible.
    fn bracket(&mut self, _lo: Option<f64>, _hi: Option<f64>) {}
    /// Vertices joined the active set.
    fn vertices_added(&mut self, _added: &[u64], _active: usize) {}
}

/// An observer that does nothing.
pub struct Silent;

impl SynthObserver for Silent {}
