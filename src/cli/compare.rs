//! `lmisyn compare PROBLEM [--method h2|hinf|both] [--json] [--out DIR]`.

use super::args::{CompareArgs, CompareMethodArg};
use super::exit::{CliResult, ExitCode};
use super::option_flag::option_error;
use super::{load, output};
use lmisyn::compare::{compare, Comparison};
use lmisyn::problem::gain_file::write_gain;
use lmisyn::report::compare_text::write_comparison;
use lmisyn::riccati::BaselineOptions;
use lmisyn::synth::{Method, SynthOptions};
use serde::Serialize;
use std::io::Write;

#[derive(Serialize)]
struct CompareJson<'a> {
    problem: &'a str,
    comparisons: &'a [Comparison],
}

/// 0 when every LMI design returned a verified gain; else the worst synthesis exit code (a
/// Riccati design that does not apply to the plant is reported, not an error).
fn exit_code(comparisons: &[Comparison]) -> ExitCode {
    comparisons
        .iter()
        .map(|c| match &c.lmi {
            Some(r) => super::synth::exit_code(r),
            None => ExitCode::BadInput,
        })
        .max_by_key(|c| *c as i32)
        .unwrap_or(ExitCode::Success)
}

pub fn run(args: CompareArgs) -> CliResult {
    let problem = load::problem(&args.problem)?;
    let methods = match args.method {
        CompareMethodArg::H2 => vec![Method::H2],
        CompareMethodArg::Hinf => vec![Method::Hinf],
        CompareMethodArg::Both => vec![Method::H2, Method::Hinf],
    };
    let synth = SynthOptions {
        backoff: args.backoff,
        ..SynthOptions::default()
    };
    synth
        .validate()
        .map_err(|e| option_error::<CompareArgs>(&e))?;
    let mut riccati = BaselineOptions::default();
    riccati.hinf.backoff = args.backoff;
    let comparisons: Vec<Comparison> = methods
        .iter()
        .map(|&m| compare(&problem.plant, m, &synth, &riccati))
        .collect();
    if let Some(dir) = &args.out {
        for c in &comparisons {
            let tag = match c.method {
                Method::H2 => "h2",
                Method::Hinf => "hinf",
            };
            if let Some(k) = c.lmi.as_ref().and_then(|r| r.k.as_ref()) {
                output::write_atomic(&dir.join(format!("K_lmi_{tag}.csv")), |w| write_gain(w, k))?;
            }
            if let Some(r) = &c.riccati {
                output::write_atomic(&dir.join(format!("K_riccati_{tag}.csv")), |w| {
                    write_gain(w, &r.k)
                })?;
            }
        }
        output::write_json(
            &dir.join("compare.json"),
            &CompareJson {
                problem: &problem.name,
                comparisons: &comparisons,
            },
        )?;
    }
    if args.json {
        output::print_json(&CompareJson {
            problem: &problem.name,
            comparisons: &comparisons,
        })?;
    } else {
        let mut w = std::io::stdout().lock();
        for c in &comparisons {
            output::stdout_result(
                write_comparison(&mut w, &problem.name, c).and_then(|_| writeln!(w)),
            )?;
        }
    }
    // A method whose LMI design could not be run (exit 2, e.g. H2 with D11 ≠ 0) is an input
    // error: its reason goes to stderr too, not only into the table or the JSON object.
    for c in &comparisons {
        if let (None, Some(e)) = (&c.lmi, &c.lmi_error) {
            eprintln!(
                "lmisyn: error: {}: {} LMI design: {e}",
                args.problem.display(),
                match c.method {
                    Method::H2 => "H2",
                    Method::Hinf => "H-infinity",
                }
            );
        }
    }
    Ok(exit_code(&comparisons))
}
