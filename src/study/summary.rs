//! `summary.md` of the paper study, rendered to any writer: one side-by-side table with the
//! paper's numbers (each quoted with its source), the reasons where ours differ (each stated
//! with the computed numbers it rests on), then the detail tables (LMI vs Riccati, designs,
//! the robust designs for the paper's specs with a verdict per spec and what they trade, largest
//! box, responses, verification across the box) and the stage times. Every number that
//! is not in a "paper" column comes from the run.

use super::figures::{kind_key, model_key};
use super::paper::{
    BoxVerification, ModelStudy, PaperStudy, Response, RunKind, ROBUST_KEYS, SPEC_KEY,
};
use super::reference::{self, PaperRun};
use super::tables::{worst_peak, worst_pitch_deg, worst_settling};
use crate::report::format::{complex, real};
use crate::synth::Method;
use crate::verify::Model;
use num_complex::Complex64;
use std::io::{self, Write};

fn num(v: Option<f64>, digits: usize) -> String {
    v.map(|x| real(x, digits)).unwrap_or_else(|| "–".into())
}

fn poles(e: &[Complex64]) -> String {
    e.iter()
        .map(|z| complex(*z, 4))
        .collect::<Vec<_>>()
        .join(", ")
}

fn printed(e: &[[f64; 2]]) -> String {
    poles(
        &e.iter()
            .map(|p| Complex64::new(p[0], p[1]))
            .collect::<Vec<_>>(),
    )
}

fn settle_cell(r: &Response, slot: usize) -> String {
    if !r.stable {
        "diverged".into()
    } else if !r.excited[slot] {
        "not excited".into()
    } else {
        r.settling[slot]
            .map(|t| format!("{t:.2}"))
            .unwrap_or_else(|| "never".into())
    }
}

fn settling_triple(r: Option<&Response>) -> String {
    match r {
        None => "–".into(),
        Some(r) => format!(
            "{} / {} / {}",
            settle_cell(r, 0),
            settle_cell(r, 1),
            settle_cell(r, 2)
        ),
    }
}

fn pitch_range(r: Option<&Response>) -> String {
    r.map(|r| format!("{:.3} … {:.3}", r.pitch_min_deg, r.pitch_max_deg))
        .unwrap_or_else(|| "–".into())
}

fn rebound(r: Option<&Response>) -> String {
    num(r.and_then(|r| r.pitch_rebound_deg), 3)
}

fn peak(r: Option<&Response>) -> String {
    r.map(|r| format!("{:.4}", r.peak_torque[0].max(r.peak_torque[1])))
        .unwrap_or_else(|| "–".into())
}

fn paper_settling(p: &PaperRun) -> String {
    if let Some(t) = p.settling.overall {
        return format!("all within {t} (no split given)");
    }
    let f = |v: Option<f64>| v.map(|t| format!("{t}")).unwrap_or_else(|| "–".into());
    format!(
        "{} / {} / {}",
        f(p.settling.position),
        f(p.settling.yaw),
        f(p.settling.pitch)
    )
}

/// `(paper key, our key)` for a method.
fn keys(method: Method) -> (&'static str, &'static str) {
    match method {
        Method::H2 => ("paper_h2", "h2_robust"),
        Method::Hinf => ("paper_hinf", "hinf_robust"),
    }
}

fn gamma_cells(m: &ModelStudy, method: Method) -> (String, String) {
    let (pk, ok) = keys(method);
    let paper = m.paper_gain(pk).map(|g| match method {
        Method::H2 => g.nominal_h2_norm,
        Method::Hinf => g.nominal_hinf_norm,
    });
    let ours = m.design(ok).and_then(|d| d.result.gamma);
    (
        format!("nominal norm {}", num(paper.flatten(), 4)),
        format!("γ = {} (whole box)", num(ours, 4)),
    )
}

fn row(w: &mut dyn Write, cells: &[String]) -> io::Result<()> {
    writeln!(w, "| {} |", cells.join(" | "))
}

