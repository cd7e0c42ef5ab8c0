//! Errors of batch runs and sweeps: bad requests only. A problem that fails inside a batch is a
//! row with a status, not an error.

/// Why a batch run or a sweep could not be started (a bad request, not a failed problem).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    /// A shard that is not `I/N` with `1 ≤ I ≤ N` (from [`crate::batch::Shard::new`] or
    /// parsing); holds the offending text.
    #[error("shard `{0}`: expected I/N with 1 <= I <= N")]
    BadShard(String),
    /// A scale grid that does not parse or is invalid (see [`crate::batch::ScaleGrid::new`]);
    /// holds the offending text. [`crate::batch::sweep()`] also returns it, with a message in
    /// place of the grid, for a `limit_rtol` outside (0, 1).
    #[error("scale grid `{0}`: expected START:STOP:STEPS with 0 <= START <= STOP finite and STEPS >= 1 points (STEPS = 1 needs START = STOP)")]
    BadGrid(String),
    /// The rayon pool of [`crate::batch::run_batch`] could not be built.
    #[error("cannot start {threads} worker threads: {message}")]
    ThreadPool {
        /// The requested number of worker threads (0: rayon's default, one per core).
        threads: usize,
        /// rayon's error message.
        message: String,
    },
    /// The synthesis options were rejected, or (in a sweep) a synthesis at one scale returned an
    /// error; in a batch run a problem's synthesis error is a `bad_input` row instead.
    #[error(transparent)]
    Synth(#[from] crate::synth::SynthError),
}
