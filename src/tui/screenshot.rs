//! Screenshots of a rendered terminal [`Buffer`]: to SVG, then to PNG with the export layer's
//! rasteriser ([`svg_to_png`]).
//!
//! The explorer draws into a ratatui `Buffer` (a `TestBackend` in tests and for `pdimpact screenshots`),
//! and this module paints that buffer the way a terminal would: every cell a background rectangle, text
//! in DejaVu Sans Mono (embedded by [`crate::export::raster`], so output does not depend on the fonts
//! installed), and the block and box-drawing characters the widgets use drawn as rectangles, so that
//! half-block heat maps and borders tile without the gaps glyphs leave between lines. [`Color::Reset`] becomes a dark background and a
//! light foreground; named and indexed colours take xterm's default RGB values.

use std::fmt::Write as _;

use ratatui::buffer::{Buffer, Cell};
use ratatui::style::{Color, Modifier};

use super::theme::{color_to_rgb, Rgb};
use crate::export::raster::{
    svg_to_png, RasterError, ADVANCE_EM, ASCENT_EM, DESCENT_EM, FONT_FAMILY,
};
use crate::export::svg::escape;

/// Background for cells whose background is [`Color::Reset`].
pub const DEFAULT_BG: Rgb = (24, 24, 32);
/// Foreground for cells whose foreground is [`Color::Reset`].
pub const DEFAULT_FG: Rgb = (222, 222, 230);

/// The buffer as an SVG document of `cell_w_px × cell_h_px` pixels per terminal cell.
///
/// Background colours become rectangles (merged along rows); `'▀'`, `'▄'`, `'█'`, `'▌'`, `'▐'` and the
/// light box-drawing lines and corners become filled rectangles in the foreground colour; any other
/// non-blank symbol becomes text, bold, underlined or crossed out as its modifiers say (dim halves the
/// foreground towards the background, reversed swaps them, hidden omits the text).
pub fn buffer_to_svg(buf: &Buffer, cell_w_px: f32, cell_h_px: f32) -> String {
    let geometry = CellGeometry::new(cell_w_px, cell_h_px);
    let (width, height) = (
        f32::from(buf.area.width) * cell_w_px,
        f32::from(buf.area.height) * cell_h_px,
    );
    let mut svg = String::new();
    let _ = write!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}">"#
    );
    let _ = write!(
        svg,
        r#"<rect width="{width}" height="{height}" fill="{}"/>"#,
        hex(DEFAULT_BG)
    );
    svg.push_str(r#"<g shape-rendering="crispEdges">"#);
    for y in 0..buf.area.height {
        let row = row_cells(buf, y);
        write_backgrounds(&mut svg, &geometry, y, &row);
        write_blocks(&mut svg, &geometry, y, &row);
    }
    svg.push_str("</g>");
    let _ = write!(
        svg,
        r#"<g font-family="{FONT_FAMILY}" font-size="{}">"#,
        geometry.font_size
    );
    for y in 0..buf.area.height {
        write_text(&mut svg, &geometry, y, &row_cells(buf, y));
    }
    svg.push_str("</g></svg>");
    svg
}

/// [`buffer_to_svg`] then [`svg_to_png`].
pub fn buffer_to_png(buf: &Buffer, cell_w_px: f32, cell_h_px: f32) -> Result<Vec<u8>, RasterError> {
    svg_to_png(&buffer_to_svg(buf, cell_w_px, cell_h_px))
}

/// Cell size and the font size and baseline that fit a cell.
struct CellGeometry {
    w: f32,
    h: f32,
    font_size: f32,
    /// Baseline below the cell's top.
    baseline: f32,
    /// Left bearing that centres a glyph's advance in the cell.
    inset: f32,
    /// Thickness of box-drawing lines.
    line: f32,
}

impl CellGeometry {
    fn new(w: f32, h: f32) -> Self {
        let font_size = (w / ADVANCE_EM).min(h / (ASCENT_EM + DESCENT_EM));
        let line_height = font_size * (ASCENT_EM + DESCENT_EM);
        CellGeometry {
            w,
            h,
            font_size,
            baseline: (h - line_height) / 2.0 + font_size * ASCENT_EM,
            inset: (w - font_size * ADVANCE_EM) / 2.0,
            line: (w / 8.0).round().max(1.0),
        }
    }
}

