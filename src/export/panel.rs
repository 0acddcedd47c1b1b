//! One heatmap panel of a figure, written as SVG: a title, the map of a [`Grid`] with axes in physical
//! units (mm, or degrees round the edge ring), a colour bar with min/mid/max labels and its unit.
//!
//! The map's cells are one embedded PNG image (one pixel per cell, scaled up with nearest-neighbour
//! sampling) rather than one `<rect>` per run of equal cells: for a paper-plate `damage.png` (two
//! 81 × 81 faces and the 232 × 6 edge ring) the SVG is 51 KB instead of 1.0 MB and rasterises in
//! 50–150 ms instead of 180–260 ms on a loaded 2-core machine, with bit-identical pixels: every cell
//! comes out as a sharp block of exactly its colour-map colour (README, "Figures").

use super::colormap::{normalize, ColorMap};
use super::png::{encode_png, RgbImage};
use super::raster::text_width;
use super::svg::{Anchor, Svg};
use crate::snapshot::Grid;

/// Colour of the figure background, and of grid cells without a node (`NaN`).
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
/// Colour of text, ticks and axes.
pub const INK: [u8; 3] = [32, 32, 32];
/// Thin frame marking the extent of the grid, so a round plate on white still shows its bounding box.
const MAP_FRAME: [u8; 3] = [170, 170, 170];

/// Font size of panel titles (px).
pub const TITLE_PX: f32 = 14.0;
/// Font size of tick labels, axis labels and the unit (px).
pub const LABEL_PX: f32 = 12.0;
/// Space between the parts of a panel (title, map, colour bar, labels).
const GAP: u32 = 8;
/// Length of an axis tick.
const TICK: u32 = 4;
const BAR_WIDTH: u32 = 14;
/// The colour bar is at least this tall so its three labels never overlap, even for a thin grid.
const MIN_BAR_HEIGHT: u32 = 72;
/// Axis ticks are at least this far apart (px).
const MIN_TICK_SPACING: f64 = 48.0;

/// Height of a line of text of font size `px`: ascent + descent plus a little leading.
pub fn line_height(px: f32) -> u32 {
    (px * 1.25).ceil() as u32
}

/// Distance from the top of a line of text to its baseline: the font's ascent (0.93 em) plus a little
/// of the line's leading, one em in whole pixels.
pub fn baseline(px: f32) -> f32 {
    px.round()
}

/// One axis of a map: the value at the low edge of cell 0 and the change per cell, in the unit of the
/// label.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Axis label, e.g. "x (mm)".
    pub label: String,
    /// Value at the left (bottom) edge of the first column (row).
    pub start: f64,
    /// Value per cell.
    pub per_cell: f64,
    /// Tick steps to choose from when not `None` (e.g. 45°, 90° for angles); otherwise 1/2/5 × 10ⁿ.
    pub steps: Option<&'static [f64]>,
}

impl Axis {
    /// A length axis in mm from a grid's cell centre coordinate `origin_m` and cell size `cell_m`.
    fn mm(label: &str, origin_m: f64, cell_m: f64) -> Axis {
        Axis {
            label: label.to_owned(),
            start: (origin_m - 0.5 * cell_m) * 1e3,
            per_cell: cell_m * 1e3,
            steps: None,
        }
    }

    /// Tick values and their offsets in cells from the low edge, `cells` cells drawn `px_per_cell` wide.
    fn ticks(&self, cells: usize, px_per_cell: u32) -> Vec<(f64, f64)> {
        if cells == 0 || !(self.per_cell.is_finite() && self.per_cell > 0.0) {
            return Vec::new();
        }
        let px_per_unit = f64::from(px_per_cell) / self.per_cell;
        let step = match self.steps {
            Some(steps) => steps
                .iter()
                .copied()
                .find(|s| s * px_per_unit >= MIN_TICK_SPACING)
                .unwrap_or(steps[steps.len() - 1]),
            None => nice_step(MIN_TICK_SPACING / px_per_unit),
        };
        let end = self.start + cells as f64 * self.per_cell;
        let eps = 1e-9 * step;
        let first = (self.start / step - 1e-9).ceil() as i64;
        (first..)
            .map(|i| i as f64 * step)
            .take_while(|v| *v <= end + eps)
            .map(|v| (v, (v - self.start) / self.per_cell))
            .collect()
    }
}

