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
    /// Riccati baseline on the nominal plant: LQR/H2 optimum, or H-infinity gamma* by bisection
    /// with the central gain at a back-off; every gain verified by the analysis code.
    Riccati(RiccatiArgs),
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RiccatiMethodArg {
    H2,
    Hinf,
}

#[derive(Debug, clap::Args)]
pub struct RiccatiArgs {
    /// Problem file (TOML); only its nominal plant is used.
    pub problem: PathBuf,
    /// Norm to minimise.
    #[arg(long, value_enum)]
    pub method: RiccatiMethodArg,
    /// H-infinity: relative back-off of the returned gain above gamma* (default: the library's).
    #[arg(long)]
    pub backoff: Option<f64>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write K.csv, P.csv and result.json into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}
