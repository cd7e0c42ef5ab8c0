//! Options of the synthesis drivers, with documented defaults and validation.

use super::error::SynthError;
use crate::lmi::SolverSettings;
use serde::Serialize;
use std::time::{Duration, Instant};

pub use crate::analysis::Method;

/// How the smallest γ is found (H∞ only; see `src/synth/hinf.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GammaSearch {
    /// Bisection on γ with feasibility SDPs (default).
    Bisect,
    /// One SDP minimising γ directly (ill-conditioned at the optimum; for comparison).
    Direct,
    /// Margin SDPs in balanced coordinates, every one of which decides, the bracket closed by
    /// secant steps on their optima, a certified lower bound from their repaired duals, and the
    /// gain at the back-off under a bound on ‖K‖₂ (see `super::hinf_dual`; experimental: it is
    /// to become the default once it covers the robust designs).
    Dual,
}

/// The Lyapunov certificate of a robust design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Lyapunov {
    /// One Lyapunov matrix for the whole box (quadratic stability; default): the certificate
    /// also covers time-varying parameters.
    #[default]
    Common,
    /// One Lyapunov matrix per vertex with a common slack (extended LMIs,
    /// `src/synth/vertex_lyapunov.rs`): never worse than `Common`, valid for constant
    /// (time-invariant) parameters only.
    Vertex,
}

impl Lyapunov {
    /// The JSON and command-line value.
    pub fn as_str(self) -> &'static str {
        match self {
            Lyapunov::Common => "common",
            Lyapunov::Vertex => "vertex",
        }
    }
}

/// What the synthesis optimises (see `src/synth/multi_objective.rs` for all but `Norm` without
/// regions).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Objective {
    /// The norm of [`SynthOptions::method`] (default).
    #[default]
    Norm,
    /// Mixed H2/H∞: minimise `hinf_weight·γ² + h2_weight·ν²`, γ the H∞ bound on the channel
    /// `w → z` and ν the H2 bound on `w → z2` (`z` itself without a second channel).
    Mixed {
        /// Weight A of γ² (≥ 0).
        hinf_weight: f64,
        /// Weight B of ν² (≥ 0).
        h2_weight: f64,
    },
    /// Minimise the H2 bound ν subject to the H∞ bound `γ ≤ hinf_bound`.
    H2UnderHinfBound {
        /// γ0 (> 0).
        hinf_bound: f64,
    },
    /// No norm: the closed-loop poles in the regions (and stable) at every vertex, with the
    /// smallest bound on ‖K‖₂ the LMIs give.
    Place,
}

impl Objective {
    /// A few words for the reports.
    pub fn describe(&self, method: Method) -> &'static str {
        match (self, method) {
            (Objective::Norm, Method::Hinf) => "H-infinity with pole regions",
            (Objective::Norm, Method::H2) => "H2 with pole regions",
            (Objective::Mixed { .. }, _) => "mixed H2/H-infinity",
            (Objective::H2UnderHinfBound { .. }, _) => "H2 under an H-infinity bound",
            (Objective::Place, _) => "pole placement",
        }
    }
}

/// Which vertices enter the SDPs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VertexStrategy {
    /// Exact active-vertex strategy: solve on a subset, check every vertex's LMI at the candidate by
    /// an eigenvalue test, add the violated ones, repeat until all hold (default).
    Active,
    /// Every vertex in one SDP.
    All,
}

