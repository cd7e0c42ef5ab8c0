//! `--lyapunov vertex`: robust H∞ or H2 state feedback with one Lyapunov matrix per vertex and a
//! common slack (the extended LMIs of `src/synth/extended_lmi.rs`), checked at every vertex.
//!
//! 1. The common-Lyapunov design runs first (the default drivers, the same options): its level is
//!    the one to beat. Its certificate (X, Y) is a vertex-dependent one with `G = P_i = X`,
//!    `Z = Y` for every `ε < ε*`.
//! 2. **Coordinates.** The extended SDPs are posed in coordinates centred at a reference
//!    certificate (`x̃ = X_r^{-1/2} x`, where it is the identity): the common design's, at a
//!    back-off of at least `REFERENCE_BACKOFF` (2e-2) for H∞ (at the default back-off the robust TWIP's
//!    X has cond 7e6 and a pole at −2.6e4, and every extended SDP failed in its coordinates);
//!    without a common certificate (a box beyond quadratic stabilisability), the common design
//!    of the box shrunk by `SHRINK_FACTORS` (×0.8, ×0.6, ×0.4), for scaling only. Its nominal closed loop sets
//!    the time scale `ρ = ‖Ã_cl‖₂` and the bounds `He(G) ⪯ 2·BOUND·I`, `‖Z‖₂ ≤ Z_BOUND·‖Ỹ_r‖₂`
//!    that keep every SDP bounded.
//! 3. **The scalar ε** (one SDP `min level` over `(G, Z, P_i)` on the active vertices per ε; the
//!    LMIs are jointly convex for fixed ε only): `ε*/2` when the common certificate gives it
//!    (that SDP contains the common solution), then `10^k/ρ`, k = −3…1, then a golden-section
//!    search on log ε between the neighbours of the best, to a width of `GOLDEN_WIDTH` (0.25)
//!    decades. The level need not be unimodal in ε: the grid finds the basin, the golden
//!    section refines it.
//!    **Beyond quadratic stabilisability** (no common certificate) the level SDPs may have no
//!    feasible point at a given ε, so the stabilisability margin SDP
//!    ([`stabilizability_margin_program`], decided by the sign of t*, taken as a certificate above
//!    `MARGIN_DECIDES`) runs first at every ε of the grid; at the ε of the largest margin the
//!    active set grows until every vertex's own margin (G, Z fixed) is positive. The level
//!    search then runs at that ε only, in coordinates centred at the certificate scaled by
//!    twice its `h2_scale` floor (H2; its outputs scaled so the level is of order one); if it
//!    finds nothing, the scaled margin certificate itself goes through steps 4 and 6.
//! 4. **Every vertex.** At the best ε, every vertex gets its own small SDP with G and Z fixed
//!    (`min γ_j` over `P_j`, or `min trace Q_j`): those solve to "solved" where the large SDP ends
//!    "almost solved", and give the `P_j` of the certificate. Vertices the SDP did not carry
//!    whose level exceeds the SDP's by more than `rtol` join the active set (the worst first)
//!    and the SDP is solved again, until every vertex passes (the exact active-vertex strategy
//!    of the common design, with the LMI check replaced by this SDP, since a fixed gain needs
//!    its own `P_j`).
//! 5. **The gain** at the back-off: level ≤ (1 + backoff)·best, `He(G) ⪰ 2g₀I` with g₀ half the
//!    best solution's, `min ‖Z‖₂²` (so `‖K‖₂ ≤ ‖Z‖₂/g₀`), checked at every vertex the same way;
//!    if that fails, the best solution's gain.
//! 6. **Certificate.** The extended LMIs are re-assembled at every vertex from the stored data,
//!    the returned K, `G̃`, `P̃_i` and the coordinates, with rounding bounds, congruent to the
//!    original ones (`src/synth/extended_lmi.rs`, `VertexCertificate`); the reported level is
//!    the largest certified vertex level. The gain is analysed at every vertex (`verify_gain`)
//!    like any other.
//! 7. If that level is not below the common design's, the common design is returned (note
//!    `vertex_not_better`): `--lyapunov vertex` never reports a worse level than `common`.

use super::coordinates::Coordinates;
use super::error::SynthError;
use super::extended_lmi::{
    certified_h2_level, certified_hinf_level, epsilon_star, extended_program, h2_scale,
    point_program, point_stabilizability_margin, region_matrix, stabilizability_margin_program,
    Certified, GainStage, H2Scale, VertexCertificate,
};
use super::note::Note;
use super::observer::SynthObserver;
use super::options::{Lyapunov, Method, SynthOptions};
use super::region::{worst_over_points, Region};
use super::result::{
    EpsilonTrial, MarginTrial, MultiObjectiveCheck, SynthResult, SynthStatus, VertexLyapunovCheck,
};
use super::run::Run;
use super::verification::verify_gain;
use super::vertex_set::{ActiveSet, DesignPoints};
use crate::lmi::{AffineMatrix, LmiError, LmiProblem, ScalarVar, SolveStatus, SymmetricVar};
use crate::plant::Plant;
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::time::Instant;

/// The golden-section search stops when the bracket is this narrow in log₁₀ ε.
const GOLDEN_WIDTH: f64 = 0.25;
/// Bound on the slack in the centred coordinates, where the reference certificate has
/// `G = I`: `He(G) ⪯ 2·BOUND·I`.
const BOUND: f64 = 1e3;
/// Bound on Z relative to the reference certificate's: `‖Z‖₂ ≤ Z_BOUND·max(1, ‖Ỹ_r‖₂)`.
const Z_BOUND: f64 = 1e2;
/// Shrink factors of the box whose common design centres the SDPs when the box itself has no
/// common certificate.
const SHRINK_FACTORS: [f64; 3] = [0.8, 0.6, 0.4];
/// The largest active set taken over from a common design that found no certificate.
const MAX_INHERITED_ACTIVE: usize = 32;
/// The smallest stabilisability margin taken as a certificate. The margin SDP's t* ≤ 2, and a
/// margin of 0 is often attainable exactly (on the TWIP, `A G + B2 Z = 0` with a singular
/// symmetric G), so a margin within solver noise of 0 is no certificate (one a little above is
/// kept: the certificate is checked at every vertex in rounding-aware arithmetic anyway).
const MARGIN_DECIDES: f64 = 1e-9;
/// The back-off of the reference certificate (module docs).
const REFERENCE_BACKOFF: f64 = 2e-2;

