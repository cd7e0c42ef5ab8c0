//! One row of `batch.csv` per problem, and its CSV rendering (to any writer).
//!
//! Columns: `name, file, states, inputs, vertices, method, status, gamma, gamma_best,
//! gamma_lower, verified_norm, solves, seconds, verify_pass, verify_failed, message`. Empty cells are unknown
//! or not applicable (`gamma` without a gain, `verify_*` without `[specs]`/`[twip]`).
//! `vertices` is the number of plants designed over (1 for a nominal design).
//! `verified_norm` is the worst closed-loop norm of the method (H∞ or H2) over those plants, by
//! the analysis code.

use crate::synth::{Method, SynthResult, SynthStatus};
use serde::Serialize;
use std::io::Write;

/// The verdict of one problem: the synthesis statuses (`time_limit`: the per-problem budget ran
/// out before a verified gain was found) plus `bad_input` (unreadable or invalid file, or a
/// request the driver rejects, e.g. H2 with D11 ≠ 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RowStatus {
    /// A verified gain with γ found to the tolerance (exit code 0).
    Optimal,
    /// A verified gain whose optimality is not established (exit code 0).
    Feasible,
    /// No controller exists at the asked level (exit code 1).
    Infeasible,
    /// The file could not be read or is invalid, or the driver rejected the request (exit code 2).
    BadInput,
    /// The solver produced no certificate that survives verification, or the run panicked (exit
    /// code 3).
    NumericalFailure,
    /// The per-problem time budget ran out before a verified gain was found (exit code 3).
    TimeLimit,
}

impl RowStatus {
    /// The `status` cell: the snake_case name, as serialised (`optimal`, `bad_input`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            RowStatus::Optimal => "optimal",
            RowStatus::Feasible => "feasible",
            RowStatus::Infeasible => "infeasible",
            RowStatus::BadInput => "bad_input",
            RowStatus::NumericalFailure => "numerical_failure",
            RowStatus::TimeLimit => "time_limit",
        }
    }

    /// The exit code of the contract: 0 optimal/feasible, 1 infeasible, 2 bad input,
    /// 3 numerical failure or time limit (no answer, nothing claimed about the problem). A batch exits with the largest code over its rows (so numerical
    /// failure outranks bad input, which outranks infeasibility), 0 when every row succeeded.
    pub fn exit_code(self) -> u8 {
        match self {
            RowStatus::Optimal | RowStatus::Feasible => 0,
            RowStatus::Infeasible => 1,
            RowStatus::BadInput => 2,
            RowStatus::NumericalFailure | RowStatus::TimeLimit => 3,
        }
    }
}

impl From<SynthStatus> for RowStatus {
    fn from(s: SynthStatus) -> Self {
        match s {
            SynthStatus::Optimal => RowStatus::Optimal,
            SynthStatus::Feasible => RowStatus::Feasible,
            SynthStatus::Infeasible => RowStatus::Infeasible,
            SynthStatus::NumericalFailure => RowStatus::NumericalFailure,
            SynthStatus::TimeLimit => RowStatus::TimeLimit,
        }
    }
}

/// The batch's exit code: the largest [`RowStatus::exit_code`] of `rows` (0 for none).
pub fn batch_exit_code<'a>(rows: impl IntoIterator<Item = &'a BatchRow>) -> u8 {
    rows.into_iter()
        .map(|r| r.status.exit_code())
        .max()
        .unwrap_or(0)
}

/// One problem's summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BatchRow {
    /// `name`: the problem's name (from the file, else its stem); the output directory name when
    /// the file could not be loaded or the run panicked.
    pub name: String,
    /// `file`: the problem file's path, as given.
    pub file: String,
    /// `states`: number of states n; `None` when the problem never reached the driver (not loaded,
    /// or the run panicked).
    pub states: Option<usize>,
    /// `inputs`: number of control inputs (columns of B2); `None` as for `states`.
    pub inputs: Option<usize>,
    /// `vertices`: number of plants designed over (1 for a nominal design, else the box's vertex
    /// count); `None` as for `states`.
    pub vertices: Option<u64>,
    /// `method`: the synthesis method (`h2` or `hinf` in the CSV).
    pub method: Method,
    /// `status`: the verdict.
    pub status: RowStatus,
    /// `gamma`: the verified bound of the returned gain (H∞: on ‖T_zw‖∞, H2: on ‖T_zw‖₂); `None`
    /// without a gain.
    pub gamma: Option<f64>,
    /// `gamma_best`: the best verified level of the search (H∞; the returned gain sits at the
    /// back-off above it); `None` where the design has none.
    pub gamma_best: Option<f64>,
    /// `gamma_lower`: the certified lower bound on the optimum; `None` when none was certified.
    pub gamma_lower: Option<f64>,
    /// `verified_norm`: worst closed-loop norm of the method over the verified points (analysis
    /// code); `None` without a verification or when infinite somewhere.
    pub verified_norm: Option<f64>,
    /// `solves`: number of SDPs solved; `None` when the driver did not return a result.
    pub solves: Option<usize>,
    /// `seconds`: wall-clock time spent on the problem, s (loading, synthesis and verification by
    /// simulation; written with three decimals).
    pub seconds: f64,
    /// `verify_pass`: whether every run of the verification by simulation met the specs; `None`
    /// when it was not run (no `[specs]`/`[twip]`, no gain) or returned an error.
    pub verify_pass: Option<bool>,
    /// `verify_failed`: number of simulation runs that missed a requirement; `None` as for
    /// `verify_pass`.
    pub verify_failed: Option<usize>,
    /// `message`: one-line summary (the driver's message, or the error for `bad_input`; a
    /// verification that could not run is appended); line breaks become spaces in the CSV.
    pub message: String,
}

