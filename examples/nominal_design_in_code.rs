//! A plant built in code (a double integrator with a force disturbance, z = [position; u]),
//! its H2 and H∞ LMI designs, each next to the Riccati design of the same plant.
//!
//! `cargo run --release --example nominal_design_in_code`

use lmisyn::prelude::*;
use nalgebra::DMatrix;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // Reproducible solves (one OpenBLAS thread).
    lmisyn::lmi::single_threaded_blas();
    // x1' = x2, x2' = u + w;  z = [x1; u]: built here with the constructor, to show it (the
    // library ships the same plant, with its known answers, as `plant::examples::double_integrator`).
    let plant = Plant::new(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 0.0]),
        None,
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
    )?;
    let uncertain = UncertainPlant::certain(plant.clone());

    for method in [Method::H2, Method::Hinf] {
        let options = SynthOptions {
            method,
            nominal: true,
            ..SynthOptions::default()
        };
        let lmi = synthesize(&uncertain, &options, &mut Silent)?;
        let riccati = riccati_baseline(&plant, method, &BaselineOptions::default())?;
        println!("{method:?}:");
        println!(
            "  LMI      {:?}: gamma = {:.8}, K = {:.6}",
            lmi.status,
            lmi.gamma.unwrap_or(f64::NAN),
            lmi.k.clone().unwrap_or_default()
        );
        println!(
            "  Riccati  {}: gamma = {:.8}, K = {:.6}",
            riccati.status, riccati.gamma, riccati.k
        );
    }
    // The H∞ infimum γ* = 1 is approached only as ‖K‖ → ∞ (at ω → 0 the loop can shut out w
    // entirely only with infinite gain), so both gains above are large. A bound on ‖K‖₂ (an LMI
    // constraint, with the γ search of margin SDPs) states the price of a moderate gain:
    let bounded = SynthOptions {
        method: Method::Hinf,
        nominal: true,
        search: lmisyn::synth::GammaSearch::Dual,
        max_gain: Some(10.0),
        ..SynthOptions::default()
    };
    let r = synthesize(&uncertain, &bounded, &mut Silent)?;
    println!(
        "Hinf with ||K||_2 <= 10: {:?}, gamma = {:.6}, ||K||_2 = {:.4}",
        r.status,
        r.gamma.unwrap_or(f64::NAN),
        r.verified.as_ref().map_or(f64::NAN, |v| v.gain_norm)
    );
    // The H2 optimum of this plant in closed form: the LQR gain K = [1, √2] (u = −K x).
    println!("closed form (LQR): K = [1, {:.6}]", 2f64.sqrt());
    Ok(())
}
