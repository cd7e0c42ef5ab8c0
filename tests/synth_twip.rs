//! LMI synthesis on the TWIP boxes: every result is re-verified here, independently of the
//! synthesis driver's own verification, with the analysis code at all 256 vertices.

use lmisyn::analysis::{analyze_gain, Norm};
use lmisyn::problem::Problem;
use lmisyn::synth::{
    synthesize, GammaSearch, Method, Silent, SynthOptions, SynthResult, SynthStatus,
};
use std::path::Path;

fn problem(name: &str) -> Problem {
    Problem::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("problems")
            .join(name),
    )
    .unwrap()
}

fn design(p: &Problem, method: Method) -> SynthResult {
    let options = SynthOptions {
        method,
        ..SynthOptions::default()
    };
    synthesize(&p.plant, &options, &mut Silent).unwrap()
}

/// Every vertex closed loop stable with norm ≤ γ, checked with the analysis code.
fn assert_verified_over_box(p: &Problem, r: &SynthResult, method: Method) {
    assert!(
        matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible),
        "{:?}: {}",
        r.status,
        r.message
    );
    let gamma = r.gamma.unwrap();
    let k = r.k.as_ref().unwrap();
    let a = analyze_gain(&p.plant, k).unwrap();
    assert_eq!(a.closed_loop.len(), 256);
    for point in a.closed_loop.iter().chain(std::iter::once(&a.nominal)) {
        assert!(
            point.spectrum.is_stable(),
            "vertex {:?} unstable",
            point.vertex
        );
        let norm = match method {
            Method::Hinf => point.hinf.norm,
            Method::H2 => point.h2,
        };
        match norm {
            Norm::Finite(v) => assert!(
                v <= gamma * (1.0 + 1e-9),
                "vertex {:?}: norm {v} > gamma {gamma}",
                point.vertex
            ),
            other => panic!("vertex {:?}: norm {other:?}", point.vertex),
        }
    }
}

/// The default robust H∞ answer is a usable gain: within the 1 % back-off of the best verified γ
/// of a second method (the direct min-γ SDP, whose own gain has ‖K‖₂ of order 1e5 here) and
/// with ‖K‖₂ ≤ 100.
fn assert_usable_default_gain(p: &Problem, r: &SynthResult) {
    let direct = synthesize(
        &p.plant,
        &SynthOptions {
            method: Method::Hinf,
            search: GammaSearch::Direct,
            ..SynthOptions::default()
        },
        &mut Silent,
    )
    .unwrap();
    let (gamma, gamma_direct) = (r.gamma.unwrap(), direct.gamma.unwrap());
    assert!(
        gamma <= 1.01 * gamma_direct,
        "{}: gamma {gamma} is {:.3e} above the direct search's {gamma_direct}",
        p.name,
        gamma / gamma_direct - 1.0
    );
    assert!(
        r.gamma_best.unwrap() <= gamma_direct,
        "{}: gamma_best {:?}",
        p.name,
        r.gamma_best
    );
    let k2 = r.k.as_ref().unwrap().singular_values().max();
    assert!(k2 <= 100.0, "{}: ||K||_2 = {k2}", p.name);
}

#[test]
fn robust_hinf_paper_model_five_percent() {
    let p = problem("twip_paper.toml");
    let r = design(&p, Method::Hinf);
    assert_verified_over_box(&p, &r, Method::Hinf);
    assert_usable_default_gain(&p, &r);
    // The robust bound can only be worse than the nominal optimum (Riccati: 1.51831, docs/twip_model.md).
    assert!(r.gamma.unwrap() > 1.51831);
    assert!(
        r.stats.active_vertices.len() < 64,
        "active set {}",
        r.stats.active_vertices.len()
    );
}

#[test]
fn robust_h2_both_models() {
    for (file, _) in [("twip_paper.toml", 0.05), ("twip_table21.toml", 0.03)] {
        let p = problem(file);
        let r = design(&p, Method::H2);
        assert_verified_over_box(&p, &r, Method::H2);
    }
}

#[test]
fn robust_hinf_table21_three_percent() {
    let p = problem("twip_table21.toml");
    let r = design(&p, Method::Hinf);
    assert_verified_over_box(&p, &r, Method::Hinf);
    assert_usable_default_gain(&p, &r);
}

#[test]
fn ten_percent_box_is_reported_infeasible() {
    let p = problem("twip_paper_10pct.toml");
    for method in [Method::Hinf, Method::H2] {
        let r = design(&p, method);
        assert_eq!(
            r.status,
            SynthStatus::Infeasible,
            "{method:?}: {}",
            r.message
        );
        assert!(r.k.is_none() && r.gamma.is_none());
        assert!(
            r.message.contains("quadratically stabilisable")
                || r.message.contains("common-Lyapunov"),
            "{}",
            r.message
        );
    }
}

