//! The remarks a synthesis attaches to its result ([`super::SynthResult::notes`]): what went
//! wrong on the way and what was done about it, where a figure came from, what was not reported
//! and why.
//!
//! Each remark is a [`Note`] variant carrying its figures as typed fields; [`Note::code`] is a
//! stable snake_case name of the variant, and `Display` gives the sentence the reports print.
//! In JSON a note is `{"code": ..., "text": ...}` (docs/contracts.md#synth lists the codes).

use super::formulation::H2Output;
use super::options::Method;
use super::result::SynthStatus;
use crate::lmi::SolveStatus;
use serde::ser::{Serialize, SerializeStruct, Serializer};
use std::fmt;

/// One remark of a synthesis run.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Note {
    /// The gain stage of a multi-objective design (minimum gain bound at the back-off) gave no
    /// certificate: the first stage's gain is reported.
    GainStageFailed {
        /// Clarabel's status of the gain stage.
        status: crate::lmi::SolveStatus,
    },
    /// A vertex-dependent design (`lyapunov = vertex`): its certificate covers constant
    /// parameters only (time-varying ones would add `dP/dt` to the LMIs).
    ConstantParametersOnly {
        /// Design points the certificate was checked at (every vertex).
        points: u64,
    },
    /// The vertex-dependent search certified no better level than the common-Lyapunov design,
    /// which is returned (it is a vertex-dependent certificate with `P_i = X`, and covers
    /// time-varying parameters too).
    VertexNotBetter {
        /// The common design's level.
        common: f64,
        /// The best certified vertex-dependent level (`None`: none certified).
        vertex: Option<f64>,
    },
    /// The time budget ran out while a verified gain existed: the gain is the best verified one
    /// found in time, and later notes about failed solves refer to SDPs that were not run.
    TimeBudgetRanOut {
        /// Wall-clock seconds the synthesis took.
        seconds: f64,
        /// SDPs cut short or not run because of the deadline.
        hits: usize,
    },
    /// The time budget ran out before a verified gain was found; this is what the driver
    /// itself had concluded (its message, which the result's message replaces).
    DriverVerdict {
        /// The driver's own message.
        message: String,
    },
    /// (Some of) the SDPs ran in balanced coordinates (a diagonal state scaling of the plant
    /// data), and why.
    BalancedCoordinates {
        /// Why the balanced coordinates were used.
        reason: Balancing,
    },
    /// A conditioning solve ended just outside the LMIs; its answer was blended with an interior
    /// certificate.
    ConditioningSolveBlended {
        /// How the conditioning solve ended.
        status: SolveStatus,
        /// The weight θ of its answer in the blend.
        weight: f64,
    },
    /// Nominal H2: the gain is the LQR LMI's, `K = (D12'D12)⁻¹ (B2'P + D12'C1)` with the LQR
    /// LMI's P; X is its closed-loop Gramian plus a margin.
    LqrLmiGain {
        /// Which solve P came from.
        source: GainSource,
        /// The gain's closed-loop H2 norm.
        norm: f64,
    },
    /// Nominal H2 by the (X, Y) SDP: the gain is `K = (D12'D12)⁻¹ (B2'P + D12'C1)` from a P,
    /// whose closed-loop H2 norm is below the primal gain `−Y X⁻¹`'s.
    RiccatiGain {
        /// Which solve P came from.
        source: GainSource,
        /// The gain's closed-loop H2 norm.
        norm: f64,
        /// The primal gain's closed-loop H2 norm (`None`: not finite).
        primal_norm: Option<f64>,
    },
    /// Nominal H2: the LQR LMI's certified lower bound `√trace(B1'PB1)` is reported as
    /// `gamma_lower`.
    LqrLowerBound {
        /// The lower bound.
        lower: f64,
        /// `(γ − lower) / γ`: how far (relative) the gain can be from the optimal H2 norm.
        gap: f64,
    },
    /// A lower bound exceeds (contradicts) a verified norm, so it is not reported.
    LowerBoundRejected {
        /// Where the bound came from.
        source: LowerBoundSource,
        /// The rejected bound.
        bound: f64,
        /// The verified norm it exceeds.
        verified: f64,
        /// A robust design: the verified norm is the worst over the vertices.
        robust: bool,
    },
    /// Nominal H2: the LQR LMI's gain is proven within [`super::LQR_OPTIMALITY_GAP`] of the
    /// optimum, so the (X, Y) SDP was not solved.
    XySdpSkipped,
    /// Nominal H2: the LQR LMI's verified gain is not proven within
    /// [`super::LQR_OPTIMALITY_GAP`] of the optimum, so the (X, Y) SDP runs as well.
    LqrGainNotProvenOptimal {
        /// The proven relative gap; `None` without a certified lower bound.
        gap: Option<f64>,
    },
    /// Nominal H2: the LQR LMI's gain failed verification; the (X, Y) SDP runs instead.
    LqrGainFailedVerification {
        /// The verification's message.
        reason: String,
    },
    /// Nominal H2: the (X, Y) SDP route ended without a gain; the result is the LQR LMI's
    /// verified gain (as `feasible`).
    XySdpRouteEnded {
        /// The SDP route's status.
        status: SynthStatus,
        /// The SDP route's message.
        message: String,
    },
    /// Every H2 solve failed, and the quadratic-stabilisability SDP's infeasibility verdict
    /// proves nothing either.
    StabilizabilityUndecided {
        /// Why that verdict proves nothing.
        why: String,
    },
    /// The H2 SDP failed numerically; the quadratic-stabilisability SDP decided (infeasible)
    /// instead.
    StabilizabilitySdpDecided,
    /// A stabilisability SDP ended infeasible, but its dual certificate does not prove it
    /// (`src/synth/infeasibility_proof.rs`): the verdict is not taken.
    InfeasibilityNotProven {
        /// What the independent check found.
        why: String,
    },
    /// The infeasibility verdict's dual certificate passed the independent check.
    InfeasibilityProven {
        /// Rounding-aware `λ_min(G)` of the normalised certificate.
        margin: f64,
        /// No gain with `‖K‖₂` below this works (∞: none at all).
        gain_limit: f64,
        /// The decay rate the proof holds for.
        decay_rate: f64,
    },
    /// An H2 SDP's infeasibility verdict proves nothing and was not taken as a verdict (the H2
    /// LMIs are feasible exactly when the points are quadratically stabilisable).
    H2InfeasibilityNotTaken {
        /// Why the verdict proves nothing.
        why: String,
    },
    /// The polished H2 certificate failed verification; the gain is the first solve's.
    PolishedCertificateFailed {
        /// The verification's message.
        reason: String,
    },
    /// Every H2 solve with the first output constraint failed; another form solved.
    H2OutputForm {
        /// The form tried first.
        failed: H2Output,
        /// The form that solved.
        solved: H2Output,
    },
    /// H2: solved only with the strictness margin raised.
    MarginRaised {
        /// The margin that worked.
        margin: f64,
    },
    /// H2: a solve missed the LMIs by the solver's tolerance; the solves after it ran in
    /// coordinates centred at its X.
    RecenteredAtMiss,
    /// H2: every solve failed; the quadratic-stabilisability margin SDP's certificate, scaled by
    /// `scale` so that it satisfies the H2 Lyapunov LMI, centred the solve that succeeded.
    H2FromStabilizingCertificate {
        /// The factor c on the certificate (twice the smallest that satisfies the LMI).
        scale: f64,
    },
    /// The analysis code found the closed-loop norm above the certificate's bound; the verified
    /// value is reported.
    AnalysisAboveCertificate {
        /// Which norm (`H2`: ‖T‖₂, `Hinf`: ‖T‖∞).
        method: Method,
        /// The norm the analysis found.
        analyzed: f64,
        /// The certificate's bound.
        certificate: f64,
    },
    /// Nominal H2: γ is the closed loop's H2 norm (Lyapunov equation), below the certificate's
    /// bound `√trace(Z X⁻¹ Z')`.
    NominalH2Norm {
        /// The closed loop's H2 norm.
        norm: f64,
        /// The certificate's bound.
        bound: f64,
    },
    /// The SDP the certificate came from did not end "solved"; the gain was verified anyway (the
    /// result is `feasible`).
    InexactSolveVerified {
        /// The design (`H2`: the H2 SDP; `Hinf`: the direct min-γ SDP).
        method: Method,
        /// How the SDP ended.
        status: SolveStatus,
    },
    /// H∞ bisection stopped early: the solver fails (rather than deciding) this close to the
    /// optimum.
    BisectionStalled {
        /// The relative bracket `γ_best / γ_lo − 1` reached.
        bracket: f64,
    },
    /// H∞: no lower-bound certificate was attempted (the lower end is a solver failure, and the
    /// problem is large).
    LowerBoundNotAttempted {
        /// The state count above which the certificate SDPs are skipped.
        max_states: usize,
    },
    /// H∞ bisect: no certified lower bound attempted: the margin SDP that would give one is too
    /// large for its worth (its bounded-real matrix has more than `max_rows` rows).
    LowerBoundSkipped {
        /// Rows of the bounded-real matrix, `n + nw + nz`.
        rows: usize,
        /// The size above which the certifying margin SDP is skipped.
        max_rows: usize,
    },
    /// H∞: the lower end of the bracket is a solver failure, not an infeasibility proof.
    LowerEndSolverFailure {
        /// The lower end.
        gamma: f64,
    },
    /// H∞ bisection did not reach the requested tolerance.
    BisectionNotConverged,
    /// H∞: the verified direct solution and the repaired dual bound of one margin SDP just
    /// below it are within rtol: no bisection ran.
    CertifiedAtTheSeed {
        /// `gamma_best / gamma_lower − 1`.
        gap: f64,
    },
    /// H∞ robust, too large for a certifying margin SDP, below a verified direct solution: the
    /// first failed level ended the search (levels there cannot be verified beyond the direct
    /// solve's gap tolerance; they serve only as infeasibility verdicts).
    FirstFailureEndsSearch {
        /// The failed level, the bracket's lower end.
        gamma: f64,
    },
    /// H∞: the conditioning solves succeeded only at a larger back-off than requested.
    BackoffRaised {
        /// The back-off used.
        backoff: f64,
        /// The back-off requested.
        requested: f64,
    },
    /// H∞: a back-off solve failed; the gain comes from an earlier certificate.
    BackoffFallback {
        /// What failed and where the gain comes from.
        fallback: BackoffFallback,
    },
    /// H∞: the gain blends the best level's certificate with a well-conditioned one found at a
    /// larger back-off.
    BlendedGain {
        /// The best level's weight θ.
        theta: f64,
        /// The well-conditioned certificate's weight.
        weight: f64,
        /// The back-off at which the well-conditioned certificate was found.
        ladder_backoff: f64,
        /// The back-off of the blend.
        backoff: f64,
        /// `‖K‖_F` of the well-conditioned certificate's own gain (`None`: not computable).
        ladder_gain_norm: Option<f64>,
    },
    /// `--search dual`: what the gain bound `‖K‖₂ ≤ max_gain` costs in γ.
    GainBoundCost {
        /// The bound on ‖K‖₂.
        max_gain: f64,
        /// γ with the bound.
        gamma: f64,
        /// The best γ without it.
        best: f64,
    },
    /// `--search dual`: no gain met the gain bound; the gain is the back-off one without it.
    GainBoundUnmet {
        /// The bound on ‖K‖₂.
        max_gain: f64,
    },
    /// `--search dual`: margin SDPs that gave no usable answer.
    UndecidedMarginSdps {
        /// How many.
        count: usize,
    },
    /// `--search dual`: the bracket did not close to `rtol`.
    DualBracketOpen {
        /// The requested relative tolerance.
        rtol: f64,
        /// The largest level decided infeasible, if any.
        largest_infeasible: Option<f64>,
    },
    /// `--search dual`: the certified bracket (repaired dual) is wider than `rtol`.
    CertifiedBracketWide {
        /// The certified lower bound.
        lower: f64,
        /// The best verified γ.
        best: f64,
        /// The requested relative tolerance.
        rtol: f64,
    },
    /// `--search dual`: no certified lower bound (none of the duals survives the repair).
    NoCertifiedLowerBound,
}

