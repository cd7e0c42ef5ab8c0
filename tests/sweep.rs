//! `lmisyn sweep`: files, JSON, the feasibility limit and the monotonicity of γ in the box scale.

use lmisyn::problem::Problem;
use lmisyn::synth::{synthesize, Method, Silent, SynthOptions, SynthStatus};
use std::path::{Path, PathBuf};
mod common;
use common::lmisyn;

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lmisyn-sweep-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The rows of a CSV file, each as a map from the header's column names.
fn csv_rows(path: &Path) -> Vec<std::collections::BTreeMap<String, String>> {
    let mut rd = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = rd.headers().unwrap().iter().map(str::to_string).collect();
    rd.records()
        .map(|r| {
            header
                .iter()
                .cloned()
                .zip(r.unwrap().iter().map(str::to_string))
                .collect()
        })
        .collect()
}

fn num(row: &std::collections::BTreeMap<String, String>, key: &str) -> Option<f64> {
    row[key].parse().ok()
}

/// The sweep's best-bound curve never decreases, lies at or below each scale's own design, is
/// confirmed by the analysis (`bound_norm`), and no scale with a bound follows one without.
fn assert_monotone(rows: &[std::collections::BTreeMap<String, String>]) {
    let mut best = 0.0f64;
    let mut lost = false;
    for r in rows {
        let Some(bound) = num(r, "gamma_bound") else {
            lost = true;
            continue;
        };
        assert!(
            !lost,
            "a bound at scale {} after a scale without",
            r["scale"]
        );
        assert!(
            bound >= best,
            "bound {bound} at scale {} below {best}",
            r["scale"]
        );
        best = bound;
        if let Some(own) = num(r, "gamma") {
            assert!(
                bound <= own,
                "scale {}: bound {bound} above own {own}",
                r["scale"]
            );
        }
        let norm = num(r, "bound_norm").unwrap();
        assert!(
            norm <= bound * (1.0 + 1e-6),
            "scale {}: {norm} > {bound}",
            r["scale"]
        );
    }
}

/// A 2-state plant whose uncertain mode `−1 + δ` cannot be moved by the input: a robust
/// controller exists exactly while `0.5 · scale < 1`, i.e. up to scale 2.
const UNCONTROLLABLE_MODE: &str = r#"name = "mode"
[plant]
A = [[-1.0, 0.0], [0.0, -1.0]]
B1 = [[1.0, 0.0], [0.0, 1.0]]
B2 = [[0.0], [1.0]]
C1 = [[1.0, 0.0], [0.0, 0.0]]
D12 = [[0.0], [1.0]]
[[uncertainty]]
name = "a11"
range = [-0.5, 0.5]
A = [[1.0, 0.0], [0.0, 0.0]]
"#;

