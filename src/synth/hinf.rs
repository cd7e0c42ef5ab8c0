//! H∞ state-feedback synthesis: bisection on γ over feasibility SDPs (or direct minimisation),
//! a back-off solve for a usable gain, and verification.
//!
//! 1. A direct `min γ` SDP seeds the bracket (its answer is only a hint: at the optimum X turns
//!    singular and the solver is inaccurate).
//! 2. Bracket and bisection on γ (geometric midpoints) to `γ_hi/γ_lo − 1 ≤ rtol`. Each level is a
//!    feasibility SDP on the active vertices, checked at every vertex; every verified level moves
//!    the coordinates to `x̃ = X^{-1/2} x` (see [`super::coordinates`]). On nominal designs up to
//!    [`SIGN_LEVEL_MAX_ROWS`] rows a level is a *sign level* first ([`sign_level`]): max t
//!    with `F(X, Y, γ) ⪯ −tW`, `X ⪰ tI`, `tr X ≤ R`, strictly feasible and bounded at every γ,
//!    so Clarabel solves it. It decides when it proves: a checked certificate (t* > 0), or a
//!    repaired dual bound at or above γ — which also raises the lower end past γ (a certified
//!    Newton step); with both sides decided the next level is the secant root of the concave
//!    t*(γ) ([`super::hinf_dual::secant_level`]). A negative t* without a proof is not a
//!    verdict (measured wrong on six COMPleib plants): the feasibility SDP decides that level.
//!    `gamma_best` is the certified level of the best level's certificate (the smallest γ at which its (X, Y) hold
//!    at every point, [`certified_gamma`]); the search itself works with the levels.
//! 3. At `γ_b = (1 + backoff) gamma_best`: maximise λ_min(X), then with `X ⪰ ½ λ_min I` minimise μ with
//!    `K X Kᵀ ⪯ μI`, so `‖K‖₂ ≤ √(2μ/λ_min)` stays moderate. An objective solve that lands just
//!    outside the LMIs is blended with the interior point it started from. If these solves fail,
//!    the back-off climbs a ladder (×2, ×5, … ×100, at most 0.2) until they succeed, and the
//!    well-conditioned certificate found there is blended with the best level's one so that the
//!    returned γ is back at the requested back-off (see [`blend_towards_best`]); failing all, the
//!    last verified level's own certificate is used.
//! 4. The returned `gamma` is the smallest γ at which the final (X, Y) satisfy the LMIs at every
//!    vertex (eigenvalue bisection), raised to the worst closed-loop norm the analysis code finds
//!    if that were larger. `gamma_lower` is the repaired dual bound ([`super::dual_bound`]) of
//!    one margin SDP ([`super::margin`]) at the lower end of the bracket: a rigorous lower bound
//!    on γ over the LMIs (for gains up to `gamma_lower_gain_limit`), whatever the sign of its t*.

use super::certificate::certified_gamma;
use super::dual_bound::DualBound;
use super::error::SynthError;
use super::formulation::{gain_from_xy, GammaSpec};
use super::hinf_dual::better_bound;
use super::note::{BackoffFallback, Balancing, LowerBoundSource, Note};
use super::observer::SynthObserver;
use super::options::{GammaSearch, Method, SynthOptions};
use super::prechecks::{feedthrough_floor, unproven_infeasibility};
use super::result::{Infeasibility, SynthResult, SynthStatus};
use super::run::{Certificate, LevelObjective, LevelOutcome, Run};
use super::verification::verify_gain;
use super::vertex_set::DesignPoints;
use super::{
    empty_result, infeasible_result, not_quadratically_stabilizable, NOMINAL_NORM_CUSHION,
};
use crate::lmi::SolveStatus;
use std::time::Instant;

/// Largest number of γ levels tried in one bisection.
const MAX_LEVELS: usize = 80;

/// What the lower end of the bracket is.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LowerEnd {
    /// The solver reported the LMIs infeasible there.
    Infeasible,
    /// The solver failed there (not a proof of anything).
    Failed,
    /// σ_max(D11): a floor no γ can pass.
    Feedthrough,
    /// The repaired dual bound of a sign level's SDP (`Run::sign_levels`).
    Certified,
}

pub fn synthesize_hinf(
    points: DesignPoints,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    if options.search == GammaSearch::Dual {
        return super::hinf_dual::synthesize_hinf_dual(points, options, observer);
    }
    let started = Instant::now();
    let mut run = Run::new(points, options, observer);
    let result = match options.search {
        GammaSearch::Direct => direct(&mut run)?,
        GammaSearch::Bisect | GammaSearch::Dual => bisect(&mut run)?,
    };
    Ok(super::run::with_run_facts(result, run, started))
}

fn direct(run: &mut Run) -> Result<SynthResult, SynthError> {
    match run.hinf_level(GammaSpec::Minimize, LevelObjective::None, run.options.margin, "direct min gamma")? {
        LevelOutcome::Feasible(cert) => {
            let exact = cert.solver_status == SolveStatus::Solved;
            let mut r = finish(run, cert, None, None, if exact { SynthStatus::Optimal } else { SynthStatus::Feasible })?;
            if !exact {
                r.notes.push(Note::InexactSolveVerified { method: Method::Hinf, status: SolveStatus::AlmostSolved });
            }
            Ok(r)
        }
        LevelOutcome::Infeasible { .. } => explain_infeasible(run, None),
        LevelOutcome::Failed(status) => Ok(failure(run, format!("the direct min-gamma SDP failed ({status:?}) or its solution did not pass the vertex check; try --search bisect"))),
    }
}

pub(super) fn failure(run: &Run, message: String) -> SynthResult {
    let mut r = empty_result(
        run.options,
        &run.points,
        SynthStatus::NumericalFailure,
        message,
    );
    r.alpha = run.options.decay_rate;
    r
}

/// Tests one γ level, recentring on success. With `interior` (the best certificate so far, at a
/// higher γ), a solution that misses the a-posteriori check by the solver's tolerance is blended
/// with it: the result holds at a γ between the two levels (see [`Run::hinf_level_towards`]).
fn test_level(
    run: &mut Run,
    gamma: f64,
    interior: Option<&Certificate>,
) -> Result<LevelOutcome, SynthError> {
    if poses_sign_levels(run) {
        if let Some(out) = sign_level(run, gamma)? {
            return Ok(out);
        }
    }
    let out = run.hinf_level_towards(
        GammaSpec::Fixed(gamma),
        LevelObjective::None,
        run.options.margin,
        &format!("gamma = {gamma:.8e}"),
        interior,
    )?;
    if let LevelOutcome::Feasible(cert) = &out {
        run.recenter(cert);
    }
    Ok(out)
}

