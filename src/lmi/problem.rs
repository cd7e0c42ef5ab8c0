//! An SDP in modelling form: decision variables, LMIs with strictness margins, linear
//! equalities and a linear objective to minimise.
//!
//! ```text
//!   minimise  f(x)
//!   subject to  E_i(x) ≻ 0   meaning  E_i(x) − ε_i I ⪰ 0,
//!               E_j(x) ≺ 0   meaning  −E_j(x) − ε_j I ⪰ 0,
//!               g_k(x) = 0.
//! ```

use super::affine_form::AffineForm;
use super::affine_matrix::AffineMatrix;
use super::error::LmiError;
use super::svec::triangle_len;
use super::variable::{MatrixVar, ScalarVar, SymmetricVar};

/// Relative tolerance of the symmetry check on an LMI's affine map (rounding only).
pub const SYMMETRY_TOLERANCE: f64 = 1e-10;

/// The direction of a matrix inequality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sense {
    /// `E ≻ 0`: `E − εI ⪰ 0`.
    PositiveDefinite,
    /// `E ≺ 0`: `−E − εI ⪰ 0`.
    NegativeDefinite,
}

/// One LMI: `sign · E(x) − ε I ⪰ 0` with `sign = +1` for `≻` and `−1` for `≺`.
#[derive(Debug, Clone, PartialEq)]
pub struct Lmi {
    /// The square, symmetric affine expression `E(x)`.
    pub expr: AffineMatrix,
    /// Whether `E ≻ 0` or `E ≺ 0` is required.
    pub sense: Sense,
    /// The strictness margin `ε ≥ 0` (`0`: semidefinite).
    pub margin: f64,
}

impl Lmi {
    /// `+1` for `≻ 0`, `−1` for `≺ 0`.
    pub fn sign(&self) -> f64 {
        match self.sense {
            Sense::PositiveDefinite => 1.0,
            Sense::NegativeDefinite => -1.0,
        }
    }
    /// The order `n` of the `n × n` matrix `E`.
    pub fn size(&self) -> usize {
        self.expr.nrows()
    }
}

/// Handle to an LMI of an [`LmiProblem`], to read its dual matrix back from a solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LmiId(pub(super) usize);

/// An SDP under construction.
#[derive(Debug, Clone, Default)]
pub struct LmiProblem {
    unknowns: usize,
    lmis: Vec<Lmi>,
    equalities: Vec<AffineForm>,
    objective: AffineForm,
}

impl LmiProblem {
    /// An empty problem: no unknowns, no constraints, objective 0.
    pub fn new() -> Self {
        LmiProblem::default()
    }

    /// Number of scalar unknowns allocated so far.
    pub fn unknowns(&self) -> usize {
        self.unknowns
    }

    fn allocate(&mut self, count: usize) -> usize {
        let offset = self.unknowns;
        self.unknowns += count;
        offset
    }

    /// A new scalar unknown.
    pub fn scalar(&mut self) -> ScalarVar {
        ScalarVar {
            index: self.allocate(1),
        }
    }

    /// A new full `rows × cols` matrix variable.
    pub fn matrix(&mut self, rows: usize, cols: usize) -> MatrixVar {
        MatrixVar {
            rows,
            cols,
            offset: self.allocate(rows * cols),
        }
    }

    /// A new symmetric `n × n` matrix variable (`n(n+1)/2` unknowns).
    pub fn symmetric(&mut self, n: usize) -> SymmetricVar {
        SymmetricVar {
            n,
            offset: self.allocate(triangle_len(n)),
        }
    }

    fn check_form_indices(&self, max_index: Option<usize>) -> Result<(), LmiError> {
        match max_index {
            Some(index) if index >= self.unknowns => Err(LmiError::UnknownVariable {
                index,
                count: self.unknowns,
            }),
            _ => Ok(()),
        }
    }

    /// Adds `E ≻ 0` or `E ≺ 0` with strictness margin `ε ≥ 0` (`ε = 0`: semidefinite).
    /// `E` must be square, finite and symmetric as an affine map.
    pub fn add_lmi(
        &mut self,
        expr: AffineMatrix,
        sense: Sense,
        margin: f64,
    ) -> Result<LmiId, LmiError> {
        if !(margin.is_finite() && margin >= 0.0) {
            return Err(LmiError::InvalidMargin(margin));
        }
        if !expr.is_finite() {
            return Err(LmiError::NonFinite {
                what: "LMI expression",
            });
        }
        expr.check_symmetric(SYMMETRY_TOLERANCE)?;
        self.check_form_indices(expr.max_index())?;
        self.lmis.push(Lmi {
            expr,
            sense,
            margin,
        });
        Ok(LmiId(self.lmis.len() - 1))
    }

    /// `E ≻ 0` (i.e. `E ⪰ εI`).
    pub fn add_positive(&mut self, expr: AffineMatrix, margin: f64) -> Result<LmiId, LmiError> {
        self.add_lmi(expr, Sense::PositiveDefinite, margin)
    }

    /// `E ≺ 0` (i.e. `E ⪯ −εI`).
    pub fn add_negative(&mut self, expr: AffineMatrix, margin: f64) -> Result<LmiId, LmiError> {
        self.add_lmi(expr, Sense::NegativeDefinite, margin)
    }

    /// Adds the linear equality `g(x) = 0`.
    pub fn add_equality(&mut self, g: AffineForm) -> Result<(), LmiError> {
        if !g.is_finite() {
            return Err(LmiError::NonFinite {
                what: "equality constraint",
            });
        }
        self.check_form_indices(g.max_index())?;
        self.equalities.push(g);
        Ok(())
    }

    /// Sets the objective `f(x)` to minimise (default: 0, a feasibility problem).
    pub fn minimize(&mut self, f: AffineForm) -> Result<(), LmiError> {
        if !f.is_finite() {
            return Err(LmiError::NonFinite { what: "objective" });
        }
        self.check_form_indices(f.max_index())?;
        self.objective = f;
        Ok(())
    }

    /// The LMIs, in the order they were added (an [`LmiId`] indexes this slice).
    pub fn lmis(&self) -> &[Lmi] {
        &self.lmis
    }
    /// The equalities `g_k(x) = 0`, in the order they were added.
    pub fn equalities(&self) -> &[AffineForm] {
        &self.equalities
    }
    /// The objective `f(x)` to minimise.
    pub fn objective(&self) -> &AffineForm {
        &self.objective
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lmi::Variable;
    use nalgebra::DMatrix;

    #[test]
    fn malformed_lmis_are_rejected_with_data() {
        let mut p = LmiProblem::new();
        let y = p.matrix(2, 2);
        // Y is not symmetric as an affine map: entry (0,1) is y_2, entry (1,0) is y_1.
        let err = p.add_positive(y.expr(), 0.0).unwrap_err();
        assert!(matches!(err, LmiError::NotSymmetric { row: 0, col: 1, .. }));
        let x = p.symmetric(2);
        assert!(matches!(
            p.add_positive(x.expr(), -1.0),
            Err(LmiError::InvalidMargin(_))
        ));
        let bad = AffineMatrix::constant(&DMatrix::from_element(1, 1, f64::NAN));
        assert!(matches!(
            p.add_negative(bad, 0.0),
            Err(LmiError::NonFinite { .. })
        ));
        let mut other = LmiProblem::new();
        assert!(matches!(
            other.add_positive(x.expr(), 0.0),
            Err(LmiError::UnknownVariable { .. })
        ));
        assert!(p.add_positive(x.expr(), 1e-6).is_ok());
    }
}
