//! `lmisyn paper [--out DIR] [--problems DIR] [--samples N]`: the seed paper's study on both TWIP
//! models (see [`lmisyn::study`]).
//!
//! Reads `PROBLEMS/twip_paper.toml` (fitted coefficients, ±5 %), `PROBLEMS/twip_table21.toml`
//! (Table 2.1, ±3 %), the printed gains `PROBLEMS/paper/K_h2.csv`, `K_hinf.csv`, and the set-up of
//! each model's robust design for the paper's specs, `PROBLEMS/paper/twip_paper_specs.toml` and
//! `twip_table21_specs.toml` (same plant and box, the weights and regions chosen for the specs;
//! synthesised by [`SPEC_METHOD`]); writes into
//! DIR (default `results/paper`), each file atomically: `summary.md`, `study.json`,
//! `metrics.csv`, `verification.csv`, `gains/K_<model>_<design>.csv` (`u = −K x`) and the SVG
//! figures. One line per finished stage on stderr, with its time. The two models run in parallel.
//!
//! Exit 0 when the study ran (missed paper specs are results, reported in the summary); 2 when
//! an input file is missing or invalid; 3 when a stage fails numerically beyond recovery.

use super::args::PaperArgs;
use super::exit::{CliError, CliResult, ExitCode};
use super::{load, output};
use lmisyn::problem::gain_file::write_gain;
use lmisyn::study::figures::study_figures;
use lmisyn::study::summary::write_summary;
use lmisyn::study::tables::{write_metrics_csv, write_verification_csv};
use lmisyn::study::{run_study, GainInput, ModelInput, SpecDesignInput, StudyOptions};
use lmisyn::synth::Method;
use std::time::Instant;

/// The method of the spec designs (`problems/paper/*_specs.toml` say why).
pub const SPEC_METHOD: Method = Method::H2;

pub fn run(args: PaperArgs) -> CliResult {
    let started = Instant::now();
    let dir = &args.problems;
    let models = [
        (
            "fitted",
            "fitted model",
            "twip_paper.toml",
            "twip_paper_specs.toml",
        ),
        (
            "table21",
            "Table 2.1 model",
            "twip_table21.toml",
            "twip_table21_specs.toml",
        ),
    ]
    .into_iter()
    .map(|(key, label, file, spec_file)| {
        Ok(ModelInput {
            key: key.into(),
            label: label.into(),
            problem: load::problem(&dir.join(file))?,
            spec_design: Some(SpecDesignInput {
                problem: load::problem(&dir.join("paper").join(spec_file))?,
                method: SPEC_METHOD,
            }),
        })
    })
    .collect::<Result<Vec<_>, CliError>>()?;
    let plant = &models[0].problem.plant.nominal;
    let paper = [
        ("paper_h2", "paper's H2 gain", Method::H2, "K_h2.csv"),
        ("paper_hinf", "paper's H∞ gain", Method::Hinf, "K_hinf.csv"),
    ]
    .into_iter()
    .map(|(key, label, method, file)| {
        Ok(GainInput {
            key: key.into(),
            label: label.into(),
            method,
            k: load::gain(&dir.join("paper").join(file), plant)?,
        })
    })
    .collect::<Result<Vec<_>, CliError>>()?;
    let options = StudyOptions {
        verify_samples: args.samples,
        ..StudyOptions::default()
    };
    let progress = |model: &str, stage: &str, seconds: f64| {
        eprintln!(
            "lmisyn paper: [{:>6.1} s] {model}: {stage} ({seconds:.2} s)",
            started.elapsed().as_secs_f64()
        );
    };
    output::prepare_output_dir("--out", &args.out)?;
    let study = run_study(&models, &paper, &options, &progress).map_err(|e| {
        if e.is_bad_input() {
            CliError::bad_input(e)
        } else {
            CliError::numerical(e)
        }
    })?;

    let out = &args.out;
    let figures = study_figures(&study);
    let mut names = Vec::new();
    for f in &figures {
        let name = format!("figures/{}.svg", f.stem);
        output::write_atomic(&out.join(&name), |w| f.plot.write_svg(w))?;
        names.push(name);
    }
    for m in &study.models {
        for d in &m.designs {
            if let Some(k) = d.gain() {
                output::write_atomic(&out.join(format!("gains/K_{}_{}.csv", m.key, d.key)), |w| {
                    write_gain(w, k)
                })?;
            }
        }
    }
    output::write_atomic(&out.join("metrics.csv"), |w| write_metrics_csv(w, &study))?;
    output::write_atomic(&out.join("verification.csv"), |w| {
        write_verification_csv(w, &study)
    })?;
    output::write_json(&out.join("study.json"), &study)?;
    output::write_atomic(&out.join("summary.md"), |w| {
        write_summary(w, &study, &names)
    })?;
    eprintln!(
        "lmisyn paper: [{:>6.1} s] wrote {} ({} figures)",
        started.elapsed().as_secs_f64(),
        out.join("summary.md").display(),
        names.len()
    );
    Ok(ExitCode::Success)
}
