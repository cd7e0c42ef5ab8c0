//! The seed paper's study on both TWIP models (`lmisyn paper`): open-loop poles, the printed
//! gains, our H2 / H∞ designs (nominal and robust), LMI against Riccati, the largest box a
//! robust design covers, responses from the paper's x0 and in position tracking (linear and
//! nonlinear), and verification across the box.
//!
//! - `reference` — the paper's printed numbers, each with its source;
//! - `paper` — the orchestration ([`run_study`]) and the result types;
//! - [`summary`] — `summary.md`; [`tables`] — the CSV tables; [`figures`] — the SVG figures
//!   (all rendered to any writer);
//! - `error` — [`StudyError`].

pub(crate) mod error;
pub mod figures;
pub(crate) mod paper;
pub(crate) mod reference;
pub mod summary;
pub mod tables;

pub use error::StudyError;
pub use paper::{
    run_study, GainInput, ModelInput, PaperStudy, SpecDesignInput, StudyOptions, SPEC_KEY,
};
