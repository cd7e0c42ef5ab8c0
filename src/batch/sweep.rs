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
//! the scale, and feasibility can only be lost. Each feasible point's γ (H∞: `gamma_best`, the
//! bisection's verified level; H2: the verified bound) is compared with the largest γ at smaller
//! scales; a drop by more than `monotone_rtol` (default: the synthesis `rtol + backoff`) is
//! reported as a warning, as is a feasible point above an infeasible one. Nothing is hidden or
//! corrected.

use super::error::BatchError;
use super::grid::ScaleGrid;
use crate::plant::UncertainPlant;
use crate::synth::{synthesize, Method, Silent, SynthOptions, SynthResult, SynthStatus};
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
    pub scale: f64,
    pub status: SynthStatus,
    pub gamma: Option<f64>,
    pub gamma_best: Option<f64>,
    /// Worst closed-loop norm of the method over the scaled box's vertices.
    pub verified_norm: Option<f64>,
    pub solves: usize,
    pub seconds: f64,
    pub message: String,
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
            verified_norm,
            solves: r.stats.sdp_solves,
            seconds,
            message: r.message.clone(),
        }
    }

    pub fn feasible(&self) -> bool {
        matches!(self.status, SynthStatus::Optimal | SynthStatus::Feasible)
    }

    /// The γ compared across scales.
    pub fn level(&self) -> Option<f64> {
        self.gamma_best.or(self.gamma)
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
    pub kind: LimitKind,
    /// The largest scale found feasible.
    pub largest_feasible: Option<f64>,
    /// The smallest scale found not feasible (infeasible, or a numerical failure — see the
    /// warnings).
    pub smallest_not_feasible: Option<f64>,
    pub probes: Vec<Probe>,
}

/// Everything a sweep returns.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepReport {
    pub method: Method,
    pub points: Vec<SweepPoint>,
    pub limit: FeasibilityLimit,
    /// γ never decreased (beyond `monotone_rtol`) and feasibility was never regained.
    pub monotone: bool,
    pub monotone_rtol: f64,
    pub warnings: Vec<String>,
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

/// The warnings of the monotonicity check over `points` (increasing scale).
pub fn monotonicity_warnings(points: &[SweepPoint], rtol: f64) -> Vec<String> {
    let mut warnings = Vec::new();
    let mut best: Option<(f64, f64)> = None; // (γ, scale) of the largest γ so far
    let mut infeasible_at: Option<f64> = None;
    for p in points {
        if !p.feasible() {
            infeasible_at.get_or_insert(p.scale);
            continue;
        }
        if let Some(s) = infeasible_at {
            warnings.push(format!(
                "feasible at scale {} although infeasible at the smaller scale {s}",
                p.scale
            ));
        }
        if let Some(g) = p.level() {
            match best {
                Some((gb, sb)) if g < gb * (1.0 - rtol) => warnings.push(format!(
                    "gamma decreases from {gb} at scale {sb} to {g} at scale {} (relative {:.3e}, beyond the tolerance {rtol:.1e})",
                    p.scale,
                    1.0 - g / gb
                )),
                Some((gb, _)) if g <= gb => {}
                _ => best = Some((g, p.scale)),
            }
        }
    }
    warnings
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
    let points: Vec<SweepPoint> = grid
        .scales()
        .into_par_iter()
        .map(|s| {
            let p = design(plant, s, &synth)?;
            progress(&p);
            Ok(p)
        })
        .collect::<Result<_, BatchError>>()?;
    let tol = options.monotone_tolerance();
    let mut warnings = monotonicity_warnings(&points, tol);
    for p in points
        .iter()
        .filter(|p| p.status == SynthStatus::NumericalFailure)
    {
        warnings.push(format!(
            "numerical failure at scale {} counted as not feasible: {}",
            p.scale, p.message
        ));
    }

    let first_bad = points.iter().position(|p| !p.feasible());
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
                if p.status == SynthStatus::NumericalFailure {
                    warnings.push(format!(
                        "numerical failure at scale {mid} (bisection) counted as not feasible: {}",
                        p.message
                    ));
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
        monotone: warnings.iter().all(|w| w.starts_with("numerical failure")),
        points,
        limit,
        monotone_rtol: tol,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(scale: f64, gamma: Option<f64>) -> SweepPoint {
        SweepPoint {
            scale,
            status: if gamma.is_some() {
                SynthStatus::Optimal
            } else {
                SynthStatus::Infeasible
            },
            gamma,
            gamma_best: None,
            verified_norm: gamma,
            solves: 1,
            seconds: 0.0,
            message: String::new(),
        }
    }

    #[test]
    fn monotonicity_flags_decreases_beyond_tolerance_only() {
        let ok = [
            point(0.0, Some(1.0)),
            point(0.5, Some(0.9995)),
            point(1.0, Some(2.0)),
            point(1.5, None),
            point(2.0, None),
        ];
        assert!(monotonicity_warnings(&ok, 1e-3).is_empty());
        let bad = [
            point(0.0, Some(1.0)),
            point(0.5, Some(1.5)),
            point(1.0, Some(1.2)),
        ];
        let w = monotonicity_warnings(&bad, 1e-3);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("from 1.5 at scale 0.5 to 1.2 at scale 1"),
            "{w:?}"
        );
        let regained = [
            point(0.0, Some(1.0)),
            point(0.5, None),
            point(1.0, Some(3.0)),
        ];
        let w = monotonicity_warnings(&regained, 1e-3);
        assert_eq!(w.len(), 1);
        assert!(w[0].contains("infeasible at the smaller scale 0.5"));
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
