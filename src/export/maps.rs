//! The damage pictures of a run: top face, bottom face and unrolled edge ring of a [`Snapshot`]
//! (`damage.png`), the delamination maps of a laminate (`delamination.png`), and A | B | B − A
//! comparisons of two runs' grids (`pdimpact compare`).
//!
//! Used by `pdimpact run`, `sweep`, `compare` and the terminal explorer's export key; everything here
//! takes plain [`Grid`]s or a [`Snapshot`], never the solver.

use std::io;
use std::path::{Path, PathBuf};

use super::figure::{Figure, FigureSvg};
use super::labels::{interface_label, stack, INTERFACE_ORDER};
use super::panel::{Axes, MapPanel};
use super::ColorMap;
use crate::config::layup::FibreDirection;
use crate::snapshot::{Grid, Snapshot};

/// Largest map width (pixels) the automatic cell scale aims for.
const TARGET_MAP_PX: usize = 330;
/// Delamination panels per row.
const PANELS_PER_ROW: usize = 3;
/// The thin edge ring and cross-section are stretched across rows to at least this height (px).
const MIN_THIN_MAP_PX: u32 = 60;
/// The most rows are stretched.
const MAX_STRETCH: u32 = 8;

/// Title of the top face map (both faces are seen from above, +z towards the viewer).
pub const TOP_TITLE: &str = "Top face (impacted), seen from above";
/// Title of the bottom face map: seen from above through the plate, i.e. not mirrored, so that a
/// feature at +x is on the right in both maps.
pub const BOTTOM_TITLE: &str = "Bottom face, seen from above (through the plate)";
/// Title of the unrolled edge ring.
pub const EDGE_TITLE: &str = "Edge ring, unrolled (max φ per angular bin and layer)";

/// Pixels per cell that draw a grid `width_cells` wide at about 330 px (the paper plate at 4 px per node), between 2 and 8.
pub fn cell_scale(width_cells: usize) -> u32 {
    (TARGET_MAP_PX / width_cells.max(1)).clamp(2, 8) as u32
}

/// How many times taller than wide the rows of a thin grid are drawn so that it is at least
/// 60 px high at `scale` pixels per cell (at most 8 times).
pub fn thin_stretch(rows: usize, scale: u32) -> u32 {
    let h = (rows as u32).max(1) * scale.max(1);
    MIN_THIN_MAP_PX.div_ceil(h).clamp(1, MAX_STRETCH)
}

/// `{case}: t = 20.0 µs (step 100 of 100)`: the first caption line of every run picture.
pub fn time_caption(case_label: &str, s: &Snapshot) -> String {
    let total = crate::sim::total_steps(s.end_time_s, s.dt_s);
    format!(
        "{case_label}: t = {:.1} µs (step {} of {total})",
        s.time_s * 1e6,
        s.step
    )
}

/// The damage figure of a snapshot: caption, then top and bottom faces side by side (x/y in mm, both
/// seen from above), then the unrolled edge ring with θ and z axes (omitted for a block, which has
/// none). `plies` (bottom first, empty for an isotropic plate) adds the 0° fibre direction. The
/// placements are top, bottom, then edge when present.
pub fn damage_figure(snapshot: &Snapshot, case_label: &str, plies: &[FibreDirection]) -> FigureSvg {
    let d = &snapshot.current.damage;
    let scale = cell_scale(snapshot.top.width.max(snapshot.bottom.width));
    let laminate = !plies.is_empty();
    let mut figure = Figure::new()
        .caption(time_caption(case_label, snapshot))
        .caption(format!(
            "damaged area (φ ≥ {}): top {:.2} mm², bottom {:.2} mm², edge ring {:.2} mm²",
            d.threshold, d.top_area_mm2, d.bottom_area_mm2, d.edge_area_mm2
        ));
    if laminate {
        figure = figure.caption(format!(
            "plies bottom (1) to top ({}): {}; fibre angles from +x towards +y",
            plies.len(),
            stack(plies)
        ));
    }
    figure = figure.row(face_panels(snapshot, laminate, false), scale);
    if let Some(edge) = edge_panel(snapshot, scale, false) {
        figure = figure.row(vec![edge], scale);
    }
    figure.render()
}

