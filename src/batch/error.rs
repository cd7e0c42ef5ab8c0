//! Errors of batch runs and sweeps: bad requests only. A problem that fails inside a batch is a
//! row with a status, not an error.

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BatchError {
    #[error("shard `{0}`: expected I/N with 1 <= I <= N")]
    BadShard(String),
    #[error("scale grid `{0}`: expected START:STOP:STEPS with 0 <= START <= STOP finite and STEPS >= 1 points (STEPS = 1 needs START = STOP)")]
    BadGrid(String),
    #[error("cannot start {threads} worker threads: {message}")]
    ThreadPool { threads: usize, message: String },
    #[error(transparent)]
    Synth(#[from] crate::synth::SynthError),
}
