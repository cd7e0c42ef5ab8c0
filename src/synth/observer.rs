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
    /// Polled before each SDP solve: `true` cancels the run (e.g. on Ctrl-C in an embedding
    /// interpreter). No further SDP runs, the drivers wind down (every later solve is refused
    /// without calling Clarabel) and [`super::synthesize`] returns
    /// [`super::SynthError::Cancelled`], discarding what was found. Once it has returned `true`
    /// it is not asked again. The SDP being solved when the request arrives runs to its end,
    /// so a cancellation takes effect within one SDP solve. Default: never.
    fn cancelled(&mut self) -> bool {
        false
    }
}

/// The observer `synthesize` hands to the drivers: forwards every call and remembers a
/// cancellation, so that later polls answer `true` without asking the caller's observer again.
pub(crate) struct Cancellable<'a> {
    inner: &'a mut dyn SynthObserver,
    /// The caller's observer asked to cancel.
    pub cancelled: bool,
}

impl<'a> Cancellable<'a> {
    pub fn new(inner: &'a mut dyn SynthObserver) -> Self {
        Cancellable {
            inner,
            cancelled: false,
        }
    }
}

impl SynthObserver for Cancellable<'_> {
    fn before_solve(&mut self, label: &str, problem: &LmiProblem, settings: &SolverSettings) {
        self.inner.before_solve(label, problem, settings)
    }
    fn after_solve(&mut self, label: &str, status: SolveStatus, iterations: u32, seconds: f64) {
        self.inner.after_solve(label, status, iterations, seconds)
    }
    fn bracket(&mut self, lo: Option<f64>, hi: Option<f64>) {
        self.inner.bracket(lo, hi)
    }
    fn vertices_added(&mut self, added: &[u64], active: usize) {
        self.inner.vertices_added(added, active)
    }
    fn cancelled(&mut self) -> bool {
        if !self.cancelled {
            self.cancelled = self.inner.cancelled();
        }
        self.cancelled
    }
}

/// An observer that does nothing.
pub struct Silent;

impl SynthObserver for Silent {}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{examples::scalar_plant, UncertainPlant};
    use crate::synth::{synthesize, Method, SynthError, SynthOptions};

    /// Counts the solves and the polls, and cancels once `after` SDPs have been solved.
    struct CancelAfter {
        after: usize,
        solves: usize,
        polls_after_cancel: usize,
    }

    impl SynthObserver for CancelAfter {
        fn after_solve(&mut self, _: &str, _: SolveStatus, _: u32, _: f64) {
            self.solves += 1;
        }
        fn cancelled(&mut self) -> bool {
            if self.solves >= self.after {
                self.polls_after_cancel += 1;
            }
            self.solves >= self.after
        }
    }

    #[test]
    fn a_cancelling_observer_stops_the_run_and_synthesize_says_so() {
        // x' = x + w + u, z = [x; u]: the H∞ bisection needs many SDPs, H2 at least one.
        let plant = UncertainPlant::certain(scalar_plant(1.0, 1.0));
        for method in [Method::Hinf, Method::H2] {
            let options = SynthOptions {
                method,
                nominal: true,
                ..SynthOptions::default()
            };
            let mut never = CancelAfter {
                after: usize::MAX,
                solves: 0,
                polls_after_cancel: 0,
            };
            let full = synthesize(&plant, &options, &mut never).unwrap();
            assert!(full.k.is_some(), "{method:?}: {}", full.message);
            assert!(full.stats.sdp_solves >= 1);
            for after in [0, 1] {
                let mut obs = CancelAfter {
                    after,
                    solves: 0,
                    polls_after_cancel: 0,
                };
                let r = synthesize(&plant, &options, &mut obs);
                assert_eq!(r, Err(SynthError::Cancelled), "{method:?} after {after}");
                // No SDP ran after the cancellation, and the observer was asked only once.
                assert_eq!(obs.solves, after, "{method:?}");
                assert_eq!(obs.polls_after_cancel, 1, "{method:?}");
            }
        }
    }
}
