//! Writing results to files: heatmap PNGs of the slice grids, VTK point clouds for ParaView, and the
//! helpers they share.
//!
//! Everything here takes plain data ([`Grid`](crate::snapshot::Grid)s, slices of node values) and knows
//! nothing of the solver. Every file is written atomically ([`write_atomic`]): a reader polling the output
//! folder during a run sees either the previous file or the complete new one, and a failed export leaves
//! nothing behind.
//!
//! - [`atomic`]: temp-file-and-rename writes.
//! - [`colormap`]: value → colour maps, shared with the terminal UI.
//! - [`png`]: side-by-side heatmap panels with colour bar, labels and scale bar, drawn with an embedded
//!   bitmap font so output is deterministic.
//! - [`vtu`]: ASCII VTK UnstructuredGrid (`.vtu`) point clouds and `.pvd` time collections.

pub mod atomic;
pub mod colormap;
mod font;
pub mod png;
pub mod vtu;

pub use self::atomic::{write_atomic, write_atomic_with};
pub use self::colormap::{normalize, ColorMap};
pub use self::png::{encode_png, encode_png_to, render_heatmaps, write_png, HeatmapPng, RgbImage};
pub use self::vtu::{write_pvd, write_pvd_to, write_vtu, write_vtu_to, PointCloud, PointData};
