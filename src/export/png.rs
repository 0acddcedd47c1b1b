//! Heatmap images of [`Grid`]s: one panel per grid, side by side, each with a title, a colour bar with
//! min/mid/max labels and a scale bar, written as 8-bit RGB PNG.
//!
//! All text uses the embedded bitmap font, so the same grids always give the same bytes.

use std::io::{self, Write};
use std::path::Path;

use super::atomic::write_atomic_with;
use super::colormap::{normalize, ColorMap};
use super::font;
use crate::snapshot::Grid;

/// Colour of the image background, and of grid cells without a node (`NaN`).
pub const BACKGROUND: [u8; 3] = [255, 255, 255];
/// Colour of text, ticks and the scale bar.
pub(super) const INK: [u8; 3] = [32, 32, 32];
/// Thin frame marking the extent of the grid, so a round plate on white still shows its bounding box.
const MAP_FRAME: [u8; 3] = [200, 200, 200];

/// Image pixels per font pixel.
pub(super) const FONT_SCALE: u32 = 2;
/// Blank border around the whole image.
pub(super) const MARGIN: u32 = 12;
/// Horizontal space between panels.
const PANEL_GAP: u32 = 32;
/// Space between the parts of a panel (title, map, colour bar, footer).
const GAP: u32 = 10;
const BAR_WIDTH: u32 = 16;
const TICK_LENGTH: u32 = 3;
/// Space between a tick and its label.
const TICK_LABEL_GAP: u32 = 7;
/// The colour bar is at least this tall so its three labels never overlap, even for a thin grid.
const MIN_BAR_HEIGHT: u32 = 96;
/// The scale bar is the longest 1/2/5 × 10ⁿ length not exceeding this fraction of the grid's width.
const SCALE_BAR_FRACTION: f64 = 0.4;
const SCALE_BAR_THICKNESS: u32 = 2;

/// One panel of a heatmap image: a grid and how to colour and label it.
#[derive(Debug, Clone, Copy)]
pub struct HeatmapPng<'a> {
    /// Drawn above the map, e.g. "Top face damage".
    pub title: &'a str,
    /// The values; row 0 is drawn at the bottom, `NaN` cells in [`BACKGROUND`].
    pub grid: &'a Grid,
    /// Colour map for the values.
    pub map: ColorMap,
    /// Values mapped to the ends of the colour map (`(0.0, 1.0)` for damage); outside values are clamped.
    pub range: (f64, f64),
    /// Drawn under the colour bar, e.g. "damage" or "%"; may be empty.
    pub unit_label: &'a str,
}

/// An owned 8-bit RGB image: `pixels` holds `width * height` RGB triples, row by row from the top.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RgbImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 3` bytes: R, G, B of each pixel, left to right, top row first.
    pub pixels: Vec<u8>,
}

impl RgbImage {
    /// An image of the given size filled with `fill`.
    pub fn new(width: u32, height: u32, fill: [u8; 3]) -> Self {
        let n = width as usize * height as usize;
        RgbImage {
            width,
            height,
            pixels: fill.repeat(n),
        }
    }

