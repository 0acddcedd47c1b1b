//! A run owns its output folder: it is built whole beside `--out` and swapped in at the end, so that the
//! folder holds one complete run, never a mix of two.
//!
//! [`OutDir::prepare`], before the simulation starts:
//! 1. takes a lock (`flock` on `.NAME.lock` beside the folder, holding the process id), so a second run
//!    into the same folder is refused, naming the first;
//! 2. refuses a folder that holds files pdimpact did not write (no `manifest.json`, or names a run never
//!    writes), unless forced; and a folder that is not writable;
//! 3. removes what dead processes left: temporary files inside the folder and build folders beside it;
//! 4. creates the fresh build folder `.NAME.pdimpact-PID-N` beside `--out` (same file system), which also
//!    proves that the place can be written.
//!
//! [`OutDir::commit`] at the end renames the old folder away, the build folder in, and deletes the old one.
//! Dropping an uncommitted [`OutDir`] (a failed write, a panic) deletes the build folder and leaves the
//! old folder as it was.
//!
//! A run with a series of VTU frames (`--export-every-us`) is watched while it goes on, so its build
//! folder has a stable, visible name instead: `NAME.live` beside `--out`, which the final swap moves
//! into place like any build folder.
//!
//! `--out` may be a symlink to a folder: it is followed ([`resolve`]), the results go into the folder
//! it names and the link stays; a dangling or looping link is refused before anything runs. Folders a
//! command writes in place (a sweep, compare, ballistic-limit or paper folder) take the same lock as a
//! run folder through [`FolderLock`]. Names too long to take the lock and build suffixes within the
//! 255-byte limit of a file name are shortened with a hash in those suffixed names ([`stem`]).

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::process;
use std::sync::atomic::{AtomicU64, Ordering};

use super::manifest::MANIFEST;
use super::series::{COLLECTION, FRAMES_DIR};
use crate::atomic::{process_is_gone, remove_orphan_temporaries, temporary_owner};

/// The names a run writes into its folder (besides hidden temporaries).
pub const RUN_FILES: [&str; 10] = [
    "summary.json",
    "timeseries.csv",
    "damage.csv",
    "damage.png",
    "delamination.png",
    "final.vtu",
    MANIFEST,
    COLLECTION,
    FRAMES_DIR,
    super::frames::FRAMES_FILE,
];

/// Marks build and retired folders beside the target: `.NAME.pdimpact-PID-N` / `.NAME.pdimpact-old-PID-N`.
const BUILD_TAG: &str = ".pdimpact-";

/// Suffix of the stable build folder of a watched run: `NAME.live`.
pub const LIVE_TAG: &str = ".live";

/// Longest file name on the usual file systems (`NAME_MAX`).
const NAME_MAX: usize = 255;
/// The most bytes the names beside a folder add to its name: a checkpoint's temporary,
/// `..NAME.checkpoint.tmp-` + a 10-digit process id + `-` + a 20-digit counter (longer than the lock,
/// the build and retired folders' `.NAME.pdimpact-old-PID-N` and the spool's `.NAME.spool`).
const SUFFIX_MAX: usize = 2 + super::checkpoint::SUFFIX.len() + ".tmp-".len() + 10 + 1 + 20;

/// Distinguishes build folders of one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// What to do with a folder that holds files pdimpact did not write.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Foreign {
    /// Refuse it, and say that `--force` replaces it (the command has that flag: `run`).
    RefuseOfferForce,
    /// Refuse it (the command has no `--force`: a sweep point, a compare run, a probe).
    Refuse,
    /// Replace it (`--force`): those files are deleted.
    Replace,
}

/// How [`OutDir::prepare`] treats the folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Prepare {
    /// A folder with files pdimpact did not write.
    pub foreign: Foreign,
    /// Build in `NAME.live` (a run watched while it goes on) rather than a hidden build folder.
    pub live: bool,
}

/// Why an output folder cannot be used. All are found before the run starts.
#[derive(Debug, thiserror::Error)]
pub enum OutDirError {
    /// Another run is writing the folder now.
    #[error("{dir} is being written by another pdimpact command (process {pid}); wait for it to end or choose another folder")]
    Locked {
        /// The output folder, as the user gave it (for the message).
        dir: String,
        /// Process id recorded in its lock.
        pid: String,
    },
    /// The folder holds files pdimpact did not write.
    #[error("{dir} holds files pdimpact did not write ({names}); a run replaces its folder whole: choose another --out, or {remedy}")]
    Foreign {
        /// The output folder, as the user gave it (for the message).
        dir: String,
        /// The foreign names, listed for the message.
        names: String,
        /// What else the user can do: add `--force`, or move the files away.
        remedy: &'static str,
    },
    /// The path cannot be a run folder, or cannot be written.
    #[error("{dir}: {reason}")]
    Unusable {
        /// The path given as the output folder.
        dir: String,
        /// Why it cannot be used (e.g. the OS's error).
        reason: String,
    },
}

