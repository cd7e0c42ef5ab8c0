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
    /// Simulate the closed loop at the nominal point, every vertex and N samples; check the specs.
    Verify(VerifyArgs),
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

#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["gain", "result"])))]
pub struct VerifyArgs {
    /// Problem file (TOML).
    pub problem: PathBuf,
    /// Gain file (CSV, nu rows x n columns, u = -K x).
    #[arg(long)]
    pub gain: Option<PathBuf>,
    /// Synthesis result JSON; its key `K` (array of rows) is the gain.
    #[arg(long)]
    pub result: Option<PathBuf>,
    /// Number of seeded uniform samples of the box, besides the nominal point and the vertices.
    #[arg(long, default_value_t = 100)]
    pub samples: usize,
    /// Seed of the sample generator (ChaCha8).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Plant model to simulate.
    #[arg(long, value_enum, default_value_t = ModelArg::Linear)]
    pub model: ModelArg,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Write runs.csv (one row per run), verify.json and SVG plots into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    Linear,
    Nonlinear,
}
