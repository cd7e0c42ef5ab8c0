//! Solver settings: the subset of Clarabel's `DefaultSettings` that matters for these SDPs, with
//! documented defaults and validation.

use super::error::LmiError;
use clarabel::solver::DefaultSettings;

/// Settings for one Clarabel solve.
#[derive(Debug, Clone, PartialEq)]
pub struct SolverSettings {
    /// Absolute duality-gap tolerance (Clarabel `tol_gap_abs`). Default 1e-8.
    pub tol_gap_abs: f64,
    /// Relative duality-gap tolerance (`tol_gap_rel`). Default 1e-8.
    pub tol_gap_rel: f64,
    /// Primal and dual feasibility tolerance (`tol_feas`). Default 1e-8.
    pub tol_feas: f64,
    /// Absolute infeasibility-certificate tolerance (`tol_infeas_abs`). Default 1e-8.
    pub tol_infeas_abs: f64,
    /// Relative infeasibility-certificate tolerance (`tol_infeas_rel`). Default 1e-8.
    pub tol_infeas_rel: f64,
    /// Maximum number of interior-point iterations (`max_iter`). Default 200.
    pub max_iterations: u32,
    /// Wall-clock limit in seconds (`time_limit`); `None` = no limit. Default `None`.
    pub time_limit: Option<f64>,
    /// Clarabel prints its iteration log to stdout (`verbose`). Default `false`: the library
    /// never talks to the terminal on its own.
    pub verbose: bool,
    /// Ruiz equilibration of the data (`equilibrate_enable`). Default `true`.
    pub equilibrate: bool,
    /// Chordal decomposition of sparse PSD cones (`chordal_decomposition_enable`). Default `true`.
    pub chordal_decomposition: bool,
    /// Sparse LDLᵀ factorisation of the KKT system (`direct_solve_method`). Default
    /// [`KktSolver::Faer`]: faer's supernodal factorisation, which for the dense PSD blocks of
    /// these LMIs is many times faster than QDLDL's (28-state H2: 34 s → well under a second).
    pub kkt_solver: KktSolver,
}

/// The sparse direct solver for Clarabel's KKT systems.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KktSolver {
    /// faer's supernodal LDLᵀ (`"faer"`).
    Faer,
    /// QDLDL (`"qdldl"`), Clarabel's built-in simplicial LDLᵀ.
    Qdldl,
}

impl KktSolver {
    /// The name Clarabel's `direct_solve_method` setting expects: `"faer"` or `"qdldl"`.
    pub fn clarabel_name(self) -> &'static str {
        match self {
            KktSolver::Faer => "faer",
            KktSolver::Qdldl => "qdldl",
        }
    }
}

impl Default for SolverSettings {
    fn default() -> Self {
        SolverSettings {
            tol_gap_abs: 1e-8,
            tol_gap_rel: 1e-8,
            tol_feas: 1e-8,
            tol_infeas_abs: 1e-8,
            tol_infeas_rel: 1e-8,
            max_iterations: 200,
            time_limit: None,
            verbose: false,
            equilibrate: true,
            chordal_decomposition: true,
            kkt_solver: KktSolver::Faer,
        }
    }
}

fn positive_tolerance(field: &'static str, value: f64) -> Result<(), LmiError> {
    if value.is_finite() && value > 0.0 && value < 1.0 {
        Ok(())
    } else {
        Err(LmiError::InvalidSetting {
            field,
            value,
            expected: "a number in (0, 1)",
        })
    }
}

impl SolverSettings {
    /// Checks every field: tolerances in (0, 1), at least one iteration, a positive finite time
    /// limit.
    pub fn validate(&self) -> Result<(), LmiError> {
        positive_tolerance("tol_gap_abs", self.tol_gap_abs)?;
        positive_tolerance("tol_gap_rel", self.tol_gap_rel)?;
        positive_tolerance("tol_feas", self.tol_feas)?;
        positive_tolerance("tol_infeas_abs", self.tol_infeas_abs)?;
        positive_tolerance("tol_infeas_rel", self.tol_infeas_rel)?;
        if self.max_iterations == 0 {
            return Err(LmiError::InvalidSetting {
                field: "max_iterations",
                value: 0.0,
                expected: "at least 1",
            });
        }
        if let Some(t) = self.time_limit {
            if !(t.is_finite() && t > 0.0) {
                return Err(LmiError::InvalidSetting {
                    field: "time_limit",
                    value: t,
                    expected: "a positive number of seconds",
                });
            }
        }
        Ok(())
    }

    /// Validated mapping onto Clarabel's settings (all other fields at Clarabel's defaults).
    pub fn to_clarabel(&self) -> Result<DefaultSettings<f64>, LmiError> {
        self.validate()?;
        Ok(DefaultSettings {
            tol_gap_abs: self.tol_gap_abs,
            tol_gap_rel: self.tol_gap_rel,
            tol_feas: self.tol_feas,
            tol_infeas_abs: self.tol_infeas_abs,
            tol_infeas_rel: self.tol_infeas_rel,
            max_iter: self.max_iterations,
            time_limit: self.time_limit.unwrap_or(f64::INFINITY),
            verbose: self.verbose,
            equilibrate_enable: self.equilibrate,
            chordal_decomposition_enable: self.chordal_decomposition,
            direct_solve_method: self.kkt_solver.clarabel_name().to_string(),
            max_threads: 0,
            ..DefaultSettings::default()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_name_the_field() {
        let s = SolverSettings::default();
        let c = s.to_clarabel().unwrap();
        assert_eq!(
            (c.max_iter, c.verbose, c.time_limit),
            (200, false, f64::INFINITY)
        );
        let bad = SolverSettings {
            tol_feas: -1.0,
            ..SolverSettings::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(LmiError::InvalidSetting {
                field: "tol_feas",
                ..
            })
        ));
        let bad = SolverSettings {
            time_limit: Some(f64::NAN),
            ..SolverSettings::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(LmiError::InvalidSetting {
                field: "time_limit",
                ..
            })
        ));
        let bad = SolverSettings {
            max_iterations: 0,
            ..SolverSettings::default()
        };
        assert!(bad.to_clarabel().is_err());
    }
}
