//! Multi-objective state feedback in one SDP (what MATLAB's `msfsyn` solves): pole regions,
//! H∞, H2 on a second channel, their weighted sum, or pole placement alone, with one common
//! `X ≻ 0`, `Y = F X` (`F = −K`) over the active vertices (docs/formulations.md, "Pole regions
//! and mixed H2/H∞").
//!
//! With `L_i = A_i X + X A_iᵀ + 2αX + B2_i Y + Yᵀ B2_iᵀ`, `Z_i = C1_i X + D12_i Y` (the H∞
//! channel z) and `Z2_i = C2_i X + D22_i Y` (the H2 channel z2; z itself without a second
//! channel), `g = γ²`:
//!
//! ```text
//!   H∞ part   [[L_i, B1_i, Z_iᵀ], [B1_iᵀ, −I, D11_iᵀ], [Z_i, D11_i, −g I]] ⪯ −εI
//!   H2 part   [[Q, Z2_i], [Z2_iᵀ, X]] ⪰ εI   (and L_i + B1_i B1_iᵀ ⪯ −εI without an H∞ part:
//!             with it, its leading block already implies that)          ‖T_z2w‖₂² ≤ trace Q
//!   regions   L_D ⊗ X + M_D ⊗ W_i + M_Dᵀ ⊗ W_iᵀ ⪯ −εI,  W_i = A_i X + B2_i Y   (src/synth/region.rs)
//!   place     L_i ⪯ −εI,  X ⪰ I,  [[μI, Y], [Yᵀ, X]] ⪰ 0  (‖K‖₂² ≤ μ)
//!   always    X ⪰ εI,  tr X ≤ R
//! ```
//!
//! The H∞ LMI with `−I` and `−gI` is the bounded-real lemma `‖T_zw‖∞ < √g` (the same set of
//! gains as the `−γI, −γI` form of `src/synth/formulation.rs`, with X scaled by γ). Objectives:
//! `min g` (H∞ with regions), `min tr Q` (H2 with regions), `min a·g + b·tr Q` (mixed),
//! `min tr Q` s.t. `g ≤ γ0²` (H2 under an H∞ bound), `min μ` (place). All are linear, so no
//! bisection runs; every SDP is bounded (`tr X ≤ R`, and each objective is bounded below) and
//! strictly feasible whenever the design is possible at all (g, Q, μ free above).
//!
//! The usable gain: unless the design is `place` or the back-off is 0, a second SDP keeps the
//! objective within `(1 + backoff)` of the first one's (γ and the H2 bound each within
//! `1 + backoff`, so `g` and `tr Q` within `(1 + backoff)²`) and minimises μ with
//! `[[μI, Y], [Yᵀ, X]] ⪰ 0`, `X ⪰ x₀I`, `x₀ = ½ λ_min(X₁)` (`‖K‖₂ ≤ √(μ/x₀)`).
//!
//! Every claim is re-checked in the original coordinates at every design point before the gain
//! is reported: the exact H∞ level of (X, Y) at each point (Schur complement of the leading
//! block, confirmed by the eigenvalue test of the whole LMI), the H2 bound
//! `trace(Z2 X⁻¹ Z2ᵀ)`, every region LMI; then the closed loop at every point (its poles in every
//! region, its H∞ norm below γ, its H2 norm below the H2 bound).

use super::certificate::worst;
use super::error::SynthError;
use super::formulation::{closed_loop_lyapunov, gain_from_xy};
use super::hinf::failure;
use super::note::Note;
use super::observer::SynthObserver;
use super::options::{Objective, SynthOptions};
use super::region::{worst_excess, Region};
use super::result::{Infeasibility, MultiObjectiveCheck, SynthResult, SynthStatus};
use super::run::{Active, Check, Run};
use super::verification::verify_gain;
use super::vertex_set::DesignPoints;
use crate::analysis::{h2_norm, Spectrum};
use crate::lmi::{
    AffineForm, AffineMatrix, LmiError, LmiProblem, MatrixVar, ScalarVar, SymmetricVar, Variable,
};
use crate::plant::{Plant, StateSpace, UncertainPlant};
use nalgebra::DMatrix;
use num_complex::Complex64;
use rayon::prelude::*;
use std::time::Instant;

/// The trace bounds `tr X ≤ c · n · x_floor` of the placement SDP (`X ⪰ x_floor I`), tried in
/// turn while the SDP is infeasible: c bounds cond(X) by `c · n`, which keeps that SDP compact
/// and its solution away from the boundary (with 1e6 alone the solver's first iterates were
/// scaled by it and solves of seeded random plants ended NumericalError; with 1e2 they end
/// Solved, but a robust box may need a less well-conditioned certificate). The returned gain is
/// the smallest under the first bound that admits one.
pub const TRACE_BOUNDS: [f64; 3] = [1e2, 1e4, 1e6];

/// The strictness of the LMIs relative to the floor of X, where the SDP fixes it.
const STRICTNESS: f64 = 1e-6;

/// Relative slack with which a design point's exact level may exceed the solver's (its rounding
/// and the solver's tolerance) before the point counts as violated.
const LEVEL_SLACK: f64 = 1e-7;

/// Which parts the SDP has, and which bounds the result reports. A norm with weight 0 in a mixed
/// objective is left out of the SDP (its variable would be unbounded above, so the SDP would have
/// no strictly feasible dual), and its bound is computed from the final (X, Y) instead: the H∞
/// level by the Schur complement, the H2 bound `trace(Z2 X⁻¹ Z2ᵀ)` (valid because the H∞ LMI
/// implies the H2 Lyapunov inequality).
#[derive(Debug, Clone, Copy)]
struct Parts {
    /// `g` and the H∞ LMI in the SDP.
    hinf: bool,
    /// The H∞ LMI in the γ form `[[L, B1, Zᵀ], [B1ᵀ, −γI, D11ᵀ], [Z, D11, −γI]]` with the
    /// variable γ (H∞ norm objective: the objective is then linear in γ itself, as in the γ
    /// search), else the `g = γ²` form (mixed objectives, which weigh γ²).
    gamma_form: bool,
    /// `Q` and the H2 output LMI in the SDP.
    h2: bool,
    /// The H∞ bound is reported (and checked).
    hinf_report: bool,
    /// The H2 bound is reported (and checked).
    h2_report: bool,
    place: bool,
}