/// The smallest 1, 2 or 5 × 10ⁿ at least `min` (`min > 0`).
fn nice_step(min: f64) -> f64 {
    let k = min.log10().floor() as i32;
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|d| d * 10f64.powi(k))
        .find(|s| *s >= min * (1.0 - 1e-12))
        .unwrap_or(10f64.powi(k + 1))
}

/// The axes of a map panel.
#[derive(Debug, Clone, PartialEq)]
pub enum Axes {
    /// No axes (e.g. a grid without physical coordinates).
    None,
    /// An x axis under the map and a y axis left of it.
    Xy {
        /// Along the rows (columns of cells).
        x: Axis,
        /// Across the rows.
        y: Axis,
    },
}

impl Axes {
    /// x and y in mm, for a face or interface map (x right, y up).
    pub fn plane(grid: &Grid) -> Axes {
        Axes::Xy {
            x: Axis::mm("x (mm)", grid.origin_x, grid.cell_width_m),
            y: Axis::mm("y (mm)", grid.origin_y, grid.cell_height_m),
        }
    }

    /// The unrolled edge ring: θ in degrees (columns are equal angular bins over 0–360°) and the height
    /// z in mm above the bottom face.
    pub fn ring(grid: &Grid) -> Axes {
        const DEGREE_STEPS: &[f64] = &[15.0, 30.0, 45.0, 90.0, 180.0];
        Axes::Xy {
            x: Axis {
                label: "θ (°) from +x towards +y".to_owned(),
                start: 0.0,
                per_cell: 360.0 / grid.width.max(1) as f64,
                steps: Some(DEGREE_STEPS),
            },
            y: Axis::mm("z (mm)", grid.origin_y, grid.cell_height_m),
        }
    }

    /// A vertical cross-section: x in mm along the rows, z in mm above the bottom face across them.
    pub fn section(grid: &Grid) -> Axes {
        Axes::Xy {
            x: Axis::mm("x (mm)", grid.origin_x, grid.cell_width_m),
            y: Axis::mm("z (mm)", grid.origin_y, grid.cell_height_m),
        }
    }
}

/// One panel of a figure: a grid and how to colour and label it.
#[derive(Debug, Clone)]
pub struct MapPanel<'a> {
    /// Drawn above the map, e.g. "Top face (impacted)".
    pub title: String,
    /// The values; row 0 is drawn at the bottom, `NaN` cells in [`BACKGROUND`].
    pub grid: &'a Grid,
    /// Colour map for the values.
    pub map: ColorMap,
    /// Values mapped to the ends of the colour map (`(0.0, 1.0)` for damage); outside values are clamped.
    pub range: (f64, f64),
    /// Drawn under the colour bar, e.g. "damage φ"; may be empty.
    pub unit_label: String,
    /// Axes in physical units.
    pub axes: Axes,
    /// Rows are drawn this many times as tall as columns are wide (≥ 1), for the thin edge ring.
    pub stretch_y: u32,
    /// Draws an arrow under the map showing the 0° fibre direction (+x), for laminates.
    pub fibre_arrow: bool,
}

impl<'a> MapPanel<'a> {
    /// A damage map (φ over 0..1 on the damage colour map) with x/y axes in mm.
    pub fn damage(title: impl Into<String>, grid: &'a Grid) -> Self {
        MapPanel {
            title: title.into(),
            grid,
            map: ColorMap::Damage,
            range: (0.0, 1.0),
            unit_label: "damage φ".to_owned(),
            axes: Axes::plane(grid),
            stretch_y: 1,
            fibre_arrow: false,
        }
    }

    /// The same panel with other axes.
    pub fn with_axes(mut self, axes: Axes) -> Self {
        self.axes = axes;
        self
    }

    /// The same panel on another colour map, range and unit.
    pub fn with_map(mut self, map: ColorMap, range: (f64, f64), unit: impl Into<String>) -> Self {
        self.map = map;
        self.range = range;
        self.unit_label = unit.into();
        self
    }

    /// The same panel with rows `k` times taller.
    pub fn stretched(mut self, k: u32) -> Self {
        self.stretch_y = k.max(1);
        self
    }