/// Why the SDPs ran in balanced coordinates ([`Note::BalancedCoordinates`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Balancing {
    /// H2: every solve failed in the plant's own coordinates.
    H2SolvesFailed,
    /// H2: the first certificate came from an inexact solve, and the solve in balanced
    /// coordinates certified a smaller bound.
    SmallerH2Bound {
        /// How the first certificate's solve ended.
        first_status: SolveStatus,
        /// The bound certified in balanced coordinates.
        bound: f64,
        /// The first certificate's bound.
        first_bound: f64,
    },
    /// H∞ bisection: the seeding SDP failed in the plant's own coordinates.
    SeedFailed,
    /// `--search dual`: balanced up front, the scaling changing the data appreciably.
    UpFront,
}

/// Where the P of a Riccati-form gain `K = (D12'D12)⁻¹ (B2'P + D12'C1)` came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum GainSource {
    /// The dual of the H2 SDP's Lyapunov LMI.
    H2SdpDual,
    /// The LQR LMI `max trace(P)` s.t. `M(P) ⪰ 0`.
    LqrLmi,
    /// The LQR LMI re-solved in coordinates where its P is the identity.
    LqrLmiRecentered,
}

/// Where a rejected lower bound came from ([`Note::LowerBoundRejected`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum LowerBoundSource {
    /// Nominal H2: the LQR LMI's `√trace(B1'PB1)`.
    LqrLmi,
    /// H∞ (`bisect` and `dual`): the repaired dual bound of a margin SDP.
    RepairedDual,
}

