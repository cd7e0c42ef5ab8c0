//! The result of a solve: status, objective, primal/dual vectors, and readers for variables,
//! expressions and the dual matrix of each LMI.

use super::affine_matrix::AffineMatrix;
use super::problem::LmiId;
use super::status::SolveStatus;
use super::svec::smat;
use super::variable::{ScalarVar, Variable};
use nalgebra::DMatrix;
use std::ops::Range;

/// What Clarabel returned, in the problem's own terms.
///
/// The vectors are whatever Clarabel returned for that status: a solution when
/// [`SolveStatus::has_solution`], an infeasibility certificate (`z`) when primal infeasible, a
/// ray (`x`) when dual infeasible, the last iterate otherwise. Check `status` first.
#[derive(Debug, Clone)]
pub struct Solution {
    /// Clarabel's termination status, mapped one-to-one.
    pub status: SolveStatus,
    /// Primal objective `f(x)` including its constant term.
    pub objective: f64,
    /// Dual objective (same constant included).
    pub dual_objective: f64,
    /// Primal unknowns.
    pub x: Vec<f64>,
    /// Dual vector (one entry per row of `A`, in `svec` order within each PSD cone).
    pub z: Vec<f64>,
    /// Primal slacks `s = b − A x`.
    pub s: Vec<f64>,
    /// Number of interior-point iterations Clarabel took.
    pub iterations: u32,
    /// Clarabel's solve time in seconds.
    pub solve_time: f64,
    /// Clarabel's relative primal residual (`r_prim`) at the returned point.
    pub primal_residual: f64,
    /// Clarabel's relative dual residual (`r_dual`) at the returned point.
    pub dual_residual: f64,
    pub(super) lmi_rows: Vec<Range<usize>>,
}

impl Solution {
    /// The value of a variable as a matrix.
    pub fn value<V: Variable>(&self, v: &V) -> DMatrix<f64> {
        v.value(&self.x)
    }

    /// The value of a scalar variable.
    pub fn scalar(&self, v: &ScalarVar) -> f64 {
        self.x[v.index]
    }

    /// `E(x)` at the returned primal vector.
    pub fn evaluate(&self, e: &AffineMatrix) -> DMatrix<f64> {
        e.evaluate(&self.x)
    }

    /// The dual matrix `Z = smat(z)` of an LMI (`Z ⪰ 0`; for a primal-infeasible problem the
    /// `Z`s together certify infeasibility). `None` for a handle of another problem.
    pub fn dual(&self, id: LmiId) -> Option<DMatrix<f64>> {
        self.lmi_rows
            .get(id.0)
            .and_then(|r| smat(&self.z[r.clone()]))
    }

    /// The slack matrix `S = σ E(x) − εI ⪰ 0` of an LMI as Clarabel holds it.
    pub fn slack(&self, id: LmiId) -> Option<DMatrix<f64>> {
        self.lmi_rows
            .get(id.0)
            .and_then(|r| smat(&self.s[r.clone()]))
    }
}
