//! Episode videos: the first-person and top-down views (and, for an agent with learned
//! perception, its current map) side by side over a caption strip (instruction, simulated
//! time, return), written as an animated GIF.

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

/// Writes frames of `panels * size` x `size + STRIP` pixels into a GIF.
pub struct GifWriter {
    encoder: gif::Encoder<BufWriter<File>>,
    size: usize,
    panels: usize,
    frame: Vec<u8>,
    /// Centiseconds each frame is shown.
    delay: u16,
}

impl GifWriter {
    /// A GIF at `path` for `panels` views of `size` x `size` pixels side by side, each frame
    /// shown `delay` cs.
    pub fn create(path: &Path, size: usize, panels: usize, delay: u16) -> Result<GifWriter> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
        let file = File::create(path).with_context(|| format!("creating {}", path.display()))?;
        let (w, h) = (panels * size, size + STRIP);
        let mut encoder = gif::Encoder::new(BufWriter::new(file), w as u16, h as u16, &[])?;
        encoder.set_repeat(gif::Repeat::Infinite)?;
        Ok(GifWriter {
            encoder,
            size,
            panels,
            frame: vec![0; w * h * 3],
            delay,
        })
    }

    /// Adds one frame from the panels' RGB images (`size` x `size` each, as many as the
    /// writer was created for) and a caption.
    pub fn push(&mut self, views: &[&[u8]], caption: &str) -> Result<()> {
        let (s, w) = (self.size, self.panels * self.size);
        anyhow::ensure!(
            views.len() == self.panels,
            "{} views for {} panels",
            views.len(),
            self.panels
        );
        self.frame.fill(24);
        for y in 0..s {
            let row = (y * w) * 3;
            for (p, view) in views.iter().enumerate() {
                self.frame[row + p * s * 3..row + (p + 1) * s * 3]
                    .copy_from_slice(&view[y * s * 3..(y + 1) * s * 3]);
            }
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

/// Draws an abstract state (`levels`' encoding of a square grid) as a `size` x `size` RGB map
/// in the top-down view's colours: walls grey, floor dark, targets red, boxes olive (green on
/// a target), the walker blue.
pub fn abstract_map(state: &[u8], size: usize) -> Vec<u8> {
    use mujoban_levels::{CHANNELS, Channel};
    let cells = state.len() / CHANNELS;
    let n = (cells as f64).sqrt() as usize;
    let mut out = vec![24u8; size * size * 3];
    if n == 0 {
        return out;
    }
    let has = |cell: usize, ch: Channel| state[cell * CHANNELS + ch.index()] != 0;
    for y in 0..size {
        for x in 0..size {
            let (r, c) = (y * n / size, x * n / size);
            let cell = r * n + c;
            // Position inside the cell, 0..1, for the inset of pads, boxes and the walker.
            let (fy, fx) = (
                (y * n) as f32 / size as f32 - r as f32,
                (x * n) as f32 / size as f32 - c as f32,
            );
            let inset = |m: f32| fx > m && fx < 1.0 - m && fy > m && fy < 1.0 - m;
            let colour = if has(cell, Channel::Player) && inset(0.3) {
                [40, 90, 255]
            } else if has(cell, Channel::Box) && inset(0.1) {
                if has(cell, Channel::Target) {
                    [0, 200, 0]
                } else {
                    [173, 179, 60]
                }
            } else if has(cell, Channel::Target) && inset(0.05) {
                [200, 0, 0]
            } else if has(cell, Channel::Wall) {
                [128, 128, 128]
            } else {
                [48, 48, 48]
            };
            out[(y * size + x) * 3..(y * size + x) * 3 + 3].copy_from_slice(&colour);
        }
    }
    out
}
