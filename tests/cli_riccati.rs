//! The `riccati` command end to end: γ* of the TWIP paper model, the H2 gain against the LQR
//! closed form and SciPy's reference, `--out` files, and exit codes.

use nalgebra::DMatrix;
mod common;
use common::lmisyn;

fn temp_dir(tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("lmisyn-cli-riccati-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn matrix(v: &serde_json::Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

fn toml_matrix(t: &toml::Value, key: &str) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = t["plant"][key].clone().try_into().unwrap();
    DMatrix::from_fn(rows.len(), rows[0].len(), |i, j| rows[i][j])
}

/// γ* of `problems/twip_paper.toml`. Independent measurement: SciPy 1.17
/// (`solve_continuous_are` with B = [B2 B1], R = diag(I, −γ² I), the admissibility test of
/// `tools/compleib_reference.py`, bisection to 1e-10) on this file's matrices gives 1.5184729.
/// (docs/twip_model.md quotes 1.51831 for the model "recovered from the paper"; with the file's
/// rounded coefficients both SciPy and lmisyn give 1.518473, 1.1e-4 above it.)
const TWIP_GAMMA_STAR_SCIPY: f64 = 1.518_472_929_5;

#[test]
fn twip_hinf_gamma_star_and_verified_gain() {
    let dir = temp_dir("twip");
    let (code, out, err) = lmisyn(&[
        "riccati",
        "problems/twip_paper.toml",
        "--method",
        "hinf",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["method"], "riccati");
    assert_eq!(v["status"], "optimal");
    let gamma_star = v["gamma_star"].as_f64().unwrap();
    let rel = (gamma_star - TWIP_GAMMA_STAR_SCIPY).abs() / TWIP_GAMMA_STAR_SCIPY;
    assert!(rel < 1e-5, "γ* = {gamma_star}, rel. difference {rel:e}");
    let gamma = v["gamma"].as_f64().unwrap();
    let lower = v["gamma_lower"].as_f64().unwrap();
    assert!(lower <= gamma_star && gamma_star < gamma);
    let hinf = v["verified"]["hinf_norm"].as_f64().unwrap();
    assert!(
        hinf <= gamma && hinf >= lower,
        "‖T‖∞ = {hinf}, [{lower}, {gamma}]"
    );
    assert!(v["verified"]["max_real_eig"].as_f64().unwrap() < 0.0);
    // --out: K.csv is the gain file of the JSON, result.json the same object.
    let k_file = std::fs::read_to_string(dir.join("K.csv")).unwrap();
    let k_csv = lmisyn::problem::gain_file::read_gain(k_file.as_bytes(), "K.csv").unwrap();
    assert_eq!(k_csv, matrix(&v["K"]));
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap();
    assert_eq!(saved, v);
    let p_file = std::fs::read_to_string(dir.join("P.csv")).unwrap();
    assert_eq!(p_file.lines().count(), 6);
    // A larger back-off gives a larger γ.
    let (code, out2, _) = lmisyn(&[
        "riccati",
        "problems/twip_paper.toml",
        "--method",
        "hinf",
        "--backoff",
        "0.05",
        "--json",
    ]);
    assert_eq!(code, 0);
    let v2: serde_json::Value = serde_json::from_str(&out2).unwrap();
    let g2 = v2["gamma"].as_f64().unwrap();
    assert!((g2 - 1.05 * v2["gamma_star"].as_f64().unwrap()).abs() < 1e-12 * g2);
}

#[test]
fn h2_gain_is_the_lqr_closed_form_and_matches_scipy() {
    // AC3: SciPy's LQR optimum from tests/data/compleib_reference.csv.
    let reference = std::fs::read_to_string("tests/data/compleib_reference.csv").unwrap();
    let row = reference.lines().find(|l| l.starts_with("AC3,")).unwrap();
    let scipy_h2: f64 = row.split(',').nth(3).unwrap().parse().unwrap();
    let (code, out, err) = lmisyn(&[
        "riccati",
        "problems/compleib/AC3.toml",
        "--method",
        "h2",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let t: toml::Value = std::fs::read_to_string("problems/compleib/AC3.toml")
        .unwrap()
        .parse()
        .unwrap();
    let (a, b1, b2, c1, d12) = (
        toml_matrix(&t, "A"),
        toml_matrix(&t, "B1"),
        toml_matrix(&t, "B2"),
        toml_matrix(&t, "C1"),
        toml_matrix(&t, "D12"),
    );
    let (k, p) = (matrix(&v["K"]), matrix(&v["P"]));
    let r = d12.transpose() * &d12;
    let rinv = r.clone().try_inverse().unwrap();
    // K = R⁻¹ (B2ᵀ P + D12ᵀ C1).
    let k_closed = &rinv * (b2.transpose() * &p + d12.transpose() * &c1);
    assert!(
        (&k - &k_closed).norm() < 1e-10 * k.norm(),
        "K differs from R⁻¹(B2ᵀP + D12ᵀC1)"
    );
    // P solves the CARE (residual computed here).
    let pbs = &p * &b2 + c1.transpose() * &d12;
    let res = a.transpose() * &p + &p * &a + c1.transpose() * &c1 - &pbs * &rinv * pbs.transpose();
    assert!(res.norm() < 1e-10 * (p.norm() * a.norm() + (c1.transpose() * &c1).norm()));
    let h2 = (b1.transpose() * &p * &b1).trace().sqrt();
    assert!(
        (h2 - scipy_h2).abs() < 1e-8 * scipy_h2,
        "{h2} vs SciPy {scipy_h2}"
    );
    assert!((v["h2_optimum"].as_f64().unwrap() - scipy_h2).abs() < 1e-8 * scipy_h2);
    let verified = v["verified"]["h2_norm"].as_f64().unwrap();
    assert!((verified - scipy_h2).abs() < 1e-6 * scipy_h2);
    assert!(v["gamma"].as_f64().unwrap() >= verified);
}

#[test]
fn exit_codes() {
    let dir = temp_dir("codes");
    let d11 = dir.join("d11.toml");
    std::fs::write(
        &d11,
        "[plant]\nA = [[1.0]]\nB1 = [[1.0]]\nB2 = [[1.0]]\nC1 = [[1.0], [0.0]]\nD11 = [[0.5], [0.0]]\nD12 = [[0.0], [1.0]]\n",
    )
    .unwrap();
    let unstab = dir.join("unstab.toml");
    std::fs::write(
        &unstab,
        "[plant]\nA = [[1.0, 0.0], [0.0, -1.0]]\nB1 = [[1.0], [1.0]]\nB2 = [[0.0], [1.0]]\nC1 = [[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]\nD12 = [[0.0], [0.0], [1.0]]\n",
    )
    .unwrap();
    let (d11, unstab) = (d11.to_str().unwrap(), unstab.to_str().unwrap());
    for method in ["h2", "hinf"] {
        let (code, out, err) = lmisyn(&["riccati", d11, "--method", method]);
        assert_eq!(code, 2, "D11 ≠ 0, {method}: {err}");
        assert!(err.contains("D11") && err.contains("lmisyn synth"), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(out.is_empty());
        let (code, out, err) = lmisyn(&["riccati", unstab, "--method", method, "--json"]);
        assert_eq!(code, 1, "not stabilisable, {method}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["status"], "infeasible");
        assert!(v["K"].is_null() && v["gamma"].is_null());
        assert!(err.contains("stabilisable"), "{err}");
    }
    let ac3 = "problems/compleib/AC3.toml";
    let bad: &[&[&str]] = &[
        &["riccati", ac3],
        &["riccati", ac3, "--method", "lqg"],
        &["riccati", ac3, "--method", "hinf", "--backoff", "-1"],
        &["riccati", ac3, "--method", "hinf", "--backoff", "NaN"],
        &["riccati", ac3, "--method", "hinf", "--frobnicate"],
        &["riccati", "does/not/exist.toml", "--method", "h2"],
    ];
    for args in bad {
        let (code, out, err) = lmisyn(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(out.is_empty() && !err.trim().is_empty(), "{args:?}");
    }
}
