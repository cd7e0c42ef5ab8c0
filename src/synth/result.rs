//! The result of a synthesis run (JSON keys per docs/contracts.md#synth: `status`, `gamma`, `gamma_lower`, `K`,
//! `verified` with `max_real_eig`, `hinf_norm` / `h2_norm`).

use super::options::{GammaSearch, Lyapunov, Method, VertexStrategy};
use crate::linalg::rows::serialize_optional_rows;
use crate::lmi::SolveStatus;
use nalgebra::DMatrix;
use serde::Serialize;
use std::collections::BTreeMap;

/// The verdict of a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SynthStatus {
    /// A verified gain, and γ (H∞) found to the requested tolerance / the H2 SDP solved exactly.
    Optimal,
    /// A verified gain, but optimality is not established to the tolerance (solver trouble).
    Feasible,
    /// No controller at the asked level exists (with the reason).
    Infeasible,
    /// The solver could not produce a certificate that survives verification.
    NumericalFailure,
    /// The time budget ([`super::SynthOptions::deadline`]) ran out before a verified gain was
    /// found: nothing is claimed about the problem.
    TimeLimit,
}

impl SynthStatus {
    /// The status as the JSON writes it (`optimal`, `feasible`, `infeasible`,
    /// `numerical_failure`, `time_limit`).
    pub fn as_str(self) -> &'static str {
        match self {
            SynthStatus::Optimal => "optimal",
            SynthStatus::Feasible => "feasible",
            SynthStatus::Infeasible => "infeasible",
            SynthStatus::NumericalFailure => "numerical_failure",
            SynthStatus::TimeLimit => "time_limit",
        }
    }
}

impl std::fmt::Display for SynthStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The a-posteriori verification of the returned gain with the analysis code at every design
/// point (and the nominal point).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Verification {
    /// Points analysed: the nominal point plus every vertex for a robust design.
    pub points_checked: u64,
    /// Every point's closed loop `A − B2 K` is Hurwitz.
    pub all_stable: bool,
    /// Largest closed-loop real part over the points.
    pub max_real_eig: f64,
    /// The point where it occurs (`nominal` or `vertex i`).
    pub max_real_eig_at: String,
    /// Worst closed-loop H∞ norm over the points (`null` if infinite anywhere).
    pub hinf_norm: Option<f64>,
    /// The point where it occurs.
    pub hinf_norm_at: String,
    /// Worst closed-loop H2 norm over the points (`null` if infinite anywhere, e.g. D11 ≠ 0).
    pub h2_norm: Option<f64>,
    /// The point where it occurs.
    pub h2_norm_at: String,
    /// Worst eigenvalue of the certificate's LMIs over every vertex (negative: the LMIs hold).
    pub certificate_residual: f64,
    /// Spectral norm ‖K‖₂ of the gain.
    pub gain_norm: f64,
    /// Condition number of the Lyapunov certificate X.
    pub x_condition: f64,
    /// The largest closed-loop pole modulus `max |λ|` over the points (rad/s): how fast an
    /// actuator must be to follow the loop.
    pub fastest_pole: f64,
    /// The point where it occurs.
    pub fastest_pole_at: String,
}

/// Work done by the solver.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct SolverStats {
    /// SDPs handed to Clarabel.
    pub sdp_solves: usize,
    /// Interior-point iterations over all of them.
    pub iterations: u64,
    /// Wall-clock seconds inside Clarabel.
    pub solve_seconds: f64,
    /// Wall-clock seconds of the whole synthesis (checks and verification included).
    pub total_seconds: f64,
    /// Vertex indices that the final certificate's SDP carried (active-vertex strategy).
    pub active_vertices: Vec<u64>,
    /// Points the design covers: 1 nominal, or the 2^k vertices.
    pub design_points: u64,
    /// How often each solver status occurred.
    pub statuses: BTreeMap<String, usize>,
    /// Levels of γ tried by the search.
    pub bisection_steps: usize,
    /// SDPs that the time budget ([`super::SynthOptions::deadline`]) cut short (Clarabel stopped
    /// at the time left) or prevented (the deadline had passed); 0 when it never bound.
    pub deadline_hits: usize,
    /// Bisection levels whose solution missed the LMIs by the solver's tolerance and was
    /// blended with the best certificate into a verified one at a level in between.
    pub blended_levels: usize,
}

