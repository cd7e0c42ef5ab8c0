//! `lmisyn paper`: one run of the whole study into a temporary directory, shared by the checks
//! below; each check compares the written files with an independent source (the paper's printed
//! numbers, `lmisyn analyze`, the files' own contracts).

mod common;

use common::lmisyn;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

struct Run {
    _dir: tempfile::TempDir,
    out: PathBuf,
    json: Value,
    summary: String,
}

fn run() -> &'static Run {
    static RUN: OnceLock<Run> = OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("paper");
        let (code, _, stderr) =
            lmisyn(&["paper", "--out", out.to_str().unwrap(), "--samples", "20"]);
        assert_eq!(code, 0, "{stderr}");
        // One progress line per stage, with its time.
        assert!(
            stderr.contains("fitted: largest box") && stderr.contains(" s)"),
            "{stderr}"
        );
        let json = serde_json::from_str(&std::fs::read_to_string(out.join("study.json")).unwrap())
            .unwrap();
        let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
        Run {
            _dir: dir,
            out,
            json,
            summary,
        }
    })
}

fn model<'a>(json: &'a Value, key: &str) -> &'a Value {
    json["models"]
        .as_array()
        .unwrap()
        .iter()
        .find(|m| m["key"] == key)
        .unwrap_or_else(|| panic!("no model {key}"))
}

fn pairs(v: &Value) -> Vec<(f64, f64)> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect()
}

#[test]
fn writes_every_file() {
    let r = run();
    for f in [
        "summary.md",
        "study.json",
        "metrics.csv",
        "verification.csv",
        "gains/K_fitted_h2_robust.csv",
        "gains/K_fitted_hinf_robust.csv",
        "gains/K_table21_spec_robust.csv",
        "gains/K_table21_hinf_nominal.csv",
        "figures/stabilise_fitted_linear_pitch.svg",
        "figures/stabilise_fitted_nonlinear_T1.svg",
        "figures/track_table21_linear_position.svg",
        "figures/envelope_fitted_hinf_robust_linear_pitch.svg",
        "figures/envelope_table21_spec_robust_nonlinear_pitch.svg",
    ] {
        assert!(r.out.join(f).is_file(), "missing {f}");
    }
    // Every figure the summary links exists and is a complete SVG with lines.
    let links: Vec<&str> = r
        .summary
        .lines()
        .filter_map(|l| l.strip_prefix("- [`figures/"))
        .map(|l| l.split('`').next().unwrap())
        .collect();
    assert!(links.len() >= 40, "{}", links.len());
    for l in links {
        let svg = std::fs::read_to_string(r.out.join("figures").join(l)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{l}"
        );
        assert!(svg.contains("<polyline"), "{l}");
    }
    // metrics.csv: 2 models × 5 gains (the paper's two, our robust H2 and H∞, the spec design) ×
    // (stabilise, track) × (linear, nonlinear) rows.
    let metrics = std::fs::read_to_string(r.out.join("metrics.csv")).unwrap();
    assert_eq!(metrics.lines().count(), 1 + 2 * 5 * 2 * 2);
    let verification = std::fs::read_to_string(r.out.join("verification.csv")).unwrap();
    assert_eq!(verification.lines().count(), 1 + 2 * 5 * 2);
    // 1 nominal + 256 vertices + 20 samples per verification.
    assert!(verification
        .lines()
        .skip(1)
        .all(|l| l.split(',').nth(3) == Some("277")));
}

#[test]
fn open_loop_poles_match_the_paper_within_one_percent() {
    let m = model(&run().json, "fitted");
    let eig = pairs(&m["open_loop"]["eigenvalues"]);
    type Pairs = Vec<(f64, f64)>;
    let (near_zero, other): (Pairs, Pairs) = eig.iter().partition(|e| e.0.hypot(e.1) < 1e-6);
    assert_eq!(near_zero.len(), 4, "{eig:?}");
    for e in other {
        assert!(
            (e.0.abs() - 10.9719).abs() < 0.01 * 10.9719 && e.1 == 0.0,
            "{eig:?}"
        );
    }
}

