//! # lmisyn
//!
//! Robust state-feedback H2 and H-infinity controller synthesis with linear matrix inequalities,
//! solved by Clarabel, with every gain verified a posteriori across the uncertainty box.
//!
//! Data flows one way: problem file → [`plant`] → ([`synth`] | [`riccati`]) → gain →
//! ([`analysis`], [`sim`]) → [`report`]. Only the binary opens files for writing or talks to the
//! terminal.
//!
//! Sign convention everywhere: `u = -K x`.
//!
//! # The library in one page
//!
//! | entry point | what it does |
//! | --- | --- |
//! | [`Problem::from_file`], [`Problem::from_toml_str`] | a problem file (`docs/contracts.md`) → an [`UncertainPlant`] |
//! | [`Plant::new`], [`UncertainPlant::new`] | the same, built in code |
//! | [`synthesize`] | an LMI design (H2 / H∞, nominal or robust over every vertex), verified → [`SynthResult`] |
//! | [`riccati_baseline`] | the Riccati design of the nominal plant (LQR / H∞ central gain), verified → [`RiccatiResult`] |
//! | [`compare()`] | both of the above side by side → [`Comparison`] |
//! | [`analyze_gain`] | a gain's closed-loop eigenvalues, H2 and H∞ norms at the nominal point and every vertex |
//! | [`verify()`] | a gain simulated at the nominal point, every vertex and seeded samples of the box → [`VerifyReport`] |
//! | [`lmi`] | the LMI modelling layer over Clarabel, for writing an LMI directly |
//!
//! [`prelude`] re-exports these. Numerical outcomes are statuses ([`SynthStatus`],
//! [`lmi::SolveStatus`]); errors (each module's `…Error` enum) are bad requests.
//!
//! Reproducibility: call [`lmi::single_threaded_blas`] once before the first solve. OpenBLAS's
//! own threads change the reduction order of Clarabel's dense blocks from run to run (and only
//! oversubscribe the cores that lmisyn's rayon loops already use); the binary calls it first.
//!
//! ```
//! use lmisyn::prelude::*;
//!
//! // x' = x + w + u, z = [x; u]: the LQR optimum is P = 1 + √2, ‖T_zw‖₂ = √P.
//! let plant = UncertainPlant::certain(lmisyn::plant::examples::scalar_plant(1.0, 1.0));
//! let options = SynthOptions { method: Method::H2, ..SynthOptions::default() };
//! let result = synthesize(&plant, &options, &mut Silent)?;
//! assert_eq!(result.status, SynthStatus::Optimal);
//! let p = 1.0 + 2f64.sqrt();
//! assert!((result.gamma.unwrap() - p.sqrt()).abs() < 1e-6 * p.sqrt());
//! let k = result.k.unwrap();
//! assert!((k[(0, 0)] - p).abs() < 1e-5 * p); // K = b P, u = −K x
//! # Ok::<(), lmisyn::synth::SynthError>(())
//! ```

// Clarabel's PSD cone calls BLAS/LAPACK; this links the system OpenBLAS.
extern crate openblas_src;

pub mod analysis;
pub mod batch;
pub mod compare;
pub mod linalg;
pub mod lmi;
pub mod plant;
pub mod problem;
pub mod report;
pub mod riccati;
pub mod sim;
pub mod study;
pub mod synth;
pub mod twip;
pub mod verify;

pub use analysis::{analyze_gain, analyze_open_loop, GainAnalysis, OpenLoopAnalysis};
pub use compare::{compare, Comparison};
pub use plant::{Plant, PlantDirection, UncertainParameter, UncertainPlant};
pub use problem::{Problem, ProblemError};
pub use riccati::{riccati_baseline, BaselineOptions, RiccatiResult};
pub use synth::{synthesize, Method, Silent, SynthError, SynthOptions, SynthResult, SynthStatus};
pub use verify::{verify, VerifyOptions, VerifyReport};

/// The entry points and the types their signatures need, for `use lmisyn::prelude::*`.
pub mod prelude {
    pub use crate::{
        analyze_gain, analyze_open_loop, compare, riccati_baseline, synthesize, verify,
        BaselineOptions, Comparison, GainAnalysis, Method, OpenLoopAnalysis, Plant, PlantDirection,
        Problem, ProblemError, RiccatiResult, Silent, SynthError, SynthOptions, SynthResult,
        SynthStatus, UncertainParameter, UncertainPlant, VerifyOptions, VerifyReport,
    };
}
