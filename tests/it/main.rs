//! The integration tests, one crate with a module per area (one binary to link instead of fifteen).
//!
//! `common` builds scenarios and probes for the physics tests; `vtu_reader` reads the `.vtu` files the
//! exporters write (also used by `src/export/vtu.rs`'s unit tests).

mod common;
mod tmux;
mod vtu_reader;

mod ballistic_cli;
mod checkpoint;
mod cli;
mod damage_table;
mod doc_commands;
mod doc_paths;
mod engine;
mod export_files;
mod frames;
mod paper_cli;
mod paraview_script;
mod reliability;
mod scale_out;
mod scrub;
mod sweep_cli;
mod terminals;
mod tui_app;
mod tui_render;
mod tui_runner;
mod vary_cli;
mod verification;
mod view;
