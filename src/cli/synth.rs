//! `lmisyn synth PROBLEM --method h2|hinf ...`.

use super::args::{LyapunovArg, SearchArg, SynthArgs, SynthMethodArg, VerticesArg};
use super::exit::{CliError, CliResult, ExitCode};
use super::option_flag::option_error;
use super::progress::SynthProgress;
use super::{load, output};
use lmisyn::analysis::Spectrum;
use lmisyn::problem::gain_file::write_gain;
use lmisyn::report::synth_text::write_synth;
use lmisyn::synth::{
    synthesize_with_channel, GammaSearch, Lyapunov, Method, Objective, Region, SynthOptions,
    SynthResult, SynthStatus, VertexStrategy,
};

/// The objective of `--method` with its weights; the weights only go with `mixed`.
fn objective(args: &SynthArgs) -> Result<Objective, CliError> {
    let mixed_flags = [
        ("--hinf-weight", args.hinf_weight.is_some()),
        ("--h2-weight", args.h2_weight.is_some()),
        ("--hinf-bound", args.hinf_bound.is_some()),
    ];
    if args.method != SynthMethodArg::Mixed {
        if let Some((flag, _)) = mixed_flags.iter().find(|(_, given)| *given) {
            return Err(CliError::bad_input(anyhow::anyhow!(
                "{flag}: expected --method mixed (it weighs the two norms of a mixed design)"
            )));
        }
    }
    Ok(match args.method {
        SynthMethodArg::H2 | SynthMethodArg::Hinf => Objective::Norm,
        SynthMethodArg::Place => Objective::Place,
        SynthMethodArg::Mixed => match args.hinf_bound {
            Some(g0) => {
                if args.hinf_weight.is_some() || args.h2_weight.is_some() {
                    return Err(CliError::bad_input(anyhow::anyhow!(
                        "--hinf-bound: expected without --hinf-weight/--h2-weight (it minimises the H2 bound under gamma <= G0)"
                    )));
                }
                Objective::H2UnderHinfBound { hinf_bound: g0 }
            }
            None => Objective::Mixed {
                hinf_weight: args.hinf_weight.unwrap_or(1.0),
                h2_weight: args.h2_weight.unwrap_or(1.0),
            },
        },
    })
}

/// The `--region` strings, parsed (exit 2 naming the flag and the text).
fn regions(args: &SynthArgs) -> Result<Vec<Region>, CliError> {
    args.regions
        .iter()
        .map(|s| {
            Region::parse(s).map_err(|e| CliError::bad_input(anyhow::anyhow!("--region {s}: {e}")))
        })
        .collect()
}

/// Validated options from the raw flags.
pub fn options(args: &SynthArgs) -> Result<SynthOptions, CliError> {
    let deadline = args
        .time_limit
        .map(lmisyn::synth::deadline_after)
        .transpose()
        .map_err(|e| option_error::<SynthArgs>(&e))?;
    let o = SynthOptions {
        method: match args.method {
            SynthMethodArg::H2 => Method::H2,
            SynthMethodArg::Hinf | SynthMethodArg::Mixed | SynthMethodArg::Place => Method::Hinf,
        },
        objective: objective(args)?,
        regions: regions(args)?,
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
        lyapunov: match args.lyapunov {
            LyapunovArg::Common => Lyapunov::Common,
            LyapunovArg::Vertex => Lyapunov::Vertex,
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
    let mut options = options(&args)?;
    // The file's regions first, then the command line's: all of them are imposed.
    options.regions = problem
        .regions
        .iter()
        .copied()
        .chain(options.regions.iter().copied())
        .collect();
    if let Some(dir) = &args.out {
        output::prepare_output_dir("--out", dir)?;
    }
    if let Some(dir) = &args.dump_sdp {
        output::prepare_output_dir("--dump-sdp", dir)?;
    }
    let mut progress = SynthProgress::new(args.quiet || args.json, args.dump_sdp.clone());
    progress.trace = args.trace;
    let result = synthesize_with_channel(
        &problem.plant,
        problem.h2_channel.as_ref(),
        &options,
        &mut progress,
    );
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