    /// The colour at (x, y) from the top-left corner, `None` outside the image.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 3]> {
        let i = self.index(x, y)?;
        let p = self.pixels.get(i..i + 3)?;
        Some([p[0], p[1], p[2]])
    }

    /// Sets the colour at (x, y); pixels outside the image are ignored, so drawing clips.
    pub fn set_pixel(&mut self, x: u32, y: u32, rgb: [u8; 3]) {
        if let Some(i) = self.index(x, y) {
            if let Some(p) = self.pixels.get_mut(i..i + 3) {
                p.copy_from_slice(&rgb);
            }
        }
    }

    /// Copies `src` into this image with its top-left corner at (x, y), clipping at the edges.
    pub fn paste(&mut self, src: &RgbImage, x: u32, y: u32) {
        for sy in 0..src.height {
            let ty = y + sy;
            if ty >= self.height {
                break;
            }
            let w = src.width.min(self.width.saturating_sub(x));
            if w == 0 {
                break;
            }
            let (Some(s0), Some(t0)) = (src.index(0, sy), self.index(x, ty)) else {
                continue;
            };
            let n = w as usize * 3;
            self.pixels[t0..t0 + n].copy_from_slice(&src.pixels[s0..s0 + n]);
        }
    }

    fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.width && y < self.height)
            .then(|| (y as usize * self.width as usize + x as usize) * 3)
    }

    fn fill_rect(&mut self, r: Rect, rgb: [u8; 3]) {
        for y in r.y..r.bottom() {
            for x in r.x..r.right() {
                self.set_pixel(x, y, rgb);
            }
        }
    }

    /// A one-pixel border just outside `r`.
    fn outline(&mut self, r: Rect, rgb: [u8; 3]) {
        let outer = Rect {
            x: r.x.saturating_sub(1),
            y: r.y.saturating_sub(1),
            w: r.w + 2,
            h: r.h + 2,
        };
        self.fill_rect(Rect { h: 1, ..outer }, rgb);
        self.fill_rect(
            Rect {
                y: outer.bottom() - 1,
                h: 1,
                ..outer
            },
            rgb,
        );
        self.fill_rect(Rect { w: 1, ..outer }, rgb);
        self.fill_rect(
            Rect {
                x: outer.right() - 1,
                w: 1,
                ..outer
            },
            rgb,
        );
    }

    /// Draws `text` in the embedded font with its top-left corner at (x, y).
    pub(super) fn text(&mut self, x: u32, y: u32, text: &str, rgb: [u8; 3]) {
        font::for_each_lit_pixel(text, FONT_SCALE, |dx, dy| {
            let square = Rect {
                x: x + dx,
                y: y + dy,
                w: FONT_SCALE,
                h: FONT_SCALE,
            };
            self.fill_rect(square, rgb);
        });
    }

    /// Whether the size and the pixel buffer agree and the image is not empty (what PNG requires).
    fn check_valid(&self) -> io::Result<()> {
        let expected = u64::from(self.width) * u64::from(self.height) * 3;
        if self.width == 0 || self.height == 0 || self.pixels.len() as u64 != expected {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "invalid image: {}×{} with {} bytes of pixels",
                    self.width,
                    self.height,
                    self.pixels.len()
                ),
            ));
        }
        Ok(())
    }
}

/// An axis-aligned rectangle in image pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Rect {
    x: u32,
    y: u32,
    w: u32,
    h: u32,
}

impl Rect {
    fn right(self) -> u32 {
        self.x + self.w
    }

    fn bottom(self) -> u32 {
        self.y + self.h
    }
}

/// A label with its top-left corner, in panel coordinates.
#[derive(Debug, Clone, PartialEq)]
struct Label {
    x: u32,
    y: u32,
    text: String,
}

/// Where everything of one panel goes, relative to the panel's top-left corner.
#[derive(Debug, Clone, PartialEq)]
struct PanelLayout {
    width: u32,
    height: u32,
    /// The heatmap cells (the frame is drawn just outside).
    map: Rect,
    bar: Rect,
    /// Tick rows on the bar with their labels: max, mid, min.
    ticks: Vec<(u32, Label)>,
    unit: Label,
    /// The bar (length in pixels, drawn from `map.x`) and its label.
    scale_bar: Option<(Rect, Label)>,
}

/// Renders the panels side by side on a white background, `scale_px_per_cell` pixels per grid cell
/// (at least 1).
pub fn render_heatmaps(panels: &[HeatmapPng], scale_px_per_cell: u32) -> RgbImage {
    render_heatmaps_placed(panels, scale_px_per_cell).0
}

/// Where one panel's map cells were drawn in an image, so that callers (and tests) can find the pixel
/// of a grid cell without knowing the layout rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapPlacement {
    /// Left edge of the map's first column (pixels from the image's left edge).
    pub x: u32,
    /// Top edge of the map's top row (pixels from the image's top edge).
    pub y: u32,
    /// Pixels per grid cell along each axis.
    pub scale: u32,
    /// Grid cells per row.
    pub cols: u32,
    /// Grid rows.
    pub rows: u32,
}

