//! H∞ synthesis by margin SDPs (`--search dual`, experimental): every SDP decides, the bracket
//! on the LMI optimum is closed by steps on the margin optima, and the lower end is certified by
//! repaired duals ([`super::dual_bound`]).
//!
//! 1. The SDPs run in balanced state coordinates (from a balancing gain of
//!    [`super::coordinates::HINF_MIN_BALANCING_GAIN`]); no coordinates change afterwards.
//! 2. Start level: the nominal plant's Riccati γ* (a lower bound on every design's γ, used only
//!    as a starting point), else 1 or twice σ_max(D11).
//! 3. At each level γ the margin SDP `max t` s.t. `F_i(X, Y, γ) ⪯ −t diag(w I, I, I)`
//!    ([`super::margin`]) has an optimum: `t* > 0` with a solution that passes the eigenvalue
//!    check at every vertex is a certificate (active-vertex loop); `t* < 0` decides the level
//!    infeasible; its repaired dual, on either side, is a certified lower bound. t*(γ) is
//!    concave, so the next level is the secant root between the decided ends (aimed a quarter
//!    of rtol above it), safeguarded by the geometric midpoint; ×4 while no level is feasible.
//! 4. Stop when the decided bracket `[largest infeasible level, best verified level]` (or the
//!    certified one) is within rtol: `optimal`; after four undecided levels (`t*` within the
//!    solver's tolerance of 0 and no certificate that passes): `feasible` with a note, or, with
//!    no verified level at all, `numerical_failure` naming the highest level tried.
//! 5. The gain: with `max_gain` κ, `min γ` under `X ⪰ xI`, `‖Y‖₂ ≤ κx` (x a variable;
//!    `‖K‖₂ ≤ κ`) and a note on the γ it costs. Otherwise (or if no gain meets κ, with a note) a
//!    margin SDP at `γ_b = (1 + backoff) γ_best` gives a well-conditioned X; then `min μ` with
//!    `X ⪰ x₀I`, `x₀ = ½ λ_min(X̃_b)`, and `K X Kᵀ ⪯ μI` (`‖K‖₂ ≤ √(μ/x₀)`).
//!
//! The returned `gamma` is the smallest γ at which the final (X, Y) satisfy the LMIs at every
//! vertex, raised to the worst closed-loop norm the analysis code finds if that were larger.

use super::certificate::{certified_gamma, hinf_residuals, violations, worst};
use super::dual_bound::{hinf_dual_bound, DualBound};
use super::error::SynthError;
use super::hinf::failure;
use super::margin::{hinf_program, HinfGoal, HinfProgram};
use super::not_quadratically_stabilizable;
use super::note::{BackoffFallback, Balancing, Note};
use super::observer::SynthObserver;
use super::options::SynthOptions;
use super::prechecks::{feedthrough_floor, unproven_infeasibility};
use super::result::{SynthResult, SynthStatus};
use super::run::{Active, Certificate, Check, LevelOutcome, Run};
use super::vertex_set::DesignPoints;
use crate::lmi::{Solution, SolveStatus};
use crate::plant::Plant;
use nalgebra::DMatrix;
use std::time::Instant;

/// Largest number of γ levels tried in one bisection.
const MAX_LEVELS: usize = 60;

pub fn synthesize_hinf_dual(
    points: DesignPoints,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    let started = Instant::now();
    let mut run = Run::new(points, options, observer);
    // Scale once, up front: balanced coordinates where they change the data appreciably.
    run.balanced = super::coordinates::Coordinates::balanced_with(
        run.points.uncertain_plant(),
        super::coordinates::HINF_MIN_BALANCING_GAIN,
    );
    if run.adopt_balanced_coordinates() {
        run.notes.push(Note::BalancedCoordinates {
            reason: Balancing::UpFront,
        });
    }
    let result = dual(&mut run)?;
    Ok(super::run::with_run_facts(result, run, started))
}

