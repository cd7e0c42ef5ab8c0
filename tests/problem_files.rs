//! Problem-file loading: every COMPleib plant loads, and every kind of bad input is one clear error.

use lmisyn::problem::{Problem, ProblemError};
use std::path::Path;

const GOOD: &str = r#"
name = "example"
[plant]
A   = [[0.0, 1.0], [2.0, -1.0]]
B1  = [[0.0], [1.0]]
B2  = [[0.0], [1.0]]
C1  = [[1.0, 0.0], [0.0, 0.0]]
D12 = [[0.0], [1.0]]
[[uncertainty]]
name  = "a21"
range = [-0.2, 0.2]
A     = [[0.0, 0.0], [2.0, 0.0]]
"#;

fn load(text: &str) -> Result<Problem, ProblemError> {
    Problem::from_toml_str(text, "test.toml")
}

fn message(text: &str) -> String {
    let e = load(text).expect_err("must be rejected");
    let m = e.to_string();
    assert!(!m.contains('\n'), "one line: {m}");
    assert!(m.starts_with("test.toml"), "names the file: {m}");
    m
}

#[test]
fn the_contract_example_loads() {
    let p = load(GOOD).unwrap();
    assert_eq!(p.name, "example");
    assert_eq!(p.plant.nominal.n_states(), 2);
    assert_eq!(p.plant.n_parameters(), 1);
    assert_eq!(p.plant.nominal.d11.shape(), (2, 1));
    let hi = p.plant.vertex(1);
    assert_eq!(hi.plant.a[(1, 0)], 2.0 + 0.2 * 2.0);
}

#[test]
fn all_compleib_plants_load() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/compleib");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            let p = Problem::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(p.plant.nominal.n_states() > 0);
            assert!(p.plant.nominal.is_finite());
            count += 1;
        }
    }
    assert_eq!(count, 93);
}

#[test]
fn malformed_toml() {
    let m = message("[plant\nA = 1");
    assert!(m.contains("malformed TOML"), "{m}");
}

#[test]
fn missing_matrix() {
    let m = message(&GOOD.replace("B2  = [[0.0], [1.0]]\n", ""));
    assert!(m.contains("plant.B2") && m.contains("missing"), "{m}");
}

#[test]
fn ragged_rows() {
    let m = message(&GOOD.replace("[[0.0, 1.0], [2.0, -1.0]]", "[[0.0, 1.0], [2.0]]"));
    assert!(m.contains("plant.A row 2") && m.contains("ragged"), "{m}");
}

#[test]
fn wrong_dimensions_between_matrices() {
    let m = message(&GOOD.replace("B1  = [[0.0], [1.0]]", "B1  = [[0.0], [1.0], [3.0]]"));
    assert!(
        m.contains("plant.B1") && m.contains("2 rows") && m.contains("3x1"),
        "{m}"
    );
    let m = message(&GOOD.replace("D12 = [[0.0], [1.0]]", "D12 = [[0.0, 1.0], [1.0, 0.0]]"));
    assert!(m.contains("plant.D12") && m.contains("2x1"), "{m}");
    let m = message(&GOOD.replace("[[0.0, 1.0], [2.0, -1.0]]", "[[0.0, 1.0]]"));
    assert!(m.contains("plant.A") && m.contains("square"), "{m}");
}

#[test]
fn nan_and_inf() {
    let m = message(&GOOD.replace("[2.0, -1.0]", "[nan, -1.0]"));
    assert!(m.contains("plant.A[2][1]") && m.contains("finite"), "{m}");
    let m = message(&GOOD.replace("range = [-0.2, 0.2]", "range = [-inf, 0.2]"));
    assert!(m.contains("range") && m.contains("finite"), "{m}");
}

