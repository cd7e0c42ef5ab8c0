//! Property test of the binary's contract on random problem files (docs/contracts.md#exit-codes,
//! #json-output): whatever the file, `analyze F --json` and a short `synth F --method hinf|h2
//! --time-limit 2 --json` never panic, exit with 0, 1, 2 or 3, print exactly one JSON object on
//! stdout and finish within [`WALL_LIMIT`].
//!
//! The files are valid generic problems of random size (n 1..5 states, 1..3 disturbances, inputs
//! and outputs, 0..3 uncertain parameters) whose entries are scaled by 10^-6 .. 10^6, or such a
//! problem with one mutation: a wrong dimension, a NaN / ±inf (TOML float or string), a missing
//! field, an empty interval, an empty matrix or row, or a huge (±1e300) range. Beyond the
//! contract, the exit code must fit the file: a mutation that breaks the format is bad input
//! (exit 2) for every command, with the failure object (`status` `bad_input`); a valid file is
//! never bad input for `analyze` or H∞ `synth`, nor for H2 `synth` unless D11 ≠ 0 somewhere in
//! the box (H2 needs D11 = 0). A huge range is a valid file whose vertices may overflow: only the
//! contract is checked there.
//!
//! The seed is fixed and the case count small (the whole test stays under a minute on the
//! 2-core machine); a failing case is printed with its file and the command.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Longest a single run may take (the synth runs have a 2 s budget, plus set-up and verification).
const WALL_LIMIT: Duration = Duration::from_secs(20);
/// Generated files; each is run by three commands.
const CASES: u32 = 32;

/// A matrix as TOML tokens (so a mutation can put any token, `nan` or `"NaN"`, in a cell).
type Tokens = Vec<Vec<String>>;

