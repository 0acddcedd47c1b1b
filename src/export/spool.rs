//! What a headless run records as it goes (its time-series samples and its `frames.bin` records), kept
//! in append-only files instead of memory, so that a run's memory does not grow with its length
//! (issue 19 item 6: 1.6 kB a sample with frames, without limit). The result files are assembled from
//! them at the end, streaming.
//!
//! Where they live: in the run's build folder (removed before the folder is swapped in), or, for a run
//! with checkpoints, in `.NAME.spool/` beside the result folder, next to the checkpoint that records
//! their lengths: a resumed run cuts them back to those lengths and appends from there, so its results
//! are the same bytes as an uninterrupted run's.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufReader, BufWriter, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::snapshot::Sample;
use crate::snapshot::SAMPLE_COLUMNS;

/// Suffix of the spool folder beside a result folder `NAME` for a run with checkpoints: `.NAME.spool`.
pub const SUFFIX: &str = ".spool";
/// The spool folder's name inside a build folder.
pub const IN_BUILD: &str = ".spool";

/// The spool folder of the result folder `out` (resolved) when the run keeps checkpoints: `.NAME.spool`
/// beside it, NAME shortened as the checkpoint's is (`outdir::stem`).
pub fn dir_beside(out: &Path) -> PathBuf {
    let name = out
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    out.with_file_name(format!(".{}{SUFFIX}", super::outdir::stem(&name)))
}

/// Remove a spool folder (a missing one is fine).
pub fn remove(dir: &Path) -> io::Result<()> {
    match fs::remove_dir_all(dir) {
        Err(e) if e.kind() != io::ErrorKind::NotFound => Err(e),
        _ => Ok(()),
    }
}

/// Create `dir` empty (a stale one of a run that never checkpointed is cleared first).
pub fn create_dir(dir: &Path) -> io::Result<()> {
    remove(dir)?;
    fs::create_dir_all(dir)
}

/// Bytes appended to one place, in memory or in a file; the length is what a checkpoint records.
#[derive(Debug)]
pub enum Appender {
    /// Bytes held in memory (tests, small exports).
    Memory(Vec<u8>),
    /// A file written through a buffer.
    File {
        /// The file, for messages and for reading back.
        path: PathBuf,
        /// The buffered writer at the file's end.
        out: BufWriter<File>,
        /// Bytes appended so far (the file's length once flushed).
        len: u64,
    },
}

impl Appender {
    /// A new, empty file `path` (truncated if it exists).
    pub fn create(path: &Path) -> io::Result<Appender> {
        let file = File::create(path).map_err(|e| with_path(path, e))?;
        Ok(Appender::File {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            len: 0,
        })
    }

    /// The file `path` cut back to `len` bytes, to append from there (a resumed run). A file shorter
    /// than `len` is an error: what the checkpoint recorded is gone.
    pub fn reopen(path: &Path, len: u64) -> io::Result<Appender> {
        // Never cut or write through a link: the spool holds only the files a run made there.
        let meta = fs::symlink_metadata(path).map_err(|e| with_path(path, e))?;
        let parent_is_link = path
            .parent()
            .and_then(|d| fs::symlink_metadata(d).ok())
            .is_some_and(|m| m.file_type().is_symlink());
        if !meta.is_file() || parent_is_link {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                format!(
                    "{}: is not a regular file in a folder of its own (a spool holds only the files a run wrote)",
                    path.display()
                ),
            ));
        }
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .map_err(|e| with_path(path, e))?;
        let found = file.metadata().map_err(|e| with_path(path, e))?.len();
        if found < len {
            return Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                format!(
                    "{}: {found} bytes, and the checkpoint recorded {len}",
                    path.display()
                ),
            ));
        }
        file.set_len(len).map_err(|e| with_path(path, e))?;
        file.seek(SeekFrom::End(0))
            .map_err(|e| with_path(path, e))?;
        Ok(Appender::File {
            path: path.to_path_buf(),
            out: BufWriter::new(file),
            len,
        })
    }

    /// Append `bytes`.
    pub fn append(&mut self, bytes: &[u8]) -> io::Result<()> {
        match self {
            Appender::Memory(v) => v.extend_from_slice(bytes),
            Appender::File { path, out, len } => {
                out.write_all(bytes).map_err(|e| with_path(path, e))?;
                *len += bytes.len() as u64;
            }
        }
        Ok(())
    }

    /// Bytes appended so far.
    pub fn len(&self) -> u64 {
        match self {
            Appender::Memory(v) => v.len() as u64,
            Appender::File { len, .. } => *len,
        }
    }

    /// Nothing appended yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Everything appended so far on the disk (before a checkpoint records the length).
    pub fn sync(&mut self) -> io::Result<()> {
        if let Appender::File { path, out, .. } = self {
            out.flush().map_err(|e| with_path(path, e))?;
            out.get_ref().sync_data().map_err(|e| with_path(path, e))?;
        }
        Ok(())
    }

    /// A reader of everything appended so far, from the start.
    pub fn reader(&mut self) -> io::Result<Box<dyn Read + '_>> {
        match self {
            Appender::Memory(v) => Ok(Box::new(&v[..])),
            Appender::File { path, out, len } => {
                out.flush().map_err(|e| with_path(path, e))?;
                let file = File::open(&*path).map_err(|e| with_path(path, e))?;
                Ok(Box::new(BufReader::new(file).take(*len)))
            }
        }
    }
}

