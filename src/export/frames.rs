//! `frames.bin`: the damage maps of every sample step of a run, so that a finished run can be viewed and
//! scrubbed through time without the simulation (docs/FRAMES.md has the byte layout).
//!
//! # API (stable: `pdimpact view` and the explorer's run view call it)
//!
//! - [`Frames::open`]`(run_dir) -> Result<Frames, FramesError>`: read and check the header and frame
//!   table of `run_dir/frames.bin` (magic, version, the records filling the file up to the end marker);
//!   the records are read from the file when a frame is asked for, so memory does not grow with the
//!   file. Every error names the file.
//! - [`Frames::len`], [`Frames::is_empty`], [`Frames::times_s`] (simulated time of each frame, s),
//!   [`Frames::steps`], [`Frames::samples`] (the time-series row of each frame).
//! - [`Frames::snapshot`]`(i) -> Result<Snapshot, FramesError>`: a full [`Snapshot`] of frame `i`
//!   (grids, sample, and `history` = the samples of frames `0..=i`), drawn by the explorer's panels
//!   unchanged; a damaged record (zlib's checksum) is reported here, naming the frame.
//! - [`Frames::iter`]: every frame in order, each record inflated once.
//! - Writing: [`FramesWriter::push_sim`] (headless runs, every sample step) or
//!   [`FramesWriter::push_snapshot`], then [`FramesWriter::finish`] with the run's samples and
//!   [`write_frames`] (atomic), or [`write_frames_from`] streaming from a run's spool folder.
//!
//! # Format, and why
//!
//! A small binary file of our own rather than a container format (HDF5, NetCDF, npz): the data are a
//! handful of fixed-size f32 grids per frame, a reader is 60 lines of Rust or Python (numpy only), and no
//! new dependency is pulled. Grids are stored **losslessly** as the bits of their f32 values (`NaN`
//! included, so a round trip is bit-identical). Damage only grows, so consecutive frames are nearly equal:
//! each frame stores its cells' bits XOR the previous frame's (every [`KEY_EVERY`]-th frame is a key frame
//! XOR zero, so reading frame `i` inflates at most `KEY_EVERY` frames), byte-planed (all first bytes, then
//! all second bytes, …) and zlib-compressed; unchanged cells become runs of zero bytes that deflate to
//! almost nothing. Quantising to u8/u16 was rejected: φ = broken/initial bonds is not a multiple of 1/255,
//! so it would not be bit-identical.

use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use flate2::read::ZlibDecoder;
use flate2::write::ZlibEncoder;
use flate2::Compression;
use serde::{Deserialize, Serialize};

use super::spool::{Appender, SampleLog};
use crate::sim::{observe, Simulation};
use crate::snapshot::{Grid, Sample, Snapshot};

/// The file's name in a run folder.
pub const FRAMES_FILE: &str = "frames.bin";
/// First 8 bytes of the file.
pub const MAGIC: [u8; 8] = *b"PDIFRAME";
/// Last 8 bytes of a complete file.
pub const END: [u8; 8] = *b"PDIFEND.";
/// The format version this build writes and reads.
pub const VERSION: u32 = 1;
/// Every this many frames (0, K, 2K, …) is stored without reference to the one before.
pub const KEY_EVERY: usize = 16;

/// The columns of a frame's sample, in file order (booleans as 0.0 / 1.0): the names of
/// [`crate::snapshot::SAMPLE_COLUMNS`].
pub const SAMPLE_COLUMNS: [&str; 26] = {
    let mut names = [""; 26];
    let mut i = 0;
    while i < 26 {
        names[i] = crate::snapshot::SAMPLE_COLUMNS[i].name;
        i += 1;
    }
    names
};

/// Bytes of one row of the frame table: step, time, finished, record offset and length; plus
/// `8 × (delamination grids + sample columns)`.
const ROW_FIXED: usize = 8 + 8 + 1 + 8 + 4;

/// Why a frames file cannot be read or written. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum FramesError {
    /// The file cannot be opened, read or written.
    #[error("{file}: {source}")]
    Io {
        /// The frames file's path, for the message.
        file: String,
        /// The OS's error.
        source: std::io::Error,
    },
    /// The file is not a frames file of this version, or it is damaged or incomplete.
    #[error("{file}: {reason}")]
    Format {
        /// The frames file's path, for the message.
        file: String,
        /// What is wrong, for the user.
        reason: String,
    },
}

