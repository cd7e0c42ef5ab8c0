//! Human-readable summary of a synthesis result.

use super::format::{complex_list, matrix, real};
use crate::synth::{Method, SynthResult, SynthStatus};
use std::io::{self, Write};

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|x| real(x, digits)).unwrap_or_else(|| "-".into())
}

/// Writes the summary of `r` for the problem named `problem`: status and message, γ figures (H∞)
/// or the H2 bound, the verification, the gain (`u = −K x`), the nominal closed-loop `eigenvalues`
/// when given, solver statistics and notes.
pub fn write_synth(
    w: &mut dyn Write,
    problem: &str,
    r: &SynthResult,
    eigenvalues: Option<&[num_complex::Complex64]>,
) -> io::Result<()> {
    let method = match (&r.multi_objective, r.method) {
        (Some(m), method) => m.objective.describe(method),
        (None, Method::H2) => "H2",
        (None, Method::Hinf) => "H-infinity",
    };
    writeln!(
        w,
        "{problem}: {method} state feedback, {} design ({} point(s)), status {}",
        if r.robust { "robust" } else { "nominal" },
        r.stats.design_points,
        serde_json::to_value(r.status)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default()
    )?;
    writeln!(w, "{}", r.message)?;
    if let Some(inf) = &r.infeasibility {
        if let Some(v) = inf.vertex {
            writeln!(w, "offending vertex: {v}")?;
        }
    }
    if let Some(v) = &r.vertex_lyapunov {
        writeln!(
            w,
            "Lyapunov certificate     {} (covers {} parameters); common design {}, vertex-dependent best {}, eps {} ({} tried)",
            r.lyapunov.as_str(),
            v.parameters_covered.replace('_', "-"),
            opt(v.common_level, 8),
            opt(v.vertex_level_best, 8),
            opt(v.epsilon, 3),
            v.search.len()
        )?;
    }
    if let (Some(m), Some(_)) = (&r.multi_objective, &r.k) {
        writeln!(w, "H-infinity bound         {}", opt(m.hinf_bound, 8))?;
        writeln!(w, "H2 bound                 {}", opt(m.h2_bound, 8))?;
        if m.hinf_bound_best.is_some() || m.h2_bound_best.is_some() {
            writeln!(
                w,
                "before the back-off      H-infinity {}, H2 {}",
                opt(m.hinf_bound_best, 8),
                opt(m.h2_bound_best, 8)
            )?;
        }
        writeln!(
            w,
            "worst analysed norms     H-infinity {}, H2 {}",
            opt(m.hinf_norm_worst, 8),
            opt(m.h2_norm_worst, 8)
        )?;
        if !m.regions.is_empty() {
            let regions: Vec<String> = m.regions.iter().map(|r| r.to_string()).collect();
            writeln!(
                w,
                "pole regions             {} (worst pole {} at {}, excess {})",
                regions.join(" and "),
                m.region_worst_pole
                    .map(|p| format!("{}{:+}j", real(p[0], 6), p[1]))
                    .unwrap_or_else(|| "-".into()),
                m.region_worst_at.as_deref().unwrap_or("-"),
                opt(m.region_excess, 3)
            )?;
        }
    } else if r.k.is_some() {
        match r.method {
            Method::Hinf => {
                writeln!(w, "gamma (verified bound)   {}", opt(r.gamma, 8))?;
                if r.gamma_certificate.is_some_and(|c| Some(c) != r.gamma) {
                    writeln!(
                        w,
                        "gamma (LMI certificate)  {}",
                        opt(r.gamma_certificate, 8)
                    )?;
                }
                writeln!(w, "gamma_best (verified)    {}", opt(r.gamma_best, 8))?;
                writeln!(w, "gamma_lower (certified)  {}", opt(r.gamma_lower, 8))?;
                if let Some(gap) = r.certified_gap {
                    writeln!(
                        w,
                        "certified gap            {} ({} search{})",
                        real(gap, 3),
                        serde_json::to_value(r.search)
                            .ok()
                            .and_then(|v| v.as_str().map(str::to_string))
                            .unwrap_or_default(),
                        r.gamma_lower_gain_limit
                            .map(|g| format!(
                                "; the bound holds for every ||K||_2 <= {}",
                                real(g, 2)
                            ))
                            .unwrap_or_default()
                    )?;
                }
                if let Some(b) = r.backoff {
                    writeln!(w, "back-off                 {}", real(b, 3))?;
                }
            }
            Method::H2 => writeln!(w, "H2 bound (verified)      {}", opt(r.gamma, 8))?,
        }
    }
    if let Some(v) = &r.verified {
        writeln!(
            w,
            "verification at {} point(s): {}",
            v.points_checked,
            if v.all_stable {
                "all stable"
            } else {
                "NOT all stable"
            }
        )?;
        writeln!(
            w,
            "  max Re(eig)   {}  at {}",
            real(v.max_real_eig, 6),
            v.max_real_eig_at
        )?;
        writeln!(
            w,
            "  H-inf norm    {}  at {}",
            opt(v.hinf_norm, 8),
            v.hinf_norm_at
        )?;
        writeln!(
            w,
            "  H2 norm       {}  at {}",
            opt(v.h2_norm, 8),
            v.h2_norm_at
        )?;
        writeln!(
            w,
            "  ||K||_2 = {}, fastest pole |lambda| = {} at {}, cond(X) = {}, worst LMI eigenvalue {}",
            real(v.gain_norm, 4),
            real(v.fastest_pole, 4),
            v.fastest_pole_at,
            real(v.x_condition, 3),
            real(v.certificate_residual, 3)
        )?;
    }
    if let Some(k) = &r.k {
        writeln!(w, "K (u = -K x) =")?;
        write!(w, "{}", matrix(k, 6, "  "))?;
    }
    if let Some(e) = eigenvalues {
        writeln!(w, "nominal closed-loop eigenvalues: {}", complex_list(e, 5))?;
    }
    let s = &r.stats;
    writeln!(
        w,
        "solver: {} SDP solves, {} iterations, {:.3} s in Clarabel, {:.3} s total; {} active vertices{}",
        s.sdp_solves,
        s.iterations,
        s.solve_seconds,
        s.total_seconds,
        s.active_vertices.len(),
        if s.bisection_steps > 0 { format!("; {} bisection steps", s.bisection_steps) } else { String::new() }
    )?;
    for n in &r.notes {
        writeln!(w, "note: {n}")?;
    }
    if r.status == SynthStatus::NumericalFailure {
        writeln!(w, "no gain is reported: it could not be verified")?;
    }
    if r.status == SynthStatus::TimeLimit {
        writeln!(w, "no gain is reported: the time budget ran out first")?;
    }
    Ok(())
}