fn side_by_side(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    let mut header = vec!["quantity".to_string(), "paper (source)".to_string()];
    for m in &s.models {
        header.push(format!("{}: paper's gain", m.label));
        header.push(format!("{}: our robust design", m.label));
    }
    row(w, &header)?;
    row(w, &vec!["---".to_string(); header.len()])?;
    let per_model = |f: &dyn Fn(&ModelStudy) -> (String, String)| -> Vec<String> {
        s.models
            .iter()
            .flat_map(|m| {
                let (a, b) = f(m);
                [a, b]
            })
            .collect()
    };
    let line = |w: &mut dyn Write, q: &str, paper: String, cells: Vec<String>| {
        let mut all = vec![q.to_string(), paper];
        all.extend(cells);
        row(w, &all)
    };
    line(
        w,
        "open-loop unstable pole",
        format!("{} ({})", reference::OPEN_LOOP_POLE.value, "§5"),
        per_model(&|m| {
            (
                format!("{:.5}", m.open_loop.unstable_pole),
                "(same plant)".into(),
            )
        }),
    )?;
    for method in [Method::H2, Method::Hinf] {
        let (pk, ok) = keys(method);
        let name = match method {
            Method::H2 => "H2",
            Method::Hinf => "H∞",
        };
        let (printed_poles, run) = match method {
            Method::H2 => (reference::H2_CLOSED_LOOP, reference::STABILIZE_H2),
            Method::Hinf => (reference::HINF_CLOSED_LOOP, reference::STABILIZE_HINF),
        };
        line(
            w,
            &format!("**{name}** closed-loop poles (nominal)"),
            format!(
                "{} ({})",
                printed(&printed_poles.value),
                printed_poles.source
            ),
            per_model(&|m| {
                (
                    m.paper_gain(pk)
                        .map(|g| poles(&g.nominal_eigenvalues))
                        .unwrap_or_default(),
                    m.design(ok)
                        .map(|d| poles(&d.nominal_eigenvalues))
                        .unwrap_or_else(|| "–".into()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} closed-loop norm with our weights / γ"),
            "not stated".into(),
            per_model(&|m| gamma_cells(m, method)),
        )?;
        let resp = |m: &ModelStudy, key: &str, kind, model| m.response(key, kind, model).cloned();
        line(
            w,
            &format!("{name} stabilisation from x0: settling x / ψ / φ [s], linear"),
            format!("{} ({})", paper_settling(&run), run.source),
            per_model(&|m| {
                (
                    settling_triple(resp(m, pk, RunKind::Stabilize, Model::Linear).as_ref()),
                    settling_triple(resp(m, ok, RunKind::Stabilize, Model::Linear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} stabilisation: pitch range [deg], linear"),
            format!(
                "{} … {} ({})",
                run.pitch.min_deg, run.pitch.max_deg, run.source
            ),
            per_model(&|m| {
                (
                    pitch_range(resp(m, pk, RunKind::Stabilize, Model::Linear).as_ref()),
                    pitch_range(resp(m, ok, RunKind::Stabilize, Model::Linear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} stabilisation: pitch maximum after the first zero crossing [deg]"),
            format!("{} (the paper's maximum)", run.pitch.max_deg),
            per_model(&|m| {
                (
                    rebound(resp(m, pk, RunKind::Stabilize, Model::Linear).as_ref()),
                    rebound(resp(m, ok, RunKind::Stabilize, Model::Linear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} stabilisation: settling x / ψ / φ [s], nonlinear"),
            "–".into(),
            per_model(&|m| {
                (
                    settling_triple(resp(m, pk, RunKind::Stabilize, Model::Nonlinear).as_ref()),
                    settling_triple(resp(m, ok, RunKind::Stabilize, Model::Nonlinear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} stabilisation: pitch range [deg], nonlinear"),
            "–".into(),
            per_model(&|m| {
                (
                    pitch_range(resp(m, pk, RunKind::Stabilize, Model::Nonlinear).as_ref()),
                    pitch_range(resp(m, ok, RunKind::Stabilize, Model::Nonlinear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} stabilisation: control effort, peak demanded \\|T\\|"),
            "not stated (\"within the allowable range\")".into(),
            per_model(&|m| {
                (
                    peak(resp(m, pk, RunKind::Stabilize, Model::Linear).as_ref()),
                    peak(resp(m, ok, RunKind::Stabilize, Model::Linear).as_ref()),
                )
            }),
        )?;
        let t = reference::TRACK_HINF;
        let step = s.tracking_step;
        let track_paper = |what: &str| match method {
            Method::Hinf => format!("{what} ({})", t.source),
            Method::H2 => "not shown".into(),
        };
        line(
            w,
            &format!("{name} tracking ({step} m step): settling x / ψ / φ [s], linear"),
            track_paper(&paper_settling(&t)),
            per_model(&|m| {
                (
                    settling_triple(resp(m, pk, RunKind::Track, Model::Linear).as_ref()),
                    settling_triple(resp(m, ok, RunKind::Track, Model::Linear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} tracking: pitch range [deg], linear"),
            track_paper(&format!("{} … {}", t.pitch.min_deg, t.pitch.max_deg)),
            per_model(&|m| {
                (
                    pitch_range(resp(m, pk, RunKind::Track, Model::Linear).as_ref()),
                    pitch_range(resp(m, ok, RunKind::Track, Model::Linear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} tracking: pitch range [deg], nonlinear"),
            "–".into(),
            per_model(&|m| {
                (
                    pitch_range(resp(m, pk, RunKind::Track, Model::Nonlinear).as_ref()),
                    pitch_range(resp(m, ok, RunKind::Track, Model::Nonlinear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!("{name} tracking: peak demanded \\|T\\|"),
            "not stated (\"low control effort\")".into(),
            per_model(&|m| {
                (
                    peak(resp(m, pk, RunKind::Track, Model::Linear).as_ref()),
                    peak(resp(m, ok, RunKind::Track, Model::Linear).as_ref()),
                )
            }),
        )?;
        line(
            w,
            &format!(
                "{name}: worst closed-loop max Re λ over the ±{:.0} % box",
                100.0 * reference::ROBUST_BOX.value
            ),
            "robust (size not stated)".into(),
            per_model(&|m| {
                (
                    m.paper_gain(pk)
                        .map(|g| format!("{:+.4}", g.worst_abscissa_comparison_box))
                        .unwrap_or_default(),
                    match m.limit.smallest_infeasible_relative {
                        Some(b) if b <= m.limit.comparison_relative => {
                            "no design exists (see largest box)".into()
                        }
                        _ if m
                            .limit
                            .largest_relative
                            .is_some_and(|l| l >= m.limit.comparison_relative) =>
                        {
                            "–".into()
                        }
                        // No proven verdict inside the compared box (the infeasibility
                        // verdicts need a checked certificate): say so, not a bare dash.
                        _ => "none found; infeasibility not proven (see largest box)".into(),
                    },
                )
            }),
        )?;
    }
    line(
        w,
        "largest box with a robust (common-Lyapunov) design",
        format!("±10 % compared ({})", reference::ROBUST_BOX.source),
        per_model(&|m| {
            (
                "–".into(),
                match (
                    m.limit.largest_relative,
                    m.limit.smallest_not_feasible_relative,
                ) {
                    (Some(a), Some(b)) => {
                        format!("±{:.2} % (not feasible at ±{:.2} %)", 100.0 * a, 100.0 * b)
                    }
                    (Some(a), None) => format!("at least ±{:.2} %", 100.0 * a),
                    (None, Some(b)) => format!("below ±{:.2} %", 100.0 * b),
                    (None, None) => "–".into(),
                },
            )
        }),
    )?;
    if s.models.iter().any(|m| m.vertex_limit.is_some()) {
        line(
            w,
            "largest box with a robust vertex-dependent design (constant parameters)",
            "not stated".into(),
            per_model(&|m| ("–".into(), limit_range(m.vertex_limit.as_ref()))),
        )?;
    }
    Ok(())
}

/// `±a % (not shown feasible at ±b %)` for a box limit, or what is known of it.
fn limit_range(l: Option<&super::paper::BoxLimit>) -> String {
    let Some(l) = l else {
        return "not computed".into();
    };
    match (l.largest_relative, l.smallest_not_feasible_relative) {
        (Some(a), Some(b)) => format!("±{} (not shown feasible at ±{})", pct(a), pct(b)),
        (Some(a), None) => format!("at least ±{}", pct(a)),
        (None, Some(b)) => format!("below ±{}", pct(b)),
        (None, None) => "unknown".into(),
    }
}

fn pct(x: f64) -> String {
    format!("{:.2} %", 100.0 * x)
}

fn why(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    writeln!(w, "## Where and why our numbers differ\n")?;
    for m in &s.models {
        let ol = &m.open_loop;
        writeln!(
            w,
            "- **{} open loop**: unstable pole {:.5} against the paper's {} ({}). {}",
            m.label,
            ol.unstable_pole,
            ol.paper_pole,
            if ol.relative_difference.abs() < 5e-3 {
                format!("agrees to {}", pct(ol.relative_difference.abs()))
            } else {
                format!("differs by {}", pct(ol.relative_difference))
            },
            if m.from_physical {
                "Table 2.1 mapped by eqs. (8)–(10) as printed does not give the paper's poles: the paper's simulations used other numbers than its table (docs/twip_model.md)."
            } else {
                "This model's coefficients were recovered by fitting the paper's printed gains and closed-loop eigenvalues (docs/twip_model.md), rounded to 4–5 digits, so agreement to that level is expected, not a discovery."
            }
        )?;
        for g in &m.paper_gains {
            if let Some(d) = g.paper_eigenvalue_mismatch {
                writeln!(
                    w,
                    "- **{}, {}**: closed-loop poles within {} of the printed ones (largest relative distance, nearest matching){}",
                    m.label,
                    g.label,
                    pct(d),
                    if d < 0.01 { "." } else { "; the model is not the one the paper simulated (see the open loop)." }
                )?;
            }
        }
    }
    let first = s.models.first();
    if let Some(m) = first {
        if let Some(r) = m.response("paper_h2", RunKind::Stabilize, Model::Linear) {
            writeln!(
                w,
                "- **Pitch maxima**: from x0 the pitch starts at 0.573°, so a range over the whole run has its maximum there ({:.3}° for the paper's H2 gain on {}). The paper's maxima (0.35° H2, 0.1° H∞) are below that; they match the largest pitch after the first zero crossing ({}° H2, {}° H∞ here), which is therefore what the paper reports. Both are in the table.",
                r.pitch_max_deg,
                m.label,
                num(r.pitch_rebound_deg, 3),
                num(
                    m.response("paper_hinf", RunKind::Stabilize, Model::Linear)
                        .and_then(|r| r.pitch_rebound_deg),
                    3
                )
            )?;
        }
        if let Some(r) = m.response("paper_hinf", RunKind::Track, Model::Linear) {
            writeln!(
                w,
                "- **Tracking reference**: the paper does not state it. A {} m position step from rest, applied as `u = −K (x − x_ref)`, gives the paper's H∞ gain a pitch range of {:.3} … {:.3}° on {} against the printed −1.073 … 3.955° — a linear response scales with the step, so this fixes the step size. No yaw reference is applied: the paper does not state one, and yaw is decoupled from position and pitch in the linear model, so the paper's 5 s yaw settling cannot be reproduced from what it prints (yaw is \"not excited\" here: its peak stays within the 1e-4 rad floor). The pitch has no reference or initial deviation in this run, so its settling band is 2 % of its own peak.",
                s.tracking_step,
                r.pitch_min_deg,
                r.pitch_max_deg,
                m.label
            )?;
        }
    }
    writeln!(
        w,
        "- **Settling times**: 2 % band of the initial deviation (stabilisation) or of the step (tracking), floor 1e-4 in state units, the time of the last exit from the band. The paper does not define its criterion; where ours differ by a fraction of a second, the criterion is the likely reason."
    )?;
    writeln!(
        w,
        "- **Our designs are not the paper's**: the paper tuned Q_f, N_f, R_f \"by trial and error\" and does not print them; we use the weights `z = [diag(10, 1, 3.16, 1, 10, 1) x; u]` with the disturbance on the ẋ and φ̇ rows (docs/twip_model.md), and our robust designs hold over every vertex of the box with one Lyapunov matrix. Different weights give different poles, settling times and efforts; the comparison is of what each design achieves, not of equal designs."
    )?;
    for m in &s.models {
        if let Some(d) = m.design(ROBUST_KEYS[1]) {
            if let (Some(b), Some(v)) = (d.result.backoff, &d.result.verified) {
                writeln!(
                    w,
                    "- **{} robust H∞ (LMI), the design simulated**: γ = {} at a back-off of {:.1} % above the best verified level {} (‖K‖₂ = {}). Near the optimum the gains grow without bound (the synthesis default back-off is 1 %), so the study trades a few per cent of γ for a moderate gain.",
                    m.label,
                    num(d.result.gamma, 5),
                    100.0 * b,
                    num(d.result.gamma_best, 5),
                    real(v.gain_norm, 4)
                )?;
            }
        }
    }
    for m in &s.models {
        if let Some(d) = m.design("hinf_nominal") {
            if let Some(v) = &d.result.verified {
                writeln!(
                    w,
                    "- **{} nominal H∞ (LMI)**: γ = {} with ‖K‖₂ = {}: near γ* the optimal gains grow without bound (the TWIP problem is singular), so the nominal optimum is not a practical controller; it is reported for the LMI-vs-Riccati check, and only the robust designs are simulated.",
                    m.label,
                    num(d.result.gamma, 5),
                    real(v.gain_norm, 4)
                )?;
            }
        }
    }
    for m in &s.models {
        let l = &m.limit;
        let paper10: Vec<String> = m
            .paper_gains
            .iter()
            .map(|g| format!("{} {:+.3}", g.label, g.worst_abscissa_comparison_box))
            .collect();
        writeln!(
            w,
            "- **{} robustness**: the largest box with a common-Lyapunov state feedback is {} (bisection on the box scale to relative {:.0e}, H2 probes; a numerical failure near the limit counts as not feasible). The ±{:.0} % box the paper's robustness is compared against {}; the paper's own gains are {} (worst max Re λ over its vertices: {}).",
            m.label,
            match (l.largest_relative, l.smallest_not_feasible_relative) {
                (Some(a), Some(b)) => format!("±{} (not shown feasible at ±{})", pct(a), pct(b)),
                (Some(a), None) => format!("at least ±{}", pct(a)),
                (None, Some(b)) => format!("below ±{}", pct(b)),
                (None, None) => "unknown".into(),
            },
            l.limit_rtol,
            100.0 * l.comparison_relative,
            match l.smallest_infeasible_relative {
                Some(b) if b <= l.comparison_relative => format!(
                    "admits none (it contains the ±{} box, proven not quadratically stabilisable by a checked dual certificate: see the verdict rules in docs/contracts.md)",
                    pct(b)
                ),
                _ => "was not shown infeasible".into(),
            },
            if m.paper_gains.iter().all(|g| g.worst_abscissa_comparison_box > 0.0) {
                "unstable somewhere in it"
            } else if m.paper_gains.iter().any(|g| g.worst_abscissa_comparison_box > 0.0) {
                "not all stable in it"
            } else {
                "stable at all its vertices"
            },
            paper10.join(", ")
        )?;
        if let Some(v) = &m.vertex_limit {
            writeln!(
                w,
                "- **{} robustness, vertex-dependent Lyapunov matrices**: with one Lyapunov matrix per vertex and a common slack (`--lyapunov vertex`: the certificate holds for constant parameters only), the largest box with a verified H2 design is {} (bisection from the common limit up, same rules; {} probes). Past it the stabilisability margin SDPs find no certificate or the H2 design fails numerically: the search over the scalar ε is not convex, so this is the largest box *shown* feasible, not a proven limit.",
                m.label,
                limit_range(Some(v)),
                v.sweep.limit.probes.len()
            )?;
        }
    }
    writeln!(
        w,
        "- **Torque limit**: {}. Peak demands above it are reported as spec violations in the verification, not clipped (the runs are unsaturated).",
        reference::TORQUE_LIMIT
    )?;
    writeln!(w)
}

fn riccati(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    writeln!(w, "## LMI against Riccati (nominal plant)\n")?;
    writeln!(w, "| model | method | LMI bound (verified) | LMI best γ | Riccati γ | Riccati γ* / H2 optimum | relative difference of the bounds | ‖K‖₂ LMI | ‖K‖₂ Riccati |")?;
    writeln!(w, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |")?;
    for m in &s.models {
        for c in &m.comparisons {
            let lmi = c.lmi.as_ref();
            let ric = c.riccati.as_ref();
            let knorm = |k: Option<&nalgebra::DMatrix<f64>>| {
                k.map(|k| real(k.clone().svd(false, false).singular_values.max(), 4))
                    .unwrap_or_else(|| "–".into())
            };
            writeln!(
                w,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                m.label,
                match c.method {
                    Method::H2 => "H2",
                    Method::Hinf => "H∞",
                },
                num(lmi.and_then(|r| r.gamma), 7),
                num(lmi.and_then(|r| r.gamma_best), 7),
                num(ric.map(|r| r.gamma), 7),
                num(ric.and_then(|r| r.gamma_star.or(r.h2_optimum)), 7),
                num(c.gamma_relative_difference, 3),
                knorm(lmi.and_then(|r| r.k.as_ref())),
                knorm(ric.map(|r| &r.k)),
            )?;
        }
    }
    writeln!(w, "\nH2: the LMI bound must equal the LQR optimum. H∞: the LMI gain sits at a back-off above its best γ (kept moderate in size), the Riccati central gain at its own back-off above γ*; sub-optimal H∞ gains are not unique, so γ is compared, not the entries.\n")
}

fn designs(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    writeln!(w, "## Our designs\n")?;
    writeln!(w, "| model | design | status | γ (verified bound) | worst H∞ norm | worst H2 norm | worst max Re λ | ‖K‖₂ | time [s] |")?;
    writeln!(w, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |")?;
    for m in &s.models {
        for d in &m.designs {
            let v = d.result.verified.as_ref();
            writeln!(
                w,
                "| {} | {} | {:?} | {} | {} | {} | {} | {} | {:.2} |",
                m.label,
                d.label,
                d.result.status,
                num(d.result.gamma, 6),
                num(v.and_then(|v| v.hinf_norm), 6),
                num(v.and_then(|v| v.h2_norm), 6),
                num(v.map(|v| v.max_real_eig), 4),
                num(v.map(|v| v.gain_norm), 4),
                d.seconds
            )?;
        }
    }
    writeln!(w, "\nRobust: γ bounds the norm at every point of the box (one Lyapunov matrix for all 256 vertices), so it is never below the nominal γ. Gains are in `gains/` (`u = −K x`).\n")?;
    for m in &s.models {
        for d in &m.designs {
            for n in &d.result.notes {
                writeln!(w, "- {}, {}: {n}", m.label, d.label)?;
            }
        }
    }
    writeln!(w)
}

/// One spec's verdict over the box: `pass`, or `fail` with the violation counts of its keys
/// (a run can miss several channels, so the counts of different keys may overlap).
fn spec_verdict(v: &BoxVerification, kinds: &[&str]) -> String {
    let hits: Vec<String> = v
        .aggregates
        .violations
        .iter()
        .filter(|(k, _)| kinds.iter().any(|kind| k.split('(').next() == Some(*kind)))
        .map(|(k, n)| format!("{k}: {n}"))
        .collect();
    if hits.is_empty() && v.aggregates.diverged == 0 {
        "pass".into()
    } else if hits.is_empty() {
        format!("fail ({} diverged)", v.aggregates.diverged)
    } else {
        format!("**fail** ({})", hits.join(", "))
    }
}

/// The robust designs for the paper's specs: set-up, norms, and the verification against each
/// spec over the box, with an honest verdict.
fn spec_designs(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    if s.models.iter().all(|m| m.spec_design.is_none()) {
        return Ok(());
    }
    writeln!(
        w,
        "## A robust design for the paper's specs
"
    )?;
    writeln!(w, "The paper's specs from its x0 (every channel settled into 2 % within 5 s, \\|φ\\| ≤ 1°, demanded \\|T\\| ≤ the torque limit {}), asked of one gain at every vertex and every seeded sample of the shipped box. Each model's design uses its own problem file (same coefficients and box as the model's, checked), whose comments say how the weights and regions were chosen; it is synthesised robustly over every vertex (one Lyapunov matrix) and verified by simulation like the other designs.\n", s.torque_limit)?;
    writeln!(w, "| model | file | method | q (C1) / r (D12) / B1 rows | regions | bound (whole box) | ‖K‖₂ | nominal poles | worst max Re λ (vertices) |")?;
    writeln!(w, "| --- | --- | --- | --- | --- | --- | --- | --- | --- |")?;
    for m in &s.models {
        let (Some(setup), Some(d)) = (&m.spec_design, m.design(SPEC_KEY)) else {
            continue;
        };
        let v = d.result.verified.as_ref();
        let list = |x: &[f64]| {
            x.iter()
                .map(|v| format!("{v}"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        writeln!(
            w,
            "| {} | `{}` | {:?} robust ({:?}) | [{}] / [{}] / {} | {} | {} | {} | {} | {} |",
            m.label,
            setup.file.as_deref().unwrap_or(&setup.problem),
            setup.method,
            d.result.status,
            list(&setup.q),
            list(&setup.r),
            setup.disturbance.join(", "),
            if setup.regions.is_empty() {
                "none".into()
            } else {
                setup.regions.join(" ∩ ")
            },
            num(d.result.gamma, 4),
            num(v.map(|v| v.gain_norm), 4),
            poles(&d.nominal_eigenvalues),
            num(v.map(|v| v.max_real_eig), 4),
        )?;
    }
    writeln!(w)?;
    writeln!(w, "| model | dynamics | runs | passed | worst \\|φ\\| [deg] | worst settling x / ψ / φ [s] | worst peak \\|T1\\|, \\|T2\\| | \\|φ\\| ≤ 1° | settling ≤ 5 s | \\|T\\| ≤ limit |")?;
    writeln!(
        w,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    )?;
    let mut verdicts = Vec::new();
    for m in &s.models {
        for model in [Model::Linear, Model::Nonlinear] {
            let Some(v) = m.verification(SPEC_KEY, model) else {
                continue;
            };
            let st = |i| match worst_settling(v, i) {
                None => "–".to_string(),
                Some(None) => "never".into(),
                Some(Some(t)) => format!("{t:.2}"),
            };
            let phi = worst_abs_pitch_deg(v);
            let a = &v.aggregates;
            writeln!(
                w,
                "| {} | {} | {} | {} | {} | {} / {} / {} | {}, {} | {} | {} | {} |",
                m.label,
                model_key(model),
                a.runs,
                a.passed,
                num(phi, 3),
                st(0),
                st(2),
                st(4),
                num(worst_peak(v, 0), 3),
                num(worst_peak(v, 1), 3),
                spec_verdict(v, &["pitch_exceeded"]),
                spec_verdict(v, &["settled_late", "never_settled"]),
                spec_verdict(v, &["torque_exceeded"]),
            )?;
            verdicts.push((m.label.clone(), model, a.passed == a.runs, v));
        }
    }
    writeln!(w)?;
    for (label, model, pass, v) in verdicts {
        let a = &v.aggregates;
        if pass {
            writeln!(
                w,
                "- {label}, {}: the design meets the paper's specs at all {} runs.",
                model_key(model),
                a.runs
            )?;
        } else {
            let missed: Vec<&str> = [
                ("|φ| ≤ 1°", &["pitch_exceeded"][..]),
                (
                    "settling within 5 s",
                    &["settled_late", "never_settled"][..],
                ),
                ("the torque limit", &["torque_exceeded"][..]),
            ]
            .into_iter()
            .filter(|(_, kinds)| spec_verdict(v, kinds) != "pass")
            .map(|(name, _)| name)
            .collect();
            writeln!(w, "- {label}, {}: **not met** — {} of {} runs pass; missed: {} (the closest design found; the worst figures are in the table above).", model_key(model), a.passed, a.runs, missed.join(", "))?;
        }
    }
    writeln!(w)?;
    writeln!(w, "What the spec design trades, against the study's other robust designs (the same box, linear dynamics; the robust H∞ gain at the study's back-off):\n")?;
    writeln!(w, "| model | design | runs passed | worst \\|φ\\| [deg] | worst settling x / ψ / φ [s] | worst peak \\|T\\| | ‖K‖₂ | worst max Re λ (vertices) |")?;
    writeln!(w, "| --- | --- | --- | --- | --- | --- | --- | --- |")?;
    for m in &s.models {
        if m.spec_design.is_none() {
            continue;
        }
        for key in ROBUST_KEYS.into_iter().chain([SPEC_KEY]) {
            let (Some(d), Some(v)) = (m.design(key), m.verification(key, Model::Linear)) else {
                continue;
            };
            let st = |i| match worst_settling(v, i) {
                None => "–".to_string(),
                Some(None) => "never".into(),
                Some(Some(t)) => format!("{t:.2}"),
            };
            let peak = match (worst_peak(v, 0), worst_peak(v, 1)) {
                (Some(a), Some(b)) => Some(a.max(b)),
                _ => None,
            };
            let checked = d.result.verified.as_ref();
            writeln!(
                w,
                "| {} | {} | {} of {} | {} | {} / {} / {} | {} | {} | {} |",
                m.label,
                d.label,
                v.aggregates.passed,
                v.aggregates.runs,
                num(worst_abs_pitch_deg(v), 3),
                st(0),
                st(2),
                st(4),
                num(peak, 3),
                num(checked.map(|c| c.gain_norm), 4),
                num(checked.map(|c| c.max_real_eig), 4),
            )?;
        }
    }
    writeln!(w)
}

/// The largest `|φ|` of any run over the box, degrees.
fn worst_abs_pitch_deg(v: &BoxVerification) -> Option<f64> {
    match worst_pitch_deg(v) {
        (Some(a), Some(b)) => Some(a.abs().max(b.abs())),
        _ => None,
    }
}

fn responses(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    writeln!(w, "## All responses at the nominal point\n")?;
    writeln!(w, "Stabilisation from x0 = [0.1 m, 0, 2.865°, 0, 0.573°, 0]; tracking: {} m position step from rest. Settling: position / yaw / pitch in s.\n", s.tracking_step)?;
    writeln!(w, "| model | gain | run | dynamics | settling x / ψ / φ [s] | pitch [deg] | pitch after first crossing [deg] | peak \\|T1\\|, \\|T2\\| |")?;
    writeln!(w, "| --- | --- | --- | --- | --- | --- | --- | --- |")?;
    for m in &s.models {
        for r in &m.responses {
            let label = m
                .simulated
                .iter()
                .find(|(k, _)| *k == r.gain)
                .map(|(_, l)| l.as_str())
                .unwrap_or(&r.gain);
            writeln!(
                w,
                "| {} | {} | {} | {} | {} | {} | {} | {:.4}, {:.4} |",
                m.label,
                label,
                kind_key(r.kind),
                model_key(r.model),
                settling_triple(Some(r)),
                pitch_range(Some(r)),
                rebound(Some(r)),
                r.peak_torque[0],
                r.peak_torque[1]
            )?;
        }
    }
    writeln!(w)
}

fn verification(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    writeln!(w, "## Verification across the box\n")?;
    if let Some(v) = s.models.first().and_then(|m| m.verification.first()) {
        writeln!(w, "Each gain at the nominal point, every vertex and {} seeded samples (seed {}) of each model's shipped box, from the paper's x0, unsaturated. Spec (the paper's, docs/twip_model.md): x, ψ, φ settle into 2 % within {} s, \\|φ\\| ≤ {}°, demanded \\|T\\| ≤ {} (our assumption).\n", s.verify_samples, s.seed, v.spec.settle_time, v.spec.pitch_limit_deg, v.spec.torque_limit)?;
    }
    writeln!(w, "| model | gain | dynamics | runs | passed | failed | diverged | worst settling x / ψ / φ [s] | worst pitch [deg] | worst peak \\|T1\\|, \\|T2\\| | violations |")?;
    writeln!(
        w,
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
    )?;
    for m in &s.models {
        for v in &m.verification {
            let label = m
                .simulated
                .iter()
                .find(|(k, _)| *k == v.gain)
                .map(|(_, l)| l.as_str())
                .unwrap_or(&v.gain);
            let a = &v.aggregates;
            let st = |i| match worst_settling(v, i) {
                None => "–".to_string(),
                Some(None) => "never".into(),
                Some(Some(t)) => format!("{t:.2}"),
            };
            let (pmin, pmax) = worst_pitch_deg(v);
            let viol: Vec<String> = a
                .violations
                .iter()
                .map(|(k, n)| format!("{k}: {n}"))
                .collect();
            writeln!(
                w,
                "| {} | {} | {} | {} | {} | {} | {} | {} / {} / {} | {} … {} | {}, {} | {} |",
                m.label,
                label,
                model_key(v.model),
                a.runs,
                a.passed,
                a.failed,
                a.diverged,
                st(0),
                st(2),
                st(4),
                num(pmin, 3),
                num(pmax, 3),
                num(worst_peak(v, 0), 3),
                num(worst_peak(v, 1), 3),
                if viol.is_empty() {
                    "none".into()
                } else {
                    viol.join(", ")
                }
            )?;
        }
    }
    writeln!(w)
}

fn limit(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    writeln!(w, "## Largest box\n")?;
    writeln!(w, "| model | Lyapunov | shipped box | largest feasible scale | largest box | smallest scale not feasible | probes | time [s] |")?;
    writeln!(w, "| --- | --- | --- | --- | --- | --- | --- | --- |")?;
    let rows = s.models.iter().flat_map(|m| {
        std::iter::once((m, "common", &m.limit))
            .chain(m.vertex_limit.iter().map(move |v| (m, "vertex", v)))
    });
    for (m, kind, l) in rows {
        writeln!(
            w,
            "| {} | {kind} | ±{} | {} | {} | {} | {} | {:.1} |",
            m.label,
            pct(l.base_relative),
            num(l.largest_scale, 4),
            l.largest_relative
                .map(|a| format!("±{}", pct(a)))
                .unwrap_or_else(|| "–".into()),
            num(l.sweep.limit.smallest_not_feasible, 4),
            l.sweep.limit.probes.len(),
            l.seconds
        )?;
    }
    writeln!(w)?;
    for m in &s.models {
        for warning in &m.limit.sweep.warnings {
            writeln!(w, "- {}: {warning}", m.label)?;
        }
        for warning in m.vertex_limit.iter().flat_map(|v| &v.sweep.warnings) {
            writeln!(w, "- {} (vertex-dependent): {warning}", m.label)?;
        }
    }
    writeln!(w)
}

fn verdict_cell(g: &super::paper::GainWorstCase) -> String {
    use crate::analysis::{ParameterVariation, Verdict};
    let wc = &g.shipped_box;
    match (wc.verdict, wc.parameter_variation) {
        (Verdict::RobustlyStable, Some(ParameterVariation::TimeVarying)) => {
            "robustly stable (common P: time-varying too)".into()
        }
        (Verdict::RobustlyStable, _) => "robustly stable (constant parameters)".into(),
        (Verdict::NotRobustlyStable, _) => "**not robustly stable**".into(),
        (Verdict::Undecided, _) => "undecided (gap)".into(),
    }
}

fn worst_case(w: &mut dyn Write, s: &PaperStudy) -> io::Result<()> {
    writeln!(
        w,
        "## Worst case over the whole box, not only its vertices
"
    )?;
    writeln!(w, "For every gain: the worst closed-loop spectral abscissa and H∞ norm over the shipped box — lower bound from a seeded multi-start search over the box (vertices, centre, faces, Halton points, local ascent), the abscissa's upper bound certified by a common Lyapunov matrix at all 256 vertices (checked in rounding-aware arithmetic; the H∞ norm has its search lower bound only here, `lmisyn analyze --worst-case` certifies an upper bound) — and the largest box the gain really covers: the largest scale of the box a common Lyapunov matrix certifies (bisection to 1e-2; covers time-varying parameters too) against the smallest box in which the search found a destabilising δ (cut at the exact stability crossing on the segment from δ = 0), searched up to ±{}. The vertex-dependent certificate (`lmisyn analyze --worst-case`) can only move the certified end up; it is left out here because each of its SDPs takes about 15 s on 256 vertices.\n", pct(super::paper::WORST_CASE_MAX_RELATIVE))?;
    writeln!(w, "| model | gain | verdict on the shipped box | worst max Re λ: vertices / search / certified | worst H∞ (search) | covered (certified) | destabilising δ found at | time [s] |")?;
    writeln!(w, "| --- | --- | --- | --- | --- | --- | --- | --- |")?;
    for m in &s.models {
        for g in &m.worst_case {
            let a = &g.shipped_box.spectral_abscissa;
            let h = g.shipped_box.hinf_norm.as_ref();
            let hinf_lower = h.map_or("–".into(), |h| match h.lower.value() {
                Some(v) => real(v, 5),
                None => "∞".into(),
            });
            let box_cell = |v: Option<f64>| v.map_or("–".into(), |x| format!("±{}", pct(x)));
            writeln!(
                w,
                "| {} | {} | {} | {} / {} / {} | {} | {} | {} | {:.1} |",
                m.label,
                g.label,
                verdict_cell(g),
                real(a.vertex_max, 5),
                real(a.lower, 5),
                num(a.upper, 5),
                hinf_lower,
                box_cell(g.certified_relative),
                g.unstable_relative.map_or(
                    format!("none up to ±{}", pct(super::paper::WORST_CASE_MAX_RELATIVE)),
                    |x| format!("±{}", pct(x))
                ),
                g.shipped_box.stats.seconds + g.covered.stats.seconds
            )?;
        }
    }
    writeln!(w)
}

/// Writes `summary.md`; `figures` are the file names of the figures written beside it.
pub fn write_summary(w: &mut dyn Write, s: &PaperStudy, figures: &[String]) -> io::Result<()> {
    writeln!(
        w,
        "# The paper study: Ali & Shareef (2018) against lmisyn\n"
    )?;
    writeln!(w, "Written by `lmisyn paper` (whole run {:.1} s). Every number in this file comes from the run, except those in the \"paper\" column, which are quoted from the seed paper with their section and figure.\n", s.seconds)?;
    for m in &s.models {
        writeln!(
            w,
            "- **{}**: `{}`, shipped box ±{} on the eight coefficients (256 vertices).",
            m.label,
            m.file.as_deref().unwrap_or(&m.problem),
            pct(m.limit.base_relative)
        )?;
    }
    writeln!(w, "\n## Side by side\n")?;
    side_by_side(w, s)?;
    writeln!(w)?;
    why(w, s)?;
    riccati(w, s)?;
    designs(w, s)?;
    spec_designs(w, s)?;
    limit(w, s)?;
    worst_case(w, s)?;
    responses(w, s)?;
    verification(w, s)?;
    writeln!(w, "## Files\n")?;
    writeln!(w, "`study.json` (everything above), `metrics.csv` (one row per response), `verification.csv` (one row per gain and dynamics across the box), `gains/K_<model>_<design>.csv`, and the figures:\n")?;
    for f in figures {
        writeln!(w, "- [`{f}`]({f})")?;
    }
    writeln!(w, "\n## Stage times\n")?;
    writeln!(w, "| model | stage | time [s] |")?;
    writeln!(w, "| --- | --- | --- |")?;
    for m in &s.models {
        for (stage, t) in &m.stage_seconds {
            writeln!(w, "| {} | {stage} | {t:.2} |", m.label)?;
        }
    }
    Ok(())
}
