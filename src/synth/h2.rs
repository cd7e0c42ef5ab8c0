//! H2 state-feedback synthesis: `min t` over the active vertices with a common X (see
//! [`super::formulation`]), grown until the LMIs hold at every vertex, then certified and verified.
//!
//! The bound is certified a posteriori: the Lyapunov LMI must hold at every vertex, and the
//! squared bound is `max_i trace(Z_i X⁻¹ Z_iᵀ)` computed from (X, Y) — not the solver's t — so
//! `‖T_zw(δ)‖₂² ≤ max_i trace(Z_i X⁻¹ Z_iᵀ)` on the whole box (convex in δ, hence largest at a
//! vertex).

use super::certificate::h2_residuals;
use super::empty_result;
use super::error::SynthError;
use super::formulation::{gain_from_xy, h2_lmis, FormulationOptions, H2Output};
use super::h2_nominal::{
    best_riccati_gain, from_dual, lqr_lmi_gains, riccati_gain, settle_lower_bound, CertifiedGain,
    LqrLmiOutcome, RiccatiGain,
};
use super::note::{Balancing, Note};
use super::observer::SynthObserver;
use super::options::{Method, SynthOptions};
use super::result::{SynthResult, SynthStatus};
use super::run::{LevelOutcome, Run};
use super::verification::verify_gain;
use super::vertex_set::{ActiveSet, DesignPoints};
use crate::analysis::h2_norm;
use crate::lmi::SolveStatus;
use crate::plant::Plant;
use nalgebra::DMatrix;
use std::time::Instant;

/// H2 needs D11 = 0 on the whole box: at the nominal point and in every direction (checked by
/// [`super::synthesize`] before anything else).
pub(super) fn check_d11(points: &DesignPoints) -> Result<(), SynthError> {
    let plant = points.uncertain_plant();
    let nominal = plant.nominal.d11.amax();
    if nominal != 0.0 {
        return Err(SynthError::H2NeedsZeroD11 {
            point: "the nominal plant".into(),
            max_abs: nominal,
        });
    }
    if !points.is_nominal() {
        for p in &plant.parameters {
            if let Some(d) = &p.direction.d11 {
                if d.amax() != 0.0 {
                    let v = plant.vertex(plant.vertex_count() - 1);
                    return Err(SynthError::H2NeedsZeroD11 {
                        point: format!(
                            "the box (parameter {} moves D11; e.g. vertex {})",
                            p.name,
                            v.vertex.unwrap_or(0)
                        ),
                        max_abs: v.plant.d11.amax(),
                    });
                }
            }
        }
    }
    Ok(())
}

#[derive(Debug, Clone, PartialEq)]
struct H2Certificate {
    x: DMatrix<f64>,
    y: DMatrix<f64>,
    /// The certified squared bound `max_i trace(Z_i X⁻¹ Z_iᵀ)`.
    cost: f64,
    /// Nominal designs: the gain read from the solve's dual (see [`riccati_gain`]).
    dual_gain: Option<DMatrix<f64>>,
    /// The output constraint it was solved with (the polishing solves keep it).
    output: H2Output,
    worst_residual: f64,
    status: SolveStatus,
}

/// What one H2 solve (grown over the active set) came to.
#[derive(Debug, Clone, PartialEq)]
enum H2Attempt {
    Certified(H2Certificate),
    /// Infeasible on the active points (hence everywhere); `certified`: a primal infeasibility
    /// certificate, not merely "almost".
    Infeasible {
        certified: bool,
    },
    /// No certificate. `x`: the solver's X (in the original coordinates) when it returned one
    /// that is positive definite but fails the a-posteriori check — a centre to retry from.
    Failed {
        status: SolveStatus,
        x: Option<DMatrix<f64>>,
    },
}

