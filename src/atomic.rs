//! All-or-nothing file writes.
//!
//! Exports are read while a run is going on (by ParaView, an image viewer, a script polling a folder), so
//! a file must never be seen half written, and a failed export must not leave a truncated file or a stray
//! temporary behind. Both writers here write into a temporary file in the target's own directory (so the
//! final `rename` stays on one file system and is atomic), flush and fsync it, then rename it over the
//! target. On any error, or a panic in the caller's closure, the temporary is removed.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process;
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporaries of concurrent writes to the same target from one process.
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `bytes` to `path` atomically: readers see either the old file or the complete new one.
///
/// Fails with [`io::ErrorKind::InvalidInput`] when `path` has no file name (e.g. `/` or `..`).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Streams a file into place atomically: `write` receives a buffered writer to a temporary file, which
/// replaces `path` only if `write` succeeds and the data reached the disk.
///
/// Use it for large exports that should not be assembled in memory first. If `write` fails (or panics),
/// `path` is left untouched and the temporary file is removed.
pub fn write_atomic_with<F>(path: &Path, write: F) -> io::Result<()>
where
    F: FnOnce(&mut dyn Write) -> io::Result<()>,
{
    let temp = TempFile::new(temp_path(path)?);
    let mut out = BufWriter::new(File::create(&temp.path)?);
    write(&mut out)?;
    let file = out.into_inner().map_err(io::IntoInnerError::into_error)?;
    file.sync_all()?;
    drop(file);
    fs::rename(&temp.path, path)?;
    temp.keep();
    sync_parent_dir(path);
    Ok(())
}

/// `dir/.{file}.tmp-{pid}-{n}` next to `path`: hidden, unique per process and write, same file system.
fn temp_path(path: &Path) -> io::Result<PathBuf> {
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("cannot write {}: the path has no file name", path.display()),
        )
    })?;
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let temp_name = format!(".{}.tmp-{}-{n}", name.to_string_lossy(), process::id());
    Ok(path.with_file_name(temp_name))
}

/// The process id in the name of a temporary of [`write_atomic`] (`.{file}.tmp-{pid}-{n}`), if `name` is one.
pub fn temporary_owner(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?;
    let (_, tail) = rest.rsplit_once(".tmp-")?;
    let (pid, n) = tail.split_once('-')?;
    n.parse::<u64>().ok()?;
    pid.parse().ok()
}

/// Whether process `pid` is gone (so that its temporaries are orphans). Unknown means alive: a
/// temporary of a live process must never be removed under it.
pub fn process_is_gone(pid: u32) -> bool {
    #[cfg(unix)]
    {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return false;
        };
        // SAFETY: signal 0 only checks whether the process exists; it sends nothing.
        let r = unsafe { libc::kill(pid, 0) };
        r == -1 && io::Error::last_os_error().raw_os_error() == Some(libc::ESRCH)
    }
    #[cfg(not(unix))]
    {
        let _ = pid;
        false
    }
}