fn parts(options: &SynthOptions) -> Parts {
    use crate::analysis::Method;
    let p = |hinf, h2, hinf_report, h2_report, place| Parts {
        hinf,
        gamma_form: options.objective == Objective::Norm,
        h2,
        hinf_report,
        h2_report,
        place,
    };
    match options.objective {
        Objective::Norm => {
            let hinf = options.method == Method::Hinf;
            p(hinf, !hinf, hinf, !hinf, false)
        }
        Objective::Mixed {
            hinf_weight,
            h2_weight,
        } => {
            // The H2 part alone still needs the Lyapunov LMI with B1 B1ᵀ (below, without g).
            p(hinf_weight > 0.0, h2_weight > 0.0, true, true, false)
        }
        Objective::H2UnderHinfBound { .. } => p(true, true, true, true, false),
        Objective::Place => p(false, false, false, false, true),
    }
}

/// One design point: the H∞ channel's plant and the H2 channel `(C2, D22)`.
#[derive(Debug, Clone)]
struct Point {
    plant: Plant,
    c2: DMatrix<f64>,
    d22: DMatrix<f64>,
}

fn point(points: &DesignPoints, channel: Option<&DesignPoints>, i: u64) -> Point {
    let plant = points.plant(i);
    let (c2, d22) = match channel {
        Some(c) => {
            let p = c.plant(i);
            (p.c1, p.d12)
        }
        None => (plant.c1.clone(), plant.d12.clone()),
    };
    Point { plant, c2, d22 }
}

/// The H2 channel as a plant (`C1 := C2`, `D12 := D22`, `D11 := 0`).
fn h2_plant(p: &Point) -> Plant {
    let mut q = p.plant.clone();
    q.c1 = p.c2.clone();
    q.d12 = p.d22.clone();
    q.d11 = DMatrix::zeros(p.c2.nrows(), q.b1.ncols());
    q
}

/// `[[L, B1, Zᵀ], [B1ᵀ, −I, D11ᵀ], [Z, D11, −g I]]`.
fn hinf_matrix(
    p: &Plant,
    x: &AffineMatrix,
    y: &AffineMatrix,
    g: &AffineForm,
    alpha: f64,
) -> Result<AffineMatrix, LmiError> {
    super::formulation::bounded_real_matrix_with(p, x, y, &AffineForm::constant(1.0), g, alpha)
}

/// `W = A X + B2 Y` (= `A_cl X`).
fn closed_loop_times_x(
    p: &Plant,
    x: &AffineMatrix,
    y: &AffineMatrix,
) -> Result<AffineMatrix, LmiError> {
    x.left_mul(&p.a)?.plus(&y.left_mul(&p.b2)?)
}

/// The posed SDP and its handles.
struct Program {
    problem: LmiProblem,
    x: SymmetricVar,
    y: MatrixVar,
    g: Option<ScalarVar>,
    q: Option<SymmetricVar>,
}

/// What the gain stage holds fixed: the first stage's objective value (with the back-off), and
/// the floor of X.
#[derive(Debug, Clone, Copy)]
struct GainStage {
    g_max: Option<f64>,
    q_max: Option<f64>,
    weighted_max: Option<f64>,
    x_floor: f64,
}

