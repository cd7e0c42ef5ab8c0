//! Aggregates over all runs, updated one record at a time in run order (so memory does not grow
//! with the number of runs): counts, violation counts, and the worst run for each metric with its
//! δ. Worst values are taken over the runs that completed (a diverged run's figures are where it
//! was stopped, not a property of the loop); diverged runs are counted separately.
//!
//! Worst = largest settling time (never settled counts as +∞), largest overshoot, largest
//! `|final error|`, smallest pitch minimum, largest pitch maximum, largest peak demanded `|u_j|`,
//! largest time in saturation. Ties keep the earlier run.

use super::record::{violation_key, RunId, RunRecord};
use serde::Serialize;
use std::collections::BTreeMap;

/// The worst run for one metric.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Worst {
    /// The metric's value (`None` = +∞: a channel that never settled).
    pub value: Option<f64>,
    /// The run that attained it (the earliest on ties).
    pub run: RunId,
    /// That run's parameter values δ, one per uncertain parameter.
    pub delta: Vec<f64>,
}

/// A worst value per channel or input (`index` = state or input number).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IndexedWorst {
    pub index: usize,
    #[serde(flatten)]
    pub worst: Worst,
}

/// The worst runs per metric.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct WorstRuns {
    /// Largest settling time per checked channel (`index` = state), s; value `None` = never settled.
    pub settling_time: Vec<IndexedWorst>,
    /// Largest overshoot per checked channel, as a fraction of the channel's scale; value `None`
    /// when no run had anything to settle on it.
    pub overshoot: Vec<IndexedWorst>,
    /// Largest `|final error|` per checked channel, state units.
    pub final_error: Vec<IndexedWorst>,
    /// Smallest pitch sample of any run, state units (rad for the TWIP); `None` before a completed
    /// run.
    pub pitch_min: Option<Worst>,
    /// Largest pitch sample of any run, state units (rad for the TWIP); `None` as for `pitch_min`.
    pub pitch_max: Option<Worst>,
    /// Largest peak demanded `|v_j|` (before saturation) per input (`index` = input), model input
    /// units.
    pub peak_u: Vec<IndexedWorst>,
    /// Longest time with the demand above the spec's torque limit per input (`index` = input), s.
    pub time_saturated: Vec<IndexedWorst>,
}

/// Running totals of a verification.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Aggregates {
    /// Runs added (nominal, vertices and samples).
    pub runs: usize,
    /// Runs that met every requirement.
    pub passed: usize,
    /// Runs with at least one violation (a diverged run always has one).
    pub failed: usize,
    /// Runs that did not complete (diverged, or the integrator failed); they are left out of `worst`.
    pub diverged: usize,
    /// Count of runs missing each requirement, keyed `kind` or `kind(index)`.
    pub violations: BTreeMap<String, usize>,
    /// The worst completed run per metric.
    pub worst: WorstRuns,
}

/// Replaces `slot` when `value` is worse; `rank` maps a value to "larger is worse".
fn update(
    slot: &mut Option<Worst>,
    value: Option<f64>,
    rank: impl Fn(Option<f64>) -> f64,
    rec: &RunRecord,
) {
    let worse = match slot {
        None => true,
        Some(w) => rank(value) > rank(w.value),
    };
    if worse && !rank(value).is_nan() {
        *slot = Some(Worst {
            value,
            run: rec.id,
            delta: rec.delta.clone(),
        });
    }
}

fn update_indexed(
    list: &mut Vec<IndexedWorst>,
    index: usize,
    value: Option<f64>,
    rank: impl Fn(Option<f64>) -> f64,
    rec: &RunRecord,
) {
    let pos = match list.iter().position(|w| w.index == index) {
        Some(p) => p,
        None => {
            list.push(IndexedWorst {
                index,
                worst: Worst {
                    value,
                    run: rec.id,
                    delta: rec.delta.clone(),
                },
            });
            return;
        }
    };
    let mut slot = Some(list[pos].worst.clone());
    update(&mut slot, value, rank, rec);
    list[pos].worst = slot.expect("kept");
}

