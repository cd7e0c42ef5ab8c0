//! One synthesis run's state and its basic step: solve an LMI problem on the active points in the
//! current coordinates, map the answer back, check every design point, grow the active set until
//! all hold (the exact active-vertex strategy).

use super::certificate::{hinf_residuals, violations, worst};
use super::coordinates::Coordinates;
use super::error::SynthError;
use super::formulation::{closed_loop_lyapunov, hinf_lmis, FormulationOptions, GammaSpec};
use super::margin::stabilizability_program;
use super::observer::SynthObserver;
use super::options::{SynthOptions, VertexStrategy};
use super::result::SolverStats;
use super::vertex_set::{ActiveSet, DesignPoints};
use crate::lmi::{
    AffineForm, AffineMatrix, KktSolver, LmiProblem, Solution, SolveStatus, SolverSettings,
    Variable,
};

/// Largest `states × active design points` at which a failed faer solve is retried with QDLDL
/// (see [`Run::solve_with_retry`]).
pub const QDLDL_RETRY_MAX_STATES: usize = 16;

/// Largest condition number of a certificate's X (in the run's base coordinates) for its centre to
/// count as well conditioned (see [`Run::conditioned_coords`]).
pub const WELL_CONDITIONED_CENTER: f64 = 1e8;
use super::infeasibility_proof::{self, StabilizabilityProof};
use crate::lmi::LmiId;
use crate::plant::Plant;
use nalgebra::DMatrix;

/// A certificate in the original coordinates that holds at every design point.
#[derive(Debug, Clone, PartialEq)]
pub struct Certificate {
    pub x: DMatrix<f64>,
    pub y: DMatrix<f64>,
    /// The γ level the LMIs were solved (and checked) at.
    pub gamma: f64,
    /// Worst LMI eigenvalue over every design point (< 0).
    pub worst_residual: f64,
    pub solver_status: SolveStatus,
}

/// What one γ level (or one extra-objective solve) came to.
#[derive(Debug, Clone, PartialEq)]
pub enum LevelOutcome {
    /// A certificate verified at every design point.
    Feasible(Certificate),
    /// Infeasible on the active subset, hence on the whole set.
    Infeasible {
        /// For the H∞/H2 level SDPs: Clarabel returned a primal infeasibility certificate (not
        /// merely "almost"). For the stabilisability SDPs: the verdict's dual certificate passed
        /// the independent check, and the proof is in [`Run::stabilizability_proof`].
        certified: bool,
    },
    /// No usable answer (numerical failure, iteration limit, or a solution that fails its own check).
    Failed(SolveStatus),
}

/// An extra objective for the final, conditioning solves at a fixed γ (stated in the original
/// coordinates, through the linear maps `X = T⁻¹ X̃ T⁻ᵀ`, `Y = Ỹ T⁻ᵀ`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LevelObjective {
    /// Pure feasibility (or `min γ` when γ is a variable).
    None,
    /// Maximise `s` subject to `X̃ ⪰ s I` in the current coordinates (`X ⪰ s X₀` relative to the
    /// centre X₀): push X away from the boundary of the feasible set.
    MaxMinEigX,
    /// Minimise `μ` subject to `K X Kᵀ ⪯ μ I` (as `[[μI, Y], [Yᵀ, X]] ⪰ 0`) and `X ⪰ x_floor I`,
    /// so `‖K‖₂ ≤ √(μ / x_floor)`.
    MinYNorm {
        /// The floor `x₀` of `X ⪰ x₀ I`.
        x_floor: f64,
    },
}

/// The verdict of a driver's check on one solution over the active points.
pub enum Check<T> {
    /// The answer stands (it holds at every point, or it decides the question on the subset).
    Done(T),
    /// These points (index, violation) fail: add them and solve again.
    Violated(Vec<(u64, f64)>),
}

/// What [`Run::solve_active`] came to.
pub enum Active<T> {
    /// The check accepted the solution.
    Done(T),
    /// Clarabel's infeasibility status on the active points (the solver's claim, no proof).
    Infeasible(SolveStatus),
    /// No solution, or violations only at points that are active already (an inaccurate answer).
    Failed(SolveStatus),
}