#[test]
fn paper_gain_poles_equal_those_of_analyze() {
    let r = run();
    for (key, file) in [("paper_h2", "K_h2.csv"), ("paper_hinf", "K_hinf.csv")] {
        let gain = format!("problems/paper/{file}");
        let (code, stdout, stderr) = lmisyn(&[
            "analyze",
            "problems/twip_paper.toml",
            "--gain",
            &gain,
            "--json",
        ]);
        assert_eq!(code, 0, "{stderr}");
        let a: Value = serde_json::from_str(&stdout).unwrap();
        let expected = pairs(&a["nominal"]["eigenvalues"]);
        let g = model(&r.json, "fitted")["paper_gains"]
            .as_array()
            .unwrap()
            .iter()
            .find(|g| g["key"] == key)
            .unwrap();
        let got = pairs(&g["nominal_eigenvalues"]);
        assert_eq!(got.len(), expected.len());
        for (x, y) in got.iter().zip(&expected) {
            let scale = y.0.hypot(y.1);
            assert!(
                (x.0 - y.0).abs() <= 1e-12 * scale && (x.1 - y.1).abs() <= 1e-12 * scale,
                "{key}: {got:?} vs {expected:?}"
            );
        }
        let worst = a["worst"]["max_real_eig"]["value"].as_f64().unwrap();
        assert_eq!(g["worst_abscissa_box"].as_f64().unwrap(), worst);
    }
}

/// The γ column of the "Our designs" table in summary.md, by (model, design label).
fn summary_gamma(summary: &str, model: &str, design: &str) -> f64 {
    let prefix = format!("| {model} | {design} |");
    let line = summary
        .lines()
        .find(|l| l.starts_with(&prefix))
        .unwrap_or_else(|| panic!("no row {prefix}"));
    line.split('|').nth(4).unwrap().trim().parse().unwrap()
}

#[test]
fn robust_gamma_is_never_below_the_nominal_one() {
    let r = run();
    for model in ["fitted model", "Table 2.1 model"] {
        for m in ["H2", "H∞"] {
            let nominal = summary_gamma(&r.summary, model, &format!("our {m}, nominal (LMI)"));
            let robust = summary_gamma(&r.summary, model, &format!("our {m}, robust (LMI)"));
            assert!(
                robust >= nominal,
                "{model} {m}: robust {robust} < nominal {nominal}"
            );
        }
    }
}

#[test]
fn robust_gains_written_are_stable_over_the_box_by_analyze() {
    let r = run();
    for (problem, key) in [("twip_paper", "fitted"), ("twip_table21", "table21")] {
        for design in ["h2_robust", "hinf_robust"] {
            let gain = r.out.join(format!("gains/K_{key}_{design}.csv"));
            let (code, stdout, stderr) = lmisyn(&[
                "analyze",
                &format!("problems/{problem}.toml"),
                "--gain",
                gain.to_str().unwrap(),
                "--json",
            ]);
            assert_eq!(code, 0, "{stderr}");
            let a: Value = serde_json::from_str(&stdout).unwrap();
            assert!(a["worst"]["max_real_eig"]["value"].as_f64().unwrap() < 0.0);
        }
    }
}

#[test]
fn spec_design_verdicts_in_the_summary_are_those_of_its_verification() {
    // The robust design for the paper's specs: written, verified on both dynamics, and the
    // summary's verdict line says what study.json's verification counts say.
    let r = run();
    for (key, label) in [("fitted", "fitted model"), ("table21", "Table 2.1 model")] {
        assert!(r
            .out
            .join(format!("gains/K_{key}_spec_robust.csv"))
            .is_file());
        let m = model(&r.json, key);
        assert!(m["spec_design"]["file"]
            .as_str()
            .unwrap()
            .ends_with("_specs.toml"));
        let runs: Vec<&Value> = m["verification"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|v| v["gain"] == "spec_robust")
            .collect();
        assert_eq!(runs.len(), 2, "{key}");
        for v in runs {
            let dynamics = v["model"].as_str().unwrap();
            let a = &v["aggregates"];
            let (passed, total) = (a["passed"].as_u64().unwrap(), a["runs"].as_u64().unwrap());
            let line = if passed == total {
                format!("- {label}, {dynamics}: the design meets the paper's specs at all {total} runs.")
            } else {
                format!(
                    "- {label}, {dynamics}: **not met** — {passed} of {total} runs pass; missed: "
                )
            };
            assert!(r.summary.contains(&line), "{line}");
        }
    }
}

