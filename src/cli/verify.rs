//! `lmisyn verify PROBLEM (--gain K.csv | --result R.json) [--samples N] [--seed S]
//! [--model linear|nonlinear] [--no-worst-case] [--json] [--out DIR]`.
//!
//! Exit 0 when every run meets every spec, 1 when some run fails a spec or diverges (the report
//! is still printed), 2 on bad input. The report ends with the worst-case analysis over the whole
//! box (as `analyze --worst-case`, seeded with `--seed`, but with the common-P certificate only,
//! bisected to 1e-3 and without a time budget, so that the report is reproducible); its verdict
//! does not change the exit code. With `--out DIR`: `runs.csv` streamed while the runs
//! complete (to a temp file renamed at the end), `verify.json` (the `--json` object) and one SVG
//! per plotted signal (`position.svg`, `yaw.svg`, `pitch.svg`, `T1.svg`, `T2.svg` for the TWIP).

use super::args::{ModelArg, VerifyArgs};
use super::exit::{CliError, CliResult, ExitCode};
use super::{load, output};
use anyhow::anyhow;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lmisyn::plant::Plant;
use lmisyn::problem::Problem;
use lmisyn::verify::csv::CsvLayout;
use lmisyn::verify::{
    plots, resolve_spec, text, verify, Aggregates, Model, Names, RunRecord, VerifyError,
    VerifyOptions, VerifyReport,
};
use nalgebra::DMatrix;
use serde::Serialize;
use std::io::{IsTerminal, Write};
use std::path::Path;

#[derive(Serialize)]
struct VerifyJson<'a> {
    problem: &'a str,
    gain_source: String,
    #[serde(rename = "K")]
    k: Vec<Vec<f64>>,
    model: Model,
    parameters: &'a [String],
    seed: u64,
    vertices: u64,
    samples: usize,
    pass: bool,
    /// Number of runs (nominal + vertices + samples).
    runs: usize,
    passed: usize,
    /// Number of runs that fail some spec (including diverged ones).
    failed: usize,
    diverged: usize,
    violations: &'a std::collections::BTreeMap<String, usize>,
    worst: &'a lmisyn::verify::WorstRuns,
    nominal: &'a RunRecord,
    /// The first failing runs, in run order.
    failed_runs: &'a [RunRecord],
    spec: &'a lmisyn::sim::SimSpec,
    /// The worst case over the whole box (`analyze --worst-case`); absent with --no-worst-case.
    #[serde(skip_serializing_if = "Option::is_none")]
    worst_case: Option<&'a lmisyn::analysis::WorstCaseAnalysis>,
}

/// Reads the gain `K` (array of rows) from a synthesis result JSON.
fn gain_from_result(path: &Path, plant: &Plant) -> Result<DMatrix<f64>, CliError> {
    let file = path.display().to_string();
    let bad = |msg: String| CliError::bad_input(anyhow!("{file}: {msg}"));
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("cannot read: {e}")))?;
    let value: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
    let rows = value
        .get("K")
        .and_then(|k| k.as_array())
        .ok_or_else(|| bad("field `K` missing or not an array of rows".into()))?;
    let mut data: Vec<Vec<f64>> = Vec::with_capacity(rows.len());
    for (i, row) in rows.iter().enumerate() {
        let row = row
            .as_array()
            .ok_or_else(|| bad(format!("field `K[{i}]` must be an array of numbers")))?;
        let mut r = Vec::with_capacity(row.len());
        for (j, v) in row.iter().enumerate() {
            match v.as_f64() {
                Some(x) if x.is_finite() => r.push(x),
                _ => {
                    return Err(bad(format!(
                        "field `K[{i}][{j}]` must be a finite number, found {v}"
                    )))
                }
            }
        }
        data.push(r);
    }
    let (nu, nx) = (plant.n_inputs(), plant.n_states());
    if data.len() != nu || data.iter().any(|r| r.len() != nx) {
        let cols = data.first().map_or(0, Vec::len);
        return Err(bad(format!(
            "field `K` must be {nu}x{nx} (inputs x states of the problem), found {}x{cols}",
            data.len()
        )));
    }
    Ok(DMatrix::from_fn(nu, nx, |i, j| data[i][j]))
}

/// Every [`VerifyError`] is bad input (or an unwritable output), exit 2.
fn map_error(file: &str, e: VerifyError) -> CliError {
    CliError::bad_input(anyhow!(
        "{file}: {}",
        lmisyn::report::format::error_chain(&e)
    ))
}

fn progress_bar(total: u64) -> ProgressBar {
    if !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) =
        ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} runs ({eta})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