fn solve_h2(run: &mut Run, margin: f64, output: H2Output) -> Result<H2Attempt, SynthError> {
    let sigma = run.output_scale;
    loop {
        let plants: Vec<Plant> = run.posed_active_plants();
        let refs: Vec<&Plant> = plants.iter().collect();
        let opts = FormulationOptions {
            margin,
            decay_rate: run.options.decay_rate,
            h2_output: output,
            ..FormulationOptions::default()
        };
        let lmis = h2_lmis(&refs, &opts)?;
        let n_states = plants[0].n_states();
        let sol = run.solve_with_retry("h2: min bound", &lmis.problem, n_states)?;
        if sol.status.is_infeasible() {
            return Ok(H2Attempt::Infeasible {
                certified: sol.status == SolveStatus::PrimalInfeasible,
            });
        }
        if !sol.status.has_solution() {
            return Ok(H2Attempt::Failed {
                status: sol.status,
                x: None,
            });
        }
        // The bound is invariant under the change of coordinates; X and Y map back.
        let (x, y) = run
            .coords
            .to_original(&sol.value(&lmis.x), &sol.value(&lmis.y));
        // The SDP's bound is σ² times the plant's.
        let t = lmis.cost(&sol) / (sigma * sigma);
        let residuals = h2_residuals(&run.points, &x, &y, run.options.decay_rate);
        // A point is violated when its Lyapunov LMI fails, or its bound exceeds the solver's t by
        // more than the solver's tolerance (points outside the SDP whose (C1, D12) it has not
        // seen can exceed it by any amount).
        let tol = 1e-7 * t.abs().max(1.0);
        let violated: Vec<(u64, f64)> = residuals
            .iter()
            .filter(|(_, l, c)| *l >= 0.0 || *c > t + tol)
            .map(|(i, l, c)| (*i, l.max(c - t)))
            .collect();
        if violated.is_empty() {
            let lyap_worst = residuals
                .iter()
                .map(|r| r.1)
                .fold(f64::NEG_INFINITY, f64::max);
            let cost = residuals
                .iter()
                .map(|r| r.2)
                .fold(f64::NEG_INFINITY, f64::max);
            let dual_gain = if run.points.is_nominal() {
                sol.dual(lmis.lyapunov_lmis[0])
                    .and_then(|p| riccati_gain(&plants[0], &p, &run.coords.t))
            } else {
                None
            };
            return Ok(H2Attempt::Certified(H2Certificate {
                x,
                y,
                cost,
                dual_gain,
                output,
                worst_residual: lyap_worst,
                status: sol.status,
            }));
        }
        if !run.grow(&violated) {
            let x = x.clone().cholesky().is_some().then_some(x);
            return Ok(H2Attempt::Failed {
                status: sol.status,
                x,
            });
        }
    }
}

