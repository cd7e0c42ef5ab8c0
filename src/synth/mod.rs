//! State-feedback synthesis by LMIs, solved by Clarabel, with every answer verified.
//!
//! * `formulation` builds the SDPs (H∞ bounded-real lemma, H2) over a list of vertex plants with
//!   a common Lyapunov matrix.
//! * `run` is the basic step: solve on the active vertices, check every vertex by an
//!   eigenvalue test (`certificate`), grow the active set, repeat (exact active-vertex strategy).
//! * `hinf` bisects on γ (recentring the coordinates at each verified level, `coordinates`),
//!   backs off for a usable gain and verifies; `h2` minimises the H2 bound and verifies.
//! * `verification` re-analyses the returned gain with the analysis code at every vertex.
//! * `deadline` settles a result whose time budget ran out.
//!
//! Robust designs certify the whole box: the plant is affine in δ and the LMIs are affine in the
//! plant, so LMIs holding at the vertices hold everywhere in between.

pub(crate) mod certificate;
pub(crate) mod coordinates;
pub(crate) mod deadline;
pub(crate) mod dual_bound;
pub(crate) mod error;
pub(crate) mod extended_lmi;
pub(crate) mod formulation;
pub(crate) mod h2;
pub(crate) mod h2_nominal;
pub(crate) mod hinf;
pub(crate) mod hinf_dual;
pub(crate) mod infeasibility_proof;
pub(crate) mod lqr_lmi;
pub(crate) mod margin;
pub(crate) mod multi_objective;
pub(crate) mod note;
pub(crate) mod observer;
pub(crate) mod options;
pub(crate) mod prechecks;
pub(crate) mod region;
pub(crate) mod result;
pub(crate) mod run;
pub(crate) mod verification;
pub(crate) mod vertex_lyapunov;
pub(crate) mod vertex_set;
pub(crate) mod zero_transfer;

pub use error::SynthError;
pub use formulation::FormulationError;
pub use formulation::H2Output;
pub use h2::LQR_OPTIMALITY_GAP;
pub use note::{BackoffFallback, Balancing, GainSource, LowerBoundSource, Note};
pub use observer::{Silent, SynthObserver};
pub use options::{
    deadline_after, GammaSearch, Lyapunov, Method, Objective, SynthOptions, VertexStrategy,
    DEFAULT_BACKOFF, DEFAULT_MARGIN, DEFAULT_RTOL,
};
pub use region::{Region, RegionError, REGION_TIGHTENING};
pub use result::{
    EpsilonTrial, Infeasibility, MarginTrial, MultiObjectiveCheck, SolverStats, SynthResult,
    SynthStatus, Verification, VertexLyapunovCheck,
};
pub(crate) use vertex_set::DesignPoints;

/// The driver and the SDP builders, for the benches (`benches/lmisyn.rs` enables the feature
/// through its dev-dependency on this crate): not part of the stable API.
#[cfg(feature = "internals")]
#[doc(hidden)]
pub mod internals {
    pub use super::formulation::{h2_lmis, FormulationOptions, GammaSpec, H2Output};
    pub use super::run::{LevelObjective, LevelOutcome, Run};
    pub use super::vertex_set::DesignPoints;
}

use crate::plant::UncertainPlant;
use std::time::Instant;

/// Relative cushion on a nominal H∞ design's computed closed-loop norm when it is reported as
/// `gamma`: the Hamiltonian γ-iteration brackets the norm to relative 2e-10, so any independent
/// computation accurate to 1e-6 stays at or below the reported value.
pub const NOMINAL_NORM_CUSHION: f64 = 1e-6;

/// Designs a state-feedback gain `u = −K x` for `plant` (robust over its box unless
/// `options.nominal`), verified at every design point, within `options.deadline` if given
/// (see `src/synth/deadline.rs` for what a result means when the budget ran out). An observer
/// whose [`SynthObserver::cancelled`] answers `true` stops the run: the result is then
/// [`SynthError::Cancelled`].
///
/// ```
/// use lmisyn::prelude::*;
/// use lmisyn::plant::examples::scalar_plant;
/// use lmisyn::synth::DEFAULT_BACKOFF;
///
/// // x' = −x + w + u, z = [x; u]: the H∞ optimum is γ* = 1/√(1 + a²) = 1/√2 (a = −1, b = 1).
/// let plant = UncertainPlant::certain(scalar_plant(-1.0, 1.0));
/// let r = synthesize(&plant, &SynthOptions::default(), &mut Silent)?;
/// assert_eq!(r.status, SynthStatus::Optimal);
/// // The best verified level is the optimum to the tolerance; the returned gain's γ sits at the
/// // default back-off (1 %) above it, trading γ for a moderate gain.
/// let (best, star) = (r.gamma_best.unwrap(), 0.5f64.sqrt());
/// assert!(best >= star && best <= star * (1.0 + 1e-3), "gamma_best = {best}");
/// let gamma = r.gamma.unwrap();
/// assert!(gamma <= best * (1.0 + DEFAULT_BACKOFF) * (1.0 + 1e-6), "gamma = {gamma}");
/// // Verified a posteriori: the closed loop's own H∞ norm is below the reported γ.
/// assert!(r.verified.unwrap().hinf_norm.unwrap() <= gamma);
/// # Ok::<(), lmisyn::SynthError>(())
/// ```
pub fn synthesize(
    plant: &UncertainPlant,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    synthesize_with_channel(plant, None, options, observer)
}