/// The size and placement of one grid, the same in every frame (`Grid` without its values).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridLayout {
    /// `top`, `bottom`, `edge`, `cross_section`, or `delamination_K` (interface K|K+1, bottom first).
    pub name: String,
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// See [`Grid::cell_width_m`].
    pub cell_width_m: f64,
    /// See [`Grid::cell_height_m`].
    pub cell_height_m: f64,
    /// See [`Grid::origin_x`].
    pub origin_x: f64,
    /// See [`Grid::origin_y`].
    pub origin_y: f64,
}

impl GridLayout {
    fn of(name: String, g: &Grid) -> GridLayout {
        GridLayout {
            name,
            width: g.width,
            height: g.height,
            cell_width_m: g.cell_width_m,
            cell_height_m: g.cell_height_m,
            origin_x: g.origin_x,
            origin_y: g.origin_y,
        }
    }

    fn cells(&self) -> usize {
        self.width * self.height
    }

    fn grid(&self, values: Vec<f32>) -> Grid {
        Grid {
            width: self.width,
            height: self.height,
            cell_width_m: self.cell_width_m,
            cell_height_m: self.cell_height_m,
            origin_x: self.origin_x,
            origin_y: self.origin_y,
            values,
        }
    }
}

/// The JSON header after the magic, version and length.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    /// Frames in the file.
    frames: usize,
    /// See [`KEY_EVERY`].
    key_every: usize,
    /// Planned end time of the run (s).
    end_time_s: f64,
    /// Time step (s).
    dt_s: f64,
    /// The grids of every frame, in storage order.
    grids: Vec<GridLayout>,
    /// [`SAMPLE_COLUMNS`].
    sample_columns: Vec<String>,
}

/// The per-frame facts kept beside the compressed grids.
#[derive(Debug, Clone)]
struct FrameMeta {
    step: u64,
    time_s: f64,
    finished: bool,
    delamination_mm2: Vec<f64>,
}

/// Collects the frames of one run, compressing each as it comes (the grids are not kept): the frame
/// table's rows and the compressed records are appended to two [`Appender`]s, in memory or in a run's
/// spool folder (`export::spool`), so that a headless run's memory does not grow with its frames.
#[derive(Debug)]
pub struct FramesWriter {
    layouts: Vec<GridLayout>,
    frames: usize,
    last_time_s: Option<f64>,
    /// Per frame: step (u64), time (f64), finished (u8), delaminated areas (D × f64), record length (u32).
    rows: Appender,
    /// The compressed records, concatenated.
    records: Appender,
    /// Cell bits of the last frame, all grids concatenated in layout order.
    previous: Vec<u32>,
}

/// What a checkpoint records of a [`FramesWriter`] writing into a spool folder: everything but the
/// appended bytes, and their lengths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FramesState {
    layouts: Vec<GridLayout>,
    frames: usize,
    last_time_s: Option<f64>,
    rows_len: u64,
    records_len: u64,
    previous: Vec<u32>,
}

impl Default for FramesWriter {
    fn default() -> Self {
        FramesWriter::new()
    }
}

/// The spool files of a [`FramesWriter`].
const ROWS_FILE: &str = "frames.rows";
const RECORDS_FILE: &str = "frames.records";

impl FramesWriter {
    /// An empty writer that keeps its frames in memory.
    pub fn new() -> FramesWriter {
        FramesWriter::with(Appender::Memory(Vec::new()), Appender::Memory(Vec::new()))
    }

    /// An empty writer that appends its frames to files in the spool folder `dir`.
    pub fn create(dir: &Path) -> std::io::Result<FramesWriter> {
        Ok(FramesWriter::with(
            Appender::create(&dir.join(ROWS_FILE))?,
            Appender::create(&dir.join(RECORDS_FILE))?,
        ))
    }

    /// The writer of a checkpoint, its files in `dir` cut back to what the checkpoint recorded.
    pub fn reopen(dir: &Path, state: FramesState) -> std::io::Result<FramesWriter> {
        Ok(FramesWriter {
            rows: Appender::reopen(&dir.join(ROWS_FILE), state.rows_len)?,
            records: Appender::reopen(&dir.join(RECORDS_FILE), state.records_len)?,
            layouts: state.layouts,
            frames: state.frames,
            last_time_s: state.last_time_s,
            previous: state.previous,
        })
    }

    fn with(rows: Appender, records: Appender) -> FramesWriter {
        FramesWriter {
            layouts: Vec::new(),
            frames: 0,
            last_time_s: None,
            rows,
            records,
            previous: Vec::new(),
        }
    }

