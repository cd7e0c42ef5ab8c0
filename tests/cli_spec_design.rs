//! The robust designs for the paper's specs (`problems/paper/*_specs.toml`, issue 16 item 4),
//! through the binary: each file synthesises robustly as `lmisyn paper` does it (`--method h2`,
//! its disk imposed), and `verify` of the gain over the *shipped* problem's box (nominal, every
//! vertex, the default 100 seeded samples), linear and nonlinear, is checked against the paper's
//! specs (`src/sim/spec.rs`: |φ| ≤ 1°, demanded |T| ≤ 0.5, settling into 2 % within 5 s).
//!
//! What the designs meet is asserted from the runs' own figures (worst pitch, worst torque),
//! independently of verify's verdict; what they miss must be reported as missed: verify's
//! exit code and `pass` agree with its violation counts, and the only violations are settling
//! ones (the trade these weights make, `problems/paper/twip_paper_specs.toml`).

mod common;

use common::lmisyn;
use serde_json::Value;

const DESIGNS: [(&str, &str); 2] = [
    (
        "problems/paper/twip_paper_specs.toml",
        "problems/twip_paper.toml",
    ),
    (
        "problems/paper/twip_table21_specs.toml",
        "problems/twip_table21.toml",
    ),
];

#[test]
fn spec_designs_keep_pitch_and_torque_over_the_shipped_box_and_report_settling() {
    for (design, shipped) in DESIGNS {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("synth");
        let (code, stdout, stderr) = lmisyn(&[
            "synth",
            design,
            "--method",
            "h2",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{design}: {stderr}");
        let r: Value = serde_json::from_str(&stdout).unwrap();
        // The file's disk is imposed and met at every vertex.
        let mo = &r["multi_objective"];
        assert_eq!(mo["regions"][0], "disk:-100,99.9", "{design}: {mo}");
        assert!(
            mo["region_excess"].as_f64().unwrap() < 0.0,
            "{design}: {mo}"
        );
        let gain = out.join("K.csv");
        for model in ["linear", "nonlinear"] {
            let (code, stdout, stderr) = lmisyn(&[
                "verify",
                shipped,
                "--gain",
                gain.to_str().unwrap(),
                "--model",
                model,
                "--no-worst-case",
                "--json",
            ]);
            let v: Value = serde_json::from_str(&stdout).unwrap_or_else(|e| {
                panic!("{design} {model}: {e}: {stderr}");
            });
            assert_eq!(v["runs"], 357, "{design} {model}");
            assert_eq!(v["diverged"], 0, "{design} {model}");
            let w = &v["worst"];
            let pitch = w["pitch_min"]["value"]
                .as_f64()
                .unwrap()
                .abs()
                .max(w["pitch_max"]["value"].as_f64().unwrap().abs())
                .to_degrees();
            assert!(pitch <= 1.0, "{design} {model}: |φ| reached {pitch}°");
            for u in w["peak_u"].as_array().unwrap() {
                let peak = u["value"].as_f64().unwrap();
                assert!(peak <= 0.5, "{design} {model}: |T| reached {peak}");
            }
            let violations = v["violations"].as_object().unwrap();
            for key in violations.keys() {
                assert!(
                    key.starts_with("settled_late") || key.starts_with("never_settled"),
                    "{design} {model}: {key}"
                );
            }
            // The verdict is honest: pass exactly when no run missed anything.
            let pass = violations.is_empty();
            assert_eq!(v["pass"], pass, "{design} {model}");
            assert_eq!(v["passed"] == 357, pass, "{design} {model}");
            assert_eq!(code, if pass { 0 } else { 1 }, "{design} {model}");
        }
    }
}

#[test]
fn paper_refuses_a_spec_design_with_another_box() {
    // A copy of the problem directory whose fitted spec design asks ±4 % instead of the shipped
    // ±5 %: the study stops before any stage (exit 2, naming the problem and what differs).
    let dir = tempfile::tempdir().unwrap();
    let problems = dir.path().join("problems");
    std::fs::create_dir_all(problems.join("paper")).unwrap();
    for f in ["twip_paper.toml", "twip_table21.toml"] {
        std::fs::copy(format!("problems/{f}"), problems.join(f)).unwrap();
    }
    for f in [
        "K_h2.csv",
        "K_hinf.csv",
        "twip_paper_specs.toml",
        "twip_table21_specs.toml",
    ] {
        std::fs::copy(
            format!("problems/paper/{f}"),
            problems.join("paper").join(f),
        )
        .unwrap();
    }
    let spec = problems.join("paper/twip_paper_specs.toml");
    let text = std::fs::read_to_string(&spec).unwrap();
    assert!(text.contains("uncertainty = 0.05"));
    std::fs::write(
        &spec,
        text.replace("uncertainty = 0.05", "uncertainty = 0.04"),
    )
    .unwrap();
    let (code, _, stderr) = lmisyn(&[
        "paper",
        "--problems",
        problems.to_str().unwrap(),
        "--out",
        dir.path().join("out").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(
        stderr.contains("twip_paper_specs") && stderr.contains("box"),
        "{stderr}"
    );
}