/// Which back-off solve failed, and so which certificate the gain is ([`Note::BackoffFallback`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum BackoffFallback {
    /// Bisection: the min-‖K X K'‖ solve failed or ran out of its time; the gain maximises
    /// `λ_min(X)`.
    MinGainFailed {
        /// The time allowed to each SDP, in seconds.
        time_cap: f64,
        /// The back-off.
        backoff: f64,
    },
    /// Bisection: the max-`λ_min(X)` solves failed; the gain is the feasibility solve's.
    MaxLambdaMinFailed {
        /// The back-off.
        backoff: f64,
    },
    /// Bisection: every back-off solve failed; the gain is the best verified level's own.
    BackoffSolvesFailed,
    /// Bisection: the blend with the best certificate failed its re-check; the gain is the
    /// back-off ladder's.
    BlendFailed {
        /// The ladder's back-off.
        backoff: f64,
    },
    /// `--search dual`: the margin SDP at the back-off gave no certificate; the gain is the best
    /// level's own.
    MarginSdpFailed {
        /// The back-off.
        backoff: f64,
    },
    /// `--search dual`: the min-‖K X K'‖ solve failed; the gain is the margin SDP's certificate.
    DualMinGainFailed {
        /// The back-off.
        backoff: f64,
    },
}

impl Note {
    /// A stable snake_case name of the variant (the `code` of the note in JSON).
    pub fn code(&self) -> &'static str {
        match self {
            Note::GainStageFailed { .. } => "gain_stage_failed",
            Note::ConstantParametersOnly { .. } => "constant_parameters_only",
            Note::VertexNotBetter { .. } => "vertex_not_better",
            Note::TimeBudgetRanOut { .. } => "time_budget_ran_out",
            Note::DriverVerdict { .. } => "driver_verdict",
            Note::BalancedCoordinates { .. } => "balanced_coordinates",
            Note::ConditioningSolveBlended { .. } => "conditioning_solve_blended",
            Note::LqrLmiGain { .. } => "lqr_lmi_gain",
            Note::RiccatiGain { .. } => "riccati_gain",
            Note::LqrLowerBound { .. } => "lqr_lower_bound",
            Note::LowerBoundRejected { .. } => "lower_bound_rejected",
            Note::XySdpSkipped => "xy_sdp_skipped",
            Note::LqrGainNotProvenOptimal { .. } => "lqr_gain_not_proven_optimal",
            Note::LqrGainFailedVerification { .. } => "lqr_gain_failed_verification",
            Note::XySdpRouteEnded { .. } => "xy_sdp_route_ended",
            Note::StabilizabilityUndecided { .. } => "stabilizability_undecided",
            Note::StabilizabilitySdpDecided => "stabilizability_sdp_decided",
            Note::InfeasibilityNotProven { .. } => "infeasibility_not_proven",
            Note::InfeasibilityProven { .. } => "infeasibility_proven",
            Note::H2InfeasibilityNotTaken { .. } => "h2_infeasibility_not_taken",
            Note::PolishedCertificateFailed { .. } => "polished_certificate_failed",
            Note::H2OutputForm { .. } => "h2_output_form",
            Note::MarginRaised { .. } => "margin_raised",
            Note::RecenteredAtMiss => "recentered_at_miss",
            Note::H2FromStabilizingCertificate { .. } => "h2_from_stabilizing_certificate",
            Note::AnalysisAboveCertificate { .. } => "analysis_above_certificate",
            Note::NominalH2Norm { .. } => "nominal_h2_norm",
            Note::InexactSolveVerified { .. } => "inexact_solve_verified",
            Note::BisectionStalled { .. } => "bisection_stalled",
            Note::LowerBoundNotAttempted { .. } => "lower_bound_not_attempted",
            Note::LowerBoundSkipped { .. } => "lower_bound_skipped",
            Note::LowerEndSolverFailure { .. } => "lower_end_solver_failure",
            Note::BisectionNotConverged => "bisection_not_converged",
            Note::CertifiedAtTheSeed { .. } => "certified_at_the_seed",
            Note::FirstFailureEndsSearch { .. } => "first_failure_ends_search",
            Note::BackoffRaised { .. } => "backoff_raised",
            Note::BackoffFallback { .. } => "backoff_fallback",
            Note::BlendedGain { .. } => "blended_gain",
            Note::GainBoundCost { .. } => "gain_bound_cost",
            Note::GainBoundUnmet { .. } => "gain_bound_unmet",
            Note::UndecidedMarginSdps { .. } => "undecided_margin_sdps",
            Note::DualBracketOpen { .. } => "dual_bracket_open",
            Note::CertifiedBracketWide { .. } => "certified_bracket_wide",
            Note::NoCertifiedLowerBound => "no_certified_lower_bound",
        }
    }
}