/// The state of one synthesis: the design points, the active set, the coordinates of the SDPs,
/// statistics and notes; its methods solve one level or one SDP each, the drivers own the loops.
pub struct Run<'a, 'o> {
    /// The design points (the vertices, or the nominal point).
    pub points: DesignPoints<'a>,
    /// The options of the synthesis.
    pub options: &'a SynthOptions,
    /// The vertices the SDPs carry (active-vertex strategy).
    pub active: ActiveSet,
    /// The state coordinates of the next SDPs.
    pub coords: Coordinates,
    /// The coordinates of the first SDPs, of the stabilisability tests and of the lower-bound
    /// certificates: the plant's own, until [`Run::adopt_balanced_coordinates`].
    pub base_coords: Coordinates,
    /// The balanced coordinates of the plant data ([`Coordinates::balanced`]); `None` when
    /// balancing would change the data too little to be worth a retry.
    pub balanced: Option<Coordinates>,
    /// The Clarabel settings of the next solves (the options' own, except while polishing).
    pub solver: SolverSettings,
    /// The last centre whose X had `cond(X) ≤` [`WELL_CONDITIONED_CENTRE`]. Bisection recentres
    /// at ever more singular X (which is what lets it approach γ*), but a centre at a nearly
    /// singular X (at γ*, where the optimal gains blow up) makes `T = X^{-1/2}` so ill-conditioned
    /// that a solve *above* γ* can fail for bad scaling alone (COMPleib DIS3: every back-off solve
    /// failed in the centre at cond(X) = 5e9). The back-off solves fall back to this centre.
    pub conditioned_coords: Coordinates,
    /// Work done so far.
    pub stats: SolverStats,
    /// Remarks for the result.
    pub notes: Vec<super::Note>,
    /// Progress and trace output.
    pub observer: &'o mut dyn SynthObserver,
    /// γ of the last SDP that returned a solution, verified or not (a hint for bracketing).
    pub last_gamma: Option<f64>,
    /// The last infeasibility proof of quadratic stabilisability that passed the independent
    /// check ([`super::infeasibility_proof`]); a `LevelOutcome::Infeasible { certified: true }`
    /// from the stabilisability SDPs always comes with it.
    pub stabilizability_proof: Option<StabilizabilityProof>,
    /// The factor σ on the performance output in the SDPs (the H2 drivers, `src/synth/h2.rs`
    /// and `src/synth/vertex_lyapunov.rs`, near the edge of stabilisability), so that a large
    /// H2 level is of order one in the SDP; 1 unless the driver sets it. The levels the drivers
    /// report are always those of the unscaled plant.
    pub output_scale: f64,
    /// The H∞ bisection's γ normalisation `c`: its bounded-real level SDPs ([`Run::hinf_level`]; not
    /// the margin SDPs, whose repaired duals came out weaker on the scaled plants: COMPleib TG1
    /// and AGS lost their bounds) pose the plants with the
    /// performance channel scaled by `√c` ([`Plant::with_scaled_performance_channel`]) and the
    /// level `c γ`, so that the levels near the optimum are of order one in the SDP (COMPleib
    /// AC7, γ* = 0.0197: the bisection's levels decide to within 5e-4 of γ* at c = 64, to
    /// 1.2e-3 at c = 1). The same `(X, Y)` certify γ for the unscaled plants, so certificates,
    /// checks and reported levels are unchanged in meaning. A power of four (`√c` a power of
    /// two: the scaling is exact); 1 unless the driver sets it ([`hinf_gamma_scale_for`]).
    pub hinf_gamma_scale: f64,
    /// What the H∞ bisection's sign levels have decided so far (`src/synth/hinf.rs`).
    pub sign_levels: SignLevels,
}

/// The decided sign levels of an H∞ bisection: `(γ, t*)` of the highest level its repaired dual
/// proved infeasible and of the lowest with a certificate (`t* > 0`) — the chord's ends, a step
/// proposal only — and the best repaired dual bound of any sign level.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SignLevels {
    pub below: Option<(f64, f64)>,
    pub above: Option<(f64, f64)>,
    /// A certified lower bound on γ over the LMIs.
    pub bound: Option<super::dual_bound::DualBound>,
}

/// The power of four nearest (in ratio) to `1/γ`: the [`Run::hinf_gamma_scale`] that puts the
/// level `γ` at order one in the SDP; 1 for a γ outside `[1e-3, 1e3]` (or not finite). Near
/// γ* = 0 the optimum is a singular limit, and scaling the performance channel by `1/√γ` there
/// spoils the data instead (COMPleib AC9, γ ≈ 6e-9: `gamma_best` 2.6e-7 against 2.1e-8
/// unscaled; ROC5, γ ≈ 4e-5: no verified gain against 4.9e-5).
pub fn hinf_gamma_scale_for(gamma: f64) -> f64 {
    if !(1e-3..=1e3).contains(&gamma) {
        return 1.0;
    }
    let k = (-gamma.log2() / 2.0).round();
    4f64.powi(k as i32)
}

impl<'a, 'o> Run<'a, 'o> {
    /// A run over `points` with no SDP solved yet.
    pub fn new(
        points: DesignPoints<'a>,
        options: &'a SynthOptions,
        observer: &'o mut dyn SynthObserver,
    ) -> Self {
        let active = match options.vertices {
            VertexStrategy::All => ActiveSet::all(&points),
            VertexStrategy::Active => ActiveSet::initial(&points),
        };
        let n = points.uncertain_plant().nominal.n_states();
        let balanced = Coordinates::balanced(points.uncertain_plant());
        Run {
            points,
            options,
            active,
            coords: Coordinates::identity(n),
            base_coords: Coordinates::identity(n),
            balanced,
            solver: options.solver.clone(),
            conditioned_coords: Coordinates::identity(n),
            stats: SolverStats::default(),
            notes: Vec::new(),
            observer,
            last_gamma: None,
            stabilizability_proof: None,
            output_scale: 1.0,
            hinf_gamma_scale: 1.0,
            sign_levels: SignLevels::default(),
        }
    }

    /// The active plants in the current coordinates.
    pub fn active_plants(&self) -> Vec<Plant> {
        self.active
            .indices()
            .iter()
            .map(|&i| self.coords.plant(&self.points.plant(i)))
            .collect()
    }

    /// The active plants as the SDPs pose them: in the current coordinates, with the outputs
    /// scaled by [`Run::output_scale`] (exact when it is 1).
    pub fn posed_active_plants(&self) -> Vec<Plant> {
        self.active_plants()
            .into_iter()
            .map(|p| p.with_scaled_outputs(self.output_scale))
            .collect()
    }