impl SolverStats {
    /// Counts one finished SDP solve.
    pub fn record(&mut self, status: SolveStatus, iterations: u32, seconds: f64) {
        self.sdp_solves += 1;
        self.iterations += iterations as u64;
        self.solve_seconds += seconds;
        let key = serde_json::to_value(status)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_else(|| format!("{status:?}"));
        *self.statuses.entry(key).or_default() += 1;
    }
}

/// Why no controller was returned, when the problem is infeasible.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Infeasibility {
    /// Why, in words (an uncontrollable unstable mode, no common Lyapunov matrix, ...).
    pub reason: String,
    /// The offending vertex, when one is to blame.
    pub vertex: Option<u64>,
    /// That vertex's parameter values δ (one per uncertain parameter).
    pub delta: Option<Vec<f64>>,
}

/// Everything a synthesis run returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SynthResult {
    /// The verdict.
    pub status: SynthStatus,
    /// H2 or H∞.
    pub method: Method,
    /// Designed over every vertex of the box (false: the nominal plant only).
    pub robust: bool,
    /// The γ search that ran (H∞).
    pub search: GammaSearch,
    /// How the vertices entered the SDPs.
    pub vertex_strategy: VertexStrategy,
    /// H∞: the verified bound on ‖T_zw‖∞ achieved by the returned gain over the whole box;
    /// H2: the verified bound on ‖T_zw‖₂. `null` without a gain.
    pub gamma: Option<f64>,
    /// A certified lower bound on the optimum over the LMIs (without strictness margins): H∞,
    /// the repaired dual of an SDP (`src/synth/dual_bound.rs`), valid for every gain with
    /// `‖K‖₂ ≤ gamma_lower_gain_limit`; nominal H2, the LQR LMI's. `null` when none was certified.
    pub gamma_lower: Option<f64>,
    /// H∞: the largest ‖K‖₂ for which `gamma_lower` is proven (the rounding left in the repaired
    /// dual; typically 1e8 or more).
    pub gamma_lower_gain_limit: Option<f64>,
    /// `gamma_best / gamma_lower − 1`: the certified relative gap of the optimum's bracket.
    pub certified_gap: Option<f64>,
    /// H∞: the γ that the returned Lyapunov certificate `X` proves at every design point (LMI
    /// eigenvalue check). Robust designs report `gamma` = max(this, worst vertex norm); nominal
    /// designs report the closed loop's computed norm (with a relative cushion of
    /// [`crate::synth::NOMINAL_NORM_CUSHION`]) when that is smaller.
    pub gamma_certificate: Option<f64>,
    /// H∞: the smallest γ at which the bisection found a verified certificate (the returned gain
    /// sits at the back-off above it).
    pub gamma_best: Option<f64>,
    /// The relative back-off actually used for the returned gain.
    pub backoff: Option<f64>,
    /// Decay-rate margin α that the design enforces.
    pub alpha: f64,
    /// The gain, `u = −K x` (nu × n); `null` without a verified gain.
    #[serde(rename = "K", serialize_with = "serialize_optional_rows")]
    pub k: Option<DMatrix<f64>>,
    /// The Lyapunov certificate X (common to all vertices).
    #[serde(rename = "X", serialize_with = "serialize_optional_rows")]
    pub x: Option<DMatrix<f64>>,
    /// The a-posteriori check of `K` at every point; `null` without a gain.
    pub verified: Option<Verification>,
    /// Why there is no controller, for status `infeasible`.
    pub infeasibility: Option<Infeasibility>,
    /// One-line summary of what happened.
    pub message: String,
    /// Remarks (solver trouble overcome, remedies tried, ...), each a typed [`super::Note`]; in
    /// JSON an array of `{"code", "text"}` objects (the stable code of the kind of remark, and
    /// the sentence the reports print).
    pub notes: Vec<super::Note>,
    /// Work done by the solver.
    pub stats: SolverStats,
    /// Multi-objective designs (pole regions, mixed, place): the objective, the regions and
    /// what was verified of them; `null` for the plain γ search.
    pub multi_objective: Option<MultiObjectiveCheck>,
    /// The certificate the result carries: one Lyapunov matrix for the box (`common`), or one
    /// per vertex (`vertex`, constant parameters only).
    pub lyapunov: Lyapunov,
    /// What the vertex-dependent design did (`--lyapunov vertex`; `None` otherwise).
    pub vertex_lyapunov: Option<VertexLyapunovCheck>,
}

