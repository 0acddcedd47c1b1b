//! Figures: a caption of a few text lines over rows of [`MapPanel`]s, written as one SVG document and
//! rasterised by [`super::raster`] into an RGB PNG.
//!
//! Panels of a row stand side by side; a wide grid (the unrolled edge ring) next to two round faces
//! would make a very wide image, so figures stack rows instead. The result keeps the [`MapPlacement`]
//! of every panel so callers and tests can find the pixel of any cell.

use std::io;
use std::path::Path;

use super::panel::{
    self, baseline, line_height, MapPanel, MapPlacement, BACKGROUND, INK, TITLE_PX,
};
use super::png::{write_png, RgbImage};
use super::raster::{svg_to_rgb, text_width, RasterError};
use super::svg::{Anchor, Svg};

/// Blank border around the whole figure (px).
pub const MARGIN: u32 = 12;
/// Horizontal space between panels.
const PANEL_GAP: u32 = 28;
/// Vertical space between rows.
const ROW_GAP: u32 = 10;

/// A figure being assembled: caption lines, then rows of panels, each row with its own cell scale.
#[derive(Debug, Clone, Default)]
pub struct Figure<'a> {
    caption: Vec<String>,
    rows: Vec<(Vec<MapPanel<'a>>, u32)>,
}

/// A figure as SVG, with its size and where each map went (every panel of every row, top row first).
#[derive(Debug, Clone)]
pub struct FigureSvg {
    /// The SVG document.
    pub svg: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Where each panel's cells are.
    pub placements: Vec<MapPlacement>,
}

impl FigureSvg {
    /// Rasterises the figure with the embedded font.
    pub fn to_image(&self) -> Result<RgbImage, RasterError> {
        svg_to_rgb(&self.svg, BACKGROUND)
    }

    /// Rasterises the figure and writes it as an RGB PNG, atomically.
    pub fn write_png(&self, path: &Path) -> io::Result<()> {
        let img = self.to_image().map_err(io::Error::other)?;
        write_png(path, &img)
    }
}

impl<'a> Figure<'a> {
    /// A figure without caption or rows; add them with the builder methods.
    pub fn new() -> Self {
        Figure::default()
    }

    /// Adds a caption line (drawn above the panels, in order).
    pub fn caption(mut self, line: impl Into<String>) -> Self {
        self.caption.push(line.into());
        self
    }

    /// Adds a row of panels drawn at `scale_px_per_cell` pixels per cell; an empty row is skipped.
    pub fn row(mut self, panels: Vec<MapPanel<'a>>, scale_px_per_cell: u32) -> Self {
        if !panels.is_empty() {
            self.rows.push((panels, scale_px_per_cell));
        }
        self
    }