    /// Solves `problem`, telling the observer and counting. With a deadline
    /// ([`SynthOptions::deadline`]) Clarabel gets the time left as its `time_limit` (or its own
    /// limit, if smaller); once the deadline has passed the SDP is not run and the answer is a
    /// [`SolveStatus::TimeLimit`] solution without values, which the drivers treat like any
    /// other failed solve. Both cases count in `stats.deadline_hits`.
    pub fn solve(&mut self, label: &str, problem: &LmiProblem) -> Result<Solution, SynthError> {
        let settings = self.solver.clone();
        self.solve_with(label, problem, settings)
    }

    /// [`Self::solve`] with explicit Clarabel settings (the deadline still applies).
    fn solve_with(
        &mut self,
        label: &str,
        problem: &LmiProblem,
        settings: SolverSettings,
    ) -> Result<Solution, SynthError> {
        // A cancelled run (`SynthObserver::cancelled`) calls Clarabel no more.
        if self.observer.cancelled() {
            return Ok(problem.not_solved(SolveStatus::NotSolved));
        }
        let mut settings = settings;
        let mut budget_binds = false;
        if let Some(deadline) = self.options.deadline {
            let left = deadline
                .saturating_duration_since(std::time::Instant::now())
                .as_secs_f64();
            if left <= 0.0 {
                self.stats.deadline_hits += 1;
                return Ok(problem.not_solved(SolveStatus::TimeLimit));
            }
            budget_binds = settings.time_limit.is_none_or(|t| left < t);
            if budget_binds {
                settings.time_limit = Some(left);
            }
        }
        self.observer.before_solve(label, problem, &settings);
        let sol = problem.solve(&settings).map_err(SynthError::Solve)?;
        if budget_binds && sol.status == SolveStatus::TimeLimit {
            self.stats.deadline_hits += 1;
        }
        self.stats
            .record(sol.status, sol.iterations, sol.solve_time);
        self.observer
            .after_solve(label, sol.status, sol.iterations, sol.solve_time);
        Ok(sol)
    }

    /// Runs `f` with the Clarabel settings of the next solves changed by `change`, and restores
    /// them afterwards (whatever `f` returns).
    pub fn with_solver<R>(
        &mut self,
        change: impl FnOnce(&mut SolverSettings),
        f: impl FnOnce(&mut Self) -> R,
    ) -> R {
        let saved = self.solver.clone();
        change(&mut self.solver);
        let out = f(self);
        self.solver = saved;
        out
    }

    /// [`Self::solve`], and when Clarabel fails (no solution and no infeasibility verdict) with
    /// faer's KKT factorisation on a problem with at most [`QDLDL_RETRY_MAX_STATES`] states ×
    /// active points, once more with QDLDL. Near the optimal γ the KKT systems are nearly singular, and QDLDL's
    /// factorisation (with Clarabel's iterative refinement) often reaches a verdict where faer's
    /// does not (COMPleib AC7 at γ within 1 % of γ*: faer NumericalError, QDLDL infeasibility
    /// certificate). On larger problems QDLDL is too slow on the dense PSD blocks to be worth it.
    pub fn solve_with_retry(
        &mut self,
        label: &str,
        problem: &LmiProblem,
        n_states: usize,
    ) -> Result<Solution, SynthError> {
        let first = self.solve(label, problem)?;
        if first.status.has_solution()
            || first.status.is_infeasible()
            || self.solver.kkt_solver != KktSolver::Faer
            || n_states * self.active.len() > QDLDL_RETRY_MAX_STATES
        {
            return Ok(first);
        }
        let retry_settings = SolverSettings {
            kkt_solver: KktSolver::Qdldl,
            ..self.solver.clone()
        };
        self.solve_with(&format!("{label} (retry: qdldl)"), problem, retry_settings)
    }

    /// Adds the worst violated points to the active set; false when all violations were active
    /// already (then the solver's answer itself is inaccurate).
    pub fn grow(&mut self, violated: &[(u64, f64)]) -> bool {
        let added = self.active.add_worst(violated, self.options.active_batch);
        if added.is_empty() {
            return false;
        }
        self.observer.vertices_added(&added, self.active.len());
        true
    }

    /// The exact active-vertex strategy, once for every SDP of the drivers: `build` poses the SDP
    /// on the active plants (in [`Run::coords`]); after each solve with a solution, `check`
    /// judges it at every design point — [`Check::Done`] ends the loop, [`Check::Violated`] adds
    /// the worst violated points and solves again.
    pub fn solve_active<B, T>(
        &mut self,
        label: &str,
        mut build: impl FnMut(&[&Plant]) -> Result<(LmiProblem, B), SynthError>,
        check: impl FnMut(&mut Self, &B, &Solution, &[&Plant]) -> Check<T>,
    ) -> Result<Active<T>, SynthError> {
        self.solve_active_at(label, |_, plants| build(plants), check)
    }

