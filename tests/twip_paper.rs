//! The seed paper's numbers, reproduced from the shipped problem files and printed gains.

use lmisyn::analysis::{analyze_gain, analyze_open_loop};
use lmisyn::problem::{gain_file::read_gain, Problem};
use num_complex::Complex64;
use std::path::Path;

fn problem(name: &str) -> Problem {
    Problem::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("problems")
            .join(name),
    )
    .unwrap()
}

fn gain(name: &str) -> nalgebra::DMatrix<f64> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems/paper")
        .join(name);
    read_gain(std::fs::File::open(&path).unwrap(), name).unwrap()
}

/// Every expected eigenvalue has a computed one within `rel` relative distance (and vice versa).
fn assert_spectra_match(computed: &[Complex64], expected: &[Complex64], rel: f64) {
    assert_eq!(computed.len(), expected.len());
    let mut unused: Vec<Complex64> = computed.to_vec();
    for e in expected {
        let (i, d) = unused
            .iter()
            .enumerate()
            .map(|(i, c)| (i, (c - e).norm() / e.norm()))
            .min_by(|a, b| a.1.partial_cmp(&b.1).unwrap())
            .unwrap();
        assert!(
            d < rel,
            "expected {e}, nearest computed {} (rel {d:.2e}); all: {computed:?}",
            unused[i]
        );
        unused.remove(i);
    }
}

fn c(re: f64, im: f64) -> Complex64 {
    Complex64::new(re, im)
}

#[test]
fn paper_closed_loop_eigenvalues_within_one_percent() {
    let p = problem("twip_paper.toml");
    let h2 = analyze_gain(&p.plant, &gain("K_h2.csv")).unwrap();
    assert_spectra_match(
        &h2.nominal.spectrum.eigenvalues,
        &[
            c(-2.273, 1.784),
            c(-2.273, -1.784),
            c(-1.395, 0.0),
            c(-1.0, 0.0),
            c(-1070.739, 0.0),
            c(-733.323, 0.0),
        ],
        0.01,
    );
    let hinf = analyze_gain(&p.plant, &gain("K_hinf.csv")).unwrap();
    assert_spectra_match(
        &hinf.nominal.spectrum.eigenvalues,
        &[
            c(-23.66, 0.0),
            c(-5.279, 0.0),
            c(-0.97, 0.403),
            c(-0.97, -0.403),
            c(-12.746, 0.0),
            c(-1.003, 0.0),
        ],
        0.01,
    );
}

#[test]
fn open_loop_poles_of_both_models() {
    // Paper: {0, 0, 0, 0, ±10.9719}; Table 2.1 with eqs. (8)–(10) as printed: ±12.17 (docs/twip_model.md).
    for (file, pole) in [("twip_paper.toml", 10.9719), ("twip_table21.toml", 12.17)] {
        let p = problem(file);
        assert_eq!(p.plant.vertex_count(), 256);
        let ol = analyze_open_loop(&p.plant).unwrap();
        assert_spectra_match(
            &ol.open_loop_eigenvalues
                .iter()
                .copied()
                .filter(|e| e.norm() > 1e-6)
                .collect::<Vec<_>>(),
            &[c(pole, 0.0), c(-pole, 0.0)],
            0.005,
        );
        assert_eq!(
            ol.open_loop_eigenvalues
                .iter()
                .filter(|e| e.norm() <= 1e-6)
                .count(),
            4
        );
        assert!(ol.stabilizability.stabilizable);
    }
}

#[test]
fn paper_gains_are_unstable_somewhere_in_the_ten_percent_box() {
    // docs/twip_model.md: even the paper's printed gains go unstable at some ±10 % vertex.
    let p = problem("twip_paper_10pct.toml");
    for k in ["K_h2.csv", "K_hinf.csv"] {
        let a = analyze_gain(&p.plant, &gain(k)).unwrap();
        assert!(a.nominal.spectrum.is_stable());
        assert!(
            a.worst.max_real_eig.value > 0.0,
            "{k}: worst abscissa {}",
            a.worst.max_real_eig.value
        );
    }
}
