//! The IMPALA ResNet encoder (Espeholt et al. 2018) of the pixel networks: per section a 3x3
//! convolution, a 3x3 max-pool of stride 2 and residual blocks, then a ReLU'd fully connected
//! layer. Shared by the controller, the completion predictor and perception (AGENT.md 2, 4).

use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::pool::{MaxPool2d, MaxPool2dConfig};
use burn::nn::{Linear, LinearConfig, PaddingConfig2d};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The shape of a [`ResNet`]. The default is the paper's encoder (16-32-32 channels, two blocks
/// per section, 64x64 RGB, FC 256); [`ResNetConfig::cpu`] is a cheaper one for CPU presets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResNetConfig {
    /// Input height and width, pixels (default `[64, 64]`).
    pub image_size: [usize; 2],
    /// Input channels (default 3, RGB).
    pub in_channels: usize,
    /// Output channels of each section, first to last (default `[16, 32, 32]`).
    pub channels: Vec<usize>,
    /// Residual blocks per section (default 2).
    pub blocks: usize,
    /// Stride of the first section's convolution (default 1; 2 quarters the cost of the network).
    pub first_stride: usize,
    /// Width of the final ReLU'd fully connected layer; `None` outputs the flattened feature map
    /// (default `Some(256)`).
    pub fc: Option<usize>,
}

impl Default for ResNetConfig {
    fn default() -> Self {
        Self {
            image_size: [64, 64],
            in_channels: 3,
            channels: vec![16, 32, 32],
            blocks: 2,
            first_stride: 1,
            fc: Some(256),
        }
    }
}

impl ResNetConfig {
    /// The encoder of the CPU presets: the paper's channels with a stride-2 first convolution
    /// and one residual block per section (64x64 input -> 4x4x32 features).
    pub fn cpu() -> Self {
        Self {
            blocks: 1,
            first_stride: 2,
            ..Self::default()
        }
    }

    /// Height and width of the feature map after the last section.
    pub fn feature_size(&self) -> [usize; 2] {
        let mut size = self.image_size;
        for i in 0..self.channels.len() {
            let stride = if i == 0 { self.first_stride } else { 1 };
            size = size.map(|s| pooled(conv_out(s, stride)));
        }
        size
    }

    /// Channels of the feature map after the last section.
    pub fn feature_channels(&self) -> usize {
        self.channels.last().copied().unwrap_or(self.in_channels)
    }

    /// Features per image of [`ResNet::forward`]: `fc`, else the flattened map's size.
    pub fn output_size(&self) -> usize {
        let [h, w] = self.feature_size();
        self.fc.unwrap_or(h * w * self.feature_channels())
    }

    /// Checks sizes, channels and stride.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value: String, reason| Err(Error::Config { field, value, reason });
        if self.image_size.contains(&0) {
            return bad(
                "resnet.image_size",
                format!("{:?}", self.image_size),
                "must be positive",
            );
        }
        if self.in_channels == 0 {
            return bad("resnet.in_channels", "0".into(), "must be positive");
        }
        if self.channels.is_empty() || self.channels.contains(&0) {
            return bad(
                "resnet.channels",
                format!("{:?}", self.channels),
                "needs at least one section, all positive",
            );
        }
        if self.first_stride == 0 {
            return bad("resnet.first_stride", "0".into(), "must be positive");
        }
        if self.fc == Some(0) {
            return bad("resnet.fc", "0".into(), "must be positive (or absent)");
        }
        Ok(())
    }

    /// Validates the config and builds the encoder on `device`.
    pub fn init(&self, device: &Device) -> Result<ResNet> {
        self.validate()?;
        let mut sections = Vec::with_capacity(self.channels.len());
        let mut cin = self.in_channels;
        for (i, &c) in self.channels.iter().enumerate() {
            let stride = if i == 0 { self.first_stride } else { 1 };
            sections.push(Section {
                conv: conv3x3(cin, c, stride, device),
                pool: MaxPool2dConfig::new([3, 3])
                    .with_strides([2, 2])
                    .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
                    .init(),
                blocks: (0..self.blocks)
                    .map(|_| ResidualBlock {
                        conv1: conv3x3(c, c, 1, device),
                        conv2: conv3x3(c, c, 1, device),
                    })
                    .collect(),
            });
            cin = c;
        }
        let [h, w] = self.feature_size();
        let fc = self
            .fc
            .map(|fc| LinearConfig::new(h * w * self.feature_channels(), fc).init(device));
        Ok(ResNet { sections, fc })
    }
}

