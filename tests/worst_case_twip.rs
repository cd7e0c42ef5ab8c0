//! The worst-case analysis of the robust TWIP designs against a second method: each gain of
//! `results/twip/twip_paper_<method>_robust/` (`lmisyn synth problems/twip_paper.toml --method
//! <method>`) was synthesised with one Lyapunov matrix X for all 256 vertices of the shipped ±5 %
//! box, so a common Lyapunov matrix exists (`P = X⁻¹`): the analysis, from K alone, must certify
//! the shipped box with a common P (time-varying parameters covered). The test first checks that
//! X.csv really is such a certificate (`A_i X + X A_iᵀ ≺ 0` at every vertex), so the known
//! answer does not rest on the synthesis' word.

use lmisyn::analysis::{
    analyze_worst_case, covered_box, CertificateKind, CoveredBoxOptions, ParameterVariation,
    Verdict, WorstCaseOptions,
};
use lmisyn::problem::gain_file::read_gain;
use lmisyn::problem::Problem;
use nalgebra::DMatrix;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn matrix(path: &str) -> DMatrix<f64> {
    let file = std::fs::File::open(root().join(path)).unwrap();
    read_gain(file, path).unwrap()
}

/// The largest `λ_max(A_i X + X A_iᵀ)` over the vertices, relative to `‖A_i X‖₂`.
fn synthesis_certificate_margin(problem: &Problem, k: &DMatrix<f64>, x: &DMatrix<f64>) -> f64 {
    let plant = &problem.plant;
    (0..plant.vertex_count())
        .map(|i| {
            let p = plant.at(&plant.vertex_delta(i));
            let a = &p.a - &p.b2 * k;
            let ax = &a * x;
            let m = &ax + ax.transpose();
            m.symmetric_eigen().eigenvalues.max() / ax.norm()
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

fn check(method: &str) {
    let problem = Problem::from_file(&root().join("problems/twip_paper.toml")).unwrap();
    let dir = format!("results/twip/twip_paper_{method}_robust");
    let k = matrix(&format!("{dir}/K.csv"));
    let x = matrix(&format!("{dir}/X.csv"));
    let margin = synthesis_certificate_margin(&problem, &k, &x);
    assert!(margin < -1e-9, "{method}: X is no certificate ({margin})");

    let options = WorstCaseOptions {
        hinf: false,
        vertex_certificate: false,
        tolerance: 1e-3,
        ..WorstCaseOptions::default()
    };
    let r = analyze_worst_case(&problem.plant, &k, &options).unwrap();
    let a = &r.spectral_abscissa;
    assert_eq!(r.verdict, Verdict::RobustlyStable, "{method}: {a:?}");
    assert_eq!(r.parameter_variation, Some(ParameterVariation::TimeVarying));
    assert_eq!(a.upper_from, Some(CertificateKind::Common));
    let upper = a.upper.unwrap();
    // Sound (not below a value found in the box) and tight to the bisection's width.
    assert!(upper >= a.lower, "{method}: {upper} < {}", a.lower);
    assert!(
        upper - a.lower <= 2e-3 * a.lower.abs(),
        "{method}: {} .. {upper}",
        a.lower
    );

    // The largest box: the shipped one (scale 1) is certified, and the certified scale stays
    // below the destabilising one found.
    let c = covered_box(
        &problem.plant,
        &k,
        &CoveredBoxOptions {
            max_scale: 2.0,
            vertex_certificate: false,
            search: WorstCaseOptions {
                quasi_random_starts: 16,
                ascents: 8,
                ..options
            },
            ..CoveredBoxOptions::default()
        },
    )
    .unwrap();
    let certified = c.certified_scale.unwrap();
    assert!(certified >= 1.0, "{method}: {c:?}");
    if let Some(unstable) = c.unstable_scale {
        assert!(certified < unstable, "{method}: {c:?}");
    }
}

#[test]
fn the_robust_h2_design_is_certified_on_the_shipped_box() {
    check("h2");
}

#[test]
fn the_robust_hinf_design_is_certified_on_the_shipped_box() {
    check("hinf");
}
