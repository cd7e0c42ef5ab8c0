//! Worst-case analysis of a fixed gain over the whole parameter box, not only at its vertices.
//!
//! The worst closed-loop spectral abscissa `max_δ α(A(δ) − B2(δ) K)` and H∞ norm
//! `max_δ ‖T_zw(δ)‖∞` over the box can lie inside it (e.g. `A(δ) = [[δ − 0.8, 1 + 2δ],
//! [1 − 2δ, −δ − 0.8]]`: eigenvalues `−0.8 ± √(1 − 3δ²)`, −0.3 at both vertices of [−½, ½],
//! +0.2 at δ = 0). [`analyze_worst_case`] brackets each of them:
//!
//! * **lower bound**: the largest value found by a seeded multi-start local search over the box
//!   (`src/analysis/box_search.rs`: vertices, centre, face centres, edge midpoints, Halton
//!   points; projected ascent, then compass polish). For the abscissa the gradient is that of
//!   the rightmost eigenvalue, `∂λ/∂δ_j = yᴴ (A_j − B2_j K) x / (yᴴ x)` (x, y right and left
//!   eigenvectors; exact for a simple eigenvalue, the compass search takes over where
//!   eigenvalues coalesce); for the H∞ norm, forward differences of the tool's own norm
//!   (`src/analysis/hinf_norm.rs`). With one parameter the exact stability crossings of the
//!   segment are added (`src/analysis/crossing.rs`). Every lower bound is a value at a point of
//!   the box, reported with that δ.
//! * **upper bound**: the smaller of the verified common-P and vertex-P analysis-LMI bounds
//!   (`src/analysis/robust_lmi.rs`), each checked a posteriori in rounding-aware arithmetic.
//!
//! **Verdict** ([`Verdict`]): *not robustly stable* when the closed loop at the worst δ found is
//! not stable (unstable or marginal by the tolerance of `src/analysis/eigen.rs`): the δ is the
//! destabilising point. Else *robustly stable* when a certificate proves the abscissa below 0 —
//! for **time-varying** δ(t) too when it is the common-P one ([`ParameterVariation`]), for
//! **constant** δ only when just the vertex-P one does. Else *undecided* (the gap between the
//! bounds contains 0).

use super::affine_loop::AffineLoop;
use super::box_search::{maximize, Evaluation, SearchSettings};
use super::crossing::first_crossing;
use super::eigen::{rightmost_mode, Spectrum, Stability};
use super::error::AnalysisError;
use super::hinf_norm::hinf_norm;
use super::json::finite_or_null;
use super::norm::Norm;
use super::robust_lmi::{CertificateKind, VertexLoops, MAX_COMMON_VERTICES, MAX_SLACK_VERTICES};
use crate::lmi::LmiError;
use crate::plant::UncertainPlant;
use nalgebra::DMatrix;
use num_complex::Complex64;
use serde::{Serialize, Serializer};
use std::time::Instant;

/// Why a worst-case analysis could not be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum WorstCaseError {
    /// The gain or the plant is not usable (shape, NaN, too many parameters).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// An analysis LMI could not be formed or handed to the solver (a bug, not a verdict).
    #[error("the analysis LMI could not be formed: {0}")]
    Lmi(#[from] LmiError),
    /// An option is out of range.
    #[error("worst-case option {name} must be {expected}, found {value}")]
    InvalidOption {
        /// The option's name.
        name: &'static str,
        /// What it must be.
        expected: &'static str,
        /// The value given.
        value: f64,
    },
}

/// Settings of [`analyze_worst_case`].
#[derive(Debug, Clone, PartialEq)]
pub struct WorstCaseOptions {
    /// Quasi-random (Halton) starts of the searches (default 64).
    pub quasi_random_starts: usize,
    /// Seed of the Halton shift and of the vertex sample of large boxes (default 0).
    pub seed: u64,
    /// Local ascents of the abscissa search, from its best starts (default 32).
    pub ascents: usize,
    /// Local ascents of the H∞ search (default 8; each step costs p + 1 norm evaluations).
    pub hinf_ascents: usize,
    /// Bracket the worst H∞ norm too (default true).
    pub hinf: bool,
    /// With `hinf`: solve the bounded-real LMIs for a certified upper bound too (default true;
    /// on the 256-vertex TWIP boxes the common-P one takes ~20 s); without, the H∞ norm has its
    /// search lower bound only.
    pub hinf_certificate: bool,
    /// Solve the vertex-P (slack) LMIs besides the common-P ones (default true).
    pub vertex_certificate: bool,
    /// Relative width at which the bisection of the certified abscissa bound stops
    /// (default 1e-7).
    pub tolerance: f64,
    /// No new SDP or search step starts after this instant; the bounds found by then are
    /// reported (a lower bound stays a lower bound, an unverified level is no upper bound).
    pub deadline: Option<Instant>,
}

