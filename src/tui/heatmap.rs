//! A half-block heat map of a [`Grid`] and a matching colour bar.
//!
//! Each terminal cell shows two vertically stacked "pixels" (`'▀'` with the upper pixel as foreground and
//! the lower as background). A terminal cell is about twice as tall as it is wide, so these pixels are
//! about square and the grid can be drawn at its physical aspect ratio: a round plate stays round.
//!
//! Geometry is shared by drawing and hit-testing through [`Placement`]: pixel `p` of an image `n_px`
//! pixels wide covers grid columns `floor(p·n/n_px) .. ceil((p+1)·n/n_px)`, every cell it touches. When
//! the grid is larger than the image the pixel shows the maximum of those cells (max-pooling; for a
//! diverging map the value farthest from zero), so a one-cell crack stays visible. The rule is
//! mirror-symmetric, so symmetric fields are drawn symmetric.

use std::ops::Range;

use ratatui::buffer::{Buffer, Cell};
use ratatui::layout::{Direction, Position, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::widgets::Widget;

use super::theme::{color_for, highlight_rgb, quantize, ColorDepth, ColorMap, Glyphs};
use crate::snapshot::Grid;

/// Glyph for a pixel pair whose upper half is drawn in the foreground colour.
const UPPER_HALF: &str = "▀";
/// Glyph for a pixel pair whose lower half only is drawn.
const LOWER_HALF: &str = "▄";
/// Monochrome glyphs from empty to full, for [`ColorDepth::NoColor`].
const SHADES: [&str; 5] = [" ", "░", "▒", "▓", "█"];

/// The shade glyph for a normalised value: `' '` for exactly 0 (and NaN), then `'░'`, `'▒'`, `'▓'`, `'█'`
/// for each further quarter, so any damage at all is visible without colour.
pub fn shade(t: f32) -> &'static str {
    if t.is_nan() {
        return SHADES[0];
    }
    let level = (t.clamp(0.0, 1.0) * 4.0).ceil() as usize;
    SHADES[level.min(4)]
}

/// [`SHADES`] in characters every terminal has.
const ASCII_SHADES: [&str; 5] = [" ", ".", ":", "*", "#"];
/// Without colour, a diverging map's sign is in the glyph: (up to half the range, beyond) for
/// negative and for positive values.
const NEGATIVE: [&str; 2] = ["-", "="];
const POSITIVE: [&str; 2] = ["+", "#"];

/// The glyph for a normalised value without colour: a shade for sequential maps ([`shade`], or
/// `' '`, `.`, `:`, `*`, `#` in ASCII), a signed glyph for diverging ones: `' '` at zero, `-` / `=`
/// below it, `+` / `#` above it (the second when the value is beyond half the range), in both glyph
/// sets, so −0.5 and +0.5 differ.
pub fn mono_glyph(map: ColorMap, glyphs: Glyphs, t: f32) -> &'static str {
    if t.is_nan() {
        return " ";
    }
    if map.is_diverging() {
        let d = 2.0 * t.clamp(0.0, 1.0) - 1.0;
        let level = (d.abs() * 2.0).ceil() as usize;
        return match level {
            0 => " ",
            l if d < 0.0 => NEGATIVE[l.min(2) - 1],
            l => POSITIVE[l.min(2) - 1],
        };
    }
    match glyphs {
        Glyphs::Unicode => shade(t),
        Glyphs::Ascii => {
            let level = (t.clamp(0.0, 1.0) * 4.0).ceil() as usize;
            ASCII_SHADES[level.min(4)]
        }
    }
}

/// How dark a shade a normalised value gets without colour: the value itself for sequential maps,
/// the distance from the middle (zero) for diverging ones, so both signs show.
fn shade_strength(map: ColorMap, t: f32) -> f32 {
    if map.is_diverging() {
        (2.0 * t - 1.0).abs()
    } else {
        t
    }
}

/// A widget drawing a [`Grid`] as a heat map at its physical aspect ratio, centred in its area.
///
/// Cells without a node (`NaN`) leave the background untouched. Build it per frame (it borrows the
/// grid) and render it by value or by reference.
#[derive(Debug, Clone, Copy)]
pub struct Heatmap<'a> {
    grid: &'a Grid,
    range: (f32, f32),
    map: ColorMap,
    depth: ColorDepth,
    glyphs: Glyphs,
    highlight: Option<(usize, usize)>,
    highlight_color: Option<Color>,
    y_stretch: u16,
}

impl<'a> Heatmap<'a> {
    /// A heat map of `grid` with the defaults: range 0..1, [`ColorMap::Damage`], true colour, no
    /// highlight, no vertical stretch.
    pub fn new(grid: &'a Grid) -> Self {
        Heatmap {
            grid,
            range: (0.0, 1.0),
            map: ColorMap::default(),
            depth: ColorDepth::TrueColor,
            glyphs: Glyphs::Unicode,
            highlight: None,
            highlight_color: None,
            y_stretch: 1,
        }
    }

    /// The values drawn at the two ends of the colour map; values outside are clamped.
    pub fn range(mut self, min: f32, max: f32) -> Self {
        self.range = (min, max);
        self
    }

