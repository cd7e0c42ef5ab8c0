//! `lmisyn synth PROBLEM --method h2|hinf ...`.

use super::args::{MethodArg, SearchArg, SynthArgs, VerticesArg};
use super::exit::{CliError, CliResult, ExitCode};
use super::option_flag::option_error;
use super::progress::SynthProgress;
use super::{load, output};
use lmisyn::analysis::Spectrum;
use lmisyn::problem::gain_file::write_gain;
use lmisyn::report::synth_text::write_synth;
use lmisyn::synth::{
    synthesize, GammaSearch, Method, SynthOptions, SynthResult, SynthStatus, VertexStrategy,
};

/// Validated options from the raw flags.
pub fn options(args: &SynthArgs) -> Result<SynthOptions, CliError> {
    let deadline = args
        .time_limit
        .map(lmisyn::synth::deadline_after)
        .transpose()
        .map_err(|e| option_error::<SynthArgs>(&e))?;
    let o = SynthOptions {
        method: match args.method {
            MethodArg::H2 => Method::H2,
            MethodArg::Hinf => Method::Hinf,
        },
        nominal: args.nominal,
        search: match args.search {
            SearchArg::Dual => GammaSearch::Dual,
            SearchArg::Bisect => GammaSearch::Bisect,
            SearchArg::Direct => GammaSearch::Direct,
        },
        rtol: args.rtol,
        vertices: match args.vertices {
            VerticesArg::Active => VertexStrategy::Active,
            VerticesArg::All => VertexStrategy::All,
        },
        backoff: args.backoff,
        max_gain: args.max_gain,
        decay_rate: args.alpha,
        margin: args.margin,
        lqr_lmi: !args.no_lqr_lmi,
        deadline,
        ..SynthOptions::default()
    };
    o.validate().map_err(|e| option_error::<SynthArgs>(&e))?;
    Ok(o)
}

/// The exit code of a result.
pub fn exit_code(r: &SynthResult) -> ExitCode {
    match r.status {
        SynthStatus::Optimal | SynthStatus::Feasible => ExitCode::Success,
        SynthStatus::Infeasible => ExitCode::Infeasible,
        // No answer within the budget: like a numerical failure, nothing is claimed.
        SynthStatus::NumericalFailure | SynthStatus::TimeLimit => ExitCode::NumericalFailure,
    }
}

pub fn run(args: SynthArgs) -> CliResult {
    let problem = load::problem(&args.problem)?;
    let options = options(&args)?;
    if let Some(dir) = &args.out {
        output::prepare_output_dir("--out", dir)?;
    }
    if let Some(dir) = &args.dump_sdp {
        output::prepare_output_dir("--dump-sdp", dir)?;
    }
    let mut progress = SynthProgress::new(args.quiet || args.json, args.dump_sdp.clone());
    progress.trace = args.trace;
    let result = synthesize(&problem.plant, &options, &mut progress);
    progress.finish();
    // A request the plant cannot serve (H2 with D11 ≠ 0, too many vertices, ...) is an input
    // error of the file: the message names it, as the loader's do.
    let result = result.map_err(|e| {
        CliError::bad_input(anyhow::anyhow!(
            "{}: {}",
            args.problem.display(),
            lmisyn::report::format::error_chain(&e)
        ))
    })?;
    for e in &progress.dump_errors {
        eprintln!("lmisyn: warning: could not write SDP dump {e}");
    }
    if let Some(dir) = &args.out {
        write_outputs(dir, &result)?;
    }
    if args.json {
        output::print_json(&result)?;
    } else {
        let eig = result
            .k
            .as_ref()
            .and_then(|k| Spectrum::of(&problem.plant.nominal.closed_loop(k).a).ok());
        let mut w = std::io::stdout().lock();
        output::stdout_result(write_synth(
            &mut w,
            &problem.name,
            &result,
            eig.as_ref().map(|s| s.eigenvalues.as_slice()),
        ))?;
    }
    Ok(exit_code(&result))
}

/// `K.csv`, `X.csv` and `result.json`, each written atomically. A result without a gain (or
/// without X) removes the `K.csv` (`X.csv`) of an earlier run in the same directory: no file of
/// an earlier run survives beside a new `result.json`.
pub fn write_outputs(dir: &std::path::Path, result: &SynthResult) -> Result<(), CliError> {
    for (name, m) in [("K.csv", &result.k), ("X.csv", &result.x)] {
        let path = dir.join(name);
        match m {
            Some(m) => output::write_atomic(&path, |w| write_gain(w, m))?,
            None => match std::fs::remove_file(&path) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => {
                    return Err(CliError::bad_input(anyhow::anyhow!(
                        "{}: cannot remove the file of an earlier run: {e}",
                        path.display()
                    )))
                }
            },
        }
    }
    output::write_json(&dir.join("result.json"), result)
}
