//! Checkpoints of a headless run (`run --checkpoint-every-us T`, and the same for sweep points and
//! emitted jobs): the whole state of the run between two steps, written atomically beside the result
//! folder as `.NAME.checkpoint`, so that a run killed by a time limit is resumed by the same command
//! and ends with the same bits as a run never stopped.
//!
//! What a checkpoint holds: the simulation's state ([`SimState`]: nodes, bonds, projectile, integrals;
//! the contact list is rebuilt, see `sim::resume`), the last time-series sample, the lengths of the
//! samples and `frames.bin` records the run has appended to its spool folder `.NAME.spool/` beside it
//! (`export::spool`; a resumed run cuts them back to these lengths), and the wall time spent so far
//! (added to the resumed run's `wall_time_s`). Its size does not grow with the run's length.
//!
//! The file (little-endian):
//!
//! | bytes | what |
//! |---|---|
//! | 8 | magic `PDIMCKPT` |
//! | 4 | format version ([`FORMAT`]) |
//! | 4 | length H of the header |
//! | H | header, JSON ([`Header`]): the program (with its git commit), the resolved preset, the step |
//! | B | body: the [`Payload`] in postcard's encoding (serde) |
//! | 8 | B |
//! | 4 | CRC-32 of everything before it |
//!
//! A checkpoint is refused, with the reason and what to do, when it is damaged (length or CRC), of
//! another format version, of another binary (git commit: another build could give other bits) or of
//! another case (the resolved preset, its `description` aside).

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::frames::FramesState;
use super::manifest::{preset_toml, Program};
use super::spool::SampleLogState;
use crate::atomic::{process_is_gone, temporary_owner, write_atomic_with};
use crate::config::PresetFile;
use crate::sim::resume::SimState;
use crate::snapshot::Sample;

/// First bytes of every checkpoint.
pub const MAGIC: [u8; 8] = *b"PDIMCKPT";
/// Version of the layout above and of the [`Payload`]; a change of either increments it.
pub const FORMAT: u32 = 2;
/// Suffix of the checkpoint beside a result folder `NAME`: `.NAME.checkpoint`.
pub const SUFFIX: &str = ".checkpoint";

/// The checkpoint file of the result folder `out` (resolved, see `outdir::resolve`): `.NAME.checkpoint`
/// beside it, NAME shortened as the lock's is when it is too long for the suffixes (`outdir::stem`).
pub fn path_for(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!(".{}{SUFFIX}", super::outdir::stem(&name)))
}

/// What identifies a checkpoint before its body is read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// The binary that wrote it.
    pub program: Program,
    /// The resolved preset of the run, as TOML, without its `description`.
    pub preset_toml: String,
    /// Steps taken when it was written.
    pub step: u64,
    /// Simulated time when it was written (s).
    pub time_s: f64,
}

/// The run's state and what it has recorded so far.
#[derive(Debug, Serialize, Deserialize)]
pub struct Payload {
    /// The simulation between two steps.
    pub sim: SimState,
    /// The last time-series sample taken (at the current step when it was due).
    pub last_sample: Sample,
    /// The samples in the spool folder.
    pub samples: SampleLogState,
    /// The `frames.bin` records in the spool folder, when the run writes frames.
    pub frames: Option<FramesState>,
    /// Wall time of the time loop so far, over every earlier part of the run (s).
    pub wall_time_s: f64,
}

/// Why a checkpoint cannot be written or resumed.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Reading or writing failed.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The OS's error.
        source: io::Error,
    },
    /// The file is not a usable checkpoint of this run; the message says why and what to do.
    #[error("{file}: {reason}")]
    Refused {
        /// The file.
        file: String,
        /// Why, and what to do.
        reason: String,
    },
}

/// The preset as a checkpoint records it: TOML without the `description` (which changes no result).
pub fn case_toml(spec: &PresetFile) -> io::Result<String> {
    let mut spec = spec.clone();
    spec.description = String::new();
    preset_toml(&spec)
}

/// Write `payload` of the run of `spec` as the checkpoint `path`, atomically (the previous
/// checkpoint stays whole until the new one is complete on disk).
pub fn write(path: &Path, spec: &PresetFile, payload: &Payload) -> Result<(), CheckpointError> {
    let io_err = |source: io::Error| CheckpointError::Io {
        file: path.display().to_string(),
        source,
    };
    let header = Header {
        program: Program::current(),
        preset_toml: case_toml(spec).map_err(io_err)?,
        step: payload.sim.step,
        time_s: payload.last_sample.t_s,
    };
    let json = serde_json::to_vec(&header).map_err(|e| io_err(io::Error::other(e)))?;
    remove_orphans(path);
    write_atomic_with(path, |w| {
        let mut out = Digest::new(w);
        out.write_all(&MAGIC)?;
        out.write_all(&FORMAT.to_le_bytes())?;
        out.write_all(&(json.len() as u32).to_le_bytes())?;
        out.write_all(&json)?;
        let before = out.written;
        let mut out = postcard::to_io(payload, out).map_err(io::Error::other)?;
        let body = out.written - before;
        out.write_all(&body.to_le_bytes())?;
        let crc = out.crc.clone().finalize();
        out.inner.write_all(&crc.to_le_bytes())
    })
    .map_err(io_err)
}