impl Default for WorstCaseOptions {
    fn default() -> Self {
        WorstCaseOptions {
            quasi_random_starts: 64,
            seed: 0,
            ascents: 32,
            hinf_ascents: 8,
            hinf: true,
            hinf_certificate: true,
            vertex_certificate: true,
            tolerance: 1e-7,
            deadline: None,
        }
    }
}

/// The verdict on robust stability over the box.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// A verified LMI certificate proves every closed loop of the box stable (see
    /// [`WorstCaseAnalysis::parameter_variation`] for which parameter variation it covers).
    RobustlyStable,
    /// A point of the box whose closed loop is not stable was found (the destabilising δ).
    NotRobustlyStable,
    /// Neither: the gap between the bounds contains 0.
    Undecided,
}

impl Verdict {
    /// `robustly_stable`, `not_robustly_stable` or `undecided`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::RobustlyStable => "robustly_stable",
            Verdict::NotRobustlyStable => "not_robustly_stable",
            Verdict::Undecided => "undecided",
        }
    }
}

/// Which parameter variation a stability certificate covers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ParameterVariation {
    /// Any δ(t) in the box, at any rate of variation (a common Lyapunov matrix).
    TimeVarying,
    /// Constant δ only (a Lyapunov matrix that depends on δ).
    Constant,
}

/// Bounds on the worst spectral abscissa over the box.
#[derive(Debug, Clone, PartialEq)]
pub struct AbscissaBounds {
    /// The largest abscissa found (at [`AbscissaBounds::delta`]).
    pub lower: f64,
    /// The δ of the lower bound.
    pub delta: Vec<f64>,
    /// The rightmost eigenvalue there.
    pub eigenvalue: Complex64,
    /// The stability class of the closed loop there.
    pub stability: Stability,
    /// The smaller verified bound, `None` without a certificate.
    pub upper: Option<f64>,
    /// The certificate of `upper`.
    pub upper_from: Option<CertificateKind>,
    /// The verified common-P bound (time-varying parameters too).
    pub common_upper: Option<f64>,
    /// The verified vertex-P bound (constant parameters).
    pub vertex_upper: Option<f64>,
    /// The worst abscissa over the vertices alone (the vertex check).
    pub vertex_max: f64,
}

/// Bounds on the worst H∞ norm over the box.
#[derive(Debug, Clone, PartialEq)]
pub struct HinfBounds {
    /// The largest norm found (+∞ with the reason when a δ with an unstable or marginal loop
    /// was found).
    pub lower: Norm,
    /// The δ of the lower bound.
    pub delta: Vec<f64>,
    /// The peak frequency of the norm there (rad/s; `None` when not finite).
    pub peak_frequency: Option<f64>,
    /// The smaller verified bound.
    pub upper: Option<f64>,
    /// The certificate of `upper`.
    pub upper_from: Option<CertificateKind>,
    /// The verified common-P bound (an L2-gain bound for time-varying parameters too).
    pub common_upper: Option<f64>,
    /// The verified vertex-P bound (constant parameters).
    pub vertex_upper: Option<f64>,
}

/// Effort of one analysis.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct WorstCaseStats {
    /// Starting points evaluated (both searches).
    pub starts: usize,
    /// Local ascents run.
    pub ascents: usize,
    /// Function evaluations (eigenvalue problems and H∞ norms).
    pub evaluations: usize,
    /// SDPs solved.
    pub sdp_solves: usize,
    /// Wall-clock seconds.
    pub seconds: f64,
    /// Whether the deadline cut the analysis short.
    pub deadline_hit: bool,
    /// Why a certificate was not attempted (too many vertices), if so.
    pub skipped: Option<String>,
}

/// The worst case of a gain over the box: bounds, worst δ, verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstCaseAnalysis {
    /// Bounds on the worst spectral abscissa.
    pub spectral_abscissa: AbscissaBounds,
    /// Bounds on the worst H∞ norm (`None` when not asked).
    pub hinf_norm: Option<HinfBounds>,
    /// The verdict on robust stability.
    pub verdict: Verdict,
    /// For [`Verdict::RobustlyStable`]: what the certificate covers.
    pub parameter_variation: Option<ParameterVariation>,
    /// Effort.
    pub stats: WorstCaseStats,
}