/// One uncertain parameter: whether it has its `name`, its interval (`None`: left out) and its
/// direction matrices (by plant key).
#[derive(Debug, Clone)]
struct Parameter {
    named: bool,
    range: Option<(String, String)>,
    directions: Vec<(&'static str, Tokens)>,
}

/// A problem file before rendering: the plant's matrices by key, in file order, and the
/// parameters.
#[derive(Debug, Clone)]
struct Problem {
    plant: Vec<(&'static str, Tokens)>,
    parameters: Vec<Parameter>,
    /// Whether D11 is non-zero at some point of the box (then H2 is bad input).
    d11_nonzero: bool,
}

/// What is done to a valid problem; the `usize`s select a matrix, entry or field (modulo what
/// exists).
#[derive(Debug, Clone)]
enum Mutation {
    None,
    /// A shape that cannot fit: `A` not square, a row count of `B1`/`B2` or column count of `C1`
    /// other than n, `D12` not nz × nu, a direction matrix not the nominal's shape.
    WrongDimension {
        matrix: usize,
        grow: bool,
    },
    /// One entry replaced by `nan`, `inf`, `-inf` (TOML floats) or `"NaN"` (a string).
    NonFinite {
        cell: usize,
        token: usize,
    },
    /// A required key removed: `A`, `B1`, `B2`, `C1`, `D12`, the whole `[plant]`, or a
    /// parameter's `name` or `range`.
    Missing {
        field: usize,
    },
    /// `range = [hi, lo]` or `[lo, lo]`.
    BadRange {
        equal: bool,
    },
    /// A matrix `[]` or a row `[]`.
    EmptyMatrix {
        matrix: usize,
        row: bool,
    },
    /// `range = [-1e300, 1e300]` (valid; the vertices may overflow).
    HugeRange,
}

impl Mutation {
    /// Whether the mutated file breaks the format (so every command must exit 2).
    fn breaks_the_format(&self) -> bool {
        !matches!(self, Mutation::None | Mutation::HugeRange)
    }
}

/// `m · 10^k` with `m ∈ [−1, 1]` (zero one time in four) and `k ∈ −6..6`, as a TOML float.
fn entry() -> impl Strategy<Value = f64> {
    (prop_oneof![1 => Just(0.0), 3 => -1.0f64..1.0], -6i32..=6).prop_map(|(m, k)| m * 10f64.powi(k))
}

fn tokens(rows: usize, cols: usize) -> impl Strategy<Value = Tokens> {
    prop::collection::vec(prop::collection::vec(entry(), cols), rows).prop_map(|m| {
        m.iter()
            .map(|r| r.iter().map(|x| format!("{x:e}")).collect())
            .collect()
    })
}

fn is_zero(m: &Tokens) -> bool {
    m.iter().flatten().all(|t| t.parse::<f64>() == Ok(0.0))
}

fn parameter(shapes: Vec<(&'static str, usize, usize)>) -> impl Strategy<Value = Parameter> {
    let directions: Vec<_> = shapes
        .into_iter()
        .map(|(key, r, c)| {
            // D11 ≠ 0 rules H2 out; rarer, so that most valid files reach the H2 design too.
            let p = if key == "D11" { 0.1 } else { 0.4 };
            prop::option::weighted(p, tokens(r, c)).prop_map(move |m| (key, m))
        })
        .collect();
    (-6i32..=2, -1.0f64..0.0, 0.01f64..1.0, directions).prop_map(|(k, lo, width, directions)| {
        let scale = 10f64.powi(k);
        Parameter {
            named: true,
            range: Some((
                format!("{:e}", lo * scale),
                format!("{:e}", (lo + width) * scale),
            )),
            directions: directions
                .into_iter()
                .filter_map(|(key, m)| m.map(|m| (key, m)))
                .collect(),
        }
    })
}

fn problem() -> impl Strategy<Value = Problem> {
    (1usize..=5, 1usize..=3, 1usize..=3, 1usize..=3, 0usize..=3)
        .prop_flat_map(|(n, nw, nu, nz, np)| {
            let shapes = vec![
                ("A", n, n),
                ("B1", n, nw),
                ("B2", n, nu),
                ("C1", nz, n),
                ("D11", nz, nw),
                ("D12", nz, nu),
            ];
            (
                tokens(n, n),
                tokens(n, nw),
                tokens(n, nu),
                tokens(nz, n),
                prop::option::weighted(0.15, tokens(nz, nw)),
                tokens(nz, nu),
                prop::collection::vec(parameter(shapes), np),
            )
        })
        .prop_map(|(a, b1, b2, c1, d11, d12, parameters)| {
            let mut plant = vec![("A", a), ("B1", b1), ("B2", b2), ("C1", c1), ("D12", d12)];
            let d11_nonzero = d11.as_ref().is_some_and(|m| !is_zero(m))
                || parameters.iter().any(|p| {
                    p.directions
                        .iter()
                        .any(|(key, m)| *key == "D11" && !is_zero(m))
                });
            if let Some(d11) = d11 {
                plant.push(("D11", d11));
            }
            Problem {
                plant,
                parameters,
                d11_nonzero,
            }
        })
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        7 => Just(Mutation::None),
        2 => (any::<usize>(), any::<bool>())
            .prop_map(|(matrix, grow)| Mutation::WrongDimension { matrix, grow }),
        2 => (any::<usize>(), 0usize..4).prop_map(|(cell, token)| Mutation::NonFinite { cell, token }),
        2 => any::<usize>().prop_map(|field| Mutation::Missing { field }),
        1 => any::<bool>().prop_map(|equal| Mutation::BadRange { equal }),
        1 => (any::<usize>(), any::<bool>()).prop_map(|(matrix, row)| Mutation::EmptyMatrix { matrix, row }),
        2 => Just(Mutation::HugeRange),
    ]
}

/// A parameter to mutate: the first one, added (with no direction) when there is none.
fn first_parameter(p: &mut Problem) -> &mut Parameter {
    if p.parameters.is_empty() {
        p.parameters.push(Parameter {
            named: true,
            range: Some(("-1e-1".into(), "1e-1".into())),
            directions: Vec::new(),
        });
    }
    &mut p.parameters[0]
}

/// Every matrix of the file, plant first, then each parameter's directions.
fn matrices(p: &mut Problem) -> Vec<(&'static str, &mut Tokens)> {
    let mut all: Vec<(&'static str, &mut Tokens)> =
        p.plant.iter_mut().map(|(k, m)| (*k, m)).collect();
    for q in &mut p.parameters {
        all.extend(q.directions.iter_mut().map(|(_, m)| ("direction", m)));
    }
    all
}

fn grow_or_shrink_rows(m: &mut Tokens, grow: bool) {
    if grow || m.len() == 1 {
        let cols = m[0].len();
        m.push(vec!["1e0".into(); cols]);
    } else {
        m.pop();
    }
}

fn grow_or_shrink_cols(m: &mut Tokens, grow: bool) {
    for row in m.iter_mut() {
        if grow || row.len() == 1 {
            row.push("1e0".into());
        } else {
            row.pop();
        }
    }
}

/// Applies `mutation`; returns whether the whole `[plant]` table is to be left out.
fn mutate(p: &mut Problem, mutation: &Mutation) -> bool {
    match *mutation {
        Mutation::None => {}
        Mutation::WrongDimension { matrix, grow } => {
            let mut all = matrices(p);
            let (i, columns) = (matrix % all.len(), (matrix / all.len()).is_multiple_of(2));
            let (key, m) = &mut all[i];
            match *key {
                "A" | "C1" | "direction" if columns => grow_or_shrink_cols(m, grow),
                "A" | "B1" | "B2" | "direction" => grow_or_shrink_rows(m, grow),
                "C1" => grow_or_shrink_cols(m, grow),
                // D12 (and D11, which fixes nw by B1): nz × nu is set by C1 and B2.
                _ => grow_or_shrink_rows(m, grow),
            }
        }
        Mutation::NonFinite { cell, token } => {
            let mut all = matrices(p);
            let i = cell % all.len();
            let m = &mut all[i].1;
            let (r, c) = (cell / 7 % m.len(), cell / 3 % m[0].len());
            m[r][c] = ["nan", "inf", "-inf", "\"NaN\""][token].into();
        }
        Mutation::Missing { field } => match field % 8 {
            k @ 0..=4 => {
                let key = ["A", "B1", "B2", "C1", "D12"][k];
                p.plant.retain(|(name, _)| *name != key);
            }
            5 => return true,
            6 => first_parameter(p).range = None,
            _ => first_parameter(p).named = false,
        },
        Mutation::BadRange { equal } => {
            let q = first_parameter(p);
            q.range = q
                .range
                .take()
                .map(|(lo, hi)| if equal { (lo.clone(), lo) } else { (hi, lo) });
        }
        Mutation::EmptyMatrix { matrix, row } => {
            let mut all = matrices(p);
            let i = matrix % all.len();
            let m = &mut all[i].1;
            if row {
                m[0].clear();
            } else {
                m.clear();
            }
        }
        Mutation::HugeRange => first_parameter(p).range = Some(("-1e300".into(), "1e300".into())),
    }
    false
}

fn render_matrix(m: &Tokens) -> String {
    let rows: Vec<String> = m.iter().map(|r| format!("[{}]", r.join(", "))).collect();
    format!("[{}]", rows.join(", "))
}

fn render(p: &Problem, without_plant: bool) -> String {
    let mut s = String::from("name = \"random\"\n");
    if !without_plant {
        s.push_str("[plant]\n");
        for (key, m) in &p.plant {
            s.push_str(&format!("{key} = {}\n", render_matrix(m)));
        }
    }
    for (i, q) in p.parameters.iter().enumerate() {
        s.push_str("[[uncertainty]]\n");
        if q.named {
            s.push_str(&format!("name = \"d{}\"\n", i + 1));
        }
        if let Some((lo, hi)) = &q.range {
            s.push_str(&format!("range = [{lo}, {hi}]\n"));
        }
        for (key, m) in &q.directions {
            s.push_str(&format!("{key} = {}\n", render_matrix(m)));
        }
    }
    s
}

/// What one run of the binary did.
struct Run {
    status: std::process::ExitStatus,
    stdout: String,
    stderr: String,
    wall: Duration,
}

/// Runs the binary as `tests/common` does (`CARGO_BIN_EXE_lmisyn` in the crate root), killing it
/// once it exceeds [`WALL_LIMIT`] (then `wall` is over the limit and the status a signal).
fn lmisyn(args: &[&str]) -> Run {
    let start = Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_lmisyn"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run lmisyn");
    let drain = |mut pipe: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            let _ = pipe.read_to_end(&mut bytes);
            String::from_utf8_lossy(&bytes).into_owned()
        })
    };
    let out = drain(Box::new(child.stdout.take().unwrap()));
    let err = drain(Box::new(child.stderr.take().unwrap()));
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for lmisyn") {
            break status;
        }
        if start.elapsed() > WALL_LIMIT + Duration::from_secs(5) {
            let _ = child.kill();
            break child.wait().expect("wait for lmisyn");
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let wall = start.elapsed();
    Run {
        status,
        stdout: out.join().unwrap(),
        stderr: err.join().unwrap(),
        wall,
    }
}