fn pose(
    points: &[Point],
    options: &SynthOptions,
    stage: Option<GainStage>,
    trace_bound: f64,
) -> Result<Program, SynthError> {
    let first = &points[0].plant;
    let (n, nu) = (first.n_states(), first.n_inputs());
    let nz2 = points[0].c2.nrows();
    let parts = parts(options);
    let alpha = options.decay_rate;
    // The strictness margin, relative to the floor of X where that fixes the scale (place: X ⪰ I;
    // the gain stage: X ⪰ x₀I), so that the LMIs hold strictly well above the solver's tolerance.
    let scale_floor = match (parts.place, stage) {
        (_, Some(s)) => s.x_floor,
        (true, None) => 1.0,
        (false, None) => 0.0,
    };
    let eps = options.margin.max(STRICTNESS * scale_floor);
    let mut problem = LmiProblem::new();
    let x = problem.symmetric(n);
    let y = problem.matrix(nu, n);
    let (xe, ye) = (x.expr(), y.expr());
    let g = parts.hinf.then(|| problem.scalar());
    let q = (parts.h2 && nz2 > 0).then(|| problem.symmetric(nz2));
    let gain_bound = parts.place || stage.is_some();
    let mu = gain_bound.then(|| problem.scalar());
    let one = |f: AffineForm| AffineMatrix::from_forms(1, 1, vec![f]);
    let mut h2_groups: Vec<(&DMatrix<f64>, &DMatrix<f64>)> = Vec::new();
    let a_scale = first.a.clone().singular_values().max().max(1.0);
    for pt in points {
        let p = &pt.plant;
        if let Some(g) = g {
            let m = if parts.gamma_form {
                super::formulation::bounded_real_matrix(p, &xe, &ye, &g.form(), alpha)?
            } else {
                hinf_matrix(p, &xe, &ye, &g.form(), alpha)?
            };
            problem.add_negative(m, eps)?;
        } else {
            // Placement: stability with the decay τ = REGION_TIGHTENING · max(1, ‖A‖₂) on top of
            // α, so that the poles the smallest gain pushes towards the imaginary axis stay
            // strictly stable after an inexact solve (the check asks for α alone).
            let decay = if parts.place {
                alpha + super::region::REGION_TIGHTENING * a_scale
            } else {
                alpha
            };
            let mut l = closed_loop_lyapunov(p, &xe, &ye, decay)?;
            if parts.h2 || parts.h2_report {
                l = l.plus(&AffineMatrix::constant(&(&p.b1 * p.b1.transpose())))?;
            }
            problem.add_negative(l, eps)?;
        }
        if let Some(q) = &q {
            if !h2_groups.iter().any(|(c, d)| **c == pt.c2 && **d == pt.d22) {
                h2_groups.push((&pt.c2, &pt.d22));
                let z2 = xe.left_mul(&pt.c2)?.plus(&ye.left_mul(&pt.d22)?)?;
                let (qe, z2t) = (q.expr(), z2.transpose());
                let block = AffineMatrix::blocks(&[
                    vec![Some(&qe), Some(&z2)],
                    vec![Some(&z2t), Some(&xe)],
                ])?;
                problem.add_positive(block, eps)?;
            }
        }
        let w = closed_loop_times_x(p, &xe, &ye)?;
        for region in &options.regions {
            problem.add_negative(region.lmi_shifted(&xe, &w, region.sdp_shift())?, eps)?;
        }
    }
    let x_floor = match (parts.place, stage) {
        (_, Some(s)) => s.x_floor.max(eps),
        (true, None) => 1.0,
        (false, None) => eps,
    };
    problem.add_positive(
        xe.minus(&AffineMatrix::identity_times(
            n,
            &AffineForm::constant(x_floor),
        ))?,
        0.0,
    )?;
    if parts.place {
        // Placement alone has no norm to keep X from growing along directions the regions
        // allow: the trace bound keeps that SDP bounded.
        let bound =
            AffineForm::constant(trace_bound * n as f64 * x_floor).plus(&xe.trace().scaled(-1.0));
        problem.add_positive(one(bound), 0.0)?;
    }
    if let Some(mu) = mu {
        let top = AffineMatrix::identity_times(nu, &mu.form());
        let yt = ye.transpose();
        problem.add_positive(
            AffineMatrix::blocks(&[vec![Some(&top), Some(&ye)], vec![Some(&yt), Some(&xe)]])?,
            0.0,
        )?;
    }
    let g_form = g.map(|g| g.form());
    let q_form = q.as_ref().map(|q| q.expr().trace());
    let weighted = |a: f64, b: f64| -> AffineForm {
        let mut f = AffineForm::constant(0.0);
        if let Some(gf) = &g_form {
            f = f.plus(&gf.scaled(a));
        }
        if let Some(qf) = &q_form {
            f = f.plus(&qf.scaled(b));
        }
        f
    };
    if let Objective::H2UnderHinfBound { hinf_bound } = options.objective {
        if let Some(gf) = &g_form {
            let cap = AffineForm::constant(hinf_bound * hinf_bound).plus(&gf.scaled(-1.0));
            problem.add_positive(one(cap), 0.0)?;
        }
    }
    match stage {
        Some(s) => {
            for (cap, form) in [(s.g_max, &g_form), (s.q_max, &q_form)] {
                if let (Some(cap), Some(f)) = (cap, form) {
                    problem
                        .add_positive(one(AffineForm::constant(cap).plus(&f.scaled(-1.0))), 0.0)?;
                }
            }
            if let (
                Some(cap),
                Objective::Mixed {
                    hinf_weight,
                    h2_weight,
                },
            ) = (s.weighted_max, options.objective)
            {
                let f = weighted(hinf_weight, h2_weight);
                problem.add_positive(one(AffineForm::constant(cap).plus(&f.scaled(-1.0))), 0.0)?;
            }
            problem.minimize(mu.expect("gain stage has μ").form())?;
        }
        None => {
            let objective = match options.objective {
                Objective::Norm if parts.hinf => weighted(1.0, 0.0),
                Objective::Norm => weighted(0.0, 1.0),
                Objective::Mixed {
                    hinf_weight,
                    h2_weight,
                } => weighted(hinf_weight, h2_weight),
                Objective::H2UnderHinfBound { .. } => weighted(0.0, 1.0),
                Objective::Place => mu.expect("place has μ").form(),
            };
            problem.minimize(objective)?;
        }
    }
    Ok(Program {
        problem,
        x,
        y,
        g,
        q,
    })
}

/// The exact levels of fixed `(X, Y)` at one point: `g` (the smallest `g` for which the H∞ LMI
/// holds, by the Schur complement of its leading block), the H2 bound `trace(Z2 X⁻¹ Z2ᵀ)`, the
/// largest eigenvalue of the Lyapunov (or H2 Lyapunov) LMI, and of each region LMI.
#[derive(Debug, Clone, Copy)]
struct Levels {
    g: f64,
    h2: f64,
    lyapunov: f64,
    region: f64,
}

fn lambda_max(m: &DMatrix<f64>) -> f64 {
    let s = (m + m.transpose()) * 0.5;
    let v = s.symmetric_eigen().eigenvalues.max();
    if v.is_nan() {
        f64::INFINITY
    } else {
        v
    }
}

fn levels(pt: &Point, x: &DMatrix<f64>, y: &DMatrix<f64>, options: &SynthOptions) -> Levels {
    let parts = parts(options);
    let alpha = options.decay_rate;
    let (xc, yc) = (AffineMatrix::constant(x), AffineMatrix::constant(y));
    let p = &pt.plant;
    let inf = Levels {
        g: f64::INFINITY,
        h2: f64::INFINITY,
        lyapunov: f64::INFINITY,
        region: f64::INFINITY,
    };
    let Ok(l) = closed_loop_lyapunov(p, &xc, &yc, alpha).map(|l| l.constant_part()) else {
        return inf;
    };
    let b1b1 = &p.b1 * p.b1.transpose();
    // The Lyapunov inequality the certificate must satisfy: with the H2 bound, or implied by
    // the `g` form of the H∞ LMI, `L + B1 B1ᵀ ≺ 0`; otherwise (the γ form, placement) `L ≺ 0`.
    let lyapunov = if parts.h2_report || (parts.hinf_report && !parts.gamma_form) {
        lambda_max(&(&l + &b1b1))
    } else {
        lambda_max(&l)
    };
    let g = if parts.hinf_report && parts.gamma_form {
        super::certificate::schur_level(p, x, y, alpha).unwrap_or(f64::INFINITY)
    } else if parts.hinf_report {
        hinf_level(p, x, y, &l)
    } else {
        0.0
    };
    let h2 = if parts.h2_report {
        super::formulation::h2_output_cost(&h2_plant(pt), x, y).unwrap_or(f64::INFINITY)
    } else {
        0.0
    };
    let region = match closed_loop_times_x(p, &xc, &yc) {
        Ok(w) => options
            .regions
            .iter()
            .map(|r| {
                r.lmi(&xc, &w)
                    .map(|m| lambda_max(&m.constant_part()))
                    .unwrap_or(f64::INFINITY)
            })
            .fold(f64::NEG_INFINITY, f64::max),
        Err(_) => f64::INFINITY,
    };
    Levels {
        g,
        h2,
        lyapunov,
        region,
    }
}