pub fn synthesize_h2(
    points: DesignPoints,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    let started = Instant::now();
    let mut run = Run::new(points, options, observer);
    let lqr = if options.lqr_lmi {
        lqr_lmi_gains(&mut run)?
    } else {
        LqrLmiOutcome::default()
    };
    let lqr_verified = match lqr_lmi_result(&mut run, &lqr) {
        Some((mut r, Some(gap))) if gap <= LQR_OPTIMALITY_GAP => {
            r.notes.push(Note::XySdpSkipped);
            return Ok(super::run::with_run_facts(r, run, started));
        }
        other => other,
    };
    if let Some((_, gap)) = &lqr_verified {
        run.notes.push(Note::LqrGainNotProvenOptimal { gap: *gap });
    }
    let mut outcome = h2_search(&mut run)?;
    // Near the edge of quadratic stabilisability the H2 optimum grows without bound and every
    // solve above can fail. The margin SDP decides stabilisability (its answer is the sign of
    // t*, not a status); its certificate (X, Y), scaled by twice the floor of `h2_scale`, satisfies
    // the H2 Lyapunov LMI, and the H2 SDP is posed once more in coordinates centred there, with
    // the outputs scaled so that the bound it starts from is of order one.
    if outcome.is_none() && !run.points.is_nominal() && !run.points.expired() {
        run.coords = run.base_coords.clone();
        if let LevelOutcome::Feasible(c) = run.quadratic_stabilizability_margin()? {
            if let Some((floor, cost)) = h2_scale(&run.points, options.decay_rate, &c.x, &c.y) {
                let scale = 2.0 * floor;
                if let Some(coords) = super::coordinates::Coordinates::centered_at(&(&c.x * scale))
                {
                    run.coords = coords;
                    if scale * cost > 0.0 {
                        run.output_scale = 1.0 / (scale * cost).sqrt();
                    }
                    let plant = &run.points.uncertain_plant().nominal;
                    let form =
                        H2Output::preferred(plant.n_states(), plant.n_outputs(), plant.n_inputs());
                    outcome = h2_attempts(&mut run, form)?;
                    if outcome.is_some() {
                        run.notes.push(Note::H2FromStabilizingCertificate { scale });
                    }
                }
            }
        }
    }
    // The H2 LMIs are feasible exactly when the points are quadratically stabilisable (scaling
    // (X, Y) up absorbs B1 B1ᵀ), so when every H2 solve failed, the better-conditioned
    // normalised stabilisability SDP can still decide infeasibility.
    if outcome.is_none() {
        let mut decided = run.quadratic_stabilizability()?;
        if matches!(decided, LevelOutcome::Failed(_))
            && (run.active.len() as u64) < run.points.len()
        {
            // The active subset's SDP failed too: every point at once (small n × n blocks).
            run.active = ActiveSet::all(&run.points);
            decided = run.quadratic_stabilizability()?;
        }
        if let Some(why) = super::prechecks::unproven_infeasibility(
            &run.points,
            &decided,
            "quadratic-stabilisability",
        ) {
            run.notes.push(Note::StabilizabilityUndecided { why });
        } else if let LevelOutcome::Infeasible { certified } = decided {
            run.notes.push(Note::StabilizabilitySdpDecided);
            outcome = Some(Err(certified));
        }
    }
    let r = match outcome {
        None => empty_result(
            options,
            &run.points,
            SynthStatus::NumericalFailure,
            "the H2 SDP failed with every strictness margin tried".into(),
        ),
        Some(Err(_)) => {
            // An H2 SDP's infeasibility is the solver's claim; the verdict needs the checked
            // proof of the stabilisability SDP (the two problems are feasible together).
            if run.stabilizability_proof.is_none() {
                let decided = run.quadratic_stabilizability()?;
                if !matches!(decided, LevelOutcome::Infeasible { certified: true }) {
                    run.notes.push(Note::H2InfeasibilityNotTaken {
                        why: format!("the H2 SDP ended infeasible, but the quadratic-stabilisability SDP gave no proof ({})", describe_outcome(&decided)),
                    });
                }
            }
            match run.stabilizability_proof {
                Some(proof) => super::not_quadratically_stabilizable(
                    options,
                    &run.points,
                    proof,
                    Default::default(),
                    started,
                ),
                None => empty_result(
                    options,
                    &run.points,
                    SynthStatus::NumericalFailure,
                    "the H2 SDP ended infeasible, but no infeasibility proof survived the independent check: nothing is claimed about feasibility".into(),
                ),
            }
        }
        Some(Ok(cert)) => {
            let mut duals: Vec<RiccatiGain> = cert.dual_gain.iter().map(from_dual).collect();
            let polished = refine(&mut run, cert.clone(), &mut duals)?;
            // The LQR LMI's gains first: where norms tie to rounding they are the accurate ones.
            let candidates: Vec<RiccatiGain> = lqr.gains.iter().cloned().chain(duals).collect();
            let finish = |run: &mut Run, cert| {
                let mut r = finish(run, cert, &candidates);
                settle_lower_bound(&mut r, lqr.lower_bound);
                r
            };
            if polished == cert {
                finish(&mut run, cert)
            } else {
                // Polishing must never cost a result: where the optimum is not attained (X
                // tends to singular, the gains grow without bound — COMPleib NN3, NN9, ROC5)
                // the tight solves land on a gain that fails verification; then the
                // unpolished certificate is used.
                let r = finish(&mut run, polished);
                if r.status == SynthStatus::NumericalFailure {
                    let failed = r.message;
                    let mut r = finish(&mut run, cert);
                    r.notes
                        .push(Note::PolishedCertificateFailed { reason: failed });
                    r
                } else {
                    r
                }
            }
        }
    };
    // The SDP route ended without a gain (failed, out of time, or an unproven infeasibility
    // verdict that a verified stabilising gain refutes): the LQR LMI's verified gain stands,
    // as `feasible` — its optimality was not proven to LQR_OPTIMALITY_GAP.
    let r = match lqr_verified {
        Some((mut lqr, _)) if r.k.is_none() => {
            lqr.status = SynthStatus::Feasible;
            lqr.notes.push(Note::XySdpRouteEnded {
                status: r.status,
                message: r.message,
            });
            lqr.notes.extend(r.notes);
            lqr
        }
        _ => r,
    };
    Ok(super::run::with_run_facts(r, run, started))
}

