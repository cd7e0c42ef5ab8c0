//! `lmisyn batch PROBLEMS... [--method h2|hinf] [--nominal] [--jobs N] [--shard I/N] --out DIR
//! [--timeout-per-problem S] [--verify-samples N]`.
//!
//! `--timeout-per-problem S` (default 60, `inf` for none) is a wall-clock budget for each
//! problem's whole synthesis (`SynthOptions::deadline`): a problem out of time keeps its best
//! verified gain (with a note) or becomes a `time_limit` row, and the batch goes on.
//!
//! Files are sorted by path (duplicates dropped), then sharded. While problems finish (in any
//! order) their rows are appended to `DIR/.batch.csv.partial` and their `DIR/<name>/result.json`,
//! `K.csv`, `X.csv` are written (each atomically); at the end `DIR/batch.csv` is written sorted
//! and complete (temp file, rename) and the partial file removed.
//!
//! Exit code: 0 when every problem is `optimal` or `feasible`; otherwise the largest code over the
//! problems — 3 if any `numerical_failure`, else 2 if any `bad_input`, else 1 (some
//! `infeasible`). Usage errors (bad `--shard`, unwritable DIR) exit 2 before any work.
//! The verification columns do not enter the exit code.

use super::args::{BatchArgs, MethodArg};
use super::exit::{CliError, CliResult, ExitCode};
use super::option_flag::option_error;
use super::output;
use anyhow::anyhow;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use lmisyn::batch::{
    batch_exit_code, job_list, output_names, row, run_batch, BatchObserver, BatchOptions,
    ProblemOutcome, Shard,
};
use lmisyn::problem::Problem;
use lmisyn::synth::{Method, SynthOptions};
use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

/// The partial (streamed, completion-order) CSV, beside the final one.
const PARTIAL: &str = ".batch.csv.partial";

struct Stream {
    partial: Option<BufWriter<File>>,
    errors: Vec<String>,
}

/// Streams rows and per-problem files as problems finish, and ticks the bar.
struct Progress<'a> {
    dir: &'a Path,
    bar: ProgressBar,
    stream: Mutex<Stream>,
}

impl BatchObserver for Progress<'_> {
    fn finished(&self, o: &ProblemOutcome) {
        let written = match &o.result {
            Some(r) => super::synth::write_outputs(&self.dir.join(&o.out_name), r)
                .map_err(|e| e.to_string()),
            None => Ok(()),
        };
        // A poisoned lock only means another worker panicked mid-write; keep going.
        let mut s = self.stream.lock().unwrap_or_else(|e| e.into_inner());
        if let Err(e) = written {
            s.errors.push(format!("{}: {e}", o.file.display()));
        }
        if let Some(w) = s.partial.as_mut() {
            if let Err(e) = row::write_row(w, &o.row).and_then(|_| w.flush()) {
                s.errors
                    .push(format!("{}: {e}", self.dir.join(PARTIAL).display()));
                s.partial = None;
            }
        }
        drop(s);
        self.bar
            .set_message(format!("{}: {}", o.row.name, o.row.status.as_str()));
        self.bar.inc(1);
    }
}

