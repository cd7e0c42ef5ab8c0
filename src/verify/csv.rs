//! One CSV row per run, streamed to any writer. Columns:
//! `kind, index, status, pass, violations, delta_<p>…, settle_<s>…, overshoot_<s>…,
//! final_error_<s>…, pitch_min, pitch_max, peak_u_<j>…, peak_demand_<j>…, time_saturated_<j>…`
//! (`s` the checked channels, `j` the inputs; SI units, angles in rad; an empty cell = none /
//! never settled; violations `;`-separated as `kind` or `kind(index)`).

use super::names::Names;
use super::record::{violation_key, PointKind, RunRecord};
use crate::sim::RunStatus;
use std::io::{self, Write};

/// Quotes a field when it contains a comma, quote or newline (RFC 4180).
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:e}"),
        Some(x) => x.to_string(),
        None => String::new(),
    }
}

/// The column layout for a problem and a spec's checked channels.
#[derive(Debug, Clone)]
pub struct CsvLayout {
    names: Names,
    channels: Vec<usize>,
}

impl CsvLayout {
    /// The layout for `names`, with the per-channel columns for `channels` (state indices, in
    /// this order).
    pub fn new(names: Names, channels: Vec<usize>) -> Self {
        CsvLayout { names, channels }
    }

    /// Writes the header line.
    pub fn write_header(&self, w: &mut dyn Write) -> io::Result<()> {
        let mut cols: Vec<String> = ["kind", "index", "status", "pass", "violations"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        cols.extend(self.names.parameters.iter().map(|p| format!("delta_{p}")));
        for prefix in ["settle", "overshoot", "final_error"] {
            cols.extend(
                self.channels
                    .iter()
                    .map(|&s| format!("{prefix}_{}", self.names.states[s].key)),
            );
        }
        cols.push("pitch_min".into());
        cols.push("pitch_max".into());
        for prefix in ["peak_u", "peak_demand", "time_saturated"] {
            cols.extend(
                self.names
                    .inputs
                    .iter()
                    .map(|i| format!("{prefix}_{}", i.key)),
            );
        }
        writeln!(
            w,
            "{}",
            cols.iter().map(|c| field(c)).collect::<Vec<_>>().join(",")
        )
    }

    /// Writes one run.
    pub fn write_row(&self, w: &mut dyn Write, r: &RunRecord) -> io::Result<()> {
        let kind = match r.id.kind {
            PointKind::Nominal => "nominal",
            PointKind::Vertex => "vertex",
            PointKind::Sample => "sample",
        };
        let status = match r.status {
            RunStatus::Completed => "completed",
            RunStatus::Diverged { .. } => "diverged",
            RunStatus::IntegratorFailed { .. } => "integrator_failed",
        };
        let violations = r
            .violations
            .iter()
            .map(|v| match violation_key(v) {
                (k, Some(i)) => format!("{k}({i})"),
                (k, None) => k.to_string(),
            })
            .collect::<Vec<_>>()
            .join(";");
        let mut cols = vec![
            kind.to_string(),
            r.id.index.to_string(),
            status.into(),
            r.pass.to_string(),
            violations,
        ];
        cols.extend(r.delta.iter().map(|d| num(Some(*d))));
        let channel = |s: usize| r.channels.iter().find(|c| c.state == s);
        cols.extend(
            self.channels
                .iter()
                .map(|&s| num(channel(s).and_then(|c| c.settling_time))),
        );
        cols.extend(
            self.channels
                .iter()
                .map(|&s| num(channel(s).and_then(|c| c.overshoot))),
        );
        cols.extend(
            self.channels
                .iter()
                .map(|&s| num(channel(s).map(|c| c.final_error))),
        );
        cols.push(num(Some(r.pitch_min)));
        cols.push(num(Some(r.pitch_max)));
        cols.extend(r.inputs.iter().map(|i| num(Some(i.peak_abs))));
        cols.extend(r.inputs.iter().map(|i| num(Some(i.peak_demand))));
        cols.extend(r.inputs.iter().map(|i| num(Some(i.time_saturated))));
        writeln!(
            w,
            "{}",
            cols.iter().map(|c| field(c)).collect::<Vec<_>>().join(",")
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_quoted_only_when_needed() {
        assert_eq!(field("a1"), "a1");
        assert_eq!(field("a,b"), "\"a,b\"");
        assert_eq!(field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(num(None), "");
        assert_eq!(num(Some(0.5)), "5e-1");
    }
}
