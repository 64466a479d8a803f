//! An 8-bit sRGB image and its PNG encoding.

use crate::error::RenderError;
use std::path::Path;

/// An RGB image, row-major from the top-left, 3 bytes per pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// `width · height · 3` bytes.
    pub rgb: Vec<u8>,
}

impl Image {
    /// A `width × height` image filled with `rgb`.
    pub fn filled(width: u32, height: u32, rgb: [u8; 3]) -> Image {
        let n = width as usize * height as usize;
        let mut data = Vec::with_capacity(n * 3);
        for _ in 0..n {
            data.extend_from_slice(&rgb);
        }
        Image {
            width,
            height,
            rgb: data,
        }
    }

    /// Pixel at `(x, y)`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = (y as usize * self.width as usize + x as usize) * 3;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Number of pixels that differ from `background`.
    pub fn count_not(&self, background: [u8; 3]) -> usize {
        self.rgb
            .chunks_exact(3)
            .filter(|p| *p != background)
            .count()
    }

    /// Mean absolute difference per channel to `other`, in [0, 255]; `None` when the sizes
    /// differ.
    pub fn mean_abs_difference(&self, other: &Image) -> Option<f64> {
        if self.width != other.width || self.height != other.height {
            return None;
        }
        let s: u64 = self
            .rgb
            .iter()
            .zip(&other.rgb)
            .map(|(a, b)| a.abs_diff(*b) as u64)
            .sum();
        Some(s as f64 / self.rgb.len().max(1) as f64)
    }

    /// The PNG encoding (8-bit RGB, default compression; deterministic bytes).
    pub fn to_png(&self) -> Result<Vec<u8>, RenderError> {
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let err = |e: png::EncodingError| RenderError::Png {
                path: "<memory>".into(),
                reason: e.to_string(),
            };
            let mut w = enc.write_header().map_err(err)?;
            w.write_image_data(&self.rgb).map_err(err)?;
            w.finish().map_err(err)?;
        }
        Ok(out)
    }

    /// Tiles equally sized `images` into a grid of `columns` (row by row), with a `gap_px`
    /// border of `background_rgb` around and between them. `None` when `images` is empty,
    /// `columns` is zero or the sizes differ.
    pub fn tile(
        images: &[Image],
        columns: usize,
        gap_px: u32,
        background_rgb: [u8; 3],
    ) -> Option<Image> {
        let first = images.first()?;
        if columns == 0
            || images
                .iter()
                .any(|i| (i.width, i.height) != (first.width, first.height))
        {
            return None;
        }
        let rows = images.len().div_ceil(columns);
        let (w, h) = (first.width, first.height);
        let width = columns as u32 * (w + gap_px) + gap_px;
        let height = rows as u32 * (h + gap_px) + gap_px;
        let mut out = Image::filled(width, height, background_rgb);
        for (k, img) in images.iter().enumerate() {
            let x0 = gap_px + (k % columns) as u32 * (w + gap_px);
            let y0 = gap_px + (k / columns) as u32 * (h + gap_px);
            for y in 0..h {
                let src = (y * w * 3) as usize;
                let dst = (((y0 + y) * width + x0) * 3) as usize;
                out.rgb[dst..dst + (w * 3) as usize]
                    .copy_from_slice(&img.rgb[src..src + (w * 3) as usize]);
            }
        }
        Some(out)
    }

    /// Writes the PNG to `path`.
    pub fn save_png(&self, path: &Path) -> Result<(), RenderError> {
        let bytes = self.to_png()?;
        std::fs::write(path, bytes).map_err(|e| RenderError::Png {
            path: path.display().to_string(),
            reason: e.to_string(),
        })
    }

    /// Decodes an 8-bit RGB or RGBA PNG (alpha dropped).
    pub fn from_png(bytes: &[u8], what: &str) -> Result<Image, RenderError> {
        let err = |reason: String| RenderError::Png {
            path: what.into(),
            reason,
        };
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = dec.read_info().map_err(|e| err(e.to_string()))?;
        let mut buf = vec![
            0;
            reader
                .output_buffer_size()
                .ok_or_else(|| err("image too large".into()))?
        ];
        let info = reader
            .next_frame(&mut buf)
            .map_err(|e| err(e.to_string()))?;
        if info.bit_depth != png::BitDepth::Eight {
            return Err(err(format!("bit depth {:?}, expected 8", info.bit_depth)));
        }
        let rgb = match info.color_type {
            png::ColorType::Rgb => buf[..info.buffer_size()].to_vec(),
            png::ColorType::Rgba => buf[..info.buffer_size()]
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect(),
            c => return Err(err(format!("colour type {c:?}, expected RGB or RGBA"))),
        };
        Ok(Image {
            width: info.width,
            height: info.height,
            rgb,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_keeps_pixels() {
        let mut im = Image::filled(5, 3, [10, 20, 30]);
        im.rgb[3 * 7] = 200;
        let bytes = im.to_png().unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert_eq!(Image::from_png(&bytes, "x").unwrap(), im);
        assert_eq!(im.count_not([10, 20, 30]), 1);
        assert!(
            Image::from_png(b"nope", "bad.png")
                .unwrap_err()
                .to_string()
                .contains("bad.png")
        );
    }
}
