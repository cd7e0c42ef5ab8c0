//! The closed-loop verdict for one gain over an uncertainty box, and the open-loop facts of a plant.
//!
//! [`analyze_gain`] evaluates `A − B2 K`, `C1 − D12 K` at the nominal point and at every vertex of
//! the box (in parallel): eigenvalues, spectral abscissa, stability, ‖T_zw‖₂ and ‖T_zw‖∞ with the
//! peak frequency, and the worst vertex for each of the three. JSON (docs/contracts.md#analyze):
//!
//! ```text
//! { "nominal": point, "closed_loop": [point, …], "worst": {
//!     "max_real_eig": {"vertex", "delta", "value"},
//!     "h2_norm":      {"vertex", "delta", "value", "reason"},
//!     "hinf_norm":    {"vertex", "delta", "value", "reason", "peak_frequency"} } }
//! point = { "vertex": index | null (nominal), "delta": [δ…], "eigenvalues": [[re, im]…],
//!           "max_real_eig", "stability": "stable" | "marginal" | "unstable",
//!           "h2_norm": number | null, "h2_norm_reason": null | "unstable" | "marginal" |
//!           "feedthrough" | "numerical_failure", "hinf_norm", "hinf_norm_reason",
//!           "hinf_peak_frequency": number | "infinity" | null, "hinf_upper_bound": number | null }
//! ```
//! Worst case ordering for norms: finite values by size < numerical failure < +∞.

use super::eigen::{Spectrum, Stability};
use super::error::AnalysisError;
use super::h2_norm::h2_norm_with_stability;
use super::hinf_norm::{hinf_norm_with_spectrum, HinfNorm, RELATIVE_TOLERANCE};
use super::json::{complex_pairs, finite_or_null};
use super::norm::Norm;
use super::stabilizability::{pbh_stabilizability, Stabilizability};
use crate::plant::{BoxPoint, UncertainPlant};
use nalgebra::DMatrix;
use num_complex::Complex64;
use rayon::prelude::*;
use serde::{Serialize, Serializer};

/// The closed loop at one point of the box.
#[derive(Debug, Clone, PartialEq)]
pub struct PointAnalysis {
    /// Vertex index (bit i ⇔ δ_i = hi_i); `None` for the nominal point.
    pub vertex: Option<u64>,
    /// The parameter values δ at this point, in the order of the box's parameters (all 0 at the
    /// nominal point).
    pub delta: Vec<f64>,
    /// Closed-loop eigenvalues of `A − B2 K` with abscissa and stability class.
    pub spectrum: Spectrum,
    /// `‖T_zw‖₂` of the closed loop `(A − B2 K, B1, C1 − D12 K, D11)`.
    pub h2: Norm,
    /// `‖T_zw‖∞` of the same closed loop, with the peak frequency and certified upper bound.
    pub hinf: HinfNorm,
}

/// The worst vertex for one criterion.
#[derive(Debug, Clone, PartialEq)]
pub struct Worst<T> {
    /// Index of the worst vertex (bit i ⇔ δ_i = hi_i); the first such vertex on ties.
    pub vertex: u64,
    /// The parameter values δ at that vertex.
    pub delta: Vec<f64>,
    /// The criterion's value there.
    pub value: T,
}

impl<T> Worst<T> {
    fn at(point: &PointAnalysis, value: T) -> Self {
        Worst {
            vertex: point.vertex.unwrap_or(0),
            delta: point.delta.clone(),
            value,
        }
    }
}

/// Worst vertices for the spectral abscissa, the H2 norm and the H∞ norm.
#[derive(Debug, Clone, PartialEq)]
pub struct WorstCase {
    /// The vertex with the largest closed-loop spectral abscissa `α(A − B2 K)`.
    pub max_real_eig: Worst<f64>,
    /// The vertex with the worst H2 norm (finite values by size < numerical failure < +∞).
    pub h2_norm: Worst<Norm>,
    /// The vertex with the worst H∞ norm (same ordering as `h2_norm`).
    pub hinf_norm: Worst<HinfNorm>,
}

