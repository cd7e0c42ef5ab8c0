//! Uncertainty sweeps: robust synthesis on the box scaled by each grid scale
//! ([`UncertainPlant::scaled_box`]), the largest scale at which robust synthesis is still
//! feasible, and a monotonicity check of γ.
//!
//! **Feasibility limit.** With `s_j` the first infeasible grid scale and `s_{j−1}` the feasible
//! one before it, bisection on `[s_{j−1}, s_j]` keeps `lo` feasible and `hi` infeasible until
//! `hi − lo ≤ limit_rtol · lo` (default 1e-3); the limit is `lo`. A numerical failure counts as
//! "not feasible" (with a warning): near the limit the closed loop is barely stable and the SDP
//! may fail rather than prove infeasibility, so `lo` is the largest scale *shown* feasible. Feasibility is decided by the synthesis driver (H∞ probes use
//! a looser γ tolerance, `max(rtol, 1e-2)`, since only feasibility matters).
//!
//! **Monotonicity.** A larger box contains the smaller one, so the optimal γ is non-decreasing in
//! the scale, and feasibility can only be lost. A design's own γ can still drop between scales
//! when a bisection stops above the optimum (near it Clarabel fails rather than deciding). But a
//! design for a larger box is verified on every smaller one, so each scale reports, besides its
//! own `gamma`, the **best verified bound** `gamma_bound` over the designs at it and at every
//! larger grid scale ([`super::sweep_bound`]): that curve never decreases, every value is
//! re-checked by the analysis code at the scale it is reported for, and every improvement on a
//! point's own design beyond `monotone_rtol` (default: the synthesis `rtol + backoff`) is listed
//! under `notes`. Warnings: a feasible point above one not feasible, a bound the analysis or a
//! certified lower bound contradicts, a decreasing bound curve (impossible by construction) —
//! `monotone` is true when there are none of these. A scale counts as feasible for the limit when
//! it has a verified bound, its own or a larger scale's.

use super::error::BatchError;
use super::grid::ScaleGrid;
use super::sweep_bound::{inherit_bounds, SweepNote};
use crate::plant::UncertainPlant;
use crate::synth::{synthesize, Method, Silent, SynthOptions, SynthResult, SynthStatus};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// Settings of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Synthesis settings; `nominal` is ignored (a sweep is robust by definition).
    pub synth: SynthOptions,
    /// Relative width at which the limit bisection stops (default 1e-3).
    pub limit_rtol: f64,
    /// Allowed relative decrease of γ between scales (`None`: `rtol + backoff`).
    pub monotone_rtol: Option<f64>,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            synth: SynthOptions::default(),
            limit_rtol: 1e-3,
            monotone_rtol: None,
        }
    }
}

impl SweepOptions {
    fn monotone_tolerance(&self) -> f64 {
        self.monotone_rtol
            .unwrap_or(self.synth.rtol + self.synth.backoff)
    }
}

/// The design at one scale.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepPoint {
    /// The scale factor of the uncertainty box (a grid scale or a bisection probe).
    pub scale: f64,
    /// The synthesis verdict of this scale's own design.
    pub status: SynthStatus,
    /// The verified γ of this scale's own design.
    pub gamma: Option<f64>,
    /// H∞: the smallest γ at which the design's bisection found a verified certificate (the gain
    /// sits at the back-off above it); `None` for H2 or without one.
    pub gamma_best: Option<f64>,
    /// The design's certified lower bound, if any.
    pub gamma_lower: Option<f64>,
    /// Worst closed-loop norm of the method over the scaled box's vertices.
    pub verified_norm: Option<f64>,
    /// The best verified bound at this scale: the smallest `gamma` of the designs at this and
    /// every larger grid scale (see `src/batch/sweep_bound.rs`); `None` when none of them has one.
    pub gamma_bound: Option<f64>,
    /// The scale whose design gives `gamma_bound`.
    pub bound_from: Option<f64>,
    /// Worst closed-loop norm of that design's gain over this scale's box (analysis code).
    pub bound_norm: Option<f64>,
    /// SDPs solved by this scale's design.
    pub solves: usize,
    /// Wall-clock time of this scale's design, s.
    pub seconds: f64,
    /// The synthesis driver's one-line summary.
    pub message: String,
    /// The design's gain (`u = −K x`), when verified.
    #[serde(skip)]
    pub k: Option<DMatrix<f64>>,
}