/// An output folder being written: see the module documentation.
#[derive(Debug)]
pub struct OutDir {
    target: PathBuf,
    build: PathBuf,
    lock: Option<Lock>,
    committed: bool,
}

impl OutDir {
    /// Check, before any work, that a run may write `target` (see [`check`]), then lock it, clean
    /// orphans and create the build folder.
    pub fn prepare(target: &Path, how: Prepare) -> Result<OutDir, OutDirError> {
        let shown = target.display().to_string();
        let unusable = |reason: String| OutDirError::Unusable {
            dir: shown.clone(),
            reason,
        };
        let target = check(target, how.foreign)?;
        let (parent, stem) = parent_and_stem(&target);
        fs::create_dir_all(&parent)
            .map_err(|e| unusable(format!("cannot create {}: {e}", parent.display())))?;
        let lock = Lock::take(&parent.join(format!(".{stem}.lock")), &shown)?;
        if target.exists() {
            check_owned(&target, &shown, how.foreign)?;
            remove_orphan_temporaries(&target);
            remove_orphan_temporaries(&target.join(FRAMES_DIR));
        }
        remove_orphan_builds(&parent, &stem);
        let live = parent.join(format!("{stem}{LIVE_TAG}"));
        // Under the lock, a live folder is what a run that died left.
        if live.exists() {
            remove_stale_live(&live).map_err(|reason| OutDirError::Unusable {
                dir: live.display().to_string(),
                reason,
            })?;
        }
        let build = if how.live {
            live
        } else {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            parent.join(format!(".{stem}{BUILD_TAG}{}-{n}", process::id()))
        };
        fs::create_dir(&build)
            .map_err(|e| unusable(format!("cannot write into {}: {e}", parent.display())))?;
        Ok(OutDir {
            target,
            build,
            lock: Some(lock),
            committed: false,
        })
    }

    /// The folder to write into now (the build folder; it becomes the target on [`commit`](Self::commit)).
    pub fn path(&self) -> &Path {
        &self.build
    }

    /// The folder the results end up in.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Swap the build folder in place of the target: old folder renamed away, new one in, old deleted.
    /// On failure the old folder is put back, and the build folder deleted on drop.
    pub fn commit(mut self) -> io::Result<()> {
        let retired = self.target.exists().then(|| {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            sibling(&self.target, &format!("old-{}-{n}", process::id()))
        });
        if let Some(old) = &retired {
            fs::rename(&self.target, old)?;
        }
        if let Err(e) = fs::rename(&self.build, &self.target) {
            if let Some(old) = &retired {
                let _ = fs::rename(old, &self.target);
            }
            return Err(e);
        }
        self.committed = true;
        if let Some(old) = &retired {
            let _ = fs::remove_dir_all(old);
        }
        if let Some(parent) = self.target.parent() {
            if let Ok(d) = File::open(if parent.as_os_str().is_empty() {
                Path::new(".")
            } else {
                parent
            }) {
                let _ = d.sync_all();
            }
        }
        Ok(())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.build);
        }
        drop(self.lock.take());
    }
}

/// The lock of a folder a command writes in place: a sweep, compare, ballistic-limit or paper folder,
/// or a folder of cluster jobs. It is the lock a run folder takes (`.NAME.lock` beside the folder), so
/// two commands never write one folder at once: the second is refused, naming the first. Released
/// (and its file removed) on drop.
#[derive(Debug)]
pub struct FolderLock {
    dir: PathBuf,
    _lock: Lock,
}

impl FolderLock {
    /// Resolve `dir` ([`resolve`]: a symlink is followed), create the folder it is in, take the lock.
    pub fn take(dir: &Path) -> Result<FolderLock, OutDirError> {
        let shown = dir.display().to_string();
        if dir.file_name().is_none() {
            return Err(OutDirError::Unusable {
                dir: shown,
                reason: "must name a folder (not `.`, `..` or `/`)".into(),
            });
        }
        let real = resolve(dir)?;
        if real.exists() && !real.is_dir() {
            return Err(OutDirError::Unusable {
                dir: shown,
                reason: "exists and is not a folder".into(),
            });
        }
        let (parent, stem) = parent_and_stem(&real);
        fs::create_dir_all(&parent).map_err(|e| OutDirError::Unusable {
            dir: shown.clone(),
            reason: format!("cannot create {}: {e}", parent.display()),
        })?;
        let lock = Lock::take(&parent.join(format!(".{stem}.lock")), &shown)?;
        Ok(FolderLock {
            dir: real,
            _lock: lock,
        })
    }