/// The largest bounded-real matrix (`n + nw + nz` rows) of a nominal design whose bisection levels
/// are sign levels ([`sign_level`]); larger designs, and robust ones, keep the disturbance-
/// eliminated feasibility SDPs with chordal decomposition. Sign levels pose the full matrix
/// without it (their dual must be positive semidefinite): on COMPleib JE2 (63 rows) they took
/// 125 s against 33 s, IH (53 rows, γ* = 0) ran for minutes, HE6 (42 rows) 47 SDPs and 41 s
/// against 28 and 22 s, and the robust TWIP's 18 active vertices made each one 0.7 s.
pub const SIGN_LEVEL_MAX_ROWS: usize = 40;

/// The largest `cond(X)` of a sign level's certificate, `1/ε` of f64: beyond it the LMI check of
/// (X, Y) in double precision no longer means a stable closed loop (COMPleib ROC10: sign levels
/// with t* → 0 gave X with cond 1e18 … 1e21, one with a negative eigenvalue, and a gain of
/// 6e13; HE5's best sign levels have cond 3e14 and 3.7e15 and verify).
pub const LEVEL_MAX_COND: f64 = 1.0 / f64::EPSILON;

/// A sign level's certificate recentres the coordinates only when its X has `cond(X) ≤` this in
/// the base coordinates: near γ* the certificates are nearly singular, and a centre there makes
/// `T = X^{-1/2}` so ill-conditioned that the next SDPs fail in their first iteration (the TWIP:
/// nine levels in a row); with every solved certificate as a centre COMPleib REA2 and HE4 had 24
/// and 22 undecided SDPs, with this limit none.
pub const LEVEL_RECENTER_MAX_COND: f64 = 1e6;

/// Rows of one point's full bounded-real matrix, `n + nw + nz` (the size that decides whether
/// sign levels and certifying margin SDPs are posed).
fn bounded_real_rows(run: &Run) -> usize {
    let p = &run.points.uncertain_plant().nominal;
    p.n_states() + p.b1.ncols() + p.c1.nrows()
}

/// Whether this run's bisection poses its levels as sign levels (see [`SIGN_LEVEL_MAX_ROWS`]).
fn poses_sign_levels(run: &Run) -> bool {
    run.points.is_nominal() && bounded_real_rows(run) <= SIGN_LEVEL_MAX_ROWS
}

/// One level as a sign level (`HinfGoal::Level` of [`super::margin`]: max t with
/// `F(X, Y, γ) ⪯ −tW`, `X ⪰ tI`, `tr X ≤ R`, always strictly feasible and bounded): a checked
/// certificate when t* > 0 (with `cond(X) ≤` [`LEVEL_MAX_COND`]); infeasible, certified, when
/// the repaired dual of the same solve reaches γ; `None` otherwise, and the level goes to the
/// feasibility SDP. The sign of t* alone does not decide: on COMPleib AC4, HE5, NN3, NN11,
/// ROC2 and ROC10 the trace bound was active at levels above γ* (feasible with a larger X); on
/// AC18 Clarabel's "solved" t* was off by 1e-3 (3.5e-3 against 4.7e-3 at tighter tolerances)
/// and negative 2.6 % above γ* = 1.3414; on NN11 negative at 0.0171 with a verified 0.01225.
/// Every repaired dual bound raises `Run::sign_levels`, which the bisection takes as its lower
/// end (a certified Newton step).
fn sign_level(run: &mut Run, gamma: f64) -> Result<Option<LevelOutcome>, SynthError> {
    let goal = super::margin::HinfGoal::Level { gamma };
    let Ok(m) = super::hinf_dual::sign_solve(run, goal, "level")? else {
        return Ok(None);
    };
    let seen = &mut run.sign_levels;
    seen.bound = better_bound(seen.bound, m.bound.as_ref().ok().copied());
    // (γ, t*) on either side, for the secant steps (a proposal only: the bracket is decided by
    // the certificates and the proofs).
    if m.certificate.is_some() && m.t > 0.0 && seen.above.is_none_or(|a| gamma < a.0) {
        seen.above = Some((gamma, m.t));
    }
    let proven = m.certificate.is_none() && m.bound.is_ok_and(|b| b.gamma >= gamma);
    if proven && seen.below.is_none_or(|b| gamma > b.0) {
        seen.below = Some((gamma, m.t));
    }
    let eig = m
        .certificate
        .as_ref()
        .map(|c| c.x.clone().symmetric_eigen().eigenvalues);
    let conditioned = eig.is_some_and(|e| e.min() > 0.0 && e.max() <= LEVEL_MAX_COND * e.min());
    Ok(match m.certificate {
        Some(c) if conditioned => {
            recenter_if_conditioned(run, &c);
            Some(LevelOutcome::Feasible(c))
        }
        None if proven => Some(LevelOutcome::Infeasible { certified: true }),
        _ => None,
    })
}

/// Recentres at `c` when its X has `cond(X) ≤` [`LEVEL_RECENTER_MAX_COND`] in the base coordinates.
fn recenter_if_conditioned(run: &mut Run, c: &Certificate) {
    let t = &run.base_coords.t;
    let eig = (t * &c.x * t.transpose()).symmetric_eigen().eigenvalues;
    if eig.max() <= LEVEL_RECENTER_MAX_COND * eig.min() {
        run.recenter(c);
    }
}

/// The bracket's lower end raised to the best repaired dual bound of the sign levels, when that
/// is higher (and below the best level).
fn raised_to_level_bound(
    run: &Run,
    lo: Option<(f64, LowerEnd)>,
    best: Option<f64>,
) -> Option<(f64, LowerEnd)> {
    match run.sign_levels.bound {
        Some(b)
            if b.gamma > 0.0
                && lo.is_none_or(|(l, _)| b.gamma > l)
                && best.is_none_or(|g| b.gamma < g) =>
        {
            Some((b.gamma, LowerEnd::Certified))
        }
        _ => lo,
    }
}

/// Tests `target` below the best verified level; when the solver fails there (rather than
/// proving infeasibility) and `approach` is set, first steps towards it from `best` in two
/// geometric steps — each verified step recentres the coordinates — and tries `target` once more.
fn probe(
    run: &mut Run,
    target: f64,
    best: &mut Certificate,
    approach: bool,
) -> Result<LevelOutcome, SynthError> {
    let first = test_level(run, target, Some(best))?;
    if !approach || !matches!(first, LevelOutcome::Failed(_)) {
        return Ok(first);
    }
    for fraction in [1.0 / 3.0, 2.0 / 3.0] {
        let g = best.gamma.powf(1.0 - fraction) * target.powf(fraction);
        match test_level(run, g, Some(best))? {
            LevelOutcome::Feasible(c) => *best = c,
            _ => return Ok(first),
        }
        run.observer.bracket(None, Some(best.gamma));
    }
    test_level(run, target, Some(best))
}