    /// The same panel with the 0° fibre arrow when `on`.
    pub fn fibre_arrow(mut self, on: bool) -> Self {
        self.fibre_arrow = on;
        self
    }
}

/// Where one panel's map cells were drawn in a figure, so that callers (and tests) can find the pixel
/// of a grid cell without knowing the layout rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapPlacement {
    /// Left edge of the map's first column (pixels from the image's left edge).
    pub x: u32,
    /// Top edge of the map's top row (pixels from the image's top edge).
    pub y: u32,
    /// Pixels per grid cell along a row.
    pub cell_w: u32,
    /// Pixels per grid cell across rows.
    pub cell_h: u32,
    /// Grid cells per row.
    pub cols: u32,
    /// Grid rows.
    pub rows: u32,
}

impl MapPlacement {
    /// Top-left pixel of cell (col, row); row 0 is the grid's bottom row, drawn lowest.
    pub fn cell_pixel(&self, col: u32, row: u32) -> (u32, u32) {
        (
            self.x + col * self.cell_w,
            self.y + (self.rows.saturating_sub(1) - row) * self.cell_h,
        )
    }

    /// The same placement moved by (dx, dy) pixels.
    pub fn offset(self, dx: u32, dy: u32) -> MapPlacement {
        MapPlacement {
            x: self.x + dx,
            y: self.y + dy,
            ..self
        }
    }
}

/// Where everything of one panel goes, relative to the panel's top-left corner (pixels).
#[derive(Debug, Clone, PartialEq)]
pub struct PanelLayout {
    /// Size of the whole panel.
    pub width: u32,
    /// Size of the whole panel.
    pub height: u32,
    /// The map's cells (the frame is drawn just outside).
    pub map: MapPlacement,
    bar: (u32, u32, u32, u32),
    x_ticks: Vec<(f32, String)>,
    y_ticks: Vec<(f32, String)>,
    y_label_x: f32,
}

/// Saturating `usize` → `u32` for grid sizes.
fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// Lays out `panel` at `scale` pixels per cell.
pub fn layout(panel: &MapPanel, scale: u32) -> PanelLayout {
    let grid = panel.grid;
    let (cw, ch) = (scale.max(1), scale.max(1) * panel.stretch_y.max(1));
    let (cols, rows) = (to_u32(grid.width), to_u32(grid.height));
    let (map_w, map_h) = (cols.saturating_mul(cw), rows.saturating_mul(ch));
    let label_h = line_height(LABEL_PX);
    let (x_ticks, y_ticks) = match &panel.axes {
        Axes::None => (Vec::new(), Vec::new()),
        Axes::Xy { x, y } => (
            x.ticks(grid.width, cw)
                .into_iter()
                .map(|(v, c)| ((c * f64::from(cw)) as f32, format_tick(v)))
                .collect::<Vec<_>>(),
            y.ticks(grid.height, ch)
                .into_iter()
                .map(|(v, c)| {
                    (
                        (f64::from(map_h) - c * f64::from(ch)) as f32,
                        format_tick(v),
                    )
                })
                .collect::<Vec<_>>(),
        ),
    };
    let has_axes = matches!(panel.axes, Axes::Xy { .. });
    let y_label_w = if has_axes { label_h } else { 0 };
    let y_ticks_w = y_ticks
        .iter()
        .map(|(_, t)| text_width(t, LABEL_PX).ceil() as u32)
        .max()
        .map_or(0, |w| w + TICK + 3);
    let map_x = y_label_w + y_ticks_w + 1;
    let map_y = line_height(TITLE_PX) + GAP + 1;
    // Clear of the last x tick label, which is centred on the map's right edge.
    let overhang = x_ticks
        .last()
        .map_or(0, |(_, t)| (text_width(t, LABEL_PX) / 2.0).ceil() as u32);
    let bar_x = map_x + map_w + 1 + GAP + overhang.max(4);
    let bar_h = map_h.max(MIN_BAR_HEIGHT);
    let bar_labels_w = [
        panel.range.0,
        0.5 * (panel.range.0 + panel.range.1),
        panel.range.1,
    ]
    .iter()
    .map(|v| text_width(&format_tick(*v), LABEL_PX).ceil() as u32)
    .max()
    .unwrap_or(0);
    let unit_w = text_width(&panel.unit_label, LABEL_PX).ceil() as u32;
    let title_w = text_width(&panel.title, TITLE_PX).ceil() as u32;
    let width = (bar_x + BAR_WIDTH + TICK + 3 + bar_labels_w)
        .max(bar_x + unit_w)
        .max(title_w);
    let below_map = if has_axes { TICK + 2 + 2 * label_h } else { 0 }
        + if panel.fibre_arrow { label_h } else { 0 };
    let height = (map_y + map_h + 1 + below_map).max(map_y + bar_h + GAP + label_h) + 2;
    PanelLayout {
        width,
        height,
        map: MapPlacement {
            x: map_x,
            y: map_y,
            cell_w: cw,
            cell_h: ch,
            cols,
            rows,
        },
        bar: (bar_x, map_y, BAR_WIDTH, bar_h),
        x_ticks,
        y_ticks,
        y_label_x: (y_label_w as f32 * 0.8).round(),
    }
}