#[test]
fn nominal_designs_against_riccati() {
    // Independent answers for the nominal TWIP paper model: the LQR optimum (riccati module,
    // Hamiltonian Schur method) and γ* = 1.51831 (docs/twip_model.md, measured with a Riccati γ-iteration).
    let p = problem("twip_paper.toml");
    let nominal = SynthOptions {
        nominal: true,
        ..SynthOptions::default()
    };
    let h2 = synthesize(
        &p.plant,
        &SynthOptions {
            method: Method::H2,
            ..nominal.clone()
        },
        &mut Silent,
    )
    .unwrap();
    let lqr = lmisyn::riccati::lqr(&p.plant.nominal, &Default::default()).unwrap();
    let lqr_norm = lqr.h2_norm.unwrap();
    let bound = h2.gamma.unwrap();
    assert!(
        bound >= lqr_norm * (1.0 - 1e-9) && bound <= lqr_norm * (1.0 + 1e-4),
        "H2 bound {bound} vs LQR {lqr_norm}"
    );
    // The H2-optimal gain is unique on the part of the state that w excites (x, ẋ, φ, φ̇ here):
    // the disturbance enters only the ẋ and φ̇ rows, so the yaw columns (ψ, ψ̇) do not change the
    // H2 norm at all, and LMI and Riccati may legitimately choose them differently.
    let k = h2.k.unwrap();
    for j in [0usize, 1, 4, 5] {
        for i in 0..2 {
            let (a, b) = (k[(i, j)], lqr.k[(i, j)]);
            assert!(
                (a - b).abs() <= 1e-4 * lqr.k.norm(),
                "K[{i}][{j}]: LMI {a} vs LQR {b}"
            );
        }
    }
    let hinf = synthesize(
        &p.plant,
        &SynthOptions {
            method: Method::Hinf,
            ..nominal
        },
        &mut Silent,
    )
    .unwrap();
    let best = hinf.gamma_best.unwrap();
    assert!(
        (1.51831 * (1.0 - 1e-5)..=1.51831 * (1.0 + 1e-3)).contains(&best),
        "gamma_best {best}"
    );
    assert!(hinf.gamma.unwrap() >= best);
    let norm = hinf.verified.unwrap().hinf_norm.unwrap();
    assert!(norm <= hinf.gamma.unwrap());
}

#[test]
fn nominal_hinf_bracket_is_within_1e4_of_the_riccati_optimum() {
    // γ* of the shipped file by a second method: the Riccati γ-iteration of the riccati module
    // (1.518474, docs/twip_model.md). The bisection's sign levels decide to within rtol = 1e-4 of
    // it: the verified best level at most 1e-4 above, the certified lower bound at most 1e-3
    // below, and neither on the wrong side. (The feasibility SDPs the bisection posed before the
    // sign levels failed below γ* and stopped at 1.5187063, 1.5e-4 above.)
    let p = problem("twip_paper.toml");
    let options = lmisyn::riccati::HinfOptions {
        rel_tol: 1e-9,
        ..Default::default()
    };
    let gamma_star = lmisyn::riccati::hinf_state_feedback(&p.plant.nominal, &options)
        .unwrap()
        .gamma_star;
    let r = synthesize(
        &p.plant,
        &SynthOptions {
            method: Method::Hinf,
            nominal: true,
            ..SynthOptions::default()
        },
        &mut Silent,
    )
    .unwrap();
    let best = r.gamma_best.unwrap();
    let lower = r.gamma_lower.expect("a certified lower bound");
    assert!(
        best >= gamma_star * (1.0 - 1e-7) && best <= gamma_star * (1.0 + 1e-4),
        "gamma_best {best} vs Riccati γ* {gamma_star}"
    );
    assert!(
        lower <= gamma_star && lower >= gamma_star * (1.0 - 1e-3),
        "gamma_lower {lower} vs Riccati γ* {gamma_star}"
    );
    assert_eq!(r.status, SynthStatus::Optimal, "{}", r.message);
}

#[test]
fn active_and_all_vertex_strategies_agree_on_h2() {
    // A 16-vertex TWIP box (four uncertain coefficients): the exact active-vertex strategy must
    // reach the same optimum as putting every vertex into the SDP.
    let text = r#"
[twip]
coefficients = { a1 = 28.09, a2 = 120.11, b1 = 197.74, b2 = 197.74, b3 = 464.02, b4 = 464.02, b5 = 646.94, b6 = 646.94 }
uncertainty = { a1 = 0.05, a2 = 0.05, b1 = 0.05, b5 = 0.05 }
"#;
    let p = Problem::from_toml_str(text, "twip16.toml").unwrap();
    assert_eq!(p.plant.vertex_count(), 16);
    let run = |vertices| {
        let o = SynthOptions {
            method: Method::H2,
            vertices,
            ..SynthOptions::default()
        };
        synthesize(&p.plant, &o, &mut Silent).unwrap()
    };
    let active = run(lmisyn::synth::VertexStrategy::Active);
    let all = run(lmisyn::synth::VertexStrategy::All);
    let (a, b) = (active.gamma.unwrap(), all.gamma.unwrap());
    // To the synthesis tolerance (`rtol`, 1e-4): the TWIP H2 SDPs end "almost solved" (the yaw
    // states are not excited, so the optimum is not unique), and the two strategies' answers
    // differ at the solver's reduced accuracy (measured 1.1e-6 relative with one OpenBLAS
    // thread, 1e-8 with several).
    let rtol = SynthOptions::default().rtol;
    assert!((a - b).abs() <= rtol * b, "active {a} vs all {b}");
    assert!(active.stats.active_vertices.len() <= 16);
}
