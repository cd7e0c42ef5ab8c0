//! Human-readable tables for `lmisyn analyze`.

use super::format::{complex_list, matrix, real};
use crate::analysis::{
    CertificateKind, GainAnalysis, HinfNorm, Norm, OpenLoopAnalysis, ParameterVariation,
    PointAnalysis, Verdict, WorstCaseAnalysis,
};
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

fn certificate_text(kind: Option<CertificateKind>) -> &'static str {
    match kind {
        Some(CertificateKind::Common) => "common Lyapunov matrix",
        Some(CertificateKind::Vertex) => "vertex-dependent Lyapunov matrices with slack",
        None => "",
    }
}

fn bound_text(upper: Option<f64>, kind: Option<CertificateKind>, digits: usize) -> String {
    match upper {
        Some(u) => format!("{} ({})", real(u, digits), certificate_text(kind)),
        None => "none certified".into(),
    }
}

fn optional(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |v| real(v, 8))
}

/// The worst case over the whole box: bounds, worst δ by parameter name, verdict, and which
/// parameter variation the certificate covers.
pub fn write_worst_case(
    w: &mut dyn Write,
    plant: &UncertainPlant,
    wc: &WorstCaseAnalysis,
) -> io::Result<()> {
    let a = &wc.spectral_abscissa;
    writeln!(w)?;
    writeln!(
        w,
        "worst case over the whole box (multi-start search: lower bounds; analysis LMIs: certified upper bounds)"
    )?;
    writeln!(
        w,
        "  max Re(eig):  lower {} at {} (the vertices alone: {})",
        real(a.lower, 8),
        plant.describe_delta(&a.delta),
        real(a.vertex_max, 8)
    )?;
    writeln!(
        w,
        "                upper {}  [common {}, vertex {}]",
        bound_text(a.upper, a.upper_from, 8),
        optional(a.common_upper),
        optional(a.vertex_upper)
    )?;
    if let Some(h) = &wc.hinf_norm {
        writeln!(
            w,
            "  H-inf norm:   lower {} at {}",
            norm_text(&h.lower),
            plant.describe_delta(&h.delta)
        )?;
        writeln!(
            w,
            "                upper {}  [common {}, vertex {}]",
            bound_text(h.upper, h.upper_from, 8),
            optional(h.common_upper),
            optional(h.vertex_upper)
        )?;
    }
    let verdict = match (wc.verdict, wc.parameter_variation) {
        (Verdict::RobustlyStable, Some(ParameterVariation::TimeVarying)) => "robustly stable over the whole box, for constant and for time-varying parameters (common Lyapunov matrix)".to_string(),
        (Verdict::RobustlyStable, _) => "robustly stable over the whole box for constant parameters (vertex-dependent certificate); time-varying parameters are not covered (no common Lyapunov matrix found)".to_string(),
        (Verdict::NotRobustlyStable, _) => format!(
            "NOT robustly stable: the closed loop at {} is {} (rightmost eigenvalue {})",
            plant.describe_delta(&a.delta),
            format!("{:?}", a.stability).to_lowercase(),
            complex_list(std::slice::from_ref(&a.eigenvalue), 8)
        ),
        (Verdict::Undecided, _) => "undecided: no destabilising point found and no certificate below 0 (the gap between the bounds contains 0)".to_string(),
    };
    writeln!(w, "  verdict: {verdict}")?;
    let st = &wc.stats;
    writeln!(
        w,
        "  ({} starts, {} local ascents, {} evaluations, {} SDPs, {:.2} s{}{})",
        st.starts,
        st.ascents,
        st.evaluations,
        st.sdp_solves,
        st.seconds,
        if st.deadline_hit {
            ", cut short by the time budget"
        } else {
            ""
        },
        st.skipped
            .as_ref()
            .map_or(String::new(), |s| format!("; {s}"))
    )
}
