//! Human-readable report of a Riccati design ([`crate::riccati::RiccatiResult`]), to any writer.
//! [`write_riccati`] is the whole report; [`write_summary`] is the few lines a side-by-side
//! comparison needs (γ, bounds, verification, gain).

use super::format::{complex_list, matrix, real};
use crate::analysis::Method;
use crate::analysis::Norm;
use crate::riccati::RiccatiResult;
use std::io::{self, Write};

fn norm_text(n: &Norm) -> String {
    match n {
        Norm::Finite(v) => real(*v, 7),
        other => format!("inf ({})", other.reason().unwrap_or("?")),
    }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".into(), |v| real(v, digits))
}

/// γ, its bounds and the analysis verdict (no matrices).
pub fn write_summary(w: &mut dyn Write, r: &RiccatiResult) -> io::Result<()> {
    match r.objective {
        Method::H2 => {
            writeln!(
                w,
                "H2 optimum sqrt(trace(B1' P B1)): {}",
                opt(r.h2_optimum, 10)
            )?;
            writeln!(w, "gamma (verified H2 norm bound):   {}", real(r.gamma, 10))?;
        }
        Method::Hinf => {
            writeln!(
                w,
                "gamma* (bisection):               {}  (largest refuted by the numerical test: {})",
                opt(r.gamma_star, 10),
                opt(r.gamma_lower, 10)
            )?;
            writeln!(
                w,
                "gamma (gain at back-off {}):     {}",
                r.backoff.map_or_else(|| "-".into(), |b| format!("{b:.1e}")),
                real(r.gamma, 10)
            )?;
        }
    }
    let v = &r.verified;
    writeln!(
        w,
        "verified: closed loop {:?}, max Re(eig) = {}, H2 norm = {}, H-inf norm = {}",
        v.stability,
        real(v.max_real_eig, 6),
        norm_text(&v.h2_norm),
        norm_text(&v.hinf_norm)
    )?;
    writeln!(
        w,
        "Riccati residual {} ({} solve{})",
        real(r.residual, 3),
        r.riccati_solves,
        if r.riccati_solves == 1 { "" } else { "s" }
    )
}

/// The full report: summary, gain, closed-loop eigenvalues and P.
pub fn write_riccati(w: &mut dyn Write, name: &str, r: &RiccatiResult) -> io::Result<()> {
    let what = match r.objective {
        Method::H2 => "H2 (LQR) Riccati",
        Method::Hinf => "H-infinity game Riccati",
    };
    writeln!(w, "problem {name}: {what} design on the nominal plant")?;
    write_summary(w, r)?;
    writeln!(w, "K (u = -K x) =")?;
    write!(w, "{}", matrix(&r.k, 6, "  "))?;
    writeln!(
        w,
        "closed-loop eigenvalues: {}",
        complex_list(&r.closed_loop_eigenvalues, 5)
    )?;
    writeln!(w, "P =")?;
    write!(w, "{}", matrix(&r.p, 6, "  "))
}
