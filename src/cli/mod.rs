//! The command line: clap flags (raw) → validated jobs → library calls → rendered output.
//! Only this layer opens files, writes to the terminal and chooses exit codes.

pub mod args;
pub mod exit;
pub mod load;
pub mod output;
pub mod analyze;
pub mod compare;
pub mod batch;
pub mod progress;
pub mod sweep;
pub mod synth;
pub mod verify;
pub mod riccati;

pub use exit::{CliError, ExitCode};