/// [`synthesize`] with a second performance channel `z2 = C2 x + D22 u` for the H2 part of a
/// mixed design ([`Objective::Mixed`], [`Objective::H2UnderHinfBound`]): `h2_channel` is the
/// plant with `C1 := C2`, `D12 := D22` (same A, B1, B2 and the same parameters and ranges, as
/// [`crate::problem::Problem::h2_channel`] builds it). `None`: both norms on z.
pub fn synthesize_with_channel(
    plant: &UncertainPlant,
    h2_channel: Option<&UncertainPlant>,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    let mut observer = observer::Cancellable::new(observer);
    let outcome = synthesize_observed(plant, h2_channel, options, &mut observer);
    if observer.cancelled {
        return Err(SynthError::Cancelled);
    }
    outcome
}

/// [`synthesize_with_channel`] with the caller's observer wrapped in a
/// [`observer::Cancellable`].
fn synthesize_observed(
    plant: &UncertainPlant,
    h2_channel: Option<&UncertainPlant>,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    options.validate()?;
    if let Some(ch) = h2_channel {
        check_channel(plant, ch)?;
        if options.lyapunov == Lyapunov::Vertex && options.uses_multi_objective() {
            return Err(SynthError::IncompatibleOptions {
                option: "lyapunov = vertex",
                with: "a second performance channel (C2, D22)",
                why: "the vertex-dependent design takes both norms on z",
            });
        }
    }
    let parameters = plant.n_parameters();
    let max = crate::plant::MAX_ENUMERATED_PARAMETERS;
    if !options.nominal && parameters > max {
        return Err(SynthError::TooManyVertices { parameters, max });
    }
    let points = DesignPoints::new(plant, options.nominal).with_deadline(options.deadline);
    if options.method == Method::H2 {
        h2::check_d11(&points)?;
    }
    // Before any SDP, for every driver: finite data, and PBH stabilisability at every point.
    let started = std::time::Instant::now();
    if let Some(reason) = prechecks::stabilizable_everywhere(&points)? {
        return Ok(infeasible_result(
            options,
            &points,
            reason,
            Default::default(),
            started,
        ));
    }
    if points.expired() {
        let mut r = empty_result(
            options,
            &points,
            SynthStatus::TimeLimit,
            format!(
                "the time budget ran out after {:.1} s in the PBH stabilisability pre-check of the {} design points, before any SDP; no gain is reported",
                started.elapsed().as_secs_f64(),
                points.len()
            ),
        );
        r.stats.design_points = points.len();
        r.stats.total_seconds = started.elapsed().as_secs_f64();
        return Ok(r);
    }
    let zero = if points.is_nominal() {
        zero_transfer::transfer_is_zero(&UncertainPlant::certain(plant.nominal.clone()))
    } else {
        zero_transfer::transfer_is_zero(plant)
    };
    if zero {
        let mut r = zero_transfer::design(points, options, observer)?;
        deadline::settle(&mut r, options.deadline);
        return Ok(r);
    }
    let outcome = if options.lyapunov == Lyapunov::Vertex {
        vertex_lyapunov::synthesize_vertex_lyapunov(points, options, observer)
    } else if options.uses_multi_objective() {
        multi_objective::synthesize_multi_objective(points, h2_channel, options, observer)
    } else {
        match options.method {
            Method::Hinf => hinf::synthesize_hinf(points, options, observer),
            Method::H2 => h2::synthesize_h2(points, options, observer),
        }
    };
    let mut r = match outcome {
        // Every design point is finite (checked above), so a non-finite SDP coefficient is an
        // overflow in forming products of the data (e.g. a box of ±1e300): a numerical outcome
        // of this data in double precision, not a malformed request.
        Err(SynthError::Formulation(
            FormulationError::Lmi(crate::lmi::LmiError::NonFinite { .. })
            | FormulationError::NonFiniteVertex { .. },
        )) => {
            let mut r = empty_result(
                options,
                &points,
                SynthStatus::NumericalFailure,
                "the SDP data overflow double precision (products of the box's data exceed 1e308): nothing is claimed; rescale the problem or shrink the box".into(),
            );
            r.stats.design_points = points.len();
            r.stats.total_seconds = started.elapsed().as_secs_f64();
            r
        }
        other => other?,
    };
    deadline::settle(&mut r, options.deadline);
    Ok(r)
}

