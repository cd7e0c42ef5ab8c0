//! `lmisyn compare`: both designs, side by side, with the agreement the theory demands.

use std::process::Command;

#[test]
fn compare_on_a_compleib_plant_agrees_where_theory_says_it_must() {
    let out = Command::new(env!("CARGO_BIN_EXE_lmisyn"))
        .args(["compare", "problems/compleib/AC3.toml", "--json"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = v["comparisons"].as_array().unwrap();
    assert_eq!(c.len(), 2);
    // H2: the LMI bound equals the LQR optimum, and on AC3 the gains coincide (the optimal gain
    // is unique on the states the disturbance excites).
    let h2 = &c[0];
    assert_eq!(h2["method"], "h2");
    let lmi = h2["lmi"]["gamma"].as_f64().unwrap();
    let lqr = h2["riccati"]["h2_optimum"].as_f64().unwrap();
    assert!((lmi - lqr).abs() <= 1e-4 * lqr, "LMI {lmi} vs LQR {lqr}");
    assert!(h2["gain_relative_difference"].as_f64().unwrap() < 1e-3);
    // H-infinity: both verified, best gamma within 1e-3 of gamma*.
    let hinf = &c[1];
    assert!(
        hinf["gamma_best_relative_difference"]
            .as_f64()
            .unwrap()
            .abs()
            < 1e-3
    );
    assert!(
        hinf["lmi"]["verified"]["hinf_norm"].as_f64().unwrap()
            <= hinf["lmi"]["gamma"].as_f64().unwrap()
    );
    assert!(hinf["explanation"].as_str().unwrap().contains("not unique"));
}

/// The README's example plant ("Problem files") with a direct feedthrough D11 ≠ 0: the H2 norm
/// of every closed loop is infinite, so the H2 LMI design cannot run (exit 2).
const README_EXAMPLE_D11: &str = "name = \"example\"\n[plant]\nA   = [[0.0, 1.0], [2.0, -1.0]]\nB1  = [[0.0], [1.0]]\nB2  = [[0.0], [1.0]]\nC1  = [[1.0, 0.0], [0.0, 0.0]]\nD12 = [[0.0], [1.0]]\nD11 = [[0.5],[0.0]]\n[[uncertainty]]\nname  = \"a21\"\nrange = [-0.2, 0.2]\nA     = [[0.0, 0.0], [2.0, 0.0]]\n";

/// Exit 2 comes with its reason on stderr, naming the file, not only in the table on stdout
/// (issue 18: stderr was empty); under `--json` stdout is still the one comparison object.
#[test]
fn an_h2_design_that_cannot_run_says_why_on_stderr() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("d11.toml");
    std::fs::write(&file, README_EXAMPLE_D11).unwrap();
    let f = file.to_str().unwrap();
    for json in [false, true] {
        let mut args = vec!["compare", f, "--method", "h2"];
        if json {
            args.push("--json");
        }
        let out = Command::new(env!("CARGO_BIN_EXE_lmisyn"))
            .args(&args)
            .output()
            .unwrap();
        let (stdout, stderr) = (
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
        );
        assert_eq!(out.status.code(), Some(2), "{stdout}{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(
            stderr.starts_with(&format!("lmisyn: error: {f}: "))
                && stderr.contains("H2 synthesis needs D11 = 0"),
            "{stderr}"
        );
        if json {
            let v: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
            assert!(v["comparisons"][0]["lmi"].is_null(), "{stdout}");
            assert!(v["comparisons"][0]["lmi_error"]
                .as_str()
                .unwrap()
                .contains("D11"));
        }
    }
}
