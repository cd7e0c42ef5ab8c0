//! `cargo bench [-- FILTER]`: lmisyn's benchmarks, each reported as the median of repeated runs,
//! and ratios between related benchmarks measured in the same run.
//!
//! A plain harness (no Criterion): the quantities of interest are seconds-scale solves and
//! sub-second batch analyses, for which a median over a handful of runs is the honest figure.

use lmisyn::analysis::analyze_gain;
use lmisyn::problem::{gain_file::read_gain, Problem};
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn problem(rel: &str) -> Problem {
    Problem::from_file(&root().join(rel)).expect("problem")
}

fn gain(rel: &str) -> nalgebra::DMatrix<f64> {
    let p = root().join(rel);
    read_gain(std::fs::File::open(&p).expect("gain"), rel).expect("gain")
}

/// Runs `f` until `min_runs` runs and `min_time` have passed (at most `max_runs`), returns the median.
fn measure(min_runs: usize, max_runs: usize, min_time: Duration, mut f: impl FnMut()) -> Duration {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < min_runs || (start.elapsed() < min_time && times.len() < max_runs) {
        let t = Instant::now();
        f();
        times.push(t.elapsed());
    }
    times.sort();
    times[times.len() / 2]
}

struct Bench {
    name: &'static str,
    run: fn() -> Vec<(String, Duration)>,
    /// Runs only when named exactly on the command line (minutes long).
    explicit_only: bool,
}

fn bench_analysis() -> Vec<(String, Duration)> {
    let p = problem("problems/twip_paper.toml");
    let k = gain("problems/paper/K_h2.csv");
    let t = measure(5, 50, Duration::from_secs(2), || {
        black_box(analyze_gain(&p.plant, &k).unwrap());
    });
    vec![(
        "analyze 256-vertex TWIP box (eigenvalues, H2, H-inf at every vertex)".into(),
        t,
    )]
}

/// 10,000 seeded samples of the ±5 % TWIP box (plus nominal and 256 vertices), 10 s horizon,
/// paper H∞ gain, linear model, default spec (Dormand–Prince 5(4)); run once (it takes seconds).
fn bench_verify() -> Vec<(String, Duration)> {
    use lmisyn::verify::{verify, VerifyOptions};
    let p = problem("problems/twip_paper.toml");
    let k = gain("problems/paper/K_hinf.csv");
    let options = VerifyOptions {
        samples: 10_000,
        seed: 1,
        ..VerifyOptions::default()
    };
    let t = Instant::now();
    let report = verify(
        &p,
        &k,
        &options,
        &mut |r| {
            black_box(r);
            Ok(())
        },
        &|_| {},
    )
    .unwrap();
    let total = t.elapsed();
    let runs = report.aggregates.runs as u32;
    let threads = rayon::current_num_threads() as u32;
    vec![
        (
            format!("verify {runs} runs (10,000 samples + 257), 10 s horizon, H-inf gain: total"),
            total,
        ),
        ("  per simulation (wall time / runs)".into(), total / runs),
        (
            format!("  per simulation (wall time x {threads} threads / runs)"),
            total * threads / runs,
        ),
    ]
}

/// The 6-state TWIP nominal LQR CARE (Schur method + refinement + verification), and the whole
/// H∞ γ-iteration (bracketing, bisection to 1e-8, final solve at the back-off).
fn bench_riccati() -> Vec<(String, Duration)> {
    use lmisyn::riccati::{hinf_state_feedback, lqr, CareOptions, HinfOptions};
    let p = problem("problems/twip_paper.toml");
    let plant = &p.plant.nominal;
    let care = measure(200, 20000, Duration::from_secs(2), || {
        black_box(lqr(plant, &CareOptions::default()).unwrap());
    });
    let mut solves = 0;
    let hinf = measure(5, 2000, Duration::from_secs(2), || {
        solves = black_box(hinf_state_feedback(plant, &HinfOptions::default()).unwrap()).iterations;
    });
    vec![
        ("TWIP 6-state nominal LQR CARE (lqr)".into(), care),
        (
            format!("TWIP H-inf gamma-iteration ({solves} Riccati solves)"),
            hinf,
        ),
    ]
}

