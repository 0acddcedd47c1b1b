//! The terminal explorer: watch a run live, edit its parameters, compare bond models, export results.
//!
//! The layers, from data to screen:
//!
//! - [`theme`]: colour depth detection (`NO_COLOR`, `COLORTERM`, `TERM`, `--color`), colour maps for
//!   damage and differences quantised to that depth, and the UI styles.
//! - [`heatmap`]: a half-block [`heatmap::Heatmap`] widget that draws a grid at its physical aspect ratio
//!   (max-pooled so thin cracks survive downsampling, with hover hit-testing), and a
//!   [`heatmap::ColorBar`].
//! - [`app`]: the state and how keys, mouse and runner updates change it — pure, tested directly;
//!   [`form`] is its parameter editor and [`keymap`] the one table of key bindings (and the views they
//!   switch between) behind both dispatch and the help.
//! - [`ui`]: the layout per terminal size, with one render function per region in [`maps`],
//!   [`panels`] and [`overlay`]; [`style`] is what they share (size tier, palette, styled blocks).
//! - [`event_loop`]: terminal, runners ([`crate::runner`]) and app wired together; [`term`] restores
//!   the terminal on every way out; [`log`] keeps diagnostics off the screen.
//! - [`failure`]: a failed run explained (message whole, the edits, the fix) for its window.
//! - [`export`]: the `e` key's export folder, named and described after the case run.
//! - [`browse`]: `pdimpact view`'s browser of finished sweeps, compares, ballistic limits and scorecards.
//! - [`screenshot`]: a rendered [`ratatui::buffer::Buffer`] to SVG and PNG, with an embedded font, for the
//!   README screenshots and for visual checks in tests.

pub mod app;
pub mod browse;
pub mod event_loop;
pub mod export;
pub mod failure;
pub mod form;
pub mod heatmap;
pub mod history;
pub mod keymap;
pub mod log;
pub mod maps;
pub mod overlay;
pub mod panels;
pub mod replay;
pub mod screenshot;
pub mod style;
pub mod term;
pub mod theme;
pub mod ui;

/// The preset the explorer opens when none is given (`pdimpact` with no arguments).
pub const DEFAULT_PRESET: &str = "lam45-100";

pub use event_loop::{run, Options};