/// Maps a solution to the original coordinates and checks it at every point at level `gamma`.
fn checked(run: &Run, sol: &Solution, prog: &HinfProgram, gamma: f64) -> Check<Certificate> {
    let (x, y) = run
        .coords
        .to_original(&sol.value(&prog.x), &sol.value(&prog.y));
    if x.clone().cholesky().is_none() {
        return Check::Violated(Vec::new());
    }
    let residuals = hinf_residuals(&run.points, &x, &y, gamma, run.options.decay_rate);
    let violated = violations(&residuals);
    if !violated.is_empty() {
        return Check::Violated(violated);
    }
    Check::Done(Certificate {
        x,
        y,
        gamma,
        worst_residual: worst(&residuals).1,
        solver_status: sol.status,
    })
}

fn duals(sol: &Solution, prog: &HinfProgram) -> Option<Vec<DMatrix<f64>>> {
    prog.vertex_lmis.iter().map(|id| sol.dual(*id)).collect()
}

fn pose(
    plants: &[&Plant],
    goal: HinfGoal,
    run_margin: f64,
    alpha: f64,
) -> Result<(crate::lmi::LmiProblem, HinfProgram), SynthError> {
    let mut p = hinf_program(plants, goal, run_margin, alpha)?;
    Ok((std::mem::take(&mut p.problem), p))
}

/// One margin SDP at a fixed γ: its optimum t*, the certificate when `t* > 0` (checked at
/// every point), and the repaired dual bound of the same solve (valid on either side of γ*).
pub(super) struct MarginSolve {
    pub t: f64,
    pub certificate: Option<Certificate>,
    pub bound: Result<DualBound, String>,
}

/// The margin SDP at `gamma` (see [`super::margin`]); `None` when Clarabel gave no usable answer.
///
/// Clarabel's chordal decomposition is off for these solves: the dual it returns for a
/// decomposed cone is a completion that need not be positive semidefinite (the TWIP: λ_min(Z)
/// = −1e-4 and a Y-residual of 4e-3 after a "solved" margin SDP, against ≥ 0 and 1e-5 without
/// it), and the dual is what certifies.
pub(super) fn margin_solve(run: &mut Run, gamma: f64) -> Result<Option<MarginSolve>, SynthError> {
    Ok(sign_solve(run, HinfGoal::Margin { gamma }, "margin")?.ok())
}

/// A margin-type SDP (`HinfGoal::Margin` or `HinfGoal::Level`, whose t* decides the level by its
/// sign) at its γ, as [`margin_solve`]; the solver's status when it gave no usable answer.
pub(super) fn sign_solve(
    run: &mut Run,
    goal: HinfGoal,
    label: &str,
) -> Result<Result<MarginSolve, SolveStatus>, SynthError> {
    run.with_solver(
        |s| s.chordal_decomposition = false,
        |run| sign_solve_inner(run, goal, label),
    )
}

fn sign_solve_inner(
    run: &mut Run,
    goal: HinfGoal,
    label: &str,
) -> Result<Result<MarginSolve, SolveStatus>, SynthError> {
    let (margin, alpha) = (run.options.margin, run.options.decay_rate);
    let gamma = goal.fixed_gamma().unwrap_or(f64::NAN);
    let out = run.solve_active(
        &format!("{label}: gamma = {gamma:.8e}"),
        |plants| pose(plants, goal, margin, alpha),
        |run, prog, sol, plants| {
            let t = prog.scalar_value(sol).unwrap_or(f64::NAN);
            let certificate = if t > 0.0 {
                match checked(run, sol, prog, gamma) {
                    Check::Done(c) => Some(c),
                    // The repaired dual is worked out only for a solve that stands.
                    Check::Violated(v) => return Check::Violated(v),
                }
            } else {
                None
            };
            let bound = match duals(sol, prog) {
                Some(z) => hinf_dual_bound(plants, &z, alpha).map_err(|e| e.to_string()),
                None => Err("no dual matrices".into()),
            };
            Check::Done(MarginSolve {
                t,
                certificate,
                bound,
            })
        },
    )?;
    Ok(match out {
        Active::Done(m) => Ok(m),
        Active::Infeasible(s) | Active::Failed(s) => Err(s),
    })
}

/// The smallest γ at which a certificate's (X, Y) hold at every point (≤ its own level).
fn tightened(run: &Run, mut c: Certificate) -> Certificate {
    if let Some(g) = certified_gamma(&run.points, &c.x, &c.y, c.gamma, run.options.decay_rate) {
        c.gamma = g;
    }
    c
}

