//! `lmisyn analyze PROBLEM [--gain K.csv [--worst-case [--starts N] [--seed S]]] [--json]`.
//!
//! Exit 0 when the analysis ran, whatever it found (the worst-case verdict is in the output); 2
//! bad input; 3 numerical failure.

use super::args::AnalyzeArgs;
use super::exit::{CliError, CliResult, ExitCode};
use super::{load, output};
use lmisyn::analysis::{
    analyze_gain, analyze_open_loop, analyze_worst_case, GainAnalysis, OpenLoopAnalysis,
    WorstCaseAnalysis, WorstCaseError, WorstCaseOptions,
};
use lmisyn::plant::UncertainPlant;
use lmisyn::report::analysis_text;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

#[derive(Serialize)]
struct AnalyzeJson<'a> {
    problem: &'a str,
    n_states: usize,
    n_inputs: usize,
    n_disturbances: usize,
    n_outputs: usize,
    parameters: Vec<&'a str>,
    vertex_count: u64,
    #[serde(flatten)]
    open_loop: &'a OpenLoopAnalysis,
    #[serde(skip_serializing_if = "Option::is_none")]
    gain: Option<Vec<Vec<f64>>>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    closed: Option<&'a GainAnalysis>,
    #[serde(skip_serializing_if = "Option::is_none")]
    worst_case: Option<&'a WorstCaseAnalysis>,
}

/// A box too large to enumerate is bad input (exit 2); any other analysis error is numerical.
fn analysis_error(e: lmisyn::analysis::AnalysisError) -> CliError {
    match e {
        lmisyn::analysis::AnalysisError::TooManyVertices { .. } => CliError::bad_input(e),
        e => CliError::numerical(e),
    }
}

/// A box too large to enumerate or a bad option is bad input (exit 2); any other failure is
/// numerical.
pub fn worst_case_error(e: WorstCaseError) -> CliError {
    match e {
        WorstCaseError::Analysis(e) => analysis_error(e),
        e @ WorstCaseError::InvalidOption { .. } => CliError::bad_input(e),
        e => CliError::numerical(e),
    }
}

/// The instant `seconds` from now; a budget that is not positive and finite is bad input.
pub fn deadline_after(seconds: f64) -> Result<std::time::Instant, CliError> {
    if !(seconds > 0.0 && seconds.is_finite() && seconds < 1e9) {
        return Err(CliError::bad_input(anyhow::anyhow!(
            "--time-limit must be a positive number of seconds, found {seconds}"
        )));
    }
    Ok(std::time::Instant::now() + std::time::Duration::from_secs_f64(seconds))
}

pub fn run(args: AnalyzeArgs) -> CliResult {
    let problem = load::problem(&args.problem)?;
    let plant = &problem.plant;
    let open_loop = analyze_open_loop(plant).map_err(analysis_error)?;
    let gain = args
        .gain
        .as_deref()
        .map(|g| load::gain(g, &plant.nominal))
        .transpose()?;
    let closed = gain
        .as_ref()
        .map(|k| analyze_gain(plant, k))
        .transpose()
        .map_err(analysis_error)?;
    let worst_case = match (&gain, args.worst_case) {
        (Some(k), true) => {
            let options = WorstCaseOptions {
                quasi_random_starts: args.starts,
                seed: args.seed,
                deadline: Some(deadline_after(args.time_limit)?),
                ..WorstCaseOptions::default()
            };
            Some(analyze_worst_case(plant, k, &options).map_err(worst_case_error)?)
        }
        _ => None,
    };
    if args.json {
        output::print_json(&AnalyzeJson {
            problem: &problem.name,
            n_states: plant.nominal.n_states(),
            n_inputs: plant.nominal.n_inputs(),
            n_disturbances: plant.nominal.n_disturbances(),
            n_outputs: plant.nominal.n_outputs(),
            parameters: plant.parameters.iter().map(|p| p.name.as_str()).collect(),
            vertex_count: plant.vertex_count(),
            open_loop: &open_loop,
            gain: gain
                .as_ref()
                .map(|k| k.row_iter().map(|r| r.iter().copied().collect()).collect()),
            closed: closed.as_ref(),
            worst_case: worst_case.as_ref(),
        })?;
    } else {
        let mut w = std::io::stdout().lock();
        output::stdout_result(render_text(
            &mut w,
            &problem.name,
            plant,
            &open_loop,
            closed.as_ref(),
            args.gain.as_deref(),
            worst_case.as_ref(),
        ))?;
    }
    Ok(ExitCode::Success)
}

fn render_text(
    w: &mut dyn Write,
    name: &str,
    plant: &UncertainPlant,
    open_loop: &OpenLoopAnalysis,
    closed: Option<&GainAnalysis>,
    gain_path: Option<&Path>,
    worst_case: Option<&WorstCaseAnalysis>,
) -> std::io::Result<()> {
    analysis_text::write_header(w, name, plant)?;
    match (closed, gain_path) {
        (Some(ga), Some(path)) => {
            writeln!(w, "gain {} (u = -K x)", path.display())?;
            writeln!(
                w,
                "open-loop eigenvalues: {}",
                lmisyn::report::format::complex_list(&open_loop.open_loop_eigenvalues, 5)
            )?;
            analysis_text::write_gain_analysis(w, plant, ga)?;
            match worst_case {
                Some(wc) => analysis_text::write_worst_case(w, plant, wc),
                None => Ok(()),
            }
        }
        _ => analysis_text::write_open_loop(w, plant, open_loop),
    }
}