impl MapPlacement {
    /// Top-left pixel of cell (col, row); row 0 is the grid's bottom row, drawn lowest.
    pub fn cell_pixel(&self, col: u32, row: u32) -> (u32, u32) {
        (
            self.x + col * self.scale,
            self.y + (self.rows.saturating_sub(1) - row) * self.scale,
        )
    }

    /// The same placement moved by (dx, dy) pixels, for images pasted into a larger one.
    pub fn offset(self, dx: u32, dy: u32) -> MapPlacement {
        MapPlacement {
            x: self.x + dx,
            y: self.y + dy,
            ..self
        }
    }
}

/// [`render_heatmaps`], also returning where each panel's map went (one entry per panel, in order).
pub fn render_heatmaps_placed(
    panels: &[HeatmapPng],
    scale_px_per_cell: u32,
) -> (RgbImage, Vec<MapPlacement>) {
    let scale = scale_px_per_cell.max(1);
    let layouts: Vec<PanelLayout> = panels.iter().map(|p| layout_panel(p, scale)).collect();
    let gaps = PANEL_GAP * (layouts.len().saturating_sub(1) as u32);
    let width = 2 * MARGIN + gaps + layouts.iter().map(|l| l.width).sum::<u32>();
    let height = 2 * MARGIN + layouts.iter().map(|l| l.height).max().unwrap_or(0);
    let mut img = RgbImage::new(width, height, BACKGROUND);
    let mut placements = Vec::with_capacity(panels.len());
    let mut x = MARGIN;
    for (panel, layout) in panels.iter().zip(&layouts) {
        draw_panel(&mut img, panel, layout, scale, (x, MARGIN));
        placements.push(MapPlacement {
            x: x + layout.map.x,
            y: MARGIN + layout.map.y,
            scale,
            cols: to_u32(panel.grid.width),
            rows: to_u32(panel.grid.height),
        });
        x += layout.width + PANEL_GAP;
    }
    (img, placements)
}

/// Encodes `img` as an 8-bit RGB PNG in memory.
///
/// # Panics
/// If `img` is empty or its pixel buffer does not match its size; [`encode_png_to`] reports that as an
/// error instead. Images from [`render_heatmaps`] are always valid.
pub fn encode_png(img: &RgbImage) -> Vec<u8> {
    let mut out = Vec::new();
    if let Err(e) = encode_png_to(&mut out, img) {
        panic!("encode_png: {e}");
    }
    out
}