    /// [`Self::solve_active`] with the active points' indices passed to `build` beside their
    /// plants (for SDPs that need more data of each point than its plant).
    pub fn solve_active_at<B, T>(
        &mut self,
        label: &str,
        mut build: impl FnMut(&[u64], &[&Plant]) -> Result<(LmiProblem, B), SynthError>,
        mut check: impl FnMut(&mut Self, &B, &Solution, &[&Plant]) -> Check<T>,
    ) -> Result<Active<T>, SynthError> {
        loop {
            let plants = self.active_plants();
            let refs: Vec<&Plant> = plants.iter().collect();
            let indices = self.active.indices().to_vec();
            let (problem, handles) = build(&indices, &refs)?;
            let sol = self.solve(label, &problem)?;
            if sol.status.is_infeasible() {
                return Ok(Active::Infeasible(sol.status));
            }
            if !sol.status.has_solution() {
                return Ok(Active::Failed(sol.status));
            }
            match check(self, &handles, &sol, &refs) {
                Check::Done(t) => return Ok(Active::Done(t)),
                Check::Violated(v) => {
                    if !self.grow(&v) {
                        return Ok(Active::Failed(sol.status));
                    }
                }
            }
        }
    }

    /// Switches every later SDP to the balanced coordinates ([`Coordinates::balanced`]); false
    /// when they are adopted already or equal the plant's own. The drivers call this when the
    /// first SDPs fail in the plant's own coordinates: on data in badly scaled physical units
    /// (COMPleib DLR2, JE2: |A_ij| up to 1.9e4 and 9.2e5 against eigenvalues below 140 and 330)
    /// Clarabel fails at every level there and converges after balancing, while on the TWIP the
    /// plant's own coordinates give the better solves (the balanced ones failed every robust H2
    /// SDP), so balancing is a remedy, not the default.
    pub fn adopt_balanced_coordinates(&mut self) -> bool {
        let Some(b) = self.balanced.clone() else {
            return false;
        };
        if self.base_coords == b {
            return false;
        }
        self.coords = b.clone();
        self.conditioned_coords = b.clone();
        self.base_coords = b;
        true
    }

    /// Moves the coordinates so that the certificate's X becomes the identity — only for a
    /// cleanly solved SDP: an "almost solved" X sits on the boundary and makes a poor centre.
    /// Centres with `cond(X) ≤` [`WELL_CONDITIONED_CENTRE`] are also kept as
    /// [`Run::conditioned_coords`].
    pub fn recenter(&mut self, cert: &Certificate) {
        if !self.options.recenter || cert.solver_status != SolveStatus::Solved {
            return;
        }
        let Some(c) = Coordinates::centered_at(&cert.x) else {
            return;
        };
        // Conditioning is judged in the balanced coordinates: the original ones may be badly
        // scaled for reasons that have nothing to do with γ (units).
        let t = &self.base_coords.t;
        let eig = (t * &cert.x * t.transpose()).symmetric_eigen().eigenvalues;
        if eig.max() <= WELL_CONDITIONED_CENTER * eig.min() {
            self.conditioned_coords = c.clone();
        }
        self.coords = c;
    }

    /// The H∞ bounded-real LMIs at `gamma` (fixed or minimised) with an extra objective and a
    /// strictness margin, iterated over the active set until every design point holds.
    pub fn hinf_level(
        &mut self,
        gamma: GammaSpec,
        objective: LevelObjective,
        margin: f64,
        label: &str,
    ) -> Result<LevelOutcome, SynthError> {
        self.hinf_level_towards(gamma, objective, margin, label, None)
    }