/// Above this many states an SDP iteration costs seconds, and the bisection spends less on
/// head starts and proofs: the seed's iterations are capped ([`SEED_MAX_ITERATIONS`]), and a
/// lower end that is a solver failure gets no lower-bound certificate SDPs ([`certify_lower`]).
/// In the COMPleib batch (93 plants) a certificate was found on 27 plants, none above 21
/// states, while on 40–60 states each attempt failed after 12–25 s.
pub const LARGE_PROBLEM_STATES: usize = 24;

/// Interior-point iterations allowed to the seeding direct min-γ SDP of the bisection on
/// problems with more than [`LARGE_PROBLEM_STATES`] states.
/// (On small ones the full count stays: COMPleib ROC10's seed needs more than 80 iterations, and
/// without it the bisection ends at a gain it cannot verify.)
pub const SEED_MAX_ITERATIONS: u32 = 80;

/// The seeding direct min-γ SDP (at most [`SEED_MAX_ITERATIONS`] iterations on large problems).
fn seed_solve(run: &mut Run) -> Result<LevelOutcome, SynthError> {
    let large = run.points.uncertain_plant().nominal.n_states() > LARGE_PROBLEM_STATES;
    run.with_solver(
        |s| {
            if large {
                s.max_iterations = s.max_iterations.min(SEED_MAX_ITERATIONS);
            }
        },
        |run| {
            run.hinf_level(
                GammaSpec::Minimize,
                LevelObjective::None,
                run.options.margin,
                "seed: direct min gamma",
            )
        },
    )
}