/// Exactly one JSON object on stdout, nothing but white space around it.
fn one_json_object(stdout: &str) -> Result<serde_json::Value, String> {
    let mut values = serde_json::Deserializer::from_str(stdout).into_iter::<serde_json::Value>();
    let first = match values.next() {
        Some(Ok(v)) => v,
        Some(Err(e)) => return Err(format!("not JSON: {e}")),
        None => return Err("empty".into()),
    };
    match values.next() {
        None => {}
        Some(Ok(_)) => return Err("more than one JSON value".into()),
        Some(Err(e)) => return Err(format!("trailing text: {e}")),
    }
    if first.is_object() {
        Ok(first)
    } else {
        Err("not an object".into())
    }
}

/// The checks of the module docs for one command on one file; the exit code when they hold.
fn check(
    file: &Path,
    text: &str,
    mutation: &Mutation,
    d11_nonzero: bool,
    args: &[&str],
) -> Result<i32, String> {
    let r = lmisyn(args);
    let what = || {
        format!(
            "lmisyn {}\n--- {} ({mutation:?}) ---\n{text}--- exit {:?} after {:.1} s; stdout:\n{}\n--- stderr:\n{}",
            args.join(" "),
            file.display(),
            r.status,
            r.wall.as_secs_f64(),
            r.stdout,
            r.stderr
        )
    };
    let code = r
        .status
        .code()
        .ok_or_else(|| format!("killed by a signal: {}", what()))?;
    if code == 101 || r.stderr.contains("panicked") {
        return Err(format!("panic: {}", what()));
    }
    if !(0..=3).contains(&code) {
        return Err(format!("exit code {code} outside 0..3: {}", what()));
    }
    if r.wall > WALL_LIMIT {
        return Err(format!("took longer than {WALL_LIMIT:?}: {}", what()));
    }
    let json = one_json_object(&r.stdout).map_err(|e| format!("stdout {e}: {}", what()))?;
    let h2 = args.contains(&"h2");
    if mutation.breaks_the_format() {
        if code != 2 || json["status"] != "bad_input" {
            return Err(format!("a malformed file must be bad input: {}", what()));
        }
    } else if matches!(mutation, Mutation::None) && code == 2 && !(h2 && d11_nonzero) {
        return Err(format!("a valid file must not be bad input: {}", what()));
    }
    Ok(code)
}