impl fmt::Display for GainSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            GainSource::H2SdpDual => "the dual of the H2 SDP's Lyapunov LMI",
            GainSource::LqrLmi => "from the LQR LMI max trace(P) s.t. M(P) >= 0",
            GainSource::LqrLmiRecentered => {
                "from the LQR LMI re-solved where its P is the identity"
            }
        })
    }
}

impl fmt::Display for Note {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Note::GainStageFailed { status } => write!(f, "the gain stage (smallest gain bound at the back-off) ended {status:?} without a certificate at every point: the gain is the first stage's"),
            Note::ConstantParametersOnly { points } => write!(f, "the certificate has one Lyapunov matrix per vertex (checked at all {points} design points): it proves the bound for every constant parameter value in the box, not for parameters that vary in time (--lyapunov common covers those)"),
            Note::VertexNotBetter { common, vertex } => match vertex {
                Some(v) => write!(f, "the vertex-dependent search certified {v:.6e}, not below the common-Lyapunov design's {common:.6e}: the common design is returned (it covers time-varying parameters too)"),
                None => write!(f, "the vertex-dependent search certified no level at any scalar it tried: the common-Lyapunov design ({common:.6e}) is returned"),
            },
            Note::TimeBudgetRanOut { seconds, hits } => write!(f, "the time budget ran out after {seconds:.1} s ({hits} SDP(s) cut short or not run): the gain is the best verified one found in time; later notes about failed solves refer to SDPs that were not run"),
            Note::DriverVerdict { message } => write!(f, "the driver's own verdict: {message}"),
            Note::BalancedCoordinates { reason } => match reason {
                Balancing::H2SolvesFailed => f.write_str("every H2 solve failed in the plant's own coordinates; the solves after them ran in balanced coordinates (a diagonal state scaling)"),
                Balancing::SmallerH2Bound { first_status, bound, first_bound } => write!(f, "the first certificate came from an {first_status:?} solve; the solve in balanced coordinates (a diagonal state scaling) certified a smaller bound ({bound:.6e} against {first_bound:.6e})"),
                Balancing::SeedFailed => f.write_str("the seeding SDP failed in the plant's own coordinates; every SDP after it ran in balanced coordinates (a diagonal state scaling)"),
                Balancing::UpFront => f.write_str("the SDPs ran in balanced state coordinates (a diagonal power-of-two scaling of the plant data)"),
            },
            Note::ConditioningSolveBlended { status, weight } => write!(f, "a conditioning solve ended {status:?} just outside the LMIs; its answer was blended with an interior certificate (weight {weight})"),
            Note::LqrLmiGain { source, norm } => write!(f, "the gain is K = (D12'D12)^-1 (B2'P + D12'C1) with P {source} (closed-loop H2 norm {norm:.15e}); X is its closed-loop Gramian plus a margin"),
            Note::RiccatiGain { source, norm, primal_norm } => {
                let primal = primal_norm.map_or("not finite".into(), |v| format!("{v:.15e}"));
                write!(f, "the gain is K = (D12'D12)^-1 (B2'P + D12'C1) with P {source} (closed-loop H2 norm {norm:.15e}, the primal -Y X^-1's {primal}); X is its closed-loop Gramian plus a margin")
            }
            Note::LqrLowerBound { lower, gap } => write!(f, "certified lower bound sqrt(trace(B1'PB1)) = {lower:.10e} from a P with M(P) >= 0 (LQR LMI): the gain is within {gap:.1e} (relative) of the optimal H2 norm"),
            Note::LowerBoundRejected { source, bound, verified, robust } => match source {
                LowerBoundSource::LqrLmi => write!(f, "the LQR LMI's lower bound {bound:.10e} exceeds the verified norm {verified:.10e}; not reported"),
                LowerBoundSource::RepairedDual => write!(f, "the dual bound {bound:e} exceeds the verified {} {verified:e}; no lower bound is reported", if *robust { "worst vertex norm" } else { "closed-loop norm" }),
            },
            Note::XySdpSkipped => f.write_str("the (X, Y) SDP was not needed (--no-lqr-lmi solves it)"),
            Note::LqrGainNotProvenOptimal { gap } => match gap {
                Some(gap) => write!(f, "the LQR LMI's verified gain is proven within {gap:.1e} (relative) of the optimum only, not {:e}: the (X, Y) SDP runs as well", super::LQR_OPTIMALITY_GAP),
                None => f.write_str("the LQR LMI gave a verified gain but no certified lower bound: the (X, Y) SDP runs as well"),
            },
            Note::LqrGainFailedVerification { reason } => write!(f, "the LQR LMI's gain failed verification ({reason}); the (X, Y) SDP runs instead"),
            Note::XySdpRouteEnded { status, message } => write!(f, "the (X, Y) SDP route ended {status:?} ({message}); the result is the LQR LMI's verified gain"),
            Note::StabilizabilityUndecided { why } => write!(f, "every H2 solve failed, and {why}"),
            Note::StabilizabilitySdpDecided => f.write_str("the H2 SDP failed numerically; the quadratic-stabilisability SDP decided instead"),
            Note::InfeasibilityNotProven { why } => write!(f, "the quadratic-stabilisability SDP ended infeasible, but {why}: not taken as a verdict"),
            Note::InfeasibilityProven { margin, gain_limit, decay_rate } => {
                write!(f, "infeasibility proven by a dual certificate checked in rounding-aware arithmetic (lambda_min(G) = {margin:.3e} > 0): ")?;
                if gain_limit.is_infinite() { f.write_str("no gain")?; } else { write!(f, "no gain with ||K||_2 < {gain_limit:.3e}")?; }
                if *decay_rate > 0.0 { write!(f, " gives every point a common-Lyapunov decay rate {decay_rate:.3e}") } else { f.write_str(" stabilises every point with a common Lyapunov matrix") }
            }
            Note::H2InfeasibilityNotTaken { why } => write!(f, "{why} (the H2 LMIs are feasible exactly when the points are quadratically stabilisable); not taken as a verdict"),
            Note::PolishedCertificateFailed { reason } => write!(f, "the polished certificate failed verification ({reason}); the gain is the first solve's"),
            Note::H2OutputForm { failed, solved } => write!(f, "every H2 solve with the {failed:?} output constraint failed; the {solved:?} form solved"),
            Note::MarginRaised { margin } => write!(f, "solved with the strictness margin raised to {margin:e}"),
            Note::RecenteredAtMiss => f.write_str("a solve missed the LMIs by the solver's tolerance; the solves after it ran in coordinates centred at its X"),
            Note::H2FromStabilizingCertificate { scale } => write!(f, "every H2 solve failed near the edge of quadratic stabilisability; the stabilisability margin SDP's certificate, scaled by {scale:.3e} (where it satisfies the H2 Lyapunov LMI), centred the solve that succeeded, with the outputs scaled to a bound of order one"),
            Note::AnalysisAboveCertificate { method, analyzed, certificate } => write!(f, "the analysis found ||T||{} = {analyzed:.10e} above the certificate's {certificate:.10e}; reporting the verified value", match method { Method::H2 => "2", Method::Hinf => "inf" }),
            Note::NominalH2Norm { norm, bound } => write!(f, "nominal design: gamma is the closed loop's H2 norm {norm:.10e} (Lyapunov equation); the certificate X's bound sqrt(trace(Z X^-1 Z')) = {bound:.10e}"),
            Note::InexactSolveVerified { method: Method::H2, status } => write!(f, "the SDP ended {status:?}; the certificate was verified anyway"),
            Note::InexactSolveVerified { method: Method::Hinf, status } => write!(f, "the direct SDP ended {status:?}; the gain was verified anyway"),
            Note::BisectionStalled { bracket } => write!(f, "bisection stopped at a relative bracket of {bracket:.1e}: the solver fails (rather than deciding) this close to the optimum"),
            Note::LowerBoundNotAttempted { max_states } => write!(f, "no lower-bound certificate attempted: the lower end is a solver failure, and above {max_states} states the certificate SDPs have not been seen to decide"),
            Note::LowerBoundSkipped { rows, max_rows } => write!(f, "no certified lower bound attempted: the margin SDP that gives one has a bounded-real matrix of {rows} rows (above {max_rows}), where it costs more than the bisection itself"),
            Note::LowerEndSolverFailure { gamma } => write!(f, "the lower end of the bracket ({gamma:.6e}) is a solver failure, not an infeasibility proof: the optimum lies at or below gamma_best"),
            Note::BisectionNotConverged => f.write_str("the bisection did not reach the requested tolerance"),
            Note::FirstFailureEndsSearch { gamma } => write!(f, "the search below the verified direct min-gamma solution ended at its first failed level ({gamma:.6e}): no level there can be verified beyond the direct solve's gap tolerance, and the solver does not decide this close; the optimum lies at or below gamma_best"),
            Note::CertifiedAtTheSeed { gap } => write!(f, "no bisection was needed: the direct min-gamma solution is verified and the repaired dual bound just below it is within {gap:.1e} of it"),
            Note::BackoffRaised { backoff, requested } => write!(f, "the conditioning solves succeeded only at back-off {backoff:e} (not {requested:e}): closer to the optimum X is too near singular for the solver (the optimal gains grow without bound)"),
            Note::BackoffFallback { fallback } => match fallback {
                BackoffFallback::MinGainFailed { time_cap, backoff } => write!(f, "the min-||K X K'|| solve failed or ran out of its time (at most {time_cap:.1} s per SDP); the gain maximises lambda_min(X) at back-off {backoff:e}"),
                BackoffFallback::MaxLambdaMinFailed { backoff } => write!(f, "the max-lambda_min(X) solves failed; the gain is the feasibility solve's at back-off {backoff:e}"),
                BackoffFallback::BackoffSolvesFailed => f.write_str("the back-off solves failed; the gain is the best verified level's own (it may be large)"),
                BackoffFallback::BlendFailed { backoff } => write!(f, "the blend of the best certificate with the back-off {backoff:e} one failed its re-check; the gain is the latter's"),
                BackoffFallback::MarginSdpFailed { backoff } => write!(f, "the margin SDP at the back-off {backoff:e} gave no certificate; the gain is the best level's own (it may be large)"),
                BackoffFallback::DualMinGainFailed { backoff } => write!(f, "the min-||K X K'|| solve at back-off {backoff:e} failed; the gain is the margin SDP's certificate at the back-off"),
            },
            Note::BlendedGain { theta, weight, ladder_backoff, backoff, ladder_gain_norm } => {
                let gain = ladder_gain_norm.map_or("?".into(), |v| format!("{v:.3e}"));
                write!(f, "the gain blends the best level's certificate (weight {theta:.4}) with the well-conditioned one found at back-off {ladder_backoff:.1e} (weight {weight:.2e}): back-off {backoff:.1e}, X >= {weight:.2e} X_B; the latter alone has ||K||_F = {gain} (use --backoff {ladder_backoff:.1e} for it)")
            }
            Note::GainBoundCost { max_gain, gamma, best } => write!(f, "the gain bound ||K||_2 <= {max_gain} (the sufficient LMI X >= xI, ||Y||_2 <= {max_gain} x) costs gamma {gamma:.6e} against the best {best:.6e} (+{:.2} %)", 100.0 * (gamma / best - 1.0)),
            Note::GainBoundUnmet { max_gain } => write!(f, "no gain met the sufficient LMI bound ||K||_2 <= {max_gain} (X >= xI, ||Y||_2 <= {max_gain} x); the gain is the back-off one without it"),
            Note::UndecidedMarginSdps { count } => write!(f, "{count} margin SDP(s) gave no usable answer (they did not move the bracket)"),
            Note::DualBracketOpen { rtol, largest_infeasible } => write!(f, "the bracket did not close to rtol = {rtol:e}: the largest level decided infeasible is {}", largest_infeasible.map_or("none".into(), |l| format!("{l:.6e}"))),
            Note::CertifiedBracketWide { lower, best, rtol } => write!(f, "the certified bracket [{lower:.6e}, {best:.6e}] (repaired dual) is wider than rtol = {rtol:e}"),
            Note::NoCertifiedLowerBound => f.write_str("no certified lower bound: the duals gave none that survives the repair"),
        }
    }
}