/// A cell as it will be painted: resolved colours and the modifiers that matter here.
#[derive(Debug, Clone, PartialEq)]
struct Painted<'a> {
    symbol: &'a str,
    fg: Rgb,
    bg: Rgb,
    bold: bool,
    underline: bool,
    crossed_out: bool,
    hidden: bool,
}

/// The cells of row `y` (relative to the buffer's area), resolved.
fn row_cells(buf: &Buffer, y: u16) -> Vec<Painted<'_>> {
    (0..buf.area.width)
        .map(|x| resolve(&buf[(buf.area.x + x, buf.area.y + y)]))
        .collect()
}

/// Resolves a cell's colours: defaults for [`Color::Reset`], then reversed and dim.
fn resolve(cell: &Cell) -> Painted<'_> {
    let resolve_color = |c: Color, default: Rgb| color_to_rgb(c).unwrap_or(default);
    let mut fg = resolve_color(cell.fg, DEFAULT_FG);
    let mut bg = resolve_color(cell.bg, DEFAULT_BG);
    let m = cell.modifier;
    if m.contains(Modifier::REVERSED) {
        std::mem::swap(&mut fg, &mut bg);
    }
    if m.contains(Modifier::DIM) {
        fg = mix(fg, bg, 0.5);
    }
    Painted {
        symbol: cell.symbol(),
        fg,
        bg,
        bold: m.contains(Modifier::BOLD),
        underline: m.contains(Modifier::UNDERLINED),
        crossed_out: m.contains(Modifier::CROSSED_OUT),
        hidden: m.contains(Modifier::HIDDEN),
    }
}

