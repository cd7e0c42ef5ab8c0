//! A robust H∞ design over every vertex of a problem file's uncertainty box, checked again by
//! the analysis code at every vertex.
//!
//! `cargo run --release --example robust_hinf_from_file [-- PROBLEM.toml]`
//! (default `problems/twip_paper.toml`: the TWIP, eight ±5 % coefficients, 256 vertices).

use lmisyn::prelude::*;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    lmisyn::lmi::single_threaded_blas(); // reproducible solves
    let path = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/twip_paper.toml")
        });
    let problem = Problem::from_file(&path)?;
    let plant = &problem.plant;
    println!(
        "{}: n = {}, nu = {}, {} uncertain parameters ({} vertices)",
        problem.name,
        plant.nominal.n_states(),
        plant.nominal.n_inputs(),
        plant.n_parameters(),
        plant.vertex_count()
    );

    // Robust H∞ (the defaults: bisection on γ, active vertices, a small back-off).
    let result = synthesize(plant, &SynthOptions::default(), &mut Silent)?;
    println!("status {:?}: {}", result.status, result.message);
    let (Some(k), Some(gamma)) = (&result.k, result.gamma) else {
        return Ok(());
    };
    println!("gamma = {gamma:.6} (u = -K x), K =\n{k:.4}");

    // A second, independent look: the closed loop at the nominal point and every vertex.
    let analysis = analyze_gain(plant, k)?;
    let worst = &analysis.worst;
    let worst_hinf = worst.hinf_norm.value.norm.value().unwrap_or(f64::INFINITY);
    println!(
        "over {} vertices: max Re(eig) = {:.4} (vertex {}), worst ||T||inf = {worst_hinf:.6} (vertex {}) <= gamma: {}",
        analysis.closed_loop.len(),
        worst.max_real_eig.value,
        worst.max_real_eig.vertex,
        worst.hinf_norm.vertex,
        worst_hinf <= gamma
    );
    Ok(())
}