/// The 256-vertex robust H∞ design of the TWIP (±5 %), and the two vertex strategies at the
/// same γ level: `--vertices all` (one SDP with all 256 vertex LMIs) against the exact
/// active-vertex strategy started from its two-corner set (several small SDPs, all 256 vertices
/// checked by eigenvalues after each). Both must agree on feasibility at that γ. A whole
/// `--vertices all` bisection (30-40 such SDPs) takes tens of minutes here, so the per-level
/// ratio is what is measured; the full active design is timed end to end.
fn bench_synthesis() -> Vec<(String, Duration)> {
    use lmisyn::synth::internals::{DesignPoints, GammaSpec, LevelObjective, LevelOutcome, Run};
    use lmisyn::synth::{synthesize, Silent, SynthOptions, VertexStrategy};
    let p = problem("problems/twip_paper.toml");
    let options = SynthOptions::default();
    let t = Instant::now();
    let result = synthesize(&p.plant, &options, &mut Silent).unwrap();
    let full = t.elapsed();
    let gamma = result.gamma.expect("robust design succeeds") * 1.02;
    let level = |strategy: VertexStrategy| {
        let opts = SynthOptions {
            vertices: strategy,
            ..SynthOptions::default()
        };
        let mut silent = Silent;
        let mut run = Run::new(DesignPoints::new(&p.plant, false), &opts, &mut silent);
        let t = Instant::now();
        let out = run
            .hinf_level(
                GammaSpec::Fixed(gamma),
                LevelObjective::None,
                opts.margin,
                "bench",
            )
            .unwrap();
        (
            t.elapsed(),
            matches!(out, LevelOutcome::Feasible(_)),
            run.stats.sdp_solves,
            run.active.len(),
        )
    };
    let (t_active, ok_active, solves_active, active) = level(VertexStrategy::Active);
    let (t_all, ok_all, _, _) = level(VertexStrategy::All);
    assert_eq!(
        ok_active, ok_all,
        "the two strategies disagree at gamma = {gamma}"
    );
    println!(
        "synthesis    robust H-inf: gamma = {:.6} (best {:.6}), {} SDP solves, {} active vertices; level at gamma = {gamma:.4}: feasible = {ok_all}, active strategy {solves_active} SDPs / {active} vertices; ratio all/active = {:.1}",
        result.gamma.unwrap(),
        result.gamma_best.unwrap_or(f64::NAN),
        result.stats.sdp_solves,
        result.stats.active_vertices.len(),
        t_all.as_secs_f64() / t_active.as_secs_f64()
    );
    vec![
        (
            "robust H-inf design, 256 vertices, active strategy (whole bisection)".into(),
            full,
        ),
        (
            "one gamma level, --vertices active (from two corners)".into(),
            t_active,
        ),
        (
            "one gamma level, --vertices all (one 256-vertex SDP)".into(),
            t_all,
        ),
    ]
}

/// The whole robust H∞ design of the TWIP (±5 %, 256 vertices) with `--vertices all` against
/// `--vertices active`, end to end (seeded bisection, back-off, verification), once each: the
/// issue's "same γ" comparison. Minutes long, so only on `cargo bench -- design-all-vertices`.
fn bench_design_all_vertices() -> Vec<(String, Duration)> {
    use lmisyn::synth::{synthesize, Silent, SynthOptions, VertexStrategy};
    let p = problem("problems/twip_paper.toml");
    let run = |vertices: VertexStrategy| {
        let options = SynthOptions {
            vertices,
            ..SynthOptions::default()
        };
        let t = Instant::now();
        let r = synthesize(&p.plant, &options, &mut Silent).unwrap();
        (t.elapsed(), r)
    };
    let (t_active, active) = run(VertexStrategy::Active);
    let (t_all, all) = run(VertexStrategy::All);
    let (g_active, g_all) = (active.gamma.unwrap(), all.gamma.unwrap());
    println!(
        "design-all-vertices  gamma active {g_active:.6} ({} SDPs, best {:.6}), all {g_all:.6} ({} SDPs, best {:.6}); relative difference {:+.1e}; time ratio all/active = {:.1}",
        active.stats.sdp_solves,
        active.gamma_best.unwrap_or(f64::NAN),
        all.stats.sdp_solves,
        all.gamma_best.unwrap_or(f64::NAN),
        g_all / g_active - 1.0,
        t_all.as_secs_f64() / t_active.as_secs_f64()
    );
    vec![
        (
            "robust H-inf design, --vertices active (end to end)".into(),
            t_active,
        ),
        (
            "robust H-inf design, --vertices all (end to end)".into(),
            t_all,
        ),
    ]
}