/// An RGB image of the grid, one pixel per cell, top row first (grid row 0 is the image's last row).
fn cell_image(grid: &Grid, map: ColorMap, range: (f64, f64)) -> RgbImage {
    let mut img = RgbImage::new(to_u32(grid.width), to_u32(grid.height), BACKGROUND);
    for row in 0..grid.height {
        let out_row = grid.height - 1 - row;
        for col in 0..grid.width {
            let v = f64::from(grid.values[row * grid.width + col]);
            if !v.is_nan() {
                let i = (out_row * grid.width + col) * 3;
                img.pixels[i..i + 3].copy_from_slice(&map.rgb(normalize(v, range)));
            }
        }
    }
    img
}

/// Draws `panel` laid out as `l` with its top-left corner at `origin`.
pub fn draw(svg: &mut Svg, panel: &MapPanel, l: &PanelLayout, origin: (u32, u32)) {
    let (ox, oy) = (origin.0 as f32, origin.1 as f32);
    let m = l.map.offset(origin.0, origin.1);
    let (mx, my) = (m.x as f32, m.y as f32);
    let (mw, mh) = ((m.cols * m.cell_w) as f32, (m.rows * m.cell_h) as f32);
    svg.text(
        ox,
        oy + baseline(TITLE_PX),
        TITLE_PX,
        Anchor::Start,
        INK,
        &panel.title,
    );
    if mw > 0.0 && mh > 0.0 {
        let cells = encode_png(&cell_image(panel.grid, panel.map, panel.range));
        svg.png_image(mx, my, mw, mh, &cells);
        svg.frame(mx, my, mw, mh, MAP_FRAME);
    }
    let label_base = baseline(LABEL_PX);
    if let Axes::Xy { x, y } = &panel.axes {
        let bottom = my + mh + 1.0;
        for (px, text) in &l.x_ticks {
            let tx = mx + px;
            svg.line((tx, bottom), (tx, bottom + TICK as f32), INK, 1.0);
            svg.text(
                tx,
                bottom + TICK as f32 + 1.0 + label_base,
                LABEL_PX,
                Anchor::Middle,
                INK,
                text,
            );
        }
        let axis_line = bottom + TICK as f32 + 1.0 + line_height(LABEL_PX) as f32;
        svg.text(
            mx + mw / 2.0,
            axis_line + label_base,
            LABEL_PX,
            Anchor::Middle,
            INK,
            &x.label,
        );
        for (py, text) in &l.y_ticks {
            let ty = my + py;
            svg.line((mx - 1.0 - TICK as f32, ty), (mx - 1.0, ty), INK, 1.0);
            svg.text(
                mx - TICK as f32 - 3.0,
                ty + 0.35 * LABEL_PX,
                LABEL_PX,
                Anchor::End,
                INK,
                text,
            );
        }
        svg.text_vertical(ox + l.y_label_x, my + mh / 2.0, LABEL_PX, INK, &y.label);
        if panel.fibre_arrow {
            let y0 = axis_line + line_height(LABEL_PX) as f32 + 0.5 * LABEL_PX;
            draw_fibre_arrow(svg, mx, y0);
        }
    }
    draw_colour_bar(svg, panel, l, (ox, oy));
}