    /// Everything so far on the disk, and what a checkpoint records.
    pub fn checkpoint(&mut self) -> std::io::Result<FramesState> {
        self.rows.sync()?;
        self.records.sync()?;
        Ok(FramesState {
            layouts: self.layouts.clone(),
            frames: self.frames,
            last_time_s: self.last_time_s,
            rows_len: self.rows.len(),
            records_len: self.records.len(),
            previous: self.previous.clone(),
        })
    }

    /// Frames pushed so far.
    pub fn len(&self) -> usize {
        self.frames
    }

    /// No frame pushed yet.
    pub fn is_empty(&self) -> bool {
        self.frames == 0
    }

    /// Simulated time of the last frame pushed (s).
    pub fn last_time_s(&self) -> Option<f64> {
        self.last_time_s
    }

    /// Compressed bytes written so far.
    pub fn compressed_bytes(&self) -> u64 {
        self.records.len()
    }

    /// Add the maps of the simulation's current state, built exactly as `observe::snapshot` builds
    /// them (without computing a sample: the run's sample of the same step is given to [`finish`](Self::finish)).
    pub fn push_sim(&mut self, sim: &Simulation) -> Result<(), FramesError> {
        let body = &sim.body();
        let phi = observe::damage(sim);
        let (delamination, delamination_mm2) =
            observe::delamination_maps(sim, sim.scenario.spec.output.damage_threshold);
        let top = observe::layer_grid(body, &phi, body.lattice.n_layers - 1);
        let bottom = observe::layer_grid(body, &phi, 0);
        let edge = observe::edge_slice_of(body, sim.regions(), &phi);
        let cross = observe::cross_section(body, &phi);
        let mut grids = vec![&top, &bottom, &edge, &cross];
        grids.extend(delamination.iter());
        self.push_parts(
            FrameMeta {
                step: sim.step_count(),
                time_s: sim.time_s(),
                finished: sim.is_finished(),
                delamination_mm2,
            },
            &grids,
        )
    }

    /// Add the maps of a snapshot (its sample is given to [`finish`](Self::finish) with the others).
    pub fn push_snapshot(&mut self, s: &Snapshot) -> Result<(), FramesError> {
        let mut grids = vec![&s.top, &s.bottom, &s.edge, &s.cross_section];
        grids.extend(s.delamination.iter());
        self.push_parts(
            FrameMeta {
                step: s.step,
                time_s: s.time_s,
                finished: s.finished,
                delamination_mm2: s.delamination_mm2.clone(),
            },
            &grids,
        )
    }

    fn push_parts(&mut self, meta: FrameMeta, grids: &[&Grid]) -> Result<(), FramesError> {
        let layouts: Vec<GridLayout> = grids
            .iter()
            .enumerate()
            .map(|(k, g)| GridLayout::of(grid_name(k), g))
            .collect();
        if self.layouts.is_empty() {
            self.layouts = layouts;
        } else if self.layouts != layouts {
            return Err(FramesError::Format {
                file: FRAMES_FILE.into(),
                reason: format!(
                    "frame {} has other grid sizes than frame 0 (a run's maps never change size)",
                    self.frames
                ),
            });
        }
        let bits: Vec<u32> = grids
            .iter()
            .flat_map(|g| g.values.iter().map(|v| v.to_bits()))
            .collect();
        let key = self.frames.is_multiple_of(KEY_EVERY);
        let coded: Vec<u32> = if key {
            bits.clone()
        } else {
            bits.iter()
                .zip(&self.previous)
                .map(|(a, b)| a ^ b)
                .collect()
        };
        let record = compress(&byte_planes(&coded));
        let mut row = Vec::with_capacity(ROW_FIXED);
        row.extend_from_slice(&meta.step.to_le_bytes());
        row.extend_from_slice(&meta.time_s.to_le_bytes());
        row.push(u8::from(meta.finished));
        for k in 0..self.delaminations() {
            let v = meta.delamination_mm2.get(k).copied().unwrap_or(f64::NAN);
            row.extend_from_slice(&v.to_le_bytes());
        }
        row.extend_from_slice(&(record.len() as u32).to_le_bytes());
        let io = |source| FramesError::Io {
            file: FRAMES_FILE.into(),
            source,
        };
        self.records.append(&record).map_err(io)?;
        self.rows.append(&row).map_err(io)?;
        self.previous = bits;
        self.frames += 1;
        self.last_time_s = Some(meta.time_s);
        Ok(())
    }