#[test]
fn empty_or_reversed_range() {
    let m = message(&GOOD.replace("[-0.2, 0.2]", "[0.2, -0.2]"));
    assert!(
        m.contains("uncertainty \"a21\".range") && m.contains("lo < hi"),
        "{m}"
    );
    let m = message(&GOOD.replace("[-0.2, 0.2]", "[0.1, 0.1]"));
    assert!(m.contains("lo < hi"), "{m}");
    let m = message(&GOOD.replace("[-0.2, 0.2]", "[0.1]"));
    assert!(m.contains("[lo, hi]"), "{m}");
}

#[test]
fn direction_of_wrong_shape() {
    let m = message(&GOOD.replace("A     = [[0.0, 0.0], [2.0, 0.0]]", "B2 = [[1.0, 2.0]]"));
    assert!(
        m.contains("uncertainty \"a21\".B2") && m.contains("1x2"),
        "{m}"
    );
}

#[test]
fn duplicate_parameter_names() {
    let twice = format!("{GOOD}\n[[uncertainty]]\nname = \"a21\"\nrange = [0.0, 1.0]\n");
    let m = message(&twice);
    assert!(m.contains("duplicate") && m.contains("a21"), "{m}");
}

/// Names are identifiers (CSV headers and cells, output paths, one-line messages): a control
/// character or line break in the problem's `name` or a parameter's `name` is refused when the
/// file loads, naming the file and the field (issue 18: `name = "a\nb"` reached batch.csv).
#[test]
fn names_with_control_characters_are_refused() {
    // TOML basic strings: `\n`, `\t`, `\u0007`, `\u001b`, `\u2028` become the characters.
    for escaped in [
        r"a\nb",
        r"a\r",
        r"\tindented",
        r"bell\u0007",
        r"\u001b[31mred",
        r"a\u2028b",
    ] {
        let m = message(&GOOD.replace("name = \"example\"", &format!("name = \"{escaped}\"")));
        assert!(
            m.starts_with("test.toml: name: expected a name without control characters"),
            "{escaped}: {m}"
        );
        let m = message(&GOOD.replace("name  = \"a21\"", &format!("name  = \"{escaped}\"")));
        assert!(
            m.starts_with("test.toml: uncertainty[1].name: expected a name without control"),
            "{escaped}: {m}"
        );
    }
    // A multi-line TOML string is a newline too.
    let m = message(&GOOD.replace("name = \"example\"", "name = \"\"\"\nfirst\nsecond\"\"\""));
    assert!(m.contains("name: expected a name without"), "{m}");
    // Ordinary names, also with commas, quotes, spaces and non-ASCII letters, still load (the CSV
    // writers quote cells as RFC 4180 says).
    for name in ["mass, kg", "δa1", "say \\\"hi\\\"", "two words"] {
        let text = GOOD.replace("name  = \"a21\"", &format!("name  = \"{name}\""));
        let p = load(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!p.plant.parameters[0].name.contains('\\'), "{name}");
    }
    // A file without `name` takes its stem, which is a name as well.
    let dir = tempfile::tempdir().unwrap();
    let without_name = GOOD.replace("name = \"example\"\n", "");
    let plain = dir.path().join("plain.toml");
    std::fs::write(&plain, &without_name).unwrap();
    assert_eq!(Problem::from_file(&plain).unwrap().name, "plain");
    let odd = dir.path().join("line\nbreak.toml");
    std::fs::write(&odd, &without_name).unwrap();
    // (The path in the message is the path as given, newline and all.)
    let m = Problem::from_file(&odd).unwrap_err().to_string();
    assert!(
        m.contains(": name (the file stem") && m.contains(r#"found "line\nbreak""#),
        "{m}"
    );
}

#[test]
fn unknown_keys_get_hints() {
    let m = message(&GOOD.replace("[plant]", "[plnt]"));
    assert!(
        m.contains("unknown key `plnt`") && m.contains("did you mean `plant`"),
        "{m}"
    );
    let m = message(&GOOD.replace("D12 =", "D21 ="));
    assert!(m.contains("plant.D21"), "{m}");
    let m = message(&GOOD.replace("range =", "rnage ="));
    assert!(m.contains("rnage") && m.contains("range"), "{m}");
}

#[test]
fn empty_matrices_are_rejected_not_panicking() {
    let m = message(&GOOD.replace("[[0.0, 1.0], [2.0, -1.0]]", "[]"));
    assert!(m.contains("plant.A") && m.contains("non-empty"), "{m}");
    let m = message(&GOOD.replace("B1  = [[0.0], [1.0]]", "B1 = [[], []]"));
    assert!(
        m.contains("plant.B1 row 1") && m.contains("non-empty"),
        "{m}"
    );
}

#[test]
fn wrong_types() {
    let m = message(&GOOD.replace("[[0.0, 1.0], [2.0, -1.0]]", "\"eye(2)\""));
    assert!(m.contains("plant.A") && m.contains("array of rows"), "{m}");
    let m = message(&GOOD.replace("[2.0, -1.0]", "[2.0, true]"));
    assert!(m.contains("plant.A[2][2]") && m.contains("a number"), "{m}");
}

const TWIP: &str = r#"
[twip]
coefficients = { a1 = 28.09, a2 = 120.11, b1 = 197.74, b2 = 197.74, b3 = 464.02, b4 = 464.02, b5 = 646.94, b6 = 646.94 }
uncertainty = 0.05
"#;

#[test]
fn twip_section_builds_eight_parameters() {
    let p = load(TWIP).unwrap();
    let names: Vec<_> = p.plant.parameters.iter().map(|q| q.name.as_str()).collect();
    assert_eq!(names, ["a1", "a2", "b1", "b2", "b3", "b4", "b5", "b6"]);
    // δ relative: the all-high vertex has a2 · 1.05 in A[5][4].
    let hi = p.plant.vertex(255);
    assert!((hi.plant.a[(5, 4)] - 120.11 * 1.05).abs() < 1e-12);
    assert!(p.twip.is_some());
}

#[test]
fn twip_section_errors() {
    let m = message(&format!("{TWIP}\n[plant]\nA = [[1.0]]\n"));
    assert!(m.contains("not both"), "{m}");
    let m = message(&TWIP.replace("uncertainty = 0.05", "uncertainty = 1.5"));
    assert!(m.contains("[twip]") && m.contains("uncertainty"), "{m}");
    let m = message(&TWIP.replace("uncertainty = 0.05", "uncertainy = 0.05"));
    assert!(m.contains("uncertainy"), "{m}");
    let m = message(&TWIP.replace("a1 = 28.09, ", ""));
    assert!(m.contains("a1"), "{m}");
}

#[test]
fn specs_section_is_validated() {
    let ok = format!("{TWIP}\n[specs]\nhorizon = 8.0\n");
    assert_eq!(load(&ok).unwrap().specs.unwrap().horizon, 8.0);
    let m = message(&format!("{TWIP}\n[specs]\nx0 = [0.1, 0.0]\n"));
    assert!(m.contains("[specs]") && m.contains("x0"), "{m}");
    let m = message(&format!("{TWIP}\n[specs]\nhorizn = 8.0\n"));
    assert!(m.contains("horizn"), "{m}");
}

/// Specs whose simulation would not fit in bounded time and memory are bad input, refused at
/// load time (issue 18, D4: `output_step = 1e-9` aborted allocating 80 GB, `horizon = 1e9`
/// went to 16 GB, a 1e-9 RK4 step hung).
#[test]
fn specs_that_would_need_unbounded_work_are_refused() {
    for (spec, field) in [
        ("output_step = 1e-9", "output_step"),
        ("horizon = 1e9", "output_step"),
        ("horizon = 1e6", "output_step"),
        (
            "integrator = { method = \"rk4\", step = 1e-9 }",
            "integrator.step",
        ),
    ] {
        let started = std::time::Instant::now();
        let m = message(&format!("{TWIP}\n[specs]\n{spec}\n"));
        assert!(
            m.contains("[specs]") && m.contains(field) && m.contains("at most"),
            "{spec}: {m}"
        );
        assert!(started.elapsed() < std::time::Duration::from_secs(5));
    }
}
