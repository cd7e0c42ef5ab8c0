//! The temporary files of atomic writes ([`super::output::write_atomic`]) and the removal of
//! those a killed run left behind.
//!
//! A result file is written to a temporary file beside it and renamed over it once complete. A run
//! killed in between (a `verify` streaming `runs.csv` for minutes, stopped by Ctrl-C or a CI
//! timeout) never renames, and its temporary stays. So the name says whose it is:
//!
//! ```text
//!   .<target file name>.lmisyn-<pid>-<6 random characters>.tmp      e.g. .runs.csv.lmisyn-4711-Xa9Qz2.tmp
//! ```
//! and before every atomic write into a directory, the files there of this pattern whose process
//! `<pid>` is no longer running are removed: no leftover survives the next run that writes into
//! the same directory. The temporaries of a process still running (another lmisyn writing there
//! at the same time) are kept, and so are this process's own; a `<pid>` that the system has given
//! to a new process since keeps its file until that process ends. Other files, also other
//! programs' temporaries, are never touched. Liveness is `kill(pid, 0)` on Unix; elsewhere it
//! cannot be asked, and no file is removed.

use std::path::Path;

/// The marker between the target's name and the pid.
const MARKER: &str = ".lmisyn-";
/// The suffix of every temporary file.
const SUFFIX: &str = ".tmp";

/// A new temporary file in `dir` for the target file named `target`, named as the module docs
/// say.
pub fn create(dir: &Path, target: &str) -> std::io::Result<tempfile::NamedTempFile> {
    tempfile::Builder::new()
        .prefix(&format!(".{target}{MARKER}{}-", std::process::id()))
        .suffix(SUFFIX)
        .rand_bytes(6)
        .tempfile_in(dir)
}

/// Removes the stale temporaries in `dir` (module docs). Best effort: a directory or file that
/// cannot be read or removed is left as it is (the write that follows reports its own errors).
pub fn remove_stale(dir: &Path) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let own = std::process::id();
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name.to_str().and_then(owner) else {
            continue;
        };
        if pid != own && !running(pid) && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// The pid in a temporary's file name `.<target>.lmisyn-<pid>-<random>.tmp`; `None` for any
/// other name.
fn owner(file_name: &str) -> Option<u32> {
    let stem = file_name.strip_prefix('.')?.strip_suffix(SUFFIX)?;
    let (target, rest) = stem.rsplit_once(MARKER)?;
    let (pid, random) = rest.split_once('-')?;
    let valid = !target.is_empty()
        && random.len() == 6
        && random.chars().all(|c| c.is_ascii_alphanumeric())
        && !pid.is_empty()
        && pid.chars().all(|c| c.is_ascii_digit());
    if valid {
        pid.parse().ok()
    } else {
        None
    }
}

/// Whether process `pid` runs: `kill(pid, 0)` succeeds, or fails for want of permission (it
/// exists but is another user's), and (Linux) `/proc/<pid>/stat` does not show it exited (`Z`
/// zombie, `X` dead: killed, not yet reaped by its parent). Unknown (not Unix): assumed running,
/// so nothing is removed.
fn running(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return false;
        };
        if pid <= 0 {
            // 0 and negative pids address process groups, not one process.
            return false;
        }
        // SAFETY: signal 0 performs only the existence and permission checks; nothing is sent.
        let r = unsafe { libc::kill(pid, 0) };
        let exists = r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM);
        exists && !exited(pid)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        true
    }
}

/// Linux: the state field of `/proc/<pid>/stat` (after the parenthesised command name) is `Z` or
/// `X`. Elsewhere, or when the file cannot be read: false.
#[cfg(unix)]
fn exited(pid: i32) -> bool {
    #[cfg(target_os = "linux")]
    if let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        if let Some((_, after)) = stat.rsplit_once(')') {
            return matches!(after.trim_start().chars().next(), Some('Z' | 'X'));
        }
    }
    let _ = pid;
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_names_of_the_pattern_have_an_owner() {
        assert_eq!(owner(".runs.csv.lmisyn-4711-Xa9Qz2.tmp"), Some(4711));
        assert_eq!(owner(".a.lmisyn-b.lmisyn-12-abcdef.tmp"), Some(12));
        for other in [
            ".tmpXa9Qz2",
            "runs.csv.lmisyn-4711-Xa9Qz2.tmp",
            ".runs.csv.lmisyn-4711-Xa9Qz2",
            ".runs.csv.lmisyn--Xa9Qz2.tmp",
            ".runs.csv.lmisyn-47x1-Xa9Qz2.tmp",
            ".runs.csv.lmisyn-4711-Xa9.tmp",
            "..lmisyn-4711-Xa9Qz2.tmp",
            ".batch.csv.partial",
        ] {
            assert_eq!(owner(other), None, "{other}");
        }
    }

    #[test]
    fn a_created_temporary_is_named_by_the_pattern_and_kept_while_its_process_runs() {
        let dir = tempfile::tempdir().unwrap();
        let tmp = create(dir.path(), "runs.csv").unwrap();
        let name = tmp.path().file_name().unwrap().to_str().unwrap().to_owned();
        assert_eq!(owner(&name), Some(std::process::id()), "{name}");
        remove_stale(dir.path());
        assert!(tmp.path().exists());
        assert!(running(std::process::id()));
    }
}
