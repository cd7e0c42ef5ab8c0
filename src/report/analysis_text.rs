//! Human-readable tables for `lmisyn analyze`.

use super::format::{complex_list, matrix, real};
use crate::analysis::{GainAnalysis, HinfNorm, Norm, OpenLoopAnalysis, PointAnalysis};
use crate::plant::UncertainPlant;
use std::io::{self, Write};

/// Vertices are listed one per line up to this many; beyond, only the worst ones.
pub const MAX_LISTED_VERTICES: usize = 16;

fn norm_text(n: &Norm) -> String {
    match n {
        Norm::Finite(v) => real(*v, 6),
        other => format!("inf ({})", other.reason().unwrap_or("?")),
    }
}

fn hinf_text(h: &HinfNorm) -> String {
    match (h.norm, h.peak_frequency) {
        (Norm::Finite(v), Some(w)) if w.is_finite() => {
            format!("{} @ {} rad/s", real(v, 6), real(w, 4))
        }
        (Norm::Finite(v), _) => format!("{} @ inf", real(v, 6)),
        (other, _) => norm_text(&other),
    }
}

/// The problem's size line.
pub fn write_header(w: &mut dyn Write, name: &str, plant: &UncertainPlant) -> io::Result<()> {
    let p = &plant.nominal;
    writeln!(
        w,
        "problem {name}: {} states, {} disturbances, {} inputs, {} performance outputs; {} uncertain parameters, {} vertices",
        p.n_states(),
        p.n_disturbances(),
        p.n_inputs(),
        p.n_outputs(),
        plant.n_parameters(),
        plant.vertex_count()
    )
}

/// Nominal matrices, open-loop eigenvalues and stabilizability.
pub fn write_open_loop(
    w: &mut dyn Write,
    plant: &UncertainPlant,
    ol: &OpenLoopAnalysis,
) -> io::Result<()> {
    let p = &plant.nominal;
    for (name, m) in [
        ("A", &p.a),
        ("B1", &p.b1),
        ("B2", &p.b2),
        ("C1", &p.c1),
        ("D11", &p.d11),
        ("D12", &p.d12),
    ] {
        writeln!(w, "{name} =")?;
        write!(w, "{}", matrix(m, 5, "  "))?;
    }
    writeln!(
        w,
        "open-loop eigenvalues: {}",
        complex_list(&ol.open_loop_eigenvalues, 5)
    )?;
    writeln!(
        w,
        "open loop: {:?} (max Re = {})",
        ol.open_loop_stability,
        real(ol.open_loop_max_real_eig, 5)
    )?;
    let s = &ol.stabilizability;
    if s.stabilizable {
        writeln!(w, "(A, B2) is stabilizable at the nominal point (PBH test)")?;
    } else {
        let modes: Vec<_> = s
            .uncontrollable_unstable_modes
            .iter()
            .map(|m| m.eigenvalue)
            .collect();
        writeln!(
            w,
            "(A, B2) is NOT stabilizable at the nominal point: uncontrollable modes with Re >= 0: {}",
            complex_list(&modes, 5)
        )?;
    }
    Ok(())
}

fn point_row(w: &mut dyn Write, label: &str, p: &PointAnalysis) -> io::Result<()> {
    writeln!(
        w,
        "{label:<14} {:>12}  {:<9} {:>14}  {}",
        real(p.spectrum.abscissa, 6),
        format!("{:?}", p.spectrum.stability).to_lowercase(),
        norm_text(&p.h2),
        hinf_text(&p.hinf)
    )
}

/// The closed-loop verdict of a gain.
pub fn write_gain_analysis(
    w: &mut dyn Write,
    plant: &UncertainPlant,
    ga: &GainAnalysis,
) -> io::Result<()> {
    writeln!(
        w,
        "closed-loop eigenvalues at the nominal point: {}",
        complex_list(&ga.nominal.spectrum.eigenvalues, 5)
    )?;
    writeln!(w)?;
    writeln!(
        w,
        "{:<14} {:>12}  {:<9} {:>14}  H-inf norm",
        "point", "max Re(eig)", "stability", "H2 norm"
    )?;
    point_row(w, "nominal", &ga.nominal)?;
    if plant.n_parameters() > 0 {
        if ga.closed_loop.len() <= MAX_LISTED_VERTICES {
            for p in &ga.closed_loop {
                point_row(w, &format!("vertex {}", p.vertex.unwrap_or(0)), p)?;
            }
        }
        let unstable = ga
            .closed_loop
            .iter()
            .filter(|p| !p.spectrum.is_stable())
            .count();
        writeln!(w)?;
        writeln!(
            w,
            "vertices: {} of {} closed loops stable",
            ga.closed_loop.len() - unstable,
            ga.closed_loop.len()
        )?;
        let wc = &ga.worst;
        writeln!(
            w,
            "worst max Re(eig): {} at vertex {} ({})",
            real(wc.max_real_eig.value, 6),
            wc.max_real_eig.vertex,
            plant.describe_delta(&wc.max_real_eig.delta)
        )?;
        writeln!(
            w,
            "worst H2 norm:     {} at vertex {} ({})",
            norm_text(&wc.h2_norm.value),
            wc.h2_norm.vertex,
            plant.describe_delta(&wc.h2_norm.delta)
        )?;
        writeln!(
            w,
            "worst H-inf norm:  {} at vertex {} ({})",
            hinf_text(&wc.hinf_norm.value),
            wc.hinf_norm.vertex,
            plant.describe_delta(&wc.hinf_norm.delta)
        )?;
    }
    Ok(())
}
