//! The largest box a fixed gain really covers: the scale s of the box (about δ = 0, as
//! [`crate::plant::UncertainPlant::scaled_box`]) up to which every closed loop is stable, bracketed
//! from both sides.
//!
//! * **Not covered** (`unstable_scale`): the multi-start abscissa search of
//!   `src/analysis/worst_case.rs` on the box at the largest scale asked finds a δ whose closed loop
//!   is not stable; the segment from δ = 0 (stable, else the scale is 0) to it is then cut at
//!   its exact first stability crossing t* (`src/analysis/crossing.rs`), and the point just past
//!   it, confirmed not stable, gives the smaller scale `g(t* δ)`, where
//!   `g(δ) = max_j δ_j / hi_j (δ_j > 0), δ_j / lo_j (δ_j < 0)` is the smallest scale whose box
//!   holds δ. The search is repeated on the box just inside that scale until it finds nothing
//!   (at most [`MAX_REFINEMENTS`] times).
//! * **Covered** (`certified_scale`): bisection on s (to `rtol`, relative) of the verified
//!   stability LMIs at decay rate 0 (`src/analysis/robust_lmi.rs`), first the common-P one
//!   (`common_scale`: time-varying parameters too), then the vertex-P one above it. Both are
//!   monotone in s (a certificate for a box restricts to every smaller box).

use super::affine_loop::AffineLoop;
use super::crossing::first_crossing;
use super::eigen::Spectrum;
use super::robust_lmi::{
    AnalysisCoordinates, CertificateKind, VertexLoops, MAX_COMMON_VERTICES, MAX_SLACK_VERTICES,
};
use super::worst_case::{search_abscissa, WorstCaseError, WorstCaseOptions, WorstCaseStats};
use crate::plant::UncertainPlant;
use nalgebra::DMatrix;
use serde::Serialize;
use std::time::Instant;

/// Most repetitions of the search on a shrinking box.
pub const MAX_REFINEMENTS: usize = 8;

/// Settings of [`covered_box`].
#[derive(Debug, Clone, PartialEq)]
pub struct CoveredBoxOptions {
    /// The largest scale examined (the box at this scale is searched first).
    pub max_scale: f64,
    /// Relative width at which the bisections stop (default 1e-2).
    pub rtol: f64,
    /// Solve the vertex-P LMIs above the common-P limit (default true).
    pub vertex_certificate: bool,
    /// The searches' settings (starts, seed, ascents, deadline).
    pub search: WorstCaseOptions,
}

impl Default for CoveredBoxOptions {
    fn default() -> Self {
        CoveredBoxOptions {
            max_scale: 2.0,
            rtol: 1e-2,
            vertex_certificate: true,
            search: WorstCaseOptions::default(),
        }
    }
}

/// How far a gain's robust stability reaches.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoveredBox {
    /// The largest scale at which a verified certificate proves every closed loop of the box
    /// stable (constant parameters); `None` when none was found.
    pub certified_scale: Option<f64>,
    /// The certificate of `certified_scale`.
    pub certified_by: Option<CertificateKind>,
    /// The largest scale with a common-P certificate (time-varying parameters too).
    pub common_scale: Option<f64>,
    /// The smallest scale whose box holds a δ with a closed loop that is not stable, found;
    /// `None` when no such δ was found up to `max_scale`.
    pub unstable_scale: Option<f64>,
    /// That δ.
    pub unstable_delta: Option<Vec<f64>>,
    /// The largest scale examined.
    pub max_scale: f64,
    /// The bisections' relative width.
    pub rtol: f64,
    /// Effort.
    pub stats: WorstCaseStats,
}

/// The smallest scale s whose box `[s lo, s hi]` holds δ.
pub fn box_gauge(plant: &UncertainPlant, delta: &[f64]) -> f64 {
    plant
        .parameters
        .iter()
        .zip(delta)
        .map(|(p, &d)| {
            if d > 0.0 && p.hi > 0.0 {
                d / p.hi
            } else if d < 0.0 && p.lo < 0.0 {
                d / p.lo
            } else if d == 0.0 {
                0.0
            } else {
                f64::INFINITY
            }
        })
        .fold(0.0, f64::max)
}