/// How a quadratic stability certificate `(X, Y)` (`L_i ≺ 0` at every point,
/// `L_i = A_i X + X A_iᵀ + 2αX + B2_i Y + Yᵀ B2_iᵀ`) becomes an H2 one by scaling to `c·(X, Y)`:
/// `(floor, cost)` with `floor = max_i λ_max(B1_iᵀ (−L_i)⁻¹ B1_i)` — the H2 Lyapunov LMI
/// `c L_i + B1_i B1_iᵀ ≺ 0` holds exactly for `c > floor` (Schur complement) — and
/// `cost = max_i tr(N_i X⁻¹ N_iᵀ)`, `N_i = C1_i X + D12_i Y`, so the bound squared at scale c is
/// `c·cost`. `None` unless every `L_i ≺ 0`.
fn h2_scale(
    points: &DesignPoints,
    decay_rate: f64,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
) -> Option<(f64, f64)> {
    use rayon::prelude::*;
    let x_chol = x.clone().cholesky()?;
    let per_point: Option<Vec<(f64, f64)>> = (0..points.len())
        .into_par_iter()
        .map(|i| {
            let plant = points.plant(i);
            let c = crate::lmi::AffineMatrix::constant;
            let l = super::formulation::closed_loop_lyapunov(&plant, &c(x), &c(y), decay_rate)
                .ok()?
                .constant_part();
            let floor = super::certificate::schur_scale(&l, &plant.b1)?;
            let n = &plant.c1 * x + &plant.d12 * y;
            let v = x_chol.l().solve_lower_triangular(&n.transpose())?;
            let cost = (v.transpose() * &v).trace();
            cost.is_finite().then_some((floor, cost.max(0.0)))
        })
        .collect();
    per_point.map(|v| {
        v.into_iter()
            .fold((f64::MIN_POSITIVE, 0.0f64), |(f, c), (fi, ci)| {
                (f.max(fi), c.max(ci))
            })
    })
}

/// Largest relative gap `(‖T‖₂ − lower) / ‖T‖₂` between an LQR-LMI gain's verified H2 norm and
/// the LQR LMI's certified lower bound at which that gain is reported without solving the
/// (X, Y) SDP: it is then provably within this of the optimum (COMPleib: 1e-11 to 1e-7 on most
/// plants; CSE2, 60 states, 7.6e-10 in seconds where the SDP route needs six minutes).
pub const LQR_OPTIMALITY_GAP: f64 = 1e-6;

/// Nominal designs: the LQR LMI's best gain, verified, as a result, with its proven relative
/// gap `(‖T‖₂ − lower) / ‖T‖₂` to the LQR LMI's certified lower bound (`None` without one).
/// `None` when there is no gain or it fails verification.
fn lqr_lmi_result(run: &mut Run, lqr: &LqrLmiOutcome) -> Option<(SynthResult, Option<f64>)> {
    let (gain, norm, from) = best_riccati_gain(run, &lqr.gains, f64::INFINITY)?;
    let source = from.source;
    let mut r = report(run, gain, SolveStatus::Solved);
    if r.status != SynthStatus::Optimal {
        run.notes
            .push(Note::LqrGainFailedVerification { reason: r.message });
        return None;
    }
    r.notes.insert(0, Note::LqrLmiGain { source, norm });
    settle_lower_bound(&mut r, lqr.lower_bound);
    let gap = r.gamma_lower.map(|l| (norm - l) / norm);
    Some((r, gap))
}

