//! Compilation of an [`LmiProblem`] to Clarabel's conic form
//!
//! ```text
//!   minimise ½ x'Px + q'x   subject to   A x + s = b,   s ∈ K = {0}^e × S₊^{n₁} × S₊^{n₂} × …
//! ```
//! Equalities `g(x) = c + a'x = 0` become the zero-cone rows `a'x + s = −c`. An LMI
//! `σ E(x) − εI ⪰ 0` (σ = ±1) becomes the rows of `s = svec(σ E(x) − εI)`, i.e. slot by slot of
//! [`svec_layout`]: `b_k = σ w (c_ij + c_ji) − ε [i = j]`, `A_kl = −σ w (a_ij,l + a_ji,l)`.
//! `P = 0`. `A` is assembled row by row into triplets and counting-sorted into CSC; no dense
//! intermediate.

use super::affine_form::AffineForm;
use super::problem::LmiProblem;
use super::svec::{svec_layout, triangle_len};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, SupportedConeT};
use serde::Serialize;
use std::io::Write;
use std::ops::Range;

/// Exactly the data handed to Clarabel, plus the bookkeeping to read duals back.
#[derive(Debug, Clone)]
pub struct ConicProgram {
    /// Quadratic objective term `P`, `n × n` for `n` unknowns; always zero here.
    pub p: CscMatrix<f64>,
    /// Linear objective coefficients `q`, one per unknown.
    pub q: Vec<f64>,
    /// Constraint matrix `A`: the equality rows first, then the `svec` rows of each LMI in the
    /// order they were added.
    pub a: CscMatrix<f64>,
    /// Right-hand side `b`, one entry per row of `A` (strictness margins included).
    pub b: Vec<f64>,
    /// The cones `K`, in row order: one zero cone for all equalities (omitted if there are none),
    /// then one PSD triangle cone per non-empty LMI.
    pub cones: Vec<SupportedConeT<f64>>,
    /// Constant term of the objective (not seen by Clarabel; added back to its `q'x`).
    pub objective_constant: f64,
    /// Rows of `A` (= entries of `s` and `z`) belonging to each LMI, in `svec` order.
    pub lmi_rows: Vec<Range<usize>>,
}

/// Clarabel's own JSON problem schema (`DefaultSolver::load_from_file` reads it back).
#[derive(Serialize)]
#[allow(non_snake_case)]
struct ClarabelJson<'a> {
    P: &'a CscMatrix<f64>,
    q: &'a [f64],
    A: &'a CscMatrix<f64>,
    b: &'a [f64],
    cones: &'a [SupportedConeT<f64>],
    settings: DefaultSettings<f64>,
}

impl LmiProblem {
    /// Builds Clarabel's `(P, q, A, b, K)` for this problem.
    pub fn compile(&self) -> ConicProgram {
        let n = self.unknowns();
        let mut q = vec![0.0; n];
        for &(k, a) in self.objective().terms() {
            q[k] = a;
        }
        let rows_total: usize = self.equalities().len()
            + self
                .lmis()
                .iter()
                .map(|l| triangle_len(l.size()))
                .sum::<usize>();
        let mut b = Vec::with_capacity(rows_total);
        // Triplets (row, unknown, value) in increasing row order, no repeats within a row.
        let mut triplets: Vec<(usize, usize, f64)> = Vec::new();
        let mut cones = Vec::new();

        for g in self.equalities() {
            let row = b.len();
            triplets.extend(g.terms().iter().map(|&(k, a)| (row, k, a)));
            b.push(-g.constant_part());
        }
        if !self.equalities().is_empty() {
            cones.push(SupportedConeT::ZeroConeT(self.equalities().len()));
        }

        let mut lmi_rows = Vec::with_capacity(self.lmis().len());
        for lmi in self.lmis() {
            let start = b.len();
            let sigma = lmi.sign();
            for slot in svec_layout(lmi.size()) {
                let row = b.len();
                let upper = lmi.expr.entry(slot.row, slot.col);
                let lower = lmi.expr.entry(slot.col, slot.row);
                let diagonal_margin = if slot.row == slot.col {
                    lmi.margin
                } else {
                    0.0
                };
                b.push(
                    sigma * slot.weight * (upper.constant_part() + lower.constant_part())
                        - diagonal_margin,
                );
                let coefficient = -sigma * slot.weight;
                let merged = AffineForm::combination([(coefficient, upper), (coefficient, lower)]);
                triplets.extend(merged.terms().iter().map(|&(k, a)| (row, k, a)));
            }
            if lmi.size() > 0 {
                cones.push(SupportedConeT::PSDTriangleConeT(lmi.size()));
            }
            lmi_rows.push(start..b.len());
        }

        ConicProgram {
            p: CscMatrix::zeros((n, n)),
            q,
            a: csc_from_row_ordered(b.len(), n, &triplets),
            b,
            cones,
            objective_constant: self.objective().constant_part(),
            lmi_rows,
        }
    }
}

/// CSC from triplets already in increasing row order without repeats: a counting sort by column
/// keeps the rows of each column sorted, in O(nnz + n).
fn csc_from_row_ordered(m: usize, n: usize, triplets: &[(usize, usize, f64)]) -> CscMatrix<f64> {
    let mut colptr = vec![0usize; n + 1];
    for &(_, col, _) in triplets {
        colptr[col + 1] += 1;
    }
    for j in 0..n {
        colptr[j + 1] += colptr[j];
    }
    let mut next = colptr.clone();
    let mut rowval = vec![0usize; triplets.len()];
    let mut nzval = vec![0.0; triplets.len()];
    for &(row, col, value) in triplets {
        rowval[next[col]] = row;
        nzval[next[col]] = value;
        next[col] += 1;
    }
    CscMatrix::new(m, n, colptr, rowval, nzval)
}

impl ConicProgram {
    /// Writes `(P, q, A, b, cones, settings)` as JSON in Clarabel's own schema, so that
    /// `DefaultSolver::load_from_file` reproduces the solve exactly. An infinite time limit is
    /// written as `f64::MAX`, as Clarabel's writer does.
    pub fn write_json<W: Write>(
        &self,
        writer: W,
        settings: &DefaultSettings<f64>,
    ) -> Result<(), serde_json::Error> {
        let mut settings = settings.clone();
        if settings.time_limit == f64::INFINITY {
            settings.time_limit = f64::MAX;
        }
        let data = ClarabelJson {
            P: &self.p,
            q: &self.q,
            A: &self.a,
            b: &self.b,
            cones: &self.cones,
            settings,
        };
        serde_json::to_writer(writer, &data)
    }
}
