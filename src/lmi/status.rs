//! Outcome of a solve, one-to-one with Clarabel's `SolverStatus`: nothing is merged or hidden.

use clarabel::solver::SolverStatus;

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SolveStatus {
    /// Converged to the requested tolerances.
    Solved,
    /// Converged to Clarabel's reduced tolerances only.
    AlmostSolved,
    /// Infeasible; the dual vector is a certificate (see [`super::Solution::dual`]).
    PrimalInfeasible,
    /// Primal infeasibility at reduced accuracy.
    AlmostPrimalInfeasible,
    /// Unbounded below (dual infeasible); the primal vector is a certificate (a ray).
    DualInfeasible,
    /// Dual infeasibility at reduced accuracy.
    AlmostDualInfeasible,
    /// Stopped at the iteration limit.
    IterationLimit,
    /// Stopped at the time limit.
    TimeLimit,
    /// Clarabel reported a numerical error (e.g. a failed factorisation).
    NumericalFailure,
    /// Clarabel stopped for lack of progress.
    InsufficientProgress,
    /// Clarabel did not run to completion (unsolved or stopped by a callback).
    NotSolved,
}

impl From<SolverStatus> for SolveStatus {
    fn from(s: SolverStatus) -> Self {
        match s {
            SolverStatus::Solved => SolveStatus::Solved,
            SolverStatus::AlmostSolved => SolveStatus::AlmostSolved,
            SolverStatus::PrimalInfeasible => SolveStatus::PrimalInfeasible,
            SolverStatus::AlmostPrimalInfeasible => SolveStatus::AlmostPrimalInfeasible,
            SolverStatus::DualInfeasible => SolveStatus::DualInfeasible,
            SolverStatus::AlmostDualInfeasible => SolveStatus::AlmostDualInfeasible,
            SolverStatus::MaxIterations => SolveStatus::IterationLimit,
            SolverStatus::MaxTime => SolveStatus::TimeLimit,
            SolverStatus::NumericalError => SolveStatus::NumericalFailure,
            SolverStatus::InsufficientProgress => SolveStatus::InsufficientProgress,
            SolverStatus::Unsolved | SolverStatus::CallbackTerminated => SolveStatus::NotSolved,
        }
    }
}

impl SolveStatus {
    /// Solved or AlmostSolved: the primal values are a (possibly less accurate) solution.
    pub fn has_solution(self) -> bool {
        matches!(self, SolveStatus::Solved | SolveStatus::AlmostSolved)
    }
    /// Primal infeasible, at full or reduced accuracy.
    pub fn is_infeasible(self) -> bool {
        matches!(
            self,
            SolveStatus::PrimalInfeasible | SolveStatus::AlmostPrimalInfeasible
        )
    }
    /// Full accuracy only (Solved, PrimalInfeasible, DualInfeasible).
    pub fn is_certain(self) -> bool {
        matches!(
            self,
            SolveStatus::Solved | SolveStatus::PrimalInfeasible | SolveStatus::DualInfeasible
        )
    }
}
