//! The paper study, stage by stage, on each TWIP model (the models run in parallel, the stages of
//! one model in order):
//!
//! 1. **open loop** — eigenvalues of the nominal A ([`analyze_open_loop`]) against ±10.9719;
//! 2. **paper gains** — the printed H2 and H∞ gains: nominal closed-loop eigenvalues against the
//!    printed ones, worst spectral abscissa over the shipped box and over the ±10 % box
//!    ([`analyze_gain`]);
//! 3. **LMI vs Riccati** — nominal H2 and H∞ designs both ways ([`compare`]); the LMI ones are
//!    the study's nominal designs;
//! 4. **robust designs** — H2 and H∞ over every vertex of the shipped box ([`synthesize`]),
//!    and, when the model has a [`SpecDesignInput`], the design for the paper's time-domain specs:
//!    the same plant and box with that file's weights, H2 channel and pole regions
//!    ([`synthesize_with_channel`]), simulated, verified and analysed like the other robust
//!    designs (key [`SPEC_KEY`]);
//! 5. **largest box** — the largest scale of the shipped box with a common-Lyapunov H2 design
//!    ([`sweep`] on the grid {1, 2}, limit bisected to `limit_rtol`); H2 and H∞ feasibility are
//!    the same question (quadratic stabilisability), and H2 probes are one SDP each; then the
//!    largest box with a vertex-dependent H2 design (`--lyapunov vertex`, constant parameters),
//!    bisected on the grid {common limit, 2} — never smaller, since a common certificate is a
//!    vertex-dependent one;
//! 6. **responses** — paper and robust gains from the paper's x0 (stabilisation) and on a
//!    position step from rest (tracking), on the linear and the nonlinear model at the nominal
//!    point ([`simulate`]);
//! 7. **verification** — every simulated gain across the box (nominal, 256 vertices, N seeded
//!    samples), linear and nonlinear ([`verify`]), with the envelope figures;
//! 8. **worst case over the box** — the paper's gains, the Riccati gains and our designs: the
//!    worst spectral abscissa and H∞ norm over the whole shipped box, not only its vertices
//!    ([`analyze_worst_case`]: search lower bounds, the common-P certified upper bound on the
//!    abscissa, verdict; the H∞ norm's search lower bound only),
//!    and the largest box each really covers ([`covered_box`]: the largest scale a common
//!    Lyapunov matrix certifies, and the smallest scale at which a destabilising δ was found),
//!    up to ±[`WORST_CASE_MAX_RELATIVE`]. The vertex-dependent LMIs are left out here: on the
//!    256-vertex boxes each of their SDPs takes about 15 s (`lmisyn analyze --worst-case` runs
//!    them).
//!
//! **Settling** of a response: the 2 % criterion of [`RunMetrics`] (band 2 % of the initial
//! deviation or of the reference step, floor 1e-4). A channel with neither (pitch during
//! tracking) uses 2 % of its own peak `|x_i|` instead (same floor); a channel whose peak stays
//! within the floor (yaw during tracking, moved only by round-off-level asymmetry of a gain) is
//! "not excited" (`None`).
//!
//! **Pitch rebound**: the paper's pitch maxima (0.35° H2, 0.1° H∞) are below the initial pitch
//! 0.573°, so they cannot include t = 0; they match the largest pitch *after the first zero
//! crossing*, which is reported beside the full range.

use super::error::StudyError;
use super::reference;
use crate::analysis::json::complex_pairs;
use crate::analysis::{
    analyze_gain, analyze_open_loop, analyze_worst_case, covered_box, CoveredBox,
    CoveredBoxOptions, GainAnalysis, Spectrum, WorstCaseAnalysis, WorstCaseOptions,
};
use crate::batch::{sweep, ScaleGrid, SweepOptions, SweepReport};
use crate::compare::{compare, Comparison};
use crate::plant::UncertainPlant;
use crate::problem::Problem;
use crate::riccati::BaselineOptions;
use crate::sim::{
    settling_time, simulate, LinearDynamics, Reference, ReferenceShape, RunMetrics, Scenario,
    SimSpec, Trajectory,
};
use crate::synth::{
    synthesize, synthesize_with_channel, Lyapunov, Method, Silent, SynthOptions, SynthResult,
    SynthStatus,
};
use crate::verify::plots::{figures, Figure};
use crate::verify::{resolve_spec, verify, Aggregates, Model, Names, TwipDynamics, VerifyOptions};
use nalgebra::DMatrix;
use num_complex::Complex64;
use rayon::prelude::*;
use serde::Serialize;
use std::time::Instant;

/// One TWIP model of the study.
#[derive(Debug, Clone)]
pub struct ModelInput {
    /// Short key for file names (`fitted`, `table21`).
    pub key: String,
    /// Human label for tables.
    pub label: String,
    /// The loaded `[twip]` problem.
    pub problem: Problem,
    /// The design for the paper's specs, if the study is to add one.
    pub spec_design: Option<SpecDesignInput>,
}

/// The design for the paper's time-domain specs on one model: a problem file with the model's
/// coefficients and box (checked) but weights, disturbance directions, H2 channel and
/// `[[region]]` tables chosen for the specs, and the method it is synthesised with. It is
/// verified against the model's own problem (its `[specs]`, or the paper's defaults).
#[derive(Debug, Clone)]
pub struct SpecDesignInput {
    /// The design's problem (`problems/paper/<model>_specs.toml`).
    pub problem: Problem,
    /// The synthesis method (robust, over every vertex, the file's regions imposed).
    pub method: Method,
}