/// `g_i = λ_max([Z, D11] N⁻¹ [Z, D11]ᵀ)` with `N = −[[L, B1], [B1ᵀ, −I]] ≻ 0` (∞ if N is not).
fn hinf_level(p: &Plant, x: &DMatrix<f64>, y: &DMatrix<f64>, l: &DMatrix<f64>) -> f64 {
    let (n, nw) = (x.nrows(), p.n_disturbances());
    let mut nmat = DMatrix::zeros(n + nw, n + nw);
    nmat.view_mut((0, 0), (n, n)).copy_from(&(-l));
    nmat.view_mut((0, n), (n, nw)).copy_from(&(-&p.b1));
    nmat.view_mut((n, 0), (nw, n))
        .copy_from(&(-p.b1.transpose()));
    nmat.view_mut((n, n), (nw, nw))
        .copy_from(&DMatrix::identity(nw, nw));
    let Some(chol) = ((&nmat + nmat.transpose()) * 0.5).cholesky() else {
        return f64::INFINITY;
    };
    let z = &p.c1 * x + &p.d12 * y;
    let mut zd = DMatrix::zeros(z.nrows(), n + nw);
    zd.view_mut((0, 0), (z.nrows(), n)).copy_from(&z);
    zd.view_mut((0, n), (z.nrows(), nw)).copy_from(&p.d11);
    let s = &zd * chol.solve(&zd.transpose());
    lambda_max(&s).max(0.0)
}

/// A candidate that holds at every design point, with its exact levels (maxima over the points).
#[derive(Debug, Clone)]
struct Candidate {
    x: DMatrix<f64>,
    y: DMatrix<f64>,
    /// `max_i g_i` (H∞ part), else 0.
    g: f64,
    /// `max_i trace(Z2 X⁻¹ Z2ᵀ)` (H2 part), else 0.
    h2: f64,
    status: crate::lmi::SolveStatus,
    worst_residual: f64,
}

struct Driver<'c> {
    channel: Option<DesignPoints<'c>>,
}

impl Driver<'_> {
    fn point(&self, points: &DesignPoints, i: u64) -> Point {
        point(points, self.channel.as_ref(), i)
    }

    /// Solves over the active points (in the run's coordinates) and checks at every point.
    fn solve(
        &self,
        run: &mut Run,
        label: &str,
        stage: Option<GainStage>,
        trace_bound: f64,
    ) -> Result<Active<Candidate>, SynthError> {
        let options = run.options;
        let parts = parts(options);
        let coords = run.coords.clone();
        run.solve_active_at(
            label,
            |indices, plants| {
                let pts: Vec<Point> = indices
                    .iter()
                    .zip(plants)
                    .map(|(&i, p)| {
                        // The channel in the same state coordinates as the active plants.
                        let (c2, d22) = match &self.channel {
                            Some(c) => {
                                let q = coords.plant(&c.plant(i));
                                (q.c1, q.d12)
                            }
                            None => (p.c1.clone(), p.d12.clone()),
                        };
                        Point {
                            plant: (*p).clone(),
                            c2,
                            d22,
                        }
                    })
                    .collect();
                let mut prog = pose(&pts, options, stage, trace_bound)?;
                Ok((std::mem::take(&mut prog.problem), prog))
            },
            |run, prog, sol, _| {
                let (x, y) = run
                    .coords
                    .to_original(&sol.value(&prog.x), &sol.value(&prog.y));
                if x.clone().cholesky().is_none() {
                    return Check::Violated(Vec::new());
                }
                let g_sol = prog.g.map_or(0.0, |g| sol.scalar(&g));
                let q_sol = prog.q.as_ref().map_or(0.0, |q| sol.value(q).trace());
                let points = &run.points;
                let all: Vec<(u64, Levels)> = (0..points.len())
                    .into_par_iter()
                    .map(|i| {
                        if points.expired() {
                            return (
                                i,
                                Levels {
                                    g: f64::INFINITY,
                                    h2: f64::INFINITY,
                                    lyapunov: f64::INFINITY,
                                    region: f64::INFINITY,
                                },
                            );
                        }
                        (i, levels(&self.point(points, i), &x, &y, options))
                    })
                    .collect();
                // The reference levels: the solver's, or the exact ones of the active points if
                // higher (an inaccurate solve certifies its active points at their exact levels,
                // which are what is reported).
                let active_max = |f: fn(&Levels) -> f64| {
                    all.iter()
                        .filter(|(i, _)| run.active.contains(*i))
                        .map(|(_, lv)| f(lv))
                        .fold(0.0, f64::max)
                };
                let g_ref = g_sol.max(active_max(|lv| lv.g)).max(f64::MIN_POSITIVE);
                let q_ref = q_sol.max(active_max(|lv| lv.h2)).max(f64::MIN_POSITIVE);
                // A point is violated when an LMI fails there (its Lyapunov or region LMI, or
                // an infinite level), or its level exceeds the reference.
                let excess = |lv: &Levels| -> f64 {
                    let mut e = lv.lyapunov.max(lv.region);
                    if !lv.g.is_finite() || !lv.h2.is_finite() {
                        return f64::INFINITY;
                    }
                    if parts.hinf {
                        e = e.max(lv.g / g_ref - 1.0 - LEVEL_SLACK);
                    }
                    if parts.h2 {
                        e = e.max(lv.h2 / q_ref - 1.0 - LEVEL_SLACK);
                    }
                    if e.is_nan() {
                        f64::INFINITY
                    } else {
                        e
                    }
                };
                let residuals: Vec<(u64, f64)> =
                    all.iter().map(|(i, lv)| (*i, excess(lv))).collect();
                let violated = super::certificate::violations(&residuals);
                // Any violation rejects the candidate; the loop adds the violated points that
                // are not active yet (none: the solve itself was not accurate enough).
                if !violated.is_empty() {
                    return Check::Violated(violated);
                }
                let g = all.iter().map(|(_, lv)| lv.g).fold(0.0, f64::max);
                let h2 = all.iter().map(|(_, lv)| lv.h2).fold(0.0, f64::max);
                Check::Done(Candidate {
                    x,
                    y,
                    g,
                    h2,
                    status: sol.status,
                    worst_residual: worst(&residuals).1,
                })
            },
        )
    }
}

