//! The flag behind an option the library refused. [`SynthOptions::validate`] names the field
//! (`rtol`, `max_gain`, `time_limit`), which is right for library use; on the command line the
//! message must name the flag the user typed (`--rtol`, `--max-gain`, `--time-limit`). The flag is
//! looked up in the command's own clap arguments, whose ids are the field names, so a message
//! can only name a flag that the command has.
//!
//! [`SynthOptions::validate`]: lmisyn::synth::SynthOptions::validate

use super::CliError;
use anyhow::anyhow;
use lmisyn::report::format::error_chain;
use lmisyn::synth::SynthError;

/// Exit 2 for an option error of a command whose flags are `A`: `--FLAG VALUE: expected ...`
/// when the refused field is one of `A`'s flags, else the library's message.
pub fn option_error<A: clap::Args>(e: &SynthError) -> CliError {
    if let SynthError::InvalidOption {
        field,
        value,
        expected,
    } = e
    {
        let command = A::augment_args(clap::Command::new("lmisyn"));
        let long = command
            .get_arguments()
            .find(|a| a.get_id().as_str() == *field)
            .and_then(|a| a.get_long());
        if let Some(long) = long {
            return CliError::bad_input(anyhow!("--{long} {value}: expected {expected}"));
        }
    }
    CliError::bad_input(anyhow!("{}", error_chain(e)))
}
