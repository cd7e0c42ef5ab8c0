//! Raw command-line flags (clap). Validation into typed jobs happens in each command's module.

use clap::{Parser, Subcommand};
use std::path::PathBuf;

/// Robust state-feedback H2 / H-infinity synthesis with LMIs (Clarabel), verified across the
/// uncertainty box. Convention: u = -K x.
#[derive(Debug, Parser)]
#[command(name = "lmisyn", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Open-loop facts of a problem, or the closed loop of a gain at the nominal point and every vertex.
    Analyze(AnalyzeArgs),
}

#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// Problem file (TOML).
    pub problem: PathBuf,
    /// Gain file (CSV, nu rows x n columns, u = -K x).
    #[arg(long)]
    pub gain: Option<PathBuf>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}
