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
    /// The seed paper's study on both TWIP models: open-loop poles, the printed gains, our H2 and
    /// H-infinity designs (nominal and robust), LMI vs Riccati, the largest robust box, responses
    /// from the paper's x0 and in tracking (linear and nonlinear), verification across the box;
    /// writes summary.md, study.json, CSVs, gains and SVG figures.
    Paper(PaperArgs),
    /// Open-loop facts of a problem, or the closed loop of a gain at the nominal point and every vertex.
    Analyze(AnalyzeArgs),
    /// LMI synthesis (Clarabel): H2 or H-infinity state feedback, robust over every vertex of the
    /// box unless --nominal; gamma by bisection; every result verified.
    Synth(SynthArgs),
    /// Simulate the closed loop at the nominal point, every vertex and N samples; check the specs.
    Verify(VerifyArgs),
    /// LMI and Riccati designs side by side on the nominal plant, each verified.
    Compare(CompareArgs),
    /// Riccati baseline on the nominal plant: LQR/H2 optimum, or H-infinity gamma* by bisection
    /// with the central gain at a back-off; every gain verified by the analysis code.
    Riccati(RiccatiArgs),
    /// Synthesis for many problem files in parallel: DIR/batch.csv (one row per problem, sorted by
    /// path) and DIR/<name>/{result.json,K.csv}. Exit code: the worst over the problems.
    Batch(BatchArgs),
    /// Robust synthesis over a grid of scales of the uncertainty box, and the largest scale at
    /// which a robust controller exists.
    Sweep(SweepArgs),
}

#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// Problem file (TOML).
    pub problem: PathBuf,
    /// Gain file (CSV, nu rows x n columns, u = -K x).
    #[arg(long)]
    pub gain: Option<PathBuf>,
    /// With --gain: the worst case over the whole box, not only its vertices: lower bounds on
    /// the worst spectral abscissa and H-infinity norm by a seeded multi-start search, upper
    /// bounds certified by analysis LMIs (common and vertex-dependent Lyapunov matrices), the
    /// worst delta and the verdict.
    #[arg(long, requires = "gain")]
    pub worst_case: bool,
    /// --worst-case: number of quasi-random (Halton) starting points of the searches.
    #[arg(long, value_name = "N", default_value_t = 64, requires = "worst_case")]
    pub starts: usize,
    /// --worst-case: seed of the quasi-random starts.
    #[arg(long, value_name = "S", default_value_t = 0, requires = "worst_case")]
    pub seed: u64,
    /// --worst-case: wall-clock budget in seconds; no search step or SDP starts after it and the
    /// bounds found by then are reported (the vertex-P SDPs of a 256-vertex box take ~15 s each).
    #[arg(
        long,
        value_name = "S",
        default_value_t = 30.0,
        requires = "worst_case"
    )]
    pub time_limit: f64,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum MethodArg {
    H2,
    Hinf,
}