impl SweepPoint {
    fn from_result(scale: f64, r: &SynthResult, seconds: f64) -> SweepPoint {
        let verified_norm = r.verified.as_ref().and_then(|v| match r.method {
            Method::Hinf => v.hinf_norm,
            Method::H2 => v.h2_norm,
        });
        SweepPoint {
            scale,
            status: r.status,
            gamma: r.gamma,
            gamma_best: r.gamma_best,
            gamma_lower: r.gamma_lower,
            verified_norm,
            gamma_bound: None,
            bound_from: None,
            bound_norm: None,
            solves: r.stats.sdp_solves,
            seconds,
            message: r.message.clone(),
            k: r.k.clone(),
        }
    }

    /// This scale's own design is verified.
    pub fn feasible(&self) -> bool {
        matches!(self.status, SynthStatus::Optimal | SynthStatus::Feasible)
    }

    /// A verified bound exists at this scale (its own design's, or a larger scale's).
    pub fn covered(&self) -> bool {
        self.gamma_bound.is_some()
    }

    /// No verified gain, and no verdict either (counted as not feasible, with a warning).
    pub fn undecided(&self) -> bool {
        matches!(
            self.status,
            SynthStatus::NumericalFailure | SynthStatus::TimeLimit
        )
    }
}

/// Where the feasibility limit lies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LimitKind {
    /// Bracketed on the grid and bisected: `largest_feasible` is the limit.
    Bisected,
    /// Every grid scale is feasible: the limit is at least the last one.
    AboveGrid,
    /// The first grid scale is already infeasible: the limit is below it.
    BelowGrid,
}

/// One bisection probe.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Probe {
    pub scale: f64,
    pub status: SynthStatus,
    pub seconds: f64,
}

/// The largest scale at which robust synthesis is feasible.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FeasibilityLimit {
    /// Whether the limit was bracketed and bisected, or lies above or below the grid.
    pub kind: LimitKind,
    /// The largest scale found feasible.
    pub largest_feasible: Option<f64>,
    /// The smallest scale found not feasible (infeasible, or a numerical failure — see the
    /// warnings).
    pub smallest_not_feasible: Option<f64>,
    /// The bisection probes, in order (empty unless `kind` is `bisected`).
    pub probes: Vec<Probe>,
}

/// Everything a sweep returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    /// The synthesis method (H2 or H∞) of every design.
    pub method: Method,
    /// One design per grid scale, in increasing scale (bisection probes are not included).
    pub points: Vec<SweepPoint>,
    /// The feasibility limit.
    pub limit: FeasibilityLimit,
    /// The bound curve never decreases, no design was feasible above a scale without one, and
    /// no bound was contradicted (see the module documentation).
    pub monotone: bool,
    /// The relative tolerance used for `notes` (`SweepOptions::monotone_rtol`, or the synthesis
    /// `rtol + backoff`).
    pub monotone_rtol: f64,
    /// Monotonicity and bound warnings, then one per grid point or probe that was undecided
    /// (numerical failure or time limit, counted as not feasible).
    pub warnings: Vec<String>,
    /// Where a larger scale's design improved on a point's own (see `src/batch/sweep_bound.rs`).
    pub notes: Vec<SweepNote>,
}

fn design(
    plant: &UncertainPlant,
    scale: f64,
    options: &SynthOptions,
) -> Result<SweepPoint, BatchError> {
    let started = Instant::now();
    let r = synthesize(&plant.scaled_box(scale), options, &mut Silent)?;
    Ok(SweepPoint::from_result(
        scale,
        &r,
        started.elapsed().as_secs_f64(),
    ))
}

/// The warnings of the monotonicity check over `points` (increasing scale): a feasible design
/// above a scale whose own design is not feasible, and a `gamma_bound` smaller than one at a
/// smaller scale (impossible by construction; `rtol` absorbs nothing here but float noise).
pub fn monotonicity_warnings(points: &[SweepPoint], rtol: f64) -> Vec<String> {
    let mut warnings = Vec::new();
    let mut best: Option<(f64, f64)> = None; // (bound, scale) of the largest bound so far
    let mut infeasible_at: Option<f64> = None;
    for p in points {
        if !p.feasible() {
            infeasible_at.get_or_insert(p.scale);
        } else if let Some(s) = infeasible_at {
            warnings.push(format!(
                "feasible at scale {} although not feasible at the smaller scale {s}",
                p.scale
            ));
        }
        if let Some(g) = p.gamma_bound {
            match best {
                Some((gb, sb)) if g < gb * (1.0 - rtol) => warnings.push(format!(
                    "the verified bound decreases from {gb} at scale {sb} to {g} at scale {}",
                    p.scale
                )),
                Some((gb, _)) if g <= gb => {}
                _ => best = Some((g, p.scale)),
            }
        }
    }
    warnings
}

