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
