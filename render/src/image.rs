//! An owned RGB image, PNG files, and the image comparison golden tests use.

use std::fs::File;
use std::io::{BufReader, BufWriter};
use std::path::Path;

use crate::error::{Error, Result};

/// An 8-bit RGB image, rows top to bottom, `pixels.len() == width * height * 3`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// RGB bytes, row-major from the top-left corner.
    pub pixels: Vec<u8>,
}

/// How much two images of the same size differ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageDiff {
    /// Mean absolute difference per channel, in 0..=255.
    pub mean_abs: f64,
    /// Largest absolute difference of any channel.
    pub max_abs: u8,
    /// Fraction of pixels with some channel differing by more than the threshold given.
    pub fraction_over: f64,
}

impl Image {
    /// Image `index` of a `[B, height, width, 3]` batch.
    pub fn from_batch(frames: &[u8], index: usize, width: u32, height: u32) -> Image {
        let n = (width * height * 3) as usize;
        Image {
            width,
            height,
            pixels: frames[index * n..(index + 1) * n].to_vec(),
        }
    }

    /// The RGB value at column `x`, row `y`.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = ((y * self.width + x) * 3) as usize;
        [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]]
    }

    /// Writes the image as an 8-bit RGB PNG.
    pub fn save_png(&self, path: &Path) -> Result<()> {
        let fail = |reason: String| Error::ImageFile {
            path: path.to_path_buf(),
            reason,
        };
        let file = File::create(path).map_err(|e| fail(e.to_string()))?;
        let mut encoder = png::Encoder::new(BufWriter::new(file), self.width, self.height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| fail(e.to_string()))?;
        writer
            .write_image_data(&self.pixels)
            .map_err(|e| fail(e.to_string()))?;
        writer.finish().map_err(|e| fail(e.to_string()))
    }

    /// Reads an 8-bit RGB or RGBA PNG (alpha is dropped).
    pub fn load_png(path: &Path) -> Result<Image> {
        let fail = |reason: String| Error::ImageFile {
            path: path.to_path_buf(),
            reason,
        };
        let file = File::open(path).map_err(|e| fail(e.to_string()))?;
        let mut reader = png::Decoder::new(BufReader::new(file))
            .read_info()
            .map_err(|e| fail(e.to_string()))?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| fail("image too large".into()))?;
        let mut buf = vec![0; size];
        let info = reader.next_frame(&mut buf).map_err(|e| fail(e.to_string()))?;
        if info.bit_depth != png::BitDepth::Eight {
            return Err(fail(format!("bit depth {:?}, expected 8", info.bit_depth)));
        }
        let pixels = match info.color_type {
            png::ColorType::Rgb => buf[..info.buffer_size()].to_vec(),
            png::ColorType::Rgba => buf[..info.buffer_size()]
                .chunks_exact(4)
                .flat_map(|p| [p[0], p[1], p[2]])
                .collect(),
            other => return Err(fail(format!("colour type {other:?}, expected RGB"))),
        };
        Ok(Image {
            width: info.width,
            height: info.height,
            pixels,
        })
    }

    /// Compares with `other` (same size), counting pixels with a channel off by more than
    /// `threshold`.
    pub fn diff(&self, other: &Image, threshold: u8) -> ImageDiff {
        assert_eq!(
            (self.width, self.height),
            (other.width, other.height),
            "image sizes differ"
        );
        let mut sum = 0u64;
        let mut max_abs = 0u8;
        let mut over = 0usize;
        for (a, b) in self.pixels.chunks_exact(3).zip(other.pixels.chunks_exact(3)) {
            let mut worst = 0u8;
            for k in 0..3 {
                let d = a[k].abs_diff(b[k]);
                sum += d as u64;
                worst = worst.max(d);
            }
            max_abs = max_abs.max(worst);
            over += (worst > threshold) as usize;
        }
        let n = (self.width * self.height) as f64;
        ImageDiff {
            mean_abs: sum as f64 / (3.0 * n),
            max_abs,
            fraction_over: over as f64 / n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_and_diff() {
        let mut img = Image {
            width: 3,
            height: 2,
            pixels: (0..18).map(|v| v * 10).collect(),
        };
        let path = std::env::temp_dir().join(format!("mujoban-render-{}.png", std::process::id()));
        img.save_png(&path).unwrap();
        let back = Image::load_png(&path).unwrap();
        std::fs::remove_file(&path).ok();
        assert_eq!(back, img);
        assert_eq!(img.pixel(2, 1), [150, 160, 170]);
        img.pixels[0] = 30;
        let d = back.diff(&img, 10);
        assert_eq!(d.max_abs, 30);
        assert!((d.fraction_over - 1.0 / 6.0).abs() < 1e-12);
        assert!((d.mean_abs - 30.0 / 18.0).abs() < 1e-12);
    }
}