    /// Delamination grids per frame (D).
    fn delaminations(&self) -> usize {
        self.layouts.len().saturating_sub(4)
    }

    /// The whole file in memory: `samples` are the run's time-series rows, one per frame in the same
    /// order (same times); `end_time_s` and `dt_s` the run's.
    pub fn finish(
        &mut self,
        samples: &[Sample],
        end_time_s: f64,
        dt_s: f64,
    ) -> Result<Vec<u8>, FramesError> {
        let mut out = Vec::new();
        let mut rows = samples.iter().map(|s| Ok(*s));
        self.finish_into(&mut out, &mut rows, samples.len() as u64, end_time_s, dt_s)?;
        Ok(out)
    }

    /// The whole file, streamed into `out`: `n` samples from `samples`, one per frame (as for
    /// [`finish`](Self::finish)). Memory stays one row and one record, whatever the run's length.
    pub fn finish_into(
        &mut self,
        out: &mut dyn Write,
        samples: &mut dyn Iterator<Item = std::io::Result<Sample>>,
        n: u64,
        end_time_s: f64,
        dt_s: f64,
    ) -> Result<(), FramesError> {
        let mismatch = |reason: String| FramesError::Format {
            file: FRAMES_FILE.into(),
            reason,
        };
        let io = |source| FramesError::Io {
            file: FRAMES_FILE.into(),
            source,
        };
        if n != self.frames as u64 {
            return Err(mismatch(format!("{n} samples for {} frames", self.frames)));
        }
        let header = Header {
            frames: self.frames,
            key_every: KEY_EVERY,
            end_time_s,
            dt_s,
            grids: self.layouts.clone(),
            sample_columns: SAMPLE_COLUMNS.iter().map(|s| s.to_string()).collect(),
        };
        let json = serde_json::to_vec(&header).map_err(|e| mismatch(e.to_string()))?;
        let delams = self.delaminations();
        let row = ROW_FIXED + 8 * (delams + SAMPLE_COLUMNS.len());
        let table_end = 16 + json.len() + row * self.frames;
        out.write_all(&MAGIC).map_err(io)?;
        out.write_all(&VERSION.to_le_bytes()).map_err(io)?;
        out.write_all(&(json.len() as u32).to_le_bytes())
            .map_err(io)?;
        out.write_all(&json).map_err(io)?;
        let stored = 8 + 8 + 1 + 8 * delams + 4;
        let mut rows = self.rows.reader().map_err(io)?;
        let mut offset = table_end as u64;
        let mut stored_row = vec![0u8; stored];
        for i in 0..self.frames {
            rows.read_exact(&mut stored_row).map_err(io)?;
            let s = samples
                .next()
                .ok_or_else(|| mismatch(format!("{n} samples for {} frames", self.frames)))?
                .map_err(io)?;
            let time = f64::from_le_bytes(slice8(&stored_row, 8));
            if time.to_bits() != s.t_s.to_bits() {
                return Err(mismatch(format!(
                    "frame {i} is at t = {time} s but its sample at t = {} s",
                    s.t_s
                )));
            }
            let (fixed, len) = stored_row.split_at(stored - 4);
            // step, time, finished, delaminations; then the sample, the offset and the length.
            out.write_all(fixed).map_err(io)?;
            for v in sample_values(&s) {
                out.write_all(&v.to_le_bytes()).map_err(io)?;
            }
            out.write_all(&offset.to_le_bytes()).map_err(io)?;
            out.write_all(len).map_err(io)?;
            offset += u64::from(u32::from_le_bytes(slice4(len, 0)));
        }
        drop(rows);
        std::io::copy(&mut self.records.reader().map_err(io)?, out).map_err(io)?;
        out.write_all(&END).map_err(io)
    }
}

/// Write a finished file (from [`FramesWriter::finish`]) atomically as `dir/frames.bin`.
pub fn write_frames(dir: &Path, bytes: &[u8]) -> Result<(), FramesError> {
    let path = dir.join(FRAMES_FILE);
    crate::atomic::write_atomic(&path, bytes).map_err(|source| FramesError::Io {
        file: path.display().to_string(),
        source,
    })
}