/// The common design, the vertex-dependent search, the comparison (module docs).
pub fn synthesize_vertex_lyapunov(
    points: DesignPoints,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    let started = Instant::now();
    let common_options = SynthOptions {
        lyapunov: Lyapunov::Common,
        ..options.clone()
    };
    let certificate_of = |r: &SynthResult| match (&r.k, &r.x, r.gamma) {
        (Some(k), Some(x), Some(level))
            if matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible) =>
        {
            // With regions the common design is the multi-objective SDP, whose H∞ part for the
            // norm objective is the same `−γI, −γI` bounded-real form (`Parts::gamma_form`) as
            // the extended LMIs' limit, so its X serves as it is.
            Some((x.clone(), -(k * x), level))
        }
        _ => None,
    };
    // With pole regions the common design is the multi-objective SDP (on z: the second channel
    // is not combined with `--lyapunov vertex`).
    let common_driver = |p: DesignPoints, o: &SynthOptions, obs: &mut dyn SynthObserver| {
        if o.uses_multi_objective() {
            return super::multi_objective::synthesize_multi_objective(p, None, o, obs);
        }
        match o.method {
            Method::Hinf => super::hinf::synthesize_hinf(p, o, obs),
            Method::H2 => super::h2::synthesize_h2(p, o, obs),
        }
    };
    let common = common_driver(points, &common_options, observer)?;
    // One design point: a Lyapunov matrix per vertex is the common one.
    if points.is_nominal() {
        return Ok(common);
    }
    let common_cert = certificate_of(&common);
    // The reference certificate the SDPs are centred at (and whose closed loop sets the scale
    // of ε and the bound on Z): the common design's, or — when its back-off is small, so that
    // its X is nearly singular (the TWIP: cond(X) = 7e6 and a pole at −2.6e4 at the default
    // back-off) — the common design at REFERENCE_BACKOFF. A box beyond quadratic
    // stabilisability has none: the common design of the box shrunk by SHRINK_FACTORS gives
    // the coordinates then (a nearby certificate, used for scaling only, not for ε*).
    let reference_options = SynthOptions {
        backoff: options.backoff.max(REFERENCE_BACKOFF),
        ..common_options.clone()
    };
    let mut reference_is_exact = true;
    let reference = match &common_cert {
        Some(c) if options.method == Method::Hinf && options.backoff < REFERENCE_BACKOFF => {
            let r = common_driver(points, &reference_options, observer)?;
            certificate_of(&r).or_else(|| Some(c.clone()))
        }
        Some(c) => Some(c.clone()),
        None => {
            reference_is_exact = false;
            let mut found = None;
            for f in SHRINK_FACTORS {
                let shrunk = points.uncertain_plant().scaled_box(f);
                let p = DesignPoints::new(&shrunk, false).with_deadline(points.check_deadline());
                let r = common_driver(p, &reference_options, observer)?;
                found = certificate_of(&r);
                if found.is_some() || points.expired() {
                    break;
                }
            }
            found
        }
    };
    let centre = reference.as_ref().map(|(x, _, _)| x.clone());
    let mut run = Run::new(points, options, observer);
    // The common design's active vertices, unless it ended without a certificate on a large
    // set (its stabilisability tests may carry every vertex): then the two opposite corners.
    let carried = &common.stats.active_vertices;
    if common_cert.is_some() || carried.len() <= MAX_INHERITED_ACTIVE {
        run.active = ActiveSet::from_indices(&run.points, carried);
    }
    if let Some(c) = centre.as_ref().and_then(Coordinates::centered_at) {
        run.coords = c;
    }
    let mut search = Search::new(options);
    let common_level = common_cert.as_ref().map(|c| c.2);
    let eps_star = reference
        .as_ref()
        .filter(|_| reference_is_exact)
        .and_then(|(x, y, level)| {
            let plants = run.active_plants();
            let refs: Vec<&Plant> = plants.iter().collect();
            let (xt, yt) = (
                &run.coords.t * x * run.coords.t.transpose(),
                y * run.coords.t.transpose(),
            );
            let sdp_level = match options.method {
                Method::Hinf => *level,
                Method::H2 => level * level,
            };
            epsilon_star(
                &refs,
                options.method,
                (&xt, &yt),
                sdp_level,
                options.decay_rate,
                &options.regions,
            )
        });
    // The time scale of the closed loop in the SDP's coordinates: ε is searched around 1/ρ.
    let nominal_t = run.coords.plant(&run.points.uncertain_plant().nominal);
    let a_cl = match &reference {
        Some((x, y, _)) => {
            let k = -(y * x.clone().try_inverse().unwrap_or_else(|| x.clone()));
            &nominal_t.a - &nominal_t.b2 * (k * &run.coords.t_inv)
        }
        None => nominal_t.a.clone(),
    };
    let rho = a_cl.singular_values().max().max(1e-12);
    search.rho = rho;
    search.z_max = Z_BOUND
        * reference
            .as_ref()
            .map_or(1.0, |(_, y, _)| {
                (y * run.coords.t.transpose()).singular_values().max()
            })
            .max(1.0);
    let mut grid: Vec<f64> = (-3..=1).map(|k| 10f64.powi(k) / rho).collect();
    if let Some(s) = eps_star.filter(|s| s.is_finite() && *s > 0.0) {
        grid.insert(0, 0.5 * s);
    }
    // Beyond quadratic stabilisability the min-level SDPs may have no feasible point at a given
    // ε: the margin SDPs find an ε with a certificate first (a decided question at every ε),
    // and the level search then starts at that ε, in coordinates centred at its slack.
    let mut margin_certificate: Option<(f64, Solved)> = None;
    if common_cert.is_none() {
        match search.stabilizing(&mut run, &grid)? {
            Some(found) => {
                let start = search.start_at(&mut run, &found, options.decay_rate);
                grid = vec![start.0];
                margin_certificate = Some(start);
            }
            None => grid.clear(),
        }
    }
    let eps0 = grid.first().copied().unwrap_or(f64::NAN);
    let best_eps = search.epsilon(&mut run, &grid)?;
    let mut outcome = match best_eps {
        Some(eps) => search.certify(&mut run, eps)?,
        None => None,
    };
    // Near the edge of stabilisability the level SDP can fail where the margin SDP decided: the
    // margin certificate itself (scaled as above) is then checked at every vertex and, if it
    // holds, returned as it is (its level is not minimised, but it is certified).
    if outcome.is_none() && !run.points.expired() {
        if let Some((eps, sol)) = &margin_certificate {
            outcome = search.certify_fixed(&mut run, *eps, sol)?;
        }
    }
    let common_status = common.status;
    let check =
        |search: &Search, level_best: Option<f64>, eps: Option<f64>, covered| VertexLyapunovCheck {
            common_status,
            common_level,
            epsilon_star: eps_star,
            epsilon: eps,
            search: search.trials.clone(),
            margin_search: search.margins.clone(),
            vertex_level_best: level_best,
            points_certified: points.len(),
            parameters_covered: covered,
        };
    let vertex_better = match (&outcome, common_level) {
        (Some(o), Some(c)) => o.level <= c,
        (Some(_), None) => true,
        (None, _) => false,
    };
    if !vertex_better {
        let mut r = common;
        let stats = std::mem::take(&mut run.stats);
        merge_stats(&mut r, stats);
        if let Some(c) = common_level {
            r.notes.push(Note::VertexNotBetter {
                common: c,
                vertex: outcome.as_ref().map(|o| o.level),
            });
        } else if !matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible) {
            let tried = if search.trials.is_empty() {
                let best = search
                    .margins
                    .iter()
                    .filter_map(|m| m.margin)
                    .fold(f64::NEG_INFINITY, f64::max);
                format!(
                    "no stabilisability margin SDP gave a certificate at every vertex ({} SDPs, best margin on the active vertices {:.3e})",
                    search.margins.len(),
                    best
                )
            } else {
                format!(
                    "no certificate either (ε from {:.3e}, {} level SDPs)",
                    eps0,
                    search.trials.len()
                )
            };
            r.message = format!(
                "{} The vertex-dependent search found {tried}; the search over ε is not convex, so this is no proof that none exists.",
                r.message
            );
        }
        r.vertex_lyapunov = Some(check(
            &search,
            outcome.as_ref().map(|o| o.best),
            best_eps,
            "time_varying",
        ));
        r.stats.total_seconds = started.elapsed().as_secs_f64();
        return Ok(r);
    }
    let o = outcome.expect("vertex_better implies an outcome");
    let verified = match verify_gain(&run.points, &o.k, o.residual, &o.g_sym) {
        Ok(v) => v,
        Err(e) => {
            let mut r = super::hinf::failure(&run, format!("verification failed: {e}"));
            r.vertex_lyapunov = Some(check(&search, Some(o.best), Some(o.eps), "constant"));
            return Ok(super::run::with_run_facts(r, run, started));
        }
    };
    let mut r = super::empty_result(options, &run.points, SynthStatus::Feasible, String::new());
    let norm = match options.method {
        Method::Hinf => verified.hinf_norm,
        Method::H2 => verified.h2_norm,
    };
    if !verified.all_stable || norm.is_none_or(|v| v > o.level) {
        r.status = SynthStatus::NumericalFailure;
        r.message = format!(
            "the vertex-dependent certificate claims level {:.6e}, but the analysis finds max Re(eig) = {:e} and norm {:?} at the vertices: not reported",
            o.level, verified.max_real_eig, norm
        );
        r.verified = Some(verified);
        r.vertex_lyapunov = Some(check(&search, Some(o.best), Some(o.eps), "constant"));
        return Ok(super::run::with_run_facts(r, run, started));
    }
    // Every point's closed-loop poles in every region, checked independently of the LMIs.
    let region_worst = worst_over_points(&run.points, &o.k, &options.regions);
    if !options.regions.is_empty() {
        r.multi_objective = Some(MultiObjectiveCheck {
            objective: options.objective,
            regions: options.regions.clone(),
            hinf_bound: (options.method == Method::Hinf).then_some(o.level),
            hinf_bound_best: (options.method == Method::Hinf).then_some(o.best),
            h2_bound: (options.method == Method::H2).then_some(o.level),
            h2_bound_best: (options.method == Method::H2).then_some(o.best),
            hinf_norm_worst: verified.hinf_norm,
            h2_norm_worst: verified.h2_norm,
            per_point_h2_norm: Vec::new(),
            region_excess: region_worst.as_ref().map(|w| w.0),
            region_worst_pole: region_worst.as_ref().map(|w| [w.1.re, w.1.im]),
            region_worst_at: region_worst.as_ref().map(|w| w.2.clone()),
        });
    }
    if let Some((e, pole, at)) = region_worst.filter(|w| w.0 >= 0.0) {
        r.status = SynthStatus::NumericalFailure;
        r.message = format!(
            "verification failed: the closed-loop pole {pole:.6} at {at} lies outside the region (excess {e:.3e}) although the vertex-dependent certificate claims it inside: not reported"
        );
        r.verified = Some(verified);
        r.vertex_lyapunov = Some(check(&search, Some(o.best), Some(o.eps), "constant"));
        return Ok(super::run::with_run_facts(r, run, started));
    }
    r.lyapunov = Lyapunov::Vertex;
    r.gamma = Some(o.level);
    r.gamma_best = Some(o.best);
    r.gamma_certificate = Some(o.level);
    r.backoff = Some(o.backoff);
    r.k = Some(o.k.clone());
    r.verified = Some(verified);
    r.message = format!(
        "vertex-dependent Lyapunov certificate at ε = {:.3e} (SDP coordinates), checked at all {} vertices; common-Lyapunov level {}",
        o.eps,
        run.points.len(),
        common_level.map_or("none".to_string(), |c| format!("{c:.6e}"))
    );
    r.notes.push(Note::ConstantParametersOnly {
        points: run.points.len(),
    });
    r.vertex_lyapunov = Some(check(&search, Some(o.best), Some(o.eps), "constant"));
    let mut r = super::run::with_run_facts(r, run, started);
    merge_stats(&mut r, common.stats);
    Ok(r)
}