impl Mutation {
    /// The variant's name, for the summary.
    fn kind(&self) -> &'static str {
        match self {
            Mutation::None => "valid",
            Mutation::WrongDimension { .. } => "wrong dimension",
            Mutation::NonFinite { .. } => "non-finite",
            Mutation::Missing { .. } => "missing field",
            Mutation::BadRange { .. } => "empty interval",
            Mutation::EmptyMatrix { .. } => "empty matrix",
            Mutation::HugeRange => "huge range",
        }
    }
}

#[test]
fn random_problem_files_keep_the_exit_code_and_json_contract() {
    let dir = tempfile::tempdir().unwrap();
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        max_shrink_iters: 64,
        ..Config::default()
    };
    let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &[18; 32]);
    let mut runner = TestRunner::new_with_rng(config, rng);
    let start = Instant::now();
    // Runs per (kind of file, command) and exit code, printed at the end: what was covered.
    let tally = std::cell::RefCell::new(std::collections::BTreeMap::<_, [usize; 4]>::new());
    let result = runner.run(&(problem(), mutation()), |(mut p, mutation)| {
        let without_plant = mutate(&mut p, &mutation);
        let text = render(&p, without_plant);
        let file = dir.path().join("case.toml");
        std::fs::write(&file, &text).unwrap();
        let f = file.to_str().unwrap();
        for args in commands(f) {
            let code = check(&file, &text, &mutation, p.d11_nonzero, &args)
                .map_err(TestCaseError::fail)?;
            let command = args[..args.len() - 1]
                .iter()
                .filter(|a| **a != f)
                .copied()
                .collect::<Vec<_>>()
                .join(" ");
            tally
                .borrow_mut()
                .entry((mutation.kind(), command))
                .or_default()[code as usize] += 1;
        }
        Ok(())
    });
    eprintln!(
        "{CASES} cases in {:.1} s; runs by exit code 0/1/2/3:",
        start.elapsed().as_secs_f64()
    );
    for ((kind, command), codes) in tally.borrow().iter() {
        eprintln!("  {kind:>15}  {command:<42} {codes:?}");
    }
    if let Err(e) = result {
        panic!("{e}");
    }
}

