//! The best verified bound at each scale of a sweep: a design for a larger box also serves every
//! smaller one.
//!
//! The box at scale `s` is `[s·lo_i, s·hi_i]`; for `s < s'` it lies inside the box at `s'` (the
//! boxes contain δ = 0, the nominal point, and grow with the scale). A robust design at `s'` is a
//! common-Lyapunov certificate whose LMIs hold at the vertices of the `s'` box, hence — the plant
//! and the LMIs being affine in δ — on the whole `s'` box, in particular at the vertices of the
//! `s` box. So the gain designed at `s'` achieves its verified `γ(s')` at `s` too, and
//!
//! `gamma_bound(s) = min { γ(s') : s' ≥ s a grid scale with a verified design }`
//!
//! is a verified bound at `s`, non-decreasing in `s` by construction. It differs from the design
//! at `s` itself (`gamma`) only when that design's bisection stopped above the optimum (status
//! `feasible`: the solver failed near it) or within the synthesis tolerance. Nothing is hidden:
//! each point keeps its own `gamma`; `bound_from` names the scale whose design gives the bound;
//! `bound_norm` is the worst closed-loop norm of that design's gain over this scale's box
//! (nominal point and every vertex), re-computed by the analysis code as an independent check;
//! a note reports every bound that improves on the point's own design by more than the
//! tolerance, and a warning any contradiction (the re-computed norm above the bound, or a bound
//! below a certified lower bound `gamma_lower`).

use super::sweep::SweepPoint;
use crate::analysis::analyze_gain;
use crate::plant::UncertainPlant;
use crate::synth::Method;
use nalgebra::DMatrix;

/// Relative slack of the re-computed norm over the bound it checks (the analysis computes the
/// H∞ norm to 1e-10 relative; the certificates hold with strict margins).
const CHECK_RTOL: f64 = 1e-6;

/// Notes and warnings of [`inherit_bounds`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BoundFindings {
    /// Where a larger box's design told more than a point's own.
    pub notes: Vec<SweepNote>,
    /// Contradictions between designs (each one a bug or a solver claim proven wrong).
    pub warnings: Vec<String>,
}

/// A remark of a sweep: a design for a larger box that tells more about a smaller one than the
/// smaller box's own design (JSON `{"code", "text"}`, like the notes of a synthesis).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SweepNote {
    /// The larger box's design has a smaller verified γ here than this scale's own design.
    LargerBoxTighter {
        /// This point's box scale.
        scale: f64,
        /// The scale of the design whose bound applies.
        from: f64,
        /// That design's verified γ (on its larger box, so on this one).
        gamma: f64,
        /// This scale's own design's γ.
        own: f64,
        /// This scale's own synthesis status (snake_case).
        status: String,
    },
    /// This scale has no design of its own, but a larger box's design covers it.
    CoveredByLargerBox {
        /// This point's box scale.
        scale: f64,
        /// The scale of the design whose bound applies.
        from: f64,
        /// That design's verified γ.
        gamma: f64,
        /// This scale's own synthesis status (snake_case).
        status: String,
    },
}

impl SweepNote {
    /// The stable code of the note.
    pub fn code(&self) -> &'static str {
        match self {
            SweepNote::LargerBoxTighter { .. } => "larger_box_tighter",
            SweepNote::CoveredByLargerBox { .. } => "covered_by_larger_box",
        }
    }
}

impl std::fmt::Display for SweepNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SweepNote::LargerBoxTighter { scale, from, gamma, own, status } => write!(
                f,
                "scale {scale}: the design for scale {from} (a larger box) gives gamma <= {gamma} here, {:.2e} below this scale's own design ({own}, status {status}): that bisection stopped above the optimum",
                1.0 - gamma / own
            ),
            SweepNote::CoveredByLargerBox { scale, from, gamma, status } => write!(
                f,
                "scale {scale}: no design of its own (status {status}), but the design for scale {from} covers this box with gamma <= {gamma}"
            ),
        }
    }
}

/// `{"code": ..., "text": ...}`.
impl serde::Serialize for SweepNote {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        crate::synth::note::serialize_coded(self.code(), &self.to_string(), serializer)
    }
}

