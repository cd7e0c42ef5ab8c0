//! The study's figures (SVG through [`crate::report::plot`]):
//!
//! - `stabilise_<model>_<linear|nonlinear>_<signal>.svg` and `track_…`: every simulated gain's
//!   response at the nominal point (paper H2, paper H∞, our robust H2 and H∞), signals
//!   `position`, `yaw`, `pitch` (degrees) and `T1`; the tracking position plot also shows the
//!   reference;
//! - `envelope_<model>_<gain>_<linear|nonlinear>_<signal>.svg`: the verification's nominal
//!   response over the min/max envelope of every run across the box (pitch and position of the
//!   robust designs).

use super::paper::{ModelStudy, PaperStudy, RunKind, ROBUST_KEYS, SPEC_KEY};
use crate::report::plot::{Line, LinePlot};
use crate::verify::plots::Figure;
use crate::verify::Model;

/// `(stem, title, state or input index, is_input, display scale)`.
const SIGNALS: [(&str, &str, usize, bool, f64); 4] = [
    ("position", "position x [m]", 0, false, 1.0),
    ("yaw", "yaw ψ [deg]", 2, false, 180.0 / std::f64::consts::PI),
    (
        "pitch",
        "pitch φ [deg]",
        4,
        false,
        180.0 / std::f64::consts::PI,
    ),
    ("T1", "right wheel torque T1 (demanded)", 0, true, 1.0),
];

/// Colour of a gain's line.
pub fn color(gain: &str) -> &'static str {
    match gain {
        "paper_h2" => "#e69f00",
        "paper_hinf" => "#d55e00",
        "h2_robust" => "#56b4e9",
        "hinf_robust" => "#0072b2",
        "spec_robust" => "#009e73",
        _ => "#555555",
    }
}

/// The file-name key of a response kind, `stabilise` or `track` (also the `run` column of
/// `metrics.csv`).
pub fn kind_key(kind: RunKind) -> &'static str {
    match kind {
        RunKind::Stabilize => "stabilise",
        RunKind::Track => "track",
    }
}

/// The file-name key of a model, `linear` or `nonlinear` (also the `dynamics` column of the
/// tables).
pub fn model_key(model: Model) -> &'static str {
    match model {
        Model::Linear => "linear",
        Model::Nonlinear => "nonlinear",
    }
}

fn response_figures(m: &ModelStudy, kind: RunKind, model: Model, step: f64) -> Vec<Figure> {
    SIGNALS
        .iter()
        .map(|&(stem, title, index, is_input, scale)| {
            let mut lines: Vec<Line> = m
                .simulated
                .iter()
                .filter_map(|(gain, label)| {
                    let r = m.response(gain, kind, model)?;
                    let t = &r.trajectory;
                    let values: Vec<f64> = if is_input {
                        t.demand_series(index).collect()
                    } else {
                        t.state_series(index).collect()
                    };
                    Some(Line {
                        label: label.clone(),
                        color: color(gain).into(),
                        points: t
                            .times
                            .iter()
                            .zip(values)
                            .map(|(&t, v)| (t, v * scale))
                            .collect(),
                    })
                })
                .collect();
            if kind == RunKind::Track && stem == "position" {
                let horizon = lines
                    .iter()
                    .flat_map(|l| l.points.last())
                    .map(|p| p.0)
                    .fold(0.0, f64::max);
                lines.push(Line {
                    label: format!("reference ({step} m step)"),
                    color: "black".into(),
                    points: vec![(0.0, step), (horizon, step)],
                });
            }
            let what = match kind {
                RunKind::Stabilize => "stabilisation from the paper's x0",
                RunKind::Track => "position tracking",
            };
            Figure {
                stem: format!("{}_{}_{}_{stem}", kind_key(kind), m.key, model_key(model)),
                plot: LinePlot {
                    title: format!("{}: {what}, {} model", m.label, model_key(model)),
                    x_label: "time [s]".into(),
                    y_label: title.into(),
                    bands: Vec::new(),
                    lines,
                },
            }
        })
        .collect()
}

/// Every figure of the study, in a stable order.
pub fn study_figures(study: &PaperStudy) -> Vec<Figure> {
    let mut out = Vec::new();
    for m in &study.models {
        for kind in [RunKind::Stabilize, RunKind::Track] {
            for model in [Model::Linear, Model::Nonlinear] {
                out.extend(response_figures(m, kind, model, study.tracking_step));
            }
        }
        for gain in ROBUST_KEYS.into_iter().chain([SPEC_KEY]) {
            for model in [Model::Linear, Model::Nonlinear] {
                let Some(v) = m.verification(gain, model) else {
                    continue;
                };
                let label = m
                    .simulated
                    .iter()
                    .find(|(k, _)| k == gain)
                    .map(|(_, l)| l.as_str())
                    .unwrap_or(gain);
                for f in v
                    .figures
                    .iter()
                    .filter(|f| f.stem == "pitch" || f.stem == "position")
                {
                    let mut plot = f.plot.clone();
                    plot.title = format!(
                        "{label} across the {} box ({}): {}",
                        m.label,
                        model_key(model),
                        f.stem
                    );
                    out.push(Figure {
                        stem: format!("envelope_{}_{gain}_{}_{}", m.key, model_key(model), f.stem),
                        plot,
                    });
                }
            }
        }
    }
    out
}