/// `⟶ 0° fibres (x)`: an arrow along +x starting at (x, y), and its label.
fn draw_fibre_arrow(svg: &mut Svg, x: f32, y: f32) {
    let len = 28.0;
    svg.line((x, y), (x + len - 5.0, y), INK, 1.5);
    svg.polygon(
        &[
            (x + len, y),
            (x + len - 7.0, y - 3.5),
            (x + len - 7.0, y + 3.5),
        ],
        INK,
    );
    svg.text(
        x + len + 5.0,
        y + 0.35 * LABEL_PX,
        LABEL_PX,
        Anchor::Start,
        INK,
        "0° fibre direction (+x)",
    );
}

/// The colour bar: max at the top, min at the bottom, with three labelled ticks and the unit under it.
fn draw_colour_bar(svg: &mut Svg, panel: &MapPanel, l: &PanelLayout, (ox, oy): (f32, f32)) {
    let (bx, by, bw, bh) = l.bar;
    let (bx, by) = (ox + bx as f32, oy + by as f32);
    let mut strip = RgbImage::new(1, bh.max(1), BACKGROUND);
    let denominator = f64::from(bh.saturating_sub(1).max(1));
    for i in 0..bh {
        let t = 1.0 - f64::from(i) / denominator;
        let p = i as usize * 3;
        strip.pixels[p..p + 3].copy_from_slice(&panel.map.rgb(t));
    }
    svg.png_image(bx, by, bw as f32, bh as f32, &encode_png(&strip));
    svg.frame(bx, by, bw as f32, bh as f32, INK);
    let (lo, hi) = panel.range;
    let label_x = bx + bw as f32 + 1.0 + TICK as f32 + 3.0;
    for (fraction, value) in [(1.0, hi), (0.5, 0.5 * (lo + hi)), (0.0, lo)] {
        let y = by + ((1.0 - fraction) * f64::from(bh.saturating_sub(1))) as f32 + 0.5;
        let right = bx + bw as f32 + 1.0;
        svg.line((right, y), (right + TICK as f32, y), INK, 1.0);
        svg.text(
            label_x,
            y + 0.35 * LABEL_PX,
            LABEL_PX,
            Anchor::Start,
            INK,
            &format_tick(value),
        );
    }
    let unit_y = by + bh as f32 + GAP as f32 + baseline(LABEL_PX);
    svg.text(bx, unit_y, LABEL_PX, Anchor::Start, INK, &panel.unit_label);
}

/// A short tick label: up to three significant digits, trailing zeros dropped, scientific notation
/// outside 0.001..100000, and a typographic minus.
pub fn format_tick(value: f64) -> String {
    let magnitude = value.abs();
    let s = if magnitude < 1e-12 {
        "0".to_owned()
    } else if !value.is_finite() || !(1e-3..1e5).contains(&magnitude) {
        let s = format!("{value:.2e}");
        match s.split_once('e') {
            Some((mantissa, exp)) => format!("{}e{exp}", trim_zeros(mantissa)),
            None => s,
        }
    } else {
        let decimals = (2 - magnitude.log10().floor() as i32).max(0) as usize;
        trim_zeros(&format!("{value:.decimals$}")).to_owned()
    };
    s.replace('-', "−")
}