/// A gain given to the study (the paper's printed ones).
#[derive(Debug, Clone)]
pub struct GainInput {
    /// Short key for file names and table rows (`paper_h2`, `paper_hinf`).
    pub key: String,
    /// Human label for tables and figure legends.
    pub label: String,
    /// Which printed design the gain is: selects the paper's closed-loop eigenvalues it is compared
    /// with.
    pub method: Method,
    /// The gain, 2 × 6 (`u = −K x`).
    pub k: DMatrix<f64>,
}

/// Settings of the study.
#[derive(Debug, Clone)]
pub struct StudyOptions {
    /// Seeded samples of the box in the verification, besides nominal and vertices (default 100).
    pub verify_samples: usize,
    /// Seed of the verification's box samples (default 0).
    pub seed: u64,
    /// Grid of box scales of the largest-box search (default {1, 2}).
    pub limit_grid: ScaleGrid,
    /// Relative width at which the largest-box bisection stops (default 1e-2).
    pub limit_rtol: f64,
    /// Also bisect the largest box with a vertex-dependent design (`--lyapunov vertex`, from
    /// the common limit up to the grid's stop; default true).
    pub vertex_limit: bool,
    /// Position step of the tracking run, m (default 1: with it the paper's H∞ gain gives the
    /// paper's tracking pitch range, see the summary).
    pub tracking_step: f64,
    /// The relative box the paper's robustness is compared against (default 0.10).
    pub comparison_box: f64,
    /// Back-off of the robust H∞ design that is simulated (default 0.025, i.e. γ 2.5 % above the
    /// best verified level). Near γ* the H∞ gains grow without bound: on the fitted model a
    /// back-off of 5e-4 gives ‖K‖₂ ≈ 1260 (γ 10.832), the synthesis default 1e-2 ‖K‖₂ ≈ 41
    /// (γ 10.933), 2.5e-2 ‖K‖₂ ≈ 15 (γ 11.09) — the same order as the paper's gains, and a
    /// torque demand the hardware can deliver.
    pub robust_hinf_backoff: f64,
}

impl Default for StudyOptions {
    fn default() -> Self {
        StudyOptions {
            verify_samples: 100,
            seed: 0,
            limit_grid: ScaleGrid {
                start: 1.0,
                stop: 2.0,
                steps: 2,
            },
            limit_rtol: 1e-2,
            vertex_limit: true,
            tracking_step: 1.0,
            comparison_box: reference::ROBUST_BOX.value,
            robust_hinf_backoff: 0.025,
        }
    }
}

/// Open-loop facts.
#[derive(Debug, Clone, Serialize)]
pub struct OpenLoop {
    #[serde(serialize_with = "complex_pairs")]
    pub eigenvalues: Vec<Complex64>,
    /// Largest real part (the unstable pole).
    pub unstable_pole: f64,
    pub paper_pole: f64,
    /// `(unstable_pole − paper_pole) / paper_pole`.
    pub relative_difference: f64,
}

/// A gain analysed on the model: closed-loop poles and stability over the boxes.
#[derive(Debug, Clone, Serialize)]
pub struct GainCheck {
    pub key: String,
    pub label: String,
    #[serde(serialize_with = "complex_pairs")]
    pub nominal_eigenvalues: Vec<Complex64>,
    /// The paper's printed eigenvalues for this gain, if any.
    pub paper_eigenvalues: Option<Vec<[f64; 2]>>,
    /// Largest relative distance `|λ_computed − λ_paper| / |λ_paper|` under a greedy nearest
    /// matching.
    pub paper_eigenvalue_mismatch: Option<f64>,
    pub nominal_h2_norm: Option<f64>,
    pub nominal_hinf_norm: Option<f64>,
    /// Worst spectral abscissa over the shipped box's vertices.
    pub worst_abscissa_box: f64,
    /// Worst spectral abscissa over the vertices of the ±`comparison_box` box.
    pub worst_abscissa_comparison_box: f64,
}

/// One design by the LMI driver.
#[derive(Debug, Clone, Serialize)]
pub struct Design {
    pub key: String,
    pub label: String,
    pub result: SynthResult,
    #[serde(serialize_with = "complex_pairs")]
    pub nominal_eigenvalues: Vec<Complex64>,
    pub seconds: f64,
}

impl Design {
    /// The gain, when the design produced one.
    pub fn gain(&self) -> Option<&DMatrix<f64>> {
        self.result.k.as_ref()
    }
}

/// The largest box with a robust design.
#[derive(Debug, Clone, Serialize)]
pub struct BoxLimit {
    /// Relative range of the shipped box (scale 1).
    pub base_relative: f64,
    /// Largest scale shown feasible, and as a relative range.
    pub largest_scale: Option<f64>,
    pub largest_relative: Option<f64>,
    /// Smallest scale found not feasible, and as a relative range.
    pub smallest_not_feasible_relative: Option<f64>,
    /// Smallest relative range proven infeasible (a grid point or probe with status infeasible,
    /// or the compared box asked directly of the H∞ driver when the sweep settled nothing up to
    /// it; numerical failures do not count, and every infeasible status carries a checked proof).
    pub smallest_infeasible_relative: Option<f64>,
    pub limit_rtol: f64,
    pub comparison_relative: f64,
    pub sweep: SweepReport,
    pub seconds: f64,
}

