//! A time series of `.vtu` frames during a run (`run --export-every-us T`): `vtu/step-NNNNNN.vtu` every
//! few steps and a ParaView collection `run.pvd` that lists them with their times.
//!
//! The collection is rewritten (atomically) after every frame, so ParaView can open a run that is still
//! going, and an interrupted run leaves a collection of the frames that exist.

use std::io;
use std::path::{Path, PathBuf};

use super::fields::write_vtu_for;
use super::vtu::{write_pvd, VtuFormat};
use crate::sim::Simulation;

/// Folder of the frames, relative to the run's output folder.
pub const FRAMES_DIR: &str = "vtu";
/// File name of the collection, in the run's output folder.
pub const COLLECTION: &str = "run.pvd";

/// File name of the frame at `step`: `step-000120.vtu` (six digits, more when needed).
pub fn frame_name(step: u64) -> String {
    format!("step-{step:06}.vtu")
}

/// Writes a frame every `every_steps` steps into `out/vtu/` and keeps `out/run.pvd` up to date.
#[derive(Debug, Clone)]
pub struct VtuSeries {
    out: PathBuf,
    every_steps: u64,
    format: VtuFormat,
    /// (time in s, path relative to `out`, step) of every frame written.
    frames: Vec<(f64, String, u64)>,
}

impl VtuSeries {
    /// Creates `out/vtu/`. `every_steps` is at least 1; frames are written in `format`.
    pub fn new(out: &Path, every_steps: u64, format: VtuFormat) -> io::Result<VtuSeries> {
        std::fs::create_dir_all(out.join(FRAMES_DIR))?;
        Ok(VtuSeries {
            out: out.to_path_buf(),
            every_steps: every_steps.max(1),
            format,
            frames: Vec::new(),
        })
    }

    /// Steps between frames.
    pub fn every_steps(&self) -> u64 {
        self.every_steps
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames.len()
    }

    /// Writes a frame when the current step is a multiple of the interval (and not written yet).
    pub fn observe(&mut self, sim: &Simulation) -> io::Result<()> {
        if sim.step_count().is_multiple_of(self.every_steps) {
            self.write_frame(sim)?;
        }
        Ok(())
    }

    /// Writes the final state as a frame unless it already is one, so the series ends at the end.
    pub fn finish(&mut self, sim: &Simulation) -> io::Result<()> {
        self.write_frame(sim)
    }

    fn write_frame(&mut self, sim: &Simulation) -> io::Result<()> {
        let step = sim.step_count();
        if self.frames.last().is_some_and(|f| f.2 == step) {
            return Ok(());
        }
        let rel = format!("{FRAMES_DIR}/{}", frame_name(step));
        write_vtu_for(&self.out.join(&rel), sim, self.format)?;
        self.frames.push((sim.time_s(), rel, step));
        let entries: Vec<(f64, &str)> = self
            .frames
            .iter()
            .map(|(t, f, _)| (*t, f.as_str()))
            .collect();
        write_pvd(&self.out.join(COLLECTION), &entries)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_names_sort_by_step() {
        assert_eq!(frame_name(0), "step-000000.vtu");
        assert_eq!(frame_name(1234), "step-001234.vtu");
        assert_eq!(frame_name(12_345_678), "step-12345678.vtu");
    }
}
