//! `--lyapunov vertex` through the binary (`src/synth/vertex_lyapunov.rs`): on the paper's robust
//! TWIP problem the vertex-dependent design certifies a smaller γ than the common design that the
//! same call runs (the second method), and the worst case over the whole box, found by
//! `analyze --worst-case` from K alone, contradicts neither stability nor γ; bad combinations exit
//! 2; `sweep` carries the flag into its JSON.

mod common;
use common::lmisyn;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = lmisyn(args);
    assert_eq!(code, 0, "{args:?}: {err}\n{out}");
    serde_json::from_str(&out).unwrap()
}

/// `analyze --worst-case` of the gain in `k` over the problem's whole box (16 starts, 20 s).
fn worst_case(problem: &str, k: &std::path::Path) -> serde_json::Value {
    let a = json(&[
        "analyze",
        problem,
        "--gain",
        k.to_str().unwrap(),
        "--worst-case",
        "--starts",
        "16",
        "--time-limit",
        "20",
        "--json",
    ]);
    a["worst_case"].clone()
}

#[test]
fn twip_vertex_design_beats_common_and_survives_the_worst_case_search() {
    let dir = std::env::temp_dir().join(format!("lmisyn-vertex-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.to_str().unwrap();
    let r = json(&[
        "synth",
        "problems/twip_paper.toml",
        "--method",
        "hinf",
        "--lyapunov",
        "vertex",
        "--json",
        "--quiet",
        "--out",
        out,
    ]);
    assert_eq!(r["lyapunov"], "vertex");
    let v = &r["vertex_lyapunov"];
    assert_eq!(v["parameters_covered"], "constant");
    assert_eq!(v["points_certified"], 256);
    let gamma = r["gamma"].as_f64().unwrap();
    let common = v["common_level"].as_f64().unwrap();
    // Measured: 10.11 against 10.83 (scripts/bench-lyapunov); the test asks for a 3 % gain.
    assert!(
        gamma < 0.97 * common,
        "γ {gamma} against the common design's {common}"
    );
    let worst = r["verified"]["hinf_norm"].as_f64().unwrap();
    assert!(worst <= gamma && r["verified"]["all_stable"] == true);
    let codes: Vec<&str> = r["notes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n["code"].as_str().unwrap())
        .collect();
    assert!(codes.contains(&"constant_parameters_only"), "{codes:?}");
    assert!(r["X"].is_null());

    let wc = worst_case("problems/twip_paper.toml", &dir.join("K.csv"));
    let abscissa = wc["spectral_abscissa"]["lower"].as_f64().unwrap();
    assert!(abscissa < 0.0, "the search found an unstable δ: {wc}");
    let found = wc["hinf_norm"]["lower"].as_f64().unwrap();
    assert!(
        found <= gamma,
        "the search found ‖T‖∞ = {found} above γ = {gamma}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// ±6.6 % on the fitted TWIP, near the edge of quadratic stabilisability (the common H∞ sweep's
/// limit is ±6.67 %, `results/twip/sweep_twip_paper_hinf_limit/`): every plain H2 solve fails
/// there, and the common H2 design is posed at the stabilisability margin SDP's certificate,
/// scaled until it satisfies the H2 Lyapunov LMI (note `h2_from_stabilizing_certificate`); its
/// bound holds at every vertex, `--lyapunov vertex` is never worse, and the worst-case search
/// over the whole box finds no unstable δ for either gain.
#[test]
fn twip_h2_near_the_edge_of_quadratic_stabilisability() {
    let dir = std::env::temp_dir().join(format!("lmisyn-vertex-edge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string("problems/twip_paper.toml").unwrap();
    assert!(text.contains("uncertainty = 0.05"));
    let problem = dir.join("twip_paper_6p6.toml");
    std::fs::write(
        &problem,
        text.replace("uncertainty = 0.05", "uncertainty = 0.066"),
    )
    .unwrap();
    let problem = problem.to_str().unwrap();
    let mut levels = Vec::new();
    for lyapunov in ["common", "vertex"] {
        let out = dir.join(lyapunov);
        let r = json(&[
            "synth",
            problem,
            "--method",
            "h2",
            "--lyapunov",
            lyapunov,
            "--json",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(
            r["status"] == "optimal" || r["status"] == "feasible",
            "{lyapunov}: {}",
            r["message"]
        );
        let codes: Vec<&str> = r["notes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n["code"].as_str().unwrap())
            .collect();
        if lyapunov == "common" {
            assert!(
                codes.contains(&"h2_from_stabilizing_certificate"),
                "{codes:?}"
            );
        }
        let bound = r["gamma"].as_f64().unwrap();
        let worst = r["verified"]["h2_norm"].as_f64().unwrap();
        assert!(r["verified"]["all_stable"] == true);
        assert!(
            worst <= bound,
            "{lyapunov}: H2 norm {worst} above the bound {bound}"
        );
        let wc = worst_case(problem, &out.join("K.csv"));
        let abscissa = wc["spectral_abscissa"]["lower"].as_f64().unwrap();
        assert!(
            abscissa < 0.0,
            "{lyapunov}: the search found an unstable δ: {wc}"
        );
        levels.push(bound);
    }
    assert!(
        levels[1] <= levels[0],
        "vertex {} above common {}",
        levels[1],
        levels[0]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn vertex_with_mixed_place_or_max_gain_is_bad_input() {
    for extra in [
        &[
            "--method",
            "mixed",
            "--hinf-weight",
            "1",
            "--h2-weight",
            "1",
        ][..],
        &["--method", "place", "--region", "re<-1"][..],
        &["--method", "hinf", "--search", "dual", "--max-gain", "10"][..],
    ] {
        let mut args = vec!["synth", "problems/twip_paper.toml", "--lyapunov", "vertex"];
        args.extend_from_slice(extra);
        let (code, _, err) = lmisyn(&args);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains("lyapunov = vertex"), "{err}");
    }
}

#[test]
fn sweep_reports_the_certificate_kind() {
    let dir = std::env::temp_dir().join(format!("lmisyn-vertex-sweep-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("scalar.toml");
    // x' = a x + w + u with a in [0.5, 1.5], z = [x; u].
    std::fs::write(
        &file,
        "name = \"scalar\"\n[plant]\nA = [[1.0]]\nB1 = [[1.0]]\nB2 = [[1.0]]\nC1 = [[1.0], [0.0]]\nD12 = [[0.0], [1.0]]\n[[uncertainty]]\nname = \"a\"\nrange = [-0.5, 0.5]\nA = [[1.0]]\n",
    )
    .unwrap();
    for lyapunov in ["common", "vertex"] {
        let s = json(&[
            "sweep",
            file.to_str().unwrap(),
            "--scale",
            "0.5:1:2",
            "--method",
            "h2",
            "--lyapunov",
            lyapunov,
            "--json",
            "--quiet",
        ]);
        assert_eq!(s["lyapunov"], lyapunov);
        assert_eq!(s["feasibility_limit"].as_f64(), Some(1.0), "{s}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