impl BoxLimit {
    /// The limit of a sweep on the box scaled from `base_relative`, with the smallest relative
    /// box proven infeasible (if any); `started` times it.
    fn new(
        report: SweepReport,
        base_relative: f64,
        smallest_infeasible_relative: Option<f64>,
        options: &StudyOptions,
        started: Instant,
    ) -> Self {
        BoxLimit {
            base_relative,
            largest_scale: report.limit.largest_feasible,
            largest_relative: report.limit.largest_feasible.map(|s| s * base_relative),
            smallest_not_feasible_relative: report
                .limit
                .smallest_not_feasible
                .map(|s| s * base_relative),
            smallest_infeasible_relative,
            limit_rtol: options.limit_rtol,
            comparison_relative: options.comparison_box,
            sweep: report,
            seconds: started.elapsed().as_secs_f64(),
        }
    }
}

/// The largest relative box of the worst-case stage's coverage search (±20 %).
pub const WORST_CASE_MAX_RELATIVE: f64 = 0.2;

/// One gain's worst case over the whole box and the largest box it covers.
#[derive(Debug, Clone, Serialize)]
pub struct GainWorstCase {
    /// Key of the gain (`paper_h2`, `riccati_h2`, `h2_robust`, …).
    pub key: String,
    /// Label for tables.
    pub label: String,
    /// The worst case over the shipped box.
    pub shipped_box: WorstCaseAnalysis,
    /// The largest box it covers (scales of the shipped box).
    pub covered: CoveredBox,
    /// `covered.certified_scale` as a relative range.
    pub certified_relative: Option<f64>,
    /// `covered.unstable_scale` as a relative range.
    pub unstable_relative: Option<f64>,
}

/// Which run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RunKind {
    /// From the paper's x0, no reference (JSON `"stabilise"`, as before the identifiers took
    /// US spelling).
    #[serde(rename = "stabilise")]
    Stabilize,
    /// From rest, position step of `tracking_step` at t = 0.
    Track,
}

/// Figures of one simulated response (angles in degrees).
#[derive(Debug, Clone, Serialize)]
pub struct Response {
    pub gain: String,
    pub kind: RunKind,
    pub model: Model,
    pub stable: bool,
    /// Settling times of position, yaw, pitch (see the module docs; `None`: never settled or
    /// not excited — see `excited`).
    pub settling: [Option<f64>; 3],
    pub excited: [bool; 3],
    pub pitch_min_deg: f64,
    pub pitch_max_deg: f64,
    /// Largest pitch after its first zero crossing (stabilisation only).
    pub pitch_rebound_deg: Option<f64>,
    /// Largest demanded |T1|, |T2|.
    pub peak_torque: [f64; 2],
    #[serde(skip)]
    pub trajectory: Trajectory,
}

/// One gain verified across the box.
#[derive(Debug, Clone, Serialize)]
pub struct BoxVerification {
    pub gain: String,
    pub model: Model,
    pub runs: usize,
    pub vertices: u64,
    pub samples: usize,
    pub aggregates: Aggregates,
    pub spec: SimSpec,
    /// The nominal-over-envelope figures (stems `position`, `yaw`, `pitch`, `T1`, `T2`).
    #[serde(skip)]
    pub figures: Vec<Figure>,
}

/// Everything the study found on one model.
#[derive(Debug, Clone, Serialize)]
pub struct ModelStudy {
    pub key: String,
    pub label: String,
    pub problem: String,
    pub file: Option<String>,
    /// The model comes from physical parameters (Table 2.1), not from fitted coefficients.
    pub from_physical: bool,
    pub open_loop: OpenLoop,
    pub paper_gains: Vec<GainCheck>,
    pub comparisons: Vec<Comparison>,
    pub designs: Vec<Design>,
    pub limit: BoxLimit,
    /// The largest box with a vertex-dependent (`--lyapunov vertex`) H2 design: bisected from
    /// the common limit up (a common certificate is a vertex-dependent one, so it is never
    /// smaller); `None` when the study skipped it. It holds for constant parameters only, and
    /// its `smallest_infeasible_relative` is always `None` (no proof that no vertex-dependent
    /// design exists is attempted).
    pub vertex_limit: Option<BoxLimit>,
    /// Gains simulated: `(key, label)`, in plotting order.
    pub simulated: Vec<(String, String)>,
    pub responses: Vec<Response>,
    pub verification: Vec<BoxVerification>,
    /// Every gain's worst case over the whole box (stage 8).
    pub worst_case: Vec<GainWorstCase>,
    /// The spec design's set-up, when the model has one (the design is `designs[SPEC_KEY]`).
    pub spec_design: Option<SpecDesignSetup>,
    /// Seconds per stage, in order.
    pub stage_seconds: Vec<(String, f64)>,
}