/// The verdict on a gain: nominal point, every vertex, worst case.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GainAnalysis {
    /// The closed loop at the nominal point δ = 0 (`vertex` is `None`).
    pub nominal: PointAnalysis,
    /// The closed loop at every vertex of the box, in vertex-index order (`2^p` entries for `p`
    /// parameters).
    pub closed_loop: Vec<PointAnalysis>,
    /// The worst vertex for each criterion (taken over `closed_loop`, not the nominal point).
    pub worst: WorstCase,
}

/// Open-loop facts at the nominal point: eigenvalues of A and PBH stabilizability of (A, B2).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OpenLoopAnalysis {
    /// Eigenvalues of the nominal A, sorted for display (JSON: `[[re, im]…]`).
    #[serde(serialize_with = "complex_pairs")]
    pub open_loop_eigenvalues: Vec<Complex64>,
    /// The spectral abscissa `α(A) = max Re λ` (−∞ for n = 0, written as `null`).
    #[serde(serialize_with = "finite_or_null")]
    pub open_loop_max_real_eig: f64,
    /// Stability class of the nominal A.
    pub open_loop_stability: Stability,
    /// The PBH stabilizability test of the nominal `(A, B2)`.
    pub stabilizability: Stabilizability,
}

/// Analyses the gain `K` (u = −K x) at the nominal point and at every vertex of the box.
///
/// ```
/// use lmisyn::prelude::*;
/// use nalgebra::DMatrix;
///
/// // x' = a x + w + u, z = [x; u], a ∈ [−0.5, 0.5]; with K = 2 the closed loop is
/// // x' = (a − 2) x + w, z = [x; −2x]: pole a − 2, ‖T‖∞ = √5 / |a − 2| (at ω = 0).
/// let problem = Problem::from_toml_str(r#"
///     [plant]
///     A = [[0.0]]
///     B1 = [[1.0]]
///     B2 = [[1.0]]
///     C1 = [[1.0], [0.0]]
///     D12 = [[0.0], [1.0]]
///     [[uncertainty]]
///     name = "a"
///     range = [-0.5, 0.5]
///     A = [[1.0]]
/// "#, "scalar.toml")?;
/// let analysis = analyze_gain(&problem.plant, &DMatrix::from_element(1, 1, 2.0))?;
/// assert_eq!(analysis.closed_loop.len(), 2);
/// let worst = &analysis.worst;
/// assert!((worst.max_real_eig.value - (-1.5)).abs() < 1e-12);
/// let hinf = worst.hinf_norm.value.norm.value().unwrap();
/// assert!((hinf - 5f64.sqrt() / 1.5).abs() < 1e-6);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn analyze_gain(
    plant: &UncertainPlant,
    k: &DMatrix<f64>,
) -> Result<GainAnalysis, AnalysisError> {
    analyze_gain_until(plant, k, None)
}