    /// [`Self::hinf_level`] with a fall-back for solutions that land (by the solver's inaccuracy)
    /// just outside the feasible set: an objective such as max λ_min(X) or min ‖K X Kᵀ‖ drives the
    /// solution onto the boundary of the LMIs, where the solver's residual (~1e-8) can leave an
    /// eigenvalue slightly positive. Every LMI is affine in (X, Y, γ), so its largest
    /// eigenvalue is convex: with an `interior` certificate (X₀, Y₀, γ₀),
    /// `λ_max(L(θX + (1−θ)X₀, θY + (1−θ)Y₀, θγ + (1−θ)γ₀)) ≤ θ λ_max(L(X, Y, γ)) + (1−θ) λ_max(L(X₀, Y₀, γ₀))`.
    /// The largest θ from a fixed ladder at which every design point holds is taken (see
    /// [`Self::blend`] for the level it holds at); the result is still checked point by point
    /// (the bound is only the reason it works). Bisection levels pass the best certificate as
    /// `interior`, so a level whose solution just misses the LMIs still yields a verified
    /// certificate between it and the best one (COMPleib JE1: most levels within 1e-3 of γ*
    /// ended "solved" just outside).
    pub fn hinf_level_towards(
        &mut self,
        gamma: GammaSpec,
        objective: LevelObjective,
        margin: f64,
        label: &str,
        interior: Option<&Certificate>,
    ) -> Result<LevelOutcome, SynthError> {
        // The SDP's level is c γ on the plants with the performance channel scaled by √c.
        let c = self.hinf_gamma_scale;
        let posed_gamma = match gamma {
            GammaSpec::Fixed(g) => GammaSpec::Fixed(c * g),
            GammaSpec::Minimize => GammaSpec::Minimize,
        };
        loop {
            let plants: Vec<Plant> = self
                .active_plants()
                .into_iter()
                .map(|p| p.with_scaled_performance_channel(c.sqrt()))
                .collect();
            let refs: Vec<&Plant> = plants.iter().collect();
            // Feasibility levels use the smaller, disturbance-eliminated LMI (the bisection's
            // speed); the conditioning objectives keep the full bounded-real matrix, on which
            // Clarabel's max-λ_min(X) solves succeed where they fail on the reduced one (TWIP
            // robust design: every max-λ_min solve up to back-off 5e-2 failed on the reduced form).
            let opts = FormulationOptions {
                margin,
                decay_rate: self.options.decay_rate,
                eliminate_disturbance: objective == LevelObjective::None,
                ..FormulationOptions::default()
            };
            let mut lmis = hinf_lmis(&refs, posed_gamma, &opts)?;
            self.add_objective(&mut lmis.problem, &lmis.x.expr(), &lmis.y.expr(), objective)?;
            let n_states = plants[0].n_states();
            let sol = self.solve_with_retry(label, &lmis.problem, n_states)?;
            if sol.status.is_infeasible() {
                return Ok(LevelOutcome::Infeasible {
                    certified: sol.status == SolveStatus::PrimalInfeasible,
                });
            }
            if !sol.status.has_solution() {
                return Ok(LevelOutcome::Failed(sol.status));
            }
            let (x, y) = self
                .coords
                .to_original(&sol.value(&lmis.x), &sol.value(&lmis.y));
            let g = lmis.gamma.value(&sol) / c;
            self.last_gamma = Some(g);
            if x.clone().cholesky().is_none() {
                return Ok(LevelOutcome::Failed(sol.status));
            }
            let residuals = hinf_residuals(&self.points, &x, &y, g, self.options.decay_rate);
            let violated = violations(&residuals);
            if violated.is_empty() {
                let worst_residual = worst(&residuals).1;
                return Ok(LevelOutcome::Feasible(Certificate {
                    x,
                    y,
                    gamma: g,
                    worst_residual,
                    solver_status: sol.status,
                }));
            }
            if !self.grow(&violated) {
                if let Some(c0) = interior {
                    if let Some(cert) = self.blend(&x, &y, g, c0, sol.status, objective) {
                        return Ok(LevelOutcome::Feasible(cert));
                    }
                }
                return Ok(LevelOutcome::Failed(sol.status));
            }
        }
    }

    /// The certificate `θ (X, Y) + (1 − θ) (X₀, Y₀)` for the largest θ in
    /// {0.999, 0.99, 0.95, 0.9, 0.75, 0.5} that holds at every design point, at the level
    /// `γ_θ = θ γ + (1 − θ) max(γ₀, γ)`. The H∞ LMI is `M₀(X, Y) − γ J`, affine in (X, Y, γ)
    /// jointly, so the combination of a solution that misses the LMIs at γ by `e₁` and a
    /// certificate holding at γ₀ with margin `e₀` holds at `γ_θ` once `θ e₁ < (1 − θ) e₀`. For
    /// `γ₀ ≤ γ` (the conditioning solves) that is γ itself; for `γ₀ > γ` (a bisection level
    /// below the best one) it is a level in between — still progress.
    fn blend(
        &mut self,
        x: &DMatrix<f64>,
        y: &DMatrix<f64>,
        gamma: f64,
        c0: &Certificate,
        status: SolveStatus,
        objective: LevelObjective,
    ) -> Option<Certificate> {
        for theta in [0.999, 0.99, 0.95, 0.9, 0.75, 0.5] {
            let level = theta * gamma + (1.0 - theta) * c0.gamma.max(gamma);
            if let Some(cert) = self.convex_combination(x, y, c0, theta, level, status) {
                if objective == LevelObjective::None {
                    self.stats.blended_levels += 1;
                } else {
                    self.notes.push(super::Note::ConditioningSolveBlended {
                        status,
                        weight: theta,
                    });
                }
                return Some(cert);
            }
        }
        None
    }

    /// `θ (X, Y) + (1 − θ) (X₀, Y₀)` as a certificate at level `gamma`, if its H∞ LMI holds at
    /// every design point (checked by eigenvalues, whatever the reason it should hold).
    pub fn convex_combination(
        &self,
        x: &DMatrix<f64>,
        y: &DMatrix<f64>,
        other: &Certificate,
        theta: f64,
        gamma: f64,
        status: SolveStatus,
    ) -> Option<Certificate> {
        let xb = x * theta + &other.x * (1.0 - theta);
        let yb = y * theta + &other.y * (1.0 - theta);
        let residuals = hinf_residuals(&self.points, &xb, &yb, gamma, self.options.decay_rate);
        if !violations(&residuals).is_empty() {
            return None;
        }
        Some(Certificate {
            x: xb,
            y: yb,
            gamma,
            worst_residual: worst(&residuals).1,
            solver_status: status,
        })
    }

