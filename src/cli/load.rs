//! Loading inputs named on the command line, with exit code 2 on any problem.

use super::CliError;
use lmisyn::plant::Plant;
use lmisyn::problem::{gain_file, Problem};
use nalgebra::DMatrix;
use std::path::Path;

/// Loads and validates a problem file.
pub fn problem(path: &Path) -> Result<Problem, CliError> {
    Problem::from_file(path).map_err(CliError::bad_input)
}

/// Loads a gain CSV and checks it against the plant's dimensions.
pub fn gain(path: &Path, plant: &Plant) -> Result<DMatrix<f64>, CliError> {
    let file = path.display().to_string();
    let reader = std::fs::File::open(path)
        .map_err(|e| CliError::bad_input(anyhow::anyhow!("{file}: cannot read: {e}")))?;
    let k = gain_file::read_gain(reader, &file).map_err(CliError::bad_input)?;
    plant.check_gain(&k).map_err(|e| {
        CliError::bad_input(anyhow::anyhow!(
            "{file}: {e} (nu = {} inputs x n = {} states of the problem)",
            plant.n_inputs(),
            plant.n_states()
        ))
    })?;
    Ok(k)
}