    /// The folder, symlinks resolved.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

/// `.STEM.pdimpact-TAIL` beside `target`.
fn sibling(target: &Path, tail: &str) -> PathBuf {
    let (_, stem) = parent_and_stem(target);
    target.with_file_name(format!(".{stem}{BUILD_TAG}{tail}"))
}

/// The folder `target` is in (`.` for a bare name) and the [`stem`] of its name.
fn parent_and_stem(target: &Path) -> (PathBuf, String) {
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    (parent, stem(&name))
}

/// The part of a folder's name that its lock, build and retired folders carry: the name itself, or,
/// when the suffixes would make those names longer than a file name can be, its first bytes and a
/// hash of the whole name (`NAME~0123456789abcdef`), so that long names work and stay distinct.
pub fn stem(name: &str) -> String {
    if name.len() + SUFFIX_MAX <= NAME_MAX {
        return name.to_string();
    }
    // FNV-1a, 64 bits: stable across builds and platforms (the name of a lock must not change
    // between two versions of pdimpact writing one folder).
    let hash = name.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    let mut keep = NAME_MAX - SUFFIX_MAX - 17;
    while !name.is_char_boundary(keep) {
        keep -= 1;
    }
    format!("{}~{hash:016x}", &name[..keep])
}

/// The start of the names of `target`'s build folders, `.STEM.pdimpact-` (for `view`, which tells a
/// folder being written from one that is not there).
pub fn build_prefix(target: &Path) -> (PathBuf, String) {
    let (parent, stem) = parent_and_stem(target);
    (parent, format!(".{stem}{BUILD_TAG}"))
}

/// The lock file of `target`, `.STEM.lock` beside it (it holds the writer's process id while one runs).
pub fn lock_path(target: &Path) -> PathBuf {
    let (parent, stem) = parent_and_stem(target);
    parent.join(format!(".{stem}.lock"))
}

/// The live folder of a watched run into `target` (`NAME.live` beside the folder a symlink names).
pub fn live_path(target: &Path) -> PathBuf {
    let real = resolve(target).unwrap_or_else(|_| target.to_path_buf());
    let (parent, stem) = parent_and_stem(&real);
    parent.join(format!("{stem}{LIVE_TAG}"))
}

/// `--out` as the folder to write into. A symlink is followed to the folder it names, so the results
/// go there and the link stays (the build folder is made beside the real folder, on its file system);
/// a link that dangles, loops or names something other than a folder is refused. Anything else is
/// returned as given.
pub fn resolve(target: &Path) -> Result<PathBuf, OutDirError> {
    let is_link = fs::symlink_metadata(target).is_ok_and(|m| m.file_type().is_symlink());
    if !is_link {
        return Ok(target.to_path_buf());
    }
    let unusable = |reason: String| OutDirError::Unusable {
        dir: target.display().to_string(),
        reason,
    };
    let to = fs::read_link(target).map_or_else(|_| "?".into(), |p| p.display().to_string());
    match fs::canonicalize(target) {
        Ok(real) if real.is_dir() => Ok(real),
        Ok(real) => Err(unusable(format!(
            "is a symlink to {}, which is not a folder: give a folder, or a link to one",
            real.display()
        ))),
        Err(e) if e.raw_os_error() == Some(libc::ELOOP) => Err(unusable(format!(
            "is a symlink that loops (it points to {to}, which leads back to it): give a folder, or a link to one"
        ))),
        Err(_) => Err(unusable(format!(
            "is a symlink to {to}, which does not exist: create that folder, or remove the link"
        ))),
    }
}

/// What [`OutDir::prepare`] checks before it takes anything: `--out` names a folder (a symlink
/// followed by [`resolve`]), and if it exists, it is one a run may replace. Returns the resolved
/// folder. Commands call it before their setup, so that a bad `--out` costs no simulation.
pub fn check(given: &Path, foreign: Foreign) -> Result<PathBuf, OutDirError> {
    if given.file_name().is_none() {
        return Err(OutDirError::Unusable {
            dir: given.display().to_string(),
            reason: "--out must name a folder (not `.`, `..` or `/`)".into(),
        });
    }
    let name_len = given.file_name().map_or(0, |n| n.len());
    if name_len > NAME_MAX {
        return Err(OutDirError::Unusable {
            dir: given.display().to_string(),
            reason: format!(
                "the folder's name is {name_len} bytes long, and a file name holds at most {NAME_MAX}: choose a shorter --out"
            ),
        });
    }
    let target = resolve(given)?;
    // While another command holds the folder its contents are in flux: the lock, taken next, names
    // the holder; the folder is checked again under the lock.
    let busy = lock_path(&target).exists();
    if target.exists() && !busy {
        check_owned(&target, &given.display().to_string(), foreign)?;
    }
    Ok(target)
}

/// A run may replace `target` if it is an empty folder, or a run folder that pdimpact wrote (it has a
/// `manifest.json` and nothing but the names a run writes and hidden temporaries), or when forced.
/// `shown` is the path as the user gave it (before a symlink was followed), for the messages.
fn check_owned(target: &Path, shown: &str, policy: Foreign) -> Result<(), OutDirError> {
    let dir = shown.to_string();
    let meta = fs::metadata(target).map_err(|e| OutDirError::Unusable {
        dir: dir.clone(),
        reason: format!("cannot read: {e}"),
    })?;
    if !meta.is_dir() {
        return Err(OutDirError::Unusable {
            dir,
            reason: "exists and is not a folder".into(),
        });
    }
    if !writable(target) {
        return Err(OutDirError::Unusable {
            dir,
            reason: "the folder is not writable".into(),
        });
    }
    if policy == Foreign::Replace {
        return Ok(());
    }
    let entries = fs::read_dir(target).map_err(|e| OutDirError::Unusable {
        dir: dir.clone(),
        reason: format!("cannot list: {e}"),
    })?;
    let names: Vec<String> = entries
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if names.is_empty() {
        return Ok(());
    }
    let mut foreign: Vec<&String> = names
        .iter()
        .filter(|n| !RUN_FILES.contains(&n.as_str()) && temporary_owner(n).is_none())
        .collect();
    foreign.sort();
    let has_manifest = super::read_manifest(target).is_ok();
    if foreign.is_empty() && has_manifest {
        return Ok(());
    }
    let mut listed: Vec<String> = foreign.iter().take(5).map(|s| s.to_string()).collect();
    if foreign.len() > 5 {
        listed.push(format!("and {} more", foreign.len() - 5));
    }
    if !has_manifest {
        listed.insert(0, format!("no pdimpact {MANIFEST}"));
    }
    Err(OutDirError::Foreign {
        dir,
        names: listed.join(", "),
        remedy: match policy {
            Foreign::RefuseOfferForce => {
                "add --force to replace it anyway (those files are deleted)"
            }
            _ => "move those files away first",
        },
    })
}

/// Removes the live folder of a run that died, if it holds only what a run writes (a folder of the
/// same name made by someone else is kept, and the run refused).
fn remove_stale_live(live: &Path) -> Result<(), String> {
    let names: Vec<String> = fs::read_dir(live)
        .map_err(|e| format!("cannot list: {e}"))?
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    if let Some(other) = names.iter().find(|n| {
        !RUN_FILES.contains(&n.as_str())
            && n.as_str() != super::spool::IN_BUILD
            && temporary_owner(n).is_none()
    }) {
        return Err(format!(
            "is the live folder of this --out, but holds {other}, which pdimpact did not write: move it away"
        ));
    }
    fs::remove_dir_all(live).map_err(|e| format!("cannot remove what a stopped run left: {e}"))
}

/// Whether this process may create files in `dir`.
fn writable(dir: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
            return false;
        };
        // SAFETY: `c` is a valid NUL-terminated path for the duration of the call.
        unsafe { libc::access(c.as_ptr(), libc::W_OK) == 0 }
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        true
    }
}