/// The feedthrough floor raised to a dual bound (both certified lower bounds on γ).
fn lower_bound(run: &Run, bound: Option<DualBound>) -> Option<DualBound> {
    let floor = feedthrough_floor(&run.points);
    match bound {
        Some(b) if b.gamma >= floor => Some(b),
        _ if floor > 0.0 => Some(DualBound {
            gamma: floor,
            gain_limit: f64::INFINITY,
        }),
        other => other,
    }
}

fn bracket_status(run: &Run, best: f64, lower: Option<f64>, solve: SolveStatus) -> SynthStatus {
    let closed = lower.is_some_and(|l| l > 0.0 && best / l - 1.0 <= run.options.rtol);
    if closed && solve == SolveStatus::Solved {
        SynthStatus::Optimal
    } else {
        SynthStatus::Feasible
    }
}

/// A starting level for the search: the nominal plant's Riccati γ* (the γ-iteration of
/// [`crate::riccati::hinf_state_feedback`]), a lower bound on every design's γ — the LMIs at
/// every vertex imply them at the nominal point; `None` where the Riccati route does not apply.
/// Only a starting point: every claim comes from the LMIs.
fn riccati_start(run: &Run) -> Option<f64> {
    let plant = &run.points.uncertain_plant().nominal;
    let options = crate::riccati::HinfOptions {
        rel_tol: 1e-7,
        ..Default::default()
    };
    crate::riccati::hinf_state_feedback(plant, &options)
        .ok()
        .map(|r| r.gamma_star)
        .filter(|g| g.is_finite() && *g > 0.0)
}

/// The larger of two certified lower bounds (the first on a tie).
pub(super) fn better_bound(a: Option<DualBound>, b: Option<DualBound>) -> Option<DualBound> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.gamma > x.gamma { y } else { x }),
        (x, y) => x.or(y),
    }
}

/// The bracket of the default search: the best verified level, the largest level that a margin
/// SDP decided infeasible (t* < 0), and the best certified lower bound (a repaired dual).
#[derive(Default)]
pub(super) struct Bracket {
    pub best: Option<Certificate>,
    /// (γ, t*) of the largest level with t* < 0.
    pub infeasible: Option<(f64, f64)>,
    /// (γ, t*) of the feasible level with the smallest γ (for the secant step).
    pub feasible: Option<(f64, f64)>,
    pub certified: Option<DualBound>,
    /// Levels whose margin SDP gave no usable answer.
    pub undecided: usize,
}

impl Bracket {
    pub(super) fn lo(&self) -> f64 {
        let decided = self.infeasible.map_or(0.0, |l| l.0);
        decided.max(self.certified.map_or(0.0, |b| b.gamma))
    }
    pub(super) fn hi(&self) -> f64 {
        self.best.as_ref().map_or(f64::INFINITY, |c| c.gamma)
    }
    pub(super) fn closed(&self, rtol: f64) -> bool {
        let lo = self.lo();
        lo > 0.0 && self.hi() / lo - 1.0 <= rtol
    }

    /// Records one margin solve at `gamma`.
    pub(super) fn record(&mut self, run: &Run, gamma: f64, m: Option<MarginSolve>) {
        let Some(m) = m else {
            self.undecided += 1;
            return;
        };
        if let Ok(b) = m.bound {
            self.certified = better_bound(self.certified, Some(b));
        }
        match m.certificate {
            Some(c) => {
                let c = tightened(run, c);
                if self.feasible.is_none_or(|f| gamma < f.0) {
                    self.feasible = Some((gamma, m.t));
                }
                if self.best.as_ref().is_none_or(|b| c.gamma < b.gamma) {
                    self.best = Some(c);
                }
            }
            None if m.t < 0.0 => {
                if self.infeasible.is_none_or(|l| gamma > l.0) {
                    self.infeasible = Some((gamma, m.t));
                }
            }
            None => self.undecided += 1,
        }
    }

