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