/// The H2 channel must share the plant's A, B1, B2 and its parameters (names and ranges) and
/// directions of those.
fn check_channel(plant: &UncertainPlant, ch: &UncertainPlant) -> Result<(), SynthError> {
    let (p, q) = (&plant.nominal, &ch.nominal);
    let why = if p.a != q.a || p.b1 != q.b1 || p.b2 != q.b2 {
        Some("A, B1 and B2 must be the plant's".to_string())
    } else if plant.parameters.len() != ch.parameters.len() {
        Some("the parameters must be the plant's".to_string())
    } else if q.d12.ncols() != p.n_inputs() || q.c1.ncols() != p.n_states() {
        Some(format!(
            "C2 must have {} columns and D22 {} columns",
            p.n_states(),
            p.n_inputs()
        ))
    } else {
        plant
            .parameters
            .iter()
            .zip(&ch.parameters)
            .find(|(a, b)| {
                a.name != b.name
                    || a.lo != b.lo
                    || a.hi != b.hi
                    || a.direction.a != b.direction.a
                    || a.direction.b1 != b.direction.b1
                    || a.direction.b2 != b.direction.b2
            })
            .map(|(a, _)| format!("parameter {} differs from the plant's", a.name))
    };
    match why {
        Some(why) => Err(SynthError::ChannelMismatch { why }),
        None => Ok(()),
    }
}

/// A result without a gain.
pub(crate) fn empty_result(
    options: &SynthOptions,
    points: &DesignPoints,
    status: SynthStatus,
    message: String,
) -> SynthResult {
    SynthResult {
        status,
        method: options.method,
        robust: !points.is_nominal(),
        search: options.search,
        vertex_strategy: options.vertices,
        gamma: None,
        gamma_lower: None,
        gamma_lower_gain_limit: None,
        certified_gap: None,
        gamma_best: None,
        gamma_certificate: None,
        backoff: None,
        alpha: options.decay_rate,
        k: None,
        x: None,
        verified: None,
        infeasibility: None,
        message,
        notes: Vec::new(),
        stats: SolverStats::default(),
        multi_objective: None,
        lyapunov: options::Lyapunov::Common,
        vertex_lyapunov: None,
    }
}

pub(crate) fn infeasible_result(
    options: &SynthOptions,
    points: &DesignPoints,
    reason: Infeasibility,
    stats: SolverStats,
    started: Instant,
) -> SynthResult {
    let mut r = empty_result(
        options,
        points,
        SynthStatus::Infeasible,
        reason.reason.clone(),
    );
    r.infeasibility = Some(reason);
    r.stats = stats;
    r.stats.design_points = points.len();
    r.stats.total_seconds = started.elapsed().as_secs_f64();
    r
}

/// The `infeasible` result of a box that the stabilisability SDP proved not quadratically
/// stabilisable (with the decay rate, if any): no common-Lyapunov state feedback exists.
pub(crate) fn not_quadratically_stabilizable(
    options: &SynthOptions,
    points: &DesignPoints,
    proof: infeasibility_proof::StabilizabilityProof,
    stats: SolverStats,
    started: Instant,
) -> SynthResult {
    let reason = format!(
        "no common-Lyapunov state feedback {}for this box: the {} design points are not quadratically stabilisable{} (try a smaller box: lmisyn sweep)",
        if proof.gain_limit.is_infinite() {
            "exists ".to_string()
        } else {
            format!("with ||K||_2 < {:.3e} exists ", proof.gain_limit)
        },
        points.len(),
        if proof.decay_rate > options.decay_rate {
            format!(
                " with decay rate {:.3e} (proven at this small rate rather than at {}: see the note)",
                proof.decay_rate, options.decay_rate
            )
        } else if options.decay_rate > 0.0 {
            format!(" with decay rate {}", options.decay_rate)
        } else {
            String::new()
        }
    );
    let mut r = infeasible_result(
        options,
        points,
        Infeasibility {
            reason,
            vertex: None,
            delta: None,
        },
        stats,
        started,
    );
    r.notes.push(Note::InfeasibilityProven {
        margin: proof.margin,
        gain_limit: proof.gain_limit,
        decay_rate: proof.decay_rate,
    });
    r
}