    /// The next level: the secant root of t*(γ) between the two decided ends when it falls well
    /// inside the bracket (t* is concave, so this converges fast), else the geometric midpoint;
    /// up by ×4 while no level is feasible, down by ×4 while none is infeasible.
    pub(super) fn next(&self, rtol: f64) -> f64 {
        let (lo, hi) = (self.lo(), self.hi());
        match (self.infeasible, self.feasible) {
            (Some(below), Some(above)) if hi.is_finite() => {
                secant_level(lo, hi, below, above, rtol)
            }
            _ if hi.is_finite() && lo > 0.0 => (lo * hi).sqrt(),
            _ if hi.is_finite() => 0.25 * hi,
            _ => 4.0 * lo.max(f64::MIN_POSITIVE),
        }
    }
}

/// The next level in the bracket `(lo, hi)` from two decided levels of a concave margin t*(γ),
/// `(g0, t0)` with `t0 < 0` and `(g1, t1)` with `t1 > 0`: the chord's root lies at or above the
/// root of t* (concavity), so a level a quarter tolerance above it is feasible and brings the
/// verified end down to it; when that root is within rtol/4 of `hi`, the level half a tolerance
/// below `hi` (infeasible: the bracket closes; feasible: the verified end moves); else the
/// geometric midpoint.
pub(super) fn secant_level(
    lo: f64,
    hi: f64,
    (g0, t0): (f64, f64),
    (g1, t1): (f64, f64),
    rtol: f64,
) -> f64 {
    let mid = (lo * hi).sqrt();
    let secant = g0 + (g1 - g0) * (-t0) / (t1 - t0);
    let inside = |g: f64| g > lo * (1.0 + 0.1 * rtol) && g < hi * (1.0 - 0.1 * rtol);
    if !secant.is_finite() {
        return mid;
    }
    let above = secant * (1.0 + 0.25 * rtol);
    if inside(above) {
        return above;
    }
    let below = hi / (1.0 + 0.5 * rtol);
    if inside(below) && secant >= below {
        below
    } else {
        mid
    }
}

/// The default search (see the module docs): margin SDPs from a start level, the bracket
/// closed by secant and geometric steps on their optima t*(γ), the certified lower bound from
/// their repaired duals.
fn dual(run: &mut Run) -> Result<SynthResult, SynthError> {
    let rtol = run.options.rtol;
    let floor = feedthrough_floor(&run.points);
    let mut bracket = Bracket {
        certified: lower_bound(run, None),
        ..Bracket::default()
    };
    if floor > 0.0 {
        bracket.infeasible = Some((floor, -1.0));
    }
    let mut gamma = riccati_start(run)
        .map(|g| g.max(floor) * (1.0 + 0.5 * rtol))
        .unwrap_or(if floor > 0.0 { 2.0 * floor } else { 1.0 });
    let mut highest_tried: f64 = 0.0;
    for _ in 0..MAX_LEVELS {
        highest_tried = highest_tried.max(gamma);
        let m = margin_solve(run, gamma)?;
        bracket.record(run, gamma, m);
        run.observer.bracket(
            Some(bracket.lo()).filter(|l| *l > 0.0),
            bracket.best.as_ref().map(|c| c.gamma),
        );
        if bracket.closed(rtol) || bracket.undecided >= 4 {
            break;
        }
        let next = bracket.next(rtol);
        if next > run.options.gamma_max {
            return explain_infeasible(run);
        }
        if bracket.best.is_none() && bracket.infeasible.is_none() {
            // Neither side decided at the start level: try above it.
            gamma *= 4.0;
        } else if (next / gamma - 1.0).abs() <= 1e-3 * rtol {
            // The same level again (it was undecided): halfway to the verified end instead.
            let hi = bracket.hi();
            gamma = if hi.is_finite() {
                (gamma * hi).sqrt()
            } else {
                4.0 * gamma
            };
        } else {
            gamma = next;
        }
        if gamma > run.options.gamma_max {
            return explain_infeasible(run);
        }
    }
    if bracket.undecided > 0 {
        run.notes.push(Note::UndecidedMarginSdps {
            count: bracket.undecided,
        });
    }
    let Some(best) = bracket.best.take() else {
        if bracket.undecided >= 4 {
            // The search stopped on undecided levels, not at gamma_max: say what was tried
            // (the robust TWIP: margin SDPs up to γ = 25 "almost solved" or failed, where the
            // bisection verifies 10.83).
            return Ok(failure(
                run,
                format!(
                    "the margin SDPs up to gamma = {highest_tried:.6e} gave no usable answer ({} undecided, none verified): nothing is claimed about feasibility; try --search bisect",
                    bracket.undecided
                ),
            ));
        }
        return explain_infeasible(run);
    };
    let decided = bracket.infeasible.map(|l| l.0);
    let closed = decided.is_some_and(|l| best.gamma / l - 1.0 <= rtol)
        || bracket
            .certified
            .is_some_and(|b| b.gamma > 0.0 && best.gamma / b.gamma - 1.0 <= rtol);
    if !closed {
        run.notes.push(Note::DualBracketOpen {
            rtol,
            largest_infeasible: decided,
        });
    }
    conclude(run, best, bracket.certified, closed)
}