/// The gain's checks shared with [`super::analyze_gain`]: shape, finiteness, parameter count.
pub(crate) fn check_inputs(plant: &UncertainPlant, k: &DMatrix<f64>) -> Result<(), AnalysisError> {
    let parameters = plant.n_parameters();
    let max = crate::plant::MAX_ENUMERATED_PARAMETERS;
    if parameters > max {
        return Err(AnalysisError::TooManyVertices { parameters, max });
    }
    let expected = (plant.nominal.n_inputs(), plant.nominal.n_states());
    if (k.nrows(), k.ncols()) != expected {
        return Err(AnalysisError::WrongGainShape {
            expected,
            found: (k.nrows(), k.ncols()),
        });
    }
    if let Some((index, &value)) = k.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        let (row, col) = (index % k.nrows(), index / k.nrows());
        return Err(AnalysisError::NonFiniteGain { row, col, value });
    }
    let finite = |m: &DMatrix<f64>| m.iter().all(|v| v.is_finite());
    let directions_finite = plant.parameters.iter().all(|p| {
        let d = &p.direction;
        p.lo.is_finite()
            && p.hi.is_finite()
            && [&d.a, &d.b1, &d.b2, &d.c1, &d.d11, &d.d12]
                .iter()
                .all(|m| m.as_ref().is_none_or(finite))
    });
    if !plant.nominal.is_finite() || !directions_finite {
        return Err(AnalysisError::NonFinitePlant);
    }
    Ok(())
}

/// The spectral abscissa at δ with its gradient (module docs).
pub(crate) fn abscissa_evaluation(family: &AffineLoop, delta: &[f64]) -> Evaluation {
    let a = family.a_at(delta);
    match rightmost_mode(&a) {
        Ok(Some((lambda, x, y))) => {
            let denom = y.dotc(&x);
            let gradient = (denom.norm() > 0.0).then(|| {
                family
                    .a
                    .directions
                    .iter()
                    .map(|d| {
                        let dx = d.map(Complex64::from) * &x;
                        (y.dotc(&dx) / denom).re
                    })
                    .collect()
            });
            Evaluation {
                value: lambda.re,
                gradient,
            }
        }
        Ok(None) => Evaluation {
            value: f64::NEG_INFINITY,
            gradient: None,
        },
        Err(_) => Evaluation {
            value: f64::NAN,
            gradient: None,
        },
    }
}

/// The closed loop's spectrum at δ.
fn spectrum_at(family: &AffineLoop, delta: &[f64]) -> Result<Spectrum, AnalysisError> {
    Spectrum::of(&family.a_at(delta)).map_err(|source| AnalysisError::Eigenvalues {
        point: format!("delta = {delta:?}"),
        source,
    })
}

/// The worst abscissa search on `family`'s box: the best δ, its spectrum and the vertex maximum.
pub(crate) struct AbscissaSearch {
    pub delta: Vec<f64>,
    pub spectrum: Spectrum,
    pub vertex_max: f64,
}

pub(crate) fn search_abscissa(
    family: &AffineLoop,
    options: &WorstCaseOptions,
    stats: &mut WorstCaseStats,
) -> Result<AbscissaSearch, AnalysisError> {
    let settings = SearchSettings {
        quasi_random: options.quasi_random_starts,
        seed: options.seed,
        ascents: options.ascents,
        max_steps: 200,
        polish: true,
        deadline: options.deadline,
    };
    let f = |d: &[f64]| abscissa_evaluation(family, d);
    let found = maximize(&family.lo, &family.hi, &f, &settings);
    stats.starts += found.starts;
    stats.ascents += found.ascents;
    stats.evaluations += found.evaluations;
    stats.deadline_hit |= found.deadline_hit;
    let mut delta = found.delta;
    let mut spectrum = spectrum_at(family, &delta)?;
    // One parameter: the exact crossings of the segment from the centre to either end.
    if family.n_parameters() == 1 && spectrum.is_stable() {
        let centre = family.centre();
        if spectrum_at(family, &centre)?.is_stable() {
            let a0 = family.a_at(&centre);
            let d = &family.a.directions[0];
            for (end, sign) in [(family.hi[0], 1.0), (family.lo[0], -1.0)] {
                let reach = (end - centre[0]).abs();
                if let Ok(Some(t)) = first_crossing(&a0, &(d * sign), reach) {
                    // Just past the crossing (or at it, at the end of the box): not stable.
                    for step in [1e-12, 1e-10, 1e-8, 0.0] {
                        let t_past = (t * (1.0 + step)).min(reach);
                        let candidate = vec![centre[0] + sign * t_past];
                        let s = spectrum_at(family, &candidate)?;
                        if !s.is_stable() {
                            delta = candidate;
                            spectrum = s;
                            break;
                        }
                    }
                    stats.evaluations += 1;
                }
                if !spectrum.is_stable() {
                    break;
                }
            }
        }
    }
    let count = 1u64 << family.n_parameters();
    let vertex_max = (0..count.min(super::box_search::MAX_VERTEX_STARTS))
        .map(|i| abscissa_evaluation(family, &family.vertex_delta(i)).value)
        .fold(f64::NEG_INFINITY, f64::max);
    Ok(AbscissaSearch {
        delta,
        spectrum,
        vertex_max,
    })
}

