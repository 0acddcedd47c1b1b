//! Writing results to files: heatmap PNGs of the slice grids, VTK point clouds for ParaView, the run
//! manifest, the sweep and comparison tables and the sweep plot, and the helpers they share.
//!
//! The low-level writers take plain data ([`Grid`](crate::snapshot::Grid)s, a
//! [`Snapshot`](crate::snapshot::Snapshot), slices of node values, table rows); only [`fields`] reads a
//! running [`Simulation`](crate::sim::Simulation), to copy its node arrays out. Every file is written
//! atomically ([`write_atomic`]): a reader polling the output folder during a run sees either the
//! previous file or the complete new one, and a failed export leaves nothing behind.
//!
//! - [`write_atomic`] (from the leaf module [`crate::atomic`]): temp-file-and-rename writes.
//! - [`outdir`]: a run's output folder: locked, built beside `--out` and swapped in whole.
//! - [`colormap`]: value → colour maps, shared with the terminal UI.
//! - One image pipeline: every figure is an SVG ([`svg`]) of [`panel`]s (a heatmap with axes in mm or
//!   degrees, a colour bar and labels) stacked in rows under a caption by [`figure`], rasterised by
//!   [`raster`] (resvg/tiny-skia with the embedded DejaVu Sans Mono, so the pixels are the same on every
//!   machine) and written as RGB PNG by [`png`]. The sweep plot and the explorer screenshots use the
//!   same rasteriser.
//! - [`labels`]: ply angles and interface names shared by every picture of a laminate.
//! - [`maps`]: the pictures of a run (`damage.png`, `delamination.png`) and A | B | B − A comparisons.
//! - [`vtu`]: VTK XML UnstructuredGrid (`.vtu`) point clouds, zlib-compressed binary or ASCII, and
//!   `.pvd` time collections;
//!   [`fields`] builds them from a simulation ([`write_vtu_for`]) and [`series`] writes a run's frames.
//! - [`checkpoint`]: a run's whole state beside its folder, to resume it after a time limit.
//! - [`spool`]: what a headless run records (samples, frame records), on disk as it comes.
//! - [`manifest`]: `manifest.json`, which records a case so that `run --from` repeats it bit for bit.
//! - [`tables`]: `sweep.csv`, `compare.csv`, `compare.md` from the runs' `summary.json`.
//! - [`plot`]: the sweep plot (`sweep.svg`, `sweep.png`).

pub mod checkpoint;
pub mod colormap;
pub mod fields;
pub mod figure;
pub mod frames;
pub mod labels;
pub mod manifest;
pub mod maps;
pub mod outdir;
pub mod panel;
pub mod plot;
pub mod png;
pub mod raster;
pub mod series;
pub mod spool;
pub mod svg;
pub mod tables;
pub mod vtu;

pub use self::colormap::{normalize, ColorMap};
pub use self::fields::{write_vtu_for, NodeFields, VTU_ARRAYS};
pub use self::figure::{Figure, FigureSvg};
pub use self::frames::{Frames, FramesError, FramesWriter, FRAMES_FILE};
pub use self::manifest::{read_manifest, write_manifest, Manifest, Program};
pub use self::maps::{comparison_figure, damage_figure, write_snapshot_pngs};
pub use self::outdir::{FolderLock, Foreign, OutDir, OutDirError, Prepare};
pub use self::panel::{Axes, MapPanel, MapPlacement};
pub use self::png::{encode_png, encode_png_to, write_png, RgbImage};
pub use self::series::VtuSeries;
pub use self::vtu::{
    write_pvd, write_pvd_to, write_vtu, write_vtu_to, PointCloud, PointData, VtuFormat,
};
pub use crate::atomic::{write_atomic, write_atomic_with};
