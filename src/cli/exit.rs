//! Exit codes (docs/contracts.md#exit-codes) and the error type that carries one.

use std::fmt;

/// The process exit codes of the contract.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExitCode {
    /// 0: success.
    Success = 0,
    /// 1: well-formed, but infeasible / no controller at the asked level.
    Infeasible = 1,
    /// 2: bad input or usage.
    BadInput = 2,
    /// 3: numerical failure the tool could not recover from.
    NumericalFailure = 3,
}

/// An error with the exit code it maps to. The message is printed with its whole cause chain.
#[derive(Debug)]
pub struct CliError {
    pub code: ExitCode,
    pub error: anyhow::Error,
}

impl CliError {
    pub fn bad_input(error: impl Into<anyhow::Error>) -> Self {
        CliError {
            code: ExitCode::BadInput,
            error: error.into(),
        }
    }
    pub fn numerical(error: impl Into<anyhow::Error>) -> Self {
        CliError {
            code: ExitCode::NumericalFailure,
            error: error.into(),
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let error: &(dyn std::error::Error + 'static) = self.error.as_ref();
        f.write_str(&lmisyn::report::format::error_chain(error))
    }
}

/// Results of CLI jobs: `Ok(code)` lets a job finish with a non-zero code after printing a
/// full report (e.g. "infeasible" with a JSON body).
pub type CliResult = Result<ExitCode, CliError>;
