//! What a synthesis result means when its time budget ran out ([`super::SynthOptions::deadline`]).
//!
//! [`super::run::Run::solve`] refuses every SDP once the deadline has passed (and gives the ones
//! before it only the time left); the H∞ and H2 drivers see those as failed solves and wind down
//! with what they have. The result is then settled here, from `stats.deadline_hits`:
//!
//! * **a verified gain exists** (`optimal` or `feasible`): it is returned, with its status
//!   unchanged — `optimal` (H∞) still means the γ bracket closed to `rtol` before the budget ran
//!   out — and a note that the budget ran out, so the later steps (H∞: bisection, lower-bound
//!   certificate, back-off solves; H2: re-centred refinement) were cut short. The gain passed the
//!   same verification as always. Notes about "failed" solves after that point refer to SDPs that
//!   were never run.
//! * **no verified gain, not proven infeasible** (the drivers' `numerical_failure`): the status
//!   becomes [`SynthStatus::TimeLimit`]; nothing is claimed about the problem.
//! * **`infeasible`**: kept. The drivers declare infeasibility only on a solver's infeasibility
//!   verdict or a pre-check, both obtained before the deadline.

use super::note::Note;
use super::result::{SynthResult, SynthStatus};

/// Applies the rules above to `r` (unchanged when the deadline never bound). The deadline
/// also binds outside the SDPs — in the pre-checks, the certificate re-checks and the
/// verification at every point ([`super::vertex_set::DesignPoints::expired`]) — so a deadline
/// that has passed by now counts as one hit even when no SDP saw it.
pub fn settle(r: &mut SynthResult, deadline: Option<std::time::Instant>) {
    if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
        r.stats.deadline_hits = r.stats.deadline_hits.max(1);
    }
    let hits = r.stats.deadline_hits;
    if hits == 0 {
        return;
    }
    let seconds = r.stats.total_seconds;
    match r.status {
        SynthStatus::Optimal | SynthStatus::Feasible => {
            r.notes.insert(0, Note::TimeBudgetRanOut { seconds, hits })
        }
        SynthStatus::NumericalFailure => {
            let message = std::mem::take(&mut r.message);
            r.notes.insert(0, Note::DriverVerdict { message });
            r.status = SynthStatus::TimeLimit;
            r.message = format!("the time budget ran out after {seconds:.1} s ({hits} SDP(s) cut short or not run) before a verified gain was found; no gain is reported");
        }
        SynthStatus::Infeasible | SynthStatus::TimeLimit => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lmi::SolveStatus;
    use crate::plant::{examples::scalar_plant, UncertainPlant};
    use crate::synth::{synthesize, Method, Silent, SynthObserver, SynthOptions};
    use std::time::{Duration, Instant};

    /// `x' = −x + w + u`, `z = [x; u]`: H∞ γ* = 1/√2; H2 optimum √P with P = √2 − 1.
    fn plant() -> UncertainPlant {
        UncertainPlant::new(scalar_plant(-1.0, 1.0), Vec::new()).unwrap()
    }

    fn options(method: Method, deadline: Instant) -> SynthOptions {
        SynthOptions {
            method,
            nominal: true,
            deadline: Some(deadline),
            ..SynthOptions::default()
        }
    }

    /// Sleeps past `deadline` after the first solved SDP whose label starts with `after`.
    struct SleepPast {
        deadline: Instant,
        after: &'static str,
        slept: bool,
    }

    impl SynthObserver for SleepPast {
        fn after_solve(&mut self, label: &str, status: SolveStatus, _: u32, _: f64) {
            if !self.slept && status == SolveStatus::Solved && label.starts_with(self.after) {
                self.slept = true;
                std::thread::sleep(
                    self.deadline.saturating_duration_since(Instant::now())
                        + Duration::from_millis(5),
                );
            }
        }
    }

    #[test]
    fn an_expired_deadline_runs_no_sdp_and_claims_nothing() {
        for method in [Method::Hinf, Method::H2] {
            let r = synthesize(&plant(), &options(method, Instant::now()), &mut Silent).unwrap();
            assert_eq!(
                r.status,
                SynthStatus::TimeLimit,
                "{method:?}: {}",
                r.message
            );
            assert_eq!(r.stats.sdp_solves, 0);
            assert!(r.stats.deadline_hits >= 1);
            assert!(r.k.is_none() && r.gamma.is_none() && r.gamma_lower.is_none());
            assert!(r.message.contains("time budget ran out"), "{}", r.message);
        }
    }

    #[test]
    fn hinf_out_of_time_after_the_certifying_margin_solve_keeps_the_bracket() {
        let deadline = Instant::now() + Duration::from_secs(2);
        // The budget runs out right after the margin SDP just below the verified seed, whose
        // repaired dual bound closes the bracket: the back-off solves are not run, the seed's
        // verified level is returned, and the bracket stays certified (status optimal).
        let mut obs = SleepPast {
            deadline,
            after: "margin",
            slept: false,
        };
        let r = synthesize(&plant(), &options(Method::Hinf, deadline), &mut obs).unwrap();
        assert!(obs.slept);
        assert_eq!(
            r.status,
            SynthStatus::Optimal,
            "{} {:?}",
            r.message,
            r.notes
        );
        assert!(r.stats.deadline_hits >= 1);
        assert!(
            matches!(r.notes[0], Note::TimeBudgetRanOut { .. }),
            "{:?}",
            r.notes
        );
        // γ* = 1/√2 (closed form) lies inside the certified bracket [gamma_lower, gamma].
        let star = 0.5f64.sqrt();
        let g = r.gamma.unwrap();
        let l = r.gamma_lower.unwrap();
        assert!(l <= star && star <= g * (1.0 + 1e-9), "{l} {g}");
        assert!(g / l - 1.0 <= SynthOptions::default().rtol, "{l} {g}");
        let v = r.verified.as_ref().unwrap();
        assert!(v.all_stable && v.hinf_norm.unwrap() <= g * (1.0 + 1e-9));
    }

    #[test]
    fn h2_out_of_time_after_the_first_solve_keeps_its_certificate() {
        let deadline = Instant::now() + Duration::from_secs(2);
        let mut obs = SleepPast {
            deadline,
            after: "h2",
            slept: false,
        };
        let r = synthesize(&plant(), &options(Method::H2, deadline), &mut obs).unwrap();
        assert!(obs.slept);
        assert_eq!(r.stats.sdp_solves, 1);
        assert!(r.stats.deadline_hits >= 1);
        assert_eq!(
            r.status,
            SynthStatus::Optimal,
            "{} {:?}",
            r.message,
            r.notes
        );
        assert!(
            matches!(r.notes[0], Note::TimeBudgetRanOut { .. }),
            "{:?}",
            r.notes
        );
        let exact = (2.0f64.sqrt() - 1.0).sqrt();
        let g = r.gamma.unwrap();
        assert!(
            g >= exact * (1.0 - 1e-9) && g <= exact * (1.0 + 1e-4),
            "{g} vs {exact}"
        );
    }

    #[test]
    fn an_ample_deadline_changes_nothing() {
        let far = Instant::now() + Duration::from_secs(3600);
        for method in [Method::Hinf, Method::H2] {
            let free = SynthOptions {
                deadline: None,
                ..options(method, far)
            };
            let a = synthesize(&plant(), &free, &mut Silent).unwrap();
            let b = synthesize(&plant(), &options(method, far), &mut Silent).unwrap();
            assert_eq!(b.stats.deadline_hits, 0);
            assert_eq!((a.status, a.gamma, &a.k), (b.status, b.gamma, &b.k));
            assert_eq!(a.notes, b.notes);
        }
    }
}
