//! The parallel batch runner: every file of the job list is loaded, designed and (when it has
//! `[specs]` or `[twip]`) verified by simulation, on a rayon pool of the requested size. One
//! problem's failure — unreadable file, rejected request, solver failure, even a panic — becomes
//! that problem's row and never stops the others.
//!
//! The runner does no I/O itself: the caller supplies the loader (path → [`Problem`]) and an
//! observer that sees each outcome as soon as it is finished (from the worker threads, in
//! completion order) — to stream rows, write per-problem files, tick a progress bar. The returned
//! outcomes are in job-list order.

use super::error::BatchError;
use super::row::{BatchRow, RowStatus};
use crate::problem::Problem;
use crate::report::format::error_chain;
use crate::synth::{Silent, SynthOptions, SynthResult};
use crate::verify::{verify, VerifyOptions};
use rayon::prelude::*;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Settings of a batch run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchOptions {
    /// Synthesis settings for every problem (`deadline` replaced when `time_per_problem` is set).
    pub synth: SynthOptions,
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    /// Seeded samples of the box in the verification, besides the nominal point and the vertices
    /// (default 0: cheap).
    pub verify_samples: usize,
    /// Seed of the verification's random box samples (matters only when `verify_samples` > 0).
    pub verify_seed: u64,
    /// Wall-clock budget of each problem's synthesis (`None`: unbounded): each problem's
    /// [`SynthOptions::deadline`] is set to its start plus this, replacing `synth.deadline`.
    /// A problem out of time is a `time_limit` row, or keeps its best verified gain with a note;
    /// the batch goes on. The verification by simulation afterwards is not included.
    pub time_per_problem: Option<Duration>,
}

/// One finished problem.
#[derive(Debug, Clone)]
pub struct ProblemOutcome {
    /// Position in the job list.
    pub index: usize,
    /// The problem file, as in the job list.
    pub file: PathBuf,
    /// The name of its output directory (see [`super::jobs::output_names`]).
    pub out_name: String,
    /// The problem's `batch.csv` row.
    pub row: BatchRow,
    /// The synthesis result, when the driver ran.
    pub result: Option<SynthResult>,
}

/// Watches a batch run; called from worker threads.
pub trait BatchObserver: Sync {
    /// Called once per problem as soon as it is finished (from its worker thread, in completion
    /// order); does nothing by default.
    fn finished(&self, _outcome: &ProblemOutcome) {}
}

/// An observer that does nothing.
pub struct Quiet;
impl BatchObserver for Quiet {}

/// Loads a problem file; `Err` carries a one-line message naming the file.
pub type Loader<'a> = dyn Fn(&Path) -> Result<Problem, String> + Sync + 'a;

/// Runs every job; `names[i]` is the output name of `files[i]`.
pub fn run_batch(
    files: &[PathBuf],
    names: &[String],
    options: &BatchOptions,
    load: &Loader,
    observer: &dyn BatchObserver,
) -> Result<Vec<ProblemOutcome>, BatchError> {
    options.synth.validate()?;
    let threads = options.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| BatchError::ThreadPool {
            threads,
            message: e.to_string(),
        })?;
    Ok(pool.install(|| {
        files
            .par_iter()
            .enumerate()
            .map(|(index, file)| {
                let name = names
                    .get(index)
                    .cloned()
                    .unwrap_or_else(|| format!("problem-{index}"));
                let o = run_guarded(index, file, name, options, load);
                observer.finished(&o);
                o
            })
            .collect()
    }))
}

/// [`run_one`], with a panic turned into a `numerical_failure` row.
fn run_guarded(
    index: usize,
    file: &Path,
    out_name: String,
    options: &BatchOptions,
    load: &Loader,
) -> ProblemOutcome {
    let started = Instant::now();
    catch_unwind(AssertUnwindSafe(|| {
        run_one(index, file, out_name.clone(), options, load)
    }))
    .unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let mut row = BatchRow::bad_input(
            out_name.clone(),
            file.display().to_string(),
            options.synth.method,
            format!("internal error (panic): {what}"),
            started.elapsed().as_secs_f64(),
        );
        row.status = RowStatus::NumericalFailure;
        ProblemOutcome {
            index,
            file: file.to_path_buf(),
            out_name,
            row,
            result: None,
        }
    })
}

/// Load, design, verify one problem.
pub fn run_one(
    index: usize,
    file: &Path,
    out_name: String,
    options: &BatchOptions,
    load: &Loader,
) -> ProblemOutcome {
    let started = Instant::now();
    let file_str = file.display().to_string();
    let method = options.synth.method;
    let outcome = |row: BatchRow, result: Option<SynthResult>| ProblemOutcome {
        index,
        file: file.to_path_buf(),
        out_name: out_name.clone(),
        row,
        result,
    };
    let problem = match load(file) {
        Ok(p) => p,
        Err(message) => {
            return outcome(
                BatchRow::bad_input(
                    out_name.clone(),
                    file_str,
                    method,
                    message,
                    started.elapsed().as_secs_f64(),
                ),
                None,
            )
        }
    };
    let plant = &problem.plant;
    let dims = (
        plant.nominal.n_states(),
        plant.nominal.n_inputs(),
        if options.synth.nominal {
            1
        } else {
            plant.vertex_count()
        },
    );
    let mut synth = options.synth.clone();
    if let Some(budget) = options.time_per_problem {
        synth.deadline = Instant::now().checked_add(budget);
    }
    // The file's pole regions (and its second channel, for mixed designs) apply, as in synth.
    synth.regions.extend(problem.regions.iter().copied());
    let result = match crate::synth::synthesize_with_channel(
        plant,
        problem.h2_channel.as_ref(),
        &synth,
        &mut Silent,
    ) {
        Ok(r) => r,
        Err(e) => {
            let mut row = BatchRow::bad_input(
                problem.name.clone(),
                file_str,
                method,
                format!("{}: {}", file.display(), error_chain(&e)),
                started.elapsed().as_secs_f64(),
            );
            (row.states, row.inputs, row.vertices) = (Some(dims.0), Some(dims.1), Some(dims.2));
            return outcome(row, None);
        }
    };
    let mut row = BatchRow::from_result(problem.name.clone(), file_str, dims, &result, 0.0);
    if let (Some(k), true) = (&result.k, problem.specs.is_some() || problem.twip.is_some()) {
        let vo = VerifyOptions {
            samples: options.verify_samples,
            seed: options.verify_seed,
            ..VerifyOptions::default()
        };
        match verify(&problem, k, &vo, &mut |_| Ok(()), &|_| {}) {
            Ok(report) => {
                row.verify_pass = Some(report.aggregates.all_pass());
                row.verify_failed = Some(report.aggregates.failed);
            }
            Err(e) => {
                row.message = format!("{}; verification not run: {}", row.message, error_chain(&e))
            }
        }
    }
    row.seconds = started.elapsed().as_secs_f64();
    outcome(row, Some(result))
}