impl ModelStudy {
    pub fn design(&self, key: &str) -> Option<&Design> {
        self.designs.iter().find(|d| d.key == key)
    }
    pub fn response(&self, gain: &str, kind: RunKind, model: Model) -> Option<&Response> {
        self.responses
            .iter()
            .find(|r| r.gain == gain && r.kind == kind && r.model == model)
    }
    pub fn verification(&self, gain: &str, model: Model) -> Option<&BoxVerification> {
        self.verification
            .iter()
            .find(|v| v.gain == gain && v.model == model)
    }
    pub fn paper_gain(&self, key: &str) -> Option<&GainCheck> {
        self.paper_gains.iter().find(|g| g.key == key)
    }
}

/// The whole study.
#[derive(Debug, Clone, Serialize)]
pub struct PaperStudy {
    /// One study per model, in the order given.
    pub models: Vec<ModelStudy>,
    /// Position step of the tracking runs, m.
    pub tracking_step: f64,
    /// Seeded box samples per verification.
    pub verify_samples: usize,
    /// Seed of the verification's box samples.
    pub seed: u64,
    /// The torque limit of the verification spec (the paper gives none).
    pub torque_limit: f64,
    /// Wall-clock time of the whole study, s.
    pub seconds: f64,
}

/// The gain keys the study simulates besides the paper's: the robust designs.
pub const ROBUST_KEYS: [&str; 2] = ["h2_robust", "hinf_robust"];

/// The key of the robust design for the paper's specs (see [`SpecDesignInput`]).
pub const SPEC_KEY: &str = "spec_robust";

/// What the spec design was asked for, for the summary: its file, method, weights and regions.
#[derive(Debug, Clone, Serialize)]
pub struct SpecDesignSetup {
    /// The design's problem name and file.
    pub problem: String,
    pub file: Option<String>,
    pub method: Method,
    /// `[twip.weights]`: entries of `C1` (states) and `D12` (inputs), the disturbance rows of `B1`.
    pub q: Vec<f64>,
    pub r: Vec<f64>,
    pub disturbance: Vec<String>,
    /// The file has a second (H2) channel `C2`, `D22`.
    pub h2_channel: bool,
    /// The imposed regions (command-line strings).
    pub regions: Vec<String>,
}

/// Largest relative distance between `computed` and `expected` eigenvalues, matching each
/// expected one greedily to its nearest unused computed one (`None` if the counts differ).
pub fn spectrum_mismatch(computed: &[Complex64], expected: &[[f64; 2]]) -> Option<f64> {
    if computed.len() != expected.len() {
        return None;
    }
    let mut unused = computed.to_vec();
    let mut worst: f64 = 0.0;
    for e in expected {
        let e = Complex64::new(e[0], e[1]);
        let (i, d) = unused
            .iter()
            .enumerate()
            .map(|(i, c)| (i, (c - e).norm() / e.norm().max(f64::MIN_POSITIVE)))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        worst = worst.max(d);
        unused.remove(i);
    }
    Some(worst)
}

/// The largest value of `series` (signed like its first sample) after its first zero crossing:
/// `max_{t ≥ t_c} s·p(t)·s` with `s = sign p(0)`; `None` if `p(0) = 0` or it never crosses.
pub fn rebound_peak(series: &[f64]) -> Option<f64> {
    let s = series.first().copied().filter(|v| *v != 0.0)?.signum();
    let c = series.iter().position(|v| s * v <= 0.0)?;
    series[c..]
        .iter()
        .map(|v| s * v)
        .reduce(f64::max)
        .map(|m| s * m)
}

fn eigenvalues_of(plant: &UncertainPlant, k: &DMatrix<f64>) -> Vec<Complex64> {
    Spectrum::of(&plant.nominal.closed_loop(k).a)
        .map(|s| s.eigenvalues)
        .unwrap_or_default()
}

struct Stages<'a> {
    input: &'a ModelInput,
    progress: &'a (dyn Fn(&str, &str, f64) + Sync),
    seconds: Vec<(String, f64)>,
}

impl Stages<'_> {
    fn time<T>(&mut self, stage: &str, f: impl FnOnce() -> T) -> T {
        let t = Instant::now();
        let out = f();
        let s = t.elapsed().as_secs_f64();
        (self.progress)(&self.input.key, stage, s);
        self.seconds.push((stage.to_string(), s));
        out
    }
}

fn check_gain(
    input: &ModelInput,
    gain: &GainInput,
    comparison: &UncertainPlant,
) -> Result<GainCheck, StudyError> {
    let model = input.key.clone();
    let err = |source| StudyError::Analysis {
        model: model.clone(),
        stage: "paper gains",
        source,
    };
    let on_box: GainAnalysis = analyze_gain(&input.problem.plant, &gain.k).map_err(err)?;
    let wide = analyze_gain(comparison, &gain.k).map_err(err)?;
    let printed = match gain.method {
        Method::H2 => reference::H2_CLOSED_LOOP,
        Method::Hinf => reference::HINF_CLOSED_LOOP,
    };
    let eig = on_box.nominal.spectrum.eigenvalues.clone();
    Ok(GainCheck {
        key: gain.key.clone(),
        label: gain.label.clone(),
        paper_eigenvalue_mismatch: spectrum_mismatch(&eig, &printed.value),
        paper_eigenvalues: Some(printed.value.to_vec()),
        nominal_eigenvalues: eig,
        nominal_h2_norm: on_box.nominal.h2.value(),
        nominal_hinf_norm: on_box.nominal.hinf.norm.value(),
        worst_abscissa_box: on_box.worst.max_real_eig.value,
        worst_abscissa_comparison_box: wide.worst.max_real_eig.value,
    })
}