fn undecided_warning(p: &SweepPoint, context: &str) -> String {
    let what = if p.status == SynthStatus::TimeLimit {
        "time limit"
    } else {
        "numerical failure"
    };
    format!(
        "{what} at scale {}{context} counted as not feasible: {}",
        p.scale, p.message
    )
}

/// Sweeps `plant`'s box over `grid` (grid points in parallel on the current rayon pool, then the
/// limit bisection); `progress` sees each grid point and probe as it finishes.
pub fn sweep(
    plant: &UncertainPlant,
    grid: &ScaleGrid,
    options: &SweepOptions,
    progress: &(dyn Fn(&SweepPoint) + Sync),
) -> Result<SweepReport, BatchError> {
    let synth = SynthOptions {
        nominal: false,
        ..options.synth.clone()
    };
    synth.validate()?;
    if !(options.limit_rtol > 0.0 && options.limit_rtol < 1.0) {
        return Err(BatchError::BadGrid(format!(
            "limit tolerance {} not in (0, 1)",
            options.limit_rtol
        )));
    }
    let mut points: Vec<SweepPoint> = grid
        .scales()
        .into_par_iter()
        .map(|s| {
            let p = design(plant, s, &synth)?;
            progress(&p);
            Ok(p)
        })
        .collect::<Result<_, BatchError>>()?;
    let tol = options.monotone_tolerance();
    let bounds = inherit_bounds(plant, &mut points, synth.method, tol);
    let mut warnings = bounds.warnings;
    warnings.extend(monotonicity_warnings(&points, 1e-12));
    let monotone = warnings.is_empty();
    for p in points.iter().filter(|p| p.undecided()) {
        warnings.push(undecided_warning(p, ""));
    }

    // Every scale below a covered one is covered: the first uncovered scale bounds the limit.
    let first_bad = points.iter().position(|p| !p.covered());
    let limit = match first_bad {
        None => FeasibilityLimit {
            kind: LimitKind::AboveGrid,
            largest_feasible: points.last().map(|p| p.scale),
            smallest_not_feasible: None,
            probes: Vec::new(),
        },
        Some(0) => FeasibilityLimit {
            kind: LimitKind::BelowGrid,
            largest_feasible: None,
            smallest_not_feasible: Some(points[0].scale),
            probes: Vec::new(),
        },
        Some(j) => {
            let probe_options = SynthOptions {
                rtol: synth.rtol.max(1e-2),
                ..synth.clone()
            };
            let (mut lo, mut hi) = (points[j - 1].scale, points[j].scale);
            let mut probes = Vec::new();
            while hi - lo > options.limit_rtol * lo {
                let mid = 0.5 * (lo + hi);
                let p = design(plant, mid, &probe_options)?;
                progress(&p);
                if p.undecided() {
                    warnings.push(undecided_warning(&p, " (bisection)"));
                }
                if p.feasible() {
                    lo = mid;
                } else {
                    hi = mid;
                }
                probes.push(Probe {
                    scale: mid,
                    status: p.status,
                    seconds: p.seconds,
                });
            }
            FeasibilityLimit {
                kind: LimitKind::Bisected,
                largest_feasible: Some(lo),
                smallest_not_feasible: Some(hi),
                probes,
            }
        }
    };
    Ok(SweepReport {
        method: synth.method,
        monotone,
        points,
        limit,
        monotone_rtol: tol,
        warnings,
        notes: bounds.notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A point whose own design gives `gamma` and whose bound is `bound` (as if inherited).
    fn point(scale: f64, gamma: Option<f64>, bound: Option<f64>) -> SweepPoint {
        SweepPoint {
            scale,
            status: if gamma.is_some() {
                SynthStatus::Optimal
            } else {
                SynthStatus::Infeasible
            },
            gamma,
            gamma_best: None,
            gamma_lower: None,
            verified_norm: gamma,
            gamma_bound: bound,
            bound_from: bound.map(|_| scale),
            bound_norm: bound,
            solves: 1,
            seconds: 0.0,
            message: String::new(),
            k: None,
        }
    }

    #[test]
    fn monotonicity_flags_a_decreasing_bound_and_regained_feasibility() {
        // Own γ may drop (1.5 → 1.2) when the bound curve does not: no warning.
        let ok = [
            point(0.0, Some(1.0), Some(1.0)),
            point(0.5, Some(1.5), Some(1.2)),
            point(1.0, Some(1.2), Some(1.2)),
            point(1.5, None, None),
            point(2.0, None, None),
        ];
        assert!(monotonicity_warnings(&ok, 1e-12).is_empty());
        let bad = [
            point(0.0, Some(1.0), Some(1.0)),
            point(0.5, Some(1.5), Some(1.5)),
            point(1.0, Some(1.2), Some(1.2)),
        ];
        let w = monotonicity_warnings(&bad, 1e-12);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("from 1.5 at scale 0.5 to 1.2 at scale 1"),
            "{w:?}"
        );
        let regained = [
            point(0.0, Some(1.0), Some(1.0)),
            point(0.5, None, Some(3.0)),
            point(1.0, Some(3.0), Some(3.0)),
        ];
        let w = monotonicity_warnings(&regained, 1e-12);
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("not feasible at the smaller scale 0.5"));
    }

    /// `x1' = (−1 + δ) x1 + w1`, `x2' = −x2 + w2 + u`, `z = [x1; u]`: the uncertain mode is not
    /// controllable, so robust synthesis is feasible exactly while `−1 + δ < 0` on the box, i.e.
    /// `0.5 · scale < 1` for δ ∈ [−0.5, 0.5]; the optimal gain is 0 and the H2 norm is that of x1.
    #[test]
    fn limit_is_bisected_to_the_known_boundary() {
        use crate::plant::{Plant, PlantDirection, UncertainParameter};
        use nalgebra::{dmatrix, DMatrix};
        let nominal = Plant::new(
            -DMatrix::identity(2, 2),
            DMatrix::identity(2, 2),
            dmatrix![0.0; 1.0],
            dmatrix![1.0, 0.0; 0.0, 0.0],
            None,
            dmatrix![0.0; 1.0],
        )
        .unwrap();
        let direction = PlantDirection {
            a: Some(dmatrix![1.0, 0.0; 0.0, 0.0]),
            ..PlantDirection::default()
        };
        let plant = UncertainPlant::new(
            nominal,
            vec![UncertainParameter {
                name: "a".into(),
                lo: -0.5,
                hi: 0.5,
                direction,
            }],
        )
        .unwrap();
        // Unstable once 0.5 · scale ≥ 1: the limit is scale 2.
        let grid = ScaleGrid::new(0.5, 3.5, 4).unwrap(); // 0.5, 1.5, 2.5, 3.5
        let options = SweepOptions {
            synth: SynthOptions {
                method: Method::H2,
                ..SynthOptions::default()
            },
            ..SweepOptions::default()
        };
        let r = sweep(&plant, &grid, &options, &|_| {}).unwrap();
        let feasible: Vec<bool> = r.points.iter().map(SweepPoint::feasible).collect();
        assert_eq!(feasible, vec![true, true, false, false], "{r:#?}");
        assert_eq!(r.limit.kind, LimitKind::Bisected);
        let (lo, hi) = (
            r.limit.largest_feasible.unwrap(),
            r.limit.smallest_not_feasible.unwrap(),
        );
        assert!(
            lo < 2.0 && 2.0 <= hi * (1.0 + 1e-9) && hi - lo <= 1e-3 * lo,
            "[{lo}, {hi}]"
        );
        assert!(lo > 2.0 * (1.0 - 2e-3), "{lo}");
        // H2 norm of 1/(s − a) with a = −1 + 0.5·scale at the worst vertex: 1/sqrt(2(1 − 0.5 s)).
        for p in r.points.iter().filter(|p| p.feasible()) {
            let exact = 1.0 / (2.0 * (1.0 - 0.5 * p.scale)).sqrt();
            let g = p.gamma.unwrap();
            assert!(
                g >= exact * (1.0 - 1e-6) && g <= exact * 1.01,
                "scale {}: {g} vs {exact}",
                p.scale
            );
        }
        assert!(r.monotone && r.warnings.is_empty(), "{:?}", r.warnings);
    }
}
