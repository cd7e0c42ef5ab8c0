//! `lmisyn sweep PROBLEM --scale START:STOP:STEPS [--method h2|hinf] [--out DIR] [--json]`.
//!
//! Robust synthesis at each scale of the box, the largest feasible scale (bisection to relative
//! 1e-3 between the last feasible and first infeasible grid scale) and a monotonicity check of γ.
//! With `--out DIR`: `sweep.csv`, `sweep.svg`, `sweep.json` (the `--json` object), atomically.
//! Warnings (γ decreasing with the scale beyond tolerance, feasibility regained, numerical
//! failures) are in the text and JSON output, and on stderr.
//!
//! Exit 0 when the sweep ran (infeasible scales are a result, not an error); 2 on bad input
//! (unreadable problem, no uncertainty to scale, bad grid, H2 with D11 ≠ 0).

use super::args::{LyapunovArg, MethodArg, SweepArgs};
use super::exit::{CliError, CliResult, ExitCode};
use super::{load, output};
use anyhow::anyhow;
use indicatif::{ProgressBar, ProgressStyle};
use lmisyn::batch::{sweep, sweep_output, ScaleGrid, SweepOptions, SweepPoint, SweepReport};
use lmisyn::synth::{Lyapunov, Method, SynthOptions};
use serde::Serialize;
use std::io::{IsTerminal, Write};

#[derive(Serialize)]
struct SweepJson<'a> {
    problem: &'a str,
    file: String,
    grid: Vec<f64>,
    /// The Lyapunov certificate of every design (`common` or `vertex`).
    lyapunov: &'static str,
    /// The largest scale at which robust synthesis was found feasible (the bisected limit, or the
    /// largest grid scale when all are feasible; `null` when none is).
    feasibility_limit: Option<f64>,
    #[serde(flatten)]
    report: &'a SweepReport,
}

pub fn run(args: SweepArgs) -> CliResult {
    let problem = load::problem(&args.problem)?;
    let file = args.problem.display().to_string();
    if problem.plant.n_parameters() == 0 {
        return Err(CliError::bad_input(anyhow!(
            "{file}: no [[uncertainty]] parameters: there is no box to scale"
        )));
    }
    let grid: ScaleGrid = args.scale.parse().map_err(|e| {
        CliError::bad_input(anyhow!(
            "--scale {}",
            lmisyn::report::format::error_chain(&e)
        ))
    })?;
    let method = match args.method {
        MethodArg::H2 => Method::H2,
        MethodArg::Hinf => Method::Hinf,
    };
    let options = SweepOptions {
        synth: SynthOptions {
            method,
            lyapunov: match args.lyapunov {
                LyapunovArg::Common => Lyapunov::Common,
                LyapunovArg::Vertex => Lyapunov::Vertex,
            },
            ..SynthOptions::default()
        },
        ..SweepOptions::default()
    };
    let bar = (!args.quiet && !args.json && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::new_spinner();
        if let Ok(style) =
            ProgressStyle::with_template("{spinner} [{elapsed}] {pos} designs; {msg}")
        {
            b.set_style(style);
        }
        b.enable_steady_tick(std::time::Duration::from_millis(120));
        b
    });
    let tick = |p: &SweepPoint| {
        if let Some(b) = &bar {
            b.inc(1);
            b.set_message(format!("scale {:.4}: {}", p.scale, p.status));
        }
    };
    let report = sweep(&problem.plant, &grid, &options, &tick);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = report.map_err(|e| {
        CliError::bad_input(anyhow!(
            "{file}: {}",
            lmisyn::report::format::error_chain(&e)
        ))
    })?;
    let json = SweepJson {
        problem: &problem.name,
        file: file.clone(),
        grid: grid.scales(),
        lyapunov: options.synth.lyapunov.as_str(),
        feasibility_limit: report.limit.largest_feasible,
        report: &report,
    };
    if let Some(dir) = &args.out {
        output::write_atomic(&dir.join("sweep.csv"), |w| {
            sweep_output::write_csv(w, &report)
        })?;
        output::write_atomic(&dir.join("sweep.svg"), |w| {
            sweep_output::write_svg(w, &report, &problem.name)
        })?;
        output::write_json(&dir.join("sweep.json"), &json)?;
    }
    if args.json {
        for w in &report.warnings {
            eprintln!("lmisyn: warning: {w}");
        }
        output::print_json(&json)?;
    } else {
        let mut w = std::io::stdout().lock();
        output::stdout_result(
            sweep_output::write_text(&mut w, &report, &problem.name).and_then(|_| w.flush()),
        )?;
    }
    Ok(ExitCode::Success)
}