/// Uncontrollable modes of (A, B2) outside a region at any design point: no gain moves them,
/// so the region cannot be met. (Relative σ_min of `[A − λI, B2]` below
/// [`super::prechecks::CLEAR_RANK_LOSS`].)
fn uncontrollable_mode_outside(points: &DesignPoints, regions: &[Region]) -> Option<Infeasibility> {
    if regions.is_empty() {
        return None;
    }
    for i in 0..points.len() {
        let p = points.point(i);
        let (a, b) = (&p.plant.a, &p.plant.b2);
        let Ok(spectrum) = Spectrum::of(a) else {
            continue;
        };
        let n = a.nrows();
        let scale = a.norm().max(b.norm()).max(f64::MIN_POSITIVE);
        for lambda in &spectrum.eigenvalues {
            let Some(region) = regions.iter().find(|r| !r.contains(*lambda)) else {
                continue;
            };
            let mut m = DMatrix::<Complex64>::zeros(n, n + b.ncols());
            for r in 0..n {
                for c in 0..n {
                    m[(r, c)] = Complex64::new(a[(r, c)], 0.0);
                }
                m[(r, r)] -= *lambda;
                for c in 0..b.ncols() {
                    m[(r, n + c)] = Complex64::new(b[(r, c)], 0.0);
                }
            }
            let sigma_min = m.singular_values().min();
            if sigma_min / scale < super::prechecks::CLEAR_RANK_LOSS {
                return Some(Infeasibility {
                    reason: format!(
                        "the uncontrollable mode {lambda:.6} of (A, B2) at {} lies outside the region {region}: no state feedback moves it (PBH: relative sigma_min {:.1e})",
                        points.describe(i),
                        sigma_min / scale
                    ),
                    vertex: if points.is_nominal() { None } else { Some(i) },
                    delta: Some(p.delta),
                });
            }
        }
    }
    None
}

/// Multi-objective synthesis (see the module docs): regions, mixed H2/H∞ or placement.
pub fn synthesize_multi_objective(
    points: DesignPoints,
    channel: Option<&UncertainPlant>,
    options: &SynthOptions,
    observer: &mut dyn SynthObserver,
) -> Result<SynthResult, SynthError> {
    let started = Instant::now();
    if let Some(reason) = uncontrollable_mode_outside(&points, &options.regions) {
        return Ok(super::infeasible_result(
            options,
            &points,
            reason,
            Default::default(),
            started,
        ));
    }
    let nominal = points.is_nominal();
    let channel_points = channel.map(|c| DesignPoints::new(c, nominal));
    let driver = Driver {
        channel: channel_points,
    };
    let mut run = Run::new(points, options, observer);
    let result = design(&driver, &mut run)?;
    Ok(super::run::with_run_facts(result, run, started))
}

fn design(driver: &Driver, run: &mut Run) -> Result<SynthResult, SynthError> {
    let options = run.options;
    let parts = parts(options);
    let mut outcome = driver.solve(run, "multi-objective", None, TRACE_BOUNDS[0])?;
    if parts.place {
        for &c in &TRACE_BOUNDS[1..] {
            if !matches!(outcome, Active::Infeasible(_)) {
                break;
            }
            outcome = driver.solve(run, &format!("placement, cond(X) <= {c:e} n"), None, c)?;
        }
    }
    let first = match outcome {
        Active::Done(c) => c,
        Active::Infeasible(status) => {
            return Ok(failure(
                run,
                format!("the solver reported the multi-objective SDP {status:?} without a proof lmisyn can check: nothing is claimed about feasibility (exit 3)"),
            ))
        }
        Active::Failed(status) => {
            return Ok(failure(
                run,
                format!("the multi-objective SDP ended {status:?} without a certificate that holds at every design point: no gain is reported"),
            ))
        }
    };
    let backoff = options.backoff;
    let (best_g, best_h2) = (first.g, first.h2);
    let mut chosen = first.clone();
    let mut used_backoff = 0.0;
    if !parts.place && backoff > 0.0 {
        let f = (1.0 + backoff) * (1.0 + backoff);
        let x_floor = 0.5
            * ((&first.x + first.x.transpose()) * 0.5)
                .symmetric_eigen()
                .eigenvalues
                .min();
        let weighted_max = match options.objective {
            Objective::Mixed {
                hinf_weight,
                h2_weight,
            } => Some((hinf_weight * best_g + h2_weight * best_h2) * (1.0 + backoff)),
            _ => None,
        };
        let stage = GainStage {
            g_max: parts.hinf.then_some(if parts.gamma_form {
                best_g * (1.0 + backoff)
            } else {
                best_g * f
            }),
            q_max: parts.h2.then_some(best_h2 * f),
            weighted_max,
            x_floor,
        };
        if x_floor > 0.0 {
            match driver.solve(
                run,
                "back-off: min ||K X K'||",
                Some(stage),
                TRACE_BOUNDS[0],
            )? {
                Active::Done(c) => {
                    chosen = c;
                    used_backoff = backoff;
                }
                other => run.notes.push(Note::GainStageFailed {
                    status: match other {
                        Active::Infeasible(s) | Active::Failed(s) => s,
                        Active::Done(_) => unreachable!(),
                    },
                }),
            }
        }
    }
    finish(driver, run, chosen, best_g, best_h2, used_backoff)
}

