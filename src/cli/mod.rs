//! The command line: clap flags (raw) → validated jobs → library calls → rendered output.
//! Only this layer opens files, writes to the terminal and chooses exit codes.

pub mod analyze;
pub mod args;
pub mod batch;
pub mod compare;
pub mod exit;
pub mod load;
pub mod option_flag;
pub mod output;
pub mod paper;
pub mod progress;
pub mod riccati;
pub mod sweep;
pub mod synth;
pub mod temporary;
pub mod verify;

pub use exit::{CliError, ExitCode};