fn to_json<'a>(
    problem: &'a Problem,
    names: &'a Names,
    source: &str,
    k: &DMatrix<f64>,
    report: &'a VerifyReport,
    worst_case: Option<&'a lmisyn::analysis::WorstCaseAnalysis>,
) -> VerifyJson<'a> {
    let a: &Aggregates = &report.aggregates;
    VerifyJson {
        problem: &problem.name,
        gain_source: source.to_string(),
        k: k.row_iter().map(|r| r.iter().copied().collect()).collect(),
        model: report.model,
        parameters: &names.parameters,
        seed: report.seed,
        vertices: report.vertices,
        samples: report.samples,
        pass: a.all_pass(),
        runs: a.runs,
        passed: a.passed,
        failed: a.failed,
        diverged: a.diverged,
        violations: &a.violations,
        worst: &a.worst,
        nominal: &report.nominal,
        failed_runs: &report.failed_runs,
        spec: &report.spec,
        worst_case,
    }
}

pub fn run(args: VerifyArgs) -> CliResult {
    let problem = load::problem(&args.problem)?;
    let nominal = &problem.plant.nominal;
    let (k, source) = match (&args.gain, &args.result) {
        (Some(g), _) => (load::gain(g, nominal)?, g.display().to_string()),
        (None, Some(r)) => (gain_from_result(r, nominal)?, r.display().to_string()),
        (None, None) => {
            return Err(CliError::bad_input(anyhow!(
                "give --gain K.csv or --result R.json"
            )))
        }
    };
    let file = args.problem.display().to_string();
    let model = match args.model {
        ModelArg::Linear => Model::Linear,
        ModelArg::Nonlinear => Model::Nonlinear,
    };
    if model == Model::Nonlinear && problem.twip.is_none() {
        return Err(CliError::bad_input(anyhow!(
            "{file}: {}",
            VerifyError::NonlinearNeedsTwip
        )));
    }
    let spec = resolve_spec(&problem).map_err(|e| {
        CliError::bad_input(anyhow!(
            "{file}: {}",
            lmisyn::report::format::error_chain(&e)
        ))
    })?;
    let names = Names::of(&problem);
    let options = VerifyOptions {
        samples: args.samples,
        seed: args.seed,
        model,
        ..VerifyOptions::default()
    };
    let total = 1 + problem
        .plant
        .vertex_count()
        .saturating_add(args.samples as u64);
    let bar = progress_bar(total);
    let tick = |n: u64| bar.inc(n);

    let report = match &args.out {
        None => verify(&problem, &k, &options, &mut |_| Ok(()), &tick)
            .map_err(|e| map_error(&file, e))?,
        Some(dir) => {
            let layout = CsvLayout::new(names.clone(), spec.channels.clone());
            let mut result: Option<Result<VerifyReport, VerifyError>> = None;
            let written = output::write_atomic(&dir.join("runs.csv"), |w| {
                layout.write_header(w)?;
                result = Some(verify(
                    &problem,
                    &k,
                    &options,
                    &mut |rec| layout.write_row(w, rec),
                    &tick,
                ));
                match &result {
                    Some(Ok(_)) => Ok(()),
                    // No runs.csv is left behind: the temp file is dropped.
                    _ => Err(std::io::Error::other("verification did not complete")),
                }
            });
            match result {
                Some(Err(e)) => return Err(map_error(&file, e)),
                Some(Ok(report)) => {
                    written?;
                    report
                }
                None => {
                    return Err(written
                        .err()
                        .unwrap_or_else(|| CliError::bad_input(anyhow!("runs.csv not written"))))
                }
            }
        }
    };
    bar.finish_and_clear();

    let worst_case = if args.no_worst_case {
        None
    } else {
        Some(
            lmisyn::analysis::analyze_worst_case(
                &problem.plant,
                &k,
                &lmisyn::analysis::WorstCaseOptions {
                    seed: args.seed,
                    vertex_certificate: false,
                    tolerance: 1e-3,
                    ..Default::default()
                },
            )
            .map_err(super::analyze::worst_case_error)?,
        )
    };
    let json = to_json(&problem, &names, &source, &k, &report, worst_case.as_ref());
    if let Some(dir) = &args.out {
        output::write_json(&dir.join("verify.json"), &json)?;
        for fig in plots::figures(&report, &names) {
            output::write_atomic(&dir.join(format!("{}.svg", fig.stem)), |w| {
                fig.plot.write_svg(w)
            })?;
        }
    }
    if args.json {
        output::print_json(&json)?;
    } else {
        let mut w = std::io::stdout().lock();
        output::stdout_result(
            text::write_summary(&mut w, &problem.name, &source, &names, &report)
                .and_then(|_| match &worst_case {
                    Some(wc) => {
                        lmisyn::report::analysis_text::write_worst_case(&mut w, &problem.plant, wc)
                    }
                    None => Ok(()),
                })
                .and_then(|_| w.flush()),
        )?;
    }
    Ok(if report.aggregates.all_pass() {
        ExitCode::Success
    } else {
        ExitCode::Infeasible
    })
}
