//! The past frames the explorer can scrub through: the live run's bounded ring of the maps of every
//! sample step ([`FrameRing`], fed by [`crate::runner::Runner::frames`]), or a recorded run's
//! `frames.bin` ([`Frames`]); [`Timeline`] gives both one interface: frame `k` is the run's `k`-th
//! time-series sample (frame 0 is t = 0).

use std::collections::VecDeque;
use std::sync::Arc;

use crate::export::Frames;
use crate::snapshot::{Grid, Snapshot};

/// Default memory cap of the live ring (MB of grids).
pub const DEFAULT_CAP_MB: usize = 256;

/// Bytes a frame's maps take in memory (values and the grids' fixed parts, not counting the `Arc`).
pub fn frame_bytes(s: &Snapshot) -> usize {
    let grid = |g: &Grid| std::mem::size_of::<Grid>() + 4 * g.values.len();
    std::mem::size_of::<Snapshot>()
        + grid(&s.top)
        + grid(&s.bottom)
        + grid(&s.edge)
        + grid(&s.cross_section)
        + s.delamination.iter().map(grid).sum::<usize>()
        + 8 * s.delamination_mm2.len()
        + std::mem::size_of_val(s.history.as_slice())
}

/// The live run's past frames, oldest first, within a memory cap: when a new frame would exceed it the
/// oldest go (and [`FrameRing::first`] moves on), so a long run keeps its most recent past.
#[derive(Debug, Clone)]
pub struct FrameRing {
    frames: VecDeque<Arc<Snapshot>>,
    /// Index (sample number) of the front frame.
    first: usize,
    bytes: usize,
    cap_bytes: usize,
    /// Run id of the frames held.
    run_id: u64,
}

impl FrameRing {
    /// An empty ring holding at most `cap_bytes` of frames (at least one frame is always kept).
    pub fn new(cap_bytes: usize) -> FrameRing {
        FrameRing {
            frames: VecDeque::new(),
            first: 0,
            bytes: 0,
            cap_bytes,
            run_id: 0,
        }
    }

    /// Add the next frame of run `frame.run_id`; a frame of another run than the one held clears the ring.
    pub fn push(&mut self, frame: Arc<Snapshot>) {
        if frame.run_id != self.run_id {
            self.clear();
            self.run_id = frame.run_id;
        }
        self.bytes += frame_bytes(&frame);
        self.frames.push_back(frame);
        while self.bytes > self.cap_bytes && self.frames.len() > 1 {
            if let Some(old) = self.frames.pop_front() {
                self.bytes -= frame_bytes(&old);
                self.first += 1;
            }
        }
    }

    /// Forget every frame (a restart).
    pub fn clear(&mut self) {
        self.frames.clear();
        self.first = 0;
        self.bytes = 0;
    }

    /// The run id of the frames held.
    pub fn run_id(&self) -> u64 {
        self.run_id
    }

    /// Index of the oldest frame still held.
    pub fn first(&self) -> usize {
        self.first
    }

    /// One past the index of the newest frame.
    pub fn end(&self) -> usize {
        self.first + self.frames.len()
    }

    /// Frames held.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// No frame held.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Memory the frames take (bytes).
    pub fn bytes(&self) -> usize {
        self.bytes
    }

    /// The memory cap (bytes).
    pub fn cap_bytes(&self) -> usize {
        self.cap_bytes
    }

    /// Frame `k`, if still held.
    pub fn get(&self, k: usize) -> Option<&Arc<Snapshot>> {
        self.frames.get(k.checked_sub(self.first)?)
    }
}

/// The frames a screen can scrub through.
#[derive(Debug, Clone)]
pub enum Timeline {
    /// The live run's ring.
    Live(FrameRing),
    /// A recorded run's `frames.bin`.
    Recorded(Arc<Frames>),
}

impl Timeline {
    /// The indices held: `first..end`.
    pub fn range(&self) -> std::ops::Range<usize> {
        match self {
            Timeline::Live(r) => r.first()..r.end(),
            Timeline::Recorded(f) => 0..f.len(),
        }
    }

    /// Simulated time of frame `k` (s).
    pub fn time_s(&self, k: usize) -> Option<f64> {
        match self {
            Timeline::Live(r) => r.get(k).map(|s| s.time_s),
            Timeline::Recorded(f) => f.times_s().get(k).copied(),
        }
    }

    /// The full snapshot of frame `k` (`None` when it is not held): its maps and sample, with
    /// `history` the samples up to it. Live, the history comes from `latest` (the newest snapshot of
    /// the run, which holds every sample). A recorded frame is read from its file, which can fail
    /// (a damaged record): the error names the file and the frame.
    pub fn snapshot(
        &self,
        k: usize,
        latest: Option<&Snapshot>,
    ) -> Result<Option<Snapshot>, String> {
        match self {
            Timeline::Live(r) => Ok(r.get(k).map(|frame| compose(frame, latest))),
            Timeline::Recorded(f) if k < f.len() => {
                f.snapshot(k).map(Some).map_err(|e| e.to_string())
            }
            Timeline::Recorded(_) => Ok(None),
        }
    }
}

/// A ring frame (whose history is only its own sample) with the samples of `latest` up to its time.
fn compose(frame: &Snapshot, latest: Option<&Snapshot>) -> Snapshot {
    let mut history: Vec<_> = latest.map_or(Vec::new(), |l| {
        let n = l.history.partition_point(|s| s.t_s <= frame.time_s);
        l.history[..n].to_vec()
    });
    if history.last().map(|s| s.t_s.to_bits()) != Some(frame.current.t_s.to_bits()) {
        history.push(frame.current);
    }
    Snapshot {
        history,
        ..frame.clone()
    }
}