/// [`analyze_gain`] within a deadline: once it has passed, the points left are not analysed and
/// the answer is [`AnalysisError::DeadlinePassed`] (the work overruns it by at most one point's
/// analysis per thread).
pub fn analyze_gain_until(
    plant: &UncertainPlant,
    k: &DMatrix<f64>,
    deadline: Option<std::time::Instant>,
) -> Result<GainAnalysis, AnalysisError> {
    let expired = || deadline.is_some_and(|d| std::time::Instant::now() >= d);
    check_enumerable(plant)?;
    let nominal = &plant.nominal;
    let expected = (nominal.n_inputs(), nominal.n_states());
    if (k.nrows(), k.ncols()) != expected {
        return Err(AnalysisError::WrongGainShape {
            expected,
            found: (k.nrows(), k.ncols()),
        });
    }
    if let Some((index, &value)) = k.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        // Column-major storage: index = col · rows + row.
        let (row, col) = (index % k.nrows(), index / k.nrows());
        return Err(AnalysisError::NonFiniteGain { row, col, value });
    }
    let nominal = analyze_point(&plant.nominal_point(), k)?;
    let closed_loop = (0..plant.vertex_count())
        .into_par_iter()
        .map(|i| {
            if expired() {
                return Err(AnalysisError::DeadlinePassed {
                    points: plant.vertex_count(),
                });
            }
            analyze_point(&plant.vertex(i), k)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let worst = worst_case(&closed_loop);
    Ok(GainAnalysis {
        nominal,
        closed_loop,
        worst,
    })
}

/// Open-loop eigenvalues of the nominal A and PBH stabilizability of (A, B2).
///
/// ```
/// use lmisyn::prelude::*;
/// use nalgebra::DMatrix;
///
/// // A = diag(1, −2) with B2 = [0; 1]: the unstable mode +1 is not reached by u, so no state
/// // feedback stabilizes the plant (the PBH rank test fails at λ = 1 only).
/// let plant = Plant::new(
///     DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, -2.0]),
///     DMatrix::from_row_slice(2, 1, &[1.0, 1.0]),
///     DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
///     DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]),
///     None,
///     DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0]),
/// )?;
/// let open = analyze_open_loop(&UncertainPlant::certain(plant))?;
/// assert_eq!(open.open_loop_max_real_eig, 1.0);
/// assert!(!open.stabilizability.stabilizable);
/// assert_eq!(open.stabilizability.uncontrollable_unstable_modes.len(), 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn analyze_open_loop(plant: &UncertainPlant) -> Result<OpenLoopAnalysis, AnalysisError> {
    check_enumerable(plant)?;
    let nominal = &plant.nominal;
    if !nominal.is_finite() {
        return Err(AnalysisError::NonFinitePlant);
    }
    let spectrum = Spectrum::of(&nominal.a).map_err(|source| AnalysisError::Eigenvalues {
        point: "the nominal point".into(),
        source,
    })?;
    let stabilizability = pbh_stabilizability(&nominal.a, &nominal.b2)?;
    Ok(OpenLoopAnalysis {
        open_loop_eigenvalues: spectrum.eigenvalues,
        open_loop_max_real_eig: spectrum.abscissa,
        open_loop_stability: spectrum.stability,
        stabilizability,
    })
}

/// Closed-loop analysis at one point (the gain's shape has been checked).
fn analyze_point(point: &BoxPoint, k: &DMatrix<f64>) -> Result<PointAnalysis, AnalysisError> {
    if !point.plant.is_finite() {
        return Err(AnalysisError::NonFinitePlant);
    }
    let sys = point.plant.closed_loop(k);
    let spectrum = Spectrum::of(&sys.a).map_err(|source| AnalysisError::Eigenvalues {
        point: match point.vertex {
            Some(i) => format!("vertex {i}"),
            None => "the nominal point".into(),
        },
        source,
    })?;
    let h2 = h2_norm_with_stability(&sys, spectrum.stability);
    let hinf = hinf_norm_with_spectrum(&sys, &spectrum, RELATIVE_TOLERANCE);
    Ok(PointAnalysis {
        vertex: point.vertex,
        delta: point.delta.clone(),
        spectrum,
        h2,
        hinf,
    })
}

/// The worst vertex for each criterion (the first one on ties). `points` is never empty: a box
/// has at least one vertex.
fn worst_case(points: &[PointAnalysis]) -> WorstCase {
    let first = &points[0];
    let (mut eig, mut h2, mut hinf) = (first, first, first);
    for p in &points[1..] {
        if p.spectrum.abscissa > eig.spectrum.abscissa {
            eig = p;
        }
        if p.h2.is_worse_than(&h2.h2) {
            h2 = p;
        }
        if p.hinf.norm.is_worse_than(&hinf.hinf.norm) {
            hinf = p;
        }
    }
    WorstCase {
        max_real_eig: Worst::at(eig, eig.spectrum.abscissa),
        h2_norm: Worst::at(h2, h2.h2),
        hinf_norm: Worst::at(hinf, hinf.hinf),
    }
}