/// Adds one part's solver statistics (the vertex search's, or the common design's) to the
/// returned result's.
fn merge_stats(r: &mut SynthResult, s: super::result::SolverStats) {
    r.stats.sdp_solves += s.sdp_solves;
    r.stats.iterations += s.iterations;
    r.stats.solve_seconds += s.solve_seconds;
    r.stats.deadline_hits += s.deadline_hits;
    r.stats.bisection_steps += s.bisection_steps;
    for (k, v) in s.statuses {
        *r.stats.statuses.entry(k).or_default() += v;
    }
}

/// One small SDP per design point, in parallel (in the run's coordinates), with the statistics
/// recorded and one observer line for the lot. `build` poses a point's SDP and names its `P`
/// and scalar; the value is `(scalar, sym(P))`, `None` where the SDP has no solution. Past the
/// deadline no SDP runs and the point counts as failed.
fn each_point(
    run: &mut Run,
    label: &str,
    build: impl Fn(&Plant) -> Result<(LmiProblem, SymmetricVar, ScalarVar), LmiError> + Sync,
) -> Result<Vec<PointLevel>, SynthError> {
    let t0 = Instant::now();
    let (coords, points, settings) = (&run.coords, &run.points, &run.solver);
    let solved: Vec<(u64, Result<PointSolve, SynthError>)> = (0..points.len())
        .into_par_iter()
        .map(|i| {
            if points.expired() {
                return (i, Ok((None, SolveStatus::TimeLimit, 0, 0.0)));
            }
            let solve = || -> Result<PointSolve, SynthError> {
                let (prob, p, scalar) = build(&coords.plant(&points.plant(i)))?;
                let sol = prob.solve(settings).map_err(SynthError::Solve)?;
                let value = sol.status.has_solution().then(|| {
                    let m = sol.value(&p);
                    (sol.scalar(&scalar), (&m + m.transpose()) * 0.5)
                });
                Ok((value, sol.status, sol.iterations, sol.solve_time))
            };
            (i, solve())
        })
        .collect();
    let mut out = Vec::with_capacity(solved.len());
    let (mut iterations_total, mut worst) = (0u32, SolveStatus::Solved);
    for (i, r) in solved {
        let (value, status, iterations, seconds) = r?;
        run.stats.record(status, iterations, seconds);
        iterations_total += iterations;
        if !status.has_solution() || (status != SolveStatus::Solved && worst == SolveStatus::Solved)
        {
            worst = status;
        }
        out.push((i, value));
    }
    run.observer.after_solve(
        &format!(
            "{label} of all {} vertices (fixed G, Z; one SDP each, worst status shown)",
            out.len()
        ),
        worst,
        iterations_total,
        t0.elapsed().as_secs_f64(),
    );
    Ok(out)
}