fn larger(v: Option<f64>) -> f64 {
    v.unwrap_or(f64::INFINITY)
}

impl Aggregates {
    /// Adds one run.
    pub fn add(&mut self, rec: &RunRecord) {
        self.runs += 1;
        if rec.pass {
            self.passed += 1;
        } else {
            self.failed += 1;
        }
        for v in &rec.violations {
            let key = match violation_key(v) {
                (k, Some(i)) => format!("{k}({i})"),
                (k, None) => k.to_string(),
            };
            *self.violations.entry(key).or_default() += 1;
        }
        if rec.diverged() {
            self.diverged += 1;
            return;
        }
        let w = &mut self.worst;
        for c in &rec.channels {
            update_indexed(&mut w.settling_time, c.state, c.settling_time, larger, rec);
            update_indexed(
                &mut w.overshoot,
                c.state,
                c.overshoot,
                |v| v.unwrap_or(f64::NEG_INFINITY),
                rec,
            );
            update_indexed(
                &mut w.final_error,
                c.state,
                Some(c.final_error.abs()),
                larger,
                rec,
            );
        }
        update(&mut w.pitch_min, Some(rec.pitch_min), |v| -larger(v), rec);
        update(&mut w.pitch_max, Some(rec.pitch_max), larger, rec);
        for i in &rec.inputs {
            update_indexed(&mut w.peak_u, i.input, Some(i.peak_demand), larger, rec);
            update_indexed(
                &mut w.time_saturated,
                i.input,
                Some(i.time_saturated),
                larger,
                rec,
            );
        }
    }

    /// True when every run met every requirement.
    pub fn all_pass(&self) -> bool {
        self.failed == 0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{RunStatus, SpecViolation};
    use crate::verify::record::{ChannelRecord, InputRecord, PointKind};

    fn rec(index: u64, settle: Option<f64>, pitch_min: f64, stable: bool) -> RunRecord {
        let ok = stable && settle.is_some_and(|t| t < 5.0);
        RunRecord {
            id: RunId {
                kind: PointKind::Sample,
                index,
            },
            delta: vec![index as f64],
            status: RunStatus::Completed,
            stable,
            pass: ok,
            end_time: 10.0,
            channels: vec![ChannelRecord {
                state: 0,
                settling_time: settle,
                overshoot: None,
                final_error: -0.1 * index as f64,
            }],
            pitch_min,
            pitch_max: -pitch_min,
            inputs: vec![InputRecord {
                input: 0,
                peak_abs: 0.1,
                peak_demand: 0.1 * index as f64,
                time_saturated: 0.0,
            }],
            violations: if ok {
                vec![]
            } else {
                vec![SpecViolation::NeverSettled {
                    state: 0,
                    band: 0.01,
                }]
            },
        }
    }

    #[test]
    fn worst_runs_and_counts() {
        let mut a = Aggregates::default();
        a.add(&rec(0, Some(3.0), -0.01, true));
        a.add(&rec(1, Some(4.0), -0.03, true));
        a.add(&rec(2, None, -0.02, true));
        a.add(&rec(3, Some(1.0), -9.0, false)); // diverged: counted, not a worst
        assert_eq!((a.runs, a.passed, a.failed, a.diverged), (4, 2, 2, 1));
        assert_eq!(a.violations["never_settled(0)"], 2);
        let w = &a.worst;
        assert_eq!(w.settling_time[0].worst.run.index, 2);
        assert_eq!(w.settling_time[0].worst.value, None);
        assert_eq!(w.pitch_min.as_ref().unwrap().run.index, 1);
        assert_eq!(w.pitch_min.as_ref().unwrap().delta, vec![1.0]);
        assert_eq!(w.final_error[0].worst.value, Some(0.2));
        assert_eq!(w.peak_u[0].worst.run.index, 2);
        // Overshoot None everywhere stays at the first run.
        assert_eq!(w.overshoot[0].worst.run.index, 0);
        assert!(!a.all_pass());
    }
}
