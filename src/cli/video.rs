//! Episode videos: the first-person and top-down views side by side over a caption strip
//! (instruction, simulated time, return), written as an animated GIF.

use anyhow::{Context, Result};
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Height of the caption strip, pixels.
const STRIP: usize = 14;
/// Font scale: glyphs are 3x5 cells of this many pixels.
const SCALE: usize = 2;

/// Glyphs of a 3x5 pixel font: each row is three bits, most significant on the left.
fn glyph(c: char) -> [u8; 5] {
    match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 3, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 2, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        'A' => [2, 5, 7, 5, 5],
        'D' => [6, 5, 5, 5, 6],
        'E' => [7, 4, 6, 4, 7],
        'L' => [4, 4, 4, 4, 7],
        'N' => [5, 7, 7, 7, 5],
        'O' => [7, 5, 5, 5, 7],
        'R' => [6, 5, 6, 5, 5],
        'S' => [7, 4, 7, 1, 7],
        'T' => [7, 2, 2, 2, 2],
        'V' => [5, 5, 5, 5, 2],
        'W' => [5, 5, 5, 7, 5],
        'Y' => [5, 5, 2, 2, 2],
        '.' => [0, 0, 0, 0, 2],
        ':' => [0, 2, 0, 2, 0],
        '-' => [0, 0, 7, 0, 0],
        '+' => [0, 2, 7, 2, 0],
        _ => [0; 5],
    }
}

/// Writes frames of `2 * size` x `size + STRIP` pixels into a GIF.
pub struct GifWriter {
    encoder: gif::Encoder<BufWriter<File>>,
    size: usize,
    frame: Vec<u8>,
    /// Centiseconds each frame is shown.
    delay: u16,
}

impl GifWriter {
    /// A GIF at `path` for views of `size` x `size` pixels, each frame shown `delay` cs.
    pub fn create(path: &Path, size: usize, delay: u16) -> Result<GifWriter> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let (w, h) = (2 * size, size + STRIP);
        let mut encoder = gif::Encoder::new(BufWriter::new(file), w as u16, h as u16, &[])?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        Ok(GifWriter {
            encoder,
            size,
            frame: vec![0; w * h * 3],
            delay,
        })
    }

    /// Adds one frame from two RGB images of `size` x `size` and a caption.
    pub fn push(&mut self, ego: &[u8], top: &[u8], caption: &str) -> Result<()> {
        let (s, w) = (self.size, 2 * self.size);
        self.frame.fill(24);
        for y in 0..s {
            let row = (y * w) * 3;
            self.frame[row..row + s * 3].copy_from_slice(&ego[y * s * 3..(y + 1) * s * 3]);
            self.frame[row + s * 3..row + 2 * s * 3].copy_from_slice(&top[y * s * 3..(y + 1) * s * 3]);
        }
        let mut x0 = 4;
        for c in caption.chars() {
            for (gy, bits) in glyph(c.to_ascii_uppercase()).iter().enumerate() {
                for gx in 0..3 {
                    if bits >> (2 - gx) & 1 == 1 {
                        for dy in 0..SCALE {
                            for dx in 0..SCALE {
                                let (x, y) = (x0 + gx * SCALE + dx, s + 2 + gy * SCALE + dy);
                                if x < w {
                                    let i = (y * w + x) * 3;
                                    self.frame[i..i + 3].copy_from_slice(&[240, 240, 240]);
                                }
                            }
                        }
                    }
                }
            }
            x0 += 4 * SCALE;
        }
        let mut frame = gif::Frame::from_rgb_speed(w as u16, (s + STRIP) as u16, &self.frame, 20);
        frame.delay = self.delay;
        self.encoder.write_frame(&frame)?;
        Ok(())
    }
}