/// The H2 solves, remedies in order: the preferred output form ([`H2Output::preferred`]) in the
/// plant's own coordinates; the same form in balanced coordinates when every solve failed or
/// the certificate came from an "almost solved" solve — on a badly scaled plant that
/// certificate can be far from the optimum (COMPleib AC10, balancing gain 1.2e4: 198 against
/// the LQR optimum 1.75) — keeping the better certificate; then, if nothing is certified, the
/// other form (COMPleib FS needs the textbook one), then [`H2Output::CrossTerm`] (AC14 needs it). Balanced coordinates come before the other
/// form because their solves are the cheaper ones where both work (COMPleib DLR2: the split
/// form fails at once in the plant's coordinates, the textbook one after 30 s per solve).
fn h2_search(run: &mut Run) -> Result<Option<Result<H2Certificate, bool>>, SynthError> {
    let plant = &run.points.uncertain_plant().nominal;
    let first = H2Output::preferred(plant.n_states(), plant.n_outputs(), plant.n_inputs());
    let mut outcome = h2_attempts(run, first)?;
    let unsure = matches!(&outcome, Some(Ok(c)) if c.status != SolveStatus::Solved);
    if (outcome.is_none() || unsure) && run.adopt_balanced_coordinates() {
        let retry = h2_attempts(run, first)?;
        outcome = match (outcome, retry) {
            (None, retry) => {
                run.notes.push(Note::BalancedCoordinates {
                    reason: Balancing::H2SolvesFailed,
                });
                retry
            }
            (Some(Ok(a)), Some(Ok(b))) if b.cost < a.cost => {
                run.notes.push(Note::BalancedCoordinates {
                    reason: Balancing::SmallerH2Bound {
                        first_status: a.status,
                        bound: b.cost.sqrt(),
                        first_bound: a.cost.sqrt(),
                    },
                });
                Some(Ok(b))
            }
            (a, _) => a,
        };
    }
    for form in [first.other(), H2Output::CrossTerm] {
        if outcome.is_some() {
            break;
        }
        run.coords = run.base_coords.clone();
        outcome = h2_attempts(run, form)?;
        if outcome.is_some() {
            run.notes.push(Note::H2OutputForm {
                failed: first,
                solved: form,
            });
        }
    }
    Ok(outcome)
}

/// The H2 solves with their remedies for solver trouble: a larger strictness margin, and a retry
/// in coordinates centred at a solution that just missed the check. The margin is absolute in
/// the current coordinates, so where X is huge (COMPleib FS: eigenvalues 9 … 1e8, the Lyapunov
/// LMI missed by 1.4e-3, i.e. 1e-11 relative) it is lost in the solver's tolerance; in
/// coordinates where that X is the identity it is relative to X again. `None`: every attempt
/// failed; `Some(Err(certified))`: an infeasibility verdict.
fn h2_attempts(
    run: &mut Run,
    output: H2Output,
) -> Result<Option<Result<H2Certificate, bool>>, SynthError> {
    let options = run.options;
    let mut outcome = None;
    let mut recentered_at_miss = false;
    'margins: for (attempt, margin) in [
        options.margin,
        options.margin * 10.0,
        options.margin * 100.0,
    ]
    .into_iter()
    .enumerate()
    {
        for retry in [false, true] {
            match solve_h2(run, margin, output)? {
                H2Attempt::Certified(cert) => {
                    if attempt > 0 {
                        run.notes.push(Note::MarginRaised { margin });
                    }
                    if recentered_at_miss {
                        run.notes.push(Note::RecenteredAtMiss);
                    }
                    outcome = Some(Ok(cert));
                    break 'margins;
                }
                H2Attempt::Infeasible { certified } => {
                    let verdict = LevelOutcome::Infeasible { certified };
                    if let Some(why) =
                        super::prechecks::unproven_infeasibility(&run.points, &verdict, "H2")
                    {
                        run.notes.push(Note::H2InfeasibilityNotTaken { why });
                        continue 'margins;
                    }
                    outcome = Some(Err(certified));
                    break 'margins;
                }
                H2Attempt::Failed { x: Some(x), .. } if !retry && options.recenter => {
                    match super::coordinates::Coordinates::centered_at(&x) {
                        Some(c) => {
                            run.coords = c;
                            recentered_at_miss = true;
                        }
                        None => continue 'margins,
                    }
                }
                H2Attempt::Failed { .. } => continue 'margins,
            }
        }
    }
    Ok(outcome)
}