fn respond(
    input: &ModelInput,
    spec: &SimSpec,
    gain: (&str, &DMatrix<f64>),
    kind: RunKind,
    model: Model,
    step: f64,
) -> Result<Response, StudyError> {
    let problem = &input.problem;
    let plant = &problem.plant;
    let scenario = match kind {
        RunKind::Stabilize => spec.scenario(2),
        RunKind::Track => {
            let mut s = Scenario::regulation(vec![0.0; 6], spec.horizon, spec.output_step);
            s.references.push(Reference {
                state: 0,
                shape: ReferenceShape::Step {
                    at: 0.0,
                    value: step,
                },
            });
            if spec.saturate {
                s.input_limits = Some(vec![spec.torque_limit; 2]);
            }
            s
        }
    };
    let sim_err = |source| StudyError::Sim {
        model: input.key.clone(),
        stage: "responses",
        source,
    };
    let traj = match model {
        Model::Linear => simulate(
            &LinearDynamics::new(&plant.nominal),
            gain.1,
            &scenario,
            &spec.integrator,
        )
        .map_err(sim_err)?,
        Model::Nonlinear => {
            let twip = problem
                .twip
                .as_ref()
                .ok_or_else(|| StudyError::NotTwip(input.key.clone()))?;
            let nl = twip
                .nonlinear_at(&vec![0.0; plant.n_parameters()])
                .map_err(|source| StudyError::Twip {
                    model: input.key.clone(),
                    source,
                })?;
            simulate(
                &TwipDynamics::new(nl, plant.nominal.b1.clone()),
                gain.1,
                &scenario,
                &spec.integrator,
            )
            .map_err(sim_err)?
        }
    };
    let metrics = RunMetrics::from_trajectory(&traj, &scenario, &spec.metric_settings());
    let mut settling = [None; 3];
    let mut excited = [false; 3];
    for (slot, state) in [0usize, 2, 4].into_iter().enumerate() {
        let e: Vec<f64> = traj.error_series(state).collect();
        let has_scale = e.first().is_some_and(|v| *v != 0.0)
            || scenario.references.iter().any(|r| r.state == state);
        let peak = e.iter().map(|v| v.abs()).fold(0.0, f64::max);
        excited[slot] = has_scale || peak > spec.settle_floor;
        settling[slot] = if !metrics.stable {
            None
        } else if has_scale {
            metrics.channel(state).and_then(|c| c.settling_time)
        } else if excited[slot] {
            let band = (spec.settle_band * peak).max(spec.settle_floor);
            settling_time(&traj.times, &e, band)
        } else {
            None
        };
    }
    let pitch: Vec<f64> = traj.state_series(4).collect();
    let deg = 180.0 / std::f64::consts::PI;
    let (lo, hi) = pitch
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let peak_torque = [0, 1].map(|j| traj.demand_series(j).map(f64::abs).fold(0.0, f64::max));
    Ok(Response {
        gain: gain.0.to_string(),
        kind,
        model,
        stable: metrics.stable,
        settling,
        excited,
        pitch_min_deg: lo * deg,
        pitch_max_deg: hi * deg,
        pitch_rebound_deg: match kind {
            RunKind::Stabilize => rebound_peak(&pitch).map(|v| v * deg),
            RunKind::Track => None,
        },
        peak_torque,
        trajectory: traj,
    })
}

