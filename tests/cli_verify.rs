//! `lmisyn verify` end to end, against independent answers: closed-loop eigenvalues from
//! `analysis` (vertex divergence), the paper figures of docs/twip_model.md (nominal settling and pitch minima),
//! and the CLI contract (exit codes, JSON keys, CSV rows, streamed files).

use lmisyn::analysis::analyze_gain;
use lmisyn::problem::{gain_file::read_gain, Problem};
use lmisyn::verify::{verify, Model, PointKind, RunRecord, VerifyOptions, VerifyReport};
use std::path::{Path, PathBuf};
mod common;
use common::lmisyn;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn problem(name: &str) -> Problem {
    Problem::from_file(&root().join("problems").join(name)).unwrap()
}

fn gain(name: &str) -> nalgebra::DMatrix<f64> {
    let path = root().join("problems/paper").join(name);
    read_gain(std::fs::File::open(&path).unwrap(), name).unwrap()
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lmisyn-verify-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs the library driver, collecting every streamed record.
fn run(
    p: &Problem,
    k: &nalgebra::DMatrix<f64>,
    options: &VerifyOptions,
) -> (VerifyReport, Vec<RunRecord>) {
    let mut records = Vec::new();
    let report = verify(
        p,
        k,
        options,
        &mut |r| {
            records.push(r.clone());
            Ok(())
        },
        &|_| {},
    )
    .unwrap();
    (report, records)
}

#[test]
fn vertex_runs_diverge_exactly_where_the_closed_loop_is_unstable() {
    // docs/twip_model.md: the paper's H2 gain is unstable at some ±10 % vertex. Truth: eigenvalues of
    // A(δ) − B2(δ) K at every vertex, from `analysis` (LAPACK), not from simulation.
    let p = problem("twip_paper_10pct.toml");
    let k = gain("K_h2.csv");
    let truth = analyze_gain(&p.plant, &k).unwrap();
    let (report, records) = run(
        &p,
        &k,
        &VerifyOptions {
            samples: 0,
            ..VerifyOptions::default()
        },
    );
    let vertices: Vec<&RunRecord> = records
        .iter()
        .filter(|r| r.id.kind == PointKind::Vertex)
        .collect();
    assert_eq!(vertices.len(), 256);
    let mut unstable = 0;
    for (r, point) in vertices.iter().zip(&truth.closed_loop) {
        assert_eq!(Some(r.id.index), point.vertex);
        assert_eq!(r.delta, point.delta);
        let abscissa = point.spectrum.abscissa;
        unstable += usize::from(abscissa > 0.0);
        assert_eq!(
            r.diverged(),
            abscissa > 0.0,
            "vertex {} abscissa {abscissa:e}: {:?}",
            r.id.index,
            r.status
        );
        if r.diverged() {
            assert!(!r.pass);
        }
    }
    assert!(
        unstable > 0,
        "docs/twip_model.md: some ±10 % vertex is unstable"
    );
    assert_eq!(report.aggregates.diverged, unstable);
    assert!(!report.aggregates.all_pass());
    assert!(report.nominal.stable);
}

#[test]
fn paper_gains_nominal_settling_and_pitch_minima() {
    // docs/twip_model.md (linear model, paper x0): position settles (2 %) in 3.4 s (H2) / 5.2 s (H∞), yaw in
    // 3.9 s / 4.0 s; pitch minimum −0.920° / −0.469° (paper −0.92° / −0.47°).
    let mut p = problem("twip_paper.toml");
    p.plant.parameters.clear(); // nominal only: one "vertex" with δ = ()
    for (file, x_settle, psi_settle, pitch_min) in [
        ("K_h2.csv", 3.4, 3.9, -0.920),
        ("K_hinf.csv", 5.2, 4.0, -0.469),
    ] {
        let (report, records) = run(&p, &gain(file), &VerifyOptions::default());
        assert_eq!(records.len(), 2);
        let n = &report.nominal;
        let settle = |s: usize| {
            n.channels
                .iter()
                .find(|c| c.state == s)
                .unwrap()
                .settling_time
                .unwrap()
        };
        assert!(
            (settle(0) - x_settle).abs() < 0.1,
            "{file}: x settles at {}",
            settle(0)
        );
        assert!(
            (settle(2) - psi_settle).abs() < 0.1,
            "{file}: yaw settles at {}",
            settle(2)
        );
        assert!(
            (n.pitch_min.to_degrees() - pitch_min).abs() < 0.005,
            "{file}: pitch min {}",
            n.pitch_min.to_degrees()
        );
        // Stable but late (H∞ position at 5.2 s > 5 s) is a failure, not a pass.
        assert!(n.stable);
        assert_eq!(n.pass, x_settle < 5.0, "{file}: {:?}", n.violations);
    }
}

#[test]
fn nonlinear_model_agrees_with_the_linear_one_for_small_angles() {
    // From 0.57° pitch the nonlinear TWIP stays in its linear regime: same pitch minimum to 2 %.
    let mut p = problem("twip_paper.toml");
    p.plant.parameters.clear();
    let mut twip = p.twip.clone().unwrap();
    twip.uncertainty = lmisyn::twip::TwipUncertainty::Uniform(0.0);
    p.twip = Some(twip);
    let k = gain("K_hinf.csv");
    let (lin, _) = run(&p, &k, &VerifyOptions::default());
    let (nl, _) = run(
        &p,
        &k,
        &VerifyOptions {
            model: Model::Nonlinear,
            ..VerifyOptions::default()
        },
    );
    assert!(nl.nominal.stable);
    let (a, b) = (lin.nominal.pitch_min, nl.nominal.pitch_min);
    assert!(
        (a - b).abs() < 0.02 * a.abs(),
        "linear {a} vs nonlinear {b}"
    );
    assert_ne!(a, b, "the nonlinear run must not be the linear one");
}

#[test]
fn cli_stable_everywhere_but_failing_a_spec_exits_1_with_report_and_files() {
    let dir = temp_dir("hinf");
    let (code, out, err) = lmisyn(&[
        "verify",
        "problems/twip_paper.toml",
        "--gain",
        "problems/paper/K_hinf.csv",
        "--samples",
        "7",
        "--seed",
        "3",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["runs"], 1 + 256 + 7);
    assert_eq!(v["diverged"], 0);
    assert!(v["failed"].as_u64().unwrap() > 0);
    assert_eq!(v["pass"], false);
    assert!(v["worst"]["settling_time"].is_array() && v["worst"]["pitch_min"]["delta"].is_array());
    assert!(v["violations"]["settled_late(0)"].as_u64().unwrap() > 0);
    let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 1 + 256 + 7);
    assert!(csv
        .lines()
        .nth(1)
        .unwrap()
        .starts_with("nominal,0,completed,false,settled_late(0)"));
    assert!(csv.lines().last().unwrap().starts_with("sample,6,"));
    for stem in ["position", "yaw", "pitch", "T1", "T2"] {
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.contains("<polygon") && svg.contains("<polyline"),
            "{stem}"
        );
    }
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("verify.json")).unwrap()).unwrap();
    assert_eq!(saved, v);
    // No temporary files left behind.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 7);
}