/// Remove `.STEM.pdimpact-PID-…` folders beside the target left by processes that no longer exist.
fn remove_orphan_builds(parent: &Path, stem: &str) {
    let prefix = format!(".{stem}{BUILD_TAG}");
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        let Some(tail) = file.strip_prefix(&prefix) else {
            continue;
        };
        let pid = tail.strip_prefix("old-").unwrap_or(tail);
        let Some(pid) = pid.split('-').next().and_then(|p| p.parse::<u32>().ok()) else {
            continue;
        };
        if pid != process::id() && process_is_gone(pid) {
            let _ = fs::remove_dir_all(entry.path());
        }
    }
}

/// An exclusive `flock` on a lock file holding the owner's process id; the file is removed on drop.
#[derive(Debug)]
struct Lock {
    path: PathBuf,
    _file: File,
}

impl Lock {
    /// Take the lock without waiting; `Locked` names the holder's process id.
    fn take(path: &Path, shown: &str) -> Result<Lock, OutDirError> {
        let unusable = |e: io::Error| OutDirError::Unusable {
            dir: shown.to_string(),
            reason: format!(
                "cannot write into {} (lock file {}): {e}",
                path.parent().map_or(Path::new("."), |p| p).display(),
                path.display()
            ),
        };
        // The holder removes the file when it ends; a run that opened the old file just before then
        // must not hold a lock on a file that is no longer there, so it checks and tries again.
        for _ in 0..100 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(path)
                .map_err(unusable)?;
            if !try_flock(&file).map_err(unusable)? {
                let mut pid = String::new();
                let _ = file.read_to_string(&mut pid);
                let pid = pid.trim();
                return Err(OutDirError::Locked {
                    dir: shown.to_string(),
                    pid: if pid.is_empty() {
                        "unknown".into()
                    } else {
                        pid.into()
                    },
                });
            }
            if same_file(&file, path) {
                file.set_len(0).map_err(unusable)?;
                file.rewind().map_err(unusable)?;
                write!(file, "{}", process::id()).map_err(unusable)?;
                return Ok(Lock {
                    path: path.to_path_buf(),
                    _file: file,
                });
            }
        }
        Err(unusable(io::Error::other("the lock file keeps changing")))
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        // Remove while still holding the lock; closing the file then releases it.
        let _ = fs::remove_file(&self.path);
    }
}