/// `synth --method`: a norm, or a multi-objective design.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SynthMethodArg {
    H2,
    Hinf,
    /// Mixed H2/H-infinity: minimise A*gamma^2 + B*nu^2 (or nu under --hinf-bound).
    Mixed,
    /// Pole placement: the poles in the --region(s) at every vertex, smallest gain bound.
    Place,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SearchArg {
    Bisect,
    Direct,
    Dual,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LyapunovArg {
    /// One Lyapunov matrix for the whole box (quadratic stability; covers time-varying
    /// parameters).
    Common,
    /// One Lyapunov matrix per vertex with a common slack (extended LMIs; never worse than
    /// common; constant parameters only).
    Vertex,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum VerticesArg {
    Active,
    All,
}

#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// Problem file (TOML).
    pub problem: PathBuf,
    /// Norm to minimise, or a multi-objective design (mixed H2/H-infinity, pole placement).
    #[arg(long, value_enum)]
    pub method: SynthMethodArg,
    /// Design for the nominal plant only (default: robust over every vertex of the box).
    #[arg(long)]
    pub nominal: bool,
    /// Closed-loop pole region at every vertex (repeatable: their intersection; added to the
    /// file's [[region]] tables): re<-A (Re s < -A), disk:CENTER,RADIUS, sector:ANGLE_DEG
    /// (damping > cos ANGLE), imag<B (|Im s| < B).
    #[arg(long = "region", value_name = "SPEC")]
    pub regions: Vec<String>,
    /// --method mixed: the weight A of gamma^2 (H-infinity bound on w -> z).
    #[arg(long, value_name = "A")]
    pub hinf_weight: Option<f64>,
    /// --method mixed: the weight B of nu^2 (H2 bound on w -> z2; z without C2 in the file).
    #[arg(long, value_name = "B")]
    pub h2_weight: Option<f64>,
    /// --method mixed: minimise the H2 bound subject to gamma <= G0 instead of the weighted sum.
    #[arg(long, value_name = "G0")]
    pub hinf_bound: Option<f64>,
    /// H-infinity: bisection on gamma (feasibility SDPs), one direct min-gamma SDP, or `dual`
    /// (experimental): margin SDPs that each decide, a certified lower bound from their repaired
    /// duals, the gain under a bound on ||K||_2.
    #[arg(long, value_enum, default_value = "bisect")]
    pub search: SearchArg,
    /// Relative tolerance of the gamma bisection.
    #[arg(long, default_value_t = lmisyn::synth::DEFAULT_RTOL)]
    pub rtol: f64,
    /// Active-vertex strategy (exact), or every vertex in one SDP.
    #[arg(long, value_enum, default_value = "active")]
    pub vertices: VerticesArg,
    /// Robust designs: one Lyapunov matrix for the box, or one per vertex (H2 and H-infinity,
    /// with or without --region; a certificate for constant parameters only, never a worse
    /// level than common).
    #[arg(long, value_enum, default_value = "common")]
    pub lyapunov: LyapunovArg,
    /// Relative back-off of the returned H-infinity gain above the best gamma (trades gamma for a
    /// smaller, better-conditioned gain; 0 = the best level's own gain).
    #[arg(long, default_value_t = lmisyn::synth::DEFAULT_BACKOFF)]
    pub backoff: f64,
    /// H-infinity with --search dual: bound ||K||_2 <= G by an LMI (sufficient); the result notes
    /// the gamma it costs.
    #[arg(long, value_name = "G")]
    pub max_gain: Option<f64>,
    /// Decay-rate margin: every closed-loop pole left of -ALPHA at every vertex.
    #[arg(long, default_value_t = 0.0)]
    pub alpha: f64,
    /// Strictness margin of the LMIs (in the solver's recentred coordinates).
    #[arg(long, default_value_t = lmisyn::synth::DEFAULT_MARGIN)]
    pub margin: f64,
    /// Nominal H2: skip the LQR LMI in P (whose gain, when it verifies within 1e-6 of the LMI's
    /// certified lower bound, is reported without the (X, Y) SDP) and solve only the (X, Y) SDP.
    #[arg(long)]
    pub no_lqr_lmi: bool,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Write K.csv, X.csv and result.json into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Write every SDP exactly as Clarabel received it (JSON, loadable by Clarabel) into this directory.
    #[arg(long)]
    pub dump_sdp: Option<PathBuf>,
    /// No progress output on stderr.
    #[arg(long, short)]
    pub quiet: bool,
    /// Print one line per SDP solve (label, solver status, iterations, time) on stderr.
    #[arg(long)]
    pub trace: bool,
    /// Wall-clock budget of the whole synthesis, in seconds: no SDP starts after it, each gets
    /// the time left. Out of time: the best verified gain with a note, else status time_limit
    /// (exit 3).
    #[arg(long, value_name = "S")]
    pub time_limit: Option<f64>,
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
    /// Leave out the worst-case analysis over the whole box (search and analysis LMIs).
    #[arg(long)]
    pub no_worst_case: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelArg {
    Linear,
    Nonlinear,
}
#[derive(Debug, clap::Args)]
pub struct RiccatiArgs {
    /// Problem file (TOML); only its nominal plant is used.
    pub problem: PathBuf,
    /// Norm to minimise.
    #[arg(long, value_enum)]
    pub method: MethodArg,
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

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CompareMethodArg {
    H2,
    Hinf,
    Both,
}

#[derive(Debug, clap::Args)]
pub struct CompareArgs {
    /// Problem file (TOML).
    pub problem: PathBuf,
    /// Which designs to compare.
    #[arg(long, value_enum, default_value = "both")]
    pub method: CompareMethodArg,
    /// Relative back-off of both H-infinity gains above their best gamma.
    #[arg(long, default_value_t = lmisyn::synth::DEFAULT_BACKOFF)]
    pub backoff: f64,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
    /// Write compare.json and the gains (K_lmi_<method>.csv, K_riccati_<method>.csv) into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct BatchArgs {
    /// Problem files (TOML); sorted by path, duplicates removed.
    #[arg(required = true)]
    pub problems: Vec<PathBuf>,
    /// Norm to minimise.
    #[arg(long, value_enum, default_value = "hinf")]
    pub method: MethodArg,
    /// Design for the nominal plants only (default: robust over every vertex of each box).
    #[arg(long)]
    pub nominal: bool,
    /// Nominal H2: solve only the (X, Y) SDP, not the LQR LMI in P first (as synth --no-lqr-lmi).
    #[arg(long)]
    pub no_lqr_lmi: bool,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Take the I-th of N deterministic slices of the sorted file list (1-based): the files at
    /// sorted index j with j mod N = I-1.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Output directory: batch.csv and one sub-directory per problem.
    #[arg(long)]
    pub out: PathBuf,
    /// Wall-clock budget of each problem's synthesis, in seconds ("inf": none), as synth
    /// --time-limit: out of time, the best verified gain or status time_limit.
    #[arg(long, value_name = "S", default_value_t = 60.0)]
    pub timeout_per_problem: f64,
    /// Seeded samples of the box in the verification of problems with [specs] or [twip]
    /// (besides the nominal point and the vertices).
    #[arg(long, default_value_t = 0)]
    pub verify_samples: usize,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct SweepArgs {
    /// Problem file (TOML) with at least one [[uncertainty]] parameter.
    pub problem: PathBuf,
    /// STEPS equally spaced scales of the box from START to STOP (inclusive).
    #[arg(long, value_name = "START:STOP:STEPS")]
    pub scale: String,
    /// Norm to minimise.
    #[arg(long, value_enum, default_value = "hinf")]
    pub method: MethodArg,
    /// One Lyapunov matrix for the box at every scale, or one per vertex (constant parameters;
    /// the limit is then the largest box with a verified vertex-dependent design).
    #[arg(long, value_enum, default_value = "common")]
    pub lyapunov: LyapunovArg,
    /// Write sweep.csv, sweep.svg and sweep.json into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// No progress output on stderr.
    #[arg(long, short)]
    pub quiet: bool,
}

#[derive(Debug, clap::Args)]
pub struct PaperArgs {
    /// Output directory.
    #[arg(long, default_value = "results/paper")]
    pub out: PathBuf,
    /// Directory holding twip_paper.toml, twip_table21.toml and paper/K_h2.csv, paper/K_hinf.csv.
    #[arg(long, default_value = "problems")]
    pub problems: PathBuf,
    /// Seeded samples of each box in the verification, besides the nominal point and the vertices.
    #[arg(long, default_value_t = 100)]
    pub samples: usize,
}