/// Re-solves in coordinates centred at the last X (`x̃ = X^{-1/2} x`), with the solver's gap and
/// feasibility tolerances tightened to `polish_tolerance`, while the certified bound improves: the first solve's X is often badly conditioned, and the optimal H2 gain (unique,
/// the LQR gain for a nominal design) is only as accurate as that solve.
///
/// The dual gain of every certified solve is pushed to `duals` (the most accurate one need not
/// come from the solve with the best bound).
fn refine(
    run: &mut Run,
    mut best: H2Certificate,
    duals: &mut Vec<RiccatiGain>,
) -> Result<H2Certificate, SynthError> {
    if !run.options.recenter {
        return Ok(best);
    }
    for _ in 0..3 {
        let Some(c) = super::coordinates::Coordinates::centered_at(&best.x) else {
            break;
        };
        run.coords = c;
        // Polishing solves at tighter tolerances: the H2 cost is flat around the optimum, so
        // the gain is only accurate to about √tolerance (1e-8 → 1e-4 relative).
        let tol = run.options.polish_tolerance;
        let polished = run.with_solver(
            |s| {
                s.tol_gap_abs = tol.min(s.tol_gap_abs);
                s.tol_gap_rel = tol.min(s.tol_gap_rel);
                s.tol_feas = tol.min(s.tol_feas);
            },
            |run| solve_h2(run, run.options.margin, best.output),
        );
        let polished = polished?;
        if let H2Attempt::Certified(c) = &polished {
            duals.extend(c.dual_gain.iter().map(from_dual));
        }
        match polished {
            H2Attempt::Certified(mut next) if next.cost < best.cost * (1.0 - 1e-10) => {
                let improved = best.cost - next.cost > 1e-7 * best.cost;
                // At the tightened tolerances Clarabel often stops at "almost solved"; a
                // verified bound below a cleanly solved one is at least as close to the optimum.
                if best.status == SolveStatus::Solved {
                    next.status = SolveStatus::Solved;
                }
                best = next;
                if !improved {
                    break;
                }
            }
            _ => break,
        }
    }
    Ok(best)
}

fn finish(run: &mut Run, cert: H2Certificate, candidates: &[RiccatiGain]) -> SynthResult {
    let Ok(k) = gain_from_xy(&cert.x, &cert.y) else {
        let mut r = empty_result(
            run.options,
            &run.points,
            SynthStatus::NumericalFailure,
            "the certificate's X is not positive definite".into(),
        );
        r.alpha = run.options.decay_rate;
        return r;
    };
    let mut chosen = CertifiedGain {
        k,
        x: cert.x.clone(),
        cost: cert.cost,
        worst_residual: cert.worst_residual,
    };
    let mut note = None;
    if run.points.is_nominal() && run.options.decay_rate == 0.0 {
        let plant = &run.points.uncertain_plant().nominal;
        // An unstable primal gain (no finite norm) leaves every candidate in the running.
        let primal = h2_norm(&plant.closed_loop(&chosen.k)).value();
        if let Some((gain, norm, from)) =
            best_riccati_gain(run, candidates, primal.unwrap_or(f64::INFINITY))
        {
            note = Some(Note::RiccatiGain {
                source: from.source,
                norm,
                primal_norm: primal,
            });
            chosen = gain;
        }
    }
    let mut r = report(run, chosen, cert.status);
    if let Some(note) = note {
        r.notes.insert(0, note);
    }
    r
}

