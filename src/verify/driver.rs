//! The verification driver: simulate the closed loop `u = −K x` at the nominal point, every vertex
//! and N seeded uniform samples of the box, in parallel (rayon), in chunks.
//!
//! Each chunk's records are handed to the caller's sink in run order as the chunk completes
//! (nominal, vertices 0 … 2^k − 1, samples 0 … N − 1), and folded into [`Aggregates`] and the
//! [`Envelope`]; only those and the nominal trajectory are kept, so memory does not grow with N.
//! The envelope covers the runs that completed (diverged runs stop at an arbitrary size and would
//! only flatten the plot; they are counted in [`Aggregates::diverged`]).
//!
//! Spec: the problem's `[specs]`; else [`SimSpec::default`] (the paper's) for a `[twip]` problem;
//! a generic plant must give `[specs]` (no default initial state or channel makes sense for it).

use super::aggregate::Aggregates;
use super::envelope::Envelope;
use super::error::VerifyError;
use super::record::{PointKind, RunId, RunRecord};
use super::twip_dynamics::TwipDynamics;
use crate::plant::{BoxPoint, Plant};
use crate::problem::Problem;
use crate::sim::{simulate, LinearDynamics, RunMetrics, Scenario, SimSpec, Trajectory};
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::Serialize;

/// Largest number of uncertain parameters verify enumerates the vertices of (2^20 runs).
pub const MAX_VERTEX_PARAMETERS: usize = crate::plant::MAX_ENUMERATED_PARAMETERS;

/// Which plant model is simulated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// `x' = A(δ) x + B2(δ) u`.
    #[default]
    Linear,
    /// The nonlinear TWIP at the box point, [`crate::twip::TwipSection::nonlinear_at`].
    Nonlinear,
}

/// Options of a verification.
#[derive(Debug, Clone, PartialEq)]
pub struct VerifyOptions {
    /// Number of uniform samples of the box (besides the nominal point and the vertices).
    pub samples: usize,
    /// Seed of the sample generator (ChaCha8): the same seed gives the same samples (default 0).
    pub seed: u64,
    /// The plant model simulated (default linear).
    pub model: Model,
    /// Runs per parallel chunk (memory bound of the in-flight records).
    pub chunk: usize,
    /// At most this many failing runs are kept in [`VerifyReport::failed_runs`].
    pub keep_failed: usize,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        VerifyOptions {
            samples: 0,
            seed: 0,
            model: Model::Linear,
            chunk: 512,
            keep_failed: 20,
        }
    }
}

/// Everything a verification keeps.
#[derive(Debug, Clone)]
pub struct VerifyReport {
    /// The spec the runs were judged against (see [`resolve_spec`]).
    pub spec: SimSpec,
    /// The plant model simulated.
    pub model: Model,
    /// Number of vertex runs, 2^k for k uncertain parameters (1 for a certain plant).
    pub vertices: u64,
    /// Number of seeded uniform samples run.
    pub samples: usize,
    /// Seed of the samples.
    pub seed: u64,
    /// Counts, violation counts and worst runs over every run (nominal, vertices, samples).
    pub aggregates: Aggregates,
    /// The nominal point's record.
    pub nominal: RunRecord,
    /// The nominal run's trajectory (the line in the figures).
    pub nominal_trajectory: Trajectory,
    /// Min/max envelope of the runs that completed (diverged runs are left out).
    pub envelope: Envelope,
    /// The first failing runs, in run order.
    pub failed_runs: Vec<RunRecord>,
}

/// The spec a problem is verified against (see the module docs).
pub fn resolve_spec(problem: &Problem) -> Result<SimSpec, VerifyError> {
    let spec = match (&problem.specs, &problem.twip) {
        (Some(s), _) => s.clone(),
        (None, Some(_)) => SimSpec::default(),
        (None, None) => return Err(VerifyError::SpecRequired),
    };
    spec.validate(problem.plant.nominal.n_states())?;
    Ok(spec)
}

struct Job<'a> {
    problem: &'a Problem,
    gain: &'a DMatrix<f64>,
    spec: &'a SimSpec,
    scenario: Scenario,
    model: Model,
}

impl Job<'_> {
    fn simulate(&self, delta: &[f64], plant: &Plant) -> Result<Trajectory, VerifyError> {
        let integrator = &self.spec.integrator;
        Ok(match self.model {
            Model::Linear => simulate(
                &LinearDynamics::new(plant),
                self.gain,
                &self.scenario,
                integrator,
            )?,
            Model::Nonlinear => {
                let twip = self
                    .problem
                    .twip
                    .as_ref()
                    .ok_or(VerifyError::NonlinearNeedsTwip)?;
                let dynamics = TwipDynamics::new(twip.nonlinear_at(delta)?, plant.b1.clone());
                simulate(&dynamics, self.gain, &self.scenario, integrator)?
            }
        })
    }

    fn run(&self, id: RunId, point: &BoxPoint) -> Result<(RunRecord, Trajectory), VerifyError> {
        let traj = self.simulate(&point.delta, &point.plant)?;
        let metrics =
            RunMetrics::from_trajectory(&traj, &self.scenario, &self.spec.metric_settings());
        Ok((
            RunRecord::new(id, point.delta.clone(), &traj, &metrics, self.spec),
            traj,
        ))
    }
}

type Folded = Result<(Vec<RunRecord>, Envelope), VerifyError>;