/// The top and bottom face damage maps of a snapshot, both seen from above, with the 0° fibre arrow
/// on a `laminate`; with `areas`, each title ends in its damaged area (`…: 12.3 mm²`). Shared by
/// `damage.png` and the explorer's `faces.png`.
pub fn face_panels(snapshot: &Snapshot, laminate: bool, areas: bool) -> Vec<MapPanel<'_>> {
    let d = &snapshot.current.damage;
    vec![
        MapPanel::damage(titled(TOP_TITLE, d.top_area_mm2, areas), &snapshot.top)
            .fibre_arrow(laminate),
        MapPanel::damage(
            titled(BOTTOM_TITLE, d.bottom_area_mm2, areas),
            &snapshot.bottom,
        )
        .fibre_arrow(laminate),
    ]
}

/// The unrolled edge ring with θ and z axes, its rows stretched to stay legible at `scale`; with
/// `areas`, the title ends in the ring's damaged area. `None` for a block, which has no edge ring.
/// Shared by `damage.png` and the explorer's `edge.png`.
pub fn edge_panel(snapshot: &Snapshot, scale: u32, areas: bool) -> Option<MapPanel<'_>> {
    let edge = &snapshot.edge;
    (edge.width > 0).then(|| {
        let title = titled(EDGE_TITLE, snapshot.current.damage.edge_area_mm2, areas);
        MapPanel::damage(title, edge)
            .with_axes(Axes::ring(edge))
            .stretched(thin_stretch(edge.height, scale))
    })
}

/// `title`, or `title: {area:.1} mm²` with `areas`.
fn titled(title: &str, area_mm2: f64, areas: bool) -> String {
    if areas {
        format!("{title}: {area_mm2:.1} mm²")
    } else {
        title.to_string()
    }
}

/// The delamination maps of a laminate snapshot, one panel per interface, bottom first, each named by
/// its ply angles ([`interface_label`]); `None` for an isotropic plate.
pub fn delamination_figure(
    snapshot: &Snapshot,
    case_label: &str,
    plies: &[FibreDirection],
) -> Option<FigureSvg> {
    let first = snapshot.delamination.first()?;
    let scale = cell_scale(first.width);
    let mut figure = Figure::new()
        .caption(time_caption(case_label, snapshot))
        .caption(
            "delamination: fraction of a node's interlayer bonds to the interface that are broken",
        )
        .caption(format!("{INTERFACE_ORDER}; seen from above"));
    let panels: Vec<MapPanel> = snapshot
        .delamination
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let area = snapshot.delamination_mm2.get(k).copied().unwrap_or(0.0);
            MapPanel::damage(format!("{}: {area:.2} mm²", interface_label(plies, k)), g)
                .with_map(ColorMap::Damage, (0.0, 1.0), "broken fraction")
                .fibre_arrow(!plies.is_empty())
        })
        .collect();
    for chunk in panels.chunks(PANELS_PER_ROW) {
        figure = figure.row(chunk.to_vec(), scale);
    }
    Some(figure.render())
}

/// Writes `damage.png` (and `delamination.png` for a laminate) into `dir`, atomically; returns the
/// paths written. `case_label` (preset name, velocity, …) heads the caption; `plies` are the fibre
/// directions bottom first ([`super::labels::plies`]), empty for an isotropic plate.
pub fn write_snapshot_pngs(
    dir: &Path,
    snapshot: &Snapshot,
    case_label: &str,
    plies: &[FibreDirection],
) -> io::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let path = dir.join("damage.png");
    damage_figure(snapshot, case_label, plies).write_png(&path)?;
    written.push(path);
    if let Some(figure) = delamination_figure(snapshot, case_label, plies) {
        let path = dir.join("delamination.png");
        figure.write_png(&path)?;
        written.push(path);
    }
    Ok(written)
}

/// The cell-wise difference `b − a` of two grids of the same shape (`None` otherwise), on `a`'s cell
/// geometry; a cell is `NaN` where either grid has no node (a non-finite value). The one difference of
/// the crate: `compare`'s B − A panel and the explorer's rate − PMB maps and export use it.
pub fn difference(a: &Grid, b: &Grid) -> Option<Grid> {
    if (a.width, a.height) != (b.width, b.height) {
        return None;
    }
    let mut d = a.clone();
    for (out, (&x, &y)) in d.values.iter_mut().zip(a.values.iter().zip(&b.values)) {
        *out = if x.is_finite() && y.is_finite() {
            y - x
        } else {
            f32::NAN
        };
    }
    Some(d)
}