/// Settings of one synthesis run.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthOptions {
    /// The norm minimised (default H∞).
    pub method: Method,
    /// Design for the nominal plant only (default false: robust over every vertex).
    pub nominal: bool,
    /// The γ search (H∞; default [`GammaSearch::Bisect`]).
    pub search: GammaSearch,
    /// Relative tolerance of the γ bisection: stop when `γ_hi / γ_lo − 1 ≤ rtol` (default
    /// [`DEFAULT_RTOL`], 1e-4).
    pub rtol: f64,
    /// Which vertices enter the SDPs (default [`VertexStrategy::Active`]).
    pub vertices: VertexStrategy,
    /// Relative back-off of the returned gain above the best verified γ (default
    /// [`DEFAULT_BACKOFF`], 1 %): at `γ_b = (1 + backoff) γ_best` the final solves maximise
    /// λ_min(X), then minimise a bound on ‖K‖₂ with X kept away from singular, so the gain stays
    /// moderate; larger values trade γ for smaller gains. 0: the best level's own certificate.
    /// The result keeps both: `gamma_best` (the best verified level) and `gamma` (the gain's).
    pub backoff: f64,
    /// A bound κ on ‖K‖₂ imposed by an LMI (H∞ with [`GammaSearch::Dual`]; default none): the
    /// gain is then the one of smallest γ under `X ⪰ xI`, `‖Y‖₂ ≤ κ x` with x a variable
    /// (sufficient for ‖K‖₂ ≤ κ), and the result notes the γ this costs.
    pub max_gain: Option<f64>,
    /// Decay-rate margin α ≥ 0: every closed-loop pole left of −α at every vertex (default 0).
    pub decay_rate: f64,
    /// Strictness margin ε of the LMIs in the solver's (recentred) coordinates (default
    /// [`DEFAULT_MARGIN`], 1e-7).
    pub margin: f64,
    /// Largest γ tried before declaring that no γ works (default 1e8).
    pub gamma_max: f64,
    /// Vertices added per active-set round (default 4).
    pub active_batch: usize,
    /// Recentre the state coordinates at the last verified X (`x̃ = X^{-1/2} x`) before each
    /// solve, so that near the optimum the SDP sees a well-conditioned X (default true).
    pub recenter: bool,
    /// Gap and feasibility tolerance of the H2 polishing solves (default 1e-11; the other
    /// solves use `solver`'s): the H2 cost is flat at the optimum, so the gain is accurate to
    /// about the square root of the tolerance the SDP was solved to.
    pub polish_tolerance: f64,
    /// Nominal H2 designs (D12 of full column rank, no decay rate): solve the LQR LMI in P
    /// first (`src/synth/lqr_lmi.rs`; default true). Its gain is reported when it verifies within
    /// [`super::h2::LQR_OPTIMALITY_GAP`] of the LMI's certified lower bound; otherwise the
    /// (X, Y) SDP runs with the LQR LMI's gains among its candidates. False: the (X, Y) SDP
    /// alone, as for robust designs.
    pub lqr_lmi: bool,
    /// Wall-clock deadline of the whole synthesis (default `None`: no limit). Checked before
    /// every SDP; each solve gets the time left as Clarabel's `time_limit` (the smaller of that
    /// and `solver.time_limit`). Once it has passed no further SDP is run and the drivers wind
    /// down with what they have; [`super::synthesize`] then reports
    /// [`super::SynthStatus::TimeLimit`] if no verified gain exists, or the best verified gain
    /// with a note (see `src/synth/deadline.rs`). A synthesis overruns the deadline by at most one
    /// Clarabel iteration plus the set-up and verification work around the last solve. Any
    /// instant is valid (one already past means that no SDP runs); build it from a number of
    /// seconds with [`deadline_after`], which validates that number.
    pub deadline: Option<Instant>,
    /// LMI regions for the closed-loop poles at every vertex (their intersection; default none).
    /// With regions, or an [`Objective`] other than [`Objective::Norm`], the design is one
    /// multi-objective SDP (`src/synth/multi_objective.rs`) instead of the γ search.
    pub regions: Vec<super::region::Region>,
    /// What is optimised (default [`Objective::Norm`]: the norm of `method`).
    pub objective: Objective,
    /// The Lyapunov certificate of robust designs (default [`Lyapunov::Common`]).
    pub lyapunov: Lyapunov,
    /// Clarabel's settings for every SDP.
    pub solver: SolverSettings,
}

/// The instant `seconds` from now, for [`SynthOptions::deadline`]: `seconds` must be positive
/// and finite (and small enough to be representable).
pub fn deadline_after(seconds: f64) -> Result<Instant, SynthError> {
    let bad = SynthError::InvalidOption {
        field: "time_limit",
        value: seconds,
        expected: "a positive, finite number of seconds",
    };
    if !(seconds.is_finite() && seconds > 0.0) {
        return Err(bad);
    }
    Duration::try_from_secs_f64(seconds)
        .ok()
        .and_then(|d| Instant::now().checked_add(d))
        .ok_or(bad)
}

/// The default relative back-off of the delivered H∞ gain above the best verified γ: 1 %, as
/// the γ-relative defaults of the established tools. Near the optimum of a singular problem the
/// gains grow without bound (robust TWIP H∞: ‖K‖₂ 1260 at 5e-4, 41 at 1e-2; COMPleib AC3: 3755
/// against 88), so the default delivers a gain one could implement, 1 % above `gamma_best`.
pub const DEFAULT_BACKOFF: f64 = 1e-2;

/// The default relative tolerance of the γ search.
pub const DEFAULT_RTOL: f64 = 1e-4;