/// One H2 SDP with the split output constraint against the textbook `[[W, Z], [Z', X]]` form
/// (`H2Output`), same plants, same solver settings, both must reach the same optimal cost: the
/// robust TWIP (±5 %, all 256 vertices in one SDP; n = 6, nz = 8, nu = 2, one shared output
/// cone of 8 or 14 rows next to 256 Lyapunov cones, so no gain is expected) and, with
/// `h2-output-large`, COMPleib AC13 (n = 28, nz = 28, nu = 3: an output cone of 31 rows
/// against 56; DLR2, 42 against 82, fails in both forms in its own coordinates).
fn h2_output_ratio(rel: &str, nominal: bool, label: &str) -> Vec<(String, Duration)> {
    use lmisyn::lmi::{SolveStatus, SolverSettings};
    use lmisyn::synth::internals::{h2_lmis, FormulationOptions, H2Output};
    let p = problem(rel);
    let plants: Vec<lmisyn::plant::Plant> = if nominal {
        vec![p.plant.nominal.clone()]
    } else {
        (0..p.plant.vertex_count())
            .map(|i| p.plant.vertex(i).plant)
            .collect()
    };
    let refs: Vec<&lmisyn::plant::Plant> = plants.iter().collect();
    let solve = |output: H2Output| {
        let opts = FormulationOptions {
            h2_output: output,
            ..FormulationOptions::default()
        };
        let lmis = h2_lmis(&refs, &opts).expect("h2 lmis");
        let t = Instant::now();
        let sol = lmis
            .problem
            .solve(&SolverSettings::default())
            .expect("solve");
        (t.elapsed(), sol.status, lmis.cost(&sol), sol.iterations)
    };
    let (t_split, s_split, c_split, i_split) = solve(H2Output::Split);
    let (t_text, s_text, c_text, i_text) = solve(H2Output::Textbook);
    assert!(
        s_split == SolveStatus::Solved && s_text == SolveStatus::Solved,
        "{label}: {s_split:?} / {s_text:?}"
    );
    let rel_diff = c_split / c_text - 1.0;
    assert!(
        rel_diff.abs() < 1e-6,
        "{label}: costs {c_split} vs {c_text}"
    );
    println!(
        "h2-output    {label}: bound^2 split {c_split:.9e} ({i_split} iterations), textbook {c_text:.9e} ({i_text} iterations), relative difference {rel_diff:+.1e}; time ratio textbook/split = {:.1}",
        t_text.as_secs_f64() / t_split.as_secs_f64()
    );
    vec![
        (
            format!("{label}, split output constraint (one SDP)"),
            t_split,
        ),
        (
            format!("{label}, textbook output constraint (one SDP)"),
            t_text,
        ),
    ]
}

fn bench_h2_output() -> Vec<(String, Duration)> {
    h2_output_ratio(
        "problems/twip_paper.toml",
        false,
        "robust TWIP H2, 256 vertices",
    )
}

fn bench_h2_output_large() -> Vec<(String, Duration)> {
    h2_output_ratio(
        "problems/compleib/AC13.toml",
        true,
        "nominal AC13 H2 (n = 28)",
    )
}

/// A whole nominal H2 synthesis by the default route (the LQR LMI in P first) against the
/// (X, Y) SDP alone (`lqr_lmi: false`), same plant: both must verify the same H2 norm (to 1e-6)
/// — COMPleib CSE1 (n = 20), and with `h2-nominal-route-large` DLR2 (n = 40, minutes).
fn h2_nominal_route_ratio(name: &str, runs: usize) -> Vec<(String, Duration)> {
    use lmisyn::synth::{synthesize, Method, Silent, SynthOptions, SynthStatus};
    let p = problem(&format!("problems/compleib/{name}.toml"));
    let design = |lqr_lmi: bool| {
        let options = SynthOptions {
            method: Method::H2,
            nominal: true,
            lqr_lmi,
            ..SynthOptions::default()
        };
        let mut last = None;
        let t = measure(runs, runs, Duration::ZERO, || {
            last = Some(synthesize(&p.plant, &options, &mut Silent).expect("synthesis"));
        });
        let r = last.expect("one run");
        assert_eq!(r.status, SynthStatus::Optimal, "{name}: {}", r.message);
        (t, r.gamma.expect("gamma"), r.stats.sdp_solves)
    };
    let (t_lqr, g_lqr, n_lqr) = design(true);
    let (t_sdp, g_sdp, n_sdp) = design(false);
    let rel = g_lqr / g_sdp - 1.0;
    assert!(rel.abs() < 1e-6, "{name}: {g_lqr} vs {g_sdp}");
    println!(
        "h2-nominal   {name}: H2 norm via the LQR LMI {g_lqr:.10e} ({n_lqr} SDPs), via the (X, Y) SDP {g_sdp:.10e} ({n_sdp} SDPs), relative difference {rel:+.1e}; time ratio SDP/LQR LMI = {:.1}",
        t_sdp.as_secs_f64() / t_lqr.as_secs_f64()
    );
    vec![
        (format!("nominal {name} H2, LQR LMI first (default)"), t_lqr),
        (format!("nominal {name} H2, (X, Y) SDP alone"), t_sdp),
    ]
}