/// One named grid of a comparison.
#[derive(Debug, Clone, Copy)]
pub struct Labelled<'a> {
    /// Panel title, e.g. "A: lam45-pmb-100".
    pub label: &'a str,
    /// The damage of each cell, as the run's map shows it.
    pub grid: &'a Grid,
}

/// A | B | B − A: the two damage maps and their difference on the diverging map over −1..1 (red where
/// B has more damage). `stacked` puts the three panels under each other and gives them edge-ring axes
/// (θ, z) instead of x/y. When the grids differ in shape there is no difference panel.
pub fn comparison_figure(caption: &str, a: Labelled, b: Labelled, stacked: bool) -> FigureSvg {
    let diff = difference(a.grid, b.grid);
    let scale = cell_scale(a.grid.width.max(b.grid.width));
    let mut panels = vec![
        ring_panel(MapPanel::damage(a.label, a.grid), stacked, scale),
        ring_panel(MapPanel::damage(b.label, b.grid), stacked, scale),
    ];
    if let Some(d) = &diff {
        let panel = MapPanel::damage("B − A", d).with_map(
            ColorMap::Difference,
            (-1.0, 1.0),
            "damage difference",
        );
        panels.push(ring_panel(panel, stacked, scale));
    }
    let mut figure = Figure::new().caption(caption);
    if diff.is_none() {
        figure = figure.caption("(no difference map: the two grids have different shapes)");
    }
    if stacked {
        for p in panels {
            figure = figure.row(vec![p], scale);
        }
    } else {
        figure = figure.row(panels, scale);
    }
    figure.render()
}

/// `p` with edge-ring axes and stretched rows when `ring`, else unchanged.
fn ring_panel(p: MapPanel, ring: bool, scale: u32) -> MapPanel {
    if ring {
        let (axes, rows) = (Axes::ring(p.grid), p.grid.height);
        p.with_axes(axes).stretched(thin_stretch(rows, scale))
    } else {
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_is_b_minus_a_with_nan_holes() {
        let mut a = Grid::empty(2, 1, 1e-3, 1e-3);
        let mut b = a.clone();
        a.values = vec![0.25, f32::NAN];
        b.values = vec![1.0, 0.5];
        let d = difference(&a, &b).expect("same shape");
        assert_eq!(d.values[0], 0.75);
        assert!(d.values[1].is_nan());
        assert!(difference(&a, &Grid::empty(3, 1, 1e-3, 1e-3)).is_none());
    }

    #[test]
    fn comparison_has_three_panels_with_a_diverging_difference() {
        let mut a = Grid::empty(3, 3, 1e-3, 1e-3);
        a.values = vec![0.0; 9];
        let mut b = a.clone();
        b.values[4] = 1.0;
        let fig = comparison_figure(
            "c",
            Labelled {
                label: "A",
                grid: &a,
            },
            Labelled {
                label: "B",
                grid: &b,
            },
            false,
        );
        let (img, places) = (fig.to_image().expect("renders"), fig.placements);
        assert_eq!(places.len(), 3);
        let (x, y) = places[2].cell_pixel(1, 1);
        assert_eq!(img.pixel(x, y), Some(ColorMap::Difference.rgb(1.0)));
        let (x, y) = places[2].cell_pixel(0, 0);
        assert_eq!(img.pixel(x, y), Some(ColorMap::Difference.rgb(0.5)));
        let stacked = comparison_figure(
            "c",
            Labelled {
                label: "A",
                grid: &a,
            },
            Labelled {
                label: "B",
                grid: &b,
            },
            true,
        )
        .placements;
        assert!(stacked[1].y > stacked[0].y && stacked[1].x == stacked[0].x);
    }

    #[test]
    fn scale_targets_a_few_hundred_pixels() {
        assert_eq!(cell_scale(81), 4);
        assert_eq!(cell_scale(17), 8);
        assert_eq!(cell_scale(400), 2);
        assert_eq!(cell_scale(0), 8);
    }
}
