//! The H∞ and stabilisability SDPs as the drivers pose them: every one strictly feasible and
//! bounded by construction, so that Clarabel's answer decides its question.
//!
//! With `F_i(X, Y, γ)` the bounded-real matrix of vertex i ([`bounded_real_matrix`]), a trace
//! bound `tr X ≤ R` ([`TRACE_BOUND`] per state, in the solver's coordinates) on every problem,
//! and ε the strictness margin:
//!
//! ```text
//!   Margin { γ }        max t  s.t. F_i(X, Y, γ) ⪯ −t W,  X ⪰ εI,  W = diag(w I_n, I, I)
//!   Level { γ }         max t  s.t. F_i(X, Y, γ) ⪯ −t W,  X ⪰ tI
//!   MinGain { γ, x₀ }   min μ  s.t. F_i(X, Y, γ) ⪯ −εI,   X ⪰ x₀I,  [[μI, Y], [Yᵀ, X]] ⪰ 0
//!   GainBounded { x₀, κ } min γ s.t. F_i ⪯ −εI,  X ⪰ xI,  [[κxI, Yᵀ], [Y, κxI]] ⪰ 0,  x ≥ x₀
//! ```
//!
//! * `Margin` is feasible for every γ (t very negative), and bounded: `t ≤ γ` (the `−γI` blocks).
//!   Its optimum `t* > 0` exactly when γ is achievable with `tr X < R` (then the solution,
//!   checked at every point, is the certificate); `t* < 0` says it is not, and the dual of the
//!   SDP is then the infeasibility proof ([`super::dual_bound`]). t* is concave in γ with slope
//!   `c_J / tr Z` (the dual weight on the γ-blocks), so the dual bound `γ − t*/c_J` is the Newton
//!   step towards the root. The strictness ε of `X ⪰ εI` stays fixed: with `X ⪰ tI` the slope
//!   would be that of λ_min(X), far flatter (the TWIP: Newton steps of 1e-6 at 7e-3 below γ*).
//! * `Level` is the bisection's feasibility question (`feasp`-style): the same sign rule, but the
//!   floor of X is the margin itself, so the optimum is the point of the feasible set farthest
//!   from both boundaries rather than one with X on its floor εI along the directions the
//!   performance blocks would shrink. With the floor fixed, the TWIP's optimum had cond(X) ~1e8
//!   at every γ and Clarabel ended "almost solved" even at 9 × γ*; with `X ⪰ tI` the nominal
//!   TWIP's levels are solved (`tests/synth_twip.rs`). Its t* is flatter in γ, so it is a poor
//!   Newton step — the dual search and the certifying solves keep `Margin`. Near γ* (or with the
//!   trace bound active) a negative t* is not reliable; the bisection acts on it only through
//!   the repaired dual (`src/synth/hinf.rs`).
//! * `MinGain`: `Y X⁻¹ Yᵀ = K X Kᵀ ⪯ μI` with `X ⪰ x₀I` gives `‖K‖₂ ≤ √(μ / x₀)`; `GainBounded`:
//!   `‖Y‖₂ ≤ κ x` with `X ⪰ xI` gives `‖K‖₂ = ‖Y X⁻¹‖₂ ≤ κ`; the floor x is a variable (both
//!   constraints are jointly linear in (X, Y, x)), so the bound does not depend on a guessed
//!   scale of X (a fixed x₀ taken from a nearly singular X at γ* made it infeasible for every
//!   γ: the double integrator of `examples/nominal_design_in_code.rs`).
//!
//! Stabilisability (homogeneous in (X, Y)): `max t` s.t. `A_i X + X A_iᵀ + 2αX + B2_i Y + Yᵀ B2_iᵀ
//! ⪯ −tI`, `X ⪰ tI`, `tr X = 1` (so `t ≤ 1/n`): `t* > 0` exactly when the points are
//! quadratically stabilisable (with decay rate α).

use super::formulation::{bounded_real_matrix, closed_loop_lyapunov, FormulationError};
use crate::lmi::{
    AffineForm, AffineMatrix, LmiId, LmiProblem, MatrixVar, ScalarVar, Solution, SymmetricVar,
    Variable,
};
use crate::plant::Plant;

/// The trace bound `tr X ≤ TRACE_BOUND · n` of every H∞ SDP, in the solver's coordinates. Far
/// above the certificates of the plants tried (balanced data, tr X of order 1 … 1e4); when it is
/// active, the dual bound of a `Margin` solve does not certify infeasibility and the level is
/// reported as undecided rather than infeasible.
pub const TRACE_BOUND: f64 = 1e4;