/// Confirms the certificate's levels by the eigenvalue tests, analyses the closed loop at every
/// point and builds the result.
fn finish(
    driver: &Driver,
    run: &mut Run,
    c: Candidate,
    best_g: f64,
    best_h2: f64,
    backoff: f64,
) -> Result<SynthResult, SynthError> {
    let options = run.options;
    let parts = parts(options);
    let Ok(k) = gain_from_xy(&c.x, &c.y) else {
        return Ok(failure(
            run,
            "the certificate's X is not positive definite".into(),
        ));
    };
    // γ: the exact level raised by 1e-9 relative, confirmed by the eigenvalue test everywhere.
    let to_gamma = |level: f64| {
        if parts.gamma_form {
            level
        } else {
            level.sqrt()
        }
    };
    let gamma = if parts.hinf_report {
        let g = c.g * (1.0 + 1e-9) + f64::MIN_POSITIVE;
        let points = &run.points;
        let holds = (0..points.len()).into_par_iter().all(|i| {
            let pt = driver.point(points, i);
            let (xc, yc) = (AffineMatrix::constant(&c.x), AffineMatrix::constant(&c.y));
            let m = if parts.gamma_form {
                super::formulation::bounded_real_matrix(
                    &pt.plant,
                    &xc,
                    &yc,
                    &AffineForm::constant(g),
                    options.decay_rate,
                )
            } else {
                hinf_matrix(
                    &pt.plant,
                    &xc,
                    &yc,
                    &AffineForm::constant(g),
                    options.decay_rate,
                )
            };
            m.map(|m| lambda_max(&m.constant_part()) < 0.0)
                .unwrap_or(false)
        });
        if holds {
            Some(to_gamma(g))
        } else if parts.hinf {
            return Ok(failure(
                run,
                "the H-infinity certificate does not hold at every design point on re-check".into(),
            ));
        } else {
            // The H∞ part had weight 0: its level (often huge and ill-conditioned) is reported
            // only when the eigenvalue test confirms it.
            None
        }
    } else {
        None
    };
    let h2_bound = parts.h2_report.then(|| c.h2.sqrt());
    let verified = match verify_gain(&run.points, &k, c.worst_residual, &c.x) {
        Ok(v) => v,
        Err(e) => return Ok(failure(run, format!("verification failed: {e}"))),
    };
    let mut r = super::empty_result(options, &run.points, SynthStatus::Feasible, String::new());
    r.alpha = options.decay_rate;
    if !verified.all_stable {
        r.status = SynthStatus::NumericalFailure;
        r.message = format!(
            "the certificate claims stability but the analysis finds max Re(eig) = {:e} at {}: not reported",
            verified.max_real_eig, verified.max_real_eig_at
        );
        r.verified = Some(verified);
        return Ok(r);
    }
    // Every point's closed loop: poles in every region, H2 norm of the second channel.
    let points = &run.points;
    let n_points = points.len();
    let per_point: Vec<(String, Vec<Complex64>, Option<f64>)> = std::iter::once(None)
        .chain((0..n_points).map(Some))
        .filter(|i| !(points.is_nominal() && i.is_some()))
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|i| {
            let (pt, at) = match i {
                None => {
                    let nominal = points.uncertain_plant().nominal.clone();
                    let pt = match &driver.channel {
                        Some(ch) => {
                            let q = ch.uncertain_plant().nominal.clone();
                            Point {
                                c2: q.c1,
                                d22: q.d12,
                                plant: nominal,
                            }
                        }
                        None => Point {
                            c2: nominal.c1.clone(),
                            d22: nominal.d12.clone(),
                            plant: nominal,
                        },
                    };
                    (pt, "the nominal plant".to_string())
                }
                Some(i) => (driver.point(points, i), points.describe(i)),
            };
            let cl = pt.plant.closed_loop(&k);
            let poles = Spectrum::of(&cl.a)
                .map(|s| s.eigenvalues)
                .unwrap_or_default();
            let h2 = parts.h2_report.then(|| {
                let c = &pt.c2 - &pt.d22 * &k;
                let sys = StateSpace {
                    a: cl.a.clone(),
                    b: pt.plant.b1.clone(),
                    c,
                    d: DMatrix::zeros(pt.c2.nrows(), pt.plant.b1.ncols()),
                };
                h2_norm(&sys).value().unwrap_or(f64::INFINITY)
            });
            (at, poles, h2)
        })
        .collect();
    let mut region_worst: Option<(f64, Complex64, String)> = None;
    for (at, poles, _) in &per_point {
        if let Some((e, p)) = worst_excess(&options.regions, poles) {
            if region_worst.as_ref().is_none_or(|w| e > w.0) {
                region_worst = Some((e, p, at.clone()));
            }
        }
    }
    let h2_norms: Vec<f64> = per_point.iter().filter_map(|(_, _, h)| *h).collect();
    let worst_h2 = h2_norms.iter().copied().fold(0.0, f64::max);
    let check = MultiObjectiveCheck {
        objective: options.objective,
        regions: options.regions.clone(),
        hinf_bound: gamma,
        hinf_bound_best: parts.hinf_report.then(|| to_gamma(best_g)),
        h2_bound,
        h2_bound_best: parts.h2_report.then(|| best_h2.sqrt()),
        h2_norm_worst: parts.h2_report.then_some(worst_h2),
        hinf_norm_worst: verified.hinf_norm,
        region_excess: region_worst.as_ref().map(|w| w.0),
        region_worst_pole: region_worst.as_ref().map(|w| [w.1.re, w.1.im]),
        region_worst_at: region_worst.as_ref().map(|w| w.2.clone()),
        per_point_h2_norm: h2_norms.clone(),
    };
    let region_ok = region_worst.as_ref().is_none_or(|w| w.0 < 0.0);
    let hinf_ok = match (gamma, verified.hinf_norm) {
        (Some(g), Some(n)) => n <= g * (1.0 + 1e-6),
        (Some(_), None) => false,
        _ => true,
    };
    let h2_ok = h2_bound.is_none_or(|b| h2_norms.iter().all(|v| *v <= b * (1.0 + 1e-6)));
    r.multi_objective = Some(check);
    if !(region_ok && hinf_ok && h2_ok) {
        r.status = SynthStatus::NumericalFailure;
        r.message = if !region_ok {
            let w = region_worst.expect("a violated region has a worst pole");
            format!(
                "verification failed: the closed-loop pole {:.6} at {} lies outside the region (excess {:.3e}); no gain is reported",
                w.1, w.2, w.0
            )
        } else {
            "verification failed: an analysed closed-loop norm exceeds the certified bound; no gain is reported".into()
        };
        r.verified = Some(verified);
        return Ok(r);
    }
    r.status = if c.status == crate::lmi::SolveStatus::Solved {
        SynthStatus::Optimal
    } else {
        SynthStatus::Feasible
    };
    r.gamma = match options.objective {
        Objective::Norm if parts.h2_report => h2_bound,
        Objective::Place => None,
        _ => gamma,
    };
    r.gamma_best = match options.objective {
        Objective::Norm if parts.h2_report => Some(best_h2.sqrt()),
        Objective::Place => None,
        _ => parts.hinf_report.then(|| to_gamma(best_g)),
    };
    r.backoff = Some(backoff);
    let describe = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.6}"));
    r.message = format!(
        "{} {}: verified at {} point(s){}{}{}; ||K||_2 = {:.4}, fastest pole {:.4e}",
        options.objective.describe(options.method),
        if run.points.is_nominal() {
            "nominal"
        } else {
            "robust"
        },
        verified.points_checked,
        if parts.hinf_report {
            format!("; H-infinity bound {}", describe(gamma))
        } else {
            String::new()
        },
        if parts.h2_report {
            format!("; H2 bound {}", describe(h2_bound))
        } else {
            String::new()
        },
        if options.regions.is_empty() {
            String::new()
        } else {
            format!(
                "; every pole in {} (worst margin {:.3e})",
                options
                    .regions
                    .iter()
                    .map(|r| r.to_string())
                    .collect::<Vec<_>>()
                    .join(" and "),
                -r.multi_objective
                    .as_ref()
                    .and_then(|m| m.region_excess)
                    .unwrap_or(0.0)
            )
        },
        verified.gain_norm,
        verified.fastest_pole,
    );
    r.verified = Some(verified);
    r.k = Some(k);
    r.x = Some(c.x);
    Ok(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Spectrum;
    use crate::plant::examples::scalar_plant;
    use crate::plant::{PlantDirection, UncertainParameter};
    use crate::synth::{synthesize, Method, Silent, SynthStatus};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn options(objective: Objective, regions: Vec<Region>) -> SynthOptions {
        SynthOptions {
            objective,
            regions,
            backoff: 0.0,
            ..SynthOptions::default()
        }
    }

    /// Golden-section minimum of a unimodal `f` on `[lo, hi]`.
    fn golden(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> (f64, f64) {
        let r = (5f64.sqrt() - 1.0) / 2.0;
        let (mut c, mut d) = (hi - r * (hi - lo), lo + r * (hi - lo));
        for _ in 0..200 {
            if f(c) < f(d) {
                hi = d;
            } else {
                lo = c;
            }
            c = hi - r * (hi - lo);
            d = lo + r * (hi - lo);
        }
        let x = 0.5 * (lo + hi);
        (x, f(x))
    }

    /// The mixed LMI optimum of the scalar plant `x' = a x + w + b u`, `z = z2 = [x; u]`, by a
    /// second method: for `u = −k x` (closed loop `−σ`, `σ = b k − a > 0`, `m = 1 + k²`) and a
    /// common `X = x`, the H∞ LMI in the `g` form is `−2σx + 1 + m x²/g < 0` and the H2 one
    /// `Q > m x` with `x > 1/(2σ)`, so the objective is
    /// `J(k, x) = w∞ m x²/(2σx − 1) + w₂ m x` — convex in x, minimised by golden section in x
    /// inside a golden section in k.
    fn scalar_mixed_reference(a: f64, b: f64, w_inf: f64, w_2: f64) -> f64 {
        let inner = |k: f64| {
            let sigma = b * k - a;
            if sigma <= 0.0 {
                return f64::INFINITY;
            }
            let m = 1.0 + k * k;
            let j = |x: f64| w_inf * m * x * x / (2.0 * sigma * x - 1.0) + w_2 * m * x;
            let lo = 1.0 / (2.0 * sigma) * (1.0 + 1e-12);
            golden(j, lo, 50.0 / sigma).1
        };
        let k_min = a / b + 1e-9;
        golden(inner, k_min, k_min + 50.0).1
    }

    #[test]
    fn mixed_scalar_optimum_matches_the_second_method_to_1e6() {
        for (a, b) in [(-1.0, 1.0), (0.5, 2.0)] {
            for (w_inf, w_2) in [(1.0, 1.0), (1.0, 0.3), (0.2, 1.0)] {
                let plant = UncertainPlant::certain(scalar_plant(a, b));
                let o = options(
                    Objective::Mixed {
                        hinf_weight: w_inf,
                        h2_weight: w_2,
                    },
                    vec![],
                );
                let r = synthesize(&plant, &o, &mut Silent).unwrap();
                assert!(r.k.is_some(), "a={a} b={b}: {}", r.message);
                let m = r.multi_objective.unwrap();
                let (g, nu) = (m.hinf_bound_best.unwrap(), m.h2_bound_best.unwrap());
                let j = w_inf * g * g + w_2 * nu * nu;
                let reference = scalar_mixed_reference(a, b, w_inf, w_2);
                let rel = j / reference - 1.0;
                assert!(
                    (-1e-9..=1e-6).contains(&rel),
                    "a={a} b={b} w=({w_inf},{w_2}): J = {j}, reference {reference} ({rel:e})"
                );
                // The verified norms of the returned gain sit below the bounds.
                assert!(m.hinf_norm_worst.unwrap() <= m.hinf_bound.unwrap());
                assert!(m.h2_norm_worst.unwrap() <= m.h2_bound.unwrap() * (1.0 + 1e-9));
            }
        }
    }

    /// With one weight zero the mixed design is the pure one: the scalar plant's H2 optimum is
    /// `√P`, `P = (a + √(a² + b²))/b²` (the LQR Riccati equation `2aP − b²P² + 1 = 0`), and its
    /// H∞ optimum for a < 0 is `1/√(a² + b²)`.
    #[test]
    fn mixed_with_one_weight_zero_is_the_pure_design() {
        let (a, b) = (-1.0f64, 1.0f64);
        let plant = UncertainPlant::certain(scalar_plant(a, b));
        let h2_star = ((a + (a * a + b * b).sqrt()) / (b * b)).sqrt();
        let hinf_star = 1.0 / (a * a + b * b).sqrt();
        let only_h2 = Objective::Mixed {
            hinf_weight: 0.0,
            h2_weight: 1.0,
        };
        let r = synthesize(&plant, &options(only_h2, vec![]), &mut Silent).unwrap();
        assert!(r.multi_objective.is_some(), "{}", r.message);
        let nu = r.multi_objective.unwrap().h2_bound_best.unwrap();
        assert!(
            (nu / h2_star - 1.0).abs() < 1e-6,
            "ν = {nu}, √P = {h2_star}"
        );
        let only_hinf = Objective::Mixed {
            hinf_weight: 1.0,
            h2_weight: 0.0,
        };
        let r = synthesize(&plant, &options(only_hinf, vec![]), &mut Silent).unwrap();
        assert!(r.multi_objective.is_some(), "{}", r.message);
        let g = r.multi_objective.unwrap().hinf_bound_best.unwrap();
        assert!(
            (g / hinf_star - 1.0).abs() < 1e-6,
            "γ = {g}, γ* = {hinf_star}"
        );
        // H2 under an H∞ bound above γ*: the bound is met and ν lies between the pure optima.
        let bounded = Objective::H2UnderHinfBound {
            hinf_bound: 1.1 * hinf_star,
        };
        let r = synthesize(&plant, &options(bounded, vec![]), &mut Silent).unwrap();
        let m = r.multi_objective.unwrap();
        assert!(m.hinf_bound.unwrap() <= 1.1 * hinf_star * (1.0 + 1e-7));
        assert!(m.h2_bound.unwrap() >= h2_star * (1.0 - 1e-9));
    }

    fn random_box(seed: u64) -> UncertainPlant {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (n, nu) = (4, 2);
        let mut m = |r: usize, c: usize, s: f64| {
            DMatrix::from_fn(r, c, |_, _| s * rng.gen_range(-1.0..1.0))
        };
        let a = m(n, n, 2.0);
        let b2 = m(n, nu, 1.0);
        let b1 = m(n, 1, 1.0);
        let da = m(n, n, 0.05);
        let db = m(n, nu, 0.02);
        let mut c1 = DMatrix::zeros(n + nu, n);
        let mut d12 = DMatrix::zeros(n + nu, nu);
        for i in 0..n {
            c1[(i, i)] = 1.0;
        }
        for i in 0..nu {
            d12[(n + i, i)] = 1.0;
        }
        let nominal = Plant::new(a, b1, b2, c1, None, d12).unwrap();
        let params = vec![
            UncertainParameter {
                name: "p".into(),
                lo: -1.0,
                hi: 1.0,
                direction: PlantDirection {
                    a: Some(da),
                    ..Default::default()
                },
            },
            UncertainParameter {
                name: "q".into(),
                lo: -1.0,
                hi: 1.0,
                direction: PlantDirection {
                    b2: Some(db),
                    ..Default::default()
                },
            },
        ];
        UncertainPlant::new(nominal, params).unwrap()
    }

    /// The closed-loop poles at the nominal point and every vertex, computed from K alone.
    fn all_poles(plant: &UncertainPlant, k: &DMatrix<f64>) -> Vec<Complex64> {
        let mut poles = Spectrum::of(&plant.nominal.closed_loop(k).a)
            .unwrap()
            .eigenvalues;
        for v in plant.vertices() {
            poles.extend(Spectrum::of(&v.plant.closed_loop(k).a).unwrap().eigenvalues);
        }
        poles
    }

    #[test]
    fn every_region_alone_and_their_intersection_hold_at_every_vertex_of_random_boxes() {
        let regions = [
            vec![Region::parse("re<-1").unwrap()],
            vec![Region::parse("disk:-4,3").unwrap()],
            vec![Region::parse("sector:40").unwrap()],
            vec![Region::parse("imag<1.5").unwrap()],
            vec![
                Region::parse("re<-0.5").unwrap(),
                Region::parse("disk:-5,4.5").unwrap(),
                Region::parse("sector:45").unwrap(),
            ],
        ];
        for seed in [1, 2, 3] {
            let plant = random_box(seed);
            for set in &regions {
                for objective in [Objective::Place, Objective::Norm] {
                    for method in [Method::H2, Method::Hinf] {
                        if objective == Objective::Place && method == Method::H2 {
                            continue;
                        }
                        let o = SynthOptions {
                            method,
                            ..options(objective, set.clone())
                        };
                        let r = synthesize(&plant, &o, &mut Silent).unwrap();
                        let label = format!("seed {seed} {objective:?} {method:?} {set:?}");
                        assert!(
                            matches!(r.status, SynthStatus::Optimal | SynthStatus::Feasible),
                            "{label}: {:?} {} {:?}",
                            r.status,
                            r.message,
                            r.stats.statuses
                        );
                        let k = r.k.unwrap();
                        for p in all_poles(&plant, &k) {
                            for region in set {
                                assert!(region.contains(p), "{label}: pole {p} outside {region}");
                            }
                        }
                    }
                }
            }
        }
    }

    /// `x1' = −x1`, `x2' = 2 x2 + u`: the mode −1 is uncontrollable, so a region without −1
    /// cannot be met (infeasible, with the reason), and one containing it can.
    #[test]
    fn a_region_excluding_an_uncontrollable_mode_is_infeasible() {
        let a = DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, 2.0]);
        let b2 = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let b1 = DMatrix::identity(2, 2);
        let c1 = DMatrix::from_row_slice(3, 2, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let d12 = DMatrix::from_row_slice(3, 1, &[0.0, 0.0, 1.0]);
        let plant = UncertainPlant::certain(Plant::new(a, b1, b2, c1, None, d12).unwrap());
        let r = synthesize(
            &plant,
            &options(Objective::Place, vec![Region::parse("disk:-10,5").unwrap()]),
            &mut Silent,
        )
        .unwrap();
        assert_eq!(r.status, SynthStatus::Infeasible, "{}", r.message);
        assert!(r.message.contains("uncontrollable mode"), "{}", r.message);
        let r = synthesize(
            &plant,
            &options(
                Objective::Place,
                vec![Region::parse("disk:-3,2.5").unwrap()],
            ),
            &mut Silent,
        )
        .unwrap();
        assert!(r.k.is_some(), "{}", r.message);
        for p in all_poles(&plant, r.k.as_ref().unwrap()) {
            assert!((p + 3.0).norm() < 2.5, "{p}");
        }
    }
}