/// `f64::INFINITY` → `"infinity"`, finite → number, `None` → `null`.
#[derive(Serialize)]
#[serde(untagged)]
enum PeakFrequency {
    Finite(f64),
    Label(&'static str),
}

fn peak_frequency(h: &HinfNorm) -> Option<PeakFrequency> {
    h.peak_frequency.map(|w| {
        if w.is_finite() {
            PeakFrequency::Finite(w)
        } else {
            PeakFrequency::Label("infinity")
        }
    })
}

#[derive(Serialize)]
struct PointWire<'a> {
    vertex: Option<u64>,
    delta: &'a [f64],
    #[serde(serialize_with = "complex_pairs")]
    eigenvalues: &'a [Complex64],
    #[serde(serialize_with = "finite_or_null")]
    max_real_eig: f64,
    stability: Stability,
    h2_norm: Norm,
    h2_norm_reason: Option<&'static str>,
    hinf_norm: Norm,
    hinf_norm_reason: Option<&'static str>,
    hinf_peak_frequency: Option<PeakFrequency>,
    hinf_upper_bound: Option<f64>,
}

impl Serialize for PointAnalysis {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        PointWire {
            vertex: self.vertex,
            delta: &self.delta,
            eigenvalues: &self.spectrum.eigenvalues,
            max_real_eig: self.spectrum.abscissa,
            stability: self.spectrum.stability,
            h2_norm: self.h2,
            h2_norm_reason: self.h2.reason(),
            hinf_norm: self.hinf.norm,
            hinf_norm_reason: self.hinf.norm.reason(),
            hinf_peak_frequency: peak_frequency(&self.hinf),
            hinf_upper_bound: self.hinf.upper_bound,
        }
        .serialize(serializer)
    }
}

#[derive(Serialize)]
struct WorstEigWire<'a> {
    vertex: u64,
    delta: &'a [f64],
    #[serde(serialize_with = "finite_or_null")]
    value: f64,
}

#[derive(Serialize)]
struct WorstNormWire<'a> {
    vertex: u64,
    delta: &'a [f64],
    value: Norm,
    reason: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    peak_frequency: Option<Option<PeakFrequency>>,
}

#[derive(Serialize)]
struct WorstCaseWire<'a> {
    max_real_eig: WorstEigWire<'a>,
    h2_norm: WorstNormWire<'a>,
    hinf_norm: WorstNormWire<'a>,
}

impl Serialize for WorstCase {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let e = &self.max_real_eig;
        let h2 = &self.h2_norm;
        let hi = &self.hinf_norm;
        WorstCaseWire {
            max_real_eig: WorstEigWire {
                vertex: e.vertex,
                delta: &e.delta,
                value: e.value,
            },
            h2_norm: WorstNormWire {
                vertex: h2.vertex,
                delta: &h2.delta,
                value: h2.value,
                reason: h2.value.reason(),
                peak_frequency: None,
            },
            hinf_norm: WorstNormWire {
                vertex: hi.vertex,
                delta: &hi.delta,
                value: hi.value.norm,
                reason: hi.value.norm.reason(),
                peak_frequency: Some(peak_frequency(&hi.value)),
            },
        }
        .serialize(serializer)
    }
}