/// Files the property test found failing, kept as fixed cases with the same checks.
///
/// - A box `[-1e300, 1e300]` moving A: the vertices' entries (≈ 8e303) overflowed `‖A‖_F` and the
///   SVD of the PBH test, which panicked in nalgebra ("Singular value was NaN") during robust
///   `synth` (fixed in `src/analysis/stabilizability.rs`, `src/linalg/norm.rs`).
/// - A box `[-1e300, 0]` moving B1 (seed `[2; 32]`, 400 cases): the SDP data reached 1e300 and
///   Clarabel panicked in a LAPACK eigendecomposition (`src/lmi/solve.rs` now answers data
///   beyond 1e150 `numerical_failure` without a solve, and a panic inside Clarabel likewise).
/// - A box `[-1e300, 1e300]` moving B1 by 1e4: forming the SDP overflowed, which was reported
///   as bad input (exit 2) for a valid file; now `numerical_failure`, exit 3.
/// - `tests/data/property_clarabel_eigen_panic.toml` (entries spanning 1e-7…1e6, three
///   parameters): after the H∞ bisection's γ normalisation one SDP made Clarabel panic in a
///   LAPACK eigendecomposition; the panic was caught (`numerical_failure`) but its message
///   reached stderr (now silent: `src/lmi/solve.rs`, `quiet_solver_panics`).
#[test]
fn files_the_property_test_found_failing() {
    let dir = tempfile::tempdir().unwrap();
    let huge_a = "[plant]\nA = [[0.0, 0.0], [0.0, 0.0]]\nB1 = [[0.0], [0.0]]\n\
                  B2 = [[0.0, 0.0], [0.0, 0.34]]\nC1 = [[0.0, 0.0], [0.0, 0.0]]\n\
                  D12 = [[0.0, 0.0], [0.0, 0.0]]\n[[uncertainty]]\nname = \"d1\"\n\
                  range = [-1e300, 1e300]\nA = [[0.07, -8.4e3], [-0.87, 9e-7]]\n";
    let huge_b1 = "[plant]\nA = [[0e0, 0e0, 0e0, 0e0], [0e0, 0e0, 2e-01, 0e0], [9e-02, 0e0, 0e0, 0e0], [0e0, 0e0, 0e0, -1e+04]]\n\
                   B1 = [[0e0], [0e0], [0e0], [0e0]]\nB2 = [[-9e+05], [0e0], [0e0], [0e0]]\n\
                   C1 = [[0e0, 0e0, 0e0, -9e+02], [0e0, 0e0, 0e0, 0e0]]\nD12 = [[0e0], [0e0]]\n\
                   [[uncertainty]]\nname = \"d1\"\nrange = [-1e300, 0e0]\n\
                   B1 = [[-6.873285649541429e-4], [0e0], [-5.531726264953617e-3], [-3.2663633437854834e4]]\n\
                   [[uncertainty]]\nname = \"d2\"\nrange = [-2e-03, 0e0]\n";
    let overflow =
        "[plant]\nA = [[-1.0]]\nB1 = [[0.0]]\nB2 = [[1.0]]\nC1 = [[1.0]]\nD12 = [[1.0]]\n\
                    [[uncertainty]]\nname = \"d\"\nrange = [-1e300, 1e300]\nB1 = [[1e4]]\n";
    for (name, text) in [
        ("huge_a", huge_a),
        ("huge_b1", huge_b1),
        ("overflow", overflow),
    ] {
        check_all(dir.path(), name, text);
    }
    let eigen_panic =
        std::fs::read_to_string("tests/data/property_clarabel_eigen_panic.toml").unwrap();
    check_all(dir.path(), "eigen_panic", &eigen_panic);
}

/// The commands every file is run with: `analyze` and a short `synth` of each method.
fn commands(f: &str) -> [Vec<&str>; 3] {
    let synth = |method| {
        vec![
            "synth",
            f,
            "--method",
            method,
            "--time-limit",
            "2",
            "--json",
        ]
    };
    [vec!["analyze", f, "--json"], synth("hinf"), synth("h2")]
}

/// [`check`] on a fixed file with every command of [`commands`].
fn check_all(dir: &std::path::Path, name: &str, text: &str) {
    let file = dir.join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    let f = file.to_str().unwrap();
    for args in commands(f) {
        if let Err(e) = check(&file, text, &Mutation::HugeRange, false, &args) {
            panic!("{e}");
        }
    }
}