#[test]
fn sweep_files_json_and_known_limit() {
    let dir = scratch("mode");
    let p = dir.join("mode.toml");
    std::fs::write(&p, UNCONTROLLABLE_MODE).unwrap();
    let out = dir.join("out");
    let (code, stdout, err) = lmisyn(&[
        "sweep",
        p.to_str().unwrap(),
        "--scale",
        "0.5:3.5:4",
        "--method",
        "h2",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let limit = v["feasibility_limit"].as_f64().unwrap();
    assert!(limit < 2.0 && limit > 2.0 * (1.0 - 2e-3), "{limit}");
    assert_eq!(v["limit"]["kind"], "bisected");
    assert_eq!(v["monotone"], true);
    assert_eq!(v["grid"].as_array().unwrap().len(), 4);
    let rows = csv_rows(&out.join("sweep.csv"));
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status[2..], ["infeasible", "infeasible"]);
    // H2 norm of x1 at the worst vertex, 1/sqrt(2(1 − 0.5 s)), at the feasible scales 0.5 and 1.5.
    for (r, s) in rows.iter().zip([0.5f64, 1.5]) {
        let g = num(r, "gamma").unwrap();
        let exact = 1.0 / (2.0 * (1.0 - 0.5 * s)).sqrt();
        assert!(
            g >= exact * (1.0 - 1e-6) && g <= exact * 1.01,
            "scale {s}: {g} vs {exact}"
        );
    }
    assert_monotone(&rows);
    let svg = std::fs::read_to_string(out.join("sweep.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("no robust controller"));
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(saved["feasibility_limit"], v["feasibility_limit"]);
}

#[test]
fn sweep_bad_input_exits_2() {
    let (code, _, err) = lmisyn(&["sweep", "problems/compleib/NN2.toml", "--scale", "0:1:3"]);
    assert_eq!(code, 2);
    assert!(err.contains("uncertainty"), "{err}");
    let (code, _, err) = lmisyn(&["sweep", "problems/twip_paper.toml", "--scale", "1:0:3"]);
    assert_eq!(code, 2);
    assert!(err.contains("--scale"), "{err}");
}

/// Robust H2 on the TWIP paper model, scales 0.2, 0.6, 1.0, 1.4 of its ±5 % box: γ grows with the
/// scale, the limit lies between 1.0 and 1.4 (docs/twip_model.md: quadratic stabilisability up to about
/// ±6 %), and `synth` agrees on both sides of it. About 35 s in a release build.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "about 35 s with --release, tens of minutes in a debug build"
)]
fn twip_sweep_is_monotone_and_the_limit_separates_feasible_from_infeasible() {
    let dir = scratch("twip");
    let (code, stdout, err) = lmisyn(&[
        "sweep",
        "problems/twip_paper.toml",
        "--scale",
        "0.2:1.4:4",
        "--method",
        "h2",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let rows = csv_rows(&dir.join("sweep.csv"));
    assert_eq!(rows.len(), 4);
    assert_monotone(&rows);
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .all(|w| !w.as_str().unwrap().contains("decreases")),
        "{}",
        v["warnings"]
    );
    let limit = v["feasibility_limit"].as_f64().unwrap();
    assert!(limit > 1.0 && limit < 1.4, "{limit}");
    let hi = v["limit"]["smallest_not_feasible"].as_f64().unwrap();
    assert!(hi - limit <= 1e-3 * limit * (1.0 + 1e-9));

    let problem = Problem::from_file(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("problems/twip_paper.toml")
            .as_path(),
    )
    .unwrap();
    let options = SynthOptions {
        method: Method::H2,
        ..SynthOptions::default()
    };
    let below = synthesize(
        &problem.plant.scaled_box(0.9 * limit),
        &options,
        &mut Silent,
    )
    .unwrap();
    assert!(
        matches!(below.status, SynthStatus::Optimal | SynthStatus::Feasible),
        "{}",
        below.message
    );
    let above = synthesize(
        &problem.plant.scaled_box(1.1 * limit),
        &options,
        &mut Silent,
    )
    .unwrap();
    assert_not_feasible(&above);
}

/// Runs `lmisyn sweep` with `--json --out DIR`; the JSON and the CSV rows.
fn run_sweep(
    problem: &Path,
    scale: &str,
    method: &str,
    dir: &Path,
) -> (
    serde_json::Value,
    Vec<std::collections::BTreeMap<String, String>>,
) {
    let (code, stdout, err) = lmisyn(&[
        "sweep",
        problem.to_str().unwrap(),
        "--scale",
        scale,
        "--method",
        method,
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    (v, csv_rows(&dir.join("sweep.csv")))
}

fn feasible(r: &lmisyn::synth::SynthResult) -> bool {
    matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible)
}

/// Above a limit: no gain, and either a proven infeasibility verdict or an honest "undecided"
/// (the solver said infeasible, but no certificate survived the independent check — near the
/// limit a common-Lyapunov infeasibility proof has too small a margin for double precision;
/// `docs/contracts.md`, "Two rules behind the codes").
fn assert_not_feasible(r: &lmisyn::synth::SynthResult) {
    assert!(
        not_feasible(r),
        "{:?}: {} {:?}",
        r.status,
        r.message,
        r.notes
    );
}

fn not_feasible(r: &lmisyn::synth::SynthResult) -> bool {
    use lmisyn::synth::Note;
    r.k.is_none()
        && match r.status {
            // Proven by the PBH pre-check at a vertex, or by a checked dual certificate.
            SynthStatus::Infeasible => {
                r.infeasibility
                    .as_ref()
                    .is_some_and(|i| i.reason.contains("PBH"))
                    || r.notes
                        .iter()
                        .any(|n| matches!(n, Note::InfeasibilityProven { .. }))
            }
            SynthStatus::NumericalFailure => r
                .notes
                .iter()
                .any(|n| matches!(n, Note::InfeasibilityNotProven { .. })),
            _ => false,
        }
}

/// Robust H∞ on the uncontrollable-mode plant: no input reaches `x1' = (−1 + δ) x1 + w1`, so
/// `‖T_zw‖∞ ≥ ‖1/(s + 1 − δ)‖∞ = 1/(1 − δ)` at the worst vertex δ = scale/2, attained with
/// K = 0: γ*(scale) = 1/(1 − scale/2) up to the limit 2. `synth` agrees on both sides of it.
#[test]
fn hinf_sweep_has_the_known_gamma_curve_and_limit() {
    let dir = scratch("mode-hinf");
    let p = dir.join("mode.toml");
    std::fs::write(&p, UNCONTROLLABLE_MODE).unwrap();
    let (v, rows) = run_sweep(&p, "0.5:3.5:4", "hinf", &dir.join("out"));
    assert_eq!(v["monotone"], true, "{}", v["warnings"]);
    assert_monotone(&rows);
    for (r, s) in rows.iter().zip([0.5f64, 1.5]) {
        let exact = 1.0 / (1.0 - 0.5 * s);
        let g = num(r, "gamma").unwrap();
        // The verified bound of the returned gain: at least γ*, and within rtol + back-off of it.
        assert!(
            g >= exact * (1.0 - 1e-9) && g <= exact * (1.0 + 1e-3),
            "scale {s}: {g} vs {exact}"
        );
    }
    let limit = v["feasibility_limit"].as_f64().unwrap();
    assert!(limit < 2.0 && limit > 2.0 * (1.0 - 2e-3), "{limit}");

    let plant = Problem::from_file(&p).unwrap().plant;
    let options = SynthOptions::default();
    let below = synthesize(&plant.scaled_box(0.95 * limit), &options, &mut Silent).unwrap();
    assert!(feasible(&below), "{}", below.message);
    let exact = 1.0 / (1.0 - 0.475 * limit);
    assert!(
        below.gamma.unwrap() >= exact * (1.0 - 1e-9),
        "{}",
        below.message
    );
    let above = synthesize(&plant.scaled_box(1.05 * limit), &options, &mut Silent).unwrap();
    assert_not_feasible(&above);
}

/// `x1' = x2`, `x2' = x1 + w + b u`, `z = [x1; u]` with an uncertain input gain
/// `b ∈ 1 + [−0.5, 0.5]·scale`. For fixed b the H∞ game Riccati equation has the LQR form with
/// `R⁻¹ = b² − γ⁻²`, so γ*(b) = 1/b, and a robust design covers the weakest vertex:
/// γ(scale) ≥ 1/(1 − scale/2). From scale 2 on the box contains b = 0, where the unstable A
/// admits no Lyapunov certificate at all: the limit is 2.
const INPUT_GAIN: &str = r#"name = "gain"
[plant]
A = [[0.0, 1.0], [1.0, 0.0]]
B1 = [[0.0], [1.0]]
B2 = [[0.0], [1.0]]
C1 = [[1.0, 0.0], [0.0, 0.0]]
D12 = [[0.0], [1.0]]
[[uncertainty]]
name = "b"
range = [-0.5, 0.5]
B2 = [[0.0], [1.0]]
"#;

/// Robust H∞ sweep on a plant where the gain matters: the best-bound curve is non-decreasing,
/// at or below each scale's own design and confirmed by the analysis; every own γ respects the
/// lower bound; the limit agrees with `synth` at 0.95× and 1.05×. Well under a second.
#[test]
fn hinf_sweep_bound_curve_is_monotone_and_the_limit_matches_synth() {
    let dir = scratch("gain-hinf");
    let p = dir.join("gain.toml");
    std::fs::write(&p, INPUT_GAIN).unwrap();
    let (v, rows) = run_sweep(&p, "0.2:2.6:7", "hinf", &dir.join("out"));
    assert_eq!(v["monotone"], true, "{}", v["warnings"]);
    assert_monotone(&rows);
    let mut feasible_scales = 0;
    for r in &rows {
        let s: f64 = r["scale"].parse().unwrap();
        let Some(g) = num(r, "gamma") else { continue };
        feasible_scales += 1;
        let lower = 1.0 / (1.0 - 0.5 * s);
        assert!(g >= lower * (1.0 - 1e-9), "scale {s}: {g} below {lower}");
        assert!(num(r, "gamma_bound").unwrap() >= lower * (1.0 - 1e-9));
    }
    assert_eq!(feasible_scales, 5, "{rows:?}"); // 0.2 … 1.8
    let limit = v["feasibility_limit"].as_f64().unwrap();
    assert!(limit > 1.9 && limit < 2.0, "{limit}");

    let plant = Problem::from_file(&p).unwrap().plant;
    let options = SynthOptions::default();
    let below = synthesize(&plant.scaled_box(0.95 * limit), &options, &mut Silent).unwrap();
    assert!(feasible(&below), "{}", below.message);
    let above = synthesize(&plant.scaled_box(1.05 * limit), &options, &mut Silent).unwrap();
    assert_not_feasible(&above);
}