/// Worst closed-loop norm of `method` for the gain `k` over `plant`'s nominal point and vertices
/// (`None` if infinite or not computable anywhere).
pub fn worst_norm(plant: &UncertainPlant, k: &DMatrix<f64>, method: Method) -> Option<f64> {
    let a = analyze_gain(plant, k).ok()?;
    let (vertex, nominal) = match method {
        Method::Hinf => (a.worst.hinf_norm.value.norm, a.nominal.hinf.norm),
        Method::H2 => (a.worst.h2_norm.value, a.nominal.h2),
    };
    Some(vertex.value()?.max(nominal.value()?))
}

/// Sets `gamma_bound`, `bound_from` and `bound_norm` of every point (`points` in increasing
/// scale, each with its gain `k` when it has a verified design) as described in the module
/// documentation; `rtol` is the relative improvement over a point's own design beyond which a
/// note is written.
pub fn inherit_bounds(
    plant: &UncertainPlant,
    points: &mut [SweepPoint],
    method: Method,
    rtol: f64,
) -> BoundFindings {
    let mut found = BoundFindings::default();
    let mut best: Option<usize> = None;
    for i in (0..points.len()).rev() {
        let own = &points[i];
        if own.feasible() && own.gamma.is_some() && own.k.is_some() {
            let better = best.is_none_or(|b| own.gamma <= points[b].gamma);
            if better {
                best = Some(i);
            }
        }
        let Some(b) = best else {
            continue;
        };
        let (bound, from) = (points[b].gamma, points[b].scale);
        let norm = if b == i {
            points[i].verified_norm
        } else {
            points[b]
                .k
                .as_ref()
                .and_then(|k| worst_norm(&plant.scaled_box(points[i].scale), k, method))
        };
        let p = &mut points[i];
        (p.gamma_bound, p.bound_from, p.bound_norm) = (bound, Some(from), norm);
        let Some(g) = bound else {
            continue;
        };
        if b != i {
            match (norm, p.gamma) {
                (None, _) => found.warnings.push(format!(
                    "the design for scale {from} is not stable with finite norm at scale {} although its box contains this one",
                    p.scale
                )),
                (Some(n), _) if n > g * (1.0 + CHECK_RTOL) => found.warnings.push(format!(
                    "the design for scale {from} has norm {n} at scale {}, above its verified bound {g} on the larger box",
                    p.scale
                )),
                (Some(_), Some(own)) if g < own * (1.0 - rtol) => {
                    found.notes.push(SweepNote::LargerBoxTighter {
                        scale: p.scale,
                        from,
                        gamma: g,
                        own,
                        status: status_name(p),
                    })
                }
                (Some(_), None) => found.notes.push(SweepNote::CoveredByLargerBox {
                    scale: p.scale,
                    from,
                    gamma: g,
                    status: status_name(p),
                }),
                _ => {}
            }
        }
        if let Some(lower) = p.gamma_lower {
            if g < lower {
                found.warnings.push(format!(
                    "scale {}: the verified bound {g} (design for scale {from}) is below the certified lower bound {lower}: the solver's infeasibility certificate is contradicted",
                    p.scale
                ));
            }
        }
    }
    found
}