/// Verifies `gain` on `problem`. `sink` receives every record in run order; `progress(1)` is
/// called once per finished run (from worker threads).
///
/// ```
/// use lmisyn::prelude::*;
/// use lmisyn::problem::gain_file::read_gain;
///
/// let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
/// let problem = Problem::from_file(&root.join("problems/twip_paper.toml"))?;
/// let file = std::fs::File::open(root.join("problems/paper/K_h2.csv"))?;
/// let k = read_gain(file, "K_h2.csv")?;
/// let options = VerifyOptions { samples: 4, ..VerifyOptions::default() };
/// let report = verify(&problem, &k, &options, &mut |_| Ok(()), &|_: u64| {})?;
/// // The nominal point, the 256 vertices of the ±5 % box and the 4 samples.
/// assert_eq!(report.aggregates.runs, 1 + 256 + 4);
/// assert!(report.nominal.stable);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn verify(
    problem: &Problem,
    gain: &DMatrix<f64>,
    options: &VerifyOptions,
    sink: &mut dyn FnMut(&RunRecord) -> std::io::Result<()>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<VerifyReport, VerifyError> {
    let plant = &problem.plant;
    let nominal = &plant.nominal;
    let (nu, nx) = (nominal.n_inputs(), nominal.n_states());
    if (gain.nrows(), gain.ncols()) != (nu, nx) {
        return Err(VerifyError::GainShape {
            rows: nu,
            cols: nx,
            found_rows: gain.nrows(),
            found_cols: gain.ncols(),
        });
    }
    if let Some((i, &value)) = gain.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(VerifyError::NonFiniteGain {
            row: i % nu,
            col: i / nu,
            value,
        });
    }
    if options.model == Model::Nonlinear && problem.twip.is_none() {
        return Err(VerifyError::NonlinearNeedsTwip);
    }
    let k = plant.n_parameters();
    if k > MAX_VERTEX_PARAMETERS {
        return Err(VerifyError::TooManyVertices {
            parameters: k,
            max: MAX_VERTEX_PARAMETERS,
        });
    }
    let spec = resolve_spec(problem)?;
    let scenario = spec.scenario(nu);
    let job = Job {
        problem,
        gain,
        spec: &spec,
        scenario,
        model: options.model,
    };
    let times = job.scenario.output_times();
    let chunk = options.chunk.max(1);

    let mut aggregates = Aggregates::default();
    let mut envelope = Envelope::new(times.clone(), nx, nu);
    let mut failed_runs = Vec::new();
    let mut accept = |records: &[RunRecord],
                      agg: &mut Aggregates,
                      sink: &mut dyn FnMut(&RunRecord) -> std::io::Result<()>|
     -> Result<(), VerifyError> {
        for r in records {
            sink(r)?;
            agg.add(r);
            if !r.pass && failed_runs.len() < options.keep_failed {
                failed_runs.push(r.clone());
            }
        }
        Ok(())
    };

    let (nominal_record, nominal_trajectory) = job.run(
        RunId {
            kind: PointKind::Nominal,
            index: 0,
        },
        &plant.nominal_point(),
    )?;
    progress(1);
    if nominal_record.stable {
        envelope.add(&nominal_trajectory);
    }
    accept(std::slice::from_ref(&nominal_record), &mut aggregates, sink)?;

    let run_chunk = |points: Vec<(RunId, BoxPoint)>| -> Folded {
        let empty = || Envelope::new(times.clone(), nx, nu);
        points
            .into_par_iter()
            .fold(
                || Ok((Vec::new(), empty())),
                |acc: Folded, (id, point)| {
                    let (mut records, mut env) = acc?;
                    let (record, traj) = job.run(id, &point)?;
                    if record.stable {
                        env.add(&traj);
                    }
                    progress(1);
                    records.push(record);
                    Ok((records, env))
                },
            )
            .reduce(
                || Ok((Vec::new(), empty())),
                |a, b| {
                    let (mut ra, mut ea) = a?;
                    let (rb, eb) = b?;
                    ra.extend(rb);
                    ea.merge(&eb);
                    Ok((ra, ea))
                },
            )
    };
    let mut finish_chunk = |points: Vec<(RunId, BoxPoint)>,
                            agg: &mut Aggregates,
                            env: &mut Envelope|
     -> Result<(), VerifyError> {
        let (mut records, chunk_env) = run_chunk(points)?;
        records.sort_by_key(|r| r.id);
        env.merge(&chunk_env);
        accept(&records, agg, sink)
    };

    let vertices = plant.vertex_count();
    let mut start = 0u64;
    while start < vertices {
        let end = (start + chunk as u64).min(vertices);
        let points = (start..end)
            .map(|i| {
                (
                    RunId {
                        kind: PointKind::Vertex,
                        index: i,
                    },
                    plant.vertex(i),
                )
            })
            .collect();
        finish_chunk(points, &mut aggregates, &mut envelope)?;
        start = end;
    }
    let mut samples = plant
        .samples(options.samples, options.seed)
        .enumerate()
        .peekable();
    while samples.peek().is_some() {
        let points = samples
            .by_ref()
            .take(chunk)
            .map(|(i, p)| {
                (
                    RunId {
                        kind: PointKind::Sample,
                        index: i as u64,
                    },
                    p,
                )
            })
            .collect();
        finish_chunk(points, &mut aggregates, &mut envelope)?;
    }

    Ok(VerifyReport {
        spec,
        model: options.model,
        vertices,
        samples: options.samples,
        seed: options.seed,
        aggregates,
        nominal: nominal_record,
        nominal_trajectory,
        envelope,
        failed_runs,
    })
}