fn norm_value(n: &Norm) -> f64 {
    match n {
        Norm::Finite(v) => *v,
        Norm::Infinite(_) => f64::INFINITY,
        Norm::Failed(_) => f64::NAN,
    }
}

/// Brackets the worst spectral abscissa and H∞ norm of `u = −K x` over the whole box and gives
/// the verdict on robust stability (module docs).
///
/// ```
/// use lmisyn::analysis::{analyze_worst_case, Verdict, WorstCaseOptions};
/// use lmisyn::prelude::*;
/// use nalgebra::DMatrix;
///
/// // A(δ) = [[δ − 0.8, 1 + 2δ], [1 − 2δ, −δ − 0.8]], δ ∈ [−½, ½] (B2 = 0, K = 0): eigenvalues
/// // −0.8 ± √(1 − 3δ²), −0.3 at both vertices but +0.2 at δ = 0.
/// let problem = Problem::from_toml_str(r#"
///     [plant]
///     A = [[-0.8, 1.0], [1.0, -0.8]]
///     B1 = [[1.0], [0.0]]
///     B2 = [[0.0], [0.0]]
///     C1 = [[1.0, 0.0]]
///     D12 = [[0.0]]
///     [[uncertainty]]
///     name = "d"
///     range = [-0.5, 0.5]
///     A = [[1.0, 2.0], [-2.0, -1.0]]
/// "#, "interior.toml")?;
/// let k = DMatrix::zeros(1, 2);
/// let vertices = analyze_gain(&problem.plant, &k)?;
/// assert!(vertices.worst.max_real_eig.value < 0.0); // the vertex check passes
/// let wc = analyze_worst_case(&problem.plant, &k, &WorstCaseOptions::default())?;
/// assert_eq!(wc.verdict, Verdict::NotRobustlyStable);
/// assert!((wc.spectral_abscissa.lower - 0.2).abs() < 1e-9);
/// assert!(wc.spectral_abscissa.delta[0].abs() < 1e-3);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn analyze_worst_case(
    plant: &UncertainPlant,
    k: &DMatrix<f64>,
    options: &WorstCaseOptions,
) -> Result<WorstCaseAnalysis, WorstCaseError> {
    if !(options.tolerance > 0.0 && options.tolerance < 1.0) {
        return Err(WorstCaseError::InvalidOption {
            name: "tolerance",
            expected: "in (0, 1)",
            value: options.tolerance,
        });
    }
    check_inputs(plant, k)?;
    let started = Instant::now();
    let family = AffineLoop::new(plant, k);
    let mut stats = WorstCaseStats::default();
    let found = search_abscissa(&family, options, &mut stats)?;
    let eigenvalue = found
        .spectrum
        .eigenvalues
        .first()
        .copied()
        .unwrap_or(Complex64::new(f64::NEG_INFINITY, 0.0));
    let mut abscissa = AbscissaBounds {
        lower: found.spectrum.abscissa,
        delta: found.delta.clone(),
        eigenvalue,
        stability: found.spectrum.stability,
        upper: None,
        upper_from: None,
        common_upper: None,
        vertex_upper: None,
        vertex_max: found.vertex_max,
    };
    let unstable_found = !found.spectrum.is_stable();
    let vertices = 1u64 << family.n_parameters();
    let expired = || options.deadline.is_some_and(|d| Instant::now() >= d);
    let loops = if vertices <= MAX_COMMON_VERTICES && family.n_states() > 0 {
        Some(VertexLoops::of(&family))
    } else {
        stats.skipped = Some(format!(
            "no analysis LMI: {vertices} vertices (at most {MAX_COMMON_VERTICES})"
        ));
        None
    };
    let slack_allowed = vertices <= MAX_SLACK_VERTICES && options.vertex_certificate;
    if let Some(l) = &loops {
        let lower = abscissa.lower;
        abscissa.common_upper = l.abscissa_bound(
            CertificateKind::Common,
            lower,
            None,
            options.tolerance,
            options.deadline,
            &mut stats.sdp_solves,
        )?;
        let gap_left = abscissa
            .common_upper
            .is_none_or(|u| u - lower > options.tolerance * lower.abs().max(1e-12));
        if slack_allowed && !unstable_found && gap_left && !expired() {
            abscissa.vertex_upper = l.abscissa_bound(
                CertificateKind::Vertex,
                lower,
                abscissa.common_upper,
                options.tolerance,
                options.deadline,
                &mut stats.sdp_solves,
            )?;
        }
        (abscissa.upper, abscissa.upper_from) =
            smaller(abscissa.common_upper, abscissa.vertex_upper);
    }
    if vertices > MAX_SLACK_VERTICES && options.vertex_certificate && stats.skipped.is_none() {
        stats.skipped = Some(format!(
            "no vertex-P LMI: {vertices} vertices (at most {MAX_SLACK_VERTICES})"
        ));
    }
    let common_stable = abscissa.common_upper.is_some_and(|u| u < 0.0);
    let vertex_stable = abscissa.vertex_upper.is_some_and(|u| u < 0.0);
    let (verdict, parameter_variation) = if unstable_found {
        (Verdict::NotRobustlyStable, None)
    } else if common_stable {
        (
            Verdict::RobustlyStable,
            Some(ParameterVariation::TimeVarying),
        )
    } else if vertex_stable {
        (Verdict::RobustlyStable, Some(ParameterVariation::Constant))
    } else {
        (Verdict::Undecided, None)
    };

    let hinf_norm = if options.hinf {
        Some(hinf_bounds(
            &family,
            &found,
            loops.as_ref(),
            (common_stable, vertex_stable && slack_allowed),
            options,
            &mut stats,
        )?)
    } else {
        None
    };
    stats.deadline_hit |= expired();
    stats.seconds = started.elapsed().as_secs_f64();
    Ok(WorstCaseAnalysis {
        spectral_abscissa: abscissa,
        hinf_norm,
        verdict,
        parameter_variation,
        stats,
    })
}

