//! The side-by-side table of `lmisyn compare`.

use super::format::{complex_list, matrix, real};
use crate::analysis::Norm;
use crate::compare::Comparison;
use crate::synth::Method;
use std::io::{self, Write};

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map(|x| real(x, digits)).unwrap_or_else(|| "-".into())
}

fn norm_cell(n: &Norm) -> String {
    match n.value() {
        Some(v) => real(v, 8),
        None => format!("inf ({})", n.reason().unwrap_or("?")),
    }
}

/// Writes the LMI-vs-Riccati table of `c` for the problem named `problem`: status, bound, certified
/// lower bound, verified norms, spectral abscissa, ‖K‖₂ and time side by side, the relative
/// differences, both gains and closed-loop eigenvalues when both exist, any error, and the
/// comparison's explanation.
pub fn write_comparison(w: &mut dyn Write, problem: &str, c: &Comparison) -> io::Result<()> {
    let name = match c.method {
        Method::H2 => "H2",
        Method::Hinf => "H-infinity",
    };
    writeln!(
        w,
        "== {problem}: {name}, nominal plant — LMI (Clarabel) vs Riccati =="
    )?;
    let lmi = c.lmi.as_ref().filter(|r| r.k.is_some());
    let ric = c.riccati.as_ref();
    let row = |w: &mut dyn Write, label: &str, a: String, b: String| {
        writeln!(w, "{label:<28} {a:>22} {b:>22}")
    };
    row(w, "", "LMI".into(), "Riccati".into())?;
    row(
        w,
        "status",
        c.lmi
            .as_ref()
            .map(|r| r.status.to_string())
            .unwrap_or_else(|| "error".into()),
        ric.map(|r| r.status.to_string())
            .unwrap_or_else(|| "error".into()),
    )?;
    let bound = match c.method {
        Method::H2 => "H2 bound (verified)",
        Method::Hinf => "gamma of returned gain",
    };
    row(
        w,
        bound,
        cell(lmi.and_then(|r| r.gamma), 8),
        cell(ric.map(|r| r.gamma), 8),
    )?;
    if c.method == Method::Hinf {
        row(
            w,
            "best gamma / gamma*",
            cell(c.lmi.as_ref().and_then(|r| r.gamma_best), 8),
            cell(ric.and_then(|r| r.gamma_star), 8),
        )?;
    }
    row(
        w,
        "certified lower bound",
        cell(c.lmi.as_ref().and_then(|r| r.gamma_lower), 8),
        cell(ric.and_then(|r| r.gamma_lower), 8),
    )?;
    let lv = lmi.and_then(|r| r.verified.as_ref());
    row(
        w,
        "verified H-inf norm",
        cell(lv.and_then(|v| v.hinf_norm), 8),
        ric.map(|r| norm_cell(&r.verified.hinf_norm))
            .unwrap_or_else(|| "-".into()),
    )?;
    row(
        w,
        "verified H2 norm",
        cell(lv.and_then(|v| v.h2_norm), 8),
        ric.map(|r| norm_cell(&r.verified.h2_norm))
            .unwrap_or_else(|| "-".into()),
    )?;
    row(
        w,
        "max Re(eig)",
        cell(lv.map(|v| v.max_real_eig), 6),
        cell(ric.map(|r| r.verified.max_real_eig), 6),
    )?;
    row(
        w,
        "||K||_2",
        cell(lv.map(|v| v.gain_norm), 6),
        cell(ric.map(|r| r.k.clone().singular_values().max()), 6),
    )?;
    row(
        w,
        "time (s)",
        real(c.lmi_seconds, 3),
        real(c.riccati_seconds, 3),
    )?;
    if let Some(d) = c.gamma_relative_difference {
        writeln!(w, "relative difference of the bounds: {}", real(d, 3))?;
    }
    if let Some(d) = c.gamma_best_relative_difference {
        writeln!(
            w,
            "relative difference best gamma vs gamma*: {}",
            real(d, 3)
        )?;
    }
    if let Some(d) = c.gain_relative_difference {
        writeln!(
            w,
            "||K_lmi - K_riccati||_F / ||K_riccati||_F = {}",
            real(d, 3)
        )?;
    }
    if let (Some(l), Some(r)) = (lmi, ric) {
        writeln!(w, "K (LMI) =")?;
        write!(w, "{}", matrix(l.k.as_ref().expect("filtered"), 6, "  "))?;
        writeln!(w, "K (Riccati) =")?;
        write!(w, "{}", matrix(&r.k, 6, "  "))?;
        writeln!(
            w,
            "closed-loop eigenvalues (LMI):     {}",
            complex_list(&c.lmi_closed_loop_eigenvalues, 5)
        )?;
        writeln!(
            w,
            "closed-loop eigenvalues (Riccati): {}",
            complex_list(&r.closed_loop_eigenvalues, 5)
        )?;
    }
    if let Some(e) = &c.lmi_error {
        writeln!(w, "LMI: {e}")?;
    } else if let Some(r) = c.lmi.as_ref().filter(|r| r.k.is_none()) {
        writeln!(w, "LMI: {}", r.message)?;
    }
    if let Some(e) = &c.riccati_error {
        writeln!(w, "Riccati: {e}")?;
    }
    writeln!(w, "{}", c.explanation)?;
    Ok(())
}
