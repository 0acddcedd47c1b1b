//! pdimpact: bond-based peridynamic simulation of a rigid ball impacting a clamped circular plate.
//!
//! # How the modules depend on each other
//!
//! Each module uses only the modules below it (`docs/ARCHITECTURE.md` has the details, the threads and
//! the bond layout). Bottom first:
//!
//! | module | job | uses |
//! |---|---|---|
//! | [`config`] | preset files, `--set` overrides, validation → a [`config::Scenario`] | — |
//! | [`snapshot`] | plain data that leaves the simulation: `Sample`, `Snapshot`, `Grid` | — |
//! | [`model`] | `Scenario` → `Body`: lattice, bond families and constants, bond runs; pure | `config` |
//! | [`sim`] | the time loop, force kernel, contact, projectile, observables; compute only | `config`, `model`, `snapshot` |
//! | [`batch`] | run a `Simulation` to its end without a UI: sampling, progress, stop flag | `sim`, `snapshot` |
//! | [`report`] | `summary.json`, `timeseries.csv`, `damage.csv` of a finished run | `batch`, `sim`, `snapshot` |
//! | [`runner`] | a `Simulation` on its own thread: `Command`s in, `Update`s (with `Arc<Snapshot>`) out | `batch`, `report`, `sim`, `model`, `config` |
//! | [`export`] | files: damage PNGs, VTU/PVD, manifest, sweep and compare tables and plots | `report`, `sim`, `model`, `config`, `snapshot` |
//! | [`tui`] | the terminal explorer: pure app state, key map, render functions, event loop | `runner`, `export`, `report`, `stop`, `config`, `snapshot` |
//! | [`cli`] | the clap commands (`run`, `sweep`, `compare`, `presets`, `bench`, `tui`, …) and exit codes | everything above |
//!
//! Two leaves sit beside the stack and use nothing of the crate: [`stop`], the process-wide stop
//! request that SIGINT/SIGTERM/SIGHUP set and that `cli` and `tui` poll between steps, and [`study`],
//! the pure rules and fits of the paper's reproduction study. Two more leaves use only `std`:
//! [`atomic`] (all-or-nothing writes) and [`input_file`] (every file pdimpact reads: regular files
//! only, read with a size cap).
//!
//! A headless command flows `cli` → `config::load` (a `Scenario`) → `sim::Simulation::new` (builds the
//! `model::Body`) → `batch::run_to_end` (steps, samples through `sim::observe`, honours the flag `stop` sets) →
//! `report` and `export` write the files. The explorer flows `cli` → `tui::run` → one or three
//! `runner::Runner` threads, each running the same sampling as `batch`, publishing `Snapshot`s that
//! `tui::app` takes in and `tui::ui` draws. The physics (`model`, `sim`) does no I/O.
//!
//! Running a case from code:
//!
//! ```
//! use pdimpact::config;
//! use pdimpact::sim::{observe, Simulation};
//!
//! let scenario = config::load_sets("small-plate", &["run.end_time_s=4e-6"]).unwrap();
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
pub mod input_file;
pub mod model;
pub mod report;
pub mod runner;
pub mod sim;
pub mod snapshot;
pub mod stop;
pub mod study;
pub mod tui;