/// One point SDP's outcome: `(scalar, sym(P))` when it has a solution, status, iterations,
/// seconds.
type PointSolve = (Option<(f64, DMatrix<f64>)>, SolveStatus, u32, f64);

/// One point's fixed-(G, Z) check: its index and, when its SDP has a solution, the level
/// variable (or the margin t) and `P̃_i`.
type PointLevel = (u64, Option<(f64, DMatrix<f64>)>);

/// A solution of the extended SDP in the SDP's coordinates.
struct Solved {
    g: DMatrix<f64>,
    z: DMatrix<f64>,
    /// The SDP's level variable (γ, or μ ≥ ‖T‖₂²).
    level: f64,
}

/// A gain with its certificate checked at every point: the largest certified level, the worst
/// rounding-aware LMI eigenvalue bound, and `sym(G)` in the original coordinates.
#[derive(Clone)]
struct CertifiedGain {
    level: f64,
    residual: f64,
    k: DMatrix<f64>,
    g_sym: DMatrix<f64>,
}

/// A vertex-dependent stability certificate found by the margin SDPs, in the SDP's coordinates:
/// ε, the slack, `Z`, and every point's `P_i` (indexed by point; all present).
struct Stabilizing {
    eps: f64,
    g: DMatrix<f64>,
    z: DMatrix<f64>,
    p: Vec<Option<DMatrix<f64>>>,
}

/// The certified outcome in the original coordinates.
struct Outcome {
    k: DMatrix<f64>,
    g_sym: DMatrix<f64>,
    residual: f64,
    eps: f64,
    /// The returned gain's certified level (γ or H2 bound).
    level: f64,
    /// The best solution's certified level, before the back-off.
    best: f64,
    backoff: f64,
}

struct Search {
    method: Method,
    decay: f64,
    margin: f64,
    rtol: f64,
    backoff: f64,
    z_max: f64,
    rho: f64,
    trials: Vec<EpsilonTrial>,
    margins: Vec<MarginTrial>,
    regions: Vec<Region>,
}

impl Search {
    fn new(options: &SynthOptions) -> Self {
        Search {
            method: options.method,
            decay: options.decay_rate,
            margin: options.margin,
            rtol: options.rtol,
            backoff: options.backoff,
            z_max: BOUND,
            rho: 1.0,
            trials: Vec::new(),
            margins: Vec::new(),
            regions: options.regions.clone(),
        }
    }

    /// The strictness margin at ε: the option's margin relative to the closed loop's scale ρ
    /// (the He(M) blocks are of size ρ in the centred coordinates, and a solve is accurate
    /// relative to its data), but below the slack block's own size `2ε` (G ≈ I there), which a
    /// larger margin would force up.
    fn margin(&self, eps: f64) -> f64 {
        (self.margin * self.rho.max(1.0)).min(1e-3 * eps)
    }

    /// The natural level (γ, or the H2 bound √μ) of the SDP's level variable.
    fn natural(&self, level: f64, output_scale: f64) -> f64 {
        match self.method {
            Method::Hinf => level,
            // The SDP's outputs are scaled by σ = `Run::output_scale`: its μ is σ²‖T‖₂².
            Method::H2 => level.max(0.0).sqrt() / output_scale,
        }
    }

    /// One extended SDP on the active points at `eps` (or its gain stage).
    fn solve(
        &self,
        run: &mut Run,
        eps: f64,
        stage: Option<GainStage>,
    ) -> Result<Option<Solved>, SynthError> {
        let plants = run.posed_active_plants();
        let refs: Vec<&Plant> = plants.iter().collect();
        let prog = extended_program(
            &refs,
            self.method,
            eps,
            self.decay,
            self.margin(eps),
            (BOUND, self.z_max),
            stage,
            &self.regions,
        )?;
        let label = match stage {
            None => format!("vertex-dependent, eps = {eps:.3e}"),
            Some(_) => format!("vertex-dependent back-off: min ||Z||, eps = {eps:.3e}"),
        };
        let sol = run.solve(&label, &prog.problem)?;
        if !sol.status.has_solution() {
            return Ok(None);
        }
        Ok(Some(Solved {
            g: sol.value(&prog.g),
            z: sol.value(&prog.z),
            level: sol.scalar(&prog.level),
        }))
    }

