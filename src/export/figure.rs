//! Multi-row heatmap figures: a caption of a few text lines over rows of [`HeatmapPng`] panels.
//!
//! [`render_heatmaps`](super::png::render_heatmaps) lays panels out side by side; a wide grid (the
//! unrolled edge ring) next to two round faces would make a very wide image, so figures stack rows of
//! panels instead. The result keeps the [`MapPlacement`] of every panel so callers and tests can find
//! the pixel of any cell.

use super::font;
use super::png::{
    render_heatmaps_placed, HeatmapPng, MapPlacement, RgbImage, BACKGROUND, FONT_SCALE, INK, MARGIN,
};

/// Extra space between caption lines (pixels).
const LINE_GAP: u32 = 4;

/// A figure being assembled: caption lines, then rows of panels, each row with its own cell scale.
#[derive(Debug, Clone, Default)]
pub struct Figure<'a> {
    caption: Vec<String>,
    rows: Vec<(Vec<HeatmapPng<'a>>, u32)>,
}

impl<'a> Figure<'a> {
    /// An empty figure.
    pub fn new() -> Self {
        Figure::default()
    }

    /// Adds a caption line (drawn above the panels, in order).
    pub fn caption(mut self, line: impl Into<String>) -> Self {
        self.caption.push(line.into());
        self
    }

    /// Adds a row of panels drawn at `scale_px_per_cell` pixels per cell; an empty row is skipped.
    pub fn row(mut self, panels: Vec<HeatmapPng<'a>>, scale_px_per_cell: u32) -> Self {
        if !panels.is_empty() {
            self.rows.push((panels, scale_px_per_cell));
        }
        self
    }

    /// Draws the figure; the placements list every panel of every row, top row first.
    pub fn render(&self) -> (RgbImage, Vec<MapPlacement>) {
        let line = font::line_height(FONT_SCALE) + LINE_GAP;
        let caption_h = if self.caption.is_empty() {
            0
        } else {
            MARGIN + line * self.caption.len() as u32
        };
        let caption_w = self
            .caption
            .iter()
            .map(|l| font::text_width(l, FONT_SCALE) + 2 * MARGIN)
            .max()
            .unwrap_or(0);
        let rendered: Vec<(RgbImage, Vec<MapPlacement>)> = self
            .rows
            .iter()
            .map(|(panels, scale)| render_heatmaps_placed(panels, *scale))
            .collect();
        let width = rendered
            .iter()
            .map(|(img, _)| img.width)
            .chain([caption_w, 2 * MARGIN])
            .max()
            .unwrap_or(1);
        let height =
            (caption_h + rendered.iter().map(|(img, _)| img.height).sum::<u32>()).max(2 * MARGIN);
        let mut out = RgbImage::new(width, height, BACKGROUND);
        for (i, text) in self.caption.iter().enumerate() {
            out.text(MARGIN, MARGIN + i as u32 * line, text, INK);
        }
        let mut placements = Vec::new();
        let mut y = caption_h;
        for (img, places) in &rendered {
            out.paste(img, 0, y);
            placements.extend(places.iter().map(|p| p.offset(0, y)));
            y += img.height;
        }
        (out, placements)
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

    fn panel(g: &Grid) -> HeatmapPng<'_> {
        HeatmapPng {
            title: "t",
            grid: g,
            map: ColorMap::Damage,
            range: (0.0, 1.0),
            unit_label: "",
        }
    }

    #[test]
    fn rows_stack_and_placements_point_at_cells() {
        let (a, b, c) = (grid(5, 5, 0.2), grid(4, 4, 0.6), grid(20, 2, 0.9));
        let (img, places) = Figure::new()
            .caption("Caption")
            .row(vec![panel(&a), panel(&b)], 3)
            .row(vec![panel(&c)], 2)
            .render();
        assert_eq!(places.len(), 3);
        assert!(
            places[2].y > places[0].y + 15,
            "second row is below the first"
        );
        for (p, v) in places.iter().zip([0.2, 0.6, 0.9]) {
            let (x, y) = p.cell_pixel(p.cols - 1, 0);
            assert_eq!(img.pixel(x, y), Some(ColorMap::Damage.rgb(v)));
            let (x, y) = p.cell_pixel(0, p.rows - 1);
            assert_eq!(
                img.pixel(x + p.scale - 1, y + p.scale - 1),
                Some(ColorMap::Damage.rgb(v))
            );
        }
        // The caption's first letter is ink on the top-left.
        let lit =
            (0..12).any(|dx| (0..14).any(|dy| img.pixel(MARGIN + dx, MARGIN + dy) == Some(INK)));
        assert!(lit);
    }

    #[test]
    fn empty_figure_is_a_small_blank_image() {
        let (img, places) = Figure::new().render();
        assert!(places.is_empty());
        assert_eq!((img.width, img.height), (2 * MARGIN, 2 * MARGIN));
    }
}
