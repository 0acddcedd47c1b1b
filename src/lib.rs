//! pdimpact: bond-based peridynamic simulation of a rigid ball impacting a clamped circular plate.
//!
//! Data flows one way (see `docs/ARCHITECTURE.md`): `config` → `model` → `sim` → `snapshot` → `tui` /
//! `export`. The physics (`model`, `sim`) does no I/O.
//!
//! Running a case from code:
//!
//! ```
//! use pdimpact::config;
//! use pdimpact::sim::{observe, Simulation};
//!
//! let scenario = config::load("small-plate", &["run.end_time_s=4e-6".to_string()]).unwrap();
//! let mut sim = Simulation::new(&scenario, Some(1)).unwrap();
//! while !sim.is_finished() {
//!     sim.step().unwrap();
//! }
//! let sample = observe::sample(&sim);
//! assert_eq!(sim.step_count(), 20);
//! assert!(sample.energy.projectile_kinetic_initial > 1.0); // ½·0.265 g·(100 m/s)² = 1.32 J
//! ```

// Structure-of-arrays code indexes several arrays with one node index; index loops say that best.
#![allow(clippy::needless_range_loop)]

pub mod atomic;
pub mod batch;
pub mod cli;
pub mod config;
pub mod export;
pub mod model;
pub mod report;
pub mod runner;
pub mod sim;
pub mod snapshot;
pub mod stop;
pub mod study;
pub mod tui;