    /// Step 2 of the module docs: the ε of the smallest level on the active points.
    fn epsilon(&mut self, run: &mut Run, grid: &[f64]) -> Result<Option<f64>, SynthError> {
        let mut best: Option<(f64, f64)> = None;
        for &eps in grid {
            if run.points.expired() || run.observer.cancelled() {
                break;
            }
            let level = self.trial(run, eps)?;
            if let Some(l) = level {
                if best.is_none_or(|(_, b)| l < b) {
                    best = Some((eps, l));
                }
            }
        }
        let Some((e_best, _)) = best else {
            return Ok(None);
        };
        // Golden section on log ε between the neighbours of the best grid point.
        let step = 1.0f64;
        let (mut lo, mut hi) = (e_best.log10() - step, e_best.log10() + step);
        let phi = (5f64.sqrt() - 1.0) / 2.0;
        let value = |s: &mut Self, run: &mut Run, x: f64| -> Result<f64, SynthError> {
            Ok(s.trial(run, 10f64.powf(x))?.unwrap_or(f64::INFINITY))
        };
        let mut x1 = hi - phi * (hi - lo);
        let mut x2 = lo + phi * (hi - lo);
        let mut f1 = value(self, run, x1)?;
        let mut f2 = value(self, run, x2)?;
        while hi - lo > GOLDEN_WIDTH && !run.points.expired() && !run.observer.cancelled() {
            if f1 <= f2 {
                hi = x2;
                x2 = x1;
                f2 = f1;
                x1 = hi - phi * (hi - lo);
                f1 = value(self, run, x1)?;
            } else {
                lo = x1;
                x1 = x2;
                f1 = f2;
                x2 = lo + phi * (hi - lo);
                f2 = value(self, run, x2)?;
            }
        }
        Ok(self
            .trials
            .iter()
            .filter_map(|t| t.level.map(|l| (t.epsilon, l)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(e, _)| e))
    }

    fn trial(&mut self, run: &mut Run, eps: f64) -> Result<Option<f64>, SynthError> {
        let level = self
            .solve(run, eps, None)?
            .map(|s| self.natural(s.level, run.output_scale));
        self.trials.push(EpsilonTrial {
            epsilon: eps,
            level,
        });
        Ok(level)
    }

    /// Levels of every point with `(G, Z)` fixed (one small SDP each, in parallel; also for the
    /// points the main SDP carried, whose own `P_i` come from a larger, less accurate solve):
    /// `(index, level variable, P_j)`; `None` where the SDP has no solution.
    fn point_levels(
        &self,
        run: &mut Run,
        eps: f64,
        s: &Solved,
    ) -> Result<Vec<PointLevel>, SynthError> {
        let sigma = run.output_scale;
        each_point(run, "vertex-dependent check", |plant| {
            point_program(
                &plant.with_scaled_outputs(sigma),
                self.method,
                (&s.g, &s.z),
                eps,
                self.decay,
                self.margin(eps),
                &self.regions,
            )
        })
    }

    /// Every point's stabilisability margin with `(G, Z)` fixed
    /// ([`point_stabilizability_margin`], one small SDP each, in parallel).
    fn point_margins(
        &self,
        run: &mut Run,
        eps: f64,
        (g, z): (&DMatrix<f64>, &DMatrix<f64>),
    ) -> Result<Vec<PointLevel>, SynthError> {
        each_point(run, "vertex-dependent margin check", |plant| {
            point_stabilizability_margin(plant, self.method, (g, z), eps, self.decay, &self.regions)
        })
    }

    /// A box beyond quadratic stabilisability (no common certificate): the ε of `grid` whose
    /// margin SDP ([`stabilizability_margin_program`]) has the largest `t* > 0` on the active
    /// points, with the active set grown until every point's own margin (`(G, Z)` fixed) is
    /// above `MARGIN_DECIDES`. Returns the certificate (ε, G, Z and every `P_i`, in the SDP's
    /// coordinates), or `None` when no ε of the grid gives one at every point.
    fn stabilizing(
        &mut self,
        run: &mut Run,
        grid: &[f64],
    ) -> Result<Option<Stabilizing>, SynthError> {
        // (ε, t*, G, Z, active points when solved), best margin first.
        #[allow(clippy::type_complexity)]
        let mut tried: Vec<(f64, f64, DMatrix<f64>, DMatrix<f64>, usize)> = Vec::new();
        for &eps in grid {
            if run.points.expired() || run.observer.cancelled() {
                break;
            }
            if let Some((t, g, z)) = self.margin_on_active(run, eps)? {
                tried.push((eps, t, g, z, run.active.len()));
            }
        }
        tried.sort_by(|a, b| b.1.total_cmp(&a.1));
        for (eps, t, g, z, active) in tried {
            if t <= MARGIN_DECIDES {
                break;
            }
            // The grid's solution stands while the active set is the one it was solved on.
            let mut current = (run.active.len() == active).then_some((t, g, z));
            loop {
                if run.points.expired() || run.observer.cancelled() {
                    return Ok(None);
                }
                let solved = match current.take() {
                    Some(s) => Some(s),
                    None => self.margin_on_active(run, eps)?,
                };
                let Some((t, g, z)) = solved else {
                    break;
                };
                if t <= MARGIN_DECIDES {
                    break;
                }
                let margins = self.point_margins(run, eps, (&g, &z))?;
                let violated: Vec<(u64, f64)> = margins
                    .iter()
                    .filter_map(|(i, m)| match m {
                        Some((m, _)) if *m > MARGIN_DECIDES => None,
                        // The most negative margin is the worst violation.
                        Some((m, _)) => Some((*i, -m)),
                        None => Some((*i, f64::INFINITY)),
                    })
                    .collect();
                if violated.is_empty() {
                    let p = margins
                        .into_iter()
                        .map(|(_, m)| m.map(|(_, p)| p))
                        .collect();
                    return Ok(Some(Stabilizing { eps, g, z, p }));
                }
                if !run.grow(&violated) {
                    break;
                }
            }
        }
        Ok(None)
    }

    /// The coordinates and scales of the level search from a margin certificate (module docs,
    /// step 3): H2 needs `c·(P_i, G, Z)` with `c` above `h2_scale`'s floor at every point (the
    /// B1 terms); twice the largest floor centres the level SDP (coordinates
    /// `x̃ = (c Ĝ)^{-1/2} x`, `Ĝ = sym(G)`), and the outputs are scaled so that the level it
    /// starts from, about `c·cost`, is of order one. H∞ holds at any scale (c = 1). Sets
    /// `run.coords`, `run.output_scale` and `z_max`; returns ε and the scaled certificate in the new
    /// coordinates.
    fn start_at(&mut self, run: &mut Run, found: &Stabilizing, decay_rate: f64) -> (f64, Solved) {
        let mut c = 1.0;
        if self.method == Method::H2 {
            let coords = &run.coords;
            let scales: Option<Vec<H2Scale>> = (0..run.points.len())
                .into_par_iter()
                .map(|i| {
                    let p = found.p[i as usize].as_ref()?;
                    let plant = coords.plant(&run.points.plant(i));
                    h2_scale(&plant, (&found.g, &found.z, p), found.eps, decay_rate)
                })
                .collect();
            if let Some(s) = scales {
                let floor = s.iter().map(|v| v.floor).fold(1e-12, f64::max);
                let cost = s.iter().map(|v| v.cost).fold(0.0, f64::max);
                c = 2.0 * floor;
                if c * cost > 0.0 {
                    run.output_scale = 1.0 / (c * cost).sqrt();
                }
            }
        }
        let g_orig = &run.coords.t_inv * &found.g * run.coords.t_inv.transpose() * c;
        let z_orig = &found.z * run.coords.t_inv.transpose() * c;
        if let Some(coords) = Coordinates::centered_at(&((&g_orig + g_orig.transpose()) * 0.5)) {
            run.coords = coords;
        }
        let z = &z_orig * run.coords.t.transpose();
        self.z_max = Z_BOUND * z.singular_values().max().max(1.0);
        let g = &run.coords.t * &g_orig * run.coords.t.transpose();
        (
            found.eps,
            Solved {
                g,
                z,
                level: f64::NAN,
            },
        )
    }

    /// The margin SDP at `eps` on the active points: `(t*, G, Z)` when it has a solution.
    #[allow(clippy::type_complexity)]
    fn margin_on_active(
        &mut self,
        run: &mut Run,
        eps: f64,
    ) -> Result<Option<(f64, DMatrix<f64>, DMatrix<f64>)>, SynthError> {
        let plants = run.active_plants();
        let refs: Vec<&Plant> = plants.iter().collect();
        let prog = stabilizability_margin_program(
            &refs,
            self.method,
            eps,
            self.decay,
            (BOUND, self.z_max),
            &self.regions,
        )?;
        let sol = run.solve(
            &format!("vertex-dependent stabilisability margin, eps = {eps:.3e}"),
            &prog.problem,
        )?;
        let found = sol
            .status
            .has_solution()
            .then(|| (sol.scalar(&prog.t), sol.value(&prog.g), sol.value(&prog.z)));
        self.margins.push(MarginTrial {
            epsilon: eps,
            margin: found.as_ref().map(|f| f.0),
        });
        Ok(found)
    }

    /// Steps 3–5 of the module docs at `eps`: `None` when no certificate holds at every vertex.
    fn certify(&mut self, run: &mut Run, eps: f64) -> Result<Option<Outcome>, SynthError> {
        let Some((best_sol, best_p)) = self.carried(run, eps, None)? else {
            return Ok(None);
        };
        let Some(best) = self.certified(run, eps, &best_sol, &best_p) else {
            return Ok(None);
        };
        let mut chosen = (best.clone(), 0.0);
        if self.backoff > 0.0 && !run.points.expired() {
            let he_g = &best_sol.g + best_sol.g.transpose();
            let floor = 0.25 * he_g.symmetric_eigen().eigenvalues.min();
            let f = 1.0 + self.backoff;
            let cap = match self.method {
                Method::Hinf => best_sol.level * f,
                Method::H2 => best_sol.level * f * f,
            };
            if floor > 0.0 {
                let stage = GainStage {
                    level_cap: cap,
                    g_floor: floor,
                };
                if let Some((sol, p)) = self.carried(run, eps, Some(stage))? {
                    if let Some(c) = self.certified(run, eps, &sol, &p) {
                        if c.level <= best.level * (1.0 + self.backoff) * (1.0 + self.rtol) {
                            chosen = (c, self.backoff);
                        }
                    }
                }
            }
        }
        let (c, backoff) = chosen;
        Ok(Some(Outcome {
            k: c.k,
            g_sym: c.g_sym,
            residual: c.residual,
            eps,
            level: c.level,
            best: best.level,
            backoff,
        }))
    }

    /// A fixed `(G, Z)` (the margin certificate) checked at every point, without a level SDP or
    /// a back-off: `None` unless it holds at all of them.
    fn certify_fixed(
        &mut self,
        run: &mut Run,
        eps: f64,
        sol: &Solved,
    ) -> Result<Option<Outcome>, SynthError> {
        let levels = self.point_levels(run, eps, sol)?;
        let p: Vec<Option<DMatrix<f64>>> =
            levels.into_iter().map(|(_, v)| v.map(|v| v.1)).collect();
        Ok(self.certified(run, eps, sol, &p).map(|c| Outcome {
            k: c.k,
            g_sym: c.g_sym,
            residual: c.residual,
            eps,
            level: c.level,
            best: c.level,
            backoff: 0.0,
        }))
    }

    /// Solves at `eps` on the active points, grows the active set until every other vertex
    /// passes its fixed-(G, Z) check; the solution and every point's `P_i` (indexed by point).
    #[allow(clippy::type_complexity)]
    fn carried(
        &mut self,
        run: &mut Run,
        eps: f64,
        stage: Option<GainStage>,
    ) -> Result<Option<(Solved, Vec<Option<DMatrix<f64>>>)>, SynthError> {
        loop {
            let Some(sol) = self.solve(run, eps, stage)? else {
                return Ok(None);
            };
            let target = match stage {
                None => sol.level,
                Some(s) => s.level_cap,
            };
            let levels = self.point_levels(run, eps, &sol)?;
            let tol = match self.method {
                Method::Hinf => 1.0 + self.rtol,
                Method::H2 => (1.0 + self.rtol) * (1.0 + self.rtol),
            };
            let violated: Vec<(u64, f64)> = levels
                .iter()
                .filter(|(i, _)| !run.active.contains(*i))
                .filter_map(|(i, v)| match v {
                    Some((l, _)) if *l <= target * tol => None,
                    Some((l, _)) => Some((*i, *l)),
                    None => Some((*i, f64::INFINITY)),
                })
                .collect();
            if violated.is_empty() {
                let mut p: Vec<Option<DMatrix<f64>>> = vec![None; run.points.len() as usize];
                for (i, v) in levels {
                    p[i as usize] = v.map(|(_, m)| m);
                }
                return Ok(Some((sol, p)));
            }
            if run.points.expired() || !run.grow(&violated) {
                return Ok(None);
            }
        }
    }

    /// The certificate in the original coordinates, checked at every point: `(level, K,
    /// sym(G))` with the largest certified vertex level (γ, or the H2 bound).
    fn certified(
        &self,
        run: &Run,
        eps: f64,
        sol: &Solved,
        p: &[Option<DMatrix<f64>>],
    ) -> Option<CertifiedGain> {
        let t_inv = &run.coords.t_inv;
        let g = t_inv * &sol.g * t_inv.transpose();
        let z = &sol.z * t_inv.transpose();
        let k = -(z * g.clone().try_inverse()?);
        if !k.iter().all(|v| v.is_finite()) {
            return None;
        }
        let cert = VertexCertificate {
            k: k.clone(),
            g: sol.g.clone(),
            t: run.coords.t.clone(),
            t_inv: t_inv.clone(),
            eps,
        };
        let points = &run.points;
        let levels: Option<Vec<Certified>> = (0..points.len())
            .into_par_iter()
            .map(|i| {
                let pt = p[i as usize].as_ref()?;
                let plant = points.plant(i);
                match self.method {
                    Method::Hinf => certified_hinf_level(&plant, &cert, pt, self.decay),
                    Method::H2 => {
                        certified_h2_level(&plant, &cert, pt, self.decay).map(|c| Certified {
                            level: c.level.sqrt(),
                            ..c
                        })
                    }
                }
            })
            .collect();
        let levels = levels?;
        // The regions' extended LMIs with the same P̃_i, in the SDP's coordinates (the poles are
        // invariant; plain floating point: the pole test at every point follows in the caller).
        if !self.regions.is_empty() {
            let (ge, ze) = (
                AffineMatrix::constant(&sol.g),
                AffineMatrix::constant(&sol.z),
            );
            let coords = &run.coords;
            let holds = (0..points.len()).into_par_iter().all(|i| {
                let Some(pt) = p[i as usize].as_ref() else {
                    return false;
                };
                let plant = coords.plant(&points.plant(i));
                let pe = AffineMatrix::constant(pt);
                self.regions.iter().all(|region| {
                    region_matrix(&plant, region, (&ge, &ze, &pe), eps, 0.0).is_ok_and(|m| {
                        let m = m.constant_part();
                        ((&m + m.transpose()) * 0.5)
                            .symmetric_eigen()
                            .eigenvalues
                            .max()
                            < 0.0
                    })
                })
            });
            if !holds {
                return None;
            }
        }
        Some(CertifiedGain {
            level: levels.iter().map(|c| c.level).fold(0.0, f64::max),
            residual: levels
                .iter()
                .map(|c| c.residual)
                .fold(f64::NEG_INFINITY, f64::max),
            k,
            g_sym: (&g + g.transpose()) * 0.5,
        })
    }
}

#[cfg(test)]
mod tests {
    use crate::analysis::{analyze_worst_case, WorstCaseOptions};
    use crate::plant::{Plant, PlantDirection, UncertainParameter, UncertainPlant};
    use crate::synth::{synthesize, Lyapunov, Method, Note, Silent, SynthOptions, SynthStatus};
    use nalgebra::DMatrix;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// A seeded random 3-state, 1-input plant with two parameters that move A and B2 by a
    /// fifth of their size: a box where one Lyapunov matrix for all vertices is conservative.
    fn random_box(seed: u64) -> UncertainPlant {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let n = 3;
        let mut m = |r: usize, c: usize, s: f64| {
            DMatrix::from_fn(r, c, |_, _| s * rng.gen_range(-1.0..1.0))
        };
        let a = m(n, n, 1.5);
        let b2 = m(n, 1, 1.0);
        let b1 = m(n, 1, 1.0);
        let da = m(n, n, 0.4);
        let db = m(n, 1, 0.2);
        let mut c1 = DMatrix::zeros(n + 1, n);
        for i in 0..n {
            c1[(i, i)] = 1.0;
        }
        let mut d12 = DMatrix::zeros(n + 1, 1);
        d12[(n, 0)] = 1.0;
        let nominal = Plant::new(a, b1, b2, c1, None, d12).unwrap();
        let parameter = |name: &str, direction| UncertainParameter {
            name: name.into(),
            lo: -1.0,
            hi: 1.0,
            direction,
        };
        let params = vec![
            parameter(
                "p",
                PlantDirection {
                    a: Some(da),
                    ..Default::default()
                },
            ),
            parameter(
                "q",
                PlantDirection {
                    b2: Some(db),
                    ..Default::default()
                },
            ),
        ];
        UncertainPlant::new(nominal, params).unwrap()
    }