/// The smaller of two optional bounds with its certificate.
fn smaller(common: Option<f64>, vertex: Option<f64>) -> (Option<f64>, Option<CertificateKind>) {
    match (common, vertex) {
        (Some(c), Some(v)) if v < c => (Some(v), Some(CertificateKind::Vertex)),
        (Some(c), _) => (Some(c), Some(CertificateKind::Common)),
        (None, Some(v)) => (Some(v), Some(CertificateKind::Vertex)),
        (None, None) => (None, None),
    }
}

fn hinf_bounds(
    family: &AffineLoop,
    found: &AbscissaSearch,
    loops: Option<&VertexLoops>,
    (common_stable, vertex_stable): (bool, bool),
    options: &WorstCaseOptions,
    stats: &mut WorstCaseStats,
) -> Result<HinfBounds, WorstCaseError> {
    let mut bounds = if !found.spectrum.is_stable() {
        // The destabilising δ: the norm is +∞ there.
        let h = hinf_norm(&family.at(&found.delta));
        HinfBounds {
            lower: h.norm,
            delta: found.delta.clone(),
            peak_frequency: h.peak_frequency,
            upper: None,
            upper_from: None,
            common_upper: None,
            vertex_upper: None,
        }
    } else {
        let settings = SearchSettings {
            quasi_random: options.quasi_random_starts,
            seed: options.seed,
            ascents: options.hinf_ascents,
            max_steps: 100,
            polish: false,
            deadline: options.deadline,
        };
        let f = |d: &[f64]| Evaluation {
            value: norm_value(&hinf_norm(&family.at(d)).norm),
            gradient: None,
        };
        let r = maximize(&family.lo, &family.hi, &f, &settings);
        stats.starts += r.starts;
        stats.ascents += r.ascents;
        stats.evaluations += r.evaluations;
        stats.deadline_hit |= r.deadline_hit;
        let h = hinf_norm(&family.at(&r.delta));
        HinfBounds {
            lower: h.norm,
            delta: r.delta,
            peak_frequency: h.peak_frequency,
            upper: None,
            upper_from: None,
            common_upper: None,
            vertex_upper: None,
        }
    };
    if let Some(l) = loops.filter(|_| options.hinf_certificate) {
        if common_stable {
            stats.sdp_solves += 1;
            bounds.common_upper = l.hinf_bound(CertificateKind::Common, options.deadline)?;
        }
        let lower = bounds.lower.value().unwrap_or(f64::INFINITY);
        let gap_left = bounds
            .common_upper
            .is_none_or(|u| u - lower > 1e-6 * lower.max(f64::MIN_POSITIVE));
        if (vertex_stable || common_stable) && options.vertex_certificate && gap_left {
            stats.sdp_solves += 1;
            bounds.vertex_upper = l.hinf_bound(CertificateKind::Vertex, options.deadline)?;
        }
        (bounds.upper, bounds.upper_from) = smaller(bounds.common_upper, bounds.vertex_upper);
    }
    Ok(bounds)
}