    /// The colour map. A diverging map pools by largest deviation from the middle of the range
    /// instead of by maximum, so negative extremes survive downsampling too.
    pub fn color_map(mut self, map: ColorMap) -> Self {
        self.map = map;
        self
    }

    /// The colour depth to quantise to; [`ColorDepth::NoColor`] draws shade glyphs.
    pub fn depth(mut self, depth: ColorDepth) -> Self {
        self.depth = depth;
        self
    }

    /// The characters to draw with: with [`Glyphs::Ascii`] a cell is a space in the colour of its
    /// more salient pixel (no half blocks), without colour an ASCII shade or sign ([`mono_glyph`]).
    pub fn glyphs(mut self, glyphs: Glyphs) -> Self {
        self.glyphs = glyphs;
        self
    }

    /// Marks one grid cell `(col, row)` (row 0 at the bottom), e.g. the one under the mouse: its pixels
    /// are drawn in the highlight colour (reversed without colour).
    pub fn highlight(mut self, cell: Option<(usize, usize)>) -> Self {
        self.highlight = cell;
        self
    }

    /// Overrides the highlight colour (default: the colour map's [`highlight_rgb`]).
    pub fn highlight_color(mut self, color: Color) -> Self {
        self.highlight_color = Some(color);
        self
    }

    /// Stretches the vertical axis by an integer factor (at least 1), so that thin grids such as the
    /// edge slice (232 bins × 6 layers) show each layer as a visible row; see [`y_stretch_for`].
    pub fn y_stretch(mut self, factor: u16) -> Self {
        self.y_stretch = factor.max(1);
        self
    }

    /// Where the image lands in `area`; `None` when the grid or the area is empty.
    pub fn placement(&self, area: Rect) -> Option<Placement> {
        Placement::fit(self.grid, self.y_stretch, area)
    }

    /// The grid cell `(col, row)` (row 0 at the bottom) under the centre of the visible part of terminal
    /// cell (`column`, `row`), or `None` outside the image; for mouse hover. The cell may hold `NaN`.
    pub fn cell_at(&self, area: Rect, column: u16, row: u16) -> Option<(usize, usize)> {
        if !area.contains(Position::new(column, row)) {
            return None;
        }
        self.placement(area)?.cell_at(column, row)
    }

    /// The terminal cell showing the centre of grid cell `(col, row)`, or `None` outside the grid; for
    /// placing a tooltip or a keyboard cursor.
    pub fn position_of(&self, area: Rect, col: usize, row: usize) -> Option<Position> {
        self.placement(area)?.position_of(col, row)
    }

    /// `value` mapped to 0..1 by the range (clamped; a degenerate range gives 0 or 1).
    fn normalise(&self, value: f32) -> f32 {
        let (lo, hi) = self.range;
        if hi > lo {
            ((value - lo) / (hi - lo)).clamp(0.0, 1.0)
        } else if value > lo {
            1.0
        } else {
            0.0
        }
    }

    /// How strongly a value stands out: its own value for sequential maps, its distance from the middle
    /// of the range for diverging ones. Pooling keeps the value that stands out most.
    fn salience(&self, value: f32) -> f32 {
        if self.map.is_diverging() {
            (value - 0.5 * (self.range.0 + self.range.1)).abs()
        } else {
            value
        }
    }

    /// The pooled value over grid columns `cols` and rows-from-the-top `rows`; NaN if no cell has a node.
    fn pool(&self, cols: &Range<usize>, rows: &Range<usize>) -> f32 {
        let grid = self.grid;
        rows.clone()
            .flat_map(|r| {
                let base = (grid.height - 1 - r) * grid.width;
                grid.values
                    .get(base + cols.start..base + cols.end)
                    .unwrap_or_default()
                    .iter()
                    .copied()
            })
            .filter(|v| v.is_finite())
            .fold(f32::NAN, |best, v| {
                if best.is_nan() || self.salience(v) > self.salience(best) {
                    v
                } else {
                    best
                }
            })
    }

    /// The colour a highlighted pixel is drawn with.
    fn highlight_fill(&self) -> Color {
        self.highlight_color
            .unwrap_or_else(|| quantize(self.depth, highlight_rgb(self.map)))
    }

    /// The colour of one pixel, `None` to leave the background.
    fn pixel_color(&self, pixel: Pixel) -> Option<Color> {
        if pixel.highlighted {
            Some(self.highlight_fill())
        } else {
            pixel
                .value
                .map(|v| color_for(self.depth, self.normalise(v), self.map))
        }
    }

    /// Of a cell's two pixels, the one that stands out more (the highlight first, then by salience).
    fn salient(&self, upper: Pixel, lower: Pixel) -> Pixel {
        let score = |p: Pixel| {
            if p.highlighted {
                f32::INFINITY
            } else {
                p.value.map_or(f32::NEG_INFINITY, |v| self.salience(v))
            }
        };
        if score(lower) > score(upper) {
            lower
        } else {
            upper
        }
    }