    /// The worst case over the whole box found from K alone by the analysis code
    /// (`src/analysis/worst_case.rs`: a multi-start search in δ) is stable and, for H∞, has no
    /// norm above the design's γ.
    fn not_contradicted(plant: &UncertainPlant, r: &crate::synth::SynthResult, label: &str) {
        let level = r.gamma.unwrap();
        let wc = analyze_worst_case(
            plant,
            r.k.as_ref().unwrap(),
            &WorstCaseOptions {
                tolerance: 1e-4,
                ..WorstCaseOptions::default()
            },
        )
        .unwrap();
        assert!(wc.spectral_abscissa.lower < 0.0, "{label}");
        if r.method == Method::Hinf {
            let lower = wc.hinf_norm.unwrap().lower.value().unwrap();
            assert!(lower <= level, "{label}: worst norm {lower} > γ {level}");
        }
    }

    /// On seeded random boxes, H∞ and H2: the vertex-dependent level is never above the common
    /// design's (the second method, run by the same call), the returned gain's norms at every
    /// vertex stay below it, and the worst case over the whole box found from K alone by the
    /// analysis code (`src/analysis/worst_case.rs`: a multi-start search in δ and its own
    /// vertex-dependent analysis LMI) contradicts neither the level nor stability.
    #[test]
    fn never_worse_than_common_and_not_contradicted() {
        let mut improved = 0;
        for seed in [3, 4, 7, 13] {
            let plant = random_box(seed);
            for method in [Method::Hinf, Method::H2] {
                let options = SynthOptions {
                    method,
                    lyapunov: Lyapunov::Vertex,
                    ..SynthOptions::default()
                };
                let r = synthesize(&plant, &options, &mut Silent).unwrap();
                assert!(
                    matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible),
                    "seed {seed} {method:?}: {}",
                    r.message
                );
                let v = r.vertex_lyapunov.as_ref().unwrap();
                let (level, common) = (r.gamma.unwrap(), v.common_level.unwrap());
                assert!(
                    level <= common,
                    "seed {seed} {method:?}: {level} > {common}"
                );
                let verified = r.verified.as_ref().unwrap();
                let norm = match method {
                    Method::Hinf => verified.hinf_norm,
                    Method::H2 => verified.h2_norm,
                }
                .unwrap();
                assert!(verified.all_stable && norm <= level);
                if r.lyapunov == Lyapunov::Vertex {
                    assert!(r
                        .notes
                        .iter()
                        .any(|n| matches!(n, Note::ConstantParametersOnly { points: 4 })));
                    assert_eq!(v.parameters_covered, "constant");
                    if level < common * (1.0 - 1e-3) {
                        improved += 1;
                    }
                    not_contradicted(&plant, &r, &format!("seed {seed} {method:?}"));
                } else {
                    assert!(r
                        .notes
                        .iter()
                        .any(|n| matches!(n, Note::VertexNotBetter { .. })));
                }
            }
        }
        assert!(
            improved >= 5,
            "the vertex-dependent design improved only {improved} designs"
        );
    }