    /// Lays the figure out and writes its SVG.
    pub fn render(&self) -> FigureSvg {
        let line = line_height(TITLE_PX);
        let caption_h = line * self.caption.len() as u32;
        let caption_w = self
            .caption
            .iter()
            .map(|l| text_width(l, TITLE_PX).ceil() as u32)
            .max()
            .unwrap_or(0);
        let layouts: Vec<Vec<panel::PanelLayout>> = self
            .rows
            .iter()
            .map(|(panels, scale)| panels.iter().map(|p| panel::layout(p, *scale)).collect())
            .collect();
        let row_w = |row: &[panel::PanelLayout]| {
            row.iter().map(|l| l.width).sum::<u32>()
                + PANEL_GAP * row.len().saturating_sub(1) as u32
        };
        let row_h = |row: &[panel::PanelLayout]| row.iter().map(|l| l.height).max().unwrap_or(0);
        let content_w = layouts
            .iter()
            .map(|r| row_w(r))
            .chain([caption_w])
            .max()
            .unwrap_or(0);
        let rows_h: u32 = layouts.iter().map(|r| row_h(r)).sum::<u32>()
            + ROW_GAP * layouts.len().saturating_sub(1) as u32;
        let gap_after_caption = if self.caption.is_empty() || layouts.is_empty() {
            0
        } else {
            ROW_GAP
        };
        let width = 2 * MARGIN + content_w;
        let height = 2 * MARGIN + caption_h + gap_after_caption + rows_h;
        let mut svg = Svg::new(width, height, BACKGROUND);
        for (i, text) in self.caption.iter().enumerate() {
            let y = MARGIN as f32 + (i as u32 * line) as f32 + baseline(TITLE_PX);
            svg.text(MARGIN as f32, y, TITLE_PX, Anchor::Start, INK, text);
        }
        let mut placements = Vec::new();
        let mut y = MARGIN + caption_h + gap_after_caption;
        for ((panels, _), row) in self.rows.iter().zip(&layouts) {
            let mut x = MARGIN;
            for (p, l) in panels.iter().zip(row) {
                panel::draw(&mut svg, p, l, (x, y));
                placements.push(l.map.offset(x, y));
                x += l.width + PANEL_GAP;
            }
            y += row_h(row) + ROW_GAP;
        }
        FigureSvg {
            svg: svg.finish(),
            width,
            height,
            placements,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::ColorMap;
    use crate::snapshot::Grid;

    fn grid(w: usize, h: usize, v: f32) -> Grid {
        let mut g = Grid::empty(w, h, 1e-3, 1e-3);
        g.values = vec![v; w * h];
        g
    }

    #[test]
    fn rows_stack_and_placements_point_at_cells() {
        let (a, b, c) = (grid(5, 5, 0.2), grid(4, 4, 0.6), grid(20, 2, 0.9));
        let figure = Figure::new()
            .caption("Caption")
            .row(
                vec![MapPanel::damage("a", &a), MapPanel::damage("b", &b)],
                3,
            )
            .row(vec![MapPanel::damage("c", &c).stretched(2)], 2)
            .render();
        let img = figure.to_image().expect("renders");
        assert_eq!((img.width, img.height), (figure.width, figure.height));
        let places = &figure.placements;
        assert_eq!(places.len(), 3);
        assert!(places[1].x > places[0].x, "side by side");
        assert!(places[2].y > places[0].y + 15, "second row below the first");
        for (p, v) in places.iter().zip([0.2, 0.6, 0.9]) {
            let (x, y) = p.cell_pixel(p.cols - 1, 0);
            assert_eq!(img.pixel(x, y), Some(ColorMap::Damage.rgb(v)));
            let (x, y) = p.cell_pixel(0, p.rows - 1);
            assert_eq!(
                img.pixel(x + p.cell_w - 1, y + p.cell_h - 1),
                Some(ColorMap::Damage.rgb(v))
            );
        }
        assert!(figure.svg.contains(">Caption</text>"));
        // The caption is drawn: some dark pixels in its line.
        let inked = (MARGIN..MARGIN + 60)
            .flat_map(|x| (MARGIN..MARGIN + 14).map(move |y| (x, y)))
            .filter(|&(x, y)| img.pixel(x, y).is_some_and(|p| p[0] < 128))
            .count();
        assert!(inked > 20, "{inked}");
    }

    #[test]
    fn empty_figure_is_a_small_blank_image() {
        let figure = Figure::new().render();
        assert!(figure.placements.is_empty());
        let img = figure.to_image().expect("renders");
        assert_eq!((img.width, img.height), (2 * MARGIN, 2 * MARGIN));
        assert!(img.pixels.iter().all(|&v| v == 255));
    }

    #[test]
    fn rendering_is_deterministic() {
        let g = grid(7, 7, 0.4);
        let draw = || {
            let f = Figure::new()
                .row(vec![MapPanel::damage("t", &g)], 4)
                .render();
            crate::export::encode_png(&f.to_image().expect("renders"))
        };
        assert_eq!(draw(), draw());
    }
}
