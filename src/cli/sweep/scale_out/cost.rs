//! What one sweep point costs, for the `--time` and `--mem` requests of the Slurm script: wall time
//! from directed bonds × steps ÷ a measured rate, memory from bytes per node, bond and step, each with
//! a safety margin (a job killed at its limit loses the point).

use serde::{Deserialize, Serialize};

use crate::config::Scenario;
use crate::model::Body;

/// Directed bond updates per second and thread of a whole run (observers, contact and file output
/// included), from the slowest whole run measured: `pdimpact run --preset iso-200 --threads 1 --out
/// DIR --no-vtu` (perforated at 200 m/s, fragments make the short-range contact expensive) on a
/// 2-core x86-64 machine shared with other jobs: 2,886,248 directed bonds × 1500 steps in 399 s =
/// 1.085e7 per second; rounded down. Gentler cases run faster on the same machine: iso-60 at 60 m/s
/// 1.15e8 (37.7 s), lam45-100 for 1000 steps 4.3e7 (47.6 s, machine fully loaded).
pub const RATE_PER_THREAD: f64 = 1.0e7;
/// Wall time requested = estimate × this (slower cluster cores, imperfect thread scaling).
pub const TIME_MARGIN: f64 = 2.0;
/// Smallest wall time requested (s): start-up, file system and queue jitter.
pub const MIN_TIME_S: f64 = 600.0;

/// Resident memory of a run: a fixed part plus per node, per (undirected) bond and per step, fitted to
/// the peak RSS (`/usr/bin/time -v`) of `run --threads 1`: small-plate (1,323 nodes, 44,667 bonds):
/// 9.2 MiB; small-plate at R 12 mm with δ = 1.5 and 2.5 mm (5,379 nodes, 192,207 and 535,869 bonds):
/// 12.9 and 14.1 MiB (→ 3.8 B per bond, 0.8 KiB per node); iso-60 after 20 and 1500 steps (30,150
/// nodes, 1,443,124 bonds): 38.9 and 43.1 MiB (→ 3 KiB per step of recorded history). The constants
/// round each figure up.
pub const BASE_BYTES: f64 = 8.0 * 1024.0 * 1024.0;
/// See [`BASE_BYTES`].
pub const BYTES_PER_NODE: f64 = 1024.0;
/// See [`BASE_BYTES`].
pub const BYTES_PER_BOND: f64 = 4.0;
/// See [`BASE_BYTES`].
pub const BYTES_PER_STEP: f64 = 3.0 * 1024.0;
/// Memory requested = estimate × this.
pub const MEM_MARGIN: f64 = 2.0;
/// Smallest memory requested (bytes).
pub const MIN_MEM_BYTES: f64 = 256.0 * 1024.0 * 1024.0;

/// The size of one point's run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cost {
    /// Lattice nodes.
    pub nodes: usize,
    /// Directed bonds (each bond counted from both ends, as the force loop visits them).
    pub directed_bonds: usize,
    /// Planned time steps (an early stop only shortens the run).
    pub steps: u64,
}

impl Cost {
    /// Builds the point's body to count its nodes and bonds.
    pub fn of(scenario: &Scenario, steps: u64) -> Result<Cost, String> {
        let body = Body::build(scenario).map_err(|e| e.to_string())?;
        Ok(Cost {
            nodes: body.nodes(),
            directed_bonds: body.bonds.directed,
            steps,
        })
    }

    /// Expected wall time (s) with `threads` threads, without margin.
    pub fn seconds(&self, threads: usize) -> f64 {
        self.directed_bonds as f64 * self.steps as f64 / (RATE_PER_THREAD * threads.max(1) as f64)
    }

    /// Expected peak resident memory (bytes), without margin.
    pub fn bytes(&self) -> f64 {
        BASE_BYTES
            + BYTES_PER_NODE * self.nodes as f64
            + BYTES_PER_BOND * (self.directed_bonds / 2) as f64
            + BYTES_PER_STEP * self.steps as f64
    }
}

/// The Slurm `--time` to request for runs of `seconds` expected wall time: margin, floor, whole
/// minutes, as `D-HH:MM:SS`.
pub fn slurm_time(seconds: f64) -> String {
    let s = (seconds * TIME_MARGIN).max(MIN_TIME_S);
    let minutes = (s / 60.0).ceil() as u64;
    format!(
        "{}-{:02}:{:02}:00",
        minutes / 1440,
        minutes / 60 % 24,
        minutes % 60
    )
}

/// The Slurm `--mem` to request for an expected peak of `bytes`: margin, floor, whole MiB (`NNNM`).
pub fn slurm_mem(bytes: f64) -> String {
    let b = (bytes * MEM_MARGIN).max(MIN_MEM_BYTES);
    format!("{}M", (b / (1024.0 * 1024.0)).ceil() as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_have_margin_floor_and_slurm_syntax() {
        assert_eq!(slurm_time(0.0), "0-00:10:00");
        // 1 h expected → 2 h requested.
        assert_eq!(slurm_time(3600.0), "0-02:00:00");
        // 15 h → 30 h = 1 day 6 h; a part minute rounds up.
        assert_eq!(slurm_time(54_000.0), "1-06:00:00");
        assert_eq!(slurm_time(1000.5), "0-00:34:00");
        assert_eq!(slurm_mem(0.0), "256M");
        assert_eq!(slurm_mem(1024.0 * 1024.0 * 1024.0), "2048M");
    }

    #[test]
    fn the_paper_plate_fits_its_measured_figures() {
        let s = crate::config::load("iso-200", &[]).expect("preset");
        let c = Cost::of(&s, 1500).expect("body");
        // Counts from README (30,150 nodes, 1,443,124 bonds).
        assert_eq!((c.nodes, c.directed_bonds), (30_150, 2 * 1_443_124));
        // The model must not promise less than the measured 399 s (iso-200) and 43.1 MiB (iso-60,
        // same plate and steps) …
        assert!(c.seconds(1) >= 399.0, "{}", c.seconds(1));
        assert!(c.bytes() >= 43.1 * 1024.0 * 1024.0, "{}", c.bytes());
        // … nor ask for absurdly more (within a factor 1.5 before the margin).
        assert!(c.seconds(1) < 1.5 * 399.0 && c.bytes() < 1.5 * 43.1 * 1024.0 * 1024.0);
    }
}