fn study_model(
    input: &ModelInput,
    paper: &[GainInput],
    options: &StudyOptions,
    progress: &(dyn Fn(&str, &str, f64) + Sync),
) -> Result<ModelStudy, StudyError> {
    let problem = &input.problem;
    let plant = &problem.plant;
    let key = input.key.clone();
    let twip = problem
        .twip
        .as_ref()
        .ok_or_else(|| StudyError::NotTwip(key.clone()))?;
    let base_relative = twip.relative_ranges().into_iter().fold(0.0, f64::max);
    let mut st = Stages {
        input,
        progress,
        seconds: Vec::new(),
    };

    let open_loop = st
        .time("open loop", || analyze_open_loop(plant))
        .map_err(|source| StudyError::Analysis {
            model: key.clone(),
            stage: "open loop",
            source,
        })?;
    let unstable_pole = open_loop.open_loop_max_real_eig;
    let paper_pole = reference::OPEN_LOOP_POLE.value;
    let open_loop = OpenLoop {
        eigenvalues: open_loop.open_loop_eigenvalues,
        unstable_pole,
        paper_pole,
        relative_difference: (unstable_pole - paper_pole) / paper_pole,
    };

    let scale_to_comparison = if base_relative > 0.0 {
        options.comparison_box / base_relative
    } else {
        0.0
    };
    let comparison_plant = plant.scaled_box(scale_to_comparison);
    let paper_gains = st.time("paper gains", || {
        paper
            .iter()
            .map(|g| check_gain(input, g, &comparison_plant))
            .collect::<Result<Vec<_>, _>>()
    })?;

    let synth = SynthOptions::default();
    let comparisons: Vec<Comparison> = st.time("LMI vs Riccati (nominal)", || {
        [Method::H2, Method::Hinf]
            .into_iter()
            .map(|m| compare(plant, m, &synth, &BaselineOptions::default()))
            .collect()
    });
    let mut designs = Vec::new();
    for c in &comparisons {
        let (k, label) = match c.method {
            Method::H2 => ("h2_nominal", "our H2, nominal (LMI)"),
            Method::Hinf => ("hinf_nominal", "our H∞, nominal (LMI)"),
        };
        if let Some(r) = &c.lmi {
            designs.push(Design {
                key: k.into(),
                label: label.into(),
                nominal_eigenvalues: c.lmi_closed_loop_eigenvalues.clone(),
                result: r.clone(),
                seconds: c.lmi_seconds,
            });
        } else if let Some(e) = &c.lmi_error {
            return Err(StudyError::Compare {
                model: key.clone(),
                message: e.clone(),
            });
        }
    }
    for (method, k, label) in [
        (Method::H2, ROBUST_KEYS[0], "our H2, robust (LMI)"),
        (Method::Hinf, ROBUST_KEYS[1], "our H∞, robust (LMI)"),
    ] {
        let opts = SynthOptions {
            method,
            nominal: false,
            backoff: match method {
                Method::Hinf => options.robust_hinf_backoff,
                Method::H2 => synth.backoff,
            },
            ..synth.clone()
        };
        let t = Instant::now();
        let result = st
            .time(&format!("{label} design"), || {
                synthesize(plant, &opts, &mut Silent)
            })
            .map_err(|source| StudyError::Synth {
                model: key.clone(),
                stage: "robust designs",
                source,
            })?;
        let nominal_eigenvalues = result
            .k
            .as_ref()
            .map(|k| eigenvalues_of(plant, k))
            .unwrap_or_default();
        designs.push(Design {
            key: k.into(),
            label: label.into(),
            result,
            nominal_eigenvalues,
            seconds: t.elapsed().as_secs_f64(),
        });
    }
    let spec_design = match &input.spec_design {
        Some(sd) => Some(spec_design(input, sd, &synth, &mut st, &mut designs)?),
        None => None,
    };

    let t = Instant::now();
    let sweep_options = SweepOptions {
        synth: SynthOptions {
            method: Method::H2,
            ..synth.clone()
        },
        limit_rtol: options.limit_rtol,
        monotone_rtol: None,
    };
    let report = st
        .time("largest box (H2 bisection)", || {
            sweep(plant, &options.limit_grid, &sweep_options, &|_| {})
        })
        .map_err(|source| StudyError::Sweep {
            model: key.clone(),
            source,
        })?;
    let mut smallest_infeasible = report
        .points
        .iter()
        .map(|p| (p.scale, p.status))
        .chain(report.limit.probes.iter().map(|p| (p.scale, p.status)))
        .filter(|(_, status)| *status == SynthStatus::Infeasible)
        .map(|(scale, _)| scale * base_relative)
        .reduce(f64::min);
    // The H2 probes near the limit cannot prove infeasibility (the margin of any certificate
    // vanishes there); whether the compared box admits a design is asked of it directly, by the
    // H∞ driver, whose stabilisability verdict must come with a checked proof.
    let compared_unsettled = smallest_infeasible.is_none_or(|b| b > options.comparison_box)
        && report
            .limit
            .largest_feasible
            .is_none_or(|s| s * base_relative < options.comparison_box);
    if compared_unsettled {
        let direct = st.time("the compared box, directly (H∞)", || {
            synthesize(
                &comparison_plant,
                &SynthOptions {
                    method: Method::Hinf,
                    ..synth.clone()
                },
                &mut Silent,
            )
        });
        if direct.is_ok_and(|r| r.status == SynthStatus::Infeasible) {
            smallest_infeasible = Some(options.comparison_box);
        }
    }
    let limit = BoxLimit::new(report, base_relative, smallest_infeasible, options, t);

    let vertex_limit = match limit.largest_scale {
        Some(common) if options.vertex_limit && common < options.limit_grid.stop => {
            let t = Instant::now();
            let grid = ScaleGrid {
                start: common,
                stop: options.limit_grid.stop,
                steps: 2,
            };
            let vertex_options = SweepOptions {
                synth: SynthOptions {
                    lyapunov: Lyapunov::Vertex,
                    ..sweep_options.synth.clone()
                },
                ..sweep_options.clone()
            };
            let report = st
                .time("largest box, vertex-dependent (H2 bisection)", || {
                    sweep(plant, &grid, &vertex_options, &|_| {})
                })
                .map_err(|source| StudyError::Sweep {
                    model: key.clone(),
                    source,
                })?;
            Some(BoxLimit::new(report, base_relative, None, options, t))
        }
        _ => None,
    };

    let mut simulated: Vec<(String, String, DMatrix<f64>)> = paper
        .iter()
        .map(|g| (g.key.clone(), g.label.clone(), g.k.clone()))
        .collect();
    for k in ROBUST_KEYS.into_iter().chain([SPEC_KEY]) {
        if let Some(d) = designs.iter().find(|d| d.key == k) {
            if let Some(gain) = d.gain() {
                simulated.push((d.key.clone(), d.label.clone(), gain.clone()));
            }
        }
    }
    let spec = resolve_spec(problem).map_err(|source| StudyError::Verify {
        model: key.clone(),
        source,
    })?;
    let responses = st.time("responses (x0 and tracking)", || {
        let mut out = Vec::new();
        for (gk, _, k) in &simulated {
            for kind in [RunKind::Stabilize, RunKind::Track] {
                for model in [Model::Linear, Model::Nonlinear] {
                    out.push(respond(
                        input,
                        &spec,
                        (gk, k),
                        kind,
                        model,
                        options.tracking_step,
                    )?);
                }
            }
        }
        Ok::<_, StudyError>(out)
    })?;

    let names = Names::of(problem);
    let verification = st.time("verification across the box", || {
        let mut out = Vec::new();
        for (gk, _, k) in &simulated {
            for model in [Model::Linear, Model::Nonlinear] {
                let vo = VerifyOptions {
                    samples: options.verify_samples,
                    seed: options.seed,
                    model,
                    ..VerifyOptions::default()
                };
                let report =
                    verify(problem, k, &vo, &mut |_| Ok(()), &|_| {}).map_err(|source| {
                        StudyError::Verify {
                            model: key.clone(),
                            source,
                        }
                    })?;
                out.push(BoxVerification {
                    gain: gk.clone(),
                    model,
                    runs: report.aggregates.runs,
                    vertices: report.vertices,
                    samples: report.samples,
                    figures: figures(&report, &names),
                    aggregates: report.aggregates,
                    spec: report.spec,
                });
            }
        }
        Ok::<_, StudyError>(out)
    })?;

    let mut gains: Vec<(String, String, DMatrix<f64>)> = paper
        .iter()
        .map(|g| (g.key.clone(), g.label.clone(), g.k.clone()))
        .collect();
    for c in &comparisons {
        if let Some(r) = &c.riccati {
            let (k, l) = match c.method {
                Method::H2 => ("riccati_h2", "Riccati LQR (nominal)"),
                Method::Hinf => ("riccati_hinf", "Riccati H∞ (nominal)"),
            };
            gains.push((k.into(), l.into(), r.k.clone()));
        }
    }
    for d in &designs {
        if let Some(k) = d.gain() {
            gains.push((d.key.clone(), d.label.clone(), k.clone()));
        }
    }
    let max_scale = if base_relative > 0.0 {
        WORST_CASE_MAX_RELATIVE / base_relative
    } else {
        1.0
    };
    let worst_case = st.time("worst case over the box", || {
        gains
            .par_iter()
            .map(|(gk, label, k)| {
                worst_case_of(&key, plant, (gk, label, k), base_relative, max_scale)
            })
            .collect::<Result<Vec<_>, _>>()
    })?;

    Ok(ModelStudy {
        key: input.key.clone(),
        label: input.label.clone(),
        problem: problem.name.clone(),
        file: problem.source.as_ref().map(|p| p.display().to_string()),
        from_physical: twip.physical.is_some(),
        open_loop,
        paper_gains,
        comparisons,
        designs,
        limit,
        vertex_limit,
        simulated: simulated.into_iter().map(|(k, l, _)| (k, l)).collect(),
        responses,
        verification,
        worst_case,
        spec_design,
        stage_seconds: st.seconds,
    })
}