fn status_name(p: &SweepPoint) -> String {
    serde_json::to_value(p.status)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{examples::scalar_plant, PlantDirection, UncertainParameter};
    use crate::synth::SynthStatus;
    use nalgebra::dmatrix;

    /// `x' = δ x + w + u`, `z = [x; u]`, δ ∈ [−0.5, 0.5]·scale. With `u = −k x` the closed loop
    /// is `x' = (δ − k) x + w`, `z = [1; −k] x`, so `‖T‖∞ = √(1 + k²)/(k − δ)`, worst at δ = hi.
    fn plant() -> UncertainPlant {
        UncertainPlant::new(
            scalar_plant(0.0, 1.0),
            vec![UncertainParameter {
                name: "a".into(),
                lo: -0.5,
                hi: 0.5,
                direction: PlantDirection {
                    a: Some(dmatrix![1.0]),
                    ..PlantDirection::default()
                },
            }],
        )
        .unwrap()
    }

    fn norm(k: f64, scale: f64) -> f64 {
        (1.0 + k * k).sqrt() / (k - 0.5 * scale)
    }

    fn point(scale: f64, k: f64, gamma: f64) -> SweepPoint {
        SweepPoint {
            scale,
            status: SynthStatus::Feasible,
            gamma: Some(gamma),
            gamma_best: Some(gamma),
            gamma_lower: None,
            verified_norm: Some(norm(k, scale)),
            gamma_bound: None,
            bound_from: None,
            bound_norm: None,
            solves: 1,
            seconds: 0.0,
            message: String::new(),
            k: Some(dmatrix![k]),
        }
    }

    #[test]
    fn worst_norm_is_the_known_closed_loop_norm() {
        for (k, scale) in [(2.0, 1.0), (3.0, 0.4), (1.0, 1.5)] {
            let n = worst_norm(&plant().scaled_box(scale), &dmatrix![k], Method::Hinf).unwrap();
            assert!((n - norm(k, scale)).abs() <= 1e-8 * n, "{k} {scale}: {n}");
        }
        // k = 0.2 < δ_max = 0.5: unstable at the upper vertex.
        assert_eq!(worst_norm(&plant(), &dmatrix![0.2], Method::Hinf), None);
    }

    #[test]
    fn a_larger_scale_design_bounds_the_smaller_scales() {
        // Scale 1 designed with k = 2 (γ = its true norm √5/1.5); scale 0.5's own design is poor
        // (k = 0.5, norm √1.25/0.25 ≈ 4.47); scale 0.2's (k = 2 too, √5/1.9 ≈ 1.18) is its own.
        let g1 = norm(2.0, 1.0);
        let mut points = vec![
            point(0.2, 2.0, norm(2.0, 0.2)),
            point(0.5, 0.5, norm(0.5, 0.5)),
            point(1.0, 2.0, g1),
        ];
        let f = inherit_bounds(&plant(), &mut points, Method::Hinf, 1e-3);
        assert!(f.warnings.is_empty(), "{:?}", f.warnings);
        let bounds: Vec<_> = points
            .iter()
            .map(|p| (p.gamma_bound, p.bound_from))
            .collect();
        assert_eq!(
            bounds,
            vec![
                (Some(norm(2.0, 0.2)), Some(0.2)),
                (Some(g1), Some(1.0)),
                (Some(g1), Some(1.0))
            ]
        );
        // The inherited gain re-analysed at scale 0.5: its own (smaller) norm there.
        let n = points[1].bound_norm.unwrap();
        assert!((n - norm(2.0, 0.5)).abs() <= 1e-8 * n && n < g1, "{n}");
        assert_eq!(f.notes.len(), 1, "{:?}", f.notes);
        assert!(
            matches!(
                f.notes[0],
                SweepNote::LargerBoxTighter { scale, from, .. } if scale == 0.5 && from == 1.0
            ),
            "{:?}",
            f.notes
        );
        let json = serde_json::to_value(&f.notes[0]).unwrap();
        assert_eq!(json["code"], "larger_box_tighter");
        assert_eq!(json["text"], f.notes[0].to_string());
    }

    #[test]
    fn contradictions_are_warnings() {
        // A claimed γ = 1.3 below the gain's true norm on its own box (√5/1.5 ≈ 1.49) is caught
        // where a smaller scale inherits it: at scale 0.99 the gain's norm is √5/1.505 ≈ 1.486.
        let mut points = vec![point(0.99, 0.5, 100.0), point(1.0, 2.0, 1.3)];
        let f = inherit_bounds(&plant(), &mut points, Method::Hinf, 1e-3);
        assert_eq!(f.warnings.len(), 1, "{:?}", f.warnings);
        assert!(
            f.warnings[0].contains("above its verified bound"),
            "{:?}",
            f.warnings
        );
        // A bound below a certified lower bound.
        let mut points = vec![
            point(0.5, 0.5, norm(0.5, 0.5)),
            point(1.0, 2.0, norm(2.0, 1.0)),
        ];
        points[0].gamma_lower = Some(1.6);
        let f = inherit_bounds(&plant(), &mut points, Method::Hinf, 1e-3);
        assert_eq!(f.warnings.len(), 1, "{:?}", f.warnings);
        assert!(
            f.warnings[0].contains("certified lower bound"),
            "{:?}",
            f.warnings
        );
    }
}
