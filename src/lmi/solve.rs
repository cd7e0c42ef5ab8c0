//! Running Clarabel on a compiled [`LmiProblem`], optionally recording exactly what it received.

use super::compile::ConicProgram;
use super::error::{LmiError, Shared};
use super::problem::LmiProblem;
use super::settings::SolverSettings;
use super::solution::Solution;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver};
use std::io::Write;

impl LmiProblem {
    /// Compiles and solves. A poor outcome is a [`super::SolveStatus`] in the solution; an
    /// `Err` means the settings were invalid or Clarabel refused the data.
    pub fn solve(&self, settings: &SolverSettings) -> Result<Solution, LmiError> {
        let program = self.compile();
        run(&program, settings.to_clarabel()?)
    }

    /// As [`LmiProblem::solve`], first writing `(P, q, A, b, cones, settings)` to `record` as JSON
    /// in Clarabel's own schema (see [`ConicProgram::write_json`]), so a failure can be replayed
    /// with `DefaultSolver::load_from_file`. The caller chooses and opens the destination.
    pub fn solve_recording<W: Write>(
        &self,
        settings: &SolverSettings,
        record: W,
    ) -> Result<Solution, LmiError> {
        let program = self.compile();
        let clarabel_settings = settings.to_clarabel()?;
        program
            .write_json(record, &clarabel_settings)
            .map_err(|e| LmiError::Dump(Shared::new(e)))?;
        run(&program, clarabel_settings)
    }

    /// The [`Solution`] of a solve that was not attempted (e.g. the caller's deadline had
    /// passed): `status` as given (not one with a solution or a certificate, by contract), zero
    /// vectors of the right lengths, no iterations, no time, NaN objectives and residuals.
    pub fn not_solved(&self, status: super::SolveStatus) -> Solution {
        debug_assert!(!status.has_solution() && !status.is_infeasible());
        unsolved(self.unknowns(), status)
    }
}

/// Largest magnitude of an SDP coefficient handed to Clarabel: beyond it the interior-point
/// products overflow and Clarabel's eigendecompositions can fail outright (LAPACK `dsyevr`
/// errors become panics inside Clarabel 0.11); such a program is answered
/// [`super::SolveStatus::NumericalFailure`] without a solve.
pub const MAX_DATA_MAGNITUDE: f64 = 1e150;

fn run(program: &ConicProgram, settings: DefaultSettings<f64>) -> Result<Solution, LmiError> {
    let too_large = |v: &[f64]| v.iter().any(|x| !(x.abs() <= MAX_DATA_MAGNITUDE));
    if too_large(&program.a.nzval) || too_large(&program.b) || too_large(&program.q) {
        return Ok(unsolved(
            program.q.len(),
            super::SolveStatus::NumericalFailure,
        ));
    }
    let mut solver = DefaultSolver::new(
        &program.p,
        &program.q,
        &program.a,
        &program.b,
        &program.cones,
        settings,
    )
    .map_err(|e| LmiError::SolverSetup(Shared::new(e)))?;
    // A failure inside Clarabel (a LAPACK error it turns into a panic) is a numerical outcome of
    // this program, not a reason to abort the caller (nor to print a panic message).
    quiet_solver_panics();
    IN_CLARABEL.with(|f| f.set(true));
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| solver.solve()));
    IN_CLARABEL.with(|f| f.set(false));
    if outcome.is_err() {
        return Ok(unsolved(
            program.q.len(),
            super::SolveStatus::NumericalFailure,
        ));
    }
    let r = &solver.solution;
    Ok(Solution {
        status: r.status.into(),
        objective: r.obj_val + program.objective_constant,
        dual_objective: r.obj_val_dual + program.objective_constant,
        x: r.x.clone(),
        z: r.z.clone(),
        s: r.s.clone(),
        iterations: r.iterations,
        solve_time: r.solve_time,
        primal_residual: r.r_prim,
        dual_residual: r.r_dual,
        lmi_rows: program.lmi_rows.clone(),
    })
}

thread_local! {
    /// True while this thread is inside Clarabel's `solve` (see [`quiet_solver_panics`]).
    static IN_CLARABEL: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Installs, once per process, a panic hook that stays silent for the panics Clarabel raises
/// inside `solve` on this thread — they are caught and answered `NumericalFailure` — and hands
/// every other panic to the hook that was there before (the default one prints it). Without it
/// a caught LAPACK failure still printed "panicked at …psdtrianglecone.rs" on stderr (a random
/// problem file of `tests/property_cli.rs` with entries spanning 1e-7…1e6).
fn quiet_solver_panics() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !IN_CLARABEL.with(|f| f.get()) {
                previous(info);
            }
        }));
    });
}

/// The solution of a program Clarabel did not (or could not) solve: `status`, zero vectors of
/// the right lengths, no iterations, no time, NaN objectives and residuals, no dual matrices.
fn unsolved(unknowns: usize, status: super::SolveStatus) -> Solution {
    Solution {
        status,
        objective: f64::NAN,
        dual_objective: f64::NAN,
        x: vec![0.0; unknowns],
        z: Vec::new(),
        s: Vec::new(),
        iterations: 0,
        solve_time: 0.0,
        primal_residual: f64::NAN,
        dual_residual: f64::NAN,
        lmi_rows: Vec::new(),
    }
}