    /// Draws one terminal cell from its two pixels with half blocks, or as a coloured space of the
    /// more salient pixel with ASCII glyphs.
    fn draw_color_cell(&self, cell: &mut Cell, upper: Pixel, lower: Pixel) {
        if self.glyphs == Glyphs::Ascii {
            if let Some(bg) = self.pixel_color(self.salient(upper, lower)) {
                cell.set_symbol(" ").set_bg(bg);
            }
            return;
        }
        match (self.pixel_color(upper), self.pixel_color(lower)) {
            (Some(fg), Some(bg)) => {
                cell.set_symbol(UPPER_HALF).set_fg(fg).set_bg(bg);
            }
            (Some(fg), None) => {
                cell.set_symbol(UPPER_HALF).set_fg(fg);
            }
            (None, Some(fg)) => {
                cell.set_symbol(LOWER_HALF).set_fg(fg);
            }
            (None, None) => {}
        }
    }

    /// Draws one terminal cell as the glyph ([`mono_glyph`]) of the more salient of its two pixels.
    fn draw_shade_cell(&self, cell: &mut Cell, upper: Pixel, lower: Pixel) {
        let strength = |p: Pixel| p.value.map(|v| shade_strength(self.map, self.normalise(v)));
        let t = match (strength(upper), strength(lower)) {
            (Some(a), Some(b)) if b > a => lower.value,
            (Some(_), _) => upper.value,
            (None, _) => lower.value,
        }
        .map(|v| self.normalise(v));
        let highlighted = upper.highlighted || lower.highlighted;
        if t.is_none() && !highlighted {
            return;
        }
        let zero = if self.map.is_diverging() { 0.5 } else { 0.0 };
        cell.set_symbol(mono_glyph(self.map, self.glyphs, t.unwrap_or(zero)));
        if highlighted {
            cell.modifier.insert(Modifier::REVERSED);
        }
    }
}

/// What one pixel shows: a pooled value (`None` for no node) and whether it covers the highlight.
#[derive(Debug, Clone, Copy, Default)]
struct Pixel {
    value: Option<f32>,
    highlighted: bool,
}

impl Widget for &Heatmap<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let area = area.intersection(buf.area);
        let Some(placement) = self.placement(area) else {
            return;
        };
        let cols: Vec<Range<usize>> = (0..u32::from(placement.width_px))
            .map(|p| span(p, u32::from(placement.width_px), placement.grid_width))
            .collect();
        let rows: Vec<Range<usize>> = (0..placement.height_px)
            .map(|p| span(p, placement.height_px, placement.grid_height))
            .collect();
        let highlight = self
            .highlight
            .filter(|&(c, r)| c < placement.grid_width && r < placement.grid_height)
            .map(|(c, r)| (c, placement.grid_height - 1 - r));
        let pixel = |px: usize, py: Option<usize>| {
            let Some(py) = py else {
                return Pixel::default();
            };
            let value = self.pool(&cols[px], &rows[py]);
            Pixel {
                value: value.is_finite().then_some(value),
                highlighted: highlight
                    .is_some_and(|(c, r)| cols[px].contains(&c) && rows[py].contains(&r)),
            }
        };
        for position in placement.cells().positions() {
            let px = usize::from(position.x - placement.left);
            let [upper, lower] = placement.pixel_rows(position.y).map(|py| pixel(px, py));
            let Some(cell) = buf.cell_mut(position) else {
                continue;
            };
            if self.depth == ColorDepth::NoColor {
                self.draw_shade_cell(cell, upper, lower);
            } else {
                self.draw_color_cell(cell, upper, lower);
            }
        }
    }
}

impl Widget for Heatmap<'_> {
    fn render(self, area: Rect, buf: &mut Buffer) {
        (&self).render(area, buf);
    }
}

/// The grid cells `floor(p·n/n_px) .. ceil((p+1)·n/n_px)` that pixel `p` of `n_px` touches.
fn span(p: u32, n_px: u32, n: usize) -> Range<usize> {
    let (p, n_px, n64) = (u64::from(p), u64::from(n_px), n as u64);
    let start = p * n64 / n_px;
    let end = ((p + 1) * n64).div_ceil(n_px);
    start as usize..(end as usize).min(n)
}

/// Where a grid's image lies in a terminal area, in half-block pixels: one pixel per terminal column,
/// two per terminal row, counted from the buffer's origin.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Placement {
    /// Terminal column of the image's left edge.
    pub left: u16,
    /// Pixel row of the image's top edge (terminal row × 2, plus 1 if it starts in a lower half).
    pub top_px: u32,
    /// Image width in pixels (= terminal columns).
    pub width_px: u16,
    /// Image height in pixels (= half terminal rows).
    pub height_px: u32,
    /// Columns of the grid drawn.
    pub grid_width: usize,
    /// Rows of the grid drawn.
    pub grid_height: usize,
}

