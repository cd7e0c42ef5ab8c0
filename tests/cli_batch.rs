//! `lmisyn batch` end to end: rows and statuses, the exit-code rule, per-problem files, shards,
//! agreement with `lmisyn synth`, and the verification columns.

use std::path::{Path, PathBuf};
mod common;
use common::lmisyn;

fn scratch(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lmisyn-batch-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A file whose `[plant]` lacks B1: bad input.
fn bad_file(dir: &Path) -> String {
    let p = dir.join("broken.toml");
    std::fs::write(&p, "name = \"broken\"\n[plant]\nA = [[1.0]]\n").unwrap();
    p.to_str().unwrap().to_string()
}

type Table = Vec<std::collections::BTreeMap<String, String>>;

fn read_csv(path: &Path) -> (Vec<String>, Table) {
    let mut rd = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header: Vec<String> = rd.headers().unwrap().iter().map(String::from).collect();
    let rows = rd
        .records()
        .map(|r| {
            header
                .iter()
                .cloned()
                .zip(r.unwrap().iter().map(String::from))
                .collect()
        })
        .collect();
    (header, rows)
}

fn f(row: &std::collections::BTreeMap<String, String>, key: &str) -> f64 {
    row[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key} = {:?}", row[key]))
}

#[test]
fn rows_statuses_files_exit_code_and_agreement_with_synth() {
    let dir = scratch("rows");
    let bad = bad_file(&dir);
    let out = dir.join("out");
    let files = [
        "problems/compleib/NN2.toml",
        "problems/compleib/DIS2.toml",
        "problems/compleib/HE1.toml",
    ];
    let mut args = vec![
        "batch",
        "--method",
        "hinf",
        "--nominal",
        "--jobs",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(files);
    args.push(&bad);
    let (code, stdout, err) = lmisyn(&args);
    // One bad file among successes: exit 2 (bad input), and the others still ran.
    assert_eq!(code, 2, "{stdout}{err}");
    let (header, rows) = read_csv(&out.join("batch.csv"));
    for col in [
        "name",
        "file",
        "states",
        "inputs",
        "vertices",
        "method",
        "status",
        "gamma",
        "gamma_best",
        "gamma_lower",
        "verified_norm",
        "solves",
        "seconds",
        "verify_pass",
        "verify_failed",
        "message",
    ] {
        assert!(header.iter().any(|h| h == col), "missing column {col}");
    }
    assert_eq!(rows.len(), 4);
    // Sorted by file path.
    let paths: Vec<&str> = rows.iter().map(|r| r["file"].as_str()).collect();
    let mut sorted = paths.clone();
    sorted.sort();
    assert_eq!(paths, sorted);
    for r in &rows {
        assert!(!r["status"].is_empty());
        if r["file"] == bad {
            assert_eq!(r["status"], "bad_input");
            assert!(
                r["message"].contains("broken.toml") && r["message"].contains("B1"),
                "{}",
                r["message"]
            );
            assert!(r["gamma"].is_empty());
            continue;
        }
        assert!(
            matches!(r["status"].as_str(), "optimal" | "feasible"),
            "{r:?}"
        );
        assert_eq!(r["vertices"], "1");
        assert!(f(r, "verified_norm") <= f(r, "gamma"));
        // Per-problem files, named by the file stem.
        let stem = Path::new(&r["file"])
            .file_stem()
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        let k = std::fs::read_to_string(out.join(&stem).join("K.csv")).unwrap();
        assert_eq!(k.lines().count(), r["inputs"].parse::<usize>().unwrap());
        let saved: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(&stem).join("result.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(saved["gamma"].as_f64().unwrap(), f(r, "gamma"));
        // The same file through `lmisyn synth` gives the same gamma.
        let (scode, sout, serr) = lmisyn(&[
            "synth",
            &r["file"],
            "--method",
            "hinf",
            "--nominal",
            "--json",
            "-q",
        ]);
        assert_eq!(scode, 0, "{serr}");
        let v: serde_json::Value = serde_json::from_str(&sout).unwrap();
        assert_eq!(v["gamma"].as_f64().unwrap(), f(r, "gamma"), "{}", r["file"]);
        assert_eq!(v["status"].as_str().unwrap(), r["status"]);
    }
    // Nothing partial left behind.
    let left: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn shards_partition_the_unsharded_run() {
    let dir = scratch("shards");
    let bad = bad_file(&dir);
    let mut files: Vec<String> = ["NN2", "DIS2", "HE1", "AC1", "REA1", "AC2"]
        .iter()
        .map(|n| format!("problems/compleib/{n}.toml"))
        .collect();
    files.push(bad);
    files.push(files[0].clone()); // a duplicate is run once
    let run = |tag: &str, shard: Option<&str>| -> (i32, Table) {
        let out = dir.join(tag);
        let mut args = vec![
            "batch",
            "--method",
            "h2",
            "--nominal",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(s) = shard {
            args.extend(["--shard", s]);
        }
        args.extend(files.iter().map(String::as_str));
        let (code, _, err) = lmisyn(&args);
        assert!(code == 0 || code == 2, "{err}");
        let (_, mut rows) = read_csv(&out.join("batch.csv"));
        for r in &mut rows {
            r.remove("seconds"); // timings differ between runs
        }
        (code, rows)
    };
    let (code, whole) = run("all", None);
    assert_eq!(code, 2);
    assert_eq!(whole.len(), 7);
    let mut union = Vec::new();
    let mut codes = Vec::new();
    for i in 1..=3 {
        let (code, rows) = run(&format!("s{i}"), Some(&format!("{i}/3")));
        // Shard i/3 holds sorted indices i-1, i+2, ...: 7 files give 3, 2, 2 rows.
        assert_eq!(rows.len(), [3, 2, 2][i - 1], "shard {i}/3");
        codes.push(code);
        union.extend(rows);
    }
    // The bad file is in exactly one shard, whose code is 2; the others succeed.
    assert_eq!(codes.iter().filter(|&&c| c == 2).count(), 1, "{codes:?}");
    assert_eq!(codes.iter().filter(|&&c| c == 0).count(), 2, "{codes:?}");
    let count = union.len();
    union.sort_by(|a, b| a["file"].cmp(&b["file"]));
    union.dedup_by(|a, b| a["file"] == b["file"]);
    assert_eq!(count, union.len(), "a file in two shards");
    assert_eq!(union, whole);
    // Usage errors exit 2 before any work.
    for bad_shard in ["4/3", "0/3", "x"] {
        let (code, _, err) = lmisyn(&[
            "batch",
            "--shard",
            bad_shard,
            "--out",
            dir.join("u").to_str().unwrap(),
            &files[0],
        ]);
        assert_eq!(code, 2, "{bad_shard}: {err}");
        assert!(err.contains("shard"), "{err}");
    }
}

#[test]
fn infeasible_problem_exits_1_and_time_limit_3() {
    let dir = scratch("codes");
    // Robust H2 on the ±10 % TWIP box has no common-Lyapunov feedback (docs/twip_model.md); NN2 succeeds.
    let out = dir.join("inf");
    let (code, _, err) = lmisyn(&[
        "batch",
        "--method",
        "h2",
        "--out",
        out.to_str().unwrap(),
        "problems/twip_paper_10pct.toml",
        "problems/compleib/NN2.toml",
    ]);
    assert_eq!(code, 1, "{err}");
    let (_, rows) = read_csv(&out.join("batch.csv"));
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, vec!["optimal", "infeasible"]);
    assert_eq!(rows[1]["vertices"], "256");
    assert!(!out.join("twip_paper_10pct").join("K.csv").exists());
    assert!(out.join("twip_paper_10pct").join("result.json").exists());
    // A per-problem budget too small for any SDP: a time_limit row, exit 3 outranks 2.
    let out = dir.join("num");
    let bad = bad_file(&dir);
    let (code, _, err) = lmisyn(&[
        "batch",
        "--timeout-per-problem",
        "1e-9",
        "--nominal",
        "--out",
        out.to_str().unwrap(),
        "problems/compleib/NN2.toml",
        &bad,
    ]);
    assert_eq!(code, 3, "{err}");
    let (_, rows) = read_csv(&out.join("batch.csv"));
    let status: Vec<&str> = rows.iter().map(|r| r["status"].as_str()).collect();
    assert_eq!(status, vec!["bad_input", "time_limit"], "{rows:?}");
    // A bad budget is a usage error before any work.
    for bad in ["0", "-1", "nan"] {
        let flag = format!("--timeout-per-problem={bad}");
        let (code, _, err) = lmisyn(&[
            "batch",
            &flag,
            "--out",
            dir.join("u").to_str().unwrap(),
            "problems/compleib/NN2.toml",
        ]);
        assert_eq!(code, 2, "{bad}: {err}");
        assert!(err.contains("--timeout-per-problem"), "{err}");
    }
}

#[test]
fn verification_columns_match_lmisyn_verify() {
    let dir = scratch("verify");
    let p = dir.join("dint.toml");
    std::fs::write(
        &p,
        r#"name = "dint"
[plant]
A = [[0.0, 1.0], [0.0, 0.0]]
B1 = [[0.0], [1.0]]
B2 = [[0.0], [1.0]]
C1 = [[1.0, 0.0], [0.0, 0.0]]
D12 = [[0.0], [1.0]]
[[uncertainty]]
name = "a21"
range = [-0.1, 0.1]
A = [[0.0, 0.0], [1.0, 0.0]]
[specs]
x0 = [0.01, 0.0]
channels = [0]
pitch_state = 1
pitch_limit_deg = 1000.0
torque_limit = 10.0
horizon = 20.0
settle_time = 15.0
"#,
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, err) = lmisyn(&[
        "batch",
        "--method",
        "h2",
        "--verify-samples",
        "5",
        "--out",
        out.to_str().unwrap(),
        p.to_str().unwrap(),
        "problems/compleib/NN2.toml",
    ]);
    assert_eq!(code, 0, "{err}");
    let (_, rows) = read_csv(&out.join("batch.csv"));
    let dint = rows.iter().find(|r| r["name"] == "dint").unwrap();
    let nn2 = rows.iter().find(|r| r["name"] == "NN2").unwrap();
    // NN2 has no [specs]: no verification.
    assert!(nn2["verify_pass"].is_empty() && nn2["verify_failed"].is_empty());
    let (vcode, vout, verr) = lmisyn(&[
        "verify",
        p.to_str().unwrap(),
        "--result",
        out.join("dint").join("result.json").to_str().unwrap(),
        "--samples",
        "5",
        "--json",
    ]);
    let v: serde_json::Value =
        serde_json::from_str(&vout).unwrap_or_else(|e| panic!("{e}: {verr}"));
    assert_eq!(v["runs"].as_u64().unwrap(), 1 + 2 + 5);
    assert_eq!(
        dint["verify_pass"],
        v["pass"].as_bool().unwrap().to_string()
    );
    assert_eq!(
        dint["verify_failed"],
        v["failed"].as_u64().unwrap().to_string()
    );
    assert_eq!(vcode == 0, dint["verify_pass"] == "true");
}