fn bisect(run: &mut Run) -> Result<SynthResult, SynthError> {
    let options = run.options;
    let floor = feedthrough_floor(&run.points);
    // 1. Seed, on large problems with at most SEED_MAX_ITERATIONS interior-point iterations: it
    //    is only a head start, and a direct solve that has not converged by then rarely passes
    //    the vertex check (COMPleib AC10: 200 iterations, 121 s, "almost solved" 95 % above γ*).
    //    When it fails in the plant's own coordinates, it is tried once more in balanced ones,
    //    which the whole run then keeps (see `Run::adopt_balanced_coordinates`).
    let mut seed_outcome = seed_solve(run)?;
    if !matches!(
        seed_outcome,
        LevelOutcome::Feasible(_) | LevelOutcome::Infeasible { certified: true }
    ) && run.adopt_balanced_coordinates()
    {
        run.notes.push(Note::BalancedCoordinates {
            reason: Balancing::SeedFailed,
        });
        seed_outcome = seed_solve(run)?;
    }
    let seed_cert = match seed_outcome {
        LevelOutcome::Feasible(c) => Some(c),
        LevelOutcome::Infeasible { .. } => return explain_infeasible(run, None),
        LevelOutcome::Failed(_) => None,
    };
    // Sign levels start from the seed's geometry when it is well conditioned: in the plant's own
    // coordinates COMPleib WEC1's and TG1's levels above the seed ended "almost solved" (four
    // and three in a row), centred at the seed they are solved.
    if let Some(c) = seed_cert.as_ref().filter(|_| poses_sign_levels(run)) {
        recenter_if_conditioned(run, c);
    }
    // 2. Normalise γ once: every later bounded-real SDP poses its level as c γ ≈ 1 (see
    //    `Run::hinf_gamma_scale`), from the seed's γ (verified or not).
    run.hinf_gamma_scale = super::run::hinf_gamma_scale_for(
        seed_cert
            .as_ref()
            .map(|c| c.gamma)
            .or(run.last_gamma)
            .unwrap_or(1.0),
    );
    // A verified direct solution with a certified lower bound within rtol of it needs no
    // bisection: one margin SDP just below it gives the repaired dual bound.
    if let Some(c) = &seed_cert {
        let below = c.gamma / (1.0 + 0.5 * options.rtol);
        if let Some(bound) = certify_lower(run, below)? {
            if bound.gamma > 0.0 && c.gamma / bound.gamma - 1.0 <= options.rtol {
                run.notes.push(Note::CertifiedAtTheSeed {
                    gap: c.gamma / bound.gamma - 1.0,
                });
                let best = c.clone();
                return deliver(run, &best, Some(bound), SynthStatus::Optimal);
            }
        }
    }
    // A direct solution that misses the vertex check still says roughly where γ* is.
    let seed = match &seed_cert {
        Some(c) => Some(c.gamma),
        None => run.last_gamma.filter(|g| g.is_finite() && *g > 0.0),
    };
    // 2. Bracket: an upper end with room to spare (a well-conditioned X to recentre at), then
    //    downwards until a level is not achieved.
    let mut hi: Option<Certificate> = None;
    let mut lo: Option<(f64, LowerEnd)> = if floor > 0.0 {
        Some((floor, LowerEnd::Feedthrough))
    } else {
        None
    };
    let mut g = seed.map(|s| (s * 1.1).max(floor * 1.1)).unwrap_or_else(|| {
        if floor > 0.0 {
            2.0 * floor
        } else {
            1.0
        }
    });
    let mut levels = 0usize;
    let mut last_failed = false;
    while hi.is_none() {
        levels += 1;
        // A failure on the way up says nothing about where γ* is (it may well lie above the
        // optimum); only an infeasibility verdict becomes the lower end. The downward phase below
        // approaches failing levels step by step from a verified one.
        match test_level(run, g, None)? {
            LevelOutcome::Feasible(c) => hi = Some(c),
            LevelOutcome::Infeasible { .. } => {
                lo = Some((g, LowerEnd::Infeasible));
                last_failed = false;
            }
            LevelOutcome::Failed(_) => last_failed = true,
        }
        lo = raised_to_level_bound(run, lo, hi.as_ref().map(|c| c.gamma));
        run.observer
            .bracket(lo.map(|l| l.0), hi.as_ref().map(|c| c.gamma));
        if hi.is_none() {
            g *= 4.0;
            if g > options.gamma_max || levels > MAX_LEVELS {
                // Feasibility is monotone in γ: only an infeasibility verdict at the largest
                // level tried says that no γ works; failures there say nothing.
                return explain_infeasible(run, last_failed.then_some(g / 4.0));
            }
        }
    }
    let mut best = hi.expect("bracket has a verified upper end");
    // An "almost solved" upper end is a poor centre for the recentred coordinates (see
    // `Run::recenter`); look a little higher for a cleanly solved level to recentre at, so the
    // bisection below starts from a well-conditioned geometry (COMPleib AC7: without it every
    // level between γ* and the almost-solved upper end failed).
    if best.solver_status != SolveStatus::Solved {
        let mut up = best.gamma;
        for _ in 0..3 {
            up *= 2.0;
            if up > options.gamma_max {
                break;
            }
            levels += 1;
            if let LevelOutcome::Feasible(c) = test_level(run, up, None)? {
                if c.solver_status == SolveStatus::Solved {
                    break;
                }
            }
        }
    }
    // A verified direct solution is a certificate like any other, and usually the best one: the
    // direct SDP stops within its gap tolerance of γ*. It stays out of the coordinates (its X is
    // nearly singular); the well-conditioned upper end above remains the centre.
    let seeded = match seed_cert {
        Some(c) if c.gamma < best.gamma => {
            best = c;
            true
        }
        _ => false,
    };
    // Below a verified direct solution of a robust design (not certified at the seed above), the
    // first failed level ends the search (note `first_failure_ends_search`): no level there can
    // be verified beyond the direct solve's gap tolerance (its γ is the LMI optimum over the
    // active vertices to that tolerance, and more vertices only raise it), so the levels serve
    // only as infeasibility verdicts for the lower end; once one fails, the solver cannot resolve
    // the remaining gap. On the robust TWIP designs (18 active vertices) every level within 1e-3
    // of the direct solution failed — six per design, 1.1 s, `gamma_best` unchanged. Failed
    // levels are then not approached in geometric steps either.
    let first_failure_ends = seeded && !run.points.is_nominal();
    // Downwards from the best level: close to a verified direct solution first (γ* is usually
    // within 10·rtol … 100·rtol of it), then in large steps.
    let first_factors = if seeded {
        vec![1.0 - 10.0 * options.rtol, 1.0 - 100.0 * options.rtol, 0.9]
    } else {
        vec![seed.map(|s| (s / best.gamma).min(0.99)).unwrap_or(0.5)]
    };
    let mut factors = first_factors.into_iter().filter(|f| *f > 0.0 && *f < 1.0);
    while lo.is_none_or(|(l, _)| l >= best.gamma) {
        let factor = factors.next().unwrap_or(0.25);
        let g = best.gamma * factor;
        levels += 1;
        if g < 1e-12 * best.gamma || levels > MAX_LEVELS {
            lo = None;
            break;
        }
        match probe(run, g, &mut best, !first_failure_ends)? {
            LevelOutcome::Feasible(c) => best = c,
            LevelOutcome::Infeasible { .. } => lo = Some((g, LowerEnd::Infeasible)),
            LevelOutcome::Failed(_) => lo = Some((g, LowerEnd::Failed)),
        }
        lo = raised_to_level_bound(run, lo, Some(best.gamma));
        run.observer.bracket(lo.map(|l| l.0), Some(best.gamma));
    }
    // 3. Bisection.
    // A failed level counts as "not achieved" (the lower end moves up to it): on singular
    // problems Clarabel fails rather than proving infeasibility below γ*, so the bracket closes
    // in on γ* from a lower end of failures. Repeated failures close to the optimum (two in a
    // row within 5·rtol, or ten in a row anywhere) mean the bisection has reached the resolution
    // at which the solver can still tell feasible from infeasible; going on only repeats them.
    let mut steps = 0;
    let mut failures_in_a_row = 0;
    let mut last_secant_width: Option<f64> = None;
    while let Some((l, kind)) = lo {
        if best.gamma / l - 1.0 <= options.rtol || steps >= MAX_LEVELS {
            break;
        }
        if first_failure_ends && kind == LowerEnd::Failed {
            run.notes.push(Note::FirstFailureEndsSearch { gamma: l });
            break;
        }
        if (failures_in_a_row >= 2 && best.gamma / l - 1.0 <= 5.0 * options.rtol)
            || failures_in_a_row >= 10
        {
            run.notes.push(Note::BisectionStalled {
                bracket: best.gamma / l - 1.0,
            });
            break;
        }
        // Secant steps on the sign levels' concave t*(γ) where both sides are decided, unless
        // the last one did not halve the bracket (then the midpoint: a chord root that keeps
        // landing next to one end creeps, as regula falsi does).
        let width = (best.gamma / l).ln();
        let secant_stalled = last_secant_width.is_some_and(|w| width > 0.5 * w);
        let mid = match (run.sign_levels.below, run.sign_levels.above) {
            (Some(b), Some(a)) if !secant_stalled => {
                last_secant_width = Some(width);
                super::hinf_dual::secant_level(l, best.gamma, b, a, options.rtol)
            }
            _ => {
                last_secant_width = None;
                (l * best.gamma).sqrt()
            }
        };
        steps += 1;
        failures_in_a_row += 1;
        match probe(run, mid, &mut best, !first_failure_ends)? {
            LevelOutcome::Feasible(c) => {
                best = c;
                failures_in_a_row = 0;
            }
            LevelOutcome::Infeasible { .. } => {
                lo = Some((mid, LowerEnd::Infeasible));
                failures_in_a_row = 0;
            }
            LevelOutcome::Failed(_) => lo = Some((mid, LowerEnd::Failed)),
        }
        lo = raised_to_level_bound(run, lo, Some(best.gamma));
        run.observer.bracket(lo.map(|l| l.0), Some(best.gamma));
    }
    run.stats.bisection_steps = steps;
    let converged = lo.is_some_and(|(l, _)| best.gamma / l - 1.0 <= options.rtol);
    // Certified lower bound: re-solve the lower end without margins; a primal infeasibility
    // certificate there proves that no γ ≤ γ_lo is achievable.
    let n_states = run.points.uncertain_plant().nominal.n_states();
    let gamma_lower = match lo {
        Some((l, LowerEnd::Feedthrough)) => Some(DualBound {
            gamma: l,
            gain_limit: f64::INFINITY,
        }),
        Some((_, LowerEnd::Failed)) if n_states > LARGE_PROBLEM_STATES => {
            run.notes.push(Note::LowerBoundNotAttempted {
                max_states: LARGE_PROBLEM_STATES,
            });
            None
        }
        // The sign levels' bound is the lower end itself: no certifying solve.
        Some((_, LowerEnd::Certified)) => None,
        Some((l, _)) => certify_lower(run, l)?,
        None => None,
    };
    // The certifying solve at the lower end may come out weaker than a sign level's dual.
    let gamma_lower = better_bound(gamma_lower, run.sign_levels.bound);
    let lower_kind = lo.map(|l| l.1);
    // 3b. Where the bisection stalled on failed levels and the certified bound is not within
    //     rtol, decided steps: margin SDPs between the certified bound and the best level (the
    //     bracket of `--search dual`: t* < 0 decides a level infeasible, a checked t* > 0 is a
    //     certificate, every solve's repaired dual may raise the bound). On the TWIP Table 2.1
    //     model (nominal) the bisection stalls at 4.5e-3 above γ* where these close it.
    let mut gamma_lower = gamma_lower;
    let mut margin_closed = false;
    let stalled = lower_kind == Some(LowerEnd::Failed)
        && gamma_lower.is_some_and(|b| b.gamma > 0.0 && best.gamma / b.gamma - 1.0 > options.rtol);
    if stalled {
        let mut bracket = super::hinf_dual::Bracket {
            best: Some(best.clone()),
            certified: gamma_lower,
            ..Default::default()
        };
        // In balanced coordinates, as the margin search poses them (in the bisection's centred
        // ones the TWIP's margin SDPs ended "almost solved" and stopped 2e-3 above γ*).
        in_margin_coordinates(run, |run| {
            for _ in 0..MARGIN_STEPS {
                let g = bracket.next(options.rtol);
                let m = super::hinf_dual::margin_solve(run, g)?;
                bracket.record(run, g, m);
                run.observer
                    .bracket(Some(bracket.lo()), bracket.best.as_ref().map(|c| c.gamma));
                if bracket.closed(options.rtol) || bracket.undecided >= 2 {
                    break;
                }
            }
            Ok::<(), SynthError>(())
        })?;
        margin_closed = bracket.closed(options.rtol);
        gamma_lower = bracket.certified;
        if let Some(b) = bracket.best {
            best = b;
        }
    }
    // A certified lower bound within rtol of the best level closes the bracket whatever the
    // lower end's own status.
    let certified = margin_closed
        || gamma_lower.is_some_and(|b| b.gamma > 0.0 && best.gamma / b.gamma - 1.0 <= options.rtol);
    let status = if certified || (converged && lower_kind != Some(LowerEnd::Failed)) {
        SynthStatus::Optimal
    } else {
        SynthStatus::Feasible
    };
    if lower_kind == Some(LowerEnd::Failed) && !certified {
        run.notes.push(Note::LowerEndSolverFailure {
            gamma: lo.map(|l| l.0).unwrap_or(0.0),
        });
    }
    if !converged && !certified {
        run.notes.push(Note::BisectionNotConverged);
    }
    // 4. Back-off solve for a usable gain.
    deliver(run, &best, gamma_lower, status)
}