/// The default strictness margin ε of the LMIs (`E ⪯ −εI`, `X ⪰ εI`).
pub const DEFAULT_MARGIN: f64 = 1e-7;

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions {
            method: Method::Hinf,
            nominal: false,
            search: GammaSearch::Bisect,
            rtol: DEFAULT_RTOL,
            vertices: VertexStrategy::Active,
            backoff: DEFAULT_BACKOFF,
            max_gain: None,
            decay_rate: 0.0,
            margin: DEFAULT_MARGIN,
            gamma_max: 1e8,
            active_batch: 4,
            recenter: true,
            polish_tolerance: 1e-11,
            lqr_lmi: true,
            deadline: None,
            regions: Vec::new(),
            objective: Objective::Norm,
            lyapunov: Lyapunov::Common,
            solver: SolverSettings::default(),
        }
    }
}

fn check(
    field: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), SynthError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(SynthError::InvalidOption {
            field,
            value,
            expected,
        })
    }
}

impl SynthOptions {
    /// Checks every option's range (and the solver settings).
    pub fn validate(&self) -> Result<(), SynthError> {
        check(
            "rtol",
            self.rtol,
            self.rtol > 0.0 && self.rtol < 1.0,
            "in (0, 1)",
        )?;
        check(
            "backoff",
            self.backoff,
            self.backoff >= 0.0 && self.backoff < 1.0,
            "in [0, 1)",
        )?;
        check("alpha", self.decay_rate, self.decay_rate >= 0.0, ">= 0")?;
        if let Some(g) = self.max_gain {
            check("max_gain", g, g > 0.0, "> 0")?;
            if self.search != GammaSearch::Dual {
                return Err(SynthError::InvalidOption {
                    field: "max_gain",
                    value: g,
                    expected: "--search dual (the bisection does not impose it)",
                });
            }
        }
        check(
            "margin",
            self.margin,
            self.margin > 0.0 && self.margin < 1.0,
            "in (0, 1)",
        )?;
        check("gamma_max", self.gamma_max, self.gamma_max > 0.0, "> 0")?;
        check(
            "polish_tolerance",
            self.polish_tolerance,
            self.polish_tolerance > 0.0 && self.polish_tolerance < 1.0,
            "in (0, 1)",
        )?;
        check(
            "active_batch",
            self.active_batch as f64,
            self.active_batch >= 1,
            ">= 1",
        )?;
        for r in &self.regions {
            r.validate().map_err(SynthError::Region)?;
        }
        match self.objective {
            Objective::Mixed {
                hinf_weight,
                h2_weight,
            } => {
                check("hinf_weight", hinf_weight, hinf_weight >= 0.0, ">= 0")?;
                check("h2_weight", h2_weight, h2_weight >= 0.0, ">= 0")?;
                if hinf_weight == 0.0 && h2_weight == 0.0 {
                    return Err(SynthError::InvalidOption {
                        field: "h2_weight",
                        value: 0.0,
                        expected: "> 0 when hinf_weight is 0 (both weights zero leave nothing to minimise)",
                    });
                }
            }
            Objective::H2UnderHinfBound { hinf_bound } => {
                check("hinf_bound", hinf_bound, hinf_bound > 0.0, "> 0")?
            }
            Objective::Norm | Objective::Place => {}
        }
        if self.uses_multi_objective() && self.max_gain.is_some() {
            return Err(SynthError::InvalidOption {
                field: "max_gain",
                value: self.max_gain.unwrap_or(f64::NAN),
                expected: "no pole regions and no mixed or place objective (not combined yet)",
            });
        }
        if self.lyapunov == Lyapunov::Vertex && self.objective != Objective::Norm {
            return Err(SynthError::IncompatibleOptions {
                option: "lyapunov = vertex",
                with: "a mixed or place objective",
                why: "the vertex-dependent design covers the H2 and H-infinity norms (with pole regions) only",
            });
        }
        if self.lyapunov == Lyapunov::Vertex && self.max_gain.is_some() {
            return Err(SynthError::IncompatibleOptions {
                option: "lyapunov = vertex",
                with: "max_gain",
                why: "the vertex-dependent design bounds its gain at the back-off instead",
            });
        }
        self.solver.validate().map_err(SynthError::SolverSettings)?;
        Ok(())
    }

    /// True when the design runs as one multi-objective SDP (regions, or an objective other
    /// than the plain norm).
    pub fn uses_multi_objective(&self) -> bool {
        !self.regions.is_empty() || self.objective != Objective::Norm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deadline_after_rejects_non_positive_and_unrepresentable_budgets() {
        let before = Instant::now();
        let d = deadline_after(2.5).unwrap();
        let after = Instant::now();
        assert!(
            d >= before + Duration::from_millis(2500) && d <= after + Duration::from_millis(2500)
        );
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e300] {
            assert!(
                matches!(
                    deadline_after(bad),
                    Err(SynthError::InvalidOption {
                        field: "time_limit",
                        ..
                    })
                ),
                "{bad}"
            );
        }
    }
}