/// The back-off gain and the result, from the best certificate and the certified lower bound.
fn conclude(
    run: &mut Run,
    best: Certificate,
    lower: Option<DualBound>,
    decided: bool,
) -> Result<SynthResult, SynthError> {
    let gamma_best = best.gamma;
    let status = if decided
        || bracket_status(run, gamma_best, lower.map(|b| b.gamma), SolveStatus::Solved)
            == SynthStatus::Optimal
    {
        SynthStatus::Optimal
    } else {
        SynthStatus::Feasible
    };
    match lower {
        Some(b) if b.gamma > 0.0 && gamma_best / b.gamma - 1.0 > run.options.rtol => {
            run.notes.push(Note::CertifiedBracketWide {
                lower: b.gamma,
                best: gamma_best,
                rtol: run.options.rtol,
            })
        }
        None => run.notes.push(Note::NoCertifiedLowerBound),
        _ => {}
    }
    let (cert, backoff) = usable_gain(run, best)?;
    finish(run, cert, gamma_best, lower, status, backoff)
}

/// The usable gain at the back-off (see the module docs): a margin SDP at `γ_b` gives
/// `X ⪰ t_b I`; the gain solve keeps `X ⪰ (t_b/2) I` (so it is strictly feasible) and minimises
/// the bound on ‖K‖₂. The best certificate itself when the solves do not succeed (with a note).
fn usable_gain(run: &mut Run, best: Certificate) -> Result<(Certificate, f64), SynthError> {
    let backoff = run.options.backoff;
    let max_gain = run.options.max_gain;
    if backoff == 0.0 && max_gain.is_none() {
        return Ok((best, 0.0));
    }
    let (margin, alpha) = (run.options.margin, run.options.decay_rate);
    // A bound κ on ‖K‖₂ (`max_gain`): `min γ` under it, its floor x a variable, so it needs no
    // solve before it. If no gain meets it, the back-off gain below, with a note.
    if let Some(kappa) = max_gain {
        // ‖K‖₂ = ‖K̃ T‖₂ ≤ ‖K̃‖₂ ‖T‖₂: the bound in the solver's coordinates is κ / ‖T‖₂.
        let t_norm = run
            .coords
            .t
            .clone()
            .singular_values()
            .max()
            .max(f64::MIN_POSITIVE);
        let out = run.solve_active(
            "max gain: min gamma",
            |plants| {
                pose(
                    plants,
                    HinfGoal::GainBounded {
                        x_floor: margin,
                        max_gain: kappa / t_norm,
                    },
                    margin,
                    alpha,
                )
            },
            |run, prog, sol, _| {
                let g = prog.gamma(sol);
                checked(run, sol, prog, g)
            },
        )?;
        if let Active::Done(c) = out {
            let c = tightened(run, c);
            run.notes.push(Note::GainBoundCost {
                max_gain: kappa,
                gamma: c.gamma,
                best: best.gamma,
            });
            let b = c.gamma / best.gamma - 1.0;
            return Ok((c, b));
        }
        run.notes.push(Note::GainBoundUnmet { max_gain: kappa });
        if backoff == 0.0 {
            return Ok((best, 0.0));
        }
    }
    // The gain as small as the bound √(μ/x₀) allows at the back-off.
    let gb = best.gamma * (1.0 + backoff);
    // The margin SDP at γ_b: X ⪰ t_b I with t_b as large as the LMIs allow there.
    let (x_floor, fallback) = match margin_solve(run, gb)? {
        Some(MarginSolve {
            certificate: Some(c),
            ..
        }) => {
            // λ_min of X in the solver's coordinates: X̃ = T X Tᵀ.
            let t = &run.coords.t;
            let xt = t * &c.x * t.transpose();
            (0.5 * xt.symmetric_eigen().eigenvalues.min(), Some(c))
        }
        _ => {
            run.notes.push(Note::BackoffFallback {
                fallback: BackoffFallback::MarginSdpFailed { backoff },
            });
            return Ok((best, 0.0));
        }
    };
    if !(x_floor > 0.0) {
        return Ok(fallback.map_or((best, 0.0), |c| (c, backoff)));
    }
    let fallback = fallback.unwrap_or_else(|| best.clone());
    let fallback_backoff = fallback.gamma / best.gamma - 1.0;
    let out = run.solve_active(
        "back-off: min ||K X K'||",
        |plants| {
            pose(
                plants,
                HinfGoal::MinGain { gamma: gb, x_floor },
                margin,
                alpha,
            )
        },
        |run, prog, sol, _| checked(run, sol, prog, gb),
    )?;
    Ok(match out {
        Active::Done(c2) => (c2, backoff),
        _ => {
            run.notes.push(Note::BackoffFallback {
                fallback: BackoffFallback::DualMinGainFailed { backoff },
            });
            (fallback, fallback_backoff)
        }
    })
}

