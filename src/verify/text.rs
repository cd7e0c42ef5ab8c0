//! The human-readable verification summary: counts, verdict, and a table of the nominal value
//! and the worst run (with its δ) for every metric. Renders to any writer.

use super::aggregate::Worst;
use super::driver::{Model, VerifyReport};
use super::names::Names;
use std::io::{self, Write};

fn show(v: Option<f64>, scale: f64) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{:.4}", x * scale),
        Some(x) => x.to_string(),
        None => "never".into(),
    }
}

fn row(
    w: &mut dyn Write,
    names: &Names,
    metric: &str,
    nominal: Option<f64>,
    worst: Option<&Worst>,
    scale: f64,
) -> io::Result<()> {
    match worst {
        Some(wr) => writeln!(
            w,
            "  {metric:<30} {:>10} {:>10}  {:<13} {}",
            show(nominal, scale),
            show(wr.value, scale),
            wr.run.to_string(),
            names.describe_delta(&wr.delta)
        ),
        None => writeln!(w, "  {metric:<30} {:>10} {:>10}", show(nominal, scale), "-"),
    }
}

/// Writes the summary of `report`.
pub fn write_summary(
    w: &mut dyn Write,
    problem: &str,
    gain: &str,
    names: &Names,
    report: &VerifyReport,
) -> io::Result<()> {
    let a = &report.aggregates;
    let spec = &report.spec;
    let model = match report.model {
        Model::Linear => "linear",
        Model::Nonlinear => "nonlinear",
    };
    writeln!(w, "verify {problem}: gain {gain} (u = -K x), {model} model")?;
    writeln!(
        w,
        "runs: {} = 1 nominal + {} vertices + {} samples (seed {})",
        a.runs, report.vertices, report.samples, report.seed
    )?;
    let chans: Vec<&str> = spec
        .channels
        .iter()
        .map(|&s| names.states[s].key.as_str())
        .collect();
    writeln!(
        w,
        "spec: settle into ±{}% within {} s on [{}]; |{}| ≤ {}°; |u| ≤ {}{}; horizon {} s",
        spec.settle_band * 100.0,
        spec.settle_time,
        chans.join(", "),
        names.states[spec.pitch_state].key,
        spec.pitch_limit_deg,
        spec.torque_limit,
        if spec.saturate {
            " (saturated)"
        } else {
            " (demand)"
        },
        spec.horizon
    )?;
    let verdict = if a.all_pass() { "PASS" } else { "FAIL" };
    writeln!(
        w,
        "result: {verdict} — {} passed, {} failed, {} diverged",
        a.passed, a.failed, a.diverged
    )?;
    if !a.violations.is_empty() {
        let list: Vec<String> = a
            .violations
            .iter()
            .map(|(k, n)| format!("{k}: {n}"))
            .collect();
        writeln!(w, "violations: {}", list.join(", "))?;
    }
    writeln!(w)?;
    writeln!(
        w,
        "  {:<30} {:>10} {:>10}  {:<13} δ of the worst run",
        "metric (completed runs)", "nominal", "worst", "worst run"
    )?;
    let n = &report.nominal;
    let ws = &a.worst;
    for c in &n.channels {
        let s = &names.states[c.state];
        let find = |list: &[super::aggregate::IndexedWorst]| {
            list.iter()
                .find(|x| x.index == c.state)
                .map(|x| x.worst.clone())
        };
        row(
            w,
            names,
            &format!("settling time {} [s]", s.key),
            c.settling_time,
            find(&ws.settling_time).as_ref(),
            1.0,
        )?;
        row(
            w,
            names,
            &format!("overshoot {} [fraction]", s.key),
            c.overshoot,
            find(&ws.overshoot).as_ref(),
            1.0,
        )?;
        let unit = if s.unit.is_empty() {
            String::new()
        } else {
            format!(" [{}]", s.unit)
        };
        row(
            w,
            names,
            &format!("|final error| {}{unit}", s.key),
            Some(c.final_error.abs()),
            find(&ws.final_error).as_ref(),
            s.scale,
        )?;
    }
    let p = &names.states[spec.pitch_state];
    let unit = if p.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", p.unit)
    };
    row(
        w,
        names,
        &format!("min {}{unit}", p.key),
        Some(n.pitch_min),
        ws.pitch_min.as_ref(),
        p.scale,
    )?;
    row(
        w,
        names,
        &format!("max {}{unit}", p.key),
        Some(n.pitch_max),
        ws.pitch_max.as_ref(),
        p.scale,
    )?;
    for i in &n.inputs {
        let key = &names.inputs[i.input].key;
        let find = |list: &[super::aggregate::IndexedWorst]| {
            list.iter()
                .find(|x| x.index == i.input)
                .map(|x| x.worst.clone())
        };
        row(
            w,
            names,
            &format!("peak |{key}| demanded"),
            Some(i.peak_demand),
            find(&ws.peak_u).as_ref(),
            1.0,
        )?;
        row(
            w,
            names,
            &format!("time |{key}| > limit [s]"),
            Some(i.time_saturated),
            find(&ws.time_saturated).as_ref(),
            1.0,
        )?;
    }
    if !report.failed_runs.is_empty() {
        writeln!(w)?;
        writeln!(w, "first failing runs:")?;
        for r in &report.failed_runs {
            let why: Vec<String> = r.violations.iter().map(|v| v.to_string()).collect();
            writeln!(
                w,
                "  {:<13} {}: {}",
                r.id.to_string(),
                names.describe_delta(&r.delta),
                why.join("; ")
            )?;
        }
    }
    Ok(())
}
