//! Renderings of a sweep (to any writer): `sweep.csv` with columns
//! `scale, status, gamma, gamma_best, verified_norm, solves, seconds, message, gamma_bound,
//! bound_from, bound_norm` (grid points; the bisection probes are in the JSON), a text summary,
//! and `sweep.svg` (the best verified bound against the scale, the scales' own designs where
//! they are worse as open circles; scales without a controller marked by red crosses on the lower
//! edge; the feasibility limit as a circle on the lower edge). `gamma` is each scale's own
//! design, `gamma_bound` the best verified bound there (see `src/batch/sweep_bound.rs`).

use super::sweep::{LimitKind, SweepReport};
use crate::report::plot::{Line, LinePlot, MarkerShape, Markers};
use crate::synth::Method;
use std::io::{self, Write};

fn status_str(s: crate::synth::SynthStatus) -> String {
    serde_json::to_value(s)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

/// Writes `sweep.csv` (one row per grid scale).
pub fn write_csv(w: &mut dyn Write, report: &SweepReport) -> io::Result<()> {
    let num = |v: Option<f64>| v.map(|x| format!("{x:?}")).unwrap_or_default();
    let mut c = csv::Writer::from_writer(w);
    c.write_record([
        "scale",
        "status",
        "gamma",
        "gamma_best",
        "verified_norm",
        "solves",
        "seconds",
        "message",
        "gamma_bound",
        "bound_from",
        "bound_norm",
    ])?;
    for p in &report.points {
        c.write_record([
            format!("{:?}", p.scale),
            status_str(p.status),
            num(p.gamma),
            num(p.gamma_best),
            num(p.verified_norm),
            p.solves.to_string(),
            format!("{:.3}", p.seconds),
            p.message.replace(['\n', '\r'], " "),
            num(p.gamma_bound),
            num(p.bound_from),
            num(p.bound_norm),
        ])?;
    }
    c.flush()
}

fn method_name(m: Method) -> &'static str {
    match m {
        Method::H2 => "H2",
        Method::Hinf => "H-infinity",
    }
}

/// The plot of the best verified bound against the scale.
pub fn plot(report: &SweepReport, problem: &str) -> (LinePlot, Vec<Markers>) {
    let m = method_name(report.method);
    let points: Vec<(f64, f64)> = report
        .points
        .iter()
        .map(|p| (p.scale, p.gamma_bound.unwrap_or(f64::NAN)))
        .collect();
    let plot = LinePlot {
        title: format!("{problem}: robust {m} bound against the box scale"),
        x_label: "uncertainty scale (1 = the file's box)".into(),
        y_label: format!("gamma ({m} bound)"),
        bands: Vec::new(),
        lines: vec![Line {
            label: format!("best verified robust {m} gamma"),
            color: "#1f5fa8".into(),
            points,
        }],
    };
    let mut markers = vec![Markers {
        label: format!("best verified robust {m} gamma"),
        color: "#1f5fa8".into(),
        shape: MarkerShape::Circle,
        points: report
            .points
            .iter()
            .filter(|p| p.covered())
            .map(|p| (p.scale, p.gamma_bound))
            .collect(),
    }];
    let worse: Vec<(f64, Option<f64>)> = report
        .points
        .iter()
        .filter(|p| p.feasible() && p.bound_from != Some(p.scale))
        .map(|p| (p.scale, p.gamma))
        .collect();
    if !worse.is_empty() {
        markers.push(Markers {
            label: "own design at that scale (worse)".into(),
            color: "#999999".into(),
            shape: MarkerShape::Circle,
            points: worse,
        });
    }
    let bad: Vec<(f64, Option<f64>)> = report
        .points
        .iter()
        .filter(|p| !p.covered())
        .map(|p| (p.scale, None))
        .collect();
    if !bad.is_empty() {
        markers.push(Markers {
            label: "no robust controller".into(),
            color: "#c0392b".into(),
            shape: MarkerShape::Cross,
            points: bad,
        });
    }
    if let (LimitKind::Bisected, Some(l)) = (report.limit.kind, report.limit.largest_feasible) {
        markers.push(Markers {
            label: format!("feasibility limit {l:.4}"),
            color: "#2e8b57".into(),
            shape: MarkerShape::Circle,
            points: vec![(l, None)],
        });
    }
    (plot, markers)
}

/// Writes `sweep.svg`.
pub fn write_svg(w: &mut dyn Write, report: &SweepReport, problem: &str) -> io::Result<()> {
    let (p, markers) = plot(report, problem);
    p.write_svg_with_markers(w, &markers)
}