#[test]
fn largest_box_covers_the_shipped_box_and_not_ten_percent() {
    let r = run();
    for key in ["fitted", "table21"] {
        let l = &model(&r.json, key)["limit"];
        let base = l["base_relative"].as_f64().unwrap();
        let largest = l["largest_relative"].as_f64().unwrap();
        let none = l["smallest_not_feasible_relative"].as_f64().unwrap();
        // A robust design exists on the shipped box, so the limit is at least that box; the
        // bisection bracket is within its tolerance.
        assert!(
            largest >= base && largest < none && none < 0.10,
            "{key}: {l}"
        );
        assert!(
            none - largest <= 1e-2 * largest * (1.0 + 1e-12),
            "{key}: {l}"
        );
    }
}

/// Both limits side by side: the vertex-dependent one is bisected from the common one up, so
/// it is never smaller; its design at the limit is a verified vertex-dependent one (or the
/// common design itself at the common limit); the summary states both.
#[test]
fn vertex_dependent_limit_is_reported_beside_the_common_one_and_never_smaller() {
    let r = run();
    for (key, label) in [("fitted", "fitted model"), ("table21", "Table 2.1 model")] {
        let m = model(&r.json, key);
        let common = m["limit"]["largest_relative"].as_f64().unwrap();
        let v = &m["vertex_limit"];
        let vertex = v["largest_relative"].as_f64().unwrap();
        assert!(
            vertex >= common,
            "{key}: vertex {vertex} below common {common}"
        );
        assert!(v["smallest_infeasible_relative"].is_null(), "{key}: {v}");
        if let Some(none) = v["smallest_not_feasible_relative"].as_f64() {
            assert!(vertex < none, "{key}: {v}");
        }
        // Every grid point and probe shown feasible by the vertex sweep has a verified norm.
        for p in v["sweep"]["points"].as_array().unwrap() {
            if p["status"] == "optimal" || p["status"] == "feasible" {
                let norm = p["verified_norm"].as_f64().unwrap();
                let gamma = p["gamma"].as_f64().unwrap();
                assert!(norm <= gamma * (1.0 + 1e-9), "{key}: {p}");
            }
        }
        let row = r
            .summary
            .lines()
            .find(|l| l.starts_with("| largest box with a robust vertex-dependent design"))
            .expect("the summary's vertex-dependent limit row");
        assert!(
            row.contains(&format!("±{:.2} %", 100.0 * vertex)),
            "{label}: {row}"
        );
    }
}

#[test]
fn tracking_run_reproduces_the_papers_pitch_range_with_its_gain() {
    // Paper, Fig. 11: pitch −1.073 … 3.955° with the H∞ gain.
    let m = model(&run().json, "fitted");
    let r = m["responses"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["gain"] == "paper_hinf" && r["kind"] == "track" && r["model"] == "linear")
        .unwrap();
    let (lo, hi) = (
        r["pitch_min_deg"].as_f64().unwrap(),
        r["pitch_max_deg"].as_f64().unwrap(),
    );
    assert!(
        (lo + 1.073).abs() < 0.02 * 1.073 && (hi - 3.955).abs() < 0.02 * 3.955,
        "{lo} {hi}"
    );
}

#[test]
fn missing_problem_directory_is_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let (code, _, stderr) = lmisyn(&[
        "paper",
        "--problems",
        dir.path().to_str().unwrap(),
        "--out",
        dir.path().join("o").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("twip_paper.toml"), "{stderr}");
    assert!(!Path::new(&dir.path().join("o")).exists());
}