/// The header line's fields, in column order.
pub const COLUMNS: [&str; 16] = [
    "name",
    "file",
    "states",
    "inputs",
    "vertices",
    "method",
    "status",
    "gamma",
    "gamma_best",
    "gamma_lower",
    "verified_norm",
    "solves",
    "seconds",
    "verify_pass",
    "verify_failed",
    "message",
];

impl BatchRow {
    /// A row for a problem that never reached the solver.
    pub fn bad_input(
        name: String,
        file: String,
        method: Method,
        message: String,
        seconds: f64,
    ) -> BatchRow {
        BatchRow {
            name,
            file,
            states: None,
            inputs: None,
            vertices: None,
            method,
            status: RowStatus::BadInput,
            gamma: None,
            gamma_best: None,
            gamma_lower: None,
            verified_norm: None,
            solves: None,
            seconds,
            verify_pass: None,
            verify_failed: None,
            message,
        }
    }

    /// A row from a synthesis result; `states`, `inputs` and `vertices` describe the design.
    pub fn from_result(
        name: String,
        file: String,
        dims: (usize, usize, u64),
        r: &SynthResult,
        seconds: f64,
    ) -> BatchRow {
        let verified_norm = r.verified.as_ref().and_then(|v| match r.method {
            Method::Hinf => v.hinf_norm,
            Method::H2 => v.h2_norm,
        });
        BatchRow {
            name,
            file,
            states: Some(dims.0),
            inputs: Some(dims.1),
            vertices: Some(dims.2),
            method: r.method,
            status: r.status.into(),
            gamma: r.gamma,
            gamma_best: r.gamma_best,
            gamma_lower: r.gamma_lower,
            verified_norm,
            solves: Some(r.stats.sdp_solves),
            seconds,
            verify_pass: None,
            verify_failed: None,
            message: r.message.clone(),
        }
    }

    fn fields(&self) -> Vec<String> {
        fn opt<T: ToString>(v: Option<T>) -> String {
            v.map(|x| x.to_string()).unwrap_or_default()
        }
        // `{:?}` of f64 is the shortest representation that round-trips.
        let num = |v: Option<f64>| v.map(|x| format!("{x:?}")).unwrap_or_default();
        vec![
            self.name.clone(),
            self.file.clone(),
            opt(self.states),
            opt(self.inputs),
            opt(self.vertices),
            match self.method {
                Method::H2 => "h2".into(),
                Method::Hinf => "hinf".into(),
            },
            self.status.as_str().into(),
            num(self.gamma),
            num(self.gamma_best),
            num(self.gamma_lower),
            num(self.verified_norm),
            opt(self.solves),
            format!("{:.3}", self.seconds),
            opt(self.verify_pass),
            opt(self.verify_failed),
            self.message.replace(['\n', '\r'], " "),
        ]
    }
}

/// Writes the header line.
pub fn write_header(w: &mut dyn Write) -> std::io::Result<()> {
    let mut c = csv::Writer::from_writer(w);
    c.write_record(COLUMNS)?;
    c.flush()
}

/// Writes one row (RFC 4180 quoting where a field needs it).
pub fn write_row(w: &mut dyn Write, row: &BatchRow) -> std::io::Result<()> {
    let mut c = csv::Writer::from_writer(w);
    c.write_record(row.fields())?;
    c.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(status: RowStatus) -> BatchRow {
        let mut r = BatchRow::bad_input(
            "p".into(),
            "dir/p, q.toml".into(),
            Method::Hinf,
            "line 1\nsays \"x\"".into(),
            0.25,
        );
        r.status = status;
        r
    }

    #[test]
    fn exit_code_is_the_worst_status() {
        let rows = [row(RowStatus::Optimal), row(RowStatus::Feasible)];
        assert_eq!(batch_exit_code(&rows), 0);
        let rows = [
            row(RowStatus::Optimal),
            row(RowStatus::Infeasible),
            row(RowStatus::Feasible),
        ];
        assert_eq!(batch_exit_code(&rows), 1);
        let rows = [row(RowStatus::BadInput), row(RowStatus::Infeasible)];
        assert_eq!(batch_exit_code(&rows), 2);
        let rows = [
            row(RowStatus::BadInput),
            row(RowStatus::NumericalFailure),
            row(RowStatus::Optimal),
        ];
        assert_eq!(batch_exit_code(&rows), 3);
        let rows = [row(RowStatus::TimeLimit), row(RowStatus::BadInput)];
        assert_eq!(batch_exit_code(&rows), 3);
        assert_eq!(batch_exit_code(&[]), 0);
    }

    #[test]
    fn csv_quotes_and_round_trips() {
        let mut out = Vec::new();
        write_header(&mut out).unwrap();
        let mut r = row(RowStatus::Optimal);
        r.gamma = Some(0.1 + 0.2);
        write_row(&mut out, &r).unwrap();
        let mut rd = csv::Reader::from_reader(out.as_slice());
        assert_eq!(
            rd.headers().unwrap().iter().collect::<Vec<_>>(),
            COLUMNS.to_vec()
        );
        let rec = rd.records().next().unwrap().unwrap();
        assert_eq!(rec.len(), COLUMNS.len());
        assert_eq!(&rec[1], "dir/p, q.toml");
        assert_eq!(rec[7].parse::<f64>().unwrap(), 0.1 + 0.2); // exact round trip
        assert_eq!(&rec[6], "optimal");
        let at = |name: &str| COLUMNS.iter().position(|c| *c == name).unwrap();
        assert_eq!(&rec[at("gamma_best")], "");
        assert_eq!(&rec[at("gamma_lower")], "");
        assert_eq!(&rec[at("message")], "line 1 says \"x\"");
    }
}