/// An I/O error that names its file.
fn with_path(path: &Path, e: io::Error) -> io::Error {
    io::Error::new(e.kind(), format!("{}: {e}", path.display()))
}

/// Bytes of one sample in a [`SampleLog`]: its [`SAMPLE_COLUMNS`] as little-endian f64.
const SAMPLE_BYTES: usize = 8 * SAMPLE_COLUMNS.len();

/// The time-series samples of a run, in order, as fixed-size records; the last one is kept in memory.
#[derive(Debug)]
pub struct SampleLog {
    bytes: Appender,
}

/// What a checkpoint records of a [`SampleLog`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SampleLogState {
    /// Samples recorded.
    pub samples: u64,
}

impl SampleLog {
    /// The file name in a spool folder.
    pub const FILE: &'static str = "samples.f64";

    /// A new log in the spool folder `dir`.
    pub fn create(dir: &Path) -> io::Result<SampleLog> {
        Ok(SampleLog {
            bytes: Appender::create(&dir.join(Self::FILE))?,
        })
    }

    /// The log of a checkpoint in `dir`, cut back to what it recorded.
    pub fn reopen(dir: &Path, state: SampleLogState) -> io::Result<SampleLog> {
        Ok(SampleLog {
            bytes: Appender::reopen(&dir.join(Self::FILE), state.samples * SAMPLE_BYTES as u64)?,
        })
    }

    /// An empty log in memory.
    pub fn in_memory() -> SampleLog {
        SampleLog {
            bytes: Appender::Memory(Vec::new()),
        }
    }

    /// Append one sample.
    pub fn push(&mut self, s: &Sample) -> io::Result<()> {
        let mut row = [0u8; SAMPLE_BYTES];
        for (chunk, c) in row.chunks_exact_mut(8).zip(&SAMPLE_COLUMNS) {
            chunk.copy_from_slice(&(c.get)(s).to_le_bytes());
        }
        self.bytes.append(&row)
    }

    /// Samples recorded.
    pub fn len(&self) -> u64 {
        self.bytes.len() / SAMPLE_BYTES as u64
    }

    /// No sample yet.
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// On the disk, and what a checkpoint records.
    pub fn checkpoint(&mut self) -> io::Result<SampleLogState> {
        self.bytes.sync()?;
        Ok(SampleLogState {
            samples: self.len(),
        })
    }

    /// Every sample in order, read back (each one a read error or a sample).
    pub fn samples(&mut self) -> io::Result<impl Iterator<Item = io::Result<Sample>> + '_> {
        let n = self.len();
        let mut reader = self.bytes.reader()?;
        Ok((0..n).map(move |_| {
            let mut row = [0u8; SAMPLE_BYTES];
            reader.read_exact(&mut row)?;
            let mut s = Sample::default();
            for (c, chunk) in SAMPLE_COLUMNS.iter().zip(row.chunks_exact(8)) {
                (c.set)(
                    &mut s,
                    f64::from_le_bytes(chunk.try_into().expect("8 bytes")),
                );
            }
            Ok(s)
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::snapshot::{DamageAreas, EnergyBudget, ProjectileSample};

    fn sample(t: f64) -> Sample {
        Sample {
            t_s: t,
            projectile: ProjectileSample {
                z_m: -t,
                vz_m_s: -60.0,
                contact_force_n: 1.5,
                in_contact: true,
                perforated: false,
                rebounded: false,
            },
            damage: DamageAreas {
                threshold: 0.3,
                top_area_mm2: t * 2.0,
                ..DamageAreas::default()
            },
            energy: EnergyBudget {
                strain: f64::NAN,
                ..EnergyBudget::default()
            },
        }
    }

    fn bits(s: &Sample) -> Vec<u64> {
        SAMPLE_COLUMNS
            .iter()
            .map(|c| (c.get)(s).to_bits())
            .collect()
    }

    #[test]
    fn a_reopened_log_is_cut_back_to_its_checkpoint_and_reads_back_bit_for_bit() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut log = SampleLog::create(dir.path()).expect("create");
        for i in 0..5 {
            log.push(&sample(f64::from(i))).expect("push");
        }
        let state = log.checkpoint().expect("checkpoint");
        // Samples after the checkpoint (a run killed later) are dropped by the reopen.
        log.push(&sample(99.0)).expect("push");
        log.checkpoint().expect("flush");
        drop(log);
        let mut log = SampleLog::reopen(dir.path(), state).expect("reopen");
        log.push(&sample(5.0)).expect("push");
        let back: Vec<Sample> = log
            .samples()
            .expect("read")
            .collect::<io::Result<_>>()
            .expect("rows");
        assert_eq!(back.len(), 6);
        for (i, s) in back.iter().enumerate() {
            assert_eq!(bits(s), bits(&sample(i as f64)), "sample {i}");
        }
    }

    #[test]
    fn a_log_shorter_than_its_checkpoint_is_refused() {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut log = SampleLog::create(dir.path()).expect("create");
        log.push(&sample(0.0)).expect("push");
        log.checkpoint().expect("sync");
        let e = SampleLog::reopen(dir.path(), SampleLogState { samples: 2 }).expect_err("short");
        assert_eq!(e.kind(), io::ErrorKind::UnexpectedEof);
        assert!(e.to_string().contains(SampleLog::FILE), "{e}");
    }
}
