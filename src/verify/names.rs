//! Names and display units of states and inputs: the TWIP's `[x, ẋ, ψ, ψ̇, φ, φ̇]` and torques
//! `T1, T2` (angles shown in degrees), or `x0 … x{n−1}`, `u0 … u{nu−1}` for a generic plant.

use crate::problem::Problem;
use crate::twip::STATE_NAMES;

/// One signal's names and display scale.
#[derive(Debug, Clone, PartialEq)]
pub struct Signal {
    /// Short name for files and CSV columns (`x`, `psi`, `T1`, `x3`).
    pub key: String,
    /// Human title (`position x`, `pitch φ`).
    pub title: String,
    /// Display unit (`m`, `deg`, `N·m`, or empty).
    pub unit: String,
    /// Multiply by this for display (180/π for TWIP angles).
    pub scale: f64,
}

/// The signals of a problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Names {
    /// One per state, in state order.
    pub states: Vec<Signal>,
    /// One per control input, in input order.
    pub inputs: Vec<Signal>,
    /// Names of the uncertain parameters.
    pub parameters: Vec<String>,
}

fn signal(key: &str, title: &str, unit: &str, scale: f64) -> Signal {
    Signal {
        key: key.into(),
        title: title.into(),
        unit: unit.into(),
        scale,
    }
}

impl Names {
    /// The signals of `problem`: the TWIP's names and units when it has a `[twip]` section, else
    /// `x0 …`, `u0 …` without units.
    pub fn of(problem: &Problem) -> Self {
        let p = &problem.plant.nominal;
        let parameters = problem
            .plant
            .parameters
            .iter()
            .map(|q| q.name.clone())
            .collect();
        if problem.twip.is_some() {
            let deg = 180.0 / std::f64::consts::PI;
            let titles = [
                ("position x", "m", 1.0),
                ("velocity ẋ", "m/s", 1.0),
                ("yaw ψ", "deg", deg),
                ("yaw rate ψ̇", "deg/s", deg),
                ("pitch φ", "deg", deg),
                ("pitch rate φ̇", "deg/s", deg),
            ];
            let states = STATE_NAMES
                .iter()
                .zip(titles)
                .map(|(k, (t, u, s))| signal(k, t, u, s))
                .collect();
            let inputs = vec![
                signal("T1", "right wheel torque T1", "", 1.0),
                signal("T2", "left wheel torque T2", "", 1.0),
            ];
            Names {
                states,
                inputs,
                parameters,
            }
        } else {
            let states = (0..p.n_states())
                .map(|i| signal(&format!("x{i}"), &format!("state x{i}"), "", 1.0))
                .collect();
            let inputs = (0..p.n_inputs())
                .map(|j| signal(&format!("u{j}"), &format!("input u{j}"), "", 1.0))
                .collect();
            Names {
                states,
                inputs,
                parameters,
            }
        }
    }

    /// `psi=+0.05, …` style description of δ.
    pub fn describe_delta(&self, delta: &[f64]) -> String {
        if delta.is_empty() {
            return "δ = 0 (no uncertainty)".into();
        }
        self.parameters
            .iter()
            .zip(delta)
            .map(|(n, d)| format!("{n}={d:+.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    }
}