// ---------------------------------------------------------------------------------------------
// JSON (docs/contracts.md#analyze): worst_case: {spectral_abscissa: {lower, upper, delta, …},
// hinf_norm: {lower, upper, delta, …}, verdict, parameter_variation, stats}.

#[derive(Serialize)]
struct AbscissaWire<'a> {
    #[serde(serialize_with = "finite_or_null")]
    lower: f64,
    upper: Option<f64>,
    delta: &'a [f64],
    #[serde(serialize_with = "super::json::complex_pair")]
    eigenvalue: &'a Complex64,
    stability: Stability,
    upper_from: Option<&'static str>,
    common_upper: Option<f64>,
    vertex_upper: Option<f64>,
    #[serde(serialize_with = "finite_or_null")]
    vertex_max: f64,
}

#[derive(Serialize)]
struct HinfWire<'a> {
    lower: Norm,
    lower_reason: Option<&'static str>,
    upper: Option<f64>,
    delta: &'a [f64],
    peak_frequency: Option<f64>,
    upper_from: Option<&'static str>,
    common_upper: Option<f64>,
    vertex_upper: Option<f64>,
}

#[derive(Serialize)]
struct WorstCaseWire<'a> {
    spectral_abscissa: AbscissaWire<'a>,
    hinf_norm: Option<HinfWire<'a>>,
    verdict: Verdict,
    parameter_variation: Option<ParameterVariation>,
    destabilizing_delta: Option<&'a [f64]>,
    stats: &'a WorstCaseStats,
}