/// The weight w of the state block in the margin SDP's `F ⪯ −t diag(w I_n, I, I)`. The
/// decision (sign of t*) does not depend on it; its slope in γ does, `c_J / (w tr Z11 + c_J)`:
/// with w = 1 most of the dual weight sits on the state block and t* is too flat near γ* to be
/// resolved above the solver's tolerance (the TWIP: slope 3e-3, γ* resolved to 5e-4 only).
pub const MARGIN_STATE_WEIGHT: f64 = 1e-2;

/// Which H∞ SDP to pose (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HinfGoal {
    Margin { gamma: f64 },
    Level { gamma: f64 },
    MinGain { gamma: f64, x_floor: f64 },
    GainBounded { x_floor: f64, max_gain: f64 },
}

impl HinfGoal {
    /// γ when it is fixed in this SDP.
    pub fn fixed_gamma(&self) -> Option<f64> {
        match *self {
            HinfGoal::GainBounded { .. } => None,
            HinfGoal::Margin { gamma }
            | HinfGoal::Level { gamma }
            | HinfGoal::MinGain { gamma, .. } => Some(gamma),
        }
    }
}

/// A posed H∞ SDP with its handles.
#[derive(Debug, Clone)]
pub struct HinfProgram {
    pub problem: LmiProblem,
    pub x: SymmetricVar,
    pub y: MatrixVar,
    /// γ as a variable (`GainBounded`), else `None`.
    pub gamma_var: Option<ScalarVar>,
    /// The objective's scalar (t or μ), or the floor x of `GainBounded`, if any.
    pub scalar: Option<ScalarVar>,
    /// One bounded-real LMI per plant, in order.
    pub vertex_lmis: Vec<LmiId>,
    pub goal: HinfGoal,
}

impl HinfProgram {
    /// γ in a solution.
    pub fn gamma(&self, sol: &Solution) -> f64 {
        match (self.gamma_var, self.goal.fixed_gamma()) {
            (Some(v), _) => sol.scalar(&v),
            (None, Some(g)) => g,
            (None, None) => f64::NAN,
        }
    }

    /// The scalar of the goal in a solution (t, μ, or the floor x of `GainBounded`).
    pub fn scalar_value(&self, sol: &Solution) -> Option<f64> {
        self.scalar.map(|v| sol.scalar(&v))
    }
}

fn one_by_one(f: AffineForm) -> AffineMatrix {
    AffineMatrix::from_forms(1, 1, vec![f])
}

/// Poses `goal` over `plants` (all of the same dimensions) with strictness margin `margin` and
/// decay rate `decay_rate`.
pub fn hinf_program(
    plants: &[&Plant],
    goal: HinfGoal,
    margin: f64,
    decay_rate: f64,
) -> Result<HinfProgram, FormulationError> {
    let first = plants.first().ok_or(FormulationError::NoVertices)?;
    let (n, nu) = (first.n_states(), first.n_inputs());
    let mut problem = LmiProblem::new();
    let x = problem.symmetric(n);
    let y = problem.matrix(nu, n);
    let (xe, ye) = (x.expr(), y.expr());
    let mut gamma_var = None;
    let mut scalar = None;
    let gamma_form = match goal.fixed_gamma() {
        Some(g) => {
            if !(g.is_finite() && g > 0.0) {
                return Err(FormulationError::InvalidOption {
                    field: "gamma",
                    value: g,
                    expected: "a finite number > 0",
                });
            }
            AffineForm::constant(g)
        }
        None => {
            let g = problem.scalar();
            gamma_var = Some(g);
            g.form()
        }
    };
    // The strictness of the vertex LMIs and the floor of X: fixed, or the margin variable t.
    let (lmi_margin, x_floor) = match goal {
        HinfGoal::Margin { .. } => {
            let t = problem.scalar();
            scalar = Some(t);
            (None, AffineForm::constant(margin))
        }
        HinfGoal::Level { .. } => {
            let t = problem.scalar();
            scalar = Some(t);
            (None, t.form())
        }
        HinfGoal::MinGain { x_floor, .. } => {
            (Some(margin), AffineForm::constant(x_floor.max(margin)))
        }
        HinfGoal::GainBounded { x_floor, .. } => {
            let floor = problem.scalar();
            scalar = Some(floor);
            let above = floor
                .form()
                .plus(&AffineForm::constant(-x_floor.max(margin)));
            problem.add_positive(one_by_one(above), 0.0)?;
            (Some(margin), floor.form())
        }
    };
    let mut vertex_lmis = Vec::with_capacity(plants.len());
    for p in plants {
        let f = bounded_real_matrix(p, &xe, &ye, &gamma_form, decay_rate)?;
        let id = match (lmi_margin, scalar) {
            (Some(eps), _) => problem.add_negative(f, eps)?,
            (None, Some(t)) => {
                // F ⪯ −t W with W = diag(w I_n, I, I) (see MARGIN_STATE_WEIGHT).
                let size = f.nrows();
                let w = MARGIN_STATE_WEIGHT;
                let mut weights = vec![AffineForm::constant(0.0); size * size];
                for k in 0..size {
                    let wk = if k < n { w } else { 1.0 };
                    weights[k * size + k] = t.form().scaled(wk);
                }
                let tw = AffineMatrix::from_forms(size, size, weights);
                problem.add_negative(f.plus(&tw)?, 0.0)?
            }
            (None, None) => unreachable!("the margin problem has its variable"),
        };
        vertex_lmis.push(id);
    }
    problem.add_positive(xe.minus(&AffineMatrix::identity_times(n, &x_floor))?, 0.0)?;
    let bound = AffineForm::constant(TRACE_BOUND * n as f64).plus(&xe.trace().scaled(-1.0));
    problem.add_positive(one_by_one(bound), 0.0)?;
    match goal {
        HinfGoal::Margin { .. } | HinfGoal::Level { .. } => {
            problem.minimize(scalar.expect("objective scalar").form().scaled(-1.0))?
        }
        HinfGoal::MinGain { .. } => {
            let mu = problem.scalar();
            scalar = Some(mu);
            let top = AffineMatrix::identity_times(nu, &mu.form());
            let yt = ye.transpose();
            let block =
                AffineMatrix::blocks(&[vec![Some(&top), Some(&ye)], vec![Some(&yt), Some(&xe)]])?;
            problem.add_positive(block, 0.0)?;
            problem.minimize(mu.form())?;
        }
        HinfGoal::GainBounded { max_gain, .. } => {
            let k = x_floor.scaled(max_gain);
            let top = AffineMatrix::identity_times(n, &k);
            let bottom = AffineMatrix::identity_times(nu, &k);
            let yt = ye.transpose();
            let block = AffineMatrix::blocks(&[
                vec![Some(&top), Some(&yt)],
                vec![Some(&ye), Some(&bottom)],
            ])?;
            problem.add_positive(block, 0.0)?;
            problem.minimize(gamma_form)?;
        }
    }
    Ok(HinfProgram {
        problem,
        x,
        y,
        gamma_var,
        scalar,
        vertex_lmis,
        goal,
    })
}