/// The answer from the best verified level: `gamma_best` is the certified level of its (X, Y)
/// (the smallest γ at which they hold at every point, at or below the level the SDP was posed
/// at; the seed's direct solve stops within its gap tolerance above it), the gain comes from the
/// back-off solves at `(1 + backoff)·gamma_best`, brought back towards `best` by the blend.
/// The search itself keeps working with the levels (a certificate at its certified level has no
/// margin left, a poor interior point for the blends).
fn deliver(
    run: &mut Run,
    best: &Certificate,
    gamma_lower: Option<DualBound>,
    status: SynthStatus,
) -> Result<SynthResult, SynthError> {
    let alpha = run.options.decay_rate;
    let gamma_best =
        certified_gamma(&run.points, &best.x, &best.y, best.gamma, alpha).unwrap_or(best.gamma);
    let (conditioned, ladder_backoff) = backoff_solve(run, best, gamma_best)?;
    let (final_cert, backoff) =
        blend_towards_best(run, best, gamma_best, conditioned, ladder_backoff);
    let mut r = finish(run, final_cert, Some(gamma_best), gamma_lower, status)?;
    r.backoff = Some(backoff);
    Ok(r)
}

/// Margin SDPs allowed after a stalled bisection (step 3b of `bisect`).
pub const MARGIN_STEPS: usize = 6;

/// Interior-point iterations allowed to a margin SDP that only certifies a lower bound. On the
/// nominal COMPleib plants of `scripts/sdp-health` those margin SDPs converge in 15–29
/// iterations, JE2's in 55 (14 s each, for a bound of 0.46 against γ* 37.4), and IH's
/// (γ* = 0) ran to 195–199 iterations and 25 s each, more than the whole bisection. One that is
/// cut short still gives a rigorous bound (the repair holds for any dual), only a weaker one.
pub const CERTIFY_MAX_ITERATIONS: u32 = 40;

/// The largest bounded-real matrix (`n + nw + nz` rows a point) for which the bisection runs a
/// certifying margin SDP. The margin SDP poses the full matrix without chordal decomposition
/// (its dual must be positive semidefinite), against the bisection's disturbance-eliminated
/// `n + nz`: on COMPleib JE2 (63 rows) and IH (53) one took 10–25 s, more than the bisection, for
/// bounds of 0.30 against γ* 37.4 and of nothing; HE6 (42 rows) 1.5–1.8 s. Robust designs run
/// it over their active points: on the 4,096-vertex plant of `scripts/bench-many-vertices` (32
/// active) it certifies the direct solution, on the robust TWIP designs it fails at every γ.
pub const CERTIFY_MAX_ROWS: usize = 48;

/// The certified lower bound of the bracket's lower end `l`: the repaired dual bound of the
/// margin SDP at `l` (in the run's current coordinates, centred at the best certificate). Its
/// repair is rigorous on either side of γ*; `None` when Clarabel gives no usable dual or the
/// repair does not go through ([`super::dual_bound::DualBoundError`]).
fn certify_lower(run: &mut Run, l: f64) -> Result<Option<DualBound>, SynthError> {
    let rows = bounded_real_rows(run);
    if rows > CERTIFY_MAX_ROWS {
        if !run
            .notes
            .iter()
            .any(|n| matches!(n, Note::LowerBoundSkipped { .. }))
        {
            run.notes.push(Note::LowerBoundSkipped {
                rows,
                max_rows: CERTIFY_MAX_ROWS,
            });
        }
        return Ok(None);
    }
    let out = in_margin_coordinates(run, |run| {
        run.with_solver(
            |s| s.max_iterations = s.max_iterations.min(CERTIFY_MAX_ITERATIONS),
            |run| super::hinf_dual::margin_solve(run, l),
        )
    });
    Ok(out?.and_then(|m| m.bound.ok()))
}