/// Brackets the largest box scale at which `k` keeps every closed loop stable (module docs).
pub fn covered_box(
    plant: &UncertainPlant,
    k: &DMatrix<f64>,
    options: &CoveredBoxOptions,
) -> Result<CoveredBox, WorstCaseError> {
    if !(options.max_scale > 0.0 && options.max_scale.is_finite()) {
        return Err(WorstCaseError::InvalidOption {
            name: "max_scale",
            expected: "positive and finite",
            value: options.max_scale,
        });
    }
    if !(options.rtol > 0.0 && options.rtol < 1.0) {
        return Err(WorstCaseError::InvalidOption {
            name: "rtol",
            expected: "in (0, 1)",
            value: options.rtol,
        });
    }
    super::worst_case::check_inputs(plant, k)?;
    let started = Instant::now();
    let deadline = options.search.deadline;
    let expired = || deadline.is_some_and(|d| Instant::now() >= d);
    let mut stats = WorstCaseStats::default();
    let family = AffineLoop::new(plant, k);
    let nominal = vec![0.0; plant.n_parameters()];
    let nominal_stable = Spectrum::of(&family.a_at(&nominal))
        .map(|s| s.is_stable())
        .unwrap_or(false);

    // Not covered: the smallest scale with a destabilising δ found.
    let (mut unstable_scale, mut unstable_delta) = (None, None);
    if !nominal_stable {
        (unstable_scale, unstable_delta) = (Some(0.0), Some(nominal.clone()));
    } else {
        let mut scale = options.max_scale;
        for _ in 0..MAX_REFINEMENTS {
            if expired() {
                break;
            }
            let found = search_abscissa(&family.scaled(scale), &options.search, &mut stats)?;
            if found.spectrum.is_stable() {
                break;
            }
            let (g, d) = cut_at_crossing(&family, plant, &found.delta);
            if unstable_scale.is_some_and(|u: f64| g >= u) {
                break;
            }
            unstable_scale = Some(g);
            unstable_delta = Some(d);
            scale = g * (1.0 - 1e-6);
            if !(scale > 0.0) {
                break;
            }
        }
    }

    // Covered: bisection of the certificates below the unstable scale.
    let top = unstable_scale.unwrap_or(options.max_scale);
    let vertices = 1u64 << plant.n_parameters();
    let (mut common_scale, mut vertex_scale) = (None, None);
    if nominal_stable && vertices <= MAX_COMMON_VERTICES && family.n_states() > 0 {
        // Every probe is posed in coordinates recentred at the last common certificate found
        // (at first, at the nominal closed loop's Lyapunov matrix, the same for every scale).
        let mut coordinates = AnalysisCoordinates::recentred(&family);
        let mut holds = |kind: CertificateKind, s: f64, stats: &mut WorstCaseStats| {
            if expired() {
                return Ok(false);
            }
            stats.sdp_solves += 1;
            let loops = VertexLoops::in_coordinates(&family.scaled(s), coordinates.clone());
            match kind {
                CertificateKind::Common => match loops.common_certificate_at_zero(deadline)? {
                    Some(c) => {
                        coordinates = c;
                        Ok(true)
                    }
                    None => Ok(false),
                },
                CertificateKind::Vertex => loops.stable_at_zero(kind, deadline),
            }
        };
        common_scale = bisect(0.0, top, options.rtol, &mut |s| {
            holds(CertificateKind::Common, s, &mut stats)
        })?;
        if options.vertex_certificate && vertices <= MAX_SLACK_VERTICES {
            let lo = common_scale.unwrap_or(0.0);
            vertex_scale = bisect(lo, top, options.rtol, &mut |s| {
                holds(CertificateKind::Vertex, s, &mut stats)
            })?
            .filter(|v| common_scale.is_none_or(|c| *v > c));
        }
    } else if vertices > MAX_COMMON_VERTICES {
        stats.skipped = Some(format!(
            "no analysis LMI: {vertices} vertices (at most {MAX_COMMON_VERTICES})"
        ));
    }
    let (certified_scale, certified_by) = match (common_scale, vertex_scale) {
        (_, Some(v)) => (Some(v), Some(CertificateKind::Vertex)),
        (Some(c), None) => (Some(c), Some(CertificateKind::Common)),
        (None, None) => (None, None),
    };
    stats.deadline_hit |= expired();
    stats.seconds = started.elapsed().as_secs_f64();
    Ok(CoveredBox {
        certified_scale,
        certified_by,
        common_scale,
        unstable_scale,
        unstable_delta,
        max_scale: options.max_scale,
        rtol: options.rtol,
        stats,
    })
}

/// The destabilising point on the segment from δ = 0 to `delta` just past its first stability
/// crossing, with its box gauge; `delta` itself when no crossing is found before it.
fn cut_at_crossing(family: &AffineLoop, plant: &UncertainPlant, delta: &[f64]) -> (f64, Vec<f64>) {
    let zero = vec![0.0; delta.len()];
    let a0 = family.a_at(&zero);
    let d = family.a_at(delta) - &a0;
    if let Ok(Some(t)) = first_crossing(&a0, &d, 1.0) {
        for step in [1e-12, 1e-10, 1e-8, 1e-6] {
            let tp = (t * (1.0 + step)).min(1.0);
            let candidate: Vec<f64> = delta.iter().map(|v| v * tp).collect();
            let stable = Spectrum::of(&family.a_at(&candidate))
                .map(|s| s.is_stable())
                .unwrap_or(true);
            if !stable {
                return (box_gauge(plant, &candidate), candidate);
            }
        }
    }
    (box_gauge(plant, delta), delta.to_vec())
}

/// The largest `s ∈ (lo, hi]` with `holds(s)` to relative width `rtol`, assuming `holds` is
/// monotone (true below some limit); `lo` itself (which holds or is 0) when nothing above it
/// does, `None` when that is 0 and nothing holds.
fn bisect<E>(
    lo: f64,
    hi: f64,
    rtol: f64,
    holds: &mut dyn FnMut(f64) -> Result<bool, E>,
) -> Result<Option<f64>, E> {
    if holds(hi)? {
        return Ok(Some(hi));
    }
    let (mut good, mut bad) = (lo, hi);
    if good <= 0.0 {
        // Find a holding scale below hi by halving, from the box's own scale 1 when it is below.
        let mut s = if hi > 1.0 { 1.0 } else { hi * 0.5 };
        loop {
            if s < hi * 1e-6 {
                return Ok(None);
            }
            if holds(s)? {
                good = s;
                break;
            }
            bad = s;
            s *= 0.5;
        }
    }
    while bad - good > rtol * good {
        let mid = 0.5 * (good + bad);
        if holds(mid)? {
            good = mid;
        } else {
            bad = mid;
        }
    }
    Ok(Some(good))
}
