//! Arrays from the environments become tensors here: `u8` images and abstract states in
//! `[B, H, W, C]` row-major order (as the renderer and `levels::encoding::encode` write them) turn
//! into `[B, C, H, W]` float tensors, the layout burn's convolutions take.

use burn::tensor::{DType, Device, Int, Tensor, TensorData};

use crate::error::{Error, Result};

/// `u8` RGB images `[B, H, W, 3]` (row-major, channel last) as floats in `[0, 1]`.
///
/// # Shapes
/// - `bytes`: `B * H * W * 3` values
/// - output: `[B, 3, H, W]`
pub fn images(bytes: &[u8], batch: usize, height: usize, width: usize, device: &Device) -> Result<Tensor<4>> {
    channels_last_u8(bytes, [batch, height, width, 3], 1.0 / 255.0, device)
}

/// `u8` 0/1 abstract states `[B, H, W, 4]` (wall, target, player, box; `levels::encoding::encode`)
/// as float 0/1 planes.
///
/// # Shapes
/// - `bytes`: `B * H * W * 4` values
/// - output: `[B, 4, H, W]`
pub fn abstract_states(
    bytes: &[u8],
    batch: usize,
    height: usize,
    width: usize,
    device: &Device,
) -> Result<Tensor<4>> {
    channels_last_u8(
        bytes,
        [batch, height, width, mujoban_levels::encoding::CHANNELS],
        1.0,
        device,
    )
}

/// Any `u8` `[B, H, W, C]` array, multiplied by `scale`, as a `[B, C, H, W]` float tensor.
pub fn channels_last_u8(bytes: &[u8], shape: [usize; 4], scale: f32, device: &Device) -> Result<Tensor<4>> {
    let expected: usize = shape.iter().product();
    if bytes.len() != expected || expected == 0 {
        return Err(Error::Shape {
            what: "u8 [B, H, W, C] input",
            expected: format!("{shape:?} = {expected} bytes (non-empty)"),
            actual: format!("{} bytes", bytes.len()),
        });
    }
    let data = TensorData::new(bytes.to_vec(), shape);
    let x = Tensor::<4, Int>::from_data(data, (device, DType::U8)).float();
    let x = if scale == 1.0 { x } else { x.mul_scalar(scale) };
    Ok(x.permute([0, 3, 1, 2]))
}

/// Floats `[rows, cols]` in row-major order as a tensor, checking the length.
pub fn matrix(values: &[f32], rows: usize, cols: usize, device: &Device) -> Result<Tensor<2>> {
    if values.len() != rows * cols {
        return Err(Error::Shape {
            what: "f32 [rows, cols] input",
            expected: format!("[{rows}, {cols}] = {} values", rows * cols),
            actual: format!("{} values", values.len()),
        });
    }
    Ok(Tensor::from_data(
        TensorData::new(values.to_vec(), [rows, cols]),
        device,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channels_last_bytes_become_channels_first_floats() {
        let device = Device::flex();
        // B=1, H=1, W=2, C=3: pixel 0 = (0, 51, 255), pixel 1 = (102, 153, 204).
        let x = images(&[0, 51, 255, 102, 153, 204], 1, 1, 2, &device).unwrap();
        assert_eq!(x.dims(), [1, 3, 1, 2]);
        let v: Vec<f32> = x.into_data().try_into_vec_as::<f32>().unwrap();
        let expected = [0.0, 0.4, 0.2, 0.6, 1.0, 0.8];
        for (a, e) in v.iter().zip(expected) {
            assert!((a - e).abs() < 1e-6, "got {v:?}, expected {expected:?}");
        }
    }

    #[test]
    fn wrong_lengths_are_errors() {
        let device = Device::flex();
        assert!(images(&[0; 5], 1, 1, 2, &device).is_err());
        assert!(abstract_states(&[0; 400], 1, 10, 10, &device).is_ok());
        assert!(abstract_states(&[0; 399], 1, 10, 10, &device).is_err());
        assert!(matrix(&[0.0; 5], 2, 3, &device).is_err());
    }
}