/// `conv 3x3 (pad 1) -> max-pool 3x3 / 2 -> residual blocks`.
#[derive(Module, Debug)]
struct Section {
    conv: Conv2d,
    pool: MaxPool2d,
    blocks: Vec<ResidualBlock>,
}

/// `x + conv(relu(conv(relu(x))))`.
#[derive(Module, Debug)]
struct ResidualBlock {
    conv1: Conv2d,
    conv2: Conv2d,
}

/// The IMPALA ResNet encoder built by [`ResNetConfig::init`].
#[derive(Module, Debug)]
pub struct ResNet {
    sections: Vec<Section>,
    fc: Option<Linear>,
}

impl ResNet {
    /// The feature map after the last section (ReLU'd), for spatial consumers such as the
    /// attention frame processor.
    ///
    /// # Shapes
    /// - `images`: `[B, in_channels, H, W]` floats (see [`crate::nn::input::images`])
    /// - output: `[B, channels.last(), h, w]` with `[h, w] = feature_size()`
    pub fn features(&self, images: Tensor<4>) -> Tensor<4> {
        let mut x = images;
        for section in &self.sections {
            x = section.pool.forward(section.conv.forward(x));
            for block in &section.blocks {
                let y = block.conv2.forward(relu(block.conv1.forward(relu(x.clone()))));
                x = x + y;
            }
        }
        relu(x)
    }

    /// One feature vector per image: the flattened feature map through the ReLU'd FC layer.
    ///
    /// # Shapes
    /// - `images`: `[B, in_channels, H, W]` with `[H, W] = image_size`
    /// - output: `[B, output_size()]`
    ///
    /// # Panics
    /// If the image size differs from the config's (the FC layer's input size would not match).
    pub fn forward(&self, images: Tensor<4>) -> Tensor<2> {
        let x: Tensor<2> = self.features(images).flatten(1, 3);
        match &self.fc {
            Some(fc) => relu(fc.forward(x)),
            None => x,
        }
    }
}

fn conv3x3(cin: usize, cout: usize, stride: usize, device: &Device) -> Conv2d {
    Conv2dConfig::new([cin, cout], [3, 3])
        .with_stride([stride, stride])
        .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
        .init(device)
}

/// Output size of a 3x3 convolution with padding 1.
fn conv_out(size: usize, stride: usize) -> usize {
    (size - 1) / stride + 1
}

/// Output size of the 3x3, stride-2, padding-1 max-pool.
fn pooled(size: usize) -> usize {
    (size - 1) / 2 + 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad;
    use burn::tensor::Distribution;

    fn tiny() -> ResNetConfig {
        ResNetConfig {
            image_size: [12, 10],
            channels: vec![4, 6],
            blocks: 1,
            fc: Some(8),
            ..ResNetConfig::default()
        }
    }

    #[test]
    fn shapes_follow_the_config() {
        let device = Device::flex();
        for (config, size) in [
            (ResNetConfig::default(), [8, 8]),
            (ResNetConfig::cpu(), [4, 4]),
            (tiny(), [3, 3]),
            (
                ResNetConfig {
                    first_stride: 2,
                    ..tiny()
                },
                [2, 2],
            ),
        ] {
            assert_eq!(config.feature_size(), size, "{config:?}");
            let net = config.init(&device).unwrap();
            let [h, w] = config.image_size;
            let x = Tensor::<4>::zeros([2, 3, h, w], &device);
            let c = config.feature_channels();
            assert_eq!(net.features(x.clone()).dims(), [2, c, size[0], size[1]]);
            assert_eq!(net.forward(x).dims(), [2, config.output_size()]);
        }
        assert_eq!(ResNetConfig::default().output_size(), 256);
        assert_eq!(ResNetConfig { fc: None, ..tiny() }.output_size(), 3 * 3 * 6);
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        let device = Device::flex().autodiff();
        let net = tiny().init(&device).unwrap();
        let x = Tensor::<4>::random([2, 3, 12, 10], Distribution::Uniform(0.0, 1.0), &device);
        let grads = net.forward(x).sum().backward();
        let missing = params_without_grad(&net, &grads);
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }

    #[test]
    fn invalid_configs_are_errors() {
        let device = Device::flex();
        assert!(
            ResNetConfig {
                channels: vec![],
                ..tiny()
            }
            .init(&device)
            .is_err()
        );
        assert!(
            ResNetConfig {
                first_stride: 0,
                ..tiny()
            }
            .init(&device)
            .is_err()
        );
        assert!(
            ResNetConfig {
                image_size: [0, 4],
                ..tiny()
            }
            .init(&device)
            .is_err()
        );
        assert!(
            ResNetConfig {
                fc: Some(0),
                ..tiny()
            }
            .init(&device)
            .is_err()
        );
    }
}
