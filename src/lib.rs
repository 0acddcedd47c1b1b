//! pdimpact: bond-based peridynamic simulation of a rigid ball impacting a clamped circular plate.
//!
//! Data flows one way (see `../shared/ARCHITECTURE.md`): `config` → `model` → `sim` → `snapshot` → `tui` /
//! `export`. The physics (`model`, `sim`) does no I/O.

// Structure-of-arrays code indexes several arrays with one node index; index loops say that best.
#![allow(clippy::needless_range_loop)]

pub mod batch;
pub mod cli;
pub mod config;
pub mod export;
pub mod model;
pub mod report;
pub mod runner;
pub mod sim;
pub mod snapshot;
pub mod tui;
