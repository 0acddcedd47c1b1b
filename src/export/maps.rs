//! The damage pictures of a run: top face, bottom face and unrolled edge ring of a [`Snapshot`]
//! (`damage.png`), the delamination maps of a laminate (`delamination.png`), and A | B | B − A
//! comparisons of two runs' grids (`pdimpact compare`).
//!
//! Used by `pdimpact run`, `sweep`, `compare` and the terminal explorer's export key; everything here
//! takes plain [`Grid`]s or a [`Snapshot`], never the solver.

use std::io;
use std::path::{Path, PathBuf};

use super::figure::Figure;
use super::png::{write_png, HeatmapPng, MapPlacement, RgbImage};
use super::ColorMap;
use crate::snapshot::{Grid, Snapshot};

/// Largest map width (pixels) the automatic cell scale aims for.
const TARGET_MAP_PX: usize = 330;
/// Delamination panels per row.
const PANELS_PER_ROW: usize = 3;

/// Pixels per cell that draw a grid `width_cells` wide at about 330 px (the paper plate at 4 px per node), between 2 and 8.
pub fn cell_scale(width_cells: usize) -> u32 {
    (TARGET_MAP_PX / width_cells.max(1)).clamp(2, 8) as u32
}

fn damage_panel<'a>(title: &'a str, grid: &'a Grid) -> HeatmapPng<'a> {
    HeatmapPng {
        title,
        grid,
        map: ColorMap::Damage,
        range: (0.0, 1.0),
        unit_label: "damage φ",
    }
}

/// `{case}: t = 20.0 µs (step 100 of 100)`: the first caption line of every run picture.
fn time_caption(case_label: &str, s: &Snapshot) -> String {
    let total = (s.end_time_s / s.dt_s - 1e-9).ceil().max(0.0) as u64;
    format!(
        "{case_label}: t = {:.1} µs (step {} of {total})",
        s.time_s * 1e6,
        s.step
    )
}

/// The damage figure of a snapshot: caption, then top and bottom faces side by side, then the unrolled
/// edge ring (omitted for a block, which has none). Returns the image and the placement of each map:
/// top, bottom, then edge when present.
pub fn damage_figure(snapshot: &Snapshot, case_label: &str) -> (RgbImage, Vec<MapPlacement>) {
    let d = &snapshot.current.damage;
    let scale = cell_scale(snapshot.top.width.max(snapshot.bottom.width));
    let mut figure = Figure::new()
        .caption(time_caption(case_label, snapshot))
        .caption(format!(
            "damaged area (φ >= {}): top {:.2} mm², bottom {:.2} mm², edge ring {:.2} mm²",
            d.threshold, d.top_area_mm2, d.bottom_area_mm2, d.edge_area_mm2
        ))
        .row(
            vec![
                damage_panel("Top face (impacted)", &snapshot.top),
                damage_panel("Bottom face", &snapshot.bottom),
            ],
            scale,
        );
    if snapshot.edge.width > 0 {
        figure = figure.row(
            vec![damage_panel(
                "Edge ring, unrolled 0-360° (layers bottom to top)",
                &snapshot.edge,
            )],
            scale,
        );
    }
    figure.render()
}

/// The delamination maps of a laminate snapshot, one panel per interface (bottom first), or `None`
/// for an isotropic plate.
pub fn delamination_figure(
    snapshot: &Snapshot,
    case_label: &str,
) -> Option<(RgbImage, Vec<MapPlacement>)> {
    if snapshot.delamination.is_empty() {
        return None;
    }
    let titles: Vec<String> = (0..snapshot.delamination.len())
        .map(|k| {
            format!(
                "Interface {}|{}: {:.2} mm²",
                k,
                k + 1,
                snapshot.delamination_mm2.get(k).copied().unwrap_or(0.0)
            )
        })
        .collect();
    let scale = cell_scale(snapshot.delamination[0].width);
    let mut figure = Figure::new()
        .caption(time_caption(case_label, snapshot))
        .caption(
            "delamination: fraction of a node's interlayer bonds to the interface that are broken",
        );
    let panels: Vec<HeatmapPng> = snapshot
        .delamination
        .iter()
        .zip(&titles)
        .map(|(g, t)| HeatmapPng {
            unit_label: "broken fraction",
            ..damage_panel(t, g)
        })
        .collect();
    for chunk in panels.chunks(PANELS_PER_ROW) {
        figure = figure.row(chunk.to_vec(), scale);
    }
    Some(figure.render())
}

/// Writes `damage.png` (and `delamination.png` for a laminate) into `dir`, atomically; returns the
/// paths written. `case_label` (preset name, velocity, …) heads the caption.
pub fn write_snapshot_pngs(
    dir: &Path,
    snapshot: &Snapshot,
    case_label: &str,
) -> io::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let path = dir.join("damage.png");
    write_png(&path, &damage_figure(snapshot, case_label).0)?;
    written.push(path);
    if let Some((img, _)) = delamination_figure(snapshot, case_label) {
        let path = dir.join("delamination.png");
        write_png(&path, &img)?;
        written.push(path);
    }
    Ok(written)
}

/// The cell-wise difference `b − a` of two grids of the same shape (`None` otherwise); a cell is `NaN`
/// where either grid has no node.
pub fn difference(a: &Grid, b: &Grid) -> Option<Grid> {
    if (a.width, a.height) != (b.width, b.height) {
        return None;
    }
    let mut d = a.clone();
    for (out, (&x, &y)) in d.values.iter_mut().zip(a.values.iter().zip(&b.values)) {
        *out = y - x;
    }
    Some(d)
}

/// One named grid of a comparison.
#[derive(Debug, Clone, Copy)]
pub struct Labelled<'a> {
    /// Panel title, e.g. "A: lam45-pmb-100".
    pub label: &'a str,
    /// The damage grid.
    pub grid: &'a Grid,
}

/// A | B | B − A: the two damage maps and their difference on the diverging map over −1..1 (red where
/// B has more damage). `stacked` puts the three panels under each other (for the wide edge ring).
/// When the grids differ in shape there is no difference panel.
pub fn comparison_figure(
    caption: &str,
    a: Labelled,
    b: Labelled,
    stacked: bool,
) -> (RgbImage, Vec<MapPlacement>) {
    let diff = difference(a.grid, b.grid);
    let mut panels = vec![damage_panel(a.label, a.grid), damage_panel(b.label, b.grid)];
    if let Some(d) = &diff {
        panels.push(HeatmapPng {
            title: "B − A",
            grid: d,
            map: ColorMap::Difference,
            range: (-1.0, 1.0),
            unit_label: "damage difference",
        });
    }
    let scale = cell_scale(a.grid.width.max(b.grid.width));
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
        let (img, places) = comparison_figure(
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
        assert_eq!(places.len(), 3);
        let (x, y) = places[2].cell_pixel(1, 1);
        assert_eq!(img.pixel(x, y), Some(ColorMap::Difference.rgb(1.0)));
        let (x, y) = places[2].cell_pixel(0, 0);
        assert_eq!(img.pixel(x, y), Some(ColorMap::Difference.rgb(0.5)));
        let (_, stacked) = comparison_figure(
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
        );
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