/// Streams `img` as an 8-bit RGB PNG into `w`; fails with [`io::ErrorKind::InvalidInput`] for an empty
/// or inconsistent image.
pub fn encode_png_to<W: Write>(w: W, img: &RgbImage) -> io::Result<()> {
    img.check_valid()?;
    let mut encoder = png::Encoder::new(w, img.width, img.height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header().map_err(encoding_error)?;
    writer
        .write_image_data(&img.pixels)
        .map_err(encoding_error)?;
    writer.finish().map_err(encoding_error)
}

/// Writes `img` as a PNG file, atomically (see [`write_atomic_with`]).
pub fn write_png(path: &Path, img: &RgbImage) -> io::Result<()> {
    img.check_valid()?;
    write_atomic_with(path, |w| encode_png_to(w, img))
}

/// Keeps the kind of an underlying I/O error (e.g. disk full) instead of flattening it to `Other`.
fn encoding_error(e: png::EncodingError) -> io::Error {
    match e {
        png::EncodingError::IoError(e) => e,
        other => io::Error::new(io::ErrorKind::InvalidInput, other.to_string()),
    }
}

/// Saturating `usize` → `u32` for grid sizes.
fn to_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

fn layout_panel(panel: &HeatmapPng, scale: u32) -> PanelLayout {
    let line = font::line_height(FONT_SCALE);
    let cap = font::CAP_HEIGHT * FONT_SCALE;
    let grid = panel.grid;
    let map = Rect {
        x: 1,
        y: line + GAP + 1,
        w: to_u32(grid.width).saturating_mul(scale),
        h: to_u32(grid.height).saturating_mul(scale),
    };
    let bar = Rect {
        x: map.right() + 1 + GAP,
        y: map.y,
        w: BAR_WIDTH,
        h: map.h.max(MIN_BAR_HEIGHT),
    };
    let (lo, hi) = panel.range;
    let label_x = bar.right() + TICK_LENGTH + TICK_LABEL_GAP;
    let ticks: Vec<(u32, Label)> = [(1.0, hi), (0.5, 0.5 * (lo + hi)), (0.0, lo)]
        .into_iter()
        .map(|(fraction, value)| {
            let y = bar.y + ((1.0 - fraction) * f64::from(bar.h - 1)).round() as u32;
            let text = format_tick(value);
            (
                y,
                Label {
                    x: label_x,
                    y: y.saturating_sub(cap / 2),
                    text,
                },
            )
        })
        .collect();
    let footer_y = map.bottom().max(bar.bottom()) + 1 + GAP;
    let unit = Label {
        x: bar.x,
        y: footer_y,
        text: panel.unit_label.to_owned(),
    };
    let scale_bar = scale_bar(grid, scale).map(|(length, text)| {
        let rect = Rect {
            x: map.x,
            y: footer_y,
            w: length,
            h: cap,
        };
        let label = Label {
            x: rect.right() + GAP,
            y: footer_y,
            text,
        };
        (rect, label)
    });
    let right_edges = [
        font::text_width(panel.title, FONT_SCALE),
        map.right() + 1,
        bar.right() + TICK_LENGTH,
        label_right(&unit),
        scale_bar.as_ref().map_or(0, |(_, l)| label_right(l)),
    ];
    let tick_right = ticks.iter().map(|(_, l)| label_right(l));
    PanelLayout {
        width: right_edges.into_iter().chain(tick_right).max().unwrap_or(0),
        height: footer_y + line,
        map,
        bar,
        ticks,
        unit,
        scale_bar,
    }
}

fn label_right(label: &Label) -> u32 {
    label.x + font::text_width(&label.text, FONT_SCALE)
}

fn draw_panel(
    img: &mut RgbImage,
    panel: &HeatmapPng,
    layout: &PanelLayout,
    scale: u32,
    (x0, y0): (u32, u32),
) {
    let at = |r: Rect| Rect {
        x: r.x + x0,
        y: r.y + y0,
        ..r
    };
    img.text(x0, y0, panel.title, INK);
    draw_cells(img, panel, at(layout.map), scale);
    img.outline(at(layout.map), MAP_FRAME);
    draw_colour_bar(img, panel.map, at(layout.bar));
    for (y, label) in &layout.ticks {
        let tick = Rect {
            x: layout.bar.right(),
            y: *y,
            w: TICK_LENGTH,
            h: 1,
        };
        img.fill_rect(at(tick), INK);
        img.text(label.x + x0, label.y + y0, &label.text, INK);
    }
    let unit = &layout.unit;
    img.text(unit.x + x0, unit.y + y0, &unit.text, INK);
    if let Some((bar, label)) = &layout.scale_bar {
        draw_scale_bar(img, at(*bar));
        img.text(label.x + x0, label.y + y0, &label.text, INK);
    }
}

/// The colour of one cell value: [`BACKGROUND`] where there is no node.
fn cell_color(map: ColorMap, range: (f64, f64), value: f32) -> [u8; 3] {
    if value.is_nan() {
        BACKGROUND
    } else {
        map.rgb(normalize(f64::from(value), range))
    }
}

/// Fills `area` with the grid's cells, `scale` pixels square each, row 0 at the bottom.
fn draw_cells(img: &mut RgbImage, panel: &HeatmapPng, area: Rect, scale: u32) {
    let grid = panel.grid;
    for row in 0..grid.height {
        let y = area.y + (to_u32(grid.height - 1 - row)) * scale;
        for col in 0..grid.width {
            let value = grid
                .values
                .get(row * grid.width + col)
                .copied()
                .unwrap_or(f32::NAN);
            let cell = Rect {
                x: area.x + to_u32(col) * scale,
                y,
                w: scale,
                h: scale,
            };
            img.fill_rect(cell, cell_color(panel.map, panel.range, value));
        }
    }
}

/// The colour map from 1 at the top of `bar` to 0 at its bottom, framed in ink.
fn draw_colour_bar(img: &mut RgbImage, map: ColorMap, bar: Rect) {
    let denominator = f64::from(bar.h.saturating_sub(1).max(1));
    for i in 0..bar.h {
        let t = 1.0 - f64::from(i) / denominator;
        img.fill_rect(
            Rect {
                y: bar.y + i,
                h: 1,
                ..bar
            },
            map.rgb(t),
        );
    }
    img.outline(bar, INK);
}

/// A horizontal bar across the middle of `area` with end ticks the full height of `area`.
fn draw_scale_bar(img: &mut RgbImage, area: Rect) {
    let line = Rect {
        y: area.y + (area.h - SCALE_BAR_THICKNESS) / 2,
        h: SCALE_BAR_THICKNESS,
        ..area
    };
    img.fill_rect(line, INK);
    img.fill_rect(
        Rect {
            w: SCALE_BAR_THICKNESS,
            ..area
        },
        INK,
    );
    let end = area.right() - SCALE_BAR_THICKNESS;
    img.fill_rect(
        Rect {
            x: end,
            w: SCALE_BAR_THICKNESS,
            ..area
        },
        INK,
    );
}

/// Length in pixels and label of the scale bar, `None` when the cell width is unknown or the bar would
/// be too short to see.
fn scale_bar(grid: &Grid, scale: u32) -> Option<(u32, String)> {
    let cell = grid.cell_width_m;
    if !(cell.is_finite() && cell > 0.0) || grid.width == 0 {
        return None;
    }
    let (digit, exponent) = nice_length(SCALE_BAR_FRACTION * grid.width as f64 * cell);
    let metres = f64::from(digit) * 10f64.powi(exponent);
    let px = (metres / cell * f64::from(scale)).round();
    (px >= 4.0 && px < f64::from(u32::MAX)).then(|| (px as u32, length_label(digit, exponent)))
}

/// The largest `d × 10^k` with `d` in {1, 2, 5} not exceeding `max` (`max > 0`).
fn nice_length(max: f64) -> (u32, i32) {
    let k = max.log10().floor() as i32;
    let digit = [5, 2, 1]
        .into_iter()
        .find(|&d| f64::from(d) * 10f64.powi(k) <= max)
        .unwrap_or(1);
    (digit, k)
}

/// "5 mm", "20 mm", "100 µm", "1 m": `digit × 10^exponent` metres in the largest fitting SI unit.
fn length_label(digit: u32, exponent: i32) -> String {
    const UNITS: [(i32, &str); 4] = [(0, "m"), (-3, "mm"), (-6, "µm"), (-9, "nm")];
    UNITS
        .iter()
        .find(|(e, _)| exponent >= *e)
        .and_then(|&(e, unit)| {
            let n = 10u64
                .checked_pow(u32::try_from(exponent - e).ok()?)?
                .checked_mul(u64::from(digit))?;
            Some(format!("{n} {unit}"))
        })
        .unwrap_or_else(|| format!("{digit}e{exponent} m"))
}

/// A short tick label: up to three significant digits, trailing zeros dropped, scientific notation
/// outside 0.001..100000.
fn format_tick(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 {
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
    }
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

    /// A `size × size` grid: a disc of radius `size / 2` whose damage falls off from the centre, `NaN`
    /// outside, with cells of 0.5 mm.
    fn disc(size: usize) -> Grid {
        let mut g = Grid::empty(size, size, 0.5e-3, 0.5e-3);
        let c = (size as f64 - 1.0) / 2.0;
        let r = size as f64 / 2.0;
        for row in 0..size {
            for col in 0..size {
                let (dx, dy) = (col as f64 - c, row as f64 - c);
                let d = (dx * dx + dy * dy).sqrt() / r;
                if d <= 1.0 {
                    let crack = if (dx - 0.3 * dy).abs() < 1.0 {
                        0.4
                    } else {
                        0.0
                    };
                    let v = ((-8.0 * d * d).exp() + crack * (1.0 - d)).min(1.0);
                    g.values[row * size + col] = v as f32;
                }
            }
        }
        g
    }

    fn panel<'a>(title: &'a str, grid: &'a Grid) -> HeatmapPng<'a> {
        HeatmapPng {
            title,
            grid,
            map: ColorMap::Damage,
            range: (0.0, 1.0),
            unit_label: "damage",
        }
    }

    /// Top-left pixel of cell (col, row) of the first panel.
    fn cell_pixel(img: &RgbImage, grid: &Grid, scale: u32, col: u32, row: u32) -> [u8; 3] {
        let layout = layout_panel(&panel("t", grid), scale);
        let x = MARGIN + layout.map.x + col * scale;
        let y = MARGIN + layout.map.y + (grid.height as u32 - 1 - row) * scale;
        img.pixel(x, y).expect("inside the image")
    }

    #[test]
    fn image_size_follows_the_layout() {
        let grid = disc(20);
        let scale = 3;
        let img = render_heatmaps(&[panel("t", &grid)], scale);
        let layout = layout_panel(&panel("t", &grid), scale);
        assert_eq!(layout.map.w, 60);
        assert_eq!(layout.map.h, 60);
        assert_eq!(img.width, 2 * MARGIN + layout.width);
        assert_eq!(img.height, 2 * MARGIN + layout.height);
        assert_eq!(img.pixels.len(), (img.width * img.height * 3) as usize);

        let two = render_heatmaps(&[panel("t", &grid), panel("t", &grid)], scale);
        assert_eq!(two.width, img.width + layout.width + PANEL_GAP);
        assert_eq!(two.height, img.height);
    }

    #[test]
    fn layout_of_a_known_grid() {
        let grid = Grid::empty(10, 4, 1e-3, 1e-3);
        let layout = layout_panel(&panel("Top", &grid), 5);
        let line = 9 * FONT_SCALE;
        assert_eq!(
            layout.map,
            Rect {
                x: 1,
                y: line + GAP + 1,
                w: 50,
                h: 20
            }
        );
        assert_eq!(
            layout.bar.h, MIN_BAR_HEIGHT,
            "thin grids get a full-height colour bar"
        );
        // 10 mm wide → the longest nice length ≤ 4 mm is 2 mm = 2 cells = 10 px.
        let (bar, label) = layout.scale_bar.expect("scale bar");
        assert_eq!(bar.w, 10);
        assert_eq!(label.text, "2 mm");
        assert_eq!(
            layout
                .ticks
                .iter()
                .map(|(_, l)| l.text.as_str())
                .collect::<Vec<_>>(),
            ["1", "0.5", "0"]
        );
    }

    #[test]
    fn cell_pixels_have_the_colour_map_colour_and_row_0_is_at_the_bottom() {
        let mut grid = Grid::empty(4, 3, 1e-3, 1e-3);
        grid.values = vec![0.0; 12];
        grid.values[1] = 0.75; // (col 1, row 0)
        grid.values[2 * 4 + 3] = 0.25; // (col 3, row 2)
        let scale = 4;
        let img = render_heatmaps(&[panel("t", &grid)], scale);
        assert_eq!(
            cell_pixel(&img, &grid, scale, 1, 0),
            ColorMap::Damage.rgb(0.75)
        );
        assert_eq!(
            cell_pixel(&img, &grid, scale, 3, 2),
            ColorMap::Damage.rgb(0.25)
        );
        assert_eq!(
            cell_pixel(&img, &grid, scale, 0, 0),
            ColorMap::Damage.rgb(0.0)
        );
        // Row 0 is the lowest row of the map in the image.
        let layout = layout_panel(&panel("t", &grid), scale);
        let bottom_y = MARGIN + layout.map.bottom() - 1;
        let x = MARGIN + layout.map.x + scale + 1;
        assert_eq!(img.pixel(x, bottom_y), Some(ColorMap::Damage.rgb(0.75)));
    }

    #[test]
    fn nan_cells_have_the_background_colour() {
        let grid = disc(16);
        assert!(grid.values[0].is_nan(), "corner is outside the disc");
        let scale = 2;
        let img = render_heatmaps(&[panel("t", &grid)], scale);
        assert_eq!(cell_pixel(&img, &grid, scale, 0, 0), BACKGROUND);
        let centre = grid.get(8, 8).expect("inside");
        assert_eq!(
            cell_pixel(&img, &grid, scale, 8, 8),
            ColorMap::Damage.rgb(f64::from(centre))
        );
    }

    #[test]
    fn range_and_difference_map_are_applied() {
        let mut grid = Grid::empty(2, 1, 1e-3, 1e-3);
        grid.values = vec![-1.0, 0.5];
        let p = HeatmapPng {
            map: ColorMap::Difference,
            range: (-1.0, 1.0),
            ..panel("diff", &grid)
        };
        let img = render_heatmaps(&[p], 3);
        assert_eq!(
            cell_pixel(&img, &grid, 3, 0, 0),
            ColorMap::Difference.rgb(0.0)
        );
        assert_eq!(
            cell_pixel(&img, &grid, 3, 1, 0),
            ColorMap::Difference.rgb(0.75)
        );
    }

    #[test]
    fn colour_bar_runs_from_max_at_top_to_min_at_bottom() {
        let grid = disc(8);
        let img = render_heatmaps(&[panel("t", &grid)], 2);
        let layout = layout_panel(&panel("t", &grid), 2);
        let x = MARGIN + layout.bar.x + BAR_WIDTH / 2;
        assert_eq!(
            img.pixel(x, MARGIN + layout.bar.y),
            Some(ColorMap::Damage.rgb(1.0))
        );
        let bottom = MARGIN + layout.bar.bottom() - 1;
        assert_eq!(img.pixel(x, bottom), Some(ColorMap::Damage.rgb(0.0)));
    }

    #[test]
    fn title_is_drawn_in_ink() {
        let grid = disc(8);
        let img = render_heatmaps(&[panel("T", &grid)], 2);
        // The top bar of a 'T' spans its first font row.
        for x in 0..5 * FONT_SCALE {
            assert_eq!(img.pixel(MARGIN + x, MARGIN), Some(INK));
        }
    }

    #[test]
    fn png_round_trips_through_the_decoder() {
        let grid = disc(12);
        let img = render_heatmaps(&[panel("Round trip", &grid)], 2);
        let bytes = encode_png(&img);
        let decoder = png::Decoder::new(io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("png header");
        let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
        let info = reader.next_frame(&mut buf).expect("png frame");
        assert_eq!((info.width, info.height), (img.width, img.height));
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        assert_eq!(&buf[..info.buffer_size()], &img.pixels[..]);
    }

    #[test]
    fn rendering_is_deterministic() {
        let grid = disc(10);
        let a = encode_png(&render_heatmaps(&[panel("t", &grid)], 2));
        let b = encode_png(&render_heatmaps(&[panel("t", &grid)], 2));
        assert_eq!(a, b);
    }

    #[test]
    fn write_png_writes_a_decodable_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("map.png");
        let img = render_heatmaps(&[panel("t", &disc(6))], 1);
        write_png(&path, &img).expect("write png");
        let bytes = std::fs::read(&path).expect("read back");
        assert_eq!(bytes, encode_png(&img));
    }

    #[test]
    fn invalid_images_are_rejected() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("bad.png");
        let empty = RgbImage::new(0, 5, BACKGROUND);
        assert_eq!(
            write_png(&path, &empty).expect_err("empty").kind(),
            io::ErrorKind::InvalidInput
        );
        let short = RgbImage {
            pixels: vec![0; 5],
            ..RgbImage::new(2, 2, BACKGROUND)
        };
        assert!(encode_png_to(Vec::new(), &short).is_err());
        assert!(!path.exists());
    }

    #[test]
    fn empty_panel_list_gives_a_blank_image() {
        let img = render_heatmaps(&[], 4);
        assert_eq!((img.width, img.height), (2 * MARGIN, 2 * MARGIN));
        assert!(img.pixels.chunks(3).all(|p| p == BACKGROUND));
        assert!(!encode_png(&img).is_empty());
    }

    #[test]
    fn scale_bar_lengths_are_nice() {
        assert_eq!(nice_length(0.0122), (1, -2));
        assert_eq!(nice_length(0.004), (2, -3));
        assert_eq!(nice_length(0.0051), (5, -3));
        assert_eq!(length_label(5, -3), "5 mm");
        assert_eq!(length_label(2, -2), "20 mm");
        assert_eq!(length_label(1, -4), "100 µm");
        assert_eq!(length_label(1, 0), "1 m");
        assert_eq!(length_label(5, -12), "5e-12 m");
        let mut g = Grid::empty(10, 10, f64::NAN, 1e-3);
        assert_eq!(scale_bar(&g, 4), None);
        g.cell_width_m = 1e-3;
        assert_eq!(scale_bar(&g, 4), Some((8, "2 mm".to_owned())));
    }

    #[test]
    fn tick_labels_are_short() {
        assert_eq!(format_tick(0.0), "0");
        assert_eq!(format_tick(-0.0), "0");
        assert_eq!(format_tick(1.0), "1");
        assert_eq!(format_tick(0.5), "0.5");
        assert_eq!(format_tick(-1.0), "-1");
        assert_eq!(format_tick(0.125), "0.125");
        assert_eq!(format_tick(0.0034), "0.0034");
        assert_eq!(format_tick(123.456), "123");
        assert_eq!(format_tick(2.5e-5), "2.5e-5");
        assert_eq!(format_tick(1.0e6), "1e6");
    }

    /// Renders a sample image; set `PDIMPACT_SAMPLE_PNG=/path/out.png` to keep it for a visual check.
    #[test]
    fn sample_image() {
        let top = disc(61);
        let mut bottom = disc(61);
        for v in bottom.values.iter_mut().filter(|v| v.is_finite()) {
            *v = (*v * 0.6).powf(1.5);
        }
        let mut diff = top.clone();
        for (d, b) in diff.values.iter_mut().zip(&bottom.values) {
            *d -= b;
        }
        let mut edge = Grid::empty(180, 8, 1.05e-3, 0.5e-3);
        for (i, v) in edge.values.iter_mut().enumerate() {
            let (col, row) = (i % 180, i / 180);
            *v = (0.5 + 0.5 * (col as f32 * 0.1).sin()) * (row as f32 / 7.0);
        }
        let panels = [
            panel("Top face damage", &top),
            panel("Bottom face", &bottom),
            HeatmapPng {
                map: ColorMap::Difference,
                range: (-1.0, 1.0),
                unit_label: "top - bottom",
                ..panel("Difference (%)", &diff)
            },
        ];
        let img = render_heatmaps(&panels, 4);
        let edge_img = render_heatmaps(&[panel("Edge slice, 0-360° mm²", &edge)], 2);
        let glyphs = Grid::empty(1, 1, 1e-3, 1e-3);
        let glyph_img = render_heatmaps(
            &[panel(
                "ABCDEFGHIJKLMNOPQRSTUVWXYZ abcdefghijklmnopqrstuvwxyz 0123456789 .,:;-+/()[]%²µ°φ=?!",
                &glyphs,
            )],
            1,
        );
        assert!(img.width > 3 * 61 * 4);
        if let Some(path) = std::env::var_os("PDIMPACT_SAMPLE_PNG") {
            let path = std::path::PathBuf::from(path);
            write_png(&path, &img).expect("write sample");
            write_png(&path.with_extension("edge.png"), &edge_img).expect("write edge sample");
            write_png(&path.with_extension("font.png"), &glyph_img).expect("write font sample");
        }
    }
}