/// Try an exclusive lock: `Ok(false)` if another open file holds it.
fn try_flock(file: &File) -> io::Result<bool> {
    #[cfg(unix)]
    {
        use std::os::unix::io::AsRawFd;
        // SAFETY: a valid open descriptor; flock has no memory effects.
        let r = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
        if r == 0 {
            return Ok(true);
        }
        let e = io::Error::last_os_error();
        if e.raw_os_error() == Some(libc::EWOULDBLOCK) {
            Ok(false)
        } else {
            Err(e)
        }
    }
    #[cfg(not(unix))]
    {
        let _ = file;
        Ok(true)
    }
}

/// Whether the open `file` is still the file at `path`.
fn same_file(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASK: Prepare = Prepare {
        foreign: Foreign::RefuseOfferForce,
        live: false,
    };
    const FORCE: Prepare = Prepare {
        foreign: Foreign::Replace,
        live: false,
    };

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .expect("list")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_second_prepare_is_locked_out_and_the_lock_goes_with_the_first() {
        let root = tempfile::tempdir().expect("temp dir");
        let target = root.path().join("out");
        let first = OutDir::prepare(&target, ASK).expect("first");
        let err = OutDir::prepare(&target, ASK).expect_err("locked");
        assert!(
            err.to_string()
                .contains(&format!("process {}", process::id())),
            "{err}"
        );
        drop(first);
        assert!(names(root.path()).is_empty(), "{:?}", names(root.path()));
        OutDir::prepare(&target, ASK).expect("free again");
    }

    #[test]
    fn commit_replaces_the_folder_whole_and_a_failed_run_keeps_the_old_one() {
        let root = tempfile::tempdir().expect("temp dir");
        let target = root.path().join("out");
        fs::create_dir(&target).expect("mkdir");
        fs::write(target.join(MANIFEST), "{}").expect("write");
        fs::write(target.join("delamination.png"), "old").expect("write");
        // A failed run: dropped without commit.
        let failed = OutDir::prepare(&target, FORCE).expect("prepare");
        fs::write(failed.path().join("summary.json"), "new").expect("write");
        drop(failed);
        assert_eq!(names(&target), ["delamination.png", MANIFEST]);
        assert_eq!(names(root.path()), ["out"]);
        // A run that commits: nothing of the old one stays.
        let ok = OutDir::prepare(&target, FORCE).expect("prepare");
        fs::write(ok.path().join("summary.json"), "new").expect("write");
        ok.commit().expect("commit");
        assert_eq!(names(&target), ["summary.json"]);
        assert_eq!(names(root.path()), ["out"]);
    }

    #[test]
    fn foreign_files_are_refused_unless_forced() {
        let root = tempfile::tempdir().expect("temp dir");
        let target = root.path().join("thesis");
        fs::create_dir(&target).expect("mkdir");
        fs::write(target.join("chapter1.tex"), "precious").expect("write");
        let err = OutDir::prepare(&target, ASK).expect_err("foreign");
        assert!(matches!(err, OutDirError::Foreign { .. }), "{err}");
        assert!(err.to_string().contains("chapter1.tex"), "{err}");
        assert!(err.to_string().contains("--force"), "{err}");
        assert!(target.join("chapter1.tex").exists());
        OutDir::prepare(&target, FORCE).expect("forced");
    }

    #[test]
    fn long_names_get_a_hashed_stem_that_fits_and_stays_distinct() {
        assert_eq!(stem("out"), "out");
        let (a, b) = ("é".repeat(120) + "a", "é".repeat(120) + "b");
        let (sa, sb) = (stem(&a), stem(&b));
        assert_ne!(sa, sb);
        for s in [&sa, &sb] {
            assert!(s.len() + SUFFIX_MAX <= NAME_MAX, "{} bytes", s.len());
        }
        assert_eq!(stem(&a), sa, "stable");
        let fits = "n".repeat(NAME_MAX - SUFFIX_MAX);
        assert_eq!(stem(&fits), fits);
    }

    #[test]
    fn a_symlink_is_followed_and_a_broken_one_refused() {
        let root = tempfile::tempdir().expect("temp dir");
        let real = root.path().join("real");
        fs::create_dir(&real).expect("mkdir");
        let link = root.path().join("link");
        std::os::unix::fs::symlink(&real, &link).expect("symlink");
        let dir = OutDir::prepare(&link, ASK).expect("prepare");
        fs::write(dir.path().join("summary.json"), "{}").expect("write");
        dir.commit().expect("commit");
        assert!(fs::symlink_metadata(&link)
            .expect("link")
            .file_type()
            .is_symlink());
        assert_eq!(names(&real), ["summary.json"]);
        let dangling = root.path().join("dangling");
        std::os::unix::fs::symlink(root.path().join("nowhere"), &dangling).expect("symlink");
        let e = OutDir::prepare(&dangling, ASK).expect_err("dangling");
        assert!(e.to_string().contains("does not exist"), "{e}");
        assert!(FolderLock::take(&dangling).is_err());
    }

    #[test]
    fn a_folder_lock_and_a_run_exclude_each_other() {
        let root = tempfile::tempdir().expect("temp dir");
        let target = root.path().join("sweep");
        let lock = FolderLock::take(&target).expect("lock");
        let e = OutDir::prepare(&target, ASK).expect_err("locked");
        assert!(matches!(e, OutDirError::Locked { .. }), "{e}");
        assert!(FolderLock::take(&target).is_err());
        drop(lock);
        assert!(FolderLock::take(&target).is_ok());
    }

    #[test]
    fn a_live_build_is_named_for_its_target_and_a_stale_one_removed() {
        let root = tempfile::tempdir().expect("temp dir");
        let target = root.path().join("out");
        let live = Prepare { live: true, ..ASK };
        let stale = root.path().join("out.live");
        fs::create_dir_all(stale.join(FRAMES_DIR)).expect("mkdir");
        let dir = OutDir::prepare(&target, live).expect("prepare");
        assert_eq!(dir.path(), stale);
        assert!(
            !stale.join(FRAMES_DIR).exists(),
            "the stale one was removed"
        );
        dir.commit().expect("commit");
        assert_eq!(names(root.path()), ["out"]);
        fs::create_dir(&stale).expect("mkdir");
        fs::write(stale.join("mine.txt"), "x").expect("write");
        let e = OutDir::prepare(&target, live).expect_err("foreign live folder");
        assert!(e.to_string().contains("mine.txt"), "{e}");
    }

    #[test]
    fn build_folders_of_dead_processes_are_removed() {
        let root = tempfile::tempdir().expect("temp dir");
        let mut child = std::process::Command::new("true").spawn().expect("spawn");
        let dead = child.id();
        child.wait().expect("wait");
        let orphan = root.path().join(format!(".out.pdimpact-{dead}-0"));
        fs::create_dir(&orphan).expect("mkdir");
        fs::write(orphan.join(".final.vtu.tmp-1-0"), "x").expect("write");
        let dir = OutDir::prepare(&root.path().join("out"), ASK).expect("prepare");
        assert!(!orphan.exists());
        drop(dir);
    }
}