/// Stream the frames of `writer` with the samples of `log` atomically into `dir/frames.bin`: neither
/// is held in memory.
pub fn write_frames_from(
    dir: &Path,
    writer: &mut FramesWriter,
    log: &mut SampleLog,
    end_time_s: f64,
    dt_s: f64,
) -> Result<(), FramesError> {
    let path = dir.join(FRAMES_FILE);
    let n = log.len();
    let mut inner = None;
    let written = crate::atomic::write_atomic_with(&path, |out| {
        let mut samples = log.samples()?;
        writer
            .finish_into(out, &mut samples, n, end_time_s, dt_s)
            .map_err(|e| {
                let kind = match &e {
                    FramesError::Io { source, .. } => source.kind(),
                    FramesError::Format { .. } => std::io::ErrorKind::InvalidData,
                };
                let shown = std::io::Error::new(kind, e.to_string());
                inner = Some(e);
                shown
            })
    });
    match (written, inner) {
        (Ok(()), _) => Ok(()),
        (Err(_), Some(e @ FramesError::Format { .. })) => Err(e),
        (Err(source), _) => Err(FramesError::Io {
            file: path.display().to_string(),
            source,
        }),
    }
}

fn grid_name(k: usize) -> String {
    match k {
        0 => "top".into(),
        1 => "bottom".into(),
        2 => "edge".into(),
        3 => "cross_section".into(),
        k => format!("delamination_{}", k - 4),
    }
}

/// All first bytes (little-endian) of the words, then all second bytes, …
fn byte_planes(words: &[u32]) -> Vec<u8> {
    let n = words.len();
    let mut out = vec![0u8; 4 * n];
    for (i, w) in words.iter().enumerate() {
        for (b, byte) in w.to_le_bytes().into_iter().enumerate() {
            out[b * n + i] = byte;
        }
    }
    out
}

/// The inverse of [`byte_planes`].
fn words_of_planes(bytes: &[u8]) -> Vec<u32> {
    let n = bytes.len() / 4;
    (0..n)
        .map(|i| u32::from_le_bytes([bytes[i], bytes[n + i], bytes[2 * n + i], bytes[3 * n + i]]))
        .collect()
}

fn compress(bytes: &[u8]) -> Vec<u8> {
    let mut z = ZlibEncoder::new(Vec::with_capacity(bytes.len() / 8), Compression::new(6));
    // Writing into a Vec cannot fail.
    z.write_all(bytes).expect("zlib into memory");
    z.finish().expect("zlib into memory")
}

/// The 26 values of a sample in [`SAMPLE_COLUMNS`] order (booleans as 0.0 / 1.0).
pub fn sample_values(s: &Sample) -> [f64; 26] {
    crate::snapshot::SAMPLE_COLUMNS.map(|c| (c.get)(s))
}

/// The inverse of [`sample_values`].
pub(crate) fn sample_of(v: &[f64; 26]) -> Sample {
    let mut s = Sample::default();
    for (c, &x) in crate::snapshot::SAMPLE_COLUMNS.iter().zip(v) {
        (c.set)(&mut s, x);
    }
    s
}

/// Where a frames file's bytes come from: the file itself, read on demand (so that a viewer holds the
/// header and the frame table, not the records, whatever the file's size), or bytes already in memory.
#[derive(Debug)]
enum Source {
    /// An open regular file.
    File(Mutex<std::fs::File>),
    /// The whole file's bytes.
    Bytes(Vec<u8>),
}

impl Source {
    fn len(&self) -> std::io::Result<u64> {
        match self {
            Source::File(f) => Ok(lock(f).metadata()?.len()),
            Source::Bytes(b) => Ok(b.len() as u64),
        }
    }

    /// `len` bytes at `offset` (the caller has checked that they are inside the file).
    fn read_at(&self, offset: u64, len: usize) -> std::io::Result<Vec<u8>> {
        match self {
            Source::File(f) => {
                let mut file = lock(f);
                file.seek(SeekFrom::Start(offset))?;
                let mut out = vec![0; len];
                file.read_exact(&mut out)?;
                Ok(out)
            }
            Source::Bytes(b) => {
                let start = usize::try_from(offset).map_err(std::io::Error::other)?;
                b.get(start..start + len)
                    .map(<[u8]>::to_vec)
                    .ok_or_else(|| std::io::ErrorKind::UnexpectedEof.into())
            }
        }
    }
}

fn lock(f: &Mutex<std::fs::File>) -> std::sync::MutexGuard<'_, std::fs::File> {
    f.lock().unwrap_or_else(|e| e.into_inner())
}

/// The largest JSON header accepted (a paper plate's is under 2 kB): a damaged length is refused
/// before anything that size is read.
const MAX_HEADER: usize = 1 << 20;

