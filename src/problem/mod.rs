//! Problem files: TOML → validated [`Problem`] (an [`UncertainPlant`] plus optional sections).
//!
//! The generic format is docs/contracts.md#generic-format: `[plant]` with `A, B1, B2, C1, D11 (optional), D12` as arrays of
//! rows, and zero or more `[[uncertainty]]` tables `{ name, range = [lo, hi], A?, B1?, B2?, C1?, D11?,
//! D12? }` with `plant(δ) = nominal + Σ δ_i · direction_i`. Every validation failure is one
//! [`ProblemError`] naming the file, the field and what was expected.
//!
//! Instead of `[plant]`, a file may describe the two-wheeled inverted pendulum with a `[twip]`
//! section (see `docs/twip_dynamics.md`). An optional `[specs]` section holds the time-domain
//! specifications used by `lmisyn verify` (see [`SimSpec`]).

pub(crate) mod error;
pub mod gain_file;
pub(crate) mod generic;
mod name;

pub use error::ProblemError;

use crate::plant::UncertainPlant;
use crate::sim::SimSpec;
use crate::twip::TwipSection;
use std::path::{Path, PathBuf};

/// A validated problem.
#[derive(Debug, Clone)]
pub struct Problem {
    /// `name` from the file, else the file stem.
    pub name: String,
    /// The optional `description` string from the file.
    pub description: Option<String>,
    /// Where it was loaded from (for messages), if from a file.
    pub source: Option<PathBuf>,
    /// The plant and its uncertainty box.
    pub plant: UncertainPlant,
    /// The `[twip]` section, when the plant was built from the TWIP model.
    pub twip: Option<TwipSection>,
    /// The `[specs]` section (time-domain verification), if given.
    pub specs: Option<SimSpec>,
    /// The `[[region]]` tables: LMI regions for the closed-loop poles, imposed by `synth` and
    /// `batch` besides any given on the command line.
    pub regions: Vec<crate::synth::Region>,
    /// The second (H2) performance channel `z2 = C2 x + D22 u` (`plant.C2`, `plant.D22`), as a
    /// plant with `C1 := C2`, `D12 := D22`, `D11 := 0` over the same box; `None`: both norms of a
    /// mixed design are taken on z.
    pub h2_channel: Option<crate::plant::UncertainPlant>,
}

/// Top-level keys a problem file may have.
pub const TOP_LEVEL_KEYS: &[&str] = &[
    "name",
    "description",
    "plant",
    "uncertainty",
    "twip",
    "specs",
    "region",
];

impl Problem {
    /// Reads and validates a problem file.
    pub fn from_file(path: &Path) -> Result<Problem, ProblemError> {
        let text = read_capped(path, MAX_PROBLEM_FILE_BYTES)?;
        let mut problem = Problem::from_toml_str(&text, &path.display().to_string())?;
        if problem.name.is_empty() {
            problem.name = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let file = path.display().to_string();
            name::check_name(
                &generic::Ctx { file: &file },
                "name (the file stem: the file has no `name`)",
                &problem.name,
            )?;
        }
        problem.source = Some(path.to_path_buf());
        Ok(problem)
    }

    /// Parses and validates problem text; `file` is used in messages only.
    ///
    /// ```
    /// use lmisyn::{Problem, ProblemError};
    ///
    /// let text = "[plant]\nA = [[0.0, 1.0], [0.0, 0.0]]\nB1 = [[0.0], [1.0]]\nB2 = [[0.0], [1.0]]\n\
    ///             C1 = [[1.0, 0.0], [0.0, 0.0]]\nD12 = [[0.0], [1.0]]\n";
    /// let p = Problem::from_toml_str(text, "double_integrator.toml")?;
    /// assert_eq!((p.plant.nominal.n_states(), p.plant.nominal.n_inputs()), (2, 1));
    /// // A bad shape is refused, naming the field.
    /// let bad = Problem::from_toml_str(&text.replace("B2 = [[0.0], [1.0]]", "B2 = [[1.0]]"), "bad.toml");
    /// assert!(bad.unwrap_err().to_string().contains("B2"));
    /// # Ok::<(), ProblemError>(())
    /// ```
    ///
    /// (See [`MAX_PROBLEM_FILE_BYTES`] for the size cap of [`Problem::from_file`].)
    pub fn from_toml_str(text: &str, file: &str) -> Result<Problem, ProblemError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ProblemError::Toml {
                file: file.to_string(),
                message: e
                    .message()
                    .lines()
                    .map(str::trim)
                    .collect::<Vec<_>>()
                    .join("; "),
                line: e
                    .span()
                    .map(|s| 1 + text[..s.start.min(text.len())].matches('\n').count()),
            })?;
        generic::parse(&table, file)
    }
}

/// Largest problem file read (64 MiB): the largest COMPleib plant's file is under 1 MiB, and a
/// device such as `/dev/zero` must not be read without end.
pub const MAX_PROBLEM_FILE_BYTES: u64 = 64 << 20;

/// The text of `path`, at most `cap` bytes (a larger file is an error naming its size limit).
fn read_capped(path: &Path, cap: u64) -> Result<String, ProblemError> {
    use std::io::Read;
    let file = path.display().to_string();
    let io = |e: std::io::Error| ProblemError::Io {
        file: file.clone(),
        message: e.to_string(),
    };
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(io)?
        .take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > cap {
        return Err(ProblemError::Io {
            file: file.clone(),
            message: format!("larger than the {} MiB a problem file may have", cap >> 20),
        });
    }
    String::from_utf8(bytes).map_err(|e| ProblemError::Io {
        file,
        message: format!("not UTF-8 text: {e}"),
    })
}
