//! The paper-style figures (Figs. 8–12): for each checked channel, the pitch state and each input,
//! the nominal response over the min/max envelope of all completed runs, in display units.

use super::driver::VerifyReport;
use super::names::{Names, Signal};
use crate::report::plot::{Band, Line, LinePlot};

/// A figure and the file stem it should be saved under (`position`, `yaw`, `pitch`, `T1`, …).
#[derive(Debug, Clone)]
pub struct Figure {
    /// File stem without extension: `position`, `yaw`, `pitch`, else the signal's key.
    pub stem: String,
    /// The plot, in the signal's display units.
    pub plot: LinePlot,
}

fn stem(key: &str) -> String {
    match key {
        "x" => "position".into(),
        "psi" => "yaw".into(),
        "phi" => "pitch".into(),
        k => k.to_string(),
    }
}

fn figure(report: &VerifyReport, signal: &Signal, index: usize, nominal: Vec<f64>) -> Figure {
    let env = &report.envelope;
    let (lo, hi) = env.series(index);
    let s = signal.scale;
    let diverged = report.aggregates.diverged;
    let label = if diverged > 0 {
        format!(
            "envelope of {} completed runs ({diverged} diverged, not shown)",
            env.runs
        )
    } else {
        format!("envelope of {} runs", env.runs)
    };
    let unit = if signal.unit.is_empty() {
        String::new()
    } else {
        format!(" [{}]", signal.unit)
    };
    Figure {
        stem: stem(&signal.key),
        plot: LinePlot {
            title: format!(
                "{}: nominal response and envelope over the box",
                signal.title
            ),
            x_label: "time [s]".into(),
            y_label: format!("{}{unit}", signal.title),
            bands: vec![Band {
                label,
                color: "#4a7ebb".into(),
                t: env.times.clone(),
                lo: lo.iter().map(|v| v * s).collect(),
                hi: hi.iter().map(|v| v * s).collect(),
            }],
            lines: vec![Line {
                label: "nominal".into(),
                color: "black".into(),
                points: report
                    .nominal_trajectory
                    .times
                    .iter()
                    .zip(nominal)
                    .map(|(&t, v)| (t, v * s))
                    .collect(),
            }],
        },
    }
}

/// The figures of `report`: checked channels (plus the pitch state), then every input.
pub fn figures(report: &VerifyReport, names: &Names) -> Vec<Figure> {
    let traj = &report.nominal_trajectory;
    let mut states = report.spec.channels.clone();
    if !states.contains(&report.spec.pitch_state) {
        states.push(report.spec.pitch_state);
    }
    let mut out: Vec<Figure> = states
        .iter()
        .map(|&i| figure(report, &names.states[i], i, traj.state_series(i).collect()))
        .collect();
    for (j, signal) in names.inputs.iter().enumerate() {
        out.push(figure(
            report,
            signal,
            traj.n_states + j,
            traj.input_series(j).collect(),
        ));
    }
    out
}
