//! Time-domain simulation of closed loops `u = sat(−K (x − x_ref(t)) + u_ff)` on the linear plant at
//! any δ ([`LinearDynamics`]) or on any [`Dynamics`] (the nonlinear TWIP), with references,
//! disturbances through `B1`, actuator saturation, per-run metrics and a check against the paper's
//! specs.
//!
//! Pipeline: [`Scenario`] + gain + [`Dynamics`] → [`simulate`] (segment-wise integration with
//! [`IntegratorConfig::Rk4`] or [`IntegratorConfig::DormandPrince`]) → [`Trajectory`] →
//! [`RunMetrics`] → [`SimSpec::check`].

mod closed_loop;
mod dormand_prince;
mod dynamics;
mod growth;
mod integrator;
mod metrics;
mod noise;
mod rk4;
mod scenario;
mod simulate;
mod spec;

#[cfg(test)]
mod verification_tests;

pub use closed_loop::ClosedLoop;
pub use dormand_prince::{DormandPrince, Tolerances};
pub use dynamics::{Dynamics, LinearDynamics};
pub use growth::tail_growth_rate;
pub use integrator::{
    Integrator, IntegratorConfig, IntegratorError, InvalidSetting, Observe, OdeSystem, SegmentEnd,
};
pub use metrics::{
    settling_time, time_positive, ChannelMetrics, InputMetrics, MetricSettings, RunMetrics,
};
pub use noise::{standard_normals, HeldNoise};
pub use rk4::Rk4;
pub use scenario::{
    Disturbance, DivergenceTest, Reference, ReferenceShape, Scenario, ScenarioError,
};
pub use simulate::{simulate, DivergenceCause, RunStatus, SimError, Trajectory};
pub use spec::{SimSpec, SpecError, SpecViolation};