    fn add_objective(
        &self,
        problem: &mut LmiProblem,
        x_t: &AffineMatrix,
        y_t: &AffineMatrix,
        objective: LevelObjective,
    ) -> Result<(), SynthError> {
        let fe = |e: crate::lmi::LmiError| SynthError::Formulation(e.into());
        let t_inv_t = self.coords.t_inv.transpose();
        let x = x_t
            .left_mul(&self.coords.t_inv)
            .map_err(fe)?
            .right_mul(&t_inv_t)
            .map_err(fe)?;
        let x = x.plus(&x.transpose()).map_err(fe)?.scaled(0.5);
        let n = x.nrows();
        match objective {
            LevelObjective::None => {}
            LevelObjective::MaxMinEigX => {
                // In the recentred coordinates: X̃ ⪰ s I, i.e. X ⪰ s X₀ relative to the centre.
                let s = problem.scalar();
                let si = AffineMatrix::identity_times(n, &s.form());
                problem
                    .add_positive(x_t.minus(&si).map_err(fe)?, 0.0)
                    .map_err(fe)?;
                problem.minimize(s.form().scaled(-1.0)).map_err(fe)?;
            }
            LevelObjective::MinYNorm { x_floor } => {
                let floor = AffineMatrix::identity_times(n, &AffineForm::constant(x_floor));
                problem
                    .add_positive(x.minus(&floor).map_err(fe)?, 0.0)
                    .map_err(fe)?;
                let y = y_t.right_mul(&t_inv_t).map_err(fe)?;
                let mu = problem.scalar();
                let top = AffineMatrix::identity_times(y.nrows(), &mu.form());
                let yt = y.transpose();
                // [[μI, Y], [Yᵀ, X]] ⪰ 0  ⇔  K X Kᵀ = Y X⁻¹ Yᵀ ⪯ μ I  ⇒  ‖K‖₂² ≤ μ / x_floor.
                let block =
                    AffineMatrix::blocks(&[vec![Some(&top), Some(&y)], vec![Some(&yt), Some(&x)]])
                        .map_err(fe)?;
                problem.add_positive(block, 0.0).map_err(fe)?;
                problem.minimize(mu.form()).map_err(fe)?;
            }
        }
        Ok(())
    }

    /// Quadratic stabilisability of the design points: is there `X ≻ 0`, `Y` with
    /// `A_i X + X A_iᵀ + 2αX + B2_i Y + Yᵀ B2_iᵀ ≺ 0` at every point? Homogeneous in (X, Y), so
    /// normalised by `X ⪰ I` and a margin relative to the plant's scale; objective `min trace X`.
    /// Solved in the plant's own coordinates and, when the solver fails there, once more in the
    /// balanced ones (the TWIP boxes beyond the limit are decided in the former and fail in the
    /// latter; badly scaled plants may need the latter).
    pub fn quadratic_stabilizability(&mut self) -> Result<LevelOutcome, SynthError> {
        let n = self.points.uncertain_plant().nominal.n_states();
        let mut candidates = vec![Coordinates::identity(n)];
        candidates.extend(self.balanced.clone());
        let mut outcome = None;
        for coords in candidates {
            let o = self.quadratic_stabilizability_in(&coords)?;
            if !matches!(o, LevelOutcome::Failed(_)) {
                return Ok(o);
            }
            outcome.get_or_insert(o);
        }
        Ok(outcome.expect("at least one coordinate system"))
    }

