//! `lmisyn synth` end to end: exit codes, the JSON contract, output files.

mod common;
use common::lmisyn;

#[test]
fn nominal_hinf_json_contract_and_files() {
    let dir = std::env::temp_dir().join(format!("lmisyn-synth-{}", std::process::id()));
    let (code, out, err) = lmisyn(&[
        "synth",
        "problems/compleib/AC11.toml",
        "--method",
        "hinf",
        "--nominal",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in ["status", "gamma", "gamma_lower", "K", "verified"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!(matches!(v["status"].as_str(), Some("optimal" | "feasible")));
    let gamma = v["gamma"].as_f64().unwrap();
    let norm = v["verified"]["hinf_norm"].as_f64().unwrap();
    assert!(norm <= gamma);
    assert!(v["verified"]["max_real_eig"].as_f64().unwrap() < 0.0);
    assert_eq!(v["K"].as_array().unwrap().len(), 2); // AC11: 2 inputs
                                                     // The gain file round-trips to the same K (u = -K x), and the result JSON is complete.
    let k = std::fs::read_to_string(dir.join("K.csv")).unwrap();
    assert_eq!(k.lines().count(), 2);
    let first: Vec<f64> = k
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let json_first: Vec<f64> = v["K"][0]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(first, json_first);
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap();
    assert_eq!(saved["gamma"], v["gamma"]);
    assert!(dir.join("X.csv").exists());
    // Nothing half-written is left behind (temporaries are dot files, src/cli/temporary.rs).
    assert!(std::fs::read_dir(&dir).unwrap().all(|e| !e
        .unwrap()
        .file_name()
        .to_string_lossy()
        .starts_with('.')));
}

#[test]
fn infeasible_box_exits_1_with_the_reason() {
    let (code, out, _) = lmisyn(&[
        "synth",
        "problems/twip_paper_10pct.toml",
        "--method",
        "h2",
        "--json",
    ]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert!(v["K"].is_null() && v["gamma"].is_null());
    assert!(v["message"].as_str().unwrap().contains("common-Lyapunov"));
    // The verdict carries its proof: the dual certificate passed the rounding-aware check, and
    // the message states what it excludes (a gain limit and the decay rate it was proven at).
    let proven = v["notes"]
        .as_array()
        .unwrap()
        .iter()
        .find(|n| n["code"] == "infeasibility_proven")
        .unwrap_or_else(|| panic!("no proof note: {}", v["notes"]));
    assert!(proven["text"].as_str().unwrap().contains("rounding-aware"));
}

fn write_problem(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("lmisyn-verdict-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file
}

/// `x' = a x + w + b u` with `b ∈ {−1, +1}` at the two vertices and `a = 0.5`: a common gain F
/// would need `0.5 + F < 0` and `0.5 − F < 0`, so no state feedback stabilises the box (closed
/// form), while each vertex alone is stabilisable (PBH passes). `Z₁ = Z₂` is an exact
/// certificate (`E = Σ b_i Z_i = 0`, `G = 2a Σ Z_i > 0`): exit 1, proven.
#[test]
fn a_box_no_common_gain_can_stabilise_is_proven_infeasible() {
    let file = write_problem(
        "sign.toml",
        "[plant]\nA = [[0.5]]\nB1 = [[1.0]]\nB2 = [[0.0]]\nC1 = [[1.0], [0.0]]\nD12 = [[0.0], [1.0]]\n[[uncertainty]]\nname = \"b\"\nrange = [-1.0, 1.0]\nB2 = [[1.0]]\n",
    );
    for method in ["hinf", "h2"] {
        let (code, out, err) = lmisyn(&[
            "synth",
            file.to_str().unwrap(),
            "--method",
            method,
            "--json",
        ]);
        assert_eq!(code, 1, "{method}: {out}{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(
            v["notes"]
                .as_array()
                .unwrap()
                .iter()
                .any(|n| n["code"] == "infeasibility_proven"),
            "{method}: {}",
            v["notes"]
        );
    }
}

/// D6 and D5 of issue 18: boxes that a common-Lyapunov gain does stabilise, but where the
/// stabilisability SDP ends "infeasible" on badly scaled data. Without a proof that survives the
/// independent check the answer is exit 3 (undecided), never exit 1.
///
/// * The README example with `--alpha 1e5`: the uncertainty (A₂₁) is matched by B2, so a high
///   gain places every vertex's poles beyond −1e5 with a common P (K ≈ [1e10, 2e5]).
/// * The same plant with `A₀₀ = 1e5`: controllable through A₀₁ = 1 (PBH), and the uncertainty is
///   still matched.
#[test]
fn false_infeasibility_claims_are_not_made() {
    let readme = "[plant]\nA = [[0.0, 1.0], [2.0, -1.0]]\nB1 = [[0.0], [1.0]]\nB2 = [[0.0], [1.0]]\nC1 = [[1.0, 0.0], [0.0, 0.0]]\nD12 = [[0.0], [1.0]]\n[[uncertainty]]\nname = \"a21\"\nrange = [-0.2, 0.2]\nA = [[0.0, 0.0], [2.0, 0.0]]\n";
    let plain = write_problem("readme.toml", readme);
    let stiff = write_problem(
        "stiff.toml",
        &readme.replace(
            "[[0.0, 1.0], [2.0, -1.0]]",
            "[[100000.0, 1.0], [2.0, -1.0]]",
        ),
    );
    for (file, extra) in [
        (&plain, vec!["--alpha", "1e5"]),
        (&stiff, vec![]),
        (&stiff, vec!["--method", "h2"]),
    ] {
        let mut args = vec!["synth", file.to_str().unwrap(), "--json"];
        if !extra.contains(&"--method") {
            args.extend(["--method", "hinf"]);
        }
        args.extend(extra.iter().copied());
        let (code, out, err) = lmisyn(&args);
        assert!(code == 0 || code == 3, "{args:?}: exit {code}: {out}{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_ne!(v["status"], "infeasible", "{args:?}");
        if code == 3 {
            assert!(
                v["notes"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|n| n["code"] == "infeasibility_not_proven"),
                "{args:?}: {}",
                v["notes"]
            );
        }
    }
}

/// `--search dual` on the robust TWIP (the default bisection verifies γ ≈ 10.83 over all 256
/// vertices, so the box is feasible): when its margin SDPs give no usable answer, the result is a
/// numerical failure that names the highest level it tried, not "no gamma up to gamma_max was
/// verified" (it stops after four undecided levels, far below gamma_max = 1e8).
#[test]
fn the_dual_search_says_how_far_it_got_when_its_levels_are_undecided() {
    let (code, out, err) = lmisyn(&[
        "synth",
        "problems/twip_paper.toml",
        "--method",
        "hinf",
        "--search",
        "dual",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {err}"));
    assert_ne!(v["status"], "infeasible");
    if v["status"] == "numerical_failure" {
        assert_eq!(code, 3);
        let message = v["message"].as_str().unwrap();
        assert!(!message.contains("up to 1e8"), "{message}");
        assert!(message.contains("gave no usable answer"), "{message}");
    } else {
        // A verified gain: every γ it reports is at least the worst closed-loop norm.
        assert_eq!(code, 0, "{err}");
        assert!(v["verified"]["hinf_norm"].as_f64().unwrap() <= v["gamma"].as_f64().unwrap());
    }
}

/// D2 of issue 18: 16 parameters (65,536 vertices), `--time-limit 2`. Before, the pre-check and
/// the verification at every vertex ignored the budget (12.9 s, reported `optimal`); now every
/// stage honours it, to within the check grace (0.1 s) and one point's work. The bound below
/// leaves a second for process start-up and a loaded CI machine.
#[test]
fn the_time_limit_holds_in_every_stage() {
    let mut text = String::from(
        "[plant]\nA = [[0.0, 1.0], [2.0, -1.0]]\nB1 = [[0.0], [1.0]]\nB2 = [[0.0], [1.0]]\nC1 = [[1.0, 0.0], [0.0, 0.0]]\nD12 = [[0.0], [1.0]]\n",
    );
    for i in 0..16 {
        text.push_str(&format!(
            "[[uncertainty]]\nname = \"p{i}\"\nrange = [-0.01, 0.01]\nA = [[0.0, 0.0], [{}, {}]]\n",
            1.0 + 0.1 * i as f64,
            0.05 * i as f64
        ));
    }
    let file = write_problem("p16.toml", &text);
    for method in ["hinf", "h2"] {
        let started = std::time::Instant::now();
        let (code, out, err) = lmisyn(&[
            "synth",
            file.to_str().unwrap(),
            "--method",
            method,
            "--time-limit",
            "2",
            "--json",
        ]);
        let took = started.elapsed().as_secs_f64();
        assert!(
            took < 3.0,
            "{method}: {took:.2} s with --time-limit 2: {err}"
        );
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        // Either a gain verified at all 65,537 points within the budget, or time_limit and none.
        match code {
            0 => assert_eq!(v["verified"]["points_checked"], 65537, "{method}"),
            3 => {
                assert_eq!(v["status"], "time_limit", "{method}: {}", v["message"]);
                assert!(v["K"].is_null());
            }
            other => panic!("{method}: exit {other}: {err}"),
        }
    }
}

#[test]
fn h2_with_feedthrough_is_bad_input() {
    // AC4 has D11 ≠ 0: the H2 norm of any closed loop is infinite.
    let (code, _, err) = lmisyn(&[
        "synth",
        "problems/compleib/AC4.toml",
        "--method",
        "h2",
        "--nominal",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("D11") && err.contains("hinf"), "{err}");
    assert_eq!(err.trim().lines().count(), 1);
}

#[test]
fn bad_options_exit_2() {
    for args in [
        vec![
            "synth",
            "problems/compleib/AC11.toml",
            "--method",
            "hinf",
            "--rtol",
            "0",
        ],
        vec![
            "synth",
            "problems/compleib/AC11.toml",
            "--method",
            "hinf",
            "--alpha",
            "-1",
        ],
        vec![
            "synth",
            "problems/compleib/AC11.toml",
            "--method",
            "hinf",
            "--time-limit",
            "0",
        ],
        vec!["synth", "problems/compleib/AC11.toml", "--method", "lqg"],
        vec!["synth", "problems/compleib/AC11.toml"],
    ] {
        let (code, _, err) = lmisyn(&args);
        assert_eq!(code, 2, "{args:?}: {err}");
    }
}

#[test]
fn sdp_dump_writes_clarabel_json() {
    let dir = std::env::temp_dir().join(format!("lmisyn-dump-{}", std::process::id()));
    let (code, _, err) = lmisyn(&[
        "synth",
        "problems/compleib/AC11.toml",
        "--method",
        "h2",
        "--nominal",
        "--dump-sdp",
        dir.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert!(!files.is_empty());
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&files[0]).unwrap()).unwrap();
    assert!(v.get("A").is_some() && v.get("cones").is_some(), "{}", v);
}

#[test]
fn unstabilizable_vertex_exits_1_and_names_it() {
    // B2(δ) = [1 + δ; 0] with δ in [-1, 0]: at δ = -1 the unstable mode (eigenvalue 1) has no input.
    let dir = std::env::temp_dir().join(format!("lmisyn-unstab-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("unstab.toml");
    std::fs::write(
        &file,
        "[plant]\nA = [[1.0, 0.0], [0.0, -1.0]]\nB1 = [[1.0], [1.0]]\nB2 = [[1.0], [0.0]]\nC1 = [[1.0, 0.0], [0.0, 0.0]]\nD12 = [[0.0], [1.0]]\n[[uncertainty]]\nname = \"loss\"\nrange = [-1.0, 0.0]\nB2 = [[1.0], [0.0]]\n",
    )
    .unwrap();
    let (code, out, _) = lmisyn(&[
        "synth",
        file.to_str().unwrap(),
        "--method",
        "hinf",
        "--json",
    ]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "infeasible");
    assert_eq!(v["infeasibility"]["vertex"], 0);
    assert!(
        v["message"].as_str().unwrap().contains("not stabilizable")
            && v["message"].as_str().unwrap().contains("loss=-1"),
        "{}",
        v["message"]
    );
}

#[test]
fn time_limit_without_a_verified_gain_exits_3_with_status_time_limit() {
    // 1 ns: the deadline has passed before the first SDP, so none runs and nothing is claimed.
    for method in ["hinf", "h2"] {
        let (code, out, err) = lmisyn(&[
            "synth",
            "problems/compleib/AC11.toml",
            "--method",
            method,
            "--nominal",
            "--time-limit",
            "1e-9",
            "--json",
        ]);
        assert_eq!(code, 3, "{method}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["status"], "time_limit");
        assert!(v["K"].is_null() && v["gamma"].is_null() && v["gamma_lower"].is_null());
        assert_eq!(v["stats"]["sdp_solves"], 0);
        assert!(v["stats"]["deadline_hits"].as_u64().unwrap() >= 1);
    }
    // An ample budget: the same answer as without one.
    let run = |extra: &[&str]| {
        let mut args = vec![
            "synth",
            "problems/compleib/AC11.toml",
            "--method",
            "hinf",
            "--nominal",
            "--json",
        ];
        args.extend_from_slice(extra);
        let (code, out, err) = lmisyn(&args);
        assert_eq!(code, 0, "{err}");
        serde_json::from_str::<serde_json::Value>(&out).unwrap()
    };
    let (free, bounded) = (run(&[]), run(&["--time-limit", "600"]));
    assert_eq!(free["gamma"], bounded["gamma"]);
    assert_eq!(free["K"], bounded["K"]);
    assert_eq!(bounded["stats"]["deadline_hits"], 0);
}

/// `--search dual` on COMPleib plants with a high-precision γ* (`tests/data/compleib_reference.csv`,
/// SciPy's Riccati γ-iteration): the best verified level is within 1e-3 of γ*, and the certified
/// lower bound (the repaired dual, `src/synth/dual_bound.rs`) never exceeds it. AC3, HE2 and
/// NN12 have outputs that u cannot reach which do not see every state (`C1ᵀN` of rank below n):
/// their bound comes through the dual repair's anti-stable lift. Every search closes its
/// bracket in a few decided SDPs (AC3 took 17 margin SDPs before the search aimed half a
/// tolerance below the verified end).
#[test]
fn dual_search_brackets_the_riccati_optimum() {
    for (plant, gamma_star) in [
        ("AC15", 1.485561622307e+01),
        ("HE4", 8.129682886880e+00),
        ("AC3", 2.588070975442e+00),
        ("HE2", 2.416395207460e+00),
        ("NN12", 3.525636996375e+00),
    ] {
        let path = format!("problems/compleib/{plant}.toml");
        let (code, out, err) = lmisyn(&[
            "synth",
            &path,
            "--method",
            "hinf",
            "--nominal",
            "--search",
            "dual",
            "--json",
        ]);
        assert_eq!(code, 0, "{plant}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let best = v["gamma_best"].as_f64().unwrap();
        assert!(
            best >= gamma_star * (1.0 - 1e-9) && best <= gamma_star * (1.0 + 1e-3),
            "{plant}: gamma_best {best} against gamma* {gamma_star}"
        );
        let lower = v["gamma_lower"].as_f64().expect("a certified lower bound");
        assert!(
            lower <= gamma_star,
            "{plant}: gamma_lower {lower} above gamma* {gamma_star}"
        );
        assert!(
            lower >= 0.9 * gamma_star,
            "{plant}: gamma_lower {lower} uninformative"
        );
        assert!(v["gamma_lower_gain_limit"].as_f64().unwrap() > 1e3);
        let gap = v["certified_gap"].as_f64().unwrap();
        assert!((gap - (best / lower - 1.0)).abs() <= 1e-12 * (1.0 + gap));
        let statuses = v["stats"]["statuses"].as_object().unwrap();
        let solves: u64 = statuses.values().map(|c| c.as_u64().unwrap()).sum();
        assert!(statuses["solved"].as_u64().unwrap() >= 1);
        assert!(solves <= 6, "{plant}: {solves} SDP solves {statuses:?}");
    }
}

/// The fastest pole in the report is the largest closed-loop eigenvalue modulus that
/// `lmisyn analyze --gain` finds for the returned gain.
#[test]
fn fastest_pole_matches_the_analysis_of_the_gain() {
    let dir = std::env::temp_dir().join(format!("lmisyn-fastest-{}", std::process::id()));
    let (code, out, err) = lmisyn(&[
        "synth",
        "problems/compleib/AC15.toml",
        "--method",
        "hinf",
        "--nominal",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let fastest = v["verified"]["fastest_pole"].as_f64().unwrap();
    let k = dir.join("K.csv");
    let (code, out, err) = lmisyn(&[
        "analyze",
        "problems/compleib/AC15.toml",
        "--gain",
        k.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let a: serde_json::Value = serde_json::from_str(&out).unwrap();
    let text = a.to_string();
    assert!(text.contains("eigenvalues"), "{text}");
    let mut largest = 0.0f64;
    fn walk(v: &serde_json::Value, largest: &mut f64) {
        match v {
            serde_json::Value::Object(m) => {
                for (key, val) in m {
                    if key.contains("eigenvalues") && !key.starts_with("open_loop") {
                        for pair in val.as_array().into_iter().flatten() {
                            if let (Some(re), Some(im)) = (pair[0].as_f64(), pair[1].as_f64()) {
                                *largest = largest.max(re.hypot(im));
                            }
                        }
                    } else {
                        walk(val, largest);
                    }
                }
            }
            serde_json::Value::Array(a) => a.iter().for_each(|x| walk(x, largest)),
            _ => {}
        }
    }
    walk(&a, &mut largest);
    assert!(largest > 0.0);
    assert!(
        (fastest - largest).abs() <= 1e-9 * largest,
        "{fastest} vs {largest}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn max_gain_needs_the_dual_search() {
    let (code, out, err) = lmisyn(&[
        "synth",
        "problems/compleib/AC15.toml",
        "--method",
        "hinf",
        "--nominal",
        "--max-gain",
        "10",
    ]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(
        err.contains("--max-gain 10: expected --search dual"),
        "{err}"
    );
}

/// Every failing exit under `--json` still prints one JSON object (issue 18, D7): a bad flag
/// value, a missing file, a malformed problem.
#[test]
fn json_on_every_failing_exit() {
    let dir = std::env::temp_dir().join(format!("lmisyn-json-err-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "[plant]\nA = [[1.0, 2.0]]\n").unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec![
            "synth",
            "problems/compleib/AC15.toml",
            "--method",
            "hinf",
            "--rtol",
            "-1",
            "--json",
        ],
        vec!["synth", "no/such/file.toml", "--method", "hinf", "--json"],
        vec!["synth", bad.to_str().unwrap(), "--method", "h2", "--json"],
        vec!["analyze", bad.to_str().unwrap(), "--json"],
        vec![
            "synth",
            "problems/compleib/AC15.toml",
            "--method",
            "nope",
            "--json",
        ],
    ];
    for args in cases {
        let (code, out, err) = lmisyn(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        let v: serde_json::Value = serde_json::from_str(out.trim())
            .unwrap_or_else(|e| panic!("{args:?}: stdout is not one JSON object ({e}): {out:?}"));
        assert_eq!(v["status"], "bad_input", "{args:?}");
        assert_eq!(v["error"]["code"], 2);
        let message = v["error"]["message"].as_str().unwrap();
        assert!(
            !message.is_empty() && err.contains(message.lines().next().unwrap()),
            "{args:?}: {message} / {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A later run into the same `--out` directory that ends without a gain leaves no `K.csv` or
/// `X.csv` of the earlier one beside its `result.json` (issue 18, D8).
#[test]
fn no_file_of_an_earlier_run_survives_in_the_out_directory() {
    let dir = std::env::temp_dir().join(format!("lmisyn-stale-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, _, err) = lmisyn(&[
        "synth",
        "problems/compleib/AC15.toml",
        "--method",
        "hinf",
        "--nominal",
        "--out",
        d,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(dir.join("K.csv").exists() && dir.join("X.csv").exists());
    // The ±10 % TWIP box admits no common-Lyapunov feedback: exit 1, no gain.
    let (code, _, err) = lmisyn(&[
        "synth",
        "problems/twip_paper_10pct.toml",
        "--method",
        "hinf",
        "--out",
        d,
    ]);
    assert_eq!(code, 1, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("result.json")).unwrap()).unwrap();
    assert!(v["K"].is_null());
    assert!(!dir.join("K.csv").exists(), "stale K.csv survived");
    assert!(!dir.join("X.csv").exists(), "stale X.csv survived");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A problem "file" that never ends is refused at the size cap instead of read without limit
/// (issue 18, D9).
#[cfg(unix)]
#[test]
fn an_endless_problem_file_is_refused_at_the_size_cap() {
    let started = std::time::Instant::now();
    let (code, out, err) = lmisyn(&["synth", "/dev/zero", "--method", "hinf", "--json"]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(err.contains("/dev/zero") && err.contains("MiB"), "{err}");
    assert!(started.elapsed() < std::time::Duration::from_secs(30));
}

/// A box of 25 parameters (2^25 vertices) is refused at once as bad input by the commands that
/// enumerate vertices, instead of running without bound (issue 18, D1).
#[test]
fn a_box_too_large_to_enumerate_is_bad_input() {
    let dir = std::env::temp_dir().join(format!("lmisyn-big-box-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from(
        "[plant]\nA = [[0.0, 1.0], [2.0, -1.0]]\nB1 = [[0.0], [1.0]]\nB2 = [[0.0], [1.0]]\nC1 = [[1.0, 0.0], [0.0, 0.0]]\nD12 = [[0.0], [1.0]]\n",
    );
    for i in 0..25 {
        text.push_str(&format!(
            "[[uncertainty]]\nname = \"p{i}\"\nrange = [-0.01, 0.01]\nA = [[0.0, 0.0], [1.0, 0.0]]\n"
        ));
    }
    let file = dir.join("big.toml");
    std::fs::write(&file, text).unwrap();
    let f = file.to_str().unwrap();
    let k = dir.join("K.csv");
    std::fs::write(&k, "3.0,2.0\n").unwrap();
    for args in [
        vec!["synth", f, "--method", "hinf"],
        vec!["synth", f, "--method", "h2", "--json"],
        vec!["analyze", f],
        vec!["analyze", f, "--gain", k.to_str().unwrap()],
    ] {
        let started = std::time::Instant::now();
        let (code, out, err) = lmisyn(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(
            err.contains("25 parameters") && err.contains("at most 20"),
            "{args:?}: {err}"
        );
        assert!(
            started.elapsed() < std::time::Duration::from_secs(10),
            "{args:?}"
        );
    }
    // The nominal design does not enumerate the box.
    let (code, _, err) = lmisyn(&["synth", f, "--method", "hinf", "--nominal"]);
    assert_eq!(code, 0, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// With `C1 = D12 = 0` the transfer w → z is zero for every gain: γ = 0 at once, H∞ and H2,
/// with a stabilising gain whose verified norms are 0 (issue 18, D3: the search hung).
#[test]
fn a_zero_transfer_gives_gamma_zero_at_once() {
    let dir = std::env::temp_dir().join(format!("lmisyn-zero-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("zero.toml");
    std::fs::write(
        &file,
        "[plant]\nA = [[0.0, 1.0], [2.0, -1.0]]\nB1 = [[0.0], [1.0]]\nB2 = [[0.0], [1.0]]\nC1 = [[0.0, 0.0], [0.0, 0.0]]\nD12 = [[0.0], [0.0]]\n[[uncertainty]]\nname = \"a21\"\nrange = [-0.2, 0.2]\nA = [[0.0, 0.0], [2.0, 0.0]]\n",
    )
    .unwrap();
    for method in ["hinf", "h2"] {
        for nominal in [true, false] {
            let mut args = vec![
                "synth",
                file.to_str().unwrap(),
                "--method",
                method,
                "--json",
            ];
            if nominal {
                args.push("--nominal");
            }
            let started = std::time::Instant::now();
            let (code, out, err) = lmisyn(&args);
            assert_eq!(code, 0, "{args:?}: {err}");
            assert!(started.elapsed() < std::time::Duration::from_secs(10));
            let v: serde_json::Value = serde_json::from_str(&out).unwrap();
            assert_eq!(v["status"], "optimal", "{args:?}");
            assert_eq!(v["gamma"].as_f64(), Some(0.0));
            assert!(v["verified"]["max_real_eig"].as_f64().unwrap() < 0.0);
            assert_eq!(v["verified"]["hinf_norm"].as_f64(), Some(0.0), "{args:?}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// An output path that is an existing file is refused before any work (issue 18, minor:
/// `paper --out FILE` ran the whole study first, `--dump-sdp FILE` exited 0 without a dump).
#[test]
fn an_output_path_that_is_a_file_is_refused_up_front() {
    let file = std::env::temp_dir().join(format!("lmisyn-a-file-{}", std::process::id()));
    std::fs::write(&file, "not a directory").unwrap();
    let f = file.to_str().unwrap();
    for args in [
        vec![
            "synth",
            "problems/compleib/AC15.toml",
            "--method",
            "hinf",
            "--nominal",
            "--dump-sdp",
            f,
        ],
        vec![
            "synth",
            "problems/compleib/AC15.toml",
            "--method",
            "hinf",
            "--nominal",
            "--out",
            f,
        ],
        vec!["paper", "--out", f],
    ] {
        let started = std::time::Instant::now();
        let (code, out, err) = lmisyn(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert!(err.contains("not a directory"), "{args:?}: {err}");
        assert!(
            started.elapsed() < std::time::Duration::from_secs(5),
            "{args:?}"
        );
    }
    let _ = std::fs::remove_file(&file);
}

/// The README's example plant ("Problem files").
const README_EXAMPLE: &str = "name = \"example\"\n[plant]\nA   = [[0.0, 1.0], [2.0, -1.0]]\nB1  = [[0.0], [1.0]]\nB2  = [[0.0], [1.0]]\nC1  = [[1.0, 0.0], [0.0, 0.0]]\nD12 = [[0.0], [1.0]]\n[[uncertainty]]\nname  = \"a21\"\nrange = [-0.2, 0.2]\nA     = [[0.0, 0.0], [2.0, 0.0]]\n";

/// A value out of range names the flag the user typed, with the value and the range: never a
/// library field name behind a made-up `--option` (issue 18: `--rtol 5` printed
/// `--option rtol = 5`).
#[test]
fn a_range_error_names_the_flag_that_was_typed() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("ex.toml");
    std::fs::write(&file, README_EXAMPLE).unwrap();
    let f = file.to_str().unwrap();
    for (flag, value, message) in [
        ("--rtol", "5", "--rtol 5: expected in (0, 1)"),
        ("--backoff", "1.5", "--backoff 1.5: expected in [0, 1)"),
        ("--alpha=-1", "", "--alpha -1: expected >= 0"),
        ("--margin", "2", "--margin 2: expected in (0, 1)"),
        ("--time-limit", "0", "--time-limit 0: expected a positive"),
        ("--max-gain", "0", "--max-gain 0: expected > 0"),
    ] {
        let mut args = vec!["synth", f, "--method", "hinf", flag];
        if !value.is_empty() {
            args.push(value);
        }
        let (code, out, err) = lmisyn(&args);
        assert_eq!(code, 2, "{args:?}: {out}{err}");
        assert_eq!(err.trim().lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("lmisyn: error: ") && err.contains(message),
            "{args:?}: {err}"
        );
        assert!(!err.contains("option"), "{args:?}: {err}");
    }
}

/// H2 synthesis of a plant with D11 ≠ 0 is an input error of the file: the message names it,
/// as the loader's messages do (`F: ...`).
#[test]
fn h2_with_feedthrough_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("d11.toml");
    std::fs::write(
        &file,
        README_EXAMPLE.replace(
            "D12 = [[0.0], [1.0]]\n",
            "D12 = [[0.0], [1.0]]\nD11 = [[0.5],[0.0]]\n",
        ),
    )
    .unwrap();
    let f = file.to_str().unwrap();
    for json in [false, true] {
        let mut args = vec!["synth", f, "--method", "h2"];
        if json {
            args.push("--json");
        }
        let (code, out, err) = lmisyn(&args);
        assert_eq!(code, 2, "{out}{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!("lmisyn: error: {f}: H2 synthesis needs D11 = 0")),
            "{err}"
        );
        if json {
            let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
            assert!(
                v["error"]["message"].as_str().unwrap().starts_with(f),
                "{out}"
            );
        }
    }
}