/// At most [`crate::plant::MAX_ENUMERATED_PARAMETERS`] parameters (the analysis visits every vertex).
fn check_enumerable(plant: &UncertainPlant) -> Result<(), AnalysisError> {
    let parameters = plant.n_parameters();
    let max = crate::plant::MAX_ENUMERATED_PARAMETERS;
    if parameters > max {
        return Err(AnalysisError::TooManyVertices { parameters, max });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::norm::InfiniteReason;
    use crate::plant::{Plant, PlantDirection, UncertainParameter};

    fn m(rows: usize, cols: usize, v: &[f64]) -> DMatrix<f64> {
        DMatrix::from_row_slice(rows, cols, v)
    }

    /// x' = a x + b1 w + b2 u, z = [x; u], with δ_a on a and δ_b on b2.
    fn scalar_box(a: f64, a_range: f64, b2: f64, b_range: f64) -> UncertainPlant {
        let nominal = Plant::new(
            m(1, 1, &[a]),
            m(1, 1, &[0.5]),
            m(1, 1, &[b2]),
            m(2, 1, &[1.0, 0.0]),
            None,
            m(2, 1, &[0.0, 1.0]),
        )
        .unwrap();
        let param = |name: &str, range: f64, direction: PlantDirection| UncertainParameter {
            name: name.into(),
            lo: -range,
            hi: range,
            direction,
        };
        let params = vec![
            param(
                "a",
                a_range,
                PlantDirection {
                    a: Some(m(1, 1, &[1.0])),
                    ..Default::default()
                },
            ),
            param(
                "b2",
                b_range,
                PlantDirection {
                    b2: Some(m(1, 1, &[1.0])),
                    ..Default::default()
                },
            ),
        ];
        UncertainPlant::new(nominal, params).unwrap()
    }

    #[test]
    fn scalar_box_matches_closed_forms_at_every_vertex() {
        // Closed loop: s + (b2 k − a), z = [1; −k] x, w enters with 0.5. With p = b2 k − a > 0:
        // ‖T‖₂ = 0.5 √(1 + k²) / √(2p),  ‖T‖∞ = 0.5 √(1 + k²) / p (at ω = 0), pole −p.
        let (a0, b0, k) = (1.0, 2.0, 3.0);
        let plant = scalar_box(a0, 0.4, b0, 0.5);
        let gain = m(1, 1, &[k]);
        let r = analyze_gain(&plant, &gain).unwrap();
        assert_eq!(r.closed_loop.len(), 4);
        for point in &r.closed_loop {
            let (da, db) = (point.delta[0], point.delta[1]);
            let p = (b0 + db) * k - (a0 + da);
            assert!((point.spectrum.abscissa + p).abs() <= 1e-14 * p);
            let scale = 0.5 * (1.0 + k * k).sqrt();
            let h2 = point.h2.value().unwrap();
            assert!((h2 - scale / (2.0 * p).sqrt()).abs() <= 1e-12 * h2);
            let hinf = point.hinf.norm.value().unwrap();
            assert!((hinf - scale / p).abs() <= 1e-12 * hinf);
        }
        // Worst vertex: a high (bit 0 set), b2 low (bit 1 clear) → index 1, p = 1.5·3 − 1.4.
        assert_eq!(r.worst.max_real_eig.vertex, 1);
        assert_eq!(r.worst.h2_norm.vertex, 1);
        assert_eq!(r.worst.hinf_norm.vertex, 1);
        assert_eq!(r.worst.max_real_eig.delta, vec![0.4, -0.5]);
        assert!((r.worst.max_real_eig.value + (1.5 * 3.0 - 1.4)).abs() < 1e-14);
        assert_eq!(r.nominal.vertex, None);
        assert!((r.nominal.spectrum.abscissa + (b0 * k - a0)).abs() < 1e-14);
    }

    #[test]
    fn an_unstable_vertex_is_reported_infinite_and_worst() {
        // p = b2 k − a = (2 ± 1.1)·1 − (1 ± 0.2): only vertex 1 (a high, b2 low) has p < 0 (−0.3).
        let plant = scalar_box(1.0, 0.2, 2.0, 1.1);
        let r = analyze_gain(&plant, &m(1, 1, &[1.0])).unwrap();
        let bad = &r.closed_loop[1];
        assert_eq!(bad.spectrum.stability, Stability::Unstable);
        assert_eq!(bad.h2, Norm::Infinite(InfiniteReason::Unstable));
        assert_eq!(bad.hinf.norm, Norm::Infinite(InfiniteReason::Unstable));
        assert_eq!(r.worst.hinf_norm.vertex, 1);
        assert!(r.nominal.hinf.norm.is_finite());
        let json = serde_json::to_value(&r).unwrap();
        let v = &json["closed_loop"][1];
        assert!(v["h2_norm"].is_null() && v["hinf_norm"].is_null());
        assert_eq!(v["h2_norm_reason"], "unstable");
        assert_eq!(v["stability"], "unstable");
        assert!((v["eigenvalues"][0][0].as_f64().unwrap() - 0.3).abs() < 1e-14);
        assert_eq!(v["eigenvalues"][0][1].as_f64().unwrap(), 0.0);
        assert!(json["worst"]["hinf_norm"]["value"].is_null());
        assert_eq!(json["worst"]["hinf_norm"]["reason"], "unstable");
        // A stable vertex carries numbers and a null reason.
        let good = &json["closed_loop"][2];
        assert!(good["hinf_norm"].is_f64() && good["hinf_norm_reason"].is_null());
        assert_eq!(good["hinf_peak_frequency"].as_f64(), Some(0.0));
    }

    #[test]
    fn bad_gains_are_errors() {
        let plant = scalar_box(1.0, 0.1, 2.0, 0.1);
        let err = analyze_gain(&plant, &m(1, 2, &[1.0, 2.0])).unwrap_err();
        assert_eq!(
            err,
            AnalysisError::WrongGainShape {
                expected: (1, 1),
                found: (1, 2)
            }
        );
        let err = analyze_gain(&plant, &m(1, 1, &[f64::NAN])).unwrap_err();
        assert!(matches!(
            err,
            AnalysisError::NonFiniteGain { row: 0, col: 0, .. }
        ));
    }

    #[test]
    fn zero_state_plant_does_not_panic() {
        // z = D11 w only: T = D11, ‖T‖∞ = 2, ‖T‖₂ = ∞ (feedthrough).
        let p = Plant::new(
            DMatrix::zeros(0, 0),
            DMatrix::zeros(0, 1),
            DMatrix::zeros(0, 1),
            DMatrix::zeros(1, 0),
            Some(m(1, 1, &[2.0])),
            m(1, 1, &[0.0]),
        )
        .unwrap();
        let plant = UncertainPlant::certain(p);
        let r = analyze_gain(&plant, &DMatrix::zeros(1, 0)).unwrap();
        assert_eq!(r.closed_loop.len(), 1);
        assert_eq!(r.nominal.h2, Norm::Infinite(InfiniteReason::Feedthrough));
        assert_eq!(r.nominal.hinf.norm, Norm::Finite(2.0));
        let json = serde_json::to_value(&r).unwrap();
        assert!(json["nominal"]["max_real_eig"].is_null());
        assert_eq!(json["nominal"]["hinf_peak_frequency"], "infinity");
        let open = analyze_open_loop(&plant).unwrap();
        assert!(open.open_loop_eigenvalues.is_empty() && open.stabilizability.stabilizable);
    }

    #[test]
    fn no_inputs_and_no_outputs_do_not_panic() {
        // x' = diag(−1, −2) x + w, no u, no z: T is 0×1, both norms are 0.
        let p = Plant::new(
            m(2, 2, &[-1.0, 0.0, 0.0, -2.0]),
            m(2, 1, &[1.0, 1.0]),
            DMatrix::zeros(2, 0),
            DMatrix::zeros(0, 2),
            None,
            DMatrix::zeros(0, 0),
        )
        .unwrap();
        let plant = UncertainPlant::certain(p);
        let r = analyze_gain(&plant, &DMatrix::zeros(0, 2)).unwrap();
        assert_eq!(r.nominal.h2, Norm::Finite(0.0));
        assert_eq!(r.nominal.hinf.norm, Norm::Finite(0.0));
        assert!((r.nominal.spectrum.abscissa + 1.0).abs() < 1e-15);
        // Stable without inputs: stabilizable; the same A flipped unstable is not.
        assert!(
            analyze_open_loop(&plant)
                .unwrap()
                .stabilizability
                .stabilizable
        );
        let mut flipped = plant.clone();
        flipped.nominal.a[(1, 1)] = 2.0;
        let open = analyze_open_loop(&flipped).unwrap();
        assert!(!open.stabilizability.stabilizable);
        assert_eq!(open.open_loop_stability, Stability::Unstable);
    }

    /// The TWIP model of docs/twip_model.md (coefficients fitted to the paper), state [x, ẋ, ψ, ψ̇, φ, φ̇],
    /// with the eight coefficients a1, a2, b1..b6 uncertain by ±`fraction`.
    fn twip(fraction: f64) -> UncertainPlant {
        let (a1, a2, b1, b3, b5) = (28.09, 120.11, 197.74, 464.02, 646.94);
        let mut a = DMatrix::zeros(6, 6);
        a[(0, 1)] = 1.0;
        a[(2, 3)] = 1.0;
        a[(4, 5)] = 1.0;
        a[(1, 4)] = -a1;
        a[(5, 4)] = a2;
        let b2 = m(
            6,
            2,
            &[0.0, 0.0, b1, b1, 0.0, 0.0, b3, -b3, 0.0, 0.0, -b5, -b5],
        );
        let mut b1m = DMatrix::zeros(6, 2);
        b1m[(1, 0)] = 1.0;
        b1m[(5, 1)] = 1.0;
        let mut c1 = DMatrix::zeros(8, 6);
        for (i, w) in [10.0, 1.0, 3.16, 1.0, 10.0, 1.0].iter().enumerate() {
            c1[(i, i)] = *w;
        }
        let mut d12 = DMatrix::zeros(8, 2);
        d12[(6, 0)] = 1.0;
        d12[(7, 1)] = 1.0;
        let nominal = Plant::new(a.clone(), b1m, b2.clone(), c1, None, d12).unwrap();
        let single = |r: usize, c: usize, v: f64, rows: usize, cols: usize| {
            let mut d = DMatrix::zeros(rows, cols);
            d[(r, c)] = v;
            d
        };
        let directions = [
            (
                "a1",
                PlantDirection {
                    a: Some(single(1, 4, -a1, 6, 6)),
                    ..Default::default()
                },
            ),
            (
                "a2",
                PlantDirection {
                    a: Some(single(5, 4, a2, 6, 6)),
                    ..Default::default()
                },
            ),
            (
                "b1",
                PlantDirection {
                    b2: Some(single(1, 0, b1, 6, 2)),
                    ..Default::default()
                },
            ),
            (
                "b2",
                PlantDirection {
                    b2: Some(single(1, 1, b1, 6, 2)),
                    ..Default::default()
                },
            ),
            (
                "b3",
                PlantDirection {
                    b2: Some(single(3, 0, b3, 6, 2)),
                    ..Default::default()
                },
            ),
            (
                "b4",
                PlantDirection {
                    b2: Some(single(3, 1, -b3, 6, 2)),
                    ..Default::default()
                },
            ),
            (
                "b5",
                PlantDirection {
                    b2: Some(single(5, 0, -b5, 6, 2)),
                    ..Default::default()
                },
            ),
            (
                "b6",
                PlantDirection {
                    b2: Some(single(5, 1, -b5, 6, 2)),
                    ..Default::default()
                },
            ),
        ];
        let params = directions
            .into_iter()
            .map(|(name, direction)| UncertainParameter {
                name: name.into(),
                lo: -fraction,
                hi: fraction,
                direction,
            })
            .collect();
        UncertainPlant::new(nominal, params).unwrap()
    }

    /// Ackermann: the gain that gives `A − b k` the characteristic polynomial with the given roots.
    fn ackermann(a: &DMatrix<f64>, b: &DMatrix<f64>, roots: &[f64]) -> DMatrix<f64> {
        let n = a.nrows();
        let mut ctrb = DMatrix::zeros(n, n);
        let mut col = b.clone();
        for j in 0..n {
            ctrb.set_column(j, &col.column(0));
            col = a * col;
        }
        let mut p_of_a = DMatrix::identity(n, n);
        for &r in roots {
            p_of_a *= a - DMatrix::identity(n, n) * r;
        }
        let mut last = DMatrix::zeros(1, n);
        last[(0, n - 1)] = 1.0;
        last * ctrb.try_inverse().unwrap() * p_of_a
    }

    /// A gain for the nominal TWIP by decoupling T1 ± T2: the (x, ẋ, φ, φ̇) loop driven by the sum
    /// s = T1 + T2 and the (ψ, ψ̇) loop by the difference, each placed by Ackermann.
    fn twip_gain(plant: &UncertainPlant) -> DMatrix<f64> {
        let p = &plant.nominal;
        let idx = [0usize, 1, 4, 5];
        let a4 = DMatrix::from_fn(4, 4, |i, j| p.a[(idx[i], idx[j])]);
        let b4 = DMatrix::from_fn(4, 1, |i, _| 0.5 * (p.b2[(idx[i], 0)] + p.b2[(idx[i], 1)]));
        let k_sum = ackermann(&a4, &b4, &[-2.0, -3.0, -4.0, -5.0]);
        let a2 = DMatrix::from_fn(2, 2, |i, j| p.a[(2 + i, 2 + j)]);
        let b2 = DMatrix::from_fn(2, 1, |i, _| 0.5 * (p.b2[(2 + i, 0)] - p.b2[(2 + i, 1)]));
        let k_diff = ackermann(&a2, &b2, &[-2.0, -3.0]);
        // u = −K x with T1 = (s + d)/2, T2 = (s − d)/2, s = −k_sum x₄, d = −k_diff x₂.
        let mut k = DMatrix::zeros(2, 6);
        for (i, &j) in idx.iter().enumerate() {
            k[(0, j)] = 0.5 * k_sum[(0, i)];
            k[(1, j)] = 0.5 * k_sum[(0, i)];
        }
        for i in 0..2 {
            k[(0, 2 + i)] = 0.5 * k_diff[(0, i)];
            k[(1, 2 + i)] = -0.5 * k_diff[(0, i)];
        }
        k
    }

    #[test]
    fn twip_box_of_256_vertices() {
        let plant = twip(0.05);
        let open = analyze_open_loop(&plant).unwrap();
        // docs/twip_model.md: open-loop poles 0,0,0,0, ±√a2.
        assert!((open.open_loop_max_real_eig - 120.11f64.sqrt()).abs() < 1e-9 * 11.0);
        assert!(
            open.stabilizability.stabilizable,
            "{:?}",
            open.stabilizability
        );
        let k = twip_gain(&plant);
        let r = analyze_gain(&plant, &k).unwrap();
        assert_eq!(r.closed_loop.len(), 256);
        // The nominal closed loop has exactly the placed poles −2, −3 (twice), −4, −5.
        let mut placed: Vec<f64> = r
            .nominal
            .spectrum
            .eigenvalues
            .iter()
            .map(|e| e.re)
            .collect();
        placed.sort_by(f64::total_cmp);
        for (got, want) in placed.iter().zip([-5.0, -4.0, -3.0, -3.0, -2.0, -2.0]) {
            assert!((got - want).abs() < 1e-6, "{placed:?}");
        }
        // Every vertex: the H∞ value is attained at the reported frequency and is at least
        // σ_max(T(0)) (evaluated afresh).
        for p in &r.closed_loop {
            if let (Some(hinf), Some(w)) = (p.hinf.norm.value(), p.hinf.peak_frequency) {
                let sys = plant.vertex(p.vertex.unwrap()).plant.closed_loop(&k);
                let at_peak = crate::analysis::frequency_response::gain_at(&sys, w).unwrap();
                let at_zero = crate::analysis::frequency_response::gain_at(&sys, 0.0).unwrap();
                assert!((at_peak - hinf).abs() <= 1e-12 * hinf && at_zero <= hinf);
            }
        }
        // Its speed is measured by `cargo bench -- analysis`, not asserted here.
    }
}