/// Verifies a gain with its certificate and makes it the result; `status`: the solve the
/// certificate came from (an "almost solved" one makes the result `feasible`).
fn report(run: &Run, chosen: CertifiedGain, status: SolveStatus) -> SynthResult {
    let options = run.options;
    let mut r = empty_result(
        options,
        &run.points,
        SynthStatus::NumericalFailure,
        String::new(),
    );
    r.alpha = options.decay_rate;
    let CertifiedGain {
        k,
        x,
        cost,
        worst_residual,
    } = chosen;
    let bound = cost.max(0.0).sqrt();
    let verified = match verify_gain(&run.points, &k, worst_residual, &x) {
        Ok(v) => v,
        Err(e) => {
            r.message = format!("verification failed: {e}");
            return r;
        }
    };
    let worst = verified.h2_norm;
    let ok_alpha =
        options.decay_rate == 0.0 || verified.max_real_eig <= -options.decay_rate * (1.0 - 1e-6);
    if !verified.all_stable || worst.is_none() || !ok_alpha || !bound.is_finite() {
        r.message = format!(
            "the certificate does not survive verification (max Re(eig) = {:e} at {})",
            verified.max_real_eig, verified.max_real_eig_at
        );
        r.verified = Some(verified);
        return r;
    }
    let worst = worst.unwrap_or(f64::INFINITY);
    // Robust: only the certificate bounds the H2 norm over the whole box (the vertex norms say
    // nothing about the interior), so γ = max(bound, worst vertex norm). Nominal: the single
    // closed loop's H2 norm, computed by the analysis code from its Lyapunov equation, is itself
    // the tightest verified bound; the certificate's bound exceeds it by the solver's inaccuracy.
    let gamma = if worst > bound {
        r.notes.push(Note::AnalysisAboveCertificate {
            method: Method::H2,
            analyzed: worst,
            certificate: bound,
        });
        worst
    } else if run.points.is_nominal() {
        if bound > worst * (1.0 + 1e-9) {
            r.notes.push(Note::NominalH2Norm { norm: worst, bound });
        }
        worst
    } else {
        bound
    };
    r.status = if status == SolveStatus::Solved {
        SynthStatus::Optimal
    } else {
        SynthStatus::Feasible
    };
    if status != SolveStatus::Solved {
        r.notes.push(Note::InexactSolveVerified {
            method: Method::H2,
            status,
        });
    }
    r.gamma = Some(gamma);
    r.message = format!(
        "H2 {}: H2-norm bound {gamma:.6} verified at {} point(s); worst closed-loop H2 norm {worst:.6} at {}",
        if run.points.is_nominal() { "nominal" } else { "robust" },
        verified.points_checked,
        verified.h2_norm_at
    );
    r.k = Some(k);
    r.x = Some(x);
    r.verified = Some(verified);
    r
}

/// A few words on a stabilisability outcome, for notes.
fn describe_outcome(o: &LevelOutcome) -> String {
    match o {
        LevelOutcome::Feasible(_) => "it found the points stabilisable".into(),
        LevelOutcome::Infeasible { .. } => "its certificate failed the check".into(),
        LevelOutcome::Failed(status) => format!("it ended {status:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::examples::scalar_plant;
    use crate::plant::{PlantDirection, UncertainParameter, UncertainPlant};

    /// `h2_scale` against its closed form on `x' = a x + w + b u`, `z = [x; u]`, a in
    /// `[a0 − 0.2, a0 + 0.2]`, with the certificate `X = 1, Y = 0` (b = 0): `L = 2a`, so the floor
    /// is `max 1/(2|a|)` (at the vertex nearest 0) and the cost `C1² X = 1`; at the floor the
    /// bound squared `c·cost` is the exact H2 norm² `1/(2|a|)` of the worst vertex.
    #[test]
    fn h2_scale_has_the_closed_form() {
        for a0 in [-0.5, -2.0] {
            let direction = PlantDirection {
                a: Some(DMatrix::from_element(1, 1, 1.0)),
                ..Default::default()
            };
            let plant = UncertainPlant::new(
                scalar_plant(a0, 0.0),
                vec![UncertainParameter {
                    name: "a".into(),
                    lo: -0.2,
                    hi: 0.2,
                    direction,
                }],
            )
            .unwrap();
            let points = DesignPoints::new(&plant, false);
            let one = DMatrix::from_element(1, 1, 1.0);
            let (floor, cost) = h2_scale(&points, 0.0, &one, &DMatrix::zeros(1, 1)).unwrap();
            let worst = (a0 + 0.2f64).abs();
            assert!((floor - 1.0 / (2.0 * worst)).abs() < 1e-12, "{floor}");
            assert!((cost - 1.0).abs() < 1e-12, "{cost}");
        }
        // No stability certificate (a vertex with a > 0): no scale.
        let plant = UncertainPlant::new(scalar_plant(0.5, 0.0), vec![]).unwrap();
        let one = DMatrix::from_element(1, 1, 1.0);
        assert!(h2_scale(
            &DesignPoints::new(&plant, false),
            0.0,
            &one,
            &DMatrix::zeros(1, 1)
        )
        .is_none());
    }
}