impl Placement {
    /// The largest image with the grid's physical aspect ratio (height × `y_stretch`) that fits `area`,
    /// centred in it. Non-positive or non-finite cell sizes count as 1.
    pub fn fit(grid: &Grid, y_stretch: u16, area: Rect) -> Option<Placement> {
        if grid.width == 0 || grid.height == 0 || area.is_empty() {
            return None;
        }
        let size = |s: f64| if s.is_finite() && s > 0.0 { s } else { 1.0 };
        let phys_w = grid.width as f64 * size(grid.cell_width_m);
        let phys_h = grid.height as f64 * size(grid.cell_height_m) * f64::from(y_stretch.max(1));
        let (avail_w, avail_h) = (f64::from(area.width), 2.0 * f64::from(area.height));
        let scale = (avail_w / phys_w).min(avail_h / phys_h);
        let width_px = (phys_w * scale).round().clamp(1.0, avail_w) as u16;
        let height_px = (phys_h * scale).round().clamp(1.0, avail_h) as u32;
        Some(Placement {
            left: area.x + (area.width - width_px) / 2,
            top_px: 2 * u32::from(area.y) + (2 * u32::from(area.height) - height_px) / 2,
            width_px,
            height_px,
            grid_width: grid.width,
            grid_height: grid.height,
        })
    }

    /// The terminal cells the image touches (what a frame or a colour bar should be placed around).
    pub fn cells(&self) -> Rect {
        let top = self.top_px / 2;
        let bottom = (self.top_px + self.height_px).div_ceil(2);
        Rect::new(self.left, top as u16, self.width_px, (bottom - top) as u16)
    }

    /// The image pixel rows (relative to the image top) shown in the upper and lower half of terminal
    /// row `row`, `None` for a half outside the image.
    fn pixel_rows(&self, row: u16) -> [Option<usize>; 2] {
        let inside = |abs: u32| {
            (self.top_px..self.top_px + self.height_px)
                .contains(&abs)
                .then(|| (abs - self.top_px) as usize)
        };
        let upper = 2 * u32::from(row);
        [inside(upper), inside(upper + 1)]
    }

    /// See [`Heatmap::cell_at`] (without the area check).
    pub fn cell_at(&self, column: u16, row: u16) -> Option<(usize, usize)> {
        let px = u64::from(column.checked_sub(self.left)?);
        if px >= u64::from(self.width_px) {
            return None;
        }
        let visible = self.pixel_rows(row);
        let (first, last) = match visible {
            [Some(a), Some(b)] => (a, b),
            [Some(a), None] | [None, Some(a)] => (a, a),
            [None, None] => return None,
        };
        // Centres in half-pixel units, so that the arithmetic stays exact.
        let x2 = 2 * px + 1;
        let y2 = (first + last + 1) as u64;
        let col = x2 * self.grid_width as u64 / (2 * u64::from(self.width_px));
        let row_from_top = y2 * self.grid_height as u64 / (2 * u64::from(self.height_px));
        Some((col as usize, self.grid_height - 1 - row_from_top as usize))
    }

    /// See [`Heatmap::position_of`].
    pub fn position_of(&self, col: usize, row: usize) -> Option<Position> {
        if col >= self.grid_width || row >= self.grid_height {
            return None;
        }
        let row_from_top = (self.grid_height - 1 - row) as u64;
        let px = (2 * col as u64 + 1) * u64::from(self.width_px) / (2 * self.grid_width as u64);
        let py = (2 * row_from_top + 1) * u64::from(self.height_px) / (2 * self.grid_height as u64);
        let x = self.left + px as u16;
        let y = (u64::from(self.top_px) + py) / 2;
        Some(Position::new(x, y as u16))
    }
}

/// The smallest vertical stretch (see [`Heatmap::y_stretch`]) that gives every grid row at least
/// `px_per_row` pixels in `area` (2 = one terminal row per grid row), or the largest useful one when the
/// area's height is the limit.
pub fn y_stretch_for(grid: &Grid, area: Rect, px_per_row: u32) -> u16 {
    const MAX_STRETCH: u16 = 256;
    let wanted = u64::from(px_per_row) * grid.height as u64;
    for k in 1..MAX_STRETCH {
        let Some(p) = Placement::fit(grid, k, area) else {
            return 1;
        };
        if u64::from(p.height_px) >= wanted || p.height_px == 2 * u32::from(area.height) {
            return k;
        }
    }
    MAX_STRETCH
}

/// A colour bar with min/max labels (and the midpoint for diverging maps), matching a [`Heatmap`].
///
/// Vertical: a two-column bar, maximum at the top, labels to its right. Horizontal: a one-row bar,
/// minimum at the left, labels on the row below.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColorBar {
    map: ColorMap,
    depth: ColorDepth,
    glyphs: Glyphs,
    range: (f32, f32),
    direction: Direction,
    precision: usize,
    label_style: Style,
}

/// Columns taken by a vertical bar.
const BAR_COLUMNS: u16 = 2;
/// Blank columns between a vertical bar and its labels.
const LABEL_GAP: u16 = 1;

impl ColorBar {
    /// A vertical bar for `map` at `depth`, over the map's default range, labels with one decimal.
    pub fn new(map: ColorMap, depth: ColorDepth) -> Self {
        let (lo, hi) = map.default_range();
        ColorBar {
            map,
            depth,
            glyphs: Glyphs::Unicode,
            range: (lo as f32, hi as f32),
            direction: Direction::Vertical,
            precision: 1,
            label_style: Style::new(),
        }
    }

    /// The values at the two ends (use the heat map's range).
    pub fn range(mut self, min: f32, max: f32) -> Self {
        self.range = (min, max);
        self
    }