fn progress_bar(total: u64, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::stderr());
    if let Ok(style) = ProgressStyle::with_template(
        "{elapsed_precise} [{bar:40}] {pos}/{len} problems ({eta}) {msg}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// Validated options from the raw flags.
fn options(args: &BatchArgs) -> Result<BatchOptions, CliError> {
    let synth = SynthOptions {
        method: match args.method {
            MethodArg::H2 => Method::H2,
            MethodArg::Hinf => Method::Hinf,
        },
        nominal: args.nominal,
        lqr_lmi: !args.no_lqr_lmi,
        ..SynthOptions::default()
    };
    let s = args.timeout_per_problem;
    let time_per_problem = if s == f64::INFINITY {
        None
    } else {
        // Validated as a deadline would be (positive, finite, representable).
        lmisyn::synth::deadline_after(s).map_err(|_| {
            CliError::bad_input(anyhow!(
                "--timeout-per-problem {s}: expected a positive number of seconds (or inf)"
            ))
        })?;
        Some(Duration::from_secs_f64(s))
    };
    if args.jobs == Some(0) {
        return Err(CliError::bad_input(anyhow!(
            "--jobs 0: expected at least 1 thread"
        )));
    }
    synth
        .validate()
        .map_err(|e| option_error::<BatchArgs>(&e))?;
    Ok(BatchOptions {
        synth,
        threads: args.jobs,
        verify_samples: args.verify_samples,
        verify_seed: 0,
        time_per_problem,
    })
}

fn load(path: &Path) -> Result<Problem, String> {
    Problem::from_file(path).map_err(|e| lmisyn::report::format::error_chain(&e))
}

pub fn run(args: BatchArgs) -> CliResult {
    let shard: Shard = match &args.shard {
        Some(s) => s.parse().map_err(|e| {
            CliError::bad_input(anyhow!(
                "--shard {}",
                lmisyn::report::format::error_chain(&e)
            ))
        })?,
        None => Shard::ALL,
    };
    let options = options(&args)?;
    let files: Vec<PathBuf> = job_list(&args.problems, shard);
    let names = output_names(&files);
    let dir = args.out.as_path();
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::bad_input(anyhow!("cannot create directory {}: {e}", dir.display()))
    })?;
    let partial_path = dir.join(PARTIAL);
    let mut partial = BufWriter::new(File::create(&partial_path).map_err(|e| {
        CliError::bad_input(anyhow!("cannot write {}: {e}", partial_path.display()))
    })?);
    row::write_header(&mut partial)
        .and_then(|_| partial.flush())
        .map_err(|e| {
            CliError::bad_input(anyhow!("cannot write {}: {e}", partial_path.display()))
        })?;

    let observer = Progress {
        dir,
        bar: progress_bar(files.len() as u64, args.quiet),
        stream: Mutex::new(Stream {
            partial: Some(partial),
            errors: Vec::new(),
        }),
    };
    let outcomes =
        run_batch(&files, &names, &options, &load, &observer).map_err(CliError::bad_input)?;
    observer.bar.finish_and_clear();
    let stream = observer
        .stream
        .into_inner()
        .unwrap_or_else(|e| e.into_inner());
    drop(stream.partial);

    output::write_atomic(&dir.join("batch.csv"), |w| {
        row::write_header(w)?;
        outcomes.iter().try_for_each(|o| row::write_row(w, &o.row))
    })?;
    let _ = std::fs::remove_file(&partial_path);

    let rows: Vec<&lmisyn::batch::BatchRow> = outcomes.iter().map(|o| &o.row).collect();
    let mut code = batch_exit_code(rows.iter().copied());
    for e in &stream.errors {
        eprintln!("lmisyn: warning: {e}");
        code = code.max(ExitCode::BadInput as u8);
    }
    let mut counts = std::collections::BTreeMap::new();
    for r in &rows {
        *counts.entry(r.status.as_str()).or_insert(0usize) += 1;
    }
    let summary: Vec<String> = counts.iter().map(|(k, v)| format!("{v} {k}")).collect();
    let shard_note = if shard == Shard::ALL {
        String::new()
    } else {
        format!(" (shard {}/{})", shard.index, shard.count)
    };
    let mut out = std::io::stdout().lock();
    output::stdout_result(writeln!(
        out,
        "{} problems{shard_note}: {}; {}",
        rows.len(),
        if summary.is_empty() {
            "none".into()
        } else {
            summary.join(", ")
        },
        dir.join("batch.csv").display()
    ))?;
    Ok(match code {
        0 => ExitCode::Success,
        1 => ExitCode::Infeasible,
        2 => ExitCode::BadInput,
        _ => ExitCode::NumericalFailure,
    })
}
