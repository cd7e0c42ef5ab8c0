//! `lmisyn riccati PROBLEM --method h2|hinf [--backoff B] [--json] [--out DIR]`: the Riccati
//! baseline on the nominal plant ([`lmisyn::riccati::riccati_baseline`]), verified by the
//! analysis code. Exit codes: 0 verified gain; 1 no stabilising controller ((A, B2) not
//! stabilisable); 2 bad input, or a plant outside the Riccati route's assumptions (D11 ≠ 0,
//! D12 rank deficient, ...; the message points to `lmisyn synth`); 3 numerical failure, including
//! a gain the analysis code does not verify. With `--json` a failure with code 1 or 3 still prints
//! one object (`status` `infeasible` | `numerical_failure`, `reason`, `gamma` = null, `K` = null).
//! `--out DIR` writes `K.csv` (gain file contract), `P.csv` and `result.json`, each atomically.

use super::args::{MethodArg, RiccatiArgs};
use super::exit::{CliError, CliResult, ExitCode};
use super::{load, output};
use lmisyn::problem::gain_file::write_gain;
use lmisyn::report::riccati_text;
use lmisyn::riccati::{
    riccati_baseline, BaselineError, BaselineOptions, FailureKind, RiccatiResult,
};
use lmisyn::Method;
use serde::Serialize;

#[derive(Serialize)]
struct RiccatiJson<'a> {
    problem: &'a str,
    /// The Riccati design ignores the uncertainty box: true when the file has one.
    nominal_only: bool,
    #[serde(flatten)]
    result: &'a RiccatiResult,
}

#[derive(Serialize)]
struct FailureJson<'a> {
    problem: &'a str,
    method: &'static str,
    objective: Method,
    status: &'static str,
    reason: String,
    gamma: Option<f64>,
    gamma_lower: Option<f64>,
    #[serde(rename = "K")]
    k: Option<()>,
    verified: Option<()>,
}

/// `--backoff` must be a positive finite number.
fn options(args: &RiccatiArgs) -> Result<BaselineOptions, CliError> {
    let mut o = BaselineOptions::default();
    if let Some(b) = args.backoff {
        if !(b > 0.0 && b.is_finite()) {
            return Err(CliError::bad_input(anyhow::anyhow!(
                "--backoff: expected a positive finite number, got {b}"
            )));
        }
        o.hinf.backoff = b;
    }
    Ok(o)
}

fn failure(name: &str, objective: Method, e: BaselineError, json: bool) -> CliError {
    let (code, status) = match e.kind() {
        FailureKind::NotApplicable => (ExitCode::BadInput, None),
        FailureKind::Infeasible => (ExitCode::Infeasible, Some("infeasible")),
        FailureKind::Numerical => (ExitCode::NumericalFailure, Some("numerical_failure")),
    };
    let mut reason = lmisyn::report::format::error_chain(&e);
    if code != ExitCode::NumericalFailure && !reason.contains("lmisyn synth") {
        reason.push_str("; the LMI route (lmisyn synth) does not need the Riccati assumptions");
    }
    if let (true, Some(status)) = (json, status) {
        let body = FailureJson {
            problem: name,
            method: "riccati",
            objective,
            status,
            reason: reason.clone(),
            gamma: None,
            gamma_lower: None,
            k: None,
            verified: None,
        };
        if let Err(e) = output::print_json(&body) {
            return e;
        }
    }
    CliError {
        code,
        error: anyhow::anyhow!("{name}: {reason}"),
    }
}

pub fn run(args: RiccatiArgs) -> CliResult {
    let problem = load::problem(&args.problem)?;
    let options = options(&args)?;
    let objective = match args.method {
        MethodArg::H2 => Method::H2,
        MethodArg::Hinf => Method::Hinf,
    };
    let result = riccati_baseline(&problem.plant.nominal, objective, &options)
        .map_err(|e| failure(&problem.name, objective, e, args.json))?;
    if let Some(dir) = &args.out {
        output::write_atomic(&dir.join("K.csv"), |w| write_gain(w, &result.k))?;
        output::write_atomic(&dir.join("P.csv"), |w| write_gain(w, &result.p))?;
        output::write_json(
            &dir.join("result.json"),
            &wire(&problem.name, &problem, &result),
        )?;
    }
    if args.json {
        output::print_json(&wire(&problem.name, &problem, &result))?;
    } else {
        let mut w = std::io::stdout().lock();
        output::stdout_result(riccati_text::write_riccati(&mut w, &problem.name, &result).and_then(
            |_| {
                if problem.plant.n_parameters() > 0 {
                    use std::io::Write;
                    writeln!(
                        w,
                        "note: the {} uncertain parameters are ignored (nominal design); check the box with lmisyn analyze --gain",
                        problem.plant.n_parameters()
                    )
                } else {
                    Ok(())
                }
            },
        ))?;
    }
    Ok(ExitCode::Success)
}

fn wire<'a>(
    name: &'a str,
    problem: &lmisyn::problem::Problem,
    result: &'a RiccatiResult,
) -> RiccatiJson<'a> {
    RiccatiJson {
        problem: name,
        nominal_only: problem.plant.n_parameters() > 0,
        result,
    }
}