    /// The characters to draw with (see [`Heatmap::glyphs`]).
    pub fn glyphs(mut self, glyphs: Glyphs) -> Self {
        self.glyphs = glyphs;
        self
    }

    /// Vertical (default) or horizontal.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }

    /// Decimals in the labels.
    pub fn precision(mut self, decimals: usize) -> Self {
        self.precision = decimals;
        self
    }

    /// Style of the labels (e.g. the theme's `dim`).
    pub fn label_style(mut self, style: Style) -> Self {
        self.label_style = style;
        self
    }

    /// Columns a vertical bar needs including its labels, for layout constraints.
    pub fn width(&self) -> u16 {
        let widest = self
            .labels()
            .iter()
            .map(|(_, s)| s.len())
            .max()
            .unwrap_or(0);
        BAR_COLUMNS + LABEL_GAP + widest as u16
    }

    /// The labels with their position along the bar (0 = minimum end, 1 = maximum end), the ends first
    /// so that they win when labels collide.
    fn labels(&self) -> Vec<(f32, String)> {
        let label = |v: f32| format!("{v:.*}", self.precision);
        let (lo, hi) = self.range;
        let mut labels = vec![(0.0, label(lo)), (1.0, label(hi))];
        if self.map.is_diverging() {
            labels.push((0.5, label(0.5 * (lo + hi))));
        }
        labels
    }

    /// Paints one bar cell: the colour (or shade) at `t_upper` over `t_lower`.
    fn paint(&self, cell: &mut Cell, t_upper: f32, t_lower: f32) {
        if self.depth == ColorDepth::NoColor {
            let t = 0.5 * (t_upper + t_lower);
            cell.set_symbol(mono_glyph(self.map, self.glyphs, t));
        } else if self.glyphs == Glyphs::Ascii {
            let t = 0.5 * (t_upper + t_lower);
            cell.set_symbol(" ")
                .set_bg(color_for(self.depth, t, self.map));
        } else {
            cell.set_symbol(UPPER_HALF)
                .set_fg(color_for(self.depth, t_upper, self.map))
                .set_bg(color_for(self.depth, t_lower, self.map));
        }
    }

    /// Draws the vertical layout.
    fn render_vertical(&self, area: Rect, buf: &mut Buffer) {
        let pixels = 2.0 * f32::from(area.height) - 1.0;
        for dy in 0..area.height {
            let t_at = |p: f32| 1.0 - p / pixels;
            let (upper, lower) = (t_at(2.0 * f32::from(dy)), t_at(2.0 * f32::from(dy) + 1.0));
            for dx in 0..BAR_COLUMNS.min(area.width) {
                if let Some(cell) = buf.cell_mut((area.x + dx, area.y + dy)) {
                    self.paint(cell, upper, lower);
                }
            }
        }
        let label_x = area.x + BAR_COLUMNS + LABEL_GAP;
        if label_x >= area.right() {
            return;
        }
        let last = f32::from(area.height - 1);
        let mut used_rows: Vec<u16> = Vec::new();
        for (t, text) in self.labels() {
            let y = area.y + ((1.0 - t) * last).round() as u16;
            if used_rows.contains(&y) {
                continue;
            }
            used_rows.push(y);
            let room = usize::from(area.right() - label_x);
            buf.set_stringn(label_x, y, text, room, self.label_style);
        }
    }

    /// Draws the horizontal layout.
    fn render_horizontal(&self, area: Rect, buf: &mut Buffer) {
        let last = f32::from(area.width.saturating_sub(1)).max(1.0);
        for dx in 0..area.width {
            let t = f32::from(dx) / last;
            if let Some(cell) = buf.cell_mut((area.x + dx, area.y)) {
                self.paint(cell, t, t);
            }
        }
        if area.height < 2 {
            return;
        }
        let y = area.y + 1;
        let mut used: Vec<Range<u16>> = Vec::new();
        for (t, text) in self.labels() {
            let len = text.len() as u16;
            // Left-aligned at the minimum, right-aligned at the maximum, centred in between.
            let anchor = f32::from(area.x) + t * f32::from(area.width);
            let x = (anchor - f32::from(len) * t).round().max(f32::from(area.x)) as u16;
            let with_gap = x.saturating_sub(1)..x + len + 1;
            if used
                .iter()
                .any(|r| r.start < with_gap.end && with_gap.start < r.end)
            {
                continue;
            }
            used.push(x..x + len);
            let room = usize::from(area.right().saturating_sub(x));
            buf.set_stringn(x, y, text, room, self.label_style);
        }
    }
}

impl Widget for &ColorBar {
    fn render(self, area: Rect, buf: &mut Buffer) {
        let area = area.intersection(buf.area);
        if area.is_empty() {
            return;
        }
        match self.direction {
            Direction::Vertical => self.render_vertical(area, buf),
            Direction::Horizontal => self.render_horizontal(area, buf),
        }
    }
}