/// Read the checkpoint `path` of a run of `spec`: `Ok(None)` when there is none; refused when it is
/// damaged, of another format, binary or case ([`CheckpointError::Refused`], saying what to do).
pub fn read(path: &Path, spec: &PresetFile) -> Result<Option<(Header, Payload)>, CheckpointError> {
    let file = path.display().to_string();
    let refused = |reason: String| CheckpointError::Refused {
        file: file.clone(),
        reason,
    };
    let start_afresh = "delete it to start the run afresh";
    let meta = match fs::symlink_metadata(path) {
        Ok(m) => m,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(None),
        Err(source) => return Err(CheckpointError::Io { file, source }),
    };
    if !meta.is_file() {
        return Err(refused(format!(
            "is not a regular file (a checkpoint is one); {start_afresh}"
        )));
    }
    let bytes = fs::read(path).map_err(|source| CheckpointError::Io {
        file: file.clone(),
        source,
    })?;
    let damaged = |what: &str| refused(format!("is damaged ({what}); {start_afresh}"));
    if bytes.len() < 16 + 12 || bytes[..8] != MAGIC {
        return Err(refused(format!(
            "is not a pdimpact checkpoint; {start_afresh}"
        )));
    }
    let word =
        |at: usize| u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
    let format = word(8);
    if format != FORMAT {
        return Err(refused(format!(
            "is a checkpoint of format {format}, and this binary ({}) reads format {FORMAT}; resume it with the binary that wrote it, or {start_afresh}",
            Program::current().describe()
        )));
    }
    let (crc_at, len_at) = (bytes.len() - 4, bytes.len() - 12);
    let mut digest = crc32fast::Hasher::new();
    digest.update(&bytes[..crc_at]);
    if digest.finalize() != word(crc_at) {
        return Err(damaged(
            "its CRC does not match: a write was cut short or the file changed",
        ));
    }
    let json_len = word(12) as usize;
    let body_at = 16 + json_len;
    let mut len = [0u8; 8];
    len.copy_from_slice(&bytes[len_at..crc_at]);
    if body_at > len_at || (len_at - body_at) as u64 != u64::from_le_bytes(len) {
        return Err(damaged("its lengths do not add up"));
    }
    let header: Header = serde_json::from_slice(&bytes[16..body_at])
        .map_err(|e| damaged(&format!("its header: {e}")))?;
    let here = Program::current();
    if header.program != here {
        return Err(refused(format!(
            "was written by {}, and this is {}: a run resumes only on the binary that wrote its checkpoint (another build may give other bits); finish it with that binary, or {start_afresh}",
            header.program.describe(),
            here.describe()
        )));
    }
    let ours = case_toml(spec).map_err(|source| CheckpointError::Io {
        file: file.clone(),
        source,
    })?;
    if header.preset_toml != ours {
        return Err(refused(format!(
            "is a checkpoint of another case ({} differ from this run's); run the case it belongs to, or {start_afresh}",
            differing_keys(&header.preset_toml, &ours).join(", ")
        )));
    }
    let payload: Payload = postcard::from_bytes(&bytes[body_at..len_at])
        .map_err(|e| damaged(&format!("its body: {e}")))?;
    Ok(Some((header, payload)))
}

/// Remove the checkpoint of a run that has ended (its results are in place) and its spool folder. A
/// missing one is fine.
pub fn remove(path: &Path, spool: &Path) -> io::Result<()> {
    match fs::remove_file(path) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
        _ => {}
    }
    super::spool::remove(spool)
}

/// The dotted keys of two preset TOML texts that differ (`section.key`), for the refusal message.
fn differing_keys(a: &str, b: &str) -> Vec<String> {
    let parse = |t: &str| t.parse::<toml::Table>().unwrap_or_default();
    let (a, b) = (parse(a), parse(b));
    let mut keys = Vec::new();
    let sections: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    for s in sections {
        match (a.get(s), b.get(s)) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                let names: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                keys.extend(
                    names
                        .into_iter()
                        .filter(|k| x.get(*k) != y.get(*k))
                        .map(|k| format!("{s}.{k}")),
                );
            }
            (x, y) if x != y => keys.push(s.clone()),
            _ => {}
        }
    }
    if keys.is_empty() {
        keys.push("the presets".into());
    }
    keys
}

/// Remove the temporaries of checkpoint writes that dead processes left beside `path` (a SIGKILL
/// during a write): `..NAME.checkpoint.tmp-PID-N`.
fn remove_orphans(path: &Path) {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return;
    };
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    let prefix = format!(".{}.tmp-", name.to_string_lossy());
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name().to_string_lossy().into_owned();
        if !file.starts_with(&prefix) {
            continue;
        }
        if let Some(pid) = temporary_owner(&file) {
            if pid != std::process::id() && process_is_gone(pid) {
                let _ = fs::remove_file(entry.path());
            }
        }
    }
}

/// A writer that counts and CRCs what passes through.
struct Digest<W> {
    inner: W,
    crc: crc32fast::Hasher,
    written: u64,
}

impl<W: Write> Digest<W> {
    fn new(inner: W) -> Self {
        Digest {
            inner,
            crc: crc32fast::Hasher::new(),
            written: 0,
        }
    }
}

impl<W: Write> Write for Digest<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.crc.update(&buf[..n]);
        self.written += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}
