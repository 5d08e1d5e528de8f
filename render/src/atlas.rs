//! Where each view of a batch goes in the one render target, and how the read-back rows become
//! a `[B, H, W, 3]` array.
//!
//! Views are stacked top to bottom in columns as tall as the adapter allows. At 64 pixels wide
//! a column's rows are exactly 256 bytes, the copy alignment wgpu requires, so the read-back
//! needs no padding. Views are drawn one by one into a view-sized tile and copied here
//! (`renderer.rs`), so a view's place in the atlas never changes its pixels.

use crate::error::{Error, Result};

/// Copy alignment of texture rows in a buffer, bytes (`wgpu::COPY_BYTES_PER_ROW_ALIGNMENT`).
pub const ROW_ALIGNMENT: u32 = 256;

/// The placement of up to `capacity` views of `width` x `height` pixels in one texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AtlasLayout {
    /// View width, pixels.
    pub width: u32,
    /// View height, pixels.
    pub height: u32,
    /// Views the atlas holds.
    pub capacity: usize,
    /// Views per column.
    pub per_column: usize,
    /// Columns.
    pub columns: usize,
    /// Bytes per read-back row: the atlas width times 4, rounded up to 256.
    pub padded_bytes_per_row: u32,
}

impl AtlasLayout {
    /// Lays out `capacity` views in textures of at most `max_dimension` pixels a side.
    pub fn new(width: u32, height: u32, capacity: usize, max_dimension: u32) -> Result<AtlasLayout> {
        let too_large = || Error::BatchTooLarge {
            views: capacity,
            width,
            height,
            max_dimension,
        };
        let per_column = ((max_dimension / height.max(1)) as usize).min(capacity.max(1));
        if per_column == 0 || width > max_dimension {
            return Err(too_large());
        }
        let columns = capacity.max(1).div_ceil(per_column);
        if columns as u64 * width as u64 > max_dimension as u64 {
            return Err(too_large());
        }
        let row_bytes = columns as u32 * width * 4;
        Ok(AtlasLayout {
            width,
            height,
            capacity,
            per_column,
            columns,
            padded_bytes_per_row: row_bytes.div_ceil(ROW_ALIGNMENT) * ROW_ALIGNMENT,
        })
    }

    /// Atlas size in pixels, (width, height).
    pub fn size(&self) -> (u32, u32) {
        (
            self.columns as u32 * self.width,
            self.per_column as u32 * self.height,
        )
    }

    /// Top-left pixel of view `i`.
    pub fn origin(&self, i: usize) -> (u32, u32) {
        (
            (i / self.per_column) as u32 * self.width,
            (i % self.per_column) as u32 * self.height,
        )
    }

    /// Atlas rows that hold the first `views` views (what must be copied back).
    pub fn rows_used(&self, views: usize) -> u32 {
        if views <= self.per_column {
            views as u32 * self.height
        } else {
            self.per_column as u32 * self.height
        }
    }

    /// Bytes of [`rows_used`](Self::rows_used) rows in the read-back buffer.
    pub fn bytes_used(&self, views: usize) -> u64 {
        self.rows_used(views) as u64 * self.padded_bytes_per_row as u64
    }

    /// Copies the first `views` views from read-back RGBA rows into `out`, `[views, H, W, 3]`.
    pub fn unpack(&self, rgba: &[u8], views: usize, out: &mut [u8]) {
        let (w, h) = (self.width as usize, self.height as usize);
        let stride = self.padded_bytes_per_row as usize;
        for (i, image) in out.chunks_exact_mut(w * h * 3).take(views).enumerate() {
            let (x0, y0) = self.origin(i);
            for (r, row) in image.chunks_exact_mut(w * 3).enumerate() {
                let start = (y0 as usize + r) * stride + x0 as usize * 4;
                let src = &rgba[start..start + w * 4];
                for (dst, px) in row.chunks_exact_mut(3).zip(src.chunks_exact(4)) {
                    dst.copy_from_slice(&px[..3]);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_of_64_pixels_stack_in_one_unpadded_column() {
        let l = AtlasLayout::new(64, 64, 64, 8192).unwrap();
        assert_eq!((l.columns, l.per_column, l.padded_bytes_per_row), (1, 64, 256));
        assert_eq!(l.size(), (64, 4096));
        assert_eq!(l.origin(5), (0, 320));
        assert_eq!(l.bytes_used(3), 3 * 64 * 256);
    }

    #[test]
    fn large_batches_wrap_into_columns() {
        let l = AtlasLayout::new(64, 64, 1024, 16384).unwrap();
        assert_eq!((l.columns, l.per_column), (4, 256));
        assert_eq!(l.origin(257), (64, 64));
        assert_eq!(l.rows_used(300), 16384);
        assert!(matches!(
            AtlasLayout::new(64, 64, 1 << 20, 8192),
            Err(Error::BatchTooLarge { .. })
        ));
    }

    #[test]
    fn odd_widths_pad_rows_to_256_bytes() {
        let l = AtlasLayout::new(30, 20, 2, 8192).unwrap();
        assert_eq!(l.padded_bytes_per_row, 256);
        // Two views of 30x20 in one column: view 1 starts at row 20.
        let mut rgba = vec![0u8; 40 * 256];
        rgba[20 * 256 + 4 * 29] = 7; // view 1, row 0, last pixel, red
        rgba[39 * 256] = 9; // view 1, last row, first pixel, red
        let mut out = vec![0u8; 2 * 20 * 30 * 3];
        l.unpack(&rgba, 2, &mut out);
        let view1 = &out[20 * 30 * 3..];
        assert_eq!(view1[29 * 3], 7);
        assert_eq!(view1[19 * 30 * 3], 9);
    }
}
