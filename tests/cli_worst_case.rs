//! `analyze --worst-case` and the worst-case section of `verify`, end to end: the verdicts on the
//! shipped examples against their closed forms, the JSON keys of docs/contracts.md, bad flags.

mod common;
use common::lmisyn;

const INTERIOR: &str = "problems/worst_case/interior_worst.toml";
const OSCILLATOR: &str = "problems/worst_case/oscillator.toml";
const K0: &str = "problems/worst_case/K0.csv";

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = lmisyn(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

/// problems/worst_case/interior_worst.toml: eigenvalues −0.8 ± √(1 − 3δ²), −0.3 at both
/// vertices of [−½, ½] and +0.2 at δ = 0. The vertex check passes; the whole-box analysis finds
/// the unstable centre.
#[test]
fn interior_worst_example_is_unstable_near_zero_while_the_vertices_pass() {
    let v = json(&["analyze", INTERIOR, "--gain", K0, "--worst-case", "--json"]);
    let vertex_worst = v["worst"]["max_real_eig"]["value"].as_f64().unwrap();
    assert!((vertex_worst + 0.3).abs() < 1e-12, "{vertex_worst}");
    assert!(v["closed_loop"]
        .as_array()
        .unwrap()
        .iter()
        .all(|p| p["stability"] == "stable"));
    let wc = &v["worst_case"];
    assert_eq!(wc["verdict"], "not_robustly_stable");
    let a = &wc["spectral_abscissa"];
    let lower = a["lower"].as_f64().unwrap();
    assert!((lower - 0.2).abs() < 1e-9, "{lower}");
    let delta = a["delta"].as_array().unwrap();
    assert_eq!(delta.len(), 1);
    assert!(delta[0].as_f64().unwrap().abs() < 1e-3, "{delta:?}");
    assert!(a["upper"].as_f64().unwrap() >= 0.2);
    assert_eq!(wc["destabilizing_delta"], a["delta"]);
    // The H∞ norm is +∞ at the destabilising point: null with its reason.
    let h = &wc["hinf_norm"];
    assert!(h["lower"].is_null() && h["upper"].is_null());
    assert_eq!(h["lower_reason"], "unstable");
    assert!(h["delta"].is_array());
    assert!(wc["parameter_variation"].is_null());
}

/// problems/worst_case/oscillator.toml: A = [[−0.1, 1], [−k, −0.1]], k ∈ [1, 4]: worst abscissa
/// −0.1 for every constant δ; only the vertex-dependent certificate proves it (time-varying
/// stiffness is not covered). ‖T‖∞ = 1/(2·0.1·√k), worst 5 at k = 1 (δ = −1).
#[test]
fn oscillator_is_robustly_stable_for_constant_parameters_only() {
    let v = json(&[
        "analyze",
        OSCILLATOR,
        "--gain",
        K0,
        "--worst-case",
        "--json",
    ]);
    let wc = &v["worst_case"];
    assert_eq!(wc["verdict"], "robustly_stable");
    assert_eq!(wc["parameter_variation"], "constant");
    let a = &wc["spectral_abscissa"];
    let (lower, upper) = (a["lower"].as_f64().unwrap(), a["upper"].as_f64().unwrap());
    assert!((lower + 0.1).abs() < 1e-12 && (-0.1..-0.1 + 1e-6).contains(&upper));
    assert_eq!(a["upper_from"], "vertex");
    let h = &wc["hinf_norm"];
    assert!((h["lower"].as_f64().unwrap() - 5.0).abs() < 1e-9);
    let hu = h["upper"].as_f64().unwrap();
    assert!((5.0..5.0 + 1e-6).contains(&hu), "{hu}");
    assert_eq!(h["delta"][0].as_f64(), Some(-1.0));

    let (code, out, _) = lmisyn(&["analyze", OSCILLATOR, "--gain", K0, "--worst-case"]);
    assert_eq!(code, 0);
    assert!(out.contains("for constant parameters"), "{out}");
    assert!(
        out.contains("time-varying parameters are not covered"),
        "{out}"
    );
    assert!(out.contains("d=-1"), "{out}");
}

#[test]
fn bad_worst_case_flags_exit_2() {
    let cases: [&[&str]; 5] = [
        &["analyze", INTERIOR, "--worst-case"],
        &[
            "analyze",
            INTERIOR,
            "--gain",
            K0,
            "--worst-case",
            "--starts",
            "many",
        ],
        &["analyze", INTERIOR, "--gain", K0, "--starts", "8"],
        &[
            "analyze",
            INTERIOR,
            "--gain",
            K0,
            "--worst-case",
            "--time-limit",
            "-1",
        ],
        &[
            "analyze",
            INTERIOR,
            "--gain",
            K0,
            "--worst-case",
            "--time-limit",
            "nan",
        ],
    ];
    for args in cases {
        let (code, out, err) = lmisyn(args);
        assert_eq!(code, 2, "{args:?}: {out} {err}");
        assert!(!err.trim().is_empty());
    }
    let (code, out, err) = lmisyn(&[
        "analyze",
        INTERIOR,
        "--gain",
        K0,
        "--worst-case",
        "--time-limit",
        "0",
        "--json",
    ]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "bad_input");
}

/// `verify` carries the same section (JSON `worst_case`, also in verify.json) unless
/// --no-worst-case.
#[test]
fn verify_reports_the_worst_case() {
    let dir = std::env::temp_dir().join(format!("lmisyn-wc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let problem = dir.join("interior_specs.toml");
    let text = std::fs::read_to_string(INTERIOR).unwrap()
        + "[specs]\nx0 = [0.01, 0.0]\nchannels = [0]\npitch_state = 1\n";
    std::fs::write(&problem, text).unwrap();
    let p = problem.to_str().unwrap();
    let out_dir = dir.join("out");
    let (code, out, err) = lmisyn(&[
        "verify",
        p,
        "--gain",
        K0,
        "--samples",
        "4",
        "--json",
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    // The vertices are stable; the exit code is that of the simulations, not of the verdict.
    assert!(code == 0 || code == 1, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["worst_case"]["verdict"], "not_robustly_stable");
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("verify.json")).unwrap())
            .unwrap();
    assert_eq!(file["worst_case"], v["worst_case"]);
    let (_, text, _) = lmisyn(&["verify", p, "--gain", K0, "--samples", "4"]);
    assert!(text.contains("NOT robustly stable"), "{text}");
    let (_, out, _) = lmisyn(&[
        "verify",
        p,
        "--gain",
        K0,
        "--samples",
        "4",
        "--json",
        "--no-worst-case",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v.get("worst_case").is_none());
}
