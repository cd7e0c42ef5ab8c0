//! Writing result files atomically (temp file in the same directory, then rename) and stdout.

use super::CliError;
use anyhow::Context;
use std::io::Write;
use std::path::Path;

/// Writes `path` atomically: the content goes to a temporary file beside it, which is renamed
/// over `path` only once complete, so a failure never leaves a partial file. The temporaries a
/// killed run left in the directory are removed first ([`super::temporary`]).
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), CliError> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create directory {}", dir.display()))
        .map_err(CliError::bad_input)?;
    super::temporary::remove_stale(dir);
    let target = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".into());
    let mut tmp = super::temporary::create(dir, &target)
        .with_context(|| format!("cannot create a temporary file in {}", dir.display()))
        .map_err(CliError::bad_input)?;
    {
        let mut w = std::io::BufWriter::new(tmp.as_file_mut());
        fill(&mut w)
            .and_then(|_| w.flush())
            .with_context(|| format!("cannot write {}", path.display()))
            .map_err(CliError::bad_input)?;
    }
    // tempfile creates files readable by the owner only; results are ordinary files.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let _ = tmp
            .as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644));
    }
    tmp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("cannot write {}", path.display()))
        .map_err(CliError::bad_input)?;
    Ok(())
}

/// Serialises `value` as pretty JSON into `path` atomically.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), CliError> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        writeln!(w)
    })
}

/// Prints one JSON object on stdout.
/// Set once a JSON object has been printed on stdout (so `main` prints no second one).
pub static JSON_PRINTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

pub fn print_json(value: &impl serde::Serialize) -> Result<(), CliError> {
    JSON_PRINTED.store(true, std::sync::atomic::Ordering::SeqCst);
    let stdout = std::io::stdout();
    let mut lock = stdout.lock();
    let r = serde_json::to_writer_pretty(&mut lock, value)
        .map_err(|e| match e.io_error_kind() {
            Some(kind) => std::io::Error::from(kind),
            None => std::io::Error::other(e),
        })
        .and_then(|_| writeln!(lock));
    stdout_result(r)
}

/// Maps the result of writing a report to stdout: a closed pipe (`lmisyn ... | head`) is not an
/// error, anything else is.
pub fn stdout_result(r: std::io::Result<()>) -> Result<(), CliError> {
    match r {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::bad_input(anyhow::anyhow!(
            "cannot write to stdout: {e}"
        ))),
        Ok(()) => Ok(()),
    }
}

/// Checks, before any work, that the directory `dir` given to `flag` can take the outputs: it is
/// a directory or can be created as one (then it is). An existing file is bad input.
pub fn prepare_output_dir(flag: &str, dir: &std::path::Path) -> Result<(), CliError> {
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::bad_input(anyhow::anyhow!(
            "{flag} {}: exists and is not a directory",
            dir.display()
        )));
    }
    std::fs::create_dir_all(dir).map_err(|e| {
        CliError::bad_input(anyhow::anyhow!(
            "{flag} {}: cannot create the directory: {e}",
            dir.display()
        ))
    })
}