/// A frames file whose header and frame table have been read and checked; each frame's grids are read
/// from the file when asked for (see the module documentation).
#[derive(Debug, Clone)]
pub struct Frames {
    path: PathBuf,
    header: Header,
    meta: Vec<FrameMeta>,
    times: Vec<f64>,
    samples: Vec<Sample>,
    /// Offset and length of each frame's record.
    records: Vec<(u64, usize)>,
    source: Arc<Source>,
}

impl Frames {
    /// Open `run_dir/frames.bin` and check its structure: magic, version, header, frame table, that
    /// the records fill the file exactly up to the end marker. The records themselves are inflated
    /// (and their checksums checked) when a frame is read: a damaged one is reported then, naming it.
    /// Only regular files are read (not a FIFO or a device, which could block or never end).
    pub fn open(run_dir: &Path) -> Result<Frames, FramesError> {
        let path = run_dir.join(FRAMES_FILE);
        let io = |source| FramesError::Io {
            file: path.display().to_string(),
            source,
        };
        let file = crate::input_file::open_regular(&path).map_err(io)?;
        Frames::from_source(&path, Source::File(Mutex::new(file)))
    }

    /// Parse and check the bytes of a frames file held in memory; `path` is used in messages.
    pub fn from_bytes(path: &Path, data: Vec<u8>) -> Result<Frames, FramesError> {
        Frames::from_source(path, Source::Bytes(data))
    }

    fn from_source(path: &Path, source: Source) -> Result<Frames, FramesError> {
        let file = path.display().to_string();
        let bad = |reason: String| FramesError::Format {
            file: file.clone(),
            reason,
        };
        let io = |source| FramesError::Io {
            file: file.clone(),
            source,
        };
        let truncated = |need: u64, have: u64| {
            bad(format!(
                "the file is truncated: it has {have} bytes, its frames need {need} (the run writing it was cut short, or it was copied in part)"
            ))
        };
        let size = source.len().map_err(io)?;
        let not_frames = || {
            bad(format!(
                "not a pdimpact frames file (it does not start with {:?})",
                String::from_utf8_lossy(&MAGIC)
            ))
        };
        if size < 8 {
            return Err(not_frames());
        }
        let start = source.read_at(0, size.min(16) as usize).map_err(io)?;
        if start[..8] != MAGIC {
            return Err(not_frames());
        }
        if size < 16 {
            return Err(truncated(16, size));
        }
        let version = u32::from_le_bytes(slice4(&start, 8));
        if version != VERSION {
            return Err(bad(format!(
                "frames format version {version}; this pdimpact reads version {VERSION} (re-run the case, or use the pdimpact that wrote it)"
            )));
        }
        let h = u32::from_le_bytes(slice4(&start, 12)) as usize;
        if h > MAX_HEADER {
            return Err(bad(format!(
                "the header is damaged (it claims {h} bytes; a frames header is a few kB)"
            )));
        }
        if 16 + h as u64 > size {
            return Err(truncated(16 + h as u64, size));
        }
        let json = source.read_at(16, h).map_err(io)?;
        let header: Header = serde_json::from_slice(&json)
            .map_err(|e| bad(format!("the header is damaged ({e})")))?;
        if header.grids.len() < 4
            || header.key_every == 0
            || header.sample_columns != SAMPLE_COLUMNS
        {
            return Err(bad(
                "the header does not describe this version's frames".into()
            ));
        }
        let delams = header.grids.len() - 4;
        let row = ROW_FIXED + 8 * (delams + SAMPLE_COLUMNS.len());
        let table = 16 + h;
        let table_len = header
            .frames
            .checked_mul(row)
            .filter(|&n| (n as u64) <= size)
            .ok_or_else(|| {
                bad(format!(
                    "the header is damaged (it claims {} frames, more than a file of {size} bytes holds)",
                    header.frames
                ))
            })?;
        let table_end = (table + table_len) as u64;
        if table_end + END.len() as u64 > size {
            return Err(truncated(table_end + END.len() as u64, size));
        }
        let rows = source.read_at(table as u64, table_len).map_err(io)?;
        let mut meta = Vec::with_capacity(header.frames);
        let mut samples = Vec::with_capacity(header.frames);
        let mut records = Vec::with_capacity(header.frames);
        // The records follow the table one after the other, as the writer lays them out.
        let mut expected = table_end;
        for i in 0..header.frames {
            let mut at = i * row;
            let f64_at = |at: &mut usize| {
                let v = f64::from_le_bytes(slice8(&rows, *at));
                *at += 8;
                v
            };
            let step = u64::from_le_bytes(slice8(&rows, at));
            at += 8;
            let time_s = f64_at(&mut at);
            let finished = rows[at] != 0;
            at += 1;
            let delamination_mm2: Vec<f64> = (0..delams).map(|_| f64_at(&mut at)).collect();
            let mut v = [0.0; 26];
            for x in &mut v {
                *x = f64_at(&mut at);
            }
            let offset = u64::from_le_bytes(slice8(&rows, at));
            let len = u32::from_le_bytes(slice4(&rows, at + 8)) as usize;
            if offset != expected {
                return Err(bad(format!(
                    "frame {i}'s record is at byte {offset}, not {expected} where the one before it ends (damaged table)"
                )));
            }
            expected += len as u64;
            meta.push(FrameMeta {
                step,
                time_s,
                finished,
                delamination_mm2,
            });
            samples.push(sample_of(&v));
            records.push((offset, len));
        }
        let complete = expected + END.len() as u64;
        if complete > size {
            return Err(truncated(complete, size));
        }
        let end = source.read_at(expected, END.len()).map_err(io)?;
        if end != END {
            return Err(bad(format!(
                "no end marker after the last frame (at byte {expected}): the file is damaged"
            )));
        }
        if complete < size {
            return Err(bad(format!(
                "{} bytes follow the end marker (at byte {expected}): the file was padded or appended to after it was written",
                size - complete
            )));
        }
        let times = meta.iter().map(|m| m.time_s).collect();
        Ok(Frames {
            path: path.to_path_buf(),
            header,
            meta,
            times,
            samples,
            records,
            source: Arc::new(source),
        })
    }