/// "0.500" → "0.5", "2.00" → "2", "10" → "10".
fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper plate's face: 81 × 81 cells of 0.5 mm centred on the origin.
    fn paper_face() -> Grid {
        let mut g = Grid::empty(81, 81, 0.5e-3, 0.5e-3);
        g.origin_x = -20e-3;
        g.origin_y = -20e-3;
        g
    }

    fn values(ticks: &[(f64, f64)]) -> Vec<f64> {
        ticks.iter().map(|(v, _)| *v).collect()
    }

    #[test]
    fn face_axes_tick_whole_millimetres_from_the_grid_origin() {
        let g = paper_face();
        let Axes::Xy { x, y } = Axes::plane(&g) else {
            panic!("plane axes")
        };
        assert_eq!((x.label.as_str(), y.label.as_str()), ("x (mm)", "y (mm)"));
        // Cell 0 is centred at −20 mm, so the axis starts at its edge, −20.25 mm.
        assert!((x.start + 20.25).abs() < 1e-12);
        // 4 px per 0.5 mm cell = 8 px/mm; ticks ≥ 48 px apart → the 1/2/5 step ≥ 6 mm is 10 mm.
        let ticks = x.ticks(81, 4);
        assert_eq!(values(&ticks), [-20.0, -10.0, 0.0, 10.0, 20.0]);
        // The 0 mm tick is at the centre of the middle cell (40.5 cells from the left edge).
        assert!((ticks[2].1 - 40.5).abs() < 1e-9);
        // At 8 px per cell (16 px/mm) the step is 5 mm.
        assert_eq!(x.ticks(81, 8).len(), 9);
    }

    #[test]
    fn ring_axis_ticks_degrees_over_a_full_turn() {
        let mut g = Grid::empty(232, 6, 1.08e-3, 0.5e-3);
        g.origin_y = 0.25e-3;
        let Axes::Xy { x, y } = Axes::ring(&g) else {
            panic!("ring axes")
        };
        // 232 bins at 4 px = 928 px for 360°: 2.58 px/°, so 30° (77 px) is the first step ≥ 48 px.
        assert_eq!(
            values(&x.ticks(232, 4)),
            (0..=12).map(|i| f64::from(i) * 30.0).collect::<Vec<_>>()
        );
        // Six 0.5 mm layers from the bottom face (z = 0) to 3 mm: at 12 px per layer (24 px/mm) the
        // step is 2 mm, at 24 px per layer 1 mm.
        assert_eq!(values(&y.ticks(6, 12)), [0.0, 2.0]);
        assert_eq!(values(&y.ticks(6, 24)), [0.0, 1.0, 2.0, 3.0]);
        assert_eq!(y.label, "z (mm)");
    }

    #[test]
    fn nice_steps_and_short_tick_labels() {
        assert_eq!(nice_step(6.0), 10.0);
        assert_eq!(nice_step(0.3), 0.5);
        assert_eq!(nice_step(2.0), 2.0);
        assert_eq!(nice_step(1.01), 2.0);
        assert_eq!(format_tick(0.0), "0");
        assert_eq!(format_tick(-1e-15), "0");
        assert_eq!(format_tick(0.5), "0.5");
        assert_eq!(format_tick(-20.0), "−20");
        assert_eq!(format_tick(0.125), "0.125");
        assert_eq!(format_tick(123.456), "123");
        assert_eq!(format_tick(2.5e-5), "2.5e−5");
    }

    #[test]
    fn layout_keeps_the_colour_bar_clear_of_the_map_and_its_labels() {
        let g = paper_face();
        let panel = MapPanel::damage("Top", &g);
        let l = layout(&panel, 4);
        assert_eq!(
            (l.map.cols, l.map.rows, l.map.cell_w, l.map.cell_h),
            (81, 81, 4, 4)
        );
        let map_right = l.map.x + 81 * 4;
        let half_label = (text_width("20", LABEL_PX) / 2.0).ceil() as u32;
        assert!(
            l.bar.0 >= map_right + GAP + half_label,
            "bar after the last x tick"
        );
        assert!(l.width > l.bar.0 + BAR_WIDTH);
        assert!(l.map.x > 0 && l.map.y > line_height(TITLE_PX));
        // A stretched panel has taller cells; without axes there are no tick labels.
        let stretched = layout(
            &MapPanel::damage("E", &g).stretched(3).with_axes(Axes::None),
            2,
        );
        assert_eq!((stretched.map.cell_w, stretched.map.cell_h), (2, 6));
        assert!(stretched.x_ticks.is_empty() && stretched.y_ticks.is_empty());
    }

    #[test]
    fn cell_image_puts_row_0_at_the_bottom_and_nan_in_the_background() {
        let mut g = Grid::empty(2, 2, 1e-3, 1e-3);
        g.values = vec![0.0, 1.0, f32::NAN, 0.5];
        let img = cell_image(&g, ColorMap::Damage, (0.0, 1.0));
        assert_eq!(img.pixel(0, 1), Some(ColorMap::Damage.rgb(0.0)));
        assert_eq!(img.pixel(1, 1), Some(ColorMap::Damage.rgb(1.0)));
        assert_eq!(img.pixel(0, 0), Some(BACKGROUND));
        assert_eq!(img.pixel(1, 0), Some(ColorMap::Damage.rgb(0.5)));
    }
}
