//! SVG → pixels with resvg/tiny-skia, using only the embedded DejaVu Sans Mono.
//!
//! Every picture pdimpact writes goes through here: the run figures (`damage.png`, `delamination.png`,
//! the comparison pictures and the explorer's export maps), the sweep plot and the explorer
//! screenshots. The font database holds nothing but the two embedded DejaVu Sans Mono faces (see
//! `assets/DejaVu-LICENSE`), so the same SVG gives the same pixels on every machine, whatever fonts are
//! installed.

use std::sync::{Arc, OnceLock};

use resvg::{tiny_skia, usvg};

use super::png::RgbImage;

/// The font family every text element uses (the only family the rasteriser knows).
pub const FONT_FAMILY: &str = "DejaVu Sans Mono";
/// DejaVu Sans Mono metrics in em: advance width of every glyph (1233/2048).
pub const ADVANCE_EM: f32 = 0.602;
/// DejaVu Sans Mono ascent in em (1901/2048).
pub const ASCENT_EM: f32 = 0.928;
/// DejaVu Sans Mono descent in em (483/2048).
pub const DESCENT_EM: f32 = 0.236;

/// DejaVu Sans Mono, regular and bold.
const FONT_REGULAR: &[u8] = include_bytes!("../../assets/DejaVuSansMono.ttf");
const FONT_BOLD: &[u8] = include_bytes!("../../assets/DejaVuSansMono-Bold.ttf");

/// What can go wrong turning an SVG into pixels.
#[derive(Debug, thiserror::Error)]
pub enum RasterError {
    /// The SVG did not parse.
    #[error("invalid SVG: {0}")]
    Svg(#[from] usvg::Error),
    /// The SVG's size is zero or too large for a pixmap.
    #[error("cannot rasterise an SVG of {width} × {height} px")]
    Size {
        /// Width in pixels.
        width: f32,
        /// Height in pixels.
        height: f32,
    },
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Encode(String),
}

/// Renders an SVG at its own pixel size into a premultiplied RGBA pixmap.
pub fn svg_to_pixmap(svg: &str) -> Result<tiny_skia::Pixmap, RasterError> {
    let options = usvg::Options {
        font_family: FONT_FAMILY.to_owned(),
        fontdb: font_database(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options)?;
    let size = tree.size();
    let int_size = size.to_int_size();
    let mut pixmap =
        tiny_skia::Pixmap::new(int_size.width(), int_size.height()).ok_or(RasterError::Size {
            width: size.width(),
            height: size.height(),
        })?;
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    Ok(pixmap)
}

/// Rasterises an SVG to RGBA PNG bytes at its own pixel size (screenshots, the sweep plot).
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>, RasterError> {
    svg_to_pixmap(svg)?
        .encode_png()
        .map_err(|e| RasterError::Encode(e.to_string()))
}

/// Rasterises an SVG to an 8-bit RGB image, composited over `background` (figures, which are opaque:
/// RGB PNGs are a quarter smaller than RGBA ones and read the same everywhere).
pub fn svg_to_rgb(svg: &str, background: [u8; 3]) -> Result<RgbImage, RasterError> {
    let pixmap = svg_to_pixmap(svg)?;
    let mut image = RgbImage::new(pixmap.width(), pixmap.height(), background);
    for (out, p) in image.pixels.chunks_exact_mut(3).zip(pixmap.pixels()) {
        // Premultiplied source over the background: out = src + (1 − α)·bg.
        let keep = 255 - u16::from(p.alpha());
        let over = |src: u8, bg: u8| (u16::from(src) + (keep * u16::from(bg) + 127) / 255) as u8;
        out[0] = over(p.red(), out[0]);
        out[1] = over(p.green(), out[1]);
        out[2] = over(p.blue(), out[2]);
    }
    Ok(image)
}

/// Width in pixels of `text` set in the embedded monospace font at `font_size` px.
pub fn text_width(text: &str, font_size: f32) -> f32 {
    text.chars().count() as f32 * ADVANCE_EM * font_size
}

/// The embedded fonts, loaded once.
fn font_database() -> Arc<usvg::fontdb::Database> {
    static DATABASE: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DATABASE
        .get_or_init(|| {
            let mut db = usvg::fontdb::Database::new();
            db.load_font_data(FONT_REGULAR.to_vec());
            db.load_font_data(FONT_BOLD.to_vec());
            db.set_monospace_family(FONT_FAMILY);
            Arc::new(db)
        })
        .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    const SQUARE: &str = r##"<svg xmlns="http://www.w3.org/2000/svg" width="4" height="2"><rect width="2" height="2" fill="#ff0000"/></svg>"##;

    #[test]
    fn rgb_composites_transparent_pixels_over_the_background() {
        let img = svg_to_rgb(SQUARE, [10, 20, 30]).expect("renders");
        assert_eq!((img.width, img.height), (4, 2));
        assert_eq!(img.pixel(0, 0), Some([255, 0, 0]));
        assert_eq!(img.pixel(3, 1), Some([10, 20, 30]));
    }

    #[test]
    fn bad_svg_and_empty_size_are_errors() {
        assert!(matches!(svg_to_png("<svg"), Err(RasterError::Svg(_))));
        let empty = r#"<svg xmlns="http://www.w3.org/2000/svg" width="0" height="0"/>"#;
        assert!(svg_to_png(empty).is_err());
    }

    #[test]
    fn text_is_drawn_with_the_embedded_font() {
        let svg = format!(
            r##"<svg xmlns="http://www.w3.org/2000/svg" width="40" height="20"><text x="2" y="15" font-family="{FONT_FAMILY}" font-size="14" fill="#000000">Ab</text></svg>"##
        );
        let img = svg_to_rgb(&svg, [255, 255, 255]).expect("renders");
        let inked = img.pixels.chunks(3).filter(|p| p[0] < 128).count();
        assert!(inked > 10, "glyphs were drawn ({inked} dark pixels)");
    }
}