/// Runs `f` with the run's coordinates switched to the balanced ones the margin SDPs are posed
/// in (balancing gain [`super::coordinates::HINF_MIN_BALANCING_GAIN`], else the base
/// coordinates), and restores the bisection's coordinates afterwards, whatever `f` returns.
fn in_margin_coordinates<R>(run: &mut Run, f: impl FnOnce(&mut Run) -> R) -> R {
    let coords = super::coordinates::Coordinates::balanced_with(
        run.points.uncertain_plant(),
        super::coordinates::HINF_MIN_BALANCING_GAIN,
    )
    .unwrap_or_else(|| run.base_coords.clone());
    let saved = std::mem::replace(&mut run.coords, coords);
    let out = f(run);
    run.coords = saved;
    out
}

/// The conditioning solves at `γ_b = (1 + b) γ_best` for the back-off ladder
/// `b = b₀·{1, 2, 5, 10, 20, 50, 100}` (capped at 0.2): the first `b` at which the feasibility
/// and the max λ_min(X) solves succeed is used; there min ‖K X Kᵀ‖ with X ⪰ ½ λ_min I gives the
/// gain (or, if that solve fails, the max-λ_min certificate does). Near a singular optimum the
/// smallest back-offs leave X too close to singular for the solver; stepping up the ladder finds
/// a well-conditioned certificate, which [`blend_towards_best`] then brings back to `b₀`.
/// Returns the certificate and the back-off used, relative to `gamma_best` (the best level's own
/// `γ_A/gamma_best − 1` when falling back to its certificate).
fn backoff_solve(
    run: &mut Run,
    best: &Certificate,
    gamma_best: f64,
) -> Result<(Certificate, f64), SynthError> {
    let base = run.options.backoff;
    if base == 0.0 || gamma_best * (1.0 + base) <= best.gamma {
        // The best level itself lies within the back-off of its certified level.
        return Ok((best.clone(), best.gamma / gamma_best - 1.0));
    }
    let center = run.coords.clone();
    let mut fallback: Option<(Certificate, f64)> = None;
    let mut previous = None;
    for multiple in [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0] {
        let backoff = (base * multiple).min(0.2);
        if previous == Some(backoff) {
            break;
        }
        previous = Some(backoff);
        let gb = gamma_best * (1.0 + backoff);
        let margin = run.options.margin;
        // A plain feasibility solve at γ_b first: its X is further from singular than the best
        // level's, and recentring there makes the next two solves better conditioned. If it
        // fails in the bisection's last centre, the last well-conditioned centre is tried.
        let mut centers = vec![center.clone()];
        if run.conditioned_coords != center {
            centers.push(run.conditioned_coords.clone());
        }
        let mut c0 = None;
        let feasibility_started = Instant::now();
        for coords in centers {
            if c0.is_some() {
                break;
            }
            run.coords = coords;
            if let LevelOutcome::Feasible(c) = run.hinf_level(
                GammaSpec::Fixed(gb),
                LevelObjective::None,
                margin,
                "back-off: feasibility",
            )? {
                c0 = Some(c);
            }
        }
        let Some(c0) = c0 else {
            continue;
        };
        run.recenter(&c0);
        // The objective solves carry extra cones and take many more iterations; each SDP gets
        // CONDITIONING_TIME_FACTOR times what the feasibility level took (at least
        // CONDITIONING_MIN_SECONDS), and one that runs out counts as failed.
        let cap = (CONDITIONING_TIME_FACTOR * feasibility_started.elapsed().as_secs_f64())
            .max(CONDITIONING_MIN_SECONDS);
        let conditioned = run.with_solver(
            |s| s.time_limit = Some(s.time_limit.map_or(cap, |t| t.min(cap))),
            |run| conditioning_solves(run, gb, margin, &c0),
        );
        let Some(c1) = conditioned? else {
            if fallback.is_none() {
                fallback = Some((c0, backoff));
            }
            continue;
        };
        if multiple > 1.0 {
            run.notes.push(Note::BackoffRaised {
                backoff,
                requested: base,
            });
        }
        return match c1 {
            (c2, true) => Ok((c2, backoff)),
            (c1, false) => {
                run.notes.push(Note::BackoffFallback {
                    fallback: BackoffFallback::MinGainFailed {
                        time_cap: cap,
                        backoff,
                    },
                });
                Ok((c1, backoff))
            }
        };
    }
    if let Some((c0, backoff)) = fallback {
        run.notes.push(Note::BackoffFallback {
            fallback: BackoffFallback::MaxLambdaMinFailed { backoff },
        });
        return Ok((c0, backoff));
    }
    run.notes.push(Note::BackoffFallback {
        fallback: BackoffFallback::BackoffSolvesFailed,
    });
    Ok((best.clone(), best.gamma / gamma_best - 1.0))
}

/// Time allowed to each conditioning SDP of the back-off, as a multiple of the feasibility
/// level's time at the same γ. On 40–60 states the objective solves took 3–10× as long per
/// iteration and up to 3× the iterations (COMPleib DLR2: feasibility 12 s, max λ_min 40 s,
/// min ‖K X Kᵀ‖ 115 s; CM2: the latter over 8 minutes and 2 GB).
pub const CONDITIONING_TIME_FACTOR: f64 = 5.0;
/// Least time allowed to each conditioning SDP, in seconds.
pub const CONDITIONING_MIN_SECONDS: f64 = 10.0;

/// The two objective solves of the back-off at `gb` from the feasible `c0`: max λ_min(X), then
/// min ‖K X Kᵀ‖ with `X ⪰ ½ λ_min I`. `None` when the first fails; otherwise the best certificate
/// with whether the second succeeded.
fn conditioning_solves(
    run: &mut Run,
    gb: f64,
    margin: f64,
    c0: &Certificate,
) -> Result<Option<(Certificate, bool)>, SynthError> {
    let LevelOutcome::Feasible(c1) = run.hinf_level_towards(
        GammaSpec::Fixed(gb),
        LevelObjective::MaxMinEigX,
        margin,
        "back-off: max lambda_min(X)",
        Some(c0),
    )?
    else {
        return Ok(None);
    };
    let lambda_min = c1.x.clone().symmetric_eigen().eigenvalues.min();
    run.recenter(&c1);
    Ok(Some(
        match run.hinf_level_towards(
            GammaSpec::Fixed(gb),
            LevelObjective::MinYNorm {
                x_floor: 0.5 * lambda_min,
            },
            margin,
            "back-off: min ||K X K'||",
            Some(&c1),
        )? {
            LevelOutcome::Feasible(c2) => (c2, true),
            _ => (c1, false),
        },
    ))
}

