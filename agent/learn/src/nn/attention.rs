//! The geometry-aware attention frame processor of perception (AGENT.md 4, LEARNING.md 6):
//! for every abstract cell, its centre relative to the walker, tiled over the feature map and
//! concatenated with the pixel coordinates, goes through a small CNN to attention logits;
//! a softmax over the map's positions weights the ResNet features into one vector per cell.
//! All cells run in parallel with shared weights (cells are folded into the batch axis), giving
//! a `[B, C, rows, cols]` map for the ConvLSTM belief.

use burn::module::Module;
use burn::nn::PaddingConfig2d;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::tensor::activation::{relu, softmax};
use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The shape of a [`CellAttention`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CellAttentionConfig {
    /// Abstract grid rows and columns; cells are numbered row-major as in `levels`
    /// (default `[10, 10]`).
    pub grid: [usize; 2],
    /// Channels of the attention CNN's hidden ReLU'd convolutions; a convolution to one logit
    /// follows (default `[16, 16]`).
    pub hidden: Vec<usize>,
    /// Square kernel of every convolution of the attention CNN, odd (default 3; 1 makes it a
    /// per-pixel MLP, about 9 times cheaper).
    pub kernel: usize,
}

impl Default for CellAttentionConfig {
    fn default() -> Self {
        Self {
            grid: [mujoban_levels::difficulty::PADDED_SIZE; 2],
            hidden: vec![16, 16],
            kernel: 3,
        }
    }
}

impl CellAttentionConfig {
    /// Number of abstract cells, `rows * cols`.
    pub fn cells(&self) -> usize {
        self.grid[0] * self.grid[1]
    }

    /// Validates the config and builds the processor on `device`.
    pub fn init(&self, device: &Device) -> Result<CellAttention> {
        if self.grid.contains(&0) || self.hidden.contains(&0) || self.kernel.is_multiple_of(2) {
            return Err(Error::Config {
                field: "attention",
                value: format!(
                    "grid {:?}, hidden {:?}, kernel {}",
                    self.grid, self.hidden, self.kernel
                ),
                reason: "sizes must be positive and the kernel odd",
            });
        }
        let (k, pad) = (self.kernel, self.kernel / 2);
        let mut convs = Vec::with_capacity(self.hidden.len() + 1);
        let mut cin = 4; // (dx, dy) of the cell, (u, v) of the pixel
        let layers = self.hidden.len() + 1;
        for (i, &c) in self.hidden.iter().chain(&[1]).enumerate() {
            convs.push(
                Conv2dConfig::new([cin, c], [k, k])
                    .with_padding(PaddingConfig2d::Explicit(pad, pad, pad, pad))
                    // The last layer's output is a logit of the softmax over positions, where a
                    // bias cancels: it would be a parameter with no gradient.
                    .with_bias(i + 1 < layers)
                    .init(device),
            );
            cin = c;
        }
        Ok(CellAttention {
            convs,
            grid: self.grid,
        })
    }
}

/// The attention frame processor built by [`CellAttentionConfig::init`].
#[derive(Module, Debug)]
pub struct CellAttention {
    convs: Vec<Conv2d>,
    grid: [usize; 2],
}

impl CellAttention {
    /// One feature vector per abstract cell, as a map.
    ///
    /// # Shapes
    /// - `features`: `[B, C, H, W]` (e.g. [`ResNet::features`](super::ResNet::features))
    /// - `relative`: `[B, rows * cols, 2]`, each cell's centre in the walker's frame (see
    ///   [`relative_cell_coords`])
    /// - output: `[B, C, rows, cols]`
    pub fn forward(&self, features: Tensor<4>, relative: Tensor<3>) -> Tensor<4> {
        self.forward_with_weights(features, relative).0
    }

    /// [`forward`](Self::forward) and the attention weights `[B, rows * cols, H, W]` (each
    /// cell's sum to one), for inspection.
    pub fn forward_with_weights(&self, features: Tensor<4>, relative: Tensor<3>) -> (Tensor<4>, Tensor<4>) {
        self.forward_with_prior(features, relative, None)
    }

    /// [`forward_with_weights`](Self::forward_with_weights) with `prior` logits `[B, rows *
    /// cols, H * W]` added to the CNN's before the softmax (e.g. where the camera projects each
    /// cell), so the CNN learns a correction to a geometric guess instead of the whole map.
    pub fn forward_with_prior(
        &self,
        features: Tensor<4>,
        relative: Tensor<3>,
        prior: Option<Tensor<3>>,
    ) -> (Tensor<4>, Tensor<4>) {
        let [b, c, h, w] = features.dims();
        let [rows, cols] = self.grid;
        let k = rows * cols;
        let device = features.device();
        let cells = relative.reshape([b * k, 2, 1, 1]).expand([b * k, 2, h, w]);
        let pixels = pixel_coords(h, w, &device)
            .unsqueeze_dim::<4>(0)
            .expand([b * k, 2, h, w]);
        let mut x = Tensor::cat(vec![cells, pixels], 1); // [B K, 4, H, W]
        let last = self.convs.len() - 1;
        for (i, conv) in self.convs.iter().enumerate() {
            x = conv.forward(x);
            if i < last {
                x = relu(x);
            }
        }
        let mut logits = x.reshape([b, k, h * w]);
        if let Some(prior) = prior {
            logits = logits + prior;
        }
        let weights = softmax(logits, 2); // [B, K, H W]
        let flat = features.reshape([b, c, h * w]).swap_dims(1, 2); // [B, H W, C]
        let per_cell = weights.clone().matmul(flat); // [B, K, C]
        let map = per_cell.swap_dims(1, 2).reshape([b, c, rows, cols]);
        (map, weights.reshape([b, k, h, w]))
    }
}

/// The coordinate in `[-1, 1]` of position `i` of `n` along a feature-map axis:
/// `2 i / (n - 1) - 1` (0 for a single position). The attention CNN's pixel coordinates, and where a
/// geometric prior must place a point to agree with them.
pub fn pixel_axis(n: usize, i: usize) -> f32 {
    if n > 1 {
        2.0 * i as f32 / (n - 1) as f32 - 1.0
    } else {
        0.0
    }
}

/// Pixel coordinates `(u, v)` (column, row; see [`pixel_axis`]), `[2, H, W]`.
fn pixel_coords(h: usize, w: usize, device: &Device) -> Tensor<3> {
    let axis = pixel_axis;
    let mut data = Vec::with_capacity(2 * h * w);
    data.extend((0..h * w).map(|p| axis(w, p % w)));
    data.extend((0..h * w).map(|p| axis(h, p / w)));
    Tensor::from_data(TensorData::new(data, [2, h, w]), device)
}

/// Each cell centre in each walker's frame, divided by `scale` (e.g. the cell size, so
/// neighbouring cells are one unit apart): `dx` ahead, `dy` to the left.
///
/// `poses[b] = [x, y, yaw]` in world coordinates, yaw counter-clockwise from world +x, radians;
/// `centres[k] = [x, y]` of cell `k` (row-major) in the same world frame. The geometry lives
/// with the world (`sim`); this only rotates.
///
/// # Shapes
/// - output: `[poses.len(), centres.len(), 2]`
pub fn relative_cell_coords(
    poses: &[[f32; 3]],
    centres: &[[f32; 2]],
    scale: f32,
    device: &Device,
) -> Tensor<3> {
    let mut data = Vec::with_capacity(poses.len() * centres.len() * 2);
    for &[px, py, yaw] in poses {
        let (sin, cos) = yaw.sin_cos();
        for &[cx, cy] in centres {
            let (dx, dy) = (cx - px, cy - py);
            data.push((cos * dx + sin * dy) / scale);
            data.push((-sin * dx + cos * dy) / scale);
        }
    }
    Tensor::from_data(TensorData::new(data, [poses.len(), centres.len(), 2]), device)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad;
    use burn::tensor::Distribution;

    fn tiny() -> CellAttentionConfig {
        CellAttentionConfig {
            grid: [3, 4],
            hidden: vec![5],
            kernel: 3,
        }
    }

    fn centres() -> Vec<[f32; 2]> {
        (0..12).map(|k| [(k % 4) as f32, -((k / 4) as f32)]).collect()
    }

    #[test]
    fn one_vector_per_cell_with_normalised_weights() {
        let device = Device::flex();
        let att = tiny().init(&device).unwrap();
        let features = Tensor::<4>::random([2, 6, 5, 7], Distribution::Normal(0.0, 1.0), &device);
        let rel = relative_cell_coords(&[[0.5, -1.0, 0.3], [2.0, 0.0, -1.2]], &centres(), 1.0, &device);
        assert_eq!(rel.dims(), [2, 12, 2]);
        let (map, weights) = att.forward_with_weights(features, rel);
        assert_eq!(map.dims(), [2, 6, 3, 4]);
        assert_eq!(weights.dims(), [2, 12, 5, 7]);
        let sums: Vec<f32> = weights
            .sum_dims(&[2, 3])
            .into_data()
            .try_into_vec_as::<f32>()
            .unwrap();
        for s in &sums {
            assert!(
                (s - 1.0).abs() < 1e-5,
                "attention weights sum to {s}, expected 1 (all {sums:?})"
            );
        }
    }

    #[test]
    fn cells_at_the_same_relative_place_get_the_same_features() {
        // Shared weights: the output of a cell depends only on its relative coordinates.
        let device = Device::flex();
        let att = tiny().init(&device).unwrap();
        let features = Tensor::<4>::random([1, 3, 4, 4], Distribution::Normal(0.0, 1.0), &device);
        let mut rel: Vec<f32> = (0..24).map(|i| (i as f32 * 0.37).sin()).collect();
        rel[10] = rel[2]; // cell 5 = cell 1
        rel[11] = rel[3];
        let rel = Tensor::<3>::from_data(TensorData::new(rel, [1, 12, 2]), &device);
        let map = att.forward(features, rel).reshape([3, 12]);
        let cell = |k: usize| map.clone().narrow(1, k, 1);
        let same: f32 = (cell(1) - cell(5)).abs().max().into_scalar();
        assert!(
            same < 1e-6,
            "equal relative coordinates gave features {same} apart"
        );
        let other: f32 = (cell(1) - cell(2)).abs().max().into_scalar();
        assert!(
            other > 1e-4,
            "different relative coordinates gave the same features ({other})"
        );
    }

    #[test]
    fn relative_coords_rotate_into_the_walker_frame() {
        let device = Device::flex();
        // Facing +y (yaw 90 degrees): a cell 2 m north is 2 ahead, one 1 m east is 1 to the right.
        let rel = relative_cell_coords(
            &[[1.0, 1.0, std::f32::consts::FRAC_PI_2]],
            &[[1.0, 3.0], [2.0, 1.0]],
            1.0,
            &device,
        );
        let v: Vec<f32> = rel.into_data().try_into_vec_as::<f32>().unwrap();
        let expected = [2.0, 0.0, 0.0, -1.0];
        for (a, e) in v.iter().zip(expected) {
            assert!((a - e).abs() < 1e-6, "got {v:?}, expected {expected:?}");
        }
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        let device = Device::flex().autodiff();
        let att = tiny().init(&device).unwrap();
        let features = Tensor::<4>::random([2, 3, 4, 5], Distribution::Normal(0.0, 1.0), &device);
        let rel = relative_cell_coords(&[[0.0, 0.0, 0.0], [1.0, -1.0, 2.0]], &centres(), 2.0, &device);
        let grads = att.forward(features, rel).powf_scalar(2.0).sum().backward();
        let missing = params_without_grad(&att, &grads);
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }
}