/// Remove the temporaries that processes which no longer exist left in `dir` (a SIGKILL or power loss
/// during a write); returns how many were removed. Temporaries of running processes stay. Best effort:
/// an unreadable folder removes nothing.
pub fn remove_orphan_temporaries(dir: &Path) -> usize {
    let Ok(entries) = fs::read_dir(dir) else {
        return 0;
    };
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = temporary_owner(&name.to_string_lossy()) else {
            continue;
        };
        if pid != process::id() && process_is_gone(pid) && fs::remove_file(entry.path()).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Makes the rename itself durable where the platform allows it. Best effort: the new file is already in
/// place, so a failure here is no reason to report the export as failed.
fn sync_parent_dir(path: &Path) {
    #[cfg(unix)]
    {
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        if let Ok(d) = File::open(dir) {
            let _ = d.sync_all();
        }
    }
    #[cfg(not(unix))]
    let _ = path;
}

/// A temporary file that is deleted on drop unless [`TempFile::keep`] was called.
struct TempFile {
    path: PathBuf,
    keep: bool,
}

impl TempFile {
    fn new(path: PathBuf) -> Self {
        TempFile { path, keep: false }
    }

    /// The file has been renamed into place: nothing to clean up.
    fn keep(mut self) {
        self.keep = true;
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.keep {
            // It may not exist (creation failed); either way there is nothing better to do.
            let _ = fs::remove_file(&self.path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir_entries(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .expect("read temp dir")
            .map(|e| {
                e.expect("dir entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        names.sort();
        names
    }

    #[test]
    fn writes_content_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("out.txt");
        write_atomic(&path, b"hello").expect("write");
        assert_eq!(fs::read(&path).expect("read back"), b"hello");
        assert_eq!(dir_entries(dir.path()), ["out.txt"]);
    }

    #[test]
    fn replaces_an_existing_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("out.txt");
        write_atomic(&path, b"a much longer old content").expect("first write");
        write_atomic(&path, b"new").expect("second write");
        assert_eq!(fs::read(&path).expect("read back"), b"new");
    }

    #[test]
    fn streaming_writer_writes_all_parts() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("stream.txt");
        write_atomic_with(&path, |w| {
            for i in 0..3 {
                write!(w, "{i};")?;
            }
            Ok(())
        })
        .expect("write");
        assert_eq!(fs::read_to_string(&path).expect("read back"), "0;1;2;");
    }

    #[test]
    fn failed_write_removes_temporary_and_keeps_old_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("out.txt");
        write_atomic(&path, b"old").expect("first write");
        let err = write_atomic_with(&path, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("simulated failure"))
        })
        .expect_err("the closure failed");
        assert_eq!(err.to_string(), "simulated failure");
        assert_eq!(fs::read(&path).expect("read back"), b"old");
        assert_eq!(dir_entries(dir.path()), ["out.txt"]);
    }

    #[test]
    fn failed_first_write_leaves_nothing() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("never.txt");
        let result = write_atomic_with(&path, |_| Err(io::Error::other("nope")));
        assert!(result.is_err());
        assert!(dir_entries(dir.path()).is_empty());
    }

    #[test]
    fn panicking_writer_removes_temporary() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("panic.txt");
        let outcome = std::panic::catch_unwind(|| {
            let _ = write_atomic_with(&path, |w| {
                w.write_all(b"x")?;
                panic!("writer panicked");
            });
        });
        assert!(outcome.is_err());
        assert!(dir_entries(dir.path()).is_empty());
    }

    #[test]
    fn missing_directory_is_an_error() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("no/such/dir/out.txt");
        let err = write_atomic(&path, b"x").expect_err("no directory");
        assert_eq!(err.kind(), io::ErrorKind::NotFound);
    }

    #[test]
    fn orphan_temporaries_of_dead_processes_are_removed() {
        let dir = tempfile::tempdir().expect("temp dir");
        // A process that has ended: its id is free (until reused, which takes far longer than this).
        let mut child = std::process::Command::new("true")
            .spawn()
            .expect("spawn true");
        let dead = child.id();
        child.wait().expect("wait");
        let orphan = format!(".final.vtu.tmp-{dead}-3");
        let live = format!(".final.vtu.tmp-{}-4", process::id());
        for name in [orphan.as_str(), live.as_str(), "final.vtu", ".hidden"] {
            fs::write(dir.path().join(name), b"x").expect("write");
        }
        assert_eq!(temporary_owner(&orphan), Some(dead));
        assert_eq!(temporary_owner("final.vtu"), None);
        assert_eq!(remove_orphan_temporaries(dir.path()), 1);
        let mut left = dir_entries(dir.path());
        left.sort();
        let mut want = vec![".hidden".to_string(), live, "final.vtu".to_string()];
        want.sort();
        assert_eq!(left, want);
    }

    #[test]
    fn path_without_file_name_is_rejected() {
        let err = write_atomic(Path::new("/"), b"x").expect_err("no file name");
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
    }
}