/// Brings a certificate found high up the back-off ladder back to the requested back-off.
///
/// At fixed (X, Y) the H∞ LMI is `M₀(X, Y) − γ J` with `M₀` affine, so for two certificates
/// `A = (X_A, Y_A, γ_A)` (the best bisection level) and `B` (well conditioned, at `γ_B > γ_A`) the
/// convex combination `θA + (1 − θ)B` holds at `γ_θ = θγ_A + (1 − θ)γ_B` at every design point:
/// `M₀(θA + (1−θ)B) − γ_θ J = θ M_A(γ_A) + (1 − θ) M_B(γ_B) ≺ 0`. Choosing
/// `1 − θ = ((1 + b₀) γ_best − γ_A) / (γ_B − γ_A)` puts `γ_θ` at the requested back-off `b₀`
/// above `γ_best` (the certified level of A's (X, Y), at or just below `γ_A`), and
/// `X_θ ⪰ (1 − θ) X_B` keeps X away from singular by a known factor, so the gain stays bounded
/// (`‖K‖ ≤ ‖Y_θ‖ / ((1 − θ) λ_min(X_B))`). The combination is re-checked at every point; if the
/// check fails (rounding), `B` itself is returned.
fn blend_towards_best(
    run: &mut Run,
    best: &Certificate,
    gamma_best: f64,
    conditioned: Certificate,
    ladder_backoff: f64,
) -> (Certificate, f64) {
    let base = run.options.backoff;
    let gamma_a = best.gamma;
    let gamma_b = conditioned.gamma;
    let target = gamma_best * (1.0 + base);
    // (`backoff_solve` returns `best` itself when `target ≤ γ_A`.)
    if base <= 0.0 || gamma_b <= target || conditioned == *best {
        return (conditioned, ladder_backoff);
    }
    // The weight that lands on the requested back-off above `gamma_best` first; if rounding
    // spoils the re-check there (the best level's residual is ~1e-12), larger weights of the
    // conditioned certificate (a slightly larger back-off, still below the ladder's) are tried.
    let first_weight = (target - gamma_a) / (gamma_b - gamma_a);
    let mut found = None;
    for factor in [1.0, 1.5, 2.0, 3.0, 5.0] {
        let weight_b = first_weight * factor;
        if weight_b >= 1.0 {
            break;
        }
        let theta = 1.0 - weight_b;
        let gamma = theta * gamma_a + weight_b * gamma_b;
        if let Some(c) = run.convex_combination(
            &best.x,
            &best.y,
            &conditioned,
            theta,
            gamma,
            conditioned.solver_status,
        ) {
            found = Some((c, theta, weight_b, gamma / gamma_best - 1.0));
            break;
        }
    }
    let Some((blended, theta, weight_b, backoff)) = found else {
        run.notes.push(Note::BackoffFallback {
            fallback: BackoffFallback::BlendFailed {
                backoff: ladder_backoff,
            },
        });
        return (conditioned, ladder_backoff);
    };
    let gain_b = gain_from_xy(&conditioned.x, &conditioned.y)
        .ok()
        .map(|k| k.norm());
    run.notes.push(Note::BlendedGain {
        theta,
        weight: weight_b,
        ladder_backoff,
        backoff,
        ladder_gain_norm: gain_b,
    });
    (blended, backoff)
}

/// Puts a certified lower bound on `r`, with its gain limit (when finite) and the certified gap
/// `gamma_best/gamma_lower − 1` (to `gamma` without a best level) — unless it exceeds the
/// verified worst norm, which would contradict the verified gain (a gain beyond the bound's gain
/// limit, or a bug): then it is rejected with a note.
pub(super) fn report_lower_bound(
    r: &mut SynthResult,
    bound: Option<DualBound>,
    worst_norm: f64,
    gamma: f64,
    robust: bool,
) {
    r.gamma_lower = match bound {
        Some(b) if b.gamma > worst_norm * (1.0 + 1e-9) => {
            r.notes.push(Note::LowerBoundRejected {
                source: LowerBoundSource::RepairedDual,
                bound: b.gamma,
                verified: worst_norm,
                robust,
            });
            None
        }
        Some(b) => {
            r.gamma_lower_gain_limit = Some(b.gain_limit).filter(|g| g.is_finite());
            Some(b.gamma)
        }
        None => None,
    };
    r.certified_gap = r
        .gamma_lower
        .filter(|l| *l > 0.0)
        .map(|l| r.gamma_best.unwrap_or(gamma) / l - 1.0);
}

/// Gain, certified γ and closed-loop verification of a certificate.
fn finish(
    run: &mut Run,
    cert: Certificate,
    gamma_best: Option<f64>,
    gamma_lower: Option<DualBound>,
    status: SynthStatus,
) -> Result<SynthResult, SynthError> {
    let VerifiedLevel {
        result: mut r,
        gamma,
        worst_norm,
        points_checked,
        worst_norm_at,
    } = match verified_level(run, cert, status) {
        Ok(v) => v,
        Err(r) => return Ok(*r),
    };
    r.gamma_best = gamma_best;
    report_lower_bound(
        &mut r,
        gamma_lower,
        worst_norm,
        gamma,
        !run.points.is_nominal(),
    );
    r.message = format!(
        "H-infinity {}: gamma = {gamma:.6} verified at {} point(s); worst closed-loop norm {worst_norm:.6} at {}",
        if run.points.is_nominal() { "nominal" } else { "robust" },
        points_checked,
        worst_norm_at
    );
    Ok(r)
}

/// No γ worked: say whether the box is quadratically stabilisable at all. `failed_up_to`: the
/// largest γ levels tried failed numerically (rather than being proved infeasible) up to this
/// value — then a stabilisable box is a numerical failure, not "no γ works" (feasibility is
/// monotone in γ, so only a verdict at the largest level would say that).
fn explain_infeasible(run: &mut Run, failed_up_to: Option<f64>) -> Result<SynthResult, SynthError> {
    let started = Instant::now();
    let outcome = run.quadratic_stabilizability()?;
    if let (Some(g), LevelOutcome::Feasible(_)) = (failed_up_to, &outcome) {
        return Ok(failure(run, format!("the box is quadratically stabilisable, but no gamma level up to {g:e} was verified: the solver failed at the largest levels tried instead of deciding, so nothing is claimed about feasibility")));
    }
    if let Some(why) = unproven_infeasibility(&run.points, &outcome, "quadratic-stabilisability") {
        return Ok(failure(
            run,
            format!("no gamma level was verified, and {why}: nothing is claimed about feasibility"),
        ));
    }
    let reason = match outcome {
        LevelOutcome::Infeasible { .. } => {
            let Some(proof) = run.stabilizability_proof else {
                return Ok(failure(run, "no gamma level was verified, and the quadratic-stabilisability SDP's infeasibility verdict has no proof: nothing is claimed about feasibility".into()));
            };
            return Ok(not_quadratically_stabilizable(
                run.options,
                &run.points,
                proof,
                run.stats.clone(),
                started,
            ));
        }
        LevelOutcome::Feasible(_) => format!(
            "the box is quadratically stabilisable, but no gamma up to {:e} satisfies the H-infinity LMIs",
            run.options.gamma_max
        ),
        LevelOutcome::Failed(status) => {
            return Ok(failure(run, format!("no gamma was feasible, and the quadratic-stabilisability SDP failed ({status:?})")));
        }
    };
    let stats = run.stats.clone();
    Ok(infeasible_result(
        run.options,
        &run.points,
        Infeasibility {
            reason,
            vertex: None,
            delta: None,
        },
        stats,
        started,
    ))
}