impl Serialize for WorstCaseAnalysis {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let a = &self.spectral_abscissa;
        WorstCaseWire {
            spectral_abscissa: AbscissaWire {
                lower: a.lower,
                upper: a.upper,
                delta: &a.delta,
                eigenvalue: &a.eigenvalue,
                stability: a.stability,
                upper_from: a.upper_from.map(CertificateKind::name),
                common_upper: a.common_upper,
                vertex_upper: a.vertex_upper,
                vertex_max: a.vertex_max,
            },
            hinf_norm: self.hinf_norm.as_ref().map(|h| HinfWire {
                lower: h.lower,
                lower_reason: h.lower.reason(),
                upper: h.upper,
                delta: &h.delta,
                peak_frequency: h.peak_frequency.filter(|w| w.is_finite()),
                upper_from: h.upper_from.map(CertificateKind::name),
                common_upper: h.common_upper,
                vertex_upper: h.vertex_upper,
            }),
            verdict: self.verdict,
            parameter_variation: self.parameter_variation,
            destabilizing_delta: (self.verdict == Verdict::NotRobustlyStable)
                .then_some(a.delta.as_slice()),
            stats: &self.stats,
        }
        .serialize(serializer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::{Plant, PlantDirection, UncertainParameter};

    fn m(r: usize, c: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(r, c, v)
    }

    /// `x' = (A0 + δ A1) x + w`, z = x, B2 = 0, δ ∈ [lo, hi].
    pub(crate) fn two_state(a0: &[f64], a1: &[f64], lo: f64, hi: f64) -> UncertainPlant {
        let nominal = Plant::new(
            m(2, 2, a0),
            DMatrix::identity(2, 2),
            m(2, 1, &[0.0, 0.0]),
            DMatrix::identity(2, 2),
            None,
            m(2, 1, &[0.0, 0.0]),
        )
        .unwrap();
        let p = UncertainParameter {
            name: "d".into(),
            lo,
            hi,
            direction: PlantDirection {
                a: Some(m(2, 2, a1)),
                ..Default::default()
            },
        };
        UncertainPlant::new(nominal, vec![p]).unwrap()
    }

    const A1: [f64; 4] = [1.0, 2.0, -2.0, -1.0];

    /// The interior-worst example: eigenvalues −0.8 ± √(1 − 3δ²) (trace −1.6, determinant
    /// 3δ² − 0.36): −0.3 at both vertices of [−½, ½], +0.2 at δ = 0. The vertex check passes;
    /// the whole-box analysis finds δ = 0 and the verdict "not robustly stable".
    #[test]
    fn interior_worst_case_is_found_where_the_vertex_check_passes() {
        let plant = two_state(&[-0.8, 1.0, 1.0, -0.8], &A1, -0.5, 0.5);
        let k = DMatrix::zeros(1, 2);
        let vertices = crate::analysis::analyze_gain(&plant, &k).unwrap();
        assert!(vertices.closed_loop.iter().all(|p| p.spectrum.is_stable()));
        assert!((vertices.worst.max_real_eig.value + 0.3).abs() < 1e-12);
        let r = analyze_worst_case(&plant, &k, &WorstCaseOptions::default()).unwrap();
        assert_eq!(r.verdict, Verdict::NotRobustlyStable);
        let a = &r.spectral_abscissa;
        assert!(
            (a.lower - 0.2).abs() < 1e-9 && a.delta[0].abs() < 1e-3,
            "{a:?}"
        );
        assert!((a.vertex_max + 0.3).abs() < 1e-12);
        // The certified bound is sound (≥ 0.2) and, here, tight.
        let u = a.upper.unwrap();
        assert!((0.2..0.2 + 1e-6).contains(&u), "{u}");
        assert_eq!(r.hinf_norm.unwrap().lower.value(), None);
    }

    /// The same family shifted by −0.3 I: eigenvalues −1.1 ± √(1 − 3δ²), worst −0.1 at δ = 0;
    /// there A(0) = [[−1.1, 1], [1, −1.1]] is symmetric, so ‖(sI − A(0))⁻¹‖∞ = 1/0.1 = 10
    /// (B = C = I). Both bounds bracket −0.1 and 10 to 1e-6, with a common P (time-varying
    /// parameters covered).
    #[test]
    fn a_stable_interior_worst_case_is_bracketed_to_1e6() {
        let plant = two_state(&[-1.1, 1.0, 1.0, -1.1], &A1, -0.5, 0.5);
        let r = analyze_worst_case(&plant, &DMatrix::zeros(1, 2), &WorstCaseOptions::default())
            .unwrap();
        assert_eq!(r.verdict, Verdict::RobustlyStable);
        assert_eq!(r.parameter_variation, Some(ParameterVariation::TimeVarying));
        let a = &r.spectral_abscissa;
        assert!((a.lower + 0.1).abs() < 1e-9, "{a:?}");
        let u = a.upper.unwrap();
        assert!((-0.1..-0.1 + 1e-6).contains(&u), "{u}");
        let h = r.hinf_norm.unwrap();
        let lower = h.lower.value().unwrap();
        assert!((lower - 10.0).abs() < 1e-8, "{h:?}");
        let upper = h.upper.unwrap();
        assert!((10.0..10.0 + 1e-6).contains(&upper), "{upper}");
    }

    /// Oscillator with uncertain stiffness, `A(δ) = [[−ε, 1], [−k, −ε]]`, k = 2.5 + 1.5δ ∈ [1, 4],
    /// ε = 0.1: eigenvalues −ε ± i√k, so the worst abscissa is −0.1 for every constant δ. The
    /// energy `P(k) = diag(k, 1)` (affine in k) gives `AᵀP + PA = −2ε P`: a vertex-dependent
    /// certificate reaches −0.1, while switching between the stiffnesses can pump energy: no
    /// common P proves −0.1 (here not even stability). With `B = [0; 1]`, `C = [1, 0]`:
    /// `T(s) = 1/(s² + 2εs + ε² + k)`, `‖T‖∞ = 1/(2ε√k)` (for `k > ε²`), worst 5 at k = 1
    /// (δ = −1), at ω = √(k − ε²).
    #[test]
    fn vertex_certificate_is_tight_where_the_common_one_is_conservative() {
        let nominal = Plant::new(
            m(2, 2, &[-0.1, 1.0, -2.5, -0.1]),
            m(2, 1, &[0.0, 1.0]),
            m(2, 1, &[0.0, 0.0]),
            m(1, 2, &[1.0, 0.0]),
            None,
            m(1, 1, &[0.0]),
        )
        .unwrap();
        let p = UncertainParameter {
            name: "d".into(),
            lo: -1.0,
            hi: 1.0,
            direction: PlantDirection {
                a: Some(m(2, 2, &[0.0, 0.0, -1.5, 0.0])),
                ..Default::default()
            },
        };
        let plant = UncertainPlant::new(nominal, vec![p]).unwrap();
        let r = analyze_worst_case(&plant, &DMatrix::zeros(1, 2), &WorstCaseOptions::default())
            .unwrap();
        let a = &r.spectral_abscissa;
        assert!((a.lower + 0.1).abs() < 1e-12, "{a:?}");
        assert!(a.common_upper.is_none_or(|c| c > -0.1 + 1e-2), "{a:?}");
        let v = a.vertex_upper.unwrap();
        assert!((-0.1..-0.1 + 1e-6).contains(&v), "{v}");
        assert_eq!(r.verdict, Verdict::RobustlyStable);
        assert_eq!(r.parameter_variation, Some(ParameterVariation::Constant));
        let h = r.hinf_norm.unwrap();
        assert!((h.lower.value().unwrap() - 5.0).abs() < 1e-9 && h.delta == vec![-1.0]);
        assert!((h.peak_frequency.unwrap() - 0.99f64.sqrt()).abs() < 1e-6);
        let upper = h.upper.unwrap();
        assert!((5.0..5.0 + 1e-6).contains(&upper), "{upper}");
        assert_eq!(h.upper_from, Some(CertificateKind::Vertex));
    }

    /// The interior-worst family centred at δ = ½: eigenvalues −0.8 ± √(1 − 3(δ − ½)²), stable at
    /// δ = 0 (−0.3, −1.3) and unstable for |δ − ½| < √0.12. Over the box s·[−1, 1] the first
    /// unstable point is δ = ½ − √0.12: the largest covered scale is exactly ½ − √0.12.
    #[test]
    fn the_stability_limit_of_a_one_parameter_box_is_found_to_1e6() {
        let plant = two_state(&[-1.3, 0.0, 2.0, -0.3], &A1, -1.0, 1.0);
        let k = DMatrix::zeros(1, 2);
        let exact = 0.5 - 0.12f64.sqrt();
        let c = crate::analysis::covered_box(
            &plant,
            &k,
            &crate::analysis::CoveredBoxOptions::default(),
        )
        .unwrap();
        let unstable = c.unstable_scale.unwrap();
        assert!(
            (unstable - exact).abs() < 1e-6 && unstable >= exact,
            "{c:?}"
        );
        let certified = c.certified_scale.unwrap();
        assert!(
            certified <= exact && certified >= exact * (1.0 - 2e-2),
            "{c:?}"
        );
        let r = analyze_worst_case(&plant, &k, &WorstCaseOptions::default()).unwrap();
        assert_eq!(r.verdict, Verdict::NotRobustlyStable);
        assert!((r.spectral_abscissa.lower - 0.2).abs() < 1e-9);
        assert!((r.spectral_abscissa.delta[0] - 0.5).abs() < 1e-3);
    }

    /// A deadline that has passed: the analysis returns at once, says so, and claims nothing it
    /// did not check (no certificate, so no "robustly stable").
    #[test]
    fn a_passed_deadline_is_respected() {
        let plant = two_state(&[-1.1, 1.0, 1.0, -1.1], &A1, -0.5, 0.5);
        let options = WorstCaseOptions {
            deadline: Some(Instant::now()),
            ..WorstCaseOptions::default()
        };
        let r = analyze_worst_case(&plant, &DMatrix::zeros(1, 2), &options).unwrap();
        assert!(r.stats.deadline_hit);
        assert_eq!(r.stats.sdp_solves, 0);
        assert_eq!(r.spectral_abscissa.common_upper, r.spectral_abscissa.upper);
        assert!(r.spectral_abscissa.vertex_upper.is_none());
    }
}