    /// The file it was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.meta.len()
    }

    /// Whether the file holds no frame.
    pub fn is_empty(&self) -> bool {
        self.meta.is_empty()
    }

    /// Simulated time of every frame (s), oldest first.
    pub fn times_s(&self) -> &[f64] {
        &self.times
    }

    /// Step count of every frame.
    pub fn steps(&self) -> Vec<u64> {
        self.meta.iter().map(|m| m.step).collect()
    }

    /// The time-series row of every frame.
    pub fn samples(&self) -> &[Sample] {
        &self.samples
    }

    /// Planned end time of the run (s).
    pub fn end_time_s(&self) -> f64 {
        self.header.end_time_s
    }

    /// Time step of the run (s).
    pub fn dt_s(&self) -> f64 {
        self.header.dt_s
    }

    /// Delaminated area of every frame per interface (mm², bottom first; empty rows for an
    /// isotropic plate).
    pub fn delamination_mm2(&self) -> Vec<&[f64]> {
        self.meta.iter().map(|m| &m.delamination_mm2[..]).collect()
    }

    /// The grid layouts, in storage order.
    pub fn layouts(&self) -> &[GridLayout] {
        &self.header.grids
    }

    fn damaged(&self, i: usize, reason: impl std::fmt::Display) -> FramesError {
        FramesError::Format {
            file: self.path.display().to_string(),
            reason: format!("frame {i} is damaged ({reason})"),
        }
    }

    /// The words of frame `i`'s record: read, inflated (zlib checks its Adler-32) and size-checked.
    fn words(&self, i: usize) -> Result<Vec<u32>, FramesError> {
        let (offset, len) = self.records[i];
        let compressed = self
            .source
            .read_at(offset, len)
            .map_err(|source| FramesError::Io {
                file: self.path.display().to_string(),
                source,
            })?;
        let cells: usize = self.header.grids.iter().map(GridLayout::cells).sum();
        let mut out = Vec::with_capacity(4 * cells);
        ZlibDecoder::new(&compressed[..])
            .take(4 * cells as u64 + 1)
            .read_to_end(&mut out)
            .map_err(|e| self.damaged(i, e))?;
        if out.len() != 4 * cells {
            return Err(self.damaged(
                i,
                format!("{} bytes of grids, {} expected", out.len(), 4 * cells),
            ));
        }
        Ok(words_of_planes(&out))
    }

    /// The cell bits of frame `i`, all grids concatenated: from its key frame on.
    fn bits(&self, i: usize) -> Result<Vec<u32>, FramesError> {
        let key = i - i % self.header.key_every;
        let mut bits = self.words(key)?;
        for k in key + 1..=i {
            for (b, d) in bits.iter_mut().zip(self.words(k)?) {
                *b ^= d;
            }
        }
        Ok(bits)
    }

    /// A full snapshot of frame `i`: its grids, its sample as `current`, and the samples of frames
    /// `0..=i` as `history`; `run_id` 0. An error names the file and the frame (out of range,
    /// damaged, or unreadable).
    pub fn snapshot(&self, i: usize) -> Result<Snapshot, FramesError> {
        if i >= self.len() {
            return Err(FramesError::Format {
                file: self.path.display().to_string(),
                reason: format!(
                    "there is no frame {i}: the file holds {} (0 to {})",
                    self.len(),
                    self.len().saturating_sub(1)
                ),
            });
        }
        Ok(self.snapshot_of(i, &self.bits(i)?))
    }

    /// Every frame's snapshot in order, each record inflated once (reading frame by frame with
    /// [`snapshot`](Self::snapshot) inflates up to [`KEY_EVERY`] records each).
    pub fn iter(&self) -> impl Iterator<Item = Result<Snapshot, FramesError>> + '_ {
        let mut previous: Vec<u32> = Vec::new();
        (0..self.len()).map(move |i| self.next_in_order(i, &mut previous))
    }

    /// [`iter`](Self::iter) owning the reader (a cheap clone: the file is shared), for a caller
    /// that keeps the iterator beyond a borrow, such as the Python package's `for frame in frames`.
    pub fn into_iter_owned(
        self,
    ) -> impl Iterator<Item = Result<Snapshot, FramesError>> + Send + 'static {
        let mut previous: Vec<u32> = Vec::new();
        (0..self.len()).map(move |i| self.next_in_order(i, &mut previous))
    }

    /// Frame `i` read in order: `previous` holds the bits of frame `i − 1` (empty before frame 0)
    /// and is updated to frame `i`'s, so each record is inflated once.
    fn next_in_order(&self, i: usize, previous: &mut Vec<u32>) -> Result<Snapshot, FramesError> {
        let words = self.words(i)?;
        if i.is_multiple_of(self.header.key_every) {
            *previous = words;
        } else {
            for (b, d) in previous.iter_mut().zip(words) {
                *b ^= d;
            }
        }
        Ok(self.snapshot_of(i, previous))
    }

    fn snapshot_of(&self, i: usize, bits: &[u32]) -> Snapshot {
        let mut at = 0;
        let mut grids: Vec<Grid> = self
            .header
            .grids
            .iter()
            .map(|l| {
                let n = l.cells();
                let g = l.grid(
                    bits[at..at + n]
                        .iter()
                        .map(|&b| f32::from_bits(b))
                        .collect(),
                );
                at += n;
                g
            })
            .collect();
        let delamination = grids.split_off(4);
        let mut four = grids.into_iter();
        let mut next = || four.next().expect("four grids checked on open");
        let (top, bottom, edge, cross_section) = (next(), next(), next(), next());
        let m = &self.meta[i];
        Snapshot {
            run_id: 0,
            step: m.step,
            time_s: m.time_s,
            end_time_s: self.header.end_time_s,
            dt_s: self.header.dt_s,
            finished: m.finished,
            current: self.samples[i],
            history: self.samples[..=i].to_vec(),
            top,
            bottom,
            edge,
            cross_section,
            delamination,
            delamination_mm2: m.delamination_mm2.clone(),
        }
    }
}

fn slice4(d: &[u8], at: usize) -> [u8; 4] {
    let mut b = [0; 4];
    b.copy_from_slice(&d[at..at + 4]);
    b
}

fn slice8(d: &[u8], at: usize) -> [u8; 8] {
    let mut b = [0; 8];
    b.copy_from_slice(&d[at..at + 8]);
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn byte_planes_round_trip() {
        let w = vec![0x0102_0304, 0xdead_beef, 0, u32::MAX, f32::NAN.to_bits()];
        assert_eq!(words_of_planes(&byte_planes(&w)), w);
    }

    #[test]
    fn sample_values_round_trip() {
        let mut s = Sample {
            t_s: 1.5e-6,
            ..Sample::default()
        };
        s.projectile.perforated = true;
        s.damage.edge_area_mm2 = 3.25;
        s.energy.balance_error = f64::NAN;
        let back = sample_of(&sample_values(&s));
        assert_eq!(back.t_s, s.t_s);
        assert!(back.projectile.perforated && !back.projectile.rebounded);
        assert_eq!(back.damage, s.damage);
        assert!(back.energy.balance_error.is_nan());
    }
}