#[test]
fn cli_result_json_gain_equals_the_csv_gain() {
    let dir = temp_dir("result");
    let result = dir.join("r.json");
    std::fs::write(&result, r#"{"status": "optimal", "K": [[-0.0123,-0.0246,0.0138,0.0148,-0.2374,-0.0314],[-0.0123,-0.0246,-0.0138,-0.0148,-0.2374,-0.0314]]}"#).unwrap();
    let args = |src: &[&str]| {
        let mut a = vec![
            "verify",
            "problems/twip_table21.toml",
            "--samples",
            "0",
            "--json",
        ];
        a.extend_from_slice(src);
        let (code, out, err) = lmisyn(&a);
        let mut v: serde_json::Value =
            serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {err}"));
        v.as_object_mut().unwrap().remove("gain_source");
        // The worst-case section's wall-clock time is the one figure that differs by run.
        v["worst_case"]["stats"]
            .as_object_mut()
            .unwrap()
            .remove("seconds");
        (code, v)
    };
    let from_json = args(&["--result", result.to_str().unwrap()]);
    let from_csv = args(&["--gain", "problems/paper/K_hinf.csv"]);
    assert_eq!(from_json, from_csv);
}

#[test]
fn cli_bad_inputs_exit_2_with_one_line() {
    let dir = temp_dir("bad");
    let no_k = dir.join("no_k.json");
    std::fs::write(&no_k, r#"{"status": "infeasible"}"#).unwrap();
    let wide = dir.join("wide.json");
    std::fs::write(&wide, r#"{"K": [[1, 2, 3]]}"#).unwrap();
    let ac1_gain = dir.join("ac1.csv");
    std::fs::write(&ac1_gain, "0,0,0,0,0\n0,0,0,0,0\n0,0,0,0,0\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "verify",
                "problems/compleib/AC1.toml",
                "--gain",
                ac1_gain.to_str().unwrap(),
                "--model",
                "nonlinear",
            ],
            "[twip]",
        ),
        (
            vec![
                "verify",
                "problems/compleib/AC1.toml",
                "--gain",
                ac1_gain.to_str().unwrap(),
            ],
            "[specs]",
        ),
        (
            vec![
                "verify",
                "problems/twip_paper.toml",
                "--result",
                no_k.to_str().unwrap(),
            ],
            "`K`",
        ),
        (
            vec![
                "verify",
                "problems/twip_paper.toml",
                "--result",
                wide.to_str().unwrap(),
            ],
            "2x6",
        ),
        (vec!["verify", "problems/twip_paper.toml"], ""),
        (
            vec![
                "verify",
                "problems/twip_paper.toml",
                "--gain",
                "problems/paper/K_h2.csv",
                "--model",
                "quantum",
            ],
            "",
        ),
    ];
    for (args, needle) in cases {
        let (code, _, err) = lmisyn(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
        if !needle.is_empty() {
            assert_eq!(err.trim().lines().count(), 1, "{err}");
        }
    }
}

#[test]
fn nonlinear_model_departs_from_the_linear_one_as_the_angle_grows() {
    // Linearisation error grows with amplitude: the relative gap between the linear and the
    // nonlinear pitch minimum must grow with the initial pitch, roughly like θ0² (the first
    // neglected terms of sin φ and cos φ), while the nonlinear loop stays stable.
    let k = gain("K_hinf.csv");
    let mut gaps = Vec::new();
    for theta in [0.01f64, 0.05, 0.25] {
        let mut p = problem("twip_paper.toml");
        p.plant.parameters.clear();
        let mut twip = p.twip.clone().unwrap();
        twip.uncertainty = lmisyn::twip::TwipUncertainty::Uniform(0.0);
        p.twip = Some(twip);
        p.specs = Some(lmisyn::sim::SimSpec {
            x0: vec![0.0, 0.0, 0.0, 0.0, theta, 0.0],
            pitch_limit_deg: 90.0,
            torque_limit: 1e3,
            ..Default::default()
        });
        let (lin, _) = run(&p, &k, &VerifyOptions::default());
        let (nl, _) = run(
            &p,
            &k,
            &VerifyOptions {
                model: Model::Nonlinear,
                ..VerifyOptions::default()
            },
        );
        assert!(nl.nominal.stable && lin.nominal.stable, "theta0 = {theta}");
        let (a, b) = (lin.nominal.pitch_min, nl.nominal.pitch_min);
        gaps.push((a - b).abs() / a.abs());
    }
    eprintln!("linear/nonlinear relative gaps of the pitch minimum: {gaps:?}");
    assert!(gaps[0] < gaps[1] && gaps[1] < gaps[2], "gaps {gaps:?}");
    assert!(
        gaps[2] > 1e-2,
        "a 0.25 rad start must leave the linear regime: {gaps:?}"
    );
    let ratio = gaps[1] / gaps[0];
    assert!(
        (5.0..=100.0).contains(&ratio),
        "gap ratio {ratio} for a 5x larger angle (about 25 expected): {gaps:?}"
    );
}

/// A killed `verify` leaves its streamed `runs.csv` under its temporary name
/// (`.runs.csv.lmisyn-<pid>-<6 random>.tmp`, `src/cli/temporary.rs`); the next run into the same
/// directory removes it, keeps the temporaries of running processes and other programs' files,
/// and writes its own outputs (issue 18: the temporary was never cleaned).
#[test]
fn a_killed_runs_temporary_is_removed_by_the_next_run() {
    let dir = temp_dir("stale");
    let bin = env!("CARGO_BIN_EXE_lmisyn");
    // A pid that is not running: a child that has exited and been reaped.
    let mut child = std::process::Command::new(bin)
        .arg("--version")
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let stale = dir.join(format!(".runs.csv.lmisyn-{dead}-Ab12Cd.tmp"));
    let live = dir.join(format!(
        ".runs.csv.lmisyn-{}-Ef34Gh.tmp",
        std::process::id()
    ));
    let foreign = dir.join(".tmpAb12Cd");
    for f in [&stale, &live, &foreign] {
        std::fs::write(f, "kind,index\nnominal,0\n").unwrap();
    }
    let args = [
        "verify",
        "problems/twip_table21.toml",
        "--gain",
        "problems/paper/K_hinf.csv",
        "--samples",
        "0",
        "--out",
        dir.to_str().unwrap(),
    ];
    let (code, _, err) = lmisyn(&args);
    assert_eq!(code, 1, "{err}");
    assert!(!stale.exists(), "the dead run's temporary is removed");
    assert!(live.exists(), "a running process's temporary is kept");
    assert!(foreign.exists(), "another program's file is kept");
    let csv = std::fs::read_to_string(dir.join("runs.csv")).unwrap();
    assert!(
        csv.lines().nth(1).unwrap().starts_with("nominal,0,"),
        "{csv}"
    );
    assert!(dir.join("verify.json").is_file());
    std::fs::remove_file(&live).unwrap();
    std::fs::remove_file(&foreign).unwrap();

    // The same for a real run killed while streaming: wait for its temporary, kill it, reap it.
    let mut long = std::process::Command::new(bin)
        .args([
            "verify",
            "problems/twip_paper.toml",
            "--gain",
            "problems/paper/K_hinf.csv",
            "--samples",
            "1000000",
            "--out",
            dir.to_str().unwrap(),
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let prefix = format!(".runs.csv.lmisyn-{}-", long.id());
    let temporaries = || -> Vec<PathBuf> {
        std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.file_name()
                    .unwrap()
                    .to_str()
                    .unwrap()
                    .starts_with(&prefix)
            })
            .collect()
    };
    let start = std::time::Instant::now();
    while temporaries().is_empty() {
        assert!(start.elapsed().as_secs() < 60, "no temporary appeared");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    long.kill().unwrap();
    long.wait().unwrap();
    let left = temporaries();
    assert_eq!(left.len(), 1, "{left:?}");
    let (code, _, err) = lmisyn(&args);
    assert_eq!(code, 1, "{err}");
    assert!(!left[0].exists(), "{:?} survived the next run", left[0]);
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