/// Gain, certified γ and closed-loop verification of a certificate.
fn finish(
    run: &mut Run,
    cert: Certificate,
    gamma_best: f64,
    lower: Option<DualBound>,
    status: SynthStatus,
    backoff: f64,
) -> Result<SynthResult, SynthError> {
    let super::hinf::VerifiedLevel {
        result: mut r,
        gamma,
        worst_norm,
        points_checked,
        worst_norm_at,
    } = match super::hinf::verified_level(run, cert, status) {
        Ok(v) => v,
        Err(r) => return Ok(*r),
    };
    r.gamma_best = Some(gamma_best.min(gamma));
    r.backoff = Some(backoff);
    let robust = !run.points.is_nominal();
    super::hinf::report_lower_bound(&mut r, lower, worst_norm, gamma, robust);
    r.message = format!(
        "H-infinity {}: gamma = {gamma:.6} verified at {} point(s) (best {:.6}{}); worst closed-loop norm {worst_norm:.6} at {}",
        if run.points.is_nominal() { "nominal" } else { "robust" },
        points_checked,
        r.gamma_best.unwrap_or(gamma),
        r.gamma_lower.map(|l| format!(", certified lower bound {l:.6}")).unwrap_or_default(),
        worst_norm_at
    );
    Ok(r)
}