/// One scalar ε of the vertex-dependent search: the level its SDP reached on the active points
/// (γ for H∞, the H2 bound for H2; `None`: no solution), in the SDP's coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EpsilonTrial {
    /// The scalar of the extended LMIs.
    pub epsilon: f64,
    /// The level the SDP reached (`None`: no solution).
    pub level: Option<f64>,
}

/// One ε of the stabilisability margin search of a box without a common certificate
/// (`src/synth/vertex_lyapunov.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MarginTrial {
    /// The scalar of the extended LMIs.
    pub epsilon: f64,
    /// The margin t* on the active points (`None`: no solution); positive means a certificate.
    pub margin: Option<f64>,
}

/// The vertex-dependent design's facts (`src/synth/vertex_lyapunov.rs`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VertexLyapunovCheck {
    /// The common-Lyapunov design's status and level (γ or H2 bound) that the search started from.
    pub common_status: SynthStatus,
    /// The common design's level (`None` without a gain).
    pub common_level: Option<f64>,
    /// `ε*` of the common certificate (below it the common certificate satisfies the extended
    /// LMIs; `None` without one), and the ε of the returned certificate (SDP coordinates).
    pub epsilon_star: Option<f64>,
    /// The ε of the returned (or best) certificate.
    pub epsilon: Option<f64>,
    /// Every ε tried, in order.
    pub search: Vec<EpsilonTrial>,
    /// Without a common certificate: the stabilisability margins tried first, in order (empty
    /// otherwise).
    pub margin_search: Vec<MarginTrial>,
    /// The best level the search certified at every design point, before the back-off.
    pub vertex_level_best: Option<f64>,
    /// Design points the returned certificate was checked at (all vertices).
    pub points_certified: u64,
    /// `constant` (vertex certificate) or `time_varying` (the common one was returned).
    pub parameters_covered: &'static str,
}

/// What a multi-objective design (`src/synth/multi_objective.rs`) certified and verified.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MultiObjectiveCheck {
    /// The objective (`{"kind": "norm" | "mixed" | "h2_under_hinf_bound" | "place", ...}`).
    pub objective: super::options::Objective,
    /// The pole regions (their command-line strings), all of them imposed.
    pub regions: Vec<super::region::Region>,
    /// The certified H∞ bound γ of the returned gain over the box (channel w → z).
    pub hinf_bound: Option<f64>,
    /// The first stage's H∞ bound (before the back-off).
    pub hinf_bound_best: Option<f64>,
    /// The certified H2 bound ν of the returned gain over the box (channel w → z2).
    pub h2_bound: Option<f64>,
    /// The first stage's H2 bound (before the back-off).
    pub h2_bound_best: Option<f64>,
    /// The largest analysed H∞ norm over the points checked.
    pub hinf_norm_worst: Option<f64>,
    /// The largest analysed H2 norm of w → z2 over the points checked.
    pub h2_norm_worst: Option<f64>,
    /// The analysed H2 norm of w → z2 at every point checked (nominal first, then the vertices).
    pub per_point_h2_norm: Vec<f64>,
    /// The largest excess of a closed-loop pole over the regions (< 0: all inside), over the
    /// nominal point and every vertex.
    pub region_excess: Option<f64>,
    /// That pole, `[re, im]`.
    pub region_worst_pole: Option<[f64; 2]>,
    /// Where it is.
    pub region_worst_at: Option<String>,
}

#[cfg(test)]
mod tests {
    use super::SynthStatus;

    #[test]
    fn the_status_text_is_the_json_value() {
        for s in [
            SynthStatus::Optimal,
            SynthStatus::Feasible,
            SynthStatus::Infeasible,
            SynthStatus::NumericalFailure,
            SynthStatus::TimeLimit,
        ] {
            assert_eq!(serde_json::to_value(s).unwrap(), s.as_str());
        }
    }
}