/// Checks that a model's spec design (if any) is a `[twip]` problem with the model's nominal
/// coefficients and box: only its weights, channels and regions may differ.
fn check_spec_design(input: &ModelInput) -> Result<(), StudyError> {
    let Some(sd) = &input.spec_design else {
        return Ok(());
    };
    let key = input.key.clone();
    let mismatch = |what| StudyError::SpecDesignMismatch {
        model: key.clone(),
        problem: sd.problem.name.clone(),
        what,
    };
    let (Some(model), Some(design)) = (input.problem.twip.as_ref(), sd.problem.twip.as_ref())
    else {
        return Err(StudyError::NotTwip(sd.problem.name.clone()));
    };
    // Both sections were validated when their files were loaded, so their coefficients exist;
    // a failure here is reported as a mismatch rather than passed over.
    let coefficients = |t: &crate::twip::TwipSection| {
        t.nominal_coefficients()
            .map_err(|_| mismatch("coefficients"))
    };
    if coefficients(model)? != coefficients(design)? {
        return Err(mismatch("coefficients"));
    }
    if model.relative_ranges() != design.relative_ranges() {
        return Err(mismatch("box"));
    }
    Ok(())
}

/// Stage 4's spec design (its problem checked by [`check_spec_design`] before the study
/// started): synthesised robustly with the file's H2 channel and regions, appended to `designs`.
fn spec_design(
    input: &ModelInput,
    sd: &SpecDesignInput,
    synth: &SynthOptions,
    st: &mut Stages<'_>,
    designs: &mut Vec<Design>,
) -> Result<SpecDesignSetup, StudyError> {
    let key = input.key.clone();
    let Some(design) = sd.problem.twip.as_ref() else {
        return Err(StudyError::NotTwip(sd.problem.name.clone()));
    };
    let opts = SynthOptions {
        method: sd.method,
        nominal: false,
        regions: sd.problem.regions.clone(),
        ..synth.clone()
    };
    let label = "our robust design for the paper's specs (LMI)";
    let t = Instant::now();
    let result = st
        .time(&format!("{label} design"), || {
            synthesize_with_channel(
                &sd.problem.plant,
                sd.problem.h2_channel.as_ref(),
                &opts,
                &mut Silent,
            )
        })
        .map_err(|source| StudyError::Synth {
            model: key.clone(),
            stage: "spec design",
            source,
        })?;
    let nominal_eigenvalues = result
        .k
        .as_ref()
        .map(|k| eigenvalues_of(&input.problem.plant, k))
        .unwrap_or_default();
    designs.push(Design {
        key: SPEC_KEY.into(),
        label: label.into(),
        result,
        nominal_eigenvalues,
        seconds: t.elapsed().as_secs_f64(),
    });
    Ok(SpecDesignSetup {
        problem: sd.problem.name.clone(),
        file: sd.problem.source.as_ref().map(|p| p.display().to_string()),
        method: sd.method,
        q: design.weights.q.clone(),
        r: design.weights.r.clone(),
        disturbance: design.weights.disturbance.clone(),
        h2_channel: sd.problem.h2_channel.is_some(),
        regions: sd.problem.regions.iter().map(|r| r.to_string()).collect(),
    })
}