/// A certificate that passed [`verified_level`]: the result with `gamma`, `gamma_certificate`,
/// `alpha`, `K`, `X`, `verified` and notes set, and the facts its callers word the rest with.
pub(super) struct VerifiedLevel {
    pub result: SynthResult,
    /// The reported γ.
    pub gamma: f64,
    /// The worst closed-loop H∞ norm over the points.
    pub worst_norm: f64,
    pub points_checked: u64,
    pub worst_norm_at: String,
}

/// The checks every H∞ certificate passes before its gain is reported (shared with
/// `super::hinf_dual`): X positive definite, the LMIs re-checked at every vertex (the smallest γ
/// at which they hold, `gamma_certificate`), the closed loop analysed at every point (stable,
/// decay rate, finite norm); the failure result otherwise. The reported γ is the worst norm if
/// that is above the certificate's, else for a nominal design the closed loop's norm with
/// [`NOMINAL_NORM_CUSHION`] when that is below it, else the certificate's.
pub(super) fn verified_level(
    run: &Run,
    cert: Certificate,
    status: SynthStatus,
) -> Result<VerifiedLevel, Box<SynthResult>> {
    let alpha = run.options.decay_rate;
    let Ok(k) = gain_from_xy(&cert.x, &cert.y) else {
        return Err(Box::new(failure(
            run,
            "the certificate's X is not positive definite".into(),
        )));
    };
    let Some(gamma_cert) = certified_gamma(&run.points, &cert.x, &cert.y, cert.gamma, alpha) else {
        return Err(Box::new(failure(
            run,
            "the certificate does not hold at every vertex on re-check".into(),
        )));
    };
    let verified = match verify_gain(&run.points, &k, cert.worst_residual, &cert.x) {
        Ok(v) => v,
        Err(e) => return Err(Box::new(failure(run, format!("verification failed: {e}")))),
    };
    let mut r = empty_result(run.options, &run.points, status, String::new());
    r.alpha = alpha;
    if !verified.all_stable || verified.hinf_norm.is_none() {
        r.status = SynthStatus::NumericalFailure;
        r.message = format!(
            "the certificate claims stability but the analysis finds max Re(eig) = {:e} at {}: not reported",
            verified.max_real_eig, verified.max_real_eig_at
        );
        r.verified = Some(verified);
        return Err(Box::new(r));
    }
    if alpha > 0.0 && verified.max_real_eig > -alpha * (1.0 - 1e-6) {
        r.status = SynthStatus::NumericalFailure;
        r.message = format!(
            "the decay rate {alpha} is violated: max Re(eig) = {:e}",
            verified.max_real_eig
        );
        r.verified = Some(verified);
        return Err(Box::new(r));
    }
    let worst_norm = verified.hinf_norm.unwrap_or(f64::INFINITY);
    let tight = worst_norm * (1.0 + NOMINAL_NORM_CUSHION);
    let gamma = if worst_norm > gamma_cert {
        r.notes.push(Note::AnalysisAboveCertificate {
            method: Method::Hinf,
            analyzed: worst_norm,
            certificate: gamma_cert,
        });
        worst_norm
    } else if run.points.is_nominal() && tight < gamma_cert {
        // One plant: the closed loop's norm is computed exactly (Hamiltonian test, relative
        // 2e-10), so it is the sharper verified statement; the certificate's γ stays in
        // `gamma_certificate`.
        tight
    } else {
        gamma_cert
    };
    r.gamma = Some(gamma);
    r.gamma_certificate = Some(gamma_cert);
    let (points_checked, worst_norm_at) = (verified.points_checked, verified.hinf_norm_at.clone());
    r.verified = Some(verified);
    r.k = Some(k);
    r.x = Some(cert.x);
    Ok(VerifiedLevel {
        result: r,
        gamma,
        worst_norm,
        points_checked,
        worst_norm_at,
    })
}

#[cfg(test)]
mod tests {
    use crate::plant::examples::scalar_plant;
    use crate::plant::UncertainPlant;
    use crate::synth::{synthesize, Method, Silent, SynthOptions, SynthStatus};

    /// `x' = −x + w + u`, `z = s [x; u]`: γ* = s/√2 (the scalar plant's closed form, scaled). At
    /// s = 1/64 the bisection poses its levels at c = 64 (`Run::hinf_gamma_scale`); the γ it
    /// reports is the unscaled plant's: within rtol above the closed form, with a certified lower
    /// bound below it and the gap between the two reported.
    #[test]
    fn the_normalised_bisection_reports_the_unscaled_optimum() {
        let opts = SynthOptions {
            method: Method::Hinf,
            nominal: true,
            ..SynthOptions::default()
        };
        for s in [1.0 / 64.0, 1.0, 40.0] {
            let plant = scalar_plant(-1.0, 1.0).with_scaled_outputs(s);
            let star = s / 2f64.sqrt();
            let r = synthesize(&UncertainPlant::certain(plant), &opts, &mut Silent).unwrap();
            assert_eq!(r.status, SynthStatus::Optimal, "s = {s}: {}", r.message);
            let best = r.gamma_best.unwrap();
            let lower = r.gamma_lower.unwrap();
            assert!(best >= star * (1.0 - 1e-9), "s = {s}: {best} < γ* {star}");
            assert!(lower <= star * (1.0 + 1e-9), "s = {s}: {lower} > γ* {star}");
            assert!(
                best <= star * (1.0 + opts.rtol),
                "s = {s}: {best} vs γ* {star}"
            );
            let gap = r.certified_gap.unwrap();
            assert!(
                (gap - (best / lower - 1.0)).abs() <= 1e-12,
                "s = {s}: gap {gap}"
            );
            let v = r.verified.as_ref().unwrap();
            assert!(v.hinf_norm.unwrap() <= r.gamma.unwrap() * (1.0 + 1e-9));
        }
    }
}