/// `{"code": ..., "text": ...}`.
impl Serialize for Note {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serialize_coded(self.code(), &self.to_string(), serializer)
    }
}

/// The JSON of a remark, `{"code": code, "text": text}` (synthesis and sweep notes alike).
pub(crate) fn serialize_coded<S: Serializer>(
    code: &str,
    text: &str,
    serializer: S,
) -> Result<S::Ok, S::Error> {
    let mut s = serializer.serialize_struct("Note", 2)?;
    s.serialize_field("code", code)?;
    s.serialize_field("text", text)?;
    s.end()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn json_carries_the_code_and_the_display_text_only() {
        let notes = [
            Note::XySdpSkipped,
            Note::TimeBudgetRanOut {
                seconds: 2.04,
                hits: 3,
            },
            Note::BalancedCoordinates {
                reason: Balancing::SmallerH2Bound {
                    first_status: SolveStatus::AlmostSolved,
                    bound: 1.5,
                    first_bound: 198.0,
                },
            },
        ];
        let codes = [
            "xy_sdp_skipped",
            "time_budget_ran_out",
            "balanced_coordinates",
        ];
        for (note, code) in notes.iter().zip(codes) {
            assert_eq!(note.code(), code);
            let value = serde_json::to_value(note).unwrap();
            let object = value.as_object().unwrap();
            let mut keys: Vec<&str> = object.keys().map(String::as_str).collect();
            keys.sort_unstable();
            assert_eq!(keys, ["code", "text"]);
            assert_eq!(object["code"], code);
            assert_eq!(object["text"], note.to_string());
        }
        assert_eq!(
            notes[1].to_string(),
            "the time budget ran out after 2.0 s (3 SDP(s) cut short or not run): the gain is the best verified one found in time; later notes about failed solves refer to SDPs that were not run"
        );
        assert_eq!(
            notes[2].to_string(),
            "the first certificate came from an AlmostSolved solve; the solve in balanced coordinates (a diagonal state scaling) certified a smaller bound (1.500000e0 against 1.980000e2)"
        );
    }
}