/// The quadratic-stabilisability margin SDP (see the module docs).
#[derive(Debug, Clone)]
pub struct StabilizabilityProgram {
    pub problem: LmiProblem,
    pub x: SymmetricVar,
    pub y: MatrixVar,
    pub t: ScalarVar,
    /// The Lyapunov LMIs `L_i + tI ⪯ 0`, one per plant, in order (their duals are the
    /// infeasibility certificate when `t* < 0`).
    pub lyapunov: Vec<LmiId>,
}

pub fn stabilizability_program(
    plants: &[&Plant],
    decay_rate: f64,
) -> Result<StabilizabilityProgram, FormulationError> {
    let first = plants.first().ok_or(FormulationError::NoVertices)?;
    let (n, nu) = (first.n_states(), first.n_inputs());
    let mut problem = LmiProblem::new();
    let x = problem.symmetric(n);
    let y = problem.matrix(nu, n);
    let t = problem.scalar();
    let (xe, ye) = (x.expr(), y.expr());
    let ti = AffineMatrix::identity_times(n, &t.form());
    let mut lyapunov = Vec::with_capacity(plants.len());
    for p in plants {
        let l = closed_loop_lyapunov(p, &xe, &ye, decay_rate)?;
        lyapunov.push(problem.add_negative(l.plus(&ti)?, 0.0)?);
    }
    problem.add_positive(xe.minus(&ti)?, 0.0)?;
    problem.add_equality(xe.trace().plus(&AffineForm::constant(-1.0)))?;
    problem.minimize(t.form().scaled(-1.0))?;
    Ok(StabilizabilityProgram {
        problem,
        x,
        y,
        t,
        lyapunov,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lmi::{SolveStatus, SolverSettings};
    use crate::plant::examples::scalar_plant;
    use crate::synth::dual_bound::hinf_dual_bound;

    /// The margin problem decides both sides of a closed-form γ*: the scalar plant
    /// `x' = a x + w + b u`, `z = [x; u]` has `γ* = 1/√(a²+b²)` for a < 0 and `1/b` for a ≥ 0
    /// (not attained). Just above γ*: t* > 0 and the solution is a certificate; just below:
    /// t* < 0, and the repaired dual proves γ infeasible (its bound is at least γ).
    #[test]
    fn margin_problem_decides_just_below_and_above_the_closed_form() {
        for (a, b, gamma_star) in [
            (-1.0, 1.0, 0.5f64.sqrt()),
            (-0.5, 2.0, 1.0 / 4.25f64.sqrt()),
        ] {
            let plant = scalar_plant(a, b);
            for (factor, feasible) in [(1.001, true), (1.02, true), (0.999, false), (0.98, false)] {
                let gamma = gamma_star * factor;
                let prog = hinf_program(&[&plant], HinfGoal::Margin { gamma }, 1e-7, 0.0).unwrap();
                let sol = prog.problem.solve(&SolverSettings::default()).unwrap();
                assert_eq!(sol.status, SolveStatus::Solved, "a={a} γ={gamma}");
                let t = prog.scalar_value(&sol).unwrap();
                if feasible {
                    assert!(t > 0.0, "a={a} γ={gamma}: t* = {t}");
                    let x = sol.value(&prog.x)[(0, 0)];
                    let k = -sol.value(&prog.y)[(0, 0)] / x;
                    let norm = (1.0 + k * k).sqrt() / (b * k - a);
                    assert!(norm < gamma, "a={a}: ‖T‖ = {norm} ≥ γ = {gamma}");
                } else {
                    assert!(t < 0.0, "a={a} γ={gamma}: t* = {t}");
                    let duals: Vec<_> = prog
                        .vertex_lmis
                        .iter()
                        .map(|id| sol.dual(*id).unwrap())
                        .collect();
                    let bound = hinf_dual_bound(&[&plant], &duals, 0.0).unwrap();
                    assert!(
                        bound.gamma >= gamma && bound.gamma <= gamma_star,
                        "a={a} γ={gamma}: dual bound {} should prove it (γ* {gamma_star})",
                        bound.gamma
                    );
                }
            }
        }
    }

    /// The sign level (`Level`, `X ⪰ tI`) decides the same closed form as the margin problem:
    /// t* > 0 and a certificate just above γ*, t* < 0 just below, and its optimum keeps X at or
    /// above t* (the floor is the margin itself, not a fixed ε).
    #[test]
    fn sign_level_decides_just_below_and_above_the_closed_form() {
        for (a, b, gamma_star) in [
            (-1.0, 1.0, 0.5f64.sqrt()),
            (-0.5, 2.0, 1.0 / 4.25f64.sqrt()),
            (1.0, 2.0, 0.5),
        ] {
            let plant = scalar_plant(a, b);
            for (factor, feasible) in [(1.001, true), (1.02, true), (0.999, false), (0.98, false)] {
                let gamma = gamma_star * factor;
                let prog = hinf_program(&[&plant], HinfGoal::Level { gamma }, 1e-7, 0.0).unwrap();
                let sol = prog.problem.solve(&SolverSettings::default()).unwrap();
                assert_eq!(sol.status, SolveStatus::Solved, "a={a} γ={gamma}");
                let t = prog.scalar_value(&sol).unwrap();
                let x = sol.value(&prog.x)[(0, 0)];
                assert!(x >= t - 1e-9, "a={a} γ={gamma}: X = {x} below t* = {t}");
                if feasible {
                    assert!(t > 0.0, "a={a} γ={gamma}: t* = {t}");
                    let k = -sol.value(&prog.y)[(0, 0)] / x;
                    let norm = (1.0 + k * k).sqrt() / (b * k - a);
                    assert!(
                        b * k > a && norm < gamma,
                        "a={a}: ‖T‖ = {norm} ≥ γ = {gamma}"
                    );
                } else {
                    assert!(t < 0.0, "a={a} γ={gamma}: t* = {t}");
                }
            }
        }
    }

    #[test]
    fn stabilizability_margin_has_the_sign_of_the_closed_form() {
        // x' = a x + b u with decay α: stabilisable iff b ≠ 0 (t* > 0); with b = 0 iff a + α < 0,
        // and then t* = −2(a + α)/1 · (x = 1) capped by X ⪰ tI: t* = min(−2(a+α), 1).
        let cases = [
            (1.0, 1.0, 0.0, true),
            (1.0, 0.0, 0.0, false),
            (-1.0, 0.0, 0.5, true),
            (-1.0, 0.0, 2.0, false),
        ];
        for (a, b, alpha, stabilizable) in cases {
            let plant = scalar_plant(a, b);
            let prog = stabilizability_program(&[&plant], alpha).unwrap();
            let sol = prog.problem.solve(&SolverSettings::default()).unwrap();
            assert_eq!(sol.status, SolveStatus::Solved);
            let t = sol.scalar(&prog.t);
            assert_eq!(t > 0.0, stabilizable, "a={a} b={b} α={alpha}: t* = {t}");
            if b == 0.0 {
                assert!((t - (-2.0 * (a + alpha)).min(1.0)).abs() < 1e-6, "t* = {t}");
            }
        }
    }
}
