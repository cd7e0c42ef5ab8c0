//! Verification by simulation across the parameter box: the closed loop `u = −K x` at the nominal
//! point, every vertex and N seeded samples, each run judged against the time-domain specs, with
//! per-run records streamed to a sink, aggregates (worst run per metric with its δ) and the
//! min/max envelope of the responses.
//!
//! - `driver` — [`verify`], the spec choice ([`resolve_spec`]), [`Model`] linear / nonlinear;
//! - `record` — one run's figures and violations;
//! - `aggregate` — counts and worst runs;
//! - `envelope` — pointwise min/max over runs;
//! - `twip_dynamics` — the nonlinear TWIP as [`crate::sim::Dynamics`];
//! - [`csv`], [`text`], [`plots`] — renderings (to any writer; SVG through [`crate::report::plot`]);
//! - `error` — [`VerifyError`].

pub(crate) mod aggregate;
pub mod csv;
pub(crate) mod driver;
pub(crate) mod envelope;
pub(crate) mod error;
pub(crate) mod names;
pub mod plots;
pub(crate) mod record;
pub mod text;
pub(crate) mod twip_dynamics;

pub use aggregate::{Aggregates, Worst, WorstRuns};
pub use driver::{resolve_spec, verify, Model, VerifyOptions, VerifyReport};
pub use envelope::Envelope;
pub use error::VerifyError;
pub use names::Names;
pub use record::{PointKind, RunId, RunRecord};
pub use twip_dynamics::TwipDynamics;