fn bench_h2_nominal_route() -> Vec<(String, Duration)> {
    h2_nominal_route_ratio("CSE1", 3)
}

fn bench_h2_nominal_route_large() -> Vec<(String, Duration)> {
    h2_nominal_route_ratio("DLR2", 1)
}

/// `lmisyn batch` over 12 small COMPleib plants (2–5 states), nominal H2, on the default pool;
/// run once per measurement (the median of 3).
fn bench_batch() -> Vec<(String, Duration)> {
    use lmisyn::batch::{output_names, run_batch, BatchOptions, Quiet};
    use lmisyn::synth::{Method, SynthOptions};
    let names = [
        "NN2", "NN1", "NN3", "AC4", "DIS2", "HE1", "AC1", "AC2", "REA1", "REA2", "AC17", "NN8",
    ];
    let files: Vec<PathBuf> = names
        .iter()
        .map(|n| root().join(format!("problems/compleib/{n}.toml")))
        .collect();
    let out_names = output_names(&files);
    let options = BatchOptions {
        synth: SynthOptions {
            method: Method::H2,
            nominal: true,
            ..SynthOptions::default()
        },
        ..BatchOptions::default()
    };
    let load = |p: &Path| Problem::from_file(p).map_err(|e| e.to_string());
    let t = measure(3, 3, Duration::ZERO, || {
        black_box(run_batch(&files, &out_names, &options, &load, &Quiet).unwrap());
    });
    vec![(
        format!(
            "batch of {} small COMPleib plants, nominal H2 (bad_input rows for D11 != 0 included)",
            files.len()
        ),
        t,
    )]
}

const BENCHES: &[Bench] = &[
    Bench {
        name: "synthesis",
        run: bench_synthesis,
        explicit_only: false,
    },
    Bench {
        name: "design-all-vertices",
        run: bench_design_all_vertices,
        explicit_only: true,
    },
    Bench {
        name: "h2-output",
        run: bench_h2_output,
        explicit_only: false,
    },
    Bench {
        name: "h2-output-large",
        run: bench_h2_output_large,
        explicit_only: true,
    },
    Bench {
        name: "h2-nominal-route",
        run: bench_h2_nominal_route,
        explicit_only: false,
    },
    Bench {
        name: "h2-nominal-route-large",
        run: bench_h2_nominal_route_large,
        explicit_only: true,
    },
    Bench {
        name: "analysis",
        run: bench_analysis,
        explicit_only: false,
    },
    Bench {
        name: "verify",
        run: bench_verify,
        explicit_only: false,
    },
    Bench {
        name: "riccati",
        run: bench_riccati,
        explicit_only: false,
    },
    Bench {
        name: "batch",
        run: bench_batch,
        explicit_only: false,
    },
];

fn main() {
    let filter: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    println!(
        "lmisyn benchmarks ({} threads)",
        rayon::current_num_threads()
    );
    for b in BENCHES {
        if !filter.is_empty() && !filter.iter().any(|f| b.name.contains(f.as_str())) {
            continue;
        }
        if b.explicit_only && !filter.iter().any(|f| f == b.name) {
            continue;
        }
        for (label, t) in (b.run)() {
            println!(
                "{:<12} {:<75} {:>12.3} ms",
                b.name,
                label,
                t.as_secs_f64() * 1e3
            );
        }
    }
    let _ = Path::new(".");
}