/// Stage 8 for one gain: common-P stability certificates only, no bounded-real LMI (see the
/// module docs; on 256 vertices its SDP takes ~20 s a gain), the searches with
/// 16 quasi-random starts and 8 ascents (H∞: 2), the abscissa bound bisected to 1e-3 relative,
/// coverage to 1e-2.
fn worst_case_of(
    model: &str,
    plant: &UncertainPlant,
    (key, label, k): (&String, &String, &DMatrix<f64>),
    base_relative: f64,
    max_scale: f64,
) -> Result<GainWorstCase, StudyError> {
    let err = |source| {
        StudyError::WorstCase(Box::new(super::error::WorstCaseStageError {
            model: model.to_string(),
            gain: key.clone(),
            source,
        }))
    };
    let search = WorstCaseOptions {
        quasi_random_starts: 16,
        ascents: 8,
        hinf_ascents: 2,
        hinf_certificate: false,
        vertex_certificate: false,
        tolerance: 1e-3,
        ..WorstCaseOptions::default()
    };
    let shipped_box = analyze_worst_case(plant, k, &search).map_err(err)?;
    let covered = covered_box(
        plant,
        k,
        &CoveredBoxOptions {
            max_scale,
            rtol: 1e-2,
            vertex_certificate: false,
            search: WorstCaseOptions {
                hinf: false,
                ..search
            },
        },
    )
    .map_err(err)?;
    Ok(GainWorstCase {
        key: key.clone(),
        label: label.clone(),
        certified_relative: covered.certified_scale.map(|s| s * base_relative),
        unstable_relative: covered.unstable_scale.map(|s| s * base_relative),
        shipped_box,
        covered,
    })
}

/// Runs the study on every model (in parallel); `progress(model, stage, seconds)` is called as
/// each stage ends.
pub fn run_study(
    models: &[ModelInput],
    paper: &[GainInput],
    options: &StudyOptions,
    progress: &(dyn Fn(&str, &str, f64) + Sync),
) -> Result<PaperStudy, StudyError> {
    for g in paper {
        if (g.k.nrows(), g.k.ncols()) != (2, 6) {
            return Err(StudyError::GainShape {
                name: g.key.clone(),
                rows: g.k.nrows(),
                cols: g.k.ncols(),
            });
        }
    }
    for m in models {
        if m.problem.twip.is_none() {
            return Err(StudyError::NotTwip(m.key.clone()));
        }
        check_spec_design(m)?;
    }
    let started = Instant::now();
    let studies = models
        .par_iter()
        .map(|m| study_model(m, paper, options, progress))
        .collect::<Result<Vec<_>, _>>()?;
    let torque_limit = studies
        .first()
        .and_then(|s| s.verification.first())
        .map(|v| v.spec.torque_limit)
        .unwrap_or(SimSpec::default().torque_limit);
    Ok(PaperStudy {
        models: studies,
        tracking_step: options.tracking_step,
        verify_samples: options.verify_samples,
        seed: options.seed,
        torque_limit,
        seconds: started.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rebound_peak_is_the_extreme_after_the_first_crossing() {
        // Starts at 0.5, dips to −0.9, rebounds to 0.35, decays.
        let p = [0.5, 0.2, -0.4, -0.9, -0.2, 0.1, 0.35, 0.1, 0.0];
        assert_eq!(rebound_peak(&p), Some(0.35));
        // Negative start: the rebound is the most negative value after crossing.
        let q: Vec<f64> = p.iter().map(|v| -v).collect();
        assert_eq!(rebound_peak(&q), Some(-0.35));
        assert_eq!(rebound_peak(&[0.0, 1.0]), None);
        assert_eq!(rebound_peak(&[1.0, 0.5, 0.1]), None);
    }

    #[test]
    fn spectrum_mismatch_matches_greedily_and_is_relative() {
        let c = [
            Complex64::new(-1.0, 1.0),
            Complex64::new(-1.0, -1.0),
            Complex64::new(-10.0, 0.0),
        ];
        let e = [[-10.1, 0.0], [-1.0, -1.0], [-1.0, 1.0]];
        let m = spectrum_mismatch(&c, &e).unwrap();
        assert!((m - 0.1 / 10.1).abs() < 1e-12, "{m}");
        assert_eq!(spectrum_mismatch(&c, &e[..2]), None);
    }
}