/// A text summary: one line per scale, the limit, the warnings.
pub fn write_text(w: &mut dyn Write, report: &SweepReport, problem: &str) -> io::Result<()> {
    let num = |v: Option<f64>| v.map(|x| format!("{x:.6}")).unwrap_or_else(|| "-".into());
    writeln!(
        w,
        "{problem}: robust {} sweep over {} scales",
        method_name(report.method),
        report.points.len()
    )?;
    writeln!(
        w,
        "{:>10}  {:<18} {:>14} {:>14} {:>14} {:>6} {:>9}  {:>14} {:>10}",
        "scale",
        "status",
        "gamma",
        "gamma_best",
        "verified",
        "solves",
        "seconds",
        "best bound",
        "from scale"
    )?;
    for p in &report.points {
        writeln!(
            w,
            "{:>10.4}  {:<18} {:>14} {:>14} {:>14} {:>6} {:>9.3}  {:>14} {:>10}",
            p.scale,
            status_str(p.status),
            num(p.gamma),
            num(p.gamma_best),
            num(p.verified_norm),
            p.solves,
            p.seconds,
            num(p.gamma_bound),
            match p.bound_from {
                Some(s) if s == p.scale => "own".to_string(),
                Some(s) => format!("{s:.4}"),
                None => "-".into(),
            }
        )?;
    }
    let l = &report.limit;
    match l.kind {
        LimitKind::Bisected => writeln!(
            w,
            "largest feasible scale: {} (not feasible at {}, {} bisection probes)",
            num(l.largest_feasible),
            num(l.smallest_not_feasible),
            l.probes.len()
        )?,
        LimitKind::AboveGrid => writeln!(
            w,
            "feasible at every scale: the limit is at least {}",
            num(l.largest_feasible)
        )?,
        LimitKind::BelowGrid => writeln!(
            w,
            "infeasible at every scale: the limit is below {}",
            num(l.smallest_not_feasible)
        )?,
    }
    writeln!(
        w,
        "best bound: the smallest verified gamma of the designs at this and every larger scale (a design for a larger box holds on every smaller one)"
    )?;
    if report.monotone {
        writeln!(
            w,
            "the best verified bound is non-decreasing in the scale, and no design contradicts another"
        )?;
    }
    for note in &report.notes {
        writeln!(w, "note: {note}")?;
    }
    for warning in &report.warnings {
        writeln!(w, "warning: {warning}")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::sweep::{FeasibilityLimit, SweepPoint};
    use crate::synth::SynthStatus;

    fn report() -> SweepReport {
        let p = |scale: f64, g: Option<f64>| SweepPoint {
            scale,
            status: if g.is_some() {
                SynthStatus::Optimal
            } else {
                SynthStatus::Infeasible
            },
            gamma: g,
            gamma_best: None,
            gamma_lower: None,
            verified_norm: g,
            gamma_bound: g,
            bound_from: g.map(|_| scale),
            bound_norm: g,
            solves: 2,
            seconds: 0.5,
            message: "m, with comma".into(),
            k: None,
        };
        SweepReport {
            method: Method::H2,
            points: vec![p(0.5, Some(1.0)), p(1.0, Some(2.0)), p(1.5, None)],
            limit: FeasibilityLimit {
                kind: LimitKind::Bisected,
                largest_feasible: Some(1.25),
                smallest_not_feasible: Some(1.2505),
                probes: Vec::new(),
            },
            monotone: true,
            monotone_rtol: 6e-4,
            warnings: Vec::new(),
            notes: Vec::new(),
        }
    }

    #[test]
    fn csv_has_one_row_per_scale() {
        let mut out = Vec::new();
        write_csv(&mut out, &report()).unwrap();
        let mut rd = csv::Reader::from_reader(out.as_slice());
        let rows: Vec<csv::StringRecord> = rd.records().map(Result::unwrap).collect();
        assert_eq!(rows.len(), 3);
        assert_eq!(&rows[2][1], "infeasible");
        assert_eq!(&rows[2][2], "");
        assert_eq!(rows[1][2].parse::<f64>().unwrap(), 2.0);
        assert_eq!(&rows[0][7], "m, with comma");
        assert_eq!(rows[1][8].parse::<f64>().unwrap(), 2.0);
        assert_eq!(rows[1][9].parse::<f64>().unwrap(), 1.0);
        assert_eq!(&rows[2][8], "");
    }

    #[test]
    fn svg_marks_the_infeasible_scale_and_the_limit() {
        let mut out = Vec::new();
        write_svg(&mut out, &report(), "p").unwrap();
        let s = String::from_utf8(out).unwrap();
        assert!(s.contains("no robust controller") && s.contains("feasibility limit 1.2500"));
        // 2 feasible circles + 1 cross + 1 limit circle, each also once in the legend (3 entries).
        assert_eq!(s.matches(r#"class="marker""#).count(), 4 + 3);
        assert_eq!(s.matches("<polyline").count(), 1);
    }
}