    fn quadratic_stabilizability_in(
        &mut self,
        coords: &Coordinates,
    ) -> Result<LevelOutcome, SynthError> {
        let fe = |e: crate::lmi::LmiError| SynthError::Formulation(e.into());
        let scale = coords
            .plant(&self.points.uncertain_plant().nominal)
            .a
            .norm()
            .max(1.0);
        loop {
            let plants: Vec<Plant> = self
                .active
                .indices()
                .iter()
                .map(|&i| coords.plant(&self.points.plant(i)))
                .collect();
            let n = plants[0].n_states();
            let mut p = LmiProblem::new();
            let x = p.symmetric(n);
            let y = p.matrix(plants[0].n_inputs(), n);
            let (xe, ye) = (x.expr(), y.expr());
            p.add_positive(xe.clone(), 0.0).map_err(fe)?;
            let eye = AffineMatrix::identity_times(n, &AffineForm::constant(1.0));
            p.add_positive(xe.minus(&eye).map_err(fe)?, 0.0)
                .map_err(fe)?;
            let mut ids = Vec::with_capacity(plants.len());
            for plant in &plants {
                let l =
                    closed_loop_lyapunov(plant, &xe, &ye, self.options.decay_rate).map_err(fe)?;
                ids.push(p.add_negative(l, 1e-6 * scale).map_err(fe)?);
            }
            p.minimize(xe.trace()).map_err(fe)?;
            let sol = self.solve("quadratic stabilisability", &p)?;
            if sol.status.is_infeasible() {
                return Ok(self.checked_infeasibility(&sol, &ids, coords));
            }
            if !sol.status.has_solution() {
                return Ok(LevelOutcome::Failed(sol.status));
            }
            let (xv, yv) = coords.to_original(&sol.value(&x), &sol.value(&y));
            let residuals =
                stabilizability_residuals(&self.points, self.options.decay_rate, &xv, &yv);
            let violated = violations(&residuals);
            if violated.is_empty() {
                let worst_residual = worst(&residuals).1;
                return Ok(LevelOutcome::Feasible(Certificate {
                    x: xv,
                    y: yv,
                    gamma: f64::INFINITY,
                    worst_residual,
                    solver_status: sol.status,
                }));
            }
            if !self.grow(&violated) {
                return Ok(LevelOutcome::Failed(sol.status));
            }
        }
    }
    /// An infeasibility verdict of a stabilisability SDP, checked independently of the solver:
    /// the duals `Z̃_i` of the active points' Lyapunov LMIs (`ids`, in `coords`) are mapped back
    /// (`Z_i = Tᵀ Z̃_i T`) and checked in rounding-aware arithmetic against the original data
    /// ([`infeasibility_proof::check`]). `certified: true` only when the proof holds for every
    /// gain up to [`infeasibility_proof::VERDICT_GAIN_FACTOR`] times the plant's gain scale (the
    /// proof is then kept in [`Run::stabilizability_proof`]); otherwise a note says why not.
    fn checked_infeasibility(
        &mut self,
        sol: &Solution,
        ids: &[LmiId],
        coords: &Coordinates,
    ) -> LevelOutcome {
        let alpha = self.options.decay_rate;
        let plants: Vec<Plant> = self
            .active
            .indices()
            .iter()
            .map(|&i| self.points.plant(i))
            .collect();
        let data: Vec<(&DMatrix<f64>, &DMatrix<f64>)> =
            plants.iter().map(|p| (&p.a, &p.b2)).collect();
        let nominal = &self.points.uncertain_plant().nominal;
        let needed = infeasibility_proof::VERDICT_GAIN_FACTOR
            * infeasibility_proof::gain_scale(&data, alpha);
        let judge = |duals: Option<Vec<DMatrix<f64>>>,
                     alpha: f64|
         -> Result<StabilizabilityProof, String> {
            let duals = duals.ok_or_else(|| "no dual matrices".to_string())?;
            match infeasibility_proof::check(&data, &duals, alpha) {
                Ok(proof) if proof.gain_limit >= needed => Ok(proof),
                Ok(proof) => Err(format!(
                    "it excludes only gains with ||K||_2 < {:.3e}, below the {needed:.3e} a verdict needs",
                    proof.gain_limit
                )),
                Err(infeasibility_proof::ProofFailure::Empty) => Err("it is zero".into()),
                Err(infeasibility_proof::ProofFailure::NotPositive {
                    lambda_min,
                    rounding,
                }) => Err(format!(
                    "lambda_min(G) = {lambda_min:.3e} is not above its rounding bound {rounding:.3e}"
                )),
            }
        };
        // 1. The solver's own certificate (Farkas ray or optimal duals).
        let farkas = judge(
            ids.iter()
                .map(|&id| sol.dual(id).map(|z| coords.form_to_original(&z)))
                .collect(),
            alpha,
        );
        let farkas_why = match farkas {
            Ok(proof) => return self.proven(proof),
            Err(why) => why,
        };
        // 2. The certificate SDP, posed with a margin ([`infeasibility_proof::CertificateProgram`]),
        // at the decay rates of [`infeasibility_proof::proof_decay_rates`], strongest claim first.
        let local: Vec<Plant> = plants.iter().map(|p| coords.plant(p)).collect();
        let local_data: Vec<(&DMatrix<f64>, &DMatrix<f64>)> =
            local.iter().map(|p| (&p.a, &p.b2)).collect();
        let local_b: Vec<&DMatrix<f64>> = local.iter().map(|p| &p.b2).collect();
        let mut program_why = Vec::new();
        for rate in infeasibility_proof::proof_decay_rates(alpha, &nominal.a) {
            let why = match infeasibility_proof::CertificateProgram::new(&local_data, rate) {
                Ok(Some(program)) => {
                    match self.solve("stabilisability certificate", &program.problem) {
                        Ok(csol) if csol.status.has_solution() && csol.scalar(&program.c) > 0.0 => {
                            let z = program
                                .certificate(&csol, &local_b)
                                .iter()
                                .map(|z| coords.form_to_original(z))
                                .collect();
                            match judge(Some(z), rate) {
                                Ok(proof) => return self.proven(proof),
                                Err(why) => why,
                            }
                        }
                        Ok(csol) if csol.status.has_solution() => format!(
                            "its best margin is c* = {:.3e} <= 0",
                            csol.scalar(&program.c)
                        ),
                        Ok(csol) => format!("it ended {:?}", csol.status),
                        Err(e) => format!("it could not be solved ({e})"),
                    }
                }
                Ok(None) => {
                    program_why.push("none can exist (B2 has full row rank)".to_string());
                    break;
                }
                Err(e) => format!("it could not be posed ({e})"),
            };
            program_why.push(format!("decay rate {rate:.1e}: {why}"));
        }
        let program_why = program_why.join("; ");
        self.notes.push(super::Note::InfeasibilityNotProven {
            why: format!(
                "neither the solver's dual certificate ({farkas_why}) nor the certificate SDP's ({program_why}) proves it"
            ),
        });
        LevelOutcome::Infeasible { certified: false }
    }

    /// Keeps a proof that passed the check; the verdict it allows.
    fn proven(&mut self, proof: StabilizabilityProof) -> LevelOutcome {
        self.stabilizability_proof = Some(proof);
        LevelOutcome::Infeasible { certified: true }
    }

