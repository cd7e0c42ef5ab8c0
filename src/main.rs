//! `lmisyn`: a thin binary over the library. Parse flags, run the job, print, exit with the code
//! of the contract (0 ok, 1 infeasible, 2 bad input, 3 numerical failure).

mod cli;

use clap::Parser;
use cli::args::{Cli, Command};
use cli::ExitCode;

/// With `--json` anywhere on the command line, a failing exit still prints one JSON object on
/// stdout (`{"status": "bad_input" | "numerical_failure", "error": {"code", "message"}}`); the
/// message goes to stderr as well.
fn print_json_error(code: ExitCode, message: &str) {
    if !std::env::args().any(|a| a == "--json")
        || cli::output::JSON_PRINTED.load(std::sync::atomic::Ordering::SeqCst)
    {
        return;
    }
    let status = match code {
        ExitCode::BadInput => "bad_input",
        ExitCode::NumericalFailure => "numerical_failure",
        ExitCode::Infeasible => "infeasible",
        ExitCode::Success => "ok",
    };
    let v = serde_json::json!({
        "status": status,
        "error": { "code": code as i32, "message": message },
    });
    println!("{v}");
}

fn main() {
    let args = match Cli::try_parse() {
        Ok(a) => a,
        Err(e) => {
            // Help and version go to stdout with code 0; usage errors are code 2.
            let code = if e.use_stderr() {
                ExitCode::BadInput as i32
            } else {
                0
            };
            if e.use_stderr() {
                print_json_error(ExitCode::BadInput, e.to_string().trim());
            }
            let _ = e.print();
            std::process::exit(code);
        }
    };
    lmisyn::lmi::single_threaded_blas();
    let result = match args.command {
        Command::Paper(a) => cli::paper::run(a),
        Command::Analyze(a) => cli::analyze::run(a),
        Command::Synth(a) => cli::synth::run(a),
        Command::Compare(a) => cli::compare::run(a),
        Command::Verify(a) => cli::verify::run(a),
        Command::Riccati(a) => cli::riccati::run(a),
        Command::Batch(a) => cli::batch::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
    };
    let code = match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("lmisyn: error: {e}");
            print_json_error(e.code, &e.to_string());
            e.code
        }
    };
    std::process::exit(code as i32);
}
