//! Many designs at once: batch runs over problem files and sweeps over the uncertainty size.
//!
//! - `jobs` — the deterministic job list, `I/N` sharding, output names;
//! - `runner` — the parallel runner (rayon pool, observer per finished problem);
//! - [`row`] — one CSV row per problem, statuses and the batch exit-code rule;
//! - `grid`, `sweep` — scale grids, robust designs per scale, the feasibility limit, the
//!   monotonicity check; `sweep_bound` — the best verified bound per scale (a larger box's
//!   design serves the smaller ones); [`sweep_output`] — the sweep's CSV and SVG (to any writer);
//! - `error` — [`BatchError`].

pub(crate) mod error;
pub(crate) mod grid;
pub(crate) mod jobs;
pub mod row;
pub(crate) mod runner;
pub(crate) mod sweep;
pub(crate) mod sweep_bound;
pub mod sweep_output;

pub use error::BatchError;
pub use grid::ScaleGrid;
pub use jobs::{job_list, output_names, Shard};
pub use row::{batch_exit_code, BatchRow, RowStatus};
pub use runner::{run_batch, BatchObserver, BatchOptions, Loader, ProblemOutcome, Quiet};
pub use sweep::{sweep, FeasibilityLimit, LimitKind, SweepOptions, SweepPoint, SweepReport};
pub use sweep_bound::SweepNote;
