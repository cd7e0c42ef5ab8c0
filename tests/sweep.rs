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

fn csv_rows(path: &Path) -> Vec<csv::StringRecord> {
    csv::Reader::from_path(path)
        .unwrap()
        .records()
        .map(Result::unwrap)
        .collect()
}

/// The (gamma, status) columns must never show γ decreasing with the scale by more than `rtol`,
/// and no feasible scale may follow an infeasible one.
fn assert_monotone(rows: &[csv::StringRecord], rtol: f64) {
    let mut best = 0.0f64;
    let mut lost = false;
    for r in rows {
        let feasible = matches!(&r[1], "optimal" | "feasible");
        if !feasible {
            lost = true;
            continue;
        }
        assert!(
            !lost,
            "feasible at scale {} after an infeasible scale",
            &r[0]
        );
        let g: f64 = r[2].parse().unwrap();
        assert!(
            g >= best * (1.0 - rtol),
            "gamma {g} at scale {} below {best}",
            &r[0]
        );
        best = best.max(g);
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
    let status: Vec<&str> = rows.iter().map(|r| r.get(1).unwrap()).collect();
    assert_eq!(status[2..], ["infeasible", "infeasible"]);
    // H2 norm of x1 at the worst vertex, 1/sqrt(2(1 − 0.5 s)), at the feasible scales 0.5 and 1.5.
    for (r, s) in rows.iter().zip([0.5f64, 1.5]) {
        let g: f64 = r[2].parse().unwrap();
        let exact = 1.0 / (2.0 * (1.0 - 0.5 * s)).sqrt();
        assert!(
            g >= exact * (1.0 - 1e-6) && g <= exact * 1.01,
            "scale {s}: {g} vs {exact}"
        );
    }
    assert_monotone(&rows, 1e-3);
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
/// scale, the limit lies between 1.0 and 1.4 (GUIDE §4: quadratic stabilisability up to about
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
    assert_monotone(&rows, 6e-4);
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
    assert_eq!(above.status, SynthStatus::Infeasible, "{}", above.message);
}
