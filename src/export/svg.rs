//! A small SVG writer for the figures: rectangles, lines, text and embedded PNG images in pixel
//! coordinates, with the embedded font's family on every text element (see [`super::raster`]).

use std::borrow::Cow;
use std::fmt::Write as _;

use base64::Engine as _;

use super::raster::FONT_FAMILY;

/// Horizontal alignment of a text element at its `x`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// `x` is the left end of the text.
    Start,
    /// `x` is the middle of the text.
    Middle,
    /// `x` is the right end of the text.
    End,
}

impl Anchor {
    fn attribute(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// An SVG document being written, `width × height` pixels on an opaque background.
#[derive(Debug, Clone)]
pub struct Svg {
    out: String,
}

impl Svg {
    /// A document of the given size filled with `background`.
    pub fn new(width: u32, height: u32, background: [u8; 3]) -> Self {
        let mut out = String::new();
        let _ = write!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" viewBox="0 0 {width} {height}" font-family="{FONT_FAMILY}">"#
        );
        let _ = write!(
            out,
            r#"<rect width="{width}" height="{height}" fill="{}"/>"#,
            hex(background)
        );
        Svg { out }
    }

    /// A filled rectangle with crisp edges.
    pub fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, fill: [u8; 3]) {
        let _ = write!(
            self.out,
            r#"<rect x="{x}" y="{y}" width="{w}" height="{h}" fill="{}" shape-rendering="crispEdges"/>"#,
            hex(fill)
        );
    }

    /// A rectangle outline of stroke width 1 drawn just outside the pixel box (x, y, w, h).
    pub fn frame(&mut self, x: f32, y: f32, w: f32, h: f32, stroke: [u8; 3]) {
        let _ = write!(
            self.out,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="{}" stroke-width="1" shape-rendering="crispEdges"/>"#,
            x - 0.5,
            y - 0.5,
            w + 1.0,
            h + 1.0,
            hex(stroke)
        );
    }

    /// A straight line of the given width.
    pub fn line(
        &mut self,
        (x1, y1): (f32, f32),
        (x2, y2): (f32, f32),
        stroke: [u8; 3],
        width: f32,
    ) {
        let _ = write!(
            self.out,
            r#"<line x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}" stroke="{}" stroke-width="{width}"/>"#,
            hex(stroke)
        );
    }

    /// A filled polygon (e.g. an arrow head).
    pub fn polygon(&mut self, points: &[(f32, f32)], fill: [u8; 3]) {
        let pts: Vec<String> = points.iter().map(|(x, y)| format!("{x},{y}")).collect();
        let _ = write!(
            self.out,
            r#"<polygon points="{}" fill="{}"/>"#,
            pts.join(" "),
            hex(fill)
        );
    }

    /// Text with its baseline at `y`, `size` pixels high (the font size), aligned at `x` by `anchor`.
    pub fn text(&mut self, x: f32, y: f32, size: f32, anchor: Anchor, fill: [u8; 3], text: &str) {
        let _ = write!(
            self.out,
            r#"<text x="{x}" y="{y}" font-size="{size}" text-anchor="{}" fill="{}">{}</text>"#,
            anchor.attribute(),
            hex(fill),
            escape(text)
        );
    }

    /// Text turned 90° anticlockwise (reading upwards), centred on (x, y) along its length, with its
    /// baseline through x.
    pub fn text_vertical(&mut self, x: f32, y: f32, size: f32, fill: [u8; 3], text: &str) {
        let _ = write!(
            self.out,
            r#"<text x="0" y="0" transform="translate({x} {y}) rotate(-90)" font-size="{size}" text-anchor="middle" fill="{}">{}</text>"#,
            hex(fill),
            escape(text)
        );
    }

    /// A PNG image stretched to (x, y, w, h) with nearest-neighbour sampling, so each source pixel
    /// becomes a sharp block of one colour.
    pub fn png_image(&mut self, x: f32, y: f32, w: f32, h: f32, png: &[u8]) {
        let data = base64::engine::general_purpose::STANDARD.encode(png);
        let _ = write!(
            self.out,
            r#"<image x="{x}" y="{y}" width="{w}" height="{h}" preserveAspectRatio="none" image-rendering="optimizeSpeed" href="data:image/png;base64,{data}"/>"#
        );
    }

    /// Close the `<svg>` element and return the document's text.
    pub fn finish(mut self) -> String {
        self.out.push_str("</svg>");
        self.out
    }
}

/// `#rrggbb`.
pub fn hex([r, g, b]: [u8; 3]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Escapes XML special characters (text and attribute values of the SVG and VTK files); borrows when
/// there is nothing to escape.
pub fn escape(text: &str) -> Cow<'_, str> {
    if !text.contains(['&', '<', '>', '"', '\'']) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    Cow::Owned(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documents_escape_text_and_close() {
        let mut svg = Svg::new(10, 5, [255, 255, 255]);
        svg.text(1.0, 4.0, 3.0, Anchor::End, [0, 0, 0], "a<b & \"c\"");
        let s = svg.finish();
        assert!(s.starts_with("<svg "));
        assert!(s.ends_with("</svg>"));
        assert!(s.contains(r#"text-anchor="end""#));
        assert!(s.contains(">a&lt;b &amp; &quot;c&quot;</text>"));
        assert!(s.contains(FONT_FAMILY));
    }
}
