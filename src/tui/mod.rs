//! The terminal explorer's rendering building blocks.
//!
//! These modules know nothing of the simulation beyond [`crate::snapshot::Grid`]; the app (state, key
//! bindings, layout) builds on them.
//!
//! - [`theme`]: colour depth detection (`NO_COLOR`, `COLORTERM`, `TERM`, `--color`), colour maps for
//!   damage and differences quantised to that depth, and the UI styles.
//! - [`heatmap`]: a half-block [`heatmap::Heatmap`] widget that draws a grid at its physical aspect ratio
//!   (max-pooled so thin cracks survive downsampling, with hover hit-testing), and a
//!   [`heatmap::ColorBar`].
//! - [`screenshot`]: a rendered [`ratatui::buffer::Buffer`] to SVG and PNG, with an embedded font, for the
//!   README screenshots and for visual checks in tests.

pub mod heatmap;
pub mod screenshot;
pub mod theme;