/// `a` moved towards `b` by `t`.
fn mix(a: Rgb, b: Rgb, t: f32) -> Rgb {
    let m = |x: u8, y: u8| (f32::from(x) + (f32::from(y) - f32::from(x)) * t).round() as u8;
    (m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

/// `#rrggbb`.
fn hex((r, g, b): Rgb) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Runs of equal keys along a row: `(first column, length, key)`, skipping `None`.
fn runs<K: PartialEq>(keys: impl IntoIterator<Item = Option<K>>) -> Vec<(usize, usize, K)> {
    let mut out: Vec<(usize, usize, K)> = Vec::new();
    let mut previous_col = None;
    for (col, key) in keys.into_iter().enumerate() {
        let Some(key) = key else { continue };
        match out.last_mut() {
            Some((_, len, last)) if *last == key && previous_col == Some(col - 1) => *len += 1,
            _ => out.push((col, 1, key)),
        }
        previous_col = Some(col);
    }
    out
}

/// One filled `<rect>`, in pixels.
fn write_rect(svg: &mut String, x: f32, y: f32, w: f32, h: f32, fill: Rgb) {
    let _ = write!(
        svg,
        r#"<rect x="{x}" y="{y}" width="{w}" height="{h}" fill="{}"/>"#,
        hex(fill)
    );
}

/// Background rectangles of row `y`, merged along the row; the default background is already there.
fn write_backgrounds(svg: &mut String, g: &CellGeometry, y: u16, row: &[Painted]) {
    let top = f32::from(y) * g.h;
    for (col, len, bg) in runs(row.iter().map(|c| (c.bg != DEFAULT_BG).then_some(c.bg))) {
        write_rect(svg, col as f32 * g.w, top, len as f32 * g.w, g.h, bg);
    }
}

/// Which part of a cell a block element covers: `[x0, y0, x1, y1]` as fractions of the cell.
fn block_extent(symbol: &str) -> Option<[f32; 4]> {
    match symbol {
        "▀" => Some([0.0, 0.0, 1.0, 0.5]),
        "▄" => Some([0.0, 0.5, 1.0, 1.0]),
        "█" => Some([0.0, 0.0, 1.0, 1.0]),
        "▌" => Some([0.0, 0.0, 0.5, 1.0]),
        "▐" => Some([0.5, 0.0, 1.0, 1.0]),
        "▏" => Some([0.0, 0.0, 0.125, 1.0]),
        "▎" => Some([0.0, 0.0, 0.25, 1.0]),
        "▍" => Some([0.0, 0.0, 0.375, 1.0]),
        "▋" => Some([0.0, 0.0, 0.625, 1.0]),
        "▊" => Some([0.0, 0.0, 0.75, 1.0]),
        "▉" => Some([0.0, 0.0, 0.875, 1.0]),
        _ => None,
    }
}

/// The raised dots of a braille pattern (U+2800–U+28FF, as drawn by chart markers), one bit per dot in
/// Unicode's order: dots 1–3 down the left column, 4–6 down the right, then 7 and 8 on the bottom row.
fn braille_dots(symbol: &str) -> Option<u8> {
    let mut chars = symbol.chars();
    let c = chars.next()?;
    if chars.next().is_some() {
        return None;
    }
    let code = u32::from(c);
    (0x2800..=0x28FF)
        .contains(&code)
        .then(|| (code - 0x2800) as u8)
}

/// Column and row (of a 2 × 4 grid) of each braille dot bit.
const BRAILLE_DOTS: [(u8, u8); 8] = [
    (0, 0),
    (0, 1),
    (0, 2),
    (1, 0),
    (1, 1),
    (1, 2),
    (0, 3),
    (1, 3),
];

/// The dots of one braille cell as small squares, the way a terminal font draws them.
fn write_braille(svg: &mut String, g: &CellGeometry, left: f32, top: f32, dots: u8, fg: Rgb) {
    let size = (g.w * 0.36).min(g.h * 0.2).max(1.0);
    for (bit, (col, row)) in BRAILLE_DOTS.iter().enumerate() {
        if dots & (1 << bit) == 0 {
            continue;
        }
        let cx = left + (0.27 + 0.46 * f32::from(*col)) * g.w;
        let cy = top + (0.125 + 0.25 * f32::from(*row)) * g.h;
        write_rect(svg, cx - size / 2.0, cy - size / 2.0, size, size, fg);
    }
}

/// The arms of a light box-drawing character, as `[left, right, up, down]`.
fn box_arms(symbol: &str) -> Option<[bool; 4]> {
    let arms = match symbol {
        "─" => [true, true, false, false],
        "│" => [false, false, true, true],
        "┌" | "╭" => [false, true, false, true],
        "┐" | "╮" => [true, false, false, true],
        "└" | "╰" => [false, true, true, false],
        "┘" | "╯" => [true, false, true, false],
        "├" => [false, true, true, true],
        "┤" => [true, false, true, true],
        "┬" => [true, true, false, true],
        "┴" => [true, true, true, false],
        "┼" => [true; 4],
        _ => return None,
    };
    Some(arms)
}

/// Block elements of row `y` (merged along the row) and box-drawing lines, as rectangles.
fn write_blocks(svg: &mut String, g: &CellGeometry, y: u16, row: &[Painted]) {
    let top = f32::from(y) * g.h;
    let blocks = row
        .iter()
        .map(|c| block_extent(c.symbol).map(|extent| (extent, c.fg)));
    for (col, len, ([x0, y0, x1, y1], fg)) in runs(blocks) {
        let left = col as f32 * g.w;
        let width = (len as f32 - 1.0 + x1 - x0) * g.w;
        write_rect(
            svg,
            left + x0 * g.w,
            top + y0 * g.h,
            width,
            (y1 - y0) * g.h,
            fg,
        );
    }
    for (col, cell) in row.iter().enumerate() {
        if let Some(arms) = box_arms(cell.symbol) {
            write_box(svg, g, col as f32 * g.w, top, arms, cell.fg);
        } else if let Some(dots) = braille_dots(cell.symbol) {
            write_braille(svg, g, col as f32 * g.w, top, dots, cell.fg);
        }
    }
}

/// The lines of one box-drawing cell at (`left`, `top`): arms from the centre to the cell's edges.
fn write_box(svg: &mut String, g: &CellGeometry, left: f32, top: f32, arms: [bool; 4], fg: Rgb) {
    let t = g.line;
    let cx = left + ((g.w - t) / 2.0).round();
    let cy = top + ((g.h - t) / 2.0).round();
    let [l, r, u, d] = arms;
    if l || r {
        let x0 = if l { left } else { cx };
        let x1 = if r { left + g.w } else { cx + t };
        write_rect(svg, x0, cy, x1 - x0, t, fg);
    }
    if u || d {
        let y0 = if u { top } else { cy };
        let y1 = if d { top + g.h } else { cy + t };
        write_rect(svg, cx, y0, t, y1 - y0, fg);
    }
}

/// The style of a run of text: everything but the symbol must match to share a `<text>` element.
#[derive(Debug, Clone, PartialEq)]
struct TextStyle {
    fg: Rgb,
    bold: bool,
    underline: bool,
    crossed_out: bool,
}

/// Whether a cell's symbol is drawn as a glyph (not blank, not drawn as rectangles, not hidden).
fn is_glyph(cell: &Painted) -> bool {
    !cell.hidden
        && !cell.symbol.trim().is_empty()
        && block_extent(cell.symbol).is_none()
        && box_arms(cell.symbol).is_none()
        && braille_dots(cell.symbol).is_none()
}

/// The text of row `y`: one `<text>` per run of equally styled single-character cells, each character
/// placed in its own cell with an `x` list; other graphemes get a `<text>` of their own.
fn write_text(svg: &mut String, g: &CellGeometry, y: u16, row: &[Painted]) {
    let style = |c: &Painted| TextStyle {
        fg: c.fg,
        bold: c.bold,
        underline: c.underline,
        crossed_out: c.crossed_out,
    };
    let single = |c: &Painted| c.symbol.chars().count() == 1;
    let keys = row
        .iter()
        .enumerate()
        .map(|(col, c)| is_glyph(c).then(|| (style(c), if single(c) { None } else { Some(col) })));
    let baseline = f32::from(y) * g.h + g.baseline;
    for (col, len, (style, _)) in runs(keys) {
        let cells = &row[col..col + len];
        let xs: Vec<String> = (col..col + len)
            .map(|c| format!("{}", c as f32 * g.w + g.inset))
            .collect();
        let text: String = cells.iter().map(|c| c.symbol).collect();
        let _ = write!(
            svg,
            r#"<text x="{}" y="{baseline}" fill="{}"{}{}>{}</text>"#,
            xs.join(" "),
            hex(style.fg),
            if style.bold {
                r#" font-weight="bold""#
            } else {
                ""
            },
            text_decoration(&style),
            escape(&text)
        );
    }
}

/// The `text-decoration` attribute for underline and strike-through, if any.
fn text_decoration(style: &TextStyle) -> &'static str {
    match (style.underline, style.crossed_out) {
        (true, true) => r#" text-decoration="underline line-through""#,
        (true, false) => r#" text-decoration="underline""#,
        (false, true) => r#" text-decoration="line-through""#,
        (false, false) => "",
    }
}

#[cfg(test)]
mod tests {
    use ratatui::layout::Rect;
    use ratatui::style::Style;

    use super::*;

    /// A 10×3 buffer: a red-over-blue half block at (1, 0), bold green text on row 1, a border corner.
    fn sample() -> Buffer {
        let mut buf = Buffer::empty(Rect::new(0, 0, 10, 3));
        buf[(1, 0)]
            .set_symbol("▀")
            .set_fg(Color::Rgb(255, 0, 0))
            .set_bg(Color::Rgb(0, 0, 255));
        buf.set_string(
            2,
            1,
            "Hi <&>",
            Style::new()
                .fg(Color::Indexed(46))
                .add_modifier(Modifier::BOLD),
        );
        buf[(0, 2)].set_symbol("└");
        buf
    }

    /// Decodes a PNG to (width, height, RGBA bytes).
    fn decode(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
        let decoder = png::Decoder::new(std::io::Cursor::new(png_bytes));
        let mut reader = decoder.read_info().expect("PNG header");
        let mut pixels = vec![0; reader.output_buffer_size().expect("size")];
        let info = reader.next_frame(&mut pixels).expect("PNG frame");
        assert_eq!(info.color_type, png::ColorType::Rgba);
        pixels.truncate(info.buffer_size());
        (info.width, info.height, pixels)
    }

    fn pixel(image: &(u32, u32, Vec<u8>), x: u32, y: u32) -> Rgb {
        let i = 4 * (y * image.0 + x) as usize;
        (image.2[i], image.2[i + 1], image.2[i + 2])
    }

    #[test]
    fn svg_has_rects_and_text() {
        let svg = buffer_to_svg(&sample(), 8.0, 16.0);
        assert!(svg.starts_with("<svg "));
        assert!(svg.contains(r#"width="80" height="48""#));
        assert!(
            svg.contains(r##"<rect x="8" y="0" width="8" height="16" fill="#0000ff"/>"##),
            "background of the half block"
        );
        assert!(
            svg.contains(r##"<rect x="8" y="0" width="8" height="8" fill="#ff0000"/>"##),
            "upper half as a rectangle"
        );
        assert!(!svg.contains(">▀<"), "no half-block glyph");
        assert!(svg.contains(r#"font-weight="bold""#));
        assert!(
            svg.contains(r##"fill="#00ff00""##),
            "indexed 46 is pure green"
        );
        assert!(svg.contains(">Hi</text>"));
        assert!(svg.contains(">&lt;&amp;&gt;</text>"));
        assert!(svg.contains(FONT_FAMILY));
    }

    #[test]
    fn braille_and_eighth_blocks_are_drawn_as_shapes() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 2, 1));
        // Dots 1 and 8: top left and bottom right.
        buf[(0, 0)]
            .set_symbol("\u{2881}")
            .set_fg(Color::Rgb(255, 0, 0));
        buf[(1, 0)].set_symbol("▎").set_fg(Color::Rgb(0, 0, 255));
        let svg = buffer_to_svg(&buf, 10.0, 20.0);
        assert!(!svg.contains("<text"), "no glyphs: {svg}");
        assert_eq!(svg.matches(r##"fill="#ff0000""##).count(), 2, "two dots");
        assert!(svg.contains(r##"<rect x="10" y="0" width="2.5" height="20" fill="#0000ff"/>"##));
        let image = decode(&buffer_to_png(&buf, 10.0, 20.0).unwrap());
        assert_eq!(pixel(&image, 2, 2), (255, 0, 0), "dot 1");
        assert_eq!(pixel(&image, 7, 17), (255, 0, 0), "dot 8");
        assert_eq!(pixel(&image, 7, 2), DEFAULT_BG, "no dot 4");
    }

    #[test]
    fn png_has_the_expected_size_and_colours() {
        let png_bytes = buffer_to_png(&sample(), 8.0, 16.0).unwrap();
        let image = decode(&png_bytes);
        assert_eq!((image.0, image.1), (80, 48));
        assert_eq!(
            pixel(&image, 12, 3),
            (255, 0, 0),
            "upper half is the fg colour"
        );
        assert_eq!(
            pixel(&image, 12, 12),
            (0, 0, 255),
            "lower half is the bg colour"
        );
        assert_eq!(pixel(&image, 60, 40), DEFAULT_BG, "empty cell");
        let text_cell_has_green =
            (16..32)
                .flat_map(|x| (16..32).map(move |y| (x, y)))
                .any(|(x, y)| {
                    let (r, g, b) = pixel(&image, x, y);
                    g > 200 && r < 60 && b < 60
                });
        assert!(text_cell_has_green, "the text was drawn");
    }

    #[test]
    fn adjacent_half_blocks_tile_without_gaps() {
        let mut buf = Buffer::empty(Rect::new(0, 0, 3, 2));
        for y in 0..2 {
            for x in 0..3 {
                buf[(x, y)]
                    .set_symbol("▀")
                    .set_fg(Color::Rgb(200, 100, 0))
                    .set_bg(Color::Rgb(200, 100, 0));
            }
        }
        let image = decode(&buffer_to_png(&buf, 7.0, 15.0).unwrap());
        for y in 0..image.1 {
            for x in 0..image.0 {
                assert_eq!(pixel(&image, x, y), (200, 100, 0), "({x}, {y})");
            }
        }
    }

    #[test]
    fn reset_reversed_and_dim_resolve() {
        let mut cell = Cell::new("x");
        let painted = resolve(&cell);
        assert_eq!((painted.fg, painted.bg), (DEFAULT_FG, DEFAULT_BG));
        cell.modifier = Modifier::REVERSED;
        let painted = resolve(&cell);
        assert_eq!((painted.fg, painted.bg), (DEFAULT_BG, DEFAULT_FG));
        cell.modifier = Modifier::DIM;
        cell.set_fg(Color::White).set_bg(Color::Black);
        assert_eq!(resolve(&cell).fg, (128, 128, 128));
    }

    #[test]
    fn box_lines_meet_at_corners() {
        let mut svg = String::new();
        let g = CellGeometry::new(8.0, 16.0);
        write_box(&mut svg, &g, 0.0, 0.0, box_arms("┌").unwrap(), (1, 2, 3));
        let expected = concat!(
            r##"<rect x="4" y="8" width="4" height="1" fill="#010203"/>"##,
            r##"<rect x="4" y="8" width="1" height="8" fill="#010203"/>"##,
        );
        assert_eq!(svg, expected, "right arm and down arm from the centre");
    }

    #[test]
    fn runs_merge_equal_neighbours_only() {
        let keys = [Some(1), Some(1), None, Some(1), Some(2), Some(2)];
        assert_eq!(runs(keys), vec![(0, 2, 1), (3, 1, 1), (4, 2, 2)]);
    }

    /// A damaged disc with two radial cracks and a ring: what the sample screenshot shows.
    fn cracked_disc(n: usize) -> crate::snapshot::Grid {
        let mut grid = crate::snapshot::Grid::empty(n, n, 1e-3, 1e-3);
        let c = (n as f64 - 1.0) / 2.0;
        for row in 0..n {
            for col in 0..n {
                let (dx, dy) = (col as f64 - c, row as f64 - c);
                let r = dx.hypot(dy) / c;
                if r > 1.0 {
                    continue;
                }
                let crack = |angle: f64| {
                    let (s, co) = angle.sin_cos();
                    (dx * s - dy * co).abs() < 0.6 && dx * co + dy * s > 0.0
                };
                let mut v = (1.0 - r).powi(3);
                if (crack(0.5) || crack(2.6)) && r < 0.8 {
                    v = v.max(0.9 - 0.6 * r);
                }
                if (r - 0.6).abs() < 0.02 {
                    v = v.max(0.4);
                }
                grid.values[row * n + col] = v as f32;
            }
        }
        grid
    }

    /// Writes a sample heat map with colour bar to `$PDIMPACT_SAMPLE_PNG` (default
    /// `/tmp/pdimpact-heatmap-sample.png`) for looking at: `cargo test --lib sample_png -- --ignored`;
    /// `$PDIMPACT_SAMPLE_COLOR` takes a `--color` value (default `truecolor`).
    #[test]
    #[ignore = "writes a file for visual inspection"]
    fn sample_png() {
        use crate::tui::heatmap::{y_stretch_for, ColorBar, Heatmap};
        use crate::tui::theme::{ColorChoice, ColorMap, Theme};
        use clap::ValueEnum;
        use ratatui::layout::{Constraint, Layout};
        use ratatui::widgets::{Block, Widget};

        let choice = std::env::var("PDIMPACT_SAMPLE_COLOR").unwrap_or_else(|_| "truecolor".into());
        let choice = ColorChoice::from_str(&choice, true).expect("a --color value");
        let theme = Theme::new(choice.resolve(&|key| std::env::var(key).ok()));
        let top = cracked_disc(81);
        let mut edge = crate::snapshot::Grid::empty(232, 6, 1.08e-3, 0.5e-3);
        for (i, v) in edge.values.iter_mut().enumerate() {
            let (col, layer) = (i % 232, i / 232);
            let bump = (-(((col as f32) - 60.0) / 6.0).powi(2)).exp()
                + 0.7 * (-(((col as f32) - 175.0) / 4.0).powi(2)).exp();
            *v = (bump * (layer as f32 + 1.0) / 6.0).min(1.0);
        }
        let mut buf = Buffer::empty(Rect::new(0, 0, 72, 34));
        let [upper, lower] =
            Layout::vertical([Constraint::Min(0), Constraint::Length(7)]).areas(buf.area);
        let block = |title: &'static str| {
            Block::bordered()
                .title(title)
                .border_style(theme.border)
                .title_style(theme.title)
        };
        let top_block = block(" Top face damage ");
        let inner = top_block.inner(upper);
        top_block.render(upper, &mut buf);
        let bar = ColorBar::new(ColorMap::Damage, theme.depth).label_style(theme.dim);
        let [map_area, bar_area] =
            Layout::horizontal([Constraint::Min(0), Constraint::Length(bar.width())]).areas(inner);
        let heatmap = Heatmap::new(&top).depth(theme.depth);
        let hover = heatmap.cell_at(
            map_area,
            map_area.x + map_area.width / 2 + 6,
            map_area.y + 8,
        );
        heatmap.highlight(hover).render(map_area, &mut buf);
        bar.render(bar_area, &mut buf);
        let edge_block = block(" Edge slice (unrolled, stretched) ");
        let edge_inner = edge_block.inner(lower);
        edge_block.render(lower, &mut buf);
        let stretch = y_stretch_for(&edge, edge_inner, 2);
        Heatmap::new(&edge)
            .depth(theme.depth)
            .y_stretch(stretch)
            .render(edge_inner, &mut buf);

        let path = std::env::var("PDIMPACT_SAMPLE_PNG")
            .unwrap_or_else(|_| "/tmp/pdimpact-heatmap-sample.png".to_owned());
        std::fs::write(&path, buffer_to_png(&buf, 10.0, 20.0).unwrap()).unwrap();
        std::fs::write(format!("{path}.svg"), buffer_to_svg(&buf, 10.0, 20.0)).unwrap();
        eprintln!("wrote {path}");
    }
}