/// No γ worked: say whether the box is quadratically stabilisable at all.
fn explain_infeasible(run: &mut Run) -> Result<SynthResult, SynthError> {
    let started = Instant::now();
    let outcome = run.quadratic_stabilizability_margin()?;
    if let Some(why) = unproven_infeasibility(&run.points, &outcome, "quadratic-stabilisability") {
        return Ok(failure(
            run,
            format!("no gamma level was verified, and {why}: nothing is claimed about feasibility"),
        ));
    }
    match outcome {
        LevelOutcome::Infeasible { .. } => match run.stabilizability_proof {
            Some(proof) => Ok(not_quadratically_stabilizable(
                run.options,
                &run.points,
                proof,
                run.stats.clone(),
                started,
            )),
            None => {
                Ok(failure(run, "no gamma level was verified, and the quadratic-stabilisability SDP's infeasibility verdict has no proof: nothing is claimed about feasibility".into()))
            }
        },
        LevelOutcome::Feasible(_) => {
            Ok(failure(run, format!(
                "the box is quadratically stabilisable, but no gamma up to {:e} was verified: nothing is claimed about feasibility",
                run.options.gamma_max
            )))
        }
        LevelOutcome::Failed(status) => {
            Ok(failure(run, format!("no gamma was feasible, and the quadratic-stabilisability SDP did not decide ({status:?})")))
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::analysis::analyze_gain;
    use crate::plant::examples::{double_integrator, scalar_plant, unweighted_state_plant};
    use crate::plant::UncertainPlant;
    use crate::synth::{synthesize, GammaSearch, Method, Note, Silent, SynthOptions, SynthStatus};

    /// The double integrator (`plant::examples::double_integrator`): its H∞ infimum γ* = 1 is
    /// approached only as ‖K‖ → ∞ (the unbounded gain returns ‖K‖₂ of order 1e6), so a bound on
    /// ‖K‖₂ must bind, hold, and cost less γ the looser it is. Before the bound's floor x became a
    /// variable it was fixed from the nearly singular X at γ*, and no κ was met.
    #[test]
    fn a_gain_bound_holds_where_the_optimum_needs_an_infinite_gain() {
        let plant = UncertainPlant::certain(double_integrator());
        let mut previous = f64::INFINITY;
        for kappa in [3.0, 10.0, 100.0] {
            let options = SynthOptions {
                method: Method::Hinf,
                nominal: true,
                search: GammaSearch::Dual,
                max_gain: Some(kappa),
                ..SynthOptions::default()
            };
            let r = synthesize(&plant, &options, &mut Silent).unwrap();
            assert!(
                matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible),
                "kappa {kappa}: {:?} {}",
                r.status,
                r.message
            );
            assert!(
                !r.notes
                    .iter()
                    .any(|n| matches!(n, Note::GainBoundUnmet { .. })),
                "kappa {kappa}: {:?}",
                r.notes
            );
            let k = r.k.unwrap();
            let norm = k.clone().singular_values().max();
            assert!(
                norm <= kappa * (1.0 + 1e-9),
                "kappa {kappa}: ||K|| = {norm}"
            );
            // The closed loop's own norm (Hamiltonian iteration), independent of the LMI.
            let analysis = analyze_gain(&plant, &k).unwrap();
            let hinf = analysis.nominal.hinf.norm.value().unwrap();
            let gamma = r.gamma.unwrap();
            assert!(
                hinf > 1.0 && hinf <= gamma,
                "kappa {kappa}: {hinf} vs {gamma}"
            );
            assert!(
                gamma <= previous * (1.0 + 1e-6),
                "kappa {kappa}: {gamma} after {previous}"
            );
            previous = gamma;
        }
    }

    /// Closed forms (`plant::examples`): the scalar plant with a = −1, b = 1 (γ* = 1/√2) and
    /// the two-channel plant with an unweighted unstable state (γ* = 1/√2). The search starts
    /// at the Riccati γ* and closes the bracket with the level half a tolerance below the
    /// verified end: optimal, `gamma_best` within rtol of γ*, the certified `gamma_lower` at or
    /// below γ* and within rtol of it, in at most three margin SDPs and the gain solve.
    #[test]
    fn the_bracket_closes_in_a_few_decided_levels_around_the_closed_form() {
        let gamma_star = 0.5f64.sqrt();
        for (plant, rtol) in [
            (scalar_plant(-1.0, 1.0), 1e-4),
            (scalar_plant(-1.0, 1.0), 1e-6),
            (unweighted_state_plant(1.0), 1e-4),
            (unweighted_state_plant(1.0), 1e-6),
        ] {
            let options = SynthOptions {
                method: Method::Hinf,
                nominal: true,
                search: GammaSearch::Dual,
                rtol,
                ..SynthOptions::default()
            };
            let r = synthesize(&UncertainPlant::certain(plant), &options, &mut Silent).unwrap();
            assert_eq!(r.status, SynthStatus::Optimal, "{}", r.message);
            let (best, lower) = (r.gamma_best.unwrap(), r.gamma_lower.unwrap());
            assert!(
                best >= gamma_star && best <= gamma_star * (1.0 + rtol),
                "best {best}"
            );
            assert!(
                lower <= gamma_star && lower >= gamma_star * (1.0 - rtol),
                "lower {lower}"
            );
            let solves: usize = r.stats.statuses.values().sum();
            assert!(solves <= 4, "{solves} SDP solves: {:?}", r.stats.statuses);
            assert_eq!(r.stats.statuses.get("solved").copied(), Some(solves));
        }
    }
}