    /// Pole regions with the vertex-dependent design on seeded random boxes, H∞ and H2, each
    /// region alone and an intersection: the level is never above the common (multi-objective)
    /// design's with the same regions, and every vertex's closed-loop poles, computed here by
    /// nalgebra's eigenvalue routine (not the LMIs nor the analysis code), lie in every region.
    #[test]
    fn regions_hold_at_every_vertex_and_the_level_is_never_worse() {
        use crate::synth::Region;
        let sets: [&[&str]; 3] = [&["disk:-4,3.5"], &["sector:50"], &["re<-0.4", "sector:60"]];
        let (mut improved, mut with_epsilon_star) = (0, 0);
        for seed in [3, 4, 7] {
            let plant = random_box(seed);
            for method in [Method::Hinf, Method::H2] {
                for set in sets {
                    let regions: Vec<Region> =
                        set.iter().map(|s| Region::parse(s).unwrap()).collect();
                    let label = format!("seed {seed} {method:?} {set:?}");
                    let options = |lyapunov| SynthOptions {
                        method,
                        lyapunov,
                        regions: regions.clone(),
                        ..SynthOptions::default()
                    };
                    let common =
                        synthesize(&plant, &options(Lyapunov::Common), &mut Silent).unwrap();
                    let r = synthesize(&plant, &options(Lyapunov::Vertex), &mut Silent).unwrap();
                    let ok = |r: &crate::synth::SynthResult| {
                        matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible)
                    };
                    assert!(ok(&common), "{label}: common {}", common.message);
                    assert!(ok(&r), "{label}: {}", r.message);
                    let (level, reference) = (r.gamma.unwrap(), common.gamma.unwrap());
                    assert!(level <= reference, "{label}: {level} > common {reference}");
                    let k = r.k.as_ref().unwrap();
                    for i in 0..plant.vertex_count() {
                        let p = plant.vertex(i).plant;
                        let a = &p.a - &p.b2 * k;
                        for pole in a.complex_eigenvalues().iter() {
                            for region in &regions {
                                assert!(
                                    region.contains(*pole),
                                    "{label}: vertex {i} pole {pole} outside {region}"
                                );
                            }
                        }
                    }
                    let mo = r.multi_objective.as_ref().unwrap();
                    assert!(mo.region_excess.unwrap() < 0.0, "{label}");
                    // The common region design's certificate is the extended LMIs' ε → 0 limit:
                    // its ε* exists (a certificate read in the wrong scaling has none).
                    if r.vertex_lyapunov.as_ref().unwrap().epsilon_star.is_some() {
                        with_epsilon_star += 1;
                    }
                    if r.lyapunov == Lyapunov::Vertex {
                        assert!(r.vertex_lyapunov.is_some());
                        if level < reference * (1.0 - 1e-3) {
                            improved += 1;
                        }
                        not_contradicted(&plant, &r, &label);
                    }
                }
            }
        }
        assert!(
            improved >= 6,
            "the vertex-dependent design improved only {improved} of 18 region designs"
        );
        assert!(
            with_epsilon_star == 18,
            "ε* from the common region design in only {with_epsilon_star} of 18"
        );
    }

    /// Seed 6 is a box without a common Lyapunov matrix (the common design proves it not
    /// quadratically stabilisable) that a vertex-dependent certificate covers: the margin SDPs
    /// find it (a margin above `MARGIN_DECIDES` on the active vertices), the design is verified
    /// at every vertex, and the worst case over the whole box from K alone finds it stable with
    /// no norm above the level.
    #[test]
    fn covers_a_box_beyond_quadratic_stabilisability() {
        let plant = random_box(6);
        for method in [Method::Hinf, Method::H2] {
            let options = SynthOptions {
                method,
                lyapunov: Lyapunov::Vertex,
                ..SynthOptions::default()
            };
            let r = synthesize(&plant, &options, &mut Silent).unwrap();
            let v = r.vertex_lyapunov.as_ref().unwrap();
            assert_eq!(v.common_status, SynthStatus::Infeasible, "{method:?}");
            assert_eq!(r.status, SynthStatus::Feasible, "{method:?}: {}", r.message);
            assert_eq!(r.lyapunov, Lyapunov::Vertex);
            assert!(
                v.margin_search
                    .iter()
                    .any(|m| m.margin.is_some_and(|t| t > super::MARGIN_DECIDES)),
                "{method:?}: {:?}",
                v.margin_search
            );
            not_contradicted(&plant, &r, &format!("{method:?}"));
        }
    }
}