    /// Quadratic stabilisability of the design points as a margin SDP
    /// ([`super::margin::stabilisability_program`]): `max t` with `L_i(X, Y) ⪯ −tI`, `X ⪰ tI`,
    /// `tr X = 1`, in the run's coordinates. `Feasible` with a certificate checked at every
    /// point when `t* > 0`; `Infeasible { certified: true }` when `t* < 0` beyond the solver's
    /// tolerance on the active points (hence on all); `Failed` otherwise.
    pub fn quadratic_stabilizability_margin(&mut self) -> Result<LevelOutcome, SynthError> {
        let alpha = self.options.decay_rate;
        let coords = self.coords.clone();
        let scale = coords
            .plant(&self.points.uncertain_plant().nominal)
            .a
            .norm()
            .max(alpha)
            .max(1.0);
        let outcome = self.solve_active(
            "quadratic stabilisability",
            |plants| {
                let p = stabilizability_program(plants, alpha)?;
                Ok((p.problem, (p.x, p.y, p.t, p.lyapunov)))
            },
            |run, (x, y, t, lyapunov), sol, _| {
                let t = sol.scalar(t);
                let tol = 1e-7 * scale;
                if t < -tol {
                    // t* < 0 is the solver's claim; its duals must prove it.
                    return Check::Done(run.checked_infeasibility(sol, lyapunov, &coords));
                }
                if t <= tol {
                    return Check::Done(LevelOutcome::Failed(SolveStatus::InsufficientProgress));
                }
                let (xv, yv) = coords.to_original(&sol.value(x), &sol.value(y));
                let residuals = stabilizability_residuals(&run.points, alpha, &xv, &yv);
                let violated = super::certificate::violations(&residuals);
                if violated.is_empty() {
                    Check::Done(LevelOutcome::Feasible(Certificate {
                        worst_residual: super::certificate::worst(&residuals).1,
                        x: xv,
                        y: yv,
                        gamma: f64::INFINITY,
                        solver_status: sol.status,
                    }))
                } else {
                    Check::Violated(violated)
                }
            },
        )?;
        Ok(match outcome {
            Active::Done(o) => o,
            // The margin SDP is feasible by construction: a solver status "infeasible" is a
            // numerical failure, never a verdict (verdicts come from `t* < 0` and its proof).
            Active::Infeasible(status) => LevelOutcome::Failed(status),
            Active::Failed(s) => LevelOutcome::Failed(s),
        })
    }
}

/// `λ_max(A_i X + X A_iᵀ + 2αX + B2_i Y + Yᵀ B2_iᵀ)` at every design point.
fn stabilizability_residuals(
    points: &DesignPoints,
    alpha: f64,
    x: &DMatrix<f64>,
    y: &DMatrix<f64>,
) -> Vec<(u64, f64)> {
    use rayon::prelude::*;
    let c = AffineMatrix::constant;
    (0..points.len())
        .into_par_iter()
        .map(|i| {
            if points.expired() {
                return (i, f64::INFINITY);
            }
            let plant = points.plant(i);
            let r = super::formulation::closed_loop_lyapunov(&plant, &c(x), &c(y), alpha)
                .map(|m| {
                    let m = m.constant_part();
                    ((&m + m.transpose()) * 0.5)
                        .symmetric_eigen()
                        .eigenvalues
                        .max()
                })
                .unwrap_or(f64::INFINITY);
            (i, if r.is_nan() { f64::INFINITY } else { r })
        })
        .collect()
}

/// The run's solver statistics, active set, timing and notes, moved into its result (every
/// driver ends with this).
pub fn with_run_facts(
    mut r: super::result::SynthResult,
    mut run: Run,
    started: std::time::Instant,
) -> super::result::SynthResult {
    r.stats = std::mem::take(&mut run.stats);
    r.stats.active_vertices = run.active.indices().to_vec();
    r.stats.design_points = run.points.len();
    r.stats.total_seconds = started.elapsed().as_secs_f64();
    r.notes.extend(run.notes);
    r
}

#[cfg(test)]
mod tests {
    use super::hinf_gamma_scale_for;
    use crate::analysis::hinf_norm::hinf_norm;
    use crate::plant::examples::scalar_plant;
    use nalgebra::DMatrix;

    #[test]
    fn the_gamma_scale_is_the_power_of_four_nearest_to_the_inverse_level() {
        for (gamma, c) in [
            (0.0197, 64.0),
            (1.0, 1.0),
            (1.9, 1.0),
            (2.1, 0.25),
            (10.8, 1.0 / 16.0),
        ] {
            assert_eq!(hinf_gamma_scale_for(gamma), c, "γ = {gamma}");
        }
        for gamma in [0.0, -1.0, f64::NAN, f64::INFINITY, 5.7e-9, 4.4e-5, 2e3] {
            assert_eq!(hinf_gamma_scale_for(gamma), 1.0, "γ = {gamma}");
        }
    }

    /// Scaling the performance channel by r scales every closed-loop norm from w to z by r²
    /// (`‖r (C + D12 K)(sI − A − B2K)⁻¹ r B1 + r² D11‖∞`): the scalar plant with K = 1 has
    /// `T(s) = [1; −1]/(s + 2)` (u = −Kx), `‖T‖∞ = √2/2`.
    #[test]
    fn the_scaled_performance_channel_scales_the_closed_loop_norm_by_r_squared() {
        let k = DMatrix::from_element(1, 1, 1.0);
        for r in [0.125, 1.0, 8.0] {
            let p = scalar_plant(-1.0, 1.0).with_scaled_performance_channel(r);
            let norm = hinf_norm(&p.closed_loop(&k)).norm.value().unwrap();
            let expected = r * r * 2f64.sqrt() / 2.0;
            assert!(
                (norm - expected).abs() <= 1e-8 * expected,
                "r = {r}: {norm} vs {expected}"
            );
        }
    }
}
