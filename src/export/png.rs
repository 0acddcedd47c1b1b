//! 8-bit RGB images and their PNG encoding: what the figures are rasterised into
//! ([`super::raster::svg_to_rgb`]) and how they are written (atomically, [`write_png`]).

use std::io::{self, Write};
use std::path::Path;

use crate::atomic::write_atomic_with;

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

    fn index(&self, x: u32, y: u32) -> Option<usize> {
        (x < self.width && y < self.height)
            .then(|| (y as usize * self.width as usize + x as usize) * 3)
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

/// Encodes `img` as an 8-bit RGB PNG in memory.
///
/// # Panics
/// If `img` is empty or its pixel buffer does not match its size; [`encode_png_to`] reports that as an
/// error instead. Images from [`super::raster::svg_to_rgb`] are always valid.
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

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> RgbImage {
        let mut img = RgbImage::new(3, 2, [255, 255, 255]);
        img.set_pixel(1, 0, [10, 20, 30]);
        img.set_pixel(9, 9, [0, 0, 0]); // outside: ignored
        img
    }

    #[test]
    fn png_round_trips_through_the_decoder() {
        let img = sample();
        let bytes = encode_png(&img);
        let decoder = png::Decoder::new(io::Cursor::new(bytes));
        let mut reader = decoder.read_info().expect("png header");
        let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
        let info = reader.next_frame(&mut buf).expect("png frame");
        assert_eq!((info.width, info.height), (3, 2));
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        assert_eq!(&buf[..info.buffer_size()], &img.pixels[..]);
        assert_eq!(img.pixel(1, 0), Some([10, 20, 30]));
        assert_eq!(img.pixel(3, 0), None);
    }

    #[test]
    fn write_png_writes_a_decodable_file() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("map.png");
        write_png(&path, &sample()).expect("write png");
        let bytes = std::fs::read(&path).expect("read back");
        assert_eq!(bytes, encode_png(&sample()));
    }

    #[test]
    fn invalid_images_are_rejected() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("bad.png");
        let empty = RgbImage::new(0, 5, [255; 3]);
        assert_eq!(
            write_png(&path, &empty).expect_err("empty").kind(),
            io::ErrorKind::InvalidInput
        );
        let short = RgbImage {
            pixels: vec![0; 5],
            ..RgbImage::new(2, 2, [255; 3])
        };
        assert!(encode_png_to(Vec::new(), &short).is_err());
        assert!(!path.exists());
    }
}