impl Widget for ColorBar {
    fn render(self, area: Rect, buf: &mut Buffer) {
        (&self).render(area, buf);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An `n × n` disc of radius `n/2 − 0.5` cells (NaN outside), damage rising to 1 at the centre.
    fn disc(n: usize) -> Grid {
        let mut grid = Grid::empty(n, n, 1e-3, 1e-3);
        let c = (n as f64 - 1.0) / 2.0;
        let radius = c;
        for row in 0..n {
            for col in 0..n {
                let r = ((col as f64 - c).powi(2) + (row as f64 - c).powi(2)).sqrt();
                if r <= radius + 1e-9 {
                    grid.values[row * n + col] = (1.0 - r / radius) as f32;
                }
            }
        }
        grid
    }

    fn render(widget: impl Widget, width: u16, height: u16) -> Buffer {
        let mut buf = Buffer::empty(Rect::new(0, 0, width, height));
        widget.render(buf.area, &mut buf);
        buf
    }

    /// Pixels drawn in terminal cell (x, y): (upper, lower).
    fn drawn_halves(buf: &Buffer, x: u16, y: u16) -> (bool, bool) {
        match buf[(x, y)].symbol() {
            UPPER_HALF => (true, buf[(x, y)].bg != Color::Reset),
            LOWER_HALF => (false, true),
            " " => (false, false),
            other => panic!("unexpected symbol {other:?}"),
        }
    }

    #[test]
    fn round_plate_stays_round() {
        let grid = disc(81);
        let buf = render(Heatmap::new(&grid), 60, 30);
        let per_row: Vec<usize> = (0..30)
            .map(|y| (0..60).filter(|&x| buf[(x, y)].symbol() != " ").count())
            .collect();
        let mirrored: Vec<usize> = per_row.iter().rev().copied().collect();
        assert_eq!(per_row, mirrored, "rows are symmetric top to bottom");
        let width_px = per_row.iter().max().copied().unwrap();
        let height_px: usize = (0..30)
            .map(|y| {
                let (u, l) = (0..60).fold((false, false), |(u, l), x| {
                    let (a, b) = drawn_halves(&buf, x, y);
                    (u || a, l || b)
                });
                usize::from(u) + usize::from(l)
            })
            .sum();
        assert!(
            width_px.abs_diff(height_px) <= 1,
            "{width_px} × {height_px}"
        );
        for y in 0..30 {
            let xs: Vec<u16> = (0..60).filter(|&x| buf[(x, y)].symbol() != " ").collect();
            if let (Some(a), Some(b)) = (xs.first(), xs.last()) {
                assert_eq!(*a, 59 - *b, "row {y} is centred");
            }
        }
    }

    #[test]
    fn wide_area_keeps_aspect_and_centres() {
        let grid = disc(81);
        let heatmap = Heatmap::new(&grid);
        let area = Rect::new(0, 0, 120, 30);
        let p = heatmap.placement(area).unwrap();
        assert_eq!((p.width_px, p.height_px), (60, 60));
        assert_eq!(p.left, 30);
        assert_eq!(p.cells(), Rect::new(30, 0, 60, 30));
    }

    #[test]
    fn upper_and_lower_pixels_are_fg_and_bg() {
        // Two rows, one column: top row (row 1) = 1.0, bottom row (row 0) = 0.0.
        let mut grid = Grid::empty(1, 2, 1.0, 1.0);
        grid.values = vec![0.0, 1.0];
        let buf = render(Heatmap::new(&grid), 1, 1);
        let cell = &buf[(0, 0)];
        assert_eq!(cell.symbol(), UPPER_HALF);
        assert_eq!(
            cell.fg,
            color_for(ColorDepth::TrueColor, 1.0, ColorMap::Damage)
        );
        assert_eq!(
            cell.bg,
            color_for(ColorDepth::TrueColor, 0.0, ColorMap::Damage)
        );
    }

    #[test]
    fn nan_halves_leave_the_background() {
        let mut grid = Grid::empty(2, 2, 1.0, 1.0);
        // Column 0: only the bottom row has a node; column 1: only the top row.
        grid.values = vec![0.5, f32::NAN, f32::NAN, 0.5];
        let mut buf = Buffer::empty(Rect::new(0, 0, 2, 1));
        buf.set_style(buf.area, Style::new().bg(Color::Blue));
        Heatmap::new(&grid).render(buf.area, &mut buf);
        assert_eq!(buf[(0, 0)].symbol(), LOWER_HALF);
        assert_eq!(buf[(1, 0)].symbol(), UPPER_HALF);
        assert_eq!(buf[(0, 0)].bg, Color::Blue);
        assert_eq!(buf[(1, 0)].bg, Color::Blue);
    }

    #[test]
    fn max_pooling_keeps_a_thin_crack() {
        let mut grid = Grid::empty(100, 100, 1.0, 1.0);
        grid.values.fill(0.0);
        for row in 0..100 {
            grid.values[row * 100 + 37] = 1.0;
        }
        let buf = render(Heatmap::new(&grid), 20, 10);
        let bright = color_for(ColorDepth::TrueColor, 1.0, ColorMap::Damage);
        for y in 0..10 {
            let hits = (0..20).filter(|&x| buf[(x, y)].fg == bright).count();
            assert_eq!(hits, 1, "row {y}");
        }
    }

    #[test]
    fn diverging_pooling_keeps_negative_extremes() {
        // Two columns, four rows (bottom first); one terminal cell pools two rows per half.
        let mut grid = Grid::empty(2, 4, 1.0, 1.0);
        grid.values = vec![0.1, -0.9, 0.2, 0.0, 0.1, 0.3, 0.2, 0.0];
        let heatmap = Heatmap::new(&grid)
            .color_map(ColorMap::Difference)
            .range(-1.0, 1.0);
        let buf = render(heatmap, 1, 1);
        let color = |t| color_for(ColorDepth::TrueColor, t, ColorMap::Difference);
        assert_eq!(
            buf[(0, 0)].fg,
            color(0.65),
            "upper half: 0.3 beats 0.2, 0.1, 0.0"
        );
        assert_eq!(buf[(0, 0)].bg, color(0.05), "lower half: -0.9 beats 0.2");
    }

    #[test]
    fn no_color_draws_shades_of_the_larger_half() {
        let mut grid = Grid::empty(3, 2, 1.0, 1.0);
        grid.values = vec![0.0, 0.3, 1.0, 0.6, f32::NAN, f32::NAN];
        let buf = render(Heatmap::new(&grid).depth(ColorDepth::NoColor), 3, 1);
        let symbols: Vec<&str> = (0..3).map(|x| buf[(x, 0)].symbol()).collect();
        assert_eq!(symbols, ["▓", "▒", "█"]);
        assert!(buf
            .content()
            .iter()
            .all(|c| c.fg == Color::Reset && c.bg == Color::Reset));
    }

    #[test]
    fn no_color_difference_keeps_its_sign() {
        let mut grid = Grid::empty(5, 1, 1.0, 1.0);
        grid.values = vec![-1.0, -0.5, 0.0, 0.5, 1.0];
        for glyphs in [Glyphs::Unicode, Glyphs::Ascii] {
            let heatmap = Heatmap::new(&grid)
                .range(-1.0, 1.0)
                .color_map(ColorMap::IceFire)
                .depth(ColorDepth::NoColor)
                .glyphs(glyphs);
            let buf = render(heatmap, 5, 1);
            let symbols: Vec<&str> = (0..5).map(|x| buf[(x, 0)].symbol()).collect();
            assert_eq!(symbols, ["=", "-", " ", "+", "#"], "{glyphs:?}");
        }
    }

    #[test]
    fn ascii_glyphs_draw_coloured_spaces_and_ascii_shades() {
        let mut grid = Grid::empty(3, 2, 1.0, 1.0);
        grid.values = vec![0.0, 0.3, 1.0, 0.6, f32::NAN, f32::NAN];
        let colour = render(Heatmap::new(&grid).glyphs(Glyphs::Ascii), 3, 1);
        for x in 0..3 {
            assert_eq!(colour[(x, 0)].symbol(), " ");
        }
        // The more salient pixel: 0.6 below 0.0, 0.3 alone, 1.0 alone.
        let c = |t| color_for(ColorDepth::TrueColor, t, ColorMap::Damage);
        assert_eq!(colour[(0, 0)].bg, c(0.6));
        assert_eq!(colour[(2, 0)].bg, c(1.0));
        let mono = render(
            Heatmap::new(&grid)
                .glyphs(Glyphs::Ascii)
                .depth(ColorDepth::NoColor),
            3,
            1,
        );
        let symbols: Vec<&str> = (0..3).map(|x| mono[(x, 0)].symbol()).collect();
        assert_eq!(symbols, ["*", ":", "#"]);
        let bar = render(
            ColorBar::new(ColorMap::Damage, ColorDepth::NoColor)
                .glyphs(Glyphs::Ascii)
                .direction(Direction::Horizontal),
            5,
            1,
        );
        let row: String = (0..5).map(|x| bar[(x, 0)].symbol()).collect();
        assert_eq!(row, " .:*#");
        for cell in bar.content().iter().chain(mono.content()) {
            assert!(cell.symbol().is_ascii(), "{:?}", cell.symbol());
        }
    }

    #[test]
    fn shade_steps() {
        let shades: Vec<&str> = [0.0, 0.01, 0.25, 0.26, 0.5, 0.75, 0.76, 1.0, f32::NAN]
            .into_iter()
            .map(shade)
            .collect();
        assert_eq!(shades, [" ", "░", "░", "▒", "▒", "▓", "█", "█", " "]);
    }

    #[test]
    fn cell_at_round_trips_when_upsampling() {
        let mut grid = Grid::empty(10, 10, 1.0, 1.0);
        grid.values.fill(0.0);
        let heatmap = Heatmap::new(&grid);
        let area = Rect::new(5, 3, 40, 20);
        for row in 0..10 {
            for col in 0..10 {
                let pos = heatmap.position_of(area, col, row).unwrap();
                assert_eq!(heatmap.cell_at(area, pos.x, pos.y), Some((col, row)));
            }
        }
        assert_eq!(
            heatmap.cell_at(area, 5, 3),
            Some((0, 9)),
            "top left is the last row"
        );
        assert_eq!(heatmap.cell_at(area, 44, 22), Some((9, 0)));
        assert_eq!(heatmap.cell_at(area, 4, 3), None, "left of the area");
        assert_eq!(heatmap.cell_at(area, 45, 3), None, "right of the area");
    }

    #[test]
    fn hovered_cell_is_highlighted_where_the_mouse_is() {
        for (grid, area) in [
            (disc(81), Rect::new(2, 1, 60, 30)),
            (disc(81), Rect::new(0, 0, 33, 7)),
            (disc(7), Rect::new(0, 0, 50, 17)),
        ] {
            let heatmap = Heatmap::new(&grid);
            for pos in area.positions() {
                let Some(cell) = heatmap.cell_at(area, pos.x, pos.y) else {
                    continue;
                };
                let mut buf = Buffer::empty(area);
                heatmap.highlight(Some(cell)).render(area, &mut buf);
                let marked = heatmap.highlight_fill();
                let c = &buf[pos];
                assert!(
                    c.fg == marked || c.bg == marked,
                    "{pos:?} → {cell:?} not highlighted"
                );
            }
        }
    }

    #[test]
    fn cell_at_is_none_outside_the_image() {
        let grid = disc(81);
        let heatmap = Heatmap::new(&grid);
        let area = Rect::new(0, 0, 120, 30);
        assert_eq!(heatmap.cell_at(area, 29, 10), None);
        assert_eq!(heatmap.cell_at(area, 90, 10), None);
        assert!(heatmap.cell_at(area, 30, 10).is_some());
        assert_eq!(heatmap.cell_at(area, 60, 30), None, "below the area");
    }

    #[test]
    fn y_stretch_makes_thin_grids_visible() {
        let mut edge = Grid::empty(232, 6, 1.08e-3, 0.5e-3);
        edge.values.fill(0.2);
        let area = Rect::new(0, 0, 116, 20);
        assert!(Heatmap::new(&edge).placement(area).unwrap().height_px < 2);
        let k = y_stretch_for(&edge, area, 2);
        let p = Heatmap::new(&edge).y_stretch(k).placement(area).unwrap();
        assert!(p.height_px >= 12, "{p:?}");
        assert!(
            Heatmap::new(&edge)
                .y_stretch(k - 1)
                .placement(area)
                .unwrap()
                .height_px
                < 12
        );
        let buf = render(Heatmap::new(&edge).y_stretch(k), 116, 20);
        let rows = (0..20).filter(|&y| buf[(58, y)].symbol() != " ").count();
        assert!(rows >= 6, "{rows} rows");
    }

    #[test]
    fn degenerate_inputs_draw_nothing() {
        let grid = Grid::empty(0, 0, 1.0, 1.0);
        let buf = render(Heatmap::new(&grid), 10, 5);
        assert_eq!(buf, Buffer::empty(Rect::new(0, 0, 10, 5)));
        let grid = disc(5);
        let mut buf = Buffer::empty(Rect::new(0, 0, 10, 5));
        Heatmap::new(&grid).render(Rect::new(0, 0, 0, 0), &mut buf);
        assert_eq!(buf, Buffer::empty(Rect::new(0, 0, 10, 5)));
    }

    #[test]
    fn vertical_color_bar_runs_bottom_to_top_with_labels() {
        let bar = ColorBar::new(ColorMap::Viridis, ColorDepth::TrueColor).precision(2);
        assert_eq!(bar.width(), 7);
        let buf = render(bar, 8, 5);
        assert_eq!(
            buf[(0, 0)].fg,
            color_for(ColorDepth::TrueColor, 1.0, ColorMap::Viridis)
        );
        assert_eq!(
            buf[(1, 4)].bg,
            color_for(ColorDepth::TrueColor, 0.0, ColorMap::Viridis)
        );
        let row = |y: u16| (3..8).map(|x| buf[(x, y)].symbol()).collect::<String>();
        assert_eq!(row(0), "1.00 ");
        assert_eq!(row(4), "0.00 ");
        assert_eq!(row(2), "     ");
    }

    #[test]
    fn horizontal_diverging_color_bar_labels_ends_and_zero() {
        let bar = ColorBar::new(ColorMap::Difference, ColorDepth::Ansi256)
            .direction(Direction::Horizontal);
        let buf = render(bar, 15, 2);
        assert_eq!(
            buf[(0, 0)].bg,
            color_for(ColorDepth::Ansi256, 0.0, ColorMap::Difference)
        );
        assert_eq!(
            buf[(14, 0)].bg,
            color_for(ColorDepth::Ansi256, 1.0, ColorMap::Difference)
        );
        let labels: String = (0..15).map(|x| buf[(x, 1)].symbol()).collect();
        assert_eq!(labels, "-1.0  0.0   1.0");
        let cramped = render(bar, 9, 2);
        let labels: String = (0..9).map(|x| cramped[(x, 1)].symbol()).collect();
        assert_eq!(
            labels, "-1.0  1.0",
            "the middle label yields when there is no room"
        );
    }

    #[test]
    fn no_color_bar_uses_shades() {
        let buf = render(ColorBar::new(ColorMap::Damage, ColorDepth::NoColor), 2, 4);
        let column: Vec<&str> = (0..4).map(|y| buf[(0, y)].symbol()).collect();
        assert_eq!(column, ["█", "▓", "▒", "░"]);
    }
}
