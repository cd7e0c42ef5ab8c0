//! The `analyze` command end to end: exit codes, one-line errors, JSON keys.

mod common;
use common::lmisyn;

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("lmisyn-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn open_loop_json_has_contract_keys() {
    let (code, out, _) = lmisyn(&["analyze", "problems/compleib/AC1.toml", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["open_loop_eigenvalues"].as_array().unwrap().len(), 5);
    assert_eq!(v["stabilizability"]["stabilizable"], true);
}

#[test]
fn unstable_gain_is_reported_infinite_not_finite() {
    // K = 0 on an open-loop marginal plant (AC1 has a pole at 0): closed loop marginal.
    let k = temp_file("zero.csv", "0,0,0,0,0\n0,0,0,0,0\n0,0,0,0,0\n");
    let (code, out, _) = lmisyn(&[
        "analyze",
        "problems/compleib/AC1.toml",
        "--gain",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["nominal"]["hinf_norm"].is_null());
    assert!(v["nominal"]["h2_norm"].is_null());
    assert_eq!(v["nominal"]["hinf_norm_reason"], "marginal");
    assert!(v["worst"].is_object() && v["closed_loop"].is_array());
}

#[test]
fn bad_inputs_exit_2_with_one_line() {
    let wrong = temp_file("wrong.csv", "1,2,3\n");
    let cases: Vec<Vec<String>> = vec![
        vec!["analyze".into(), "does/not/exist.toml".into()],
        vec![
            "analyze".into(),
            "problems/compleib/AC1.toml".into(),
            "--gain".into(),
            wrong.display().to_string(),
        ],
        vec![
            "analyze".into(),
            "problems/compleib/AC1.toml".into(),
            "--frobnicate".into(),
        ],
        vec![
            "analyze".into(),
            temp_file("bad.toml", "[plant]\nA = [[1.0, 2.0]]\n")
                .display()
                .to_string(),
        ],
    ];
    for args in cases {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = lmisyn(&refs);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!err.trim().is_empty());
        if !args.iter().any(|a| a == "--frobnicate") {
            assert_eq!(err.trim().lines().count(), 1, "{err}");
        }
    }
}

/// A stiff but plainly stable loop: `A = diag(−1e10, −1)`, `B1 = [1; 1]`, `B2 = e1`, `C1 = I`,
/// `D12 = 0`, `K = 0`. Both poles are stable and perfectly conditioned; the tolerance of the
/// spectral radius (1e-10 · 1e10 = 1) used to swallow the pole at −1 and call the loop marginal,
/// with no norms (issue 18).
///
/// Closed forms, with `T(s) = C1 (sI − A)⁻¹ B1 = [1/(s + 1e10); 1/(s + 1)]` (D11 = 0, and with
/// K = 0 the closed loop is the open loop):
/// - H2: the Gramian P of `A P + P Aᵀ + B1 B1ᵀ = 0` has `P11 = 1/(2·1e10)`, `P22 = 1/2`, so
///   `‖T‖₂² = trace(C1 P C1ᵀ) = P11 + P22 = 1/(2e10) + 1/2`.
/// - H∞: `σ_max(T(jω))² = 1/(ω² + 1e20) + 1/(ω² + 1)`, decreasing in ω, so the peak is at ω = 0:
///   `‖T‖∞ = √(1 + 1e-20)` (1 in double precision).
#[test]
fn a_stiff_stable_loop_is_stable_with_its_closed_form_norms() {
    let problem = temp_file(
        "stiff.toml",
        "[plant]\nA = [[-1e10, 0.0], [0.0, -1.0]]\nB1 = [[1.0], [1.0]]\nB2 = [[1.0], [0.0]]\n\
         C1 = [[1.0, 0.0], [0.0, 1.0]]\nD12 = [[0.0], [0.0]]\n",
    );
    let k = temp_file("stiff_k0.csv", "0,0\n");
    let (code, out, err) = lmisyn(&[
        "analyze",
        problem.to_str().unwrap(),
        "--gain",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["open_loop_stability"], "stable");
    let nominal = &v["nominal"];
    assert_eq!(nominal["stability"], "stable", "{nominal}");
    assert_eq!(nominal["max_real_eig"], -1.0);
    let h2 = nominal["h2_norm"]
        .as_f64()
        .unwrap_or_else(|| panic!("{nominal}"));
    let h2_want = (1.0 / 2e10 + 0.5f64).sqrt();
    assert!((h2 - h2_want).abs() <= 1e-12 * h2_want, "{h2} vs {h2_want}");
    let hinf = nominal["hinf_norm"]
        .as_f64()
        .unwrap_or_else(|| panic!("{nominal}"));
    let hinf_want = (1.0 + 1e-20f64).sqrt();
    assert!((hinf - hinf_want).abs() <= 1e-9, "{hinf} vs {hinf_want}");
    assert_eq!(nominal["hinf_peak_frequency"], 0.0);
    assert!(nominal["h2_norm_reason"].is_null() && nominal["hinf_norm_reason"].is_null());
}
