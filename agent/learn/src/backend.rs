//! The burn device, chosen at run time. The CPU backend `flex` is always compiled in and is the
//! default; the GPU backends are cargo features of this crate (`--features wgpu` or
//! `--features cuda`, also re-exported by the root package) so that nothing requires a GPU. A
//! backend that is not compiled in, or finds no device, is an [`Error::Backend`] with a hint.

use std::fmt;
use std::str::FromStr;

use burn::tensor::Device;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Which burn backend runs the networks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// burn's CPU backend (`simd` + `rayon`); `RAYON_NUM_THREADS` sets its threads.
    #[default]
    Flex,
    /// wgpu (Vulkan, Metal, DX12); needs the `wgpu` cargo feature.
    Wgpu,
    /// CUDA; needs the `cuda` cargo feature and an NVIDIA driver.
    Cuda,
}

impl Backend {
    /// Every backend, compiled in or not.
    pub const ALL: [Backend; 3] = [Backend::Flex, Backend::Wgpu, Backend::Cuda];

    /// The name used in configs and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Flex => "flex",
            Backend::Wgpu => "wgpu",
            Backend::Cuda => "cuda",
        }
    }

    /// Whether this build has the backend.
    pub fn is_compiled(self) -> bool {
        match self {
            Backend::Flex => true,
            Backend::Wgpu => cfg!(feature = "wgpu"),
            Backend::Cuda => cfg!(feature = "cuda"),
        }
    }

    /// The device for inference (acting, evaluation): no autodiff graph is recorded.
    pub fn device(self) -> Result<Device> {
        match self {
            Backend::Flex => Ok(Device::flex()),
            Backend::Wgpu => wgpu_device(),
            Backend::Cuda => cuda_device(),
        }
    }

    /// The device for learning: [`device`](Self::device) with autodiff.
    pub fn train_device(self) -> Result<Device> {
        Ok(self.device()?.autodiff())
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Backend {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Backend::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| Error::Config {
                field: "backend",
                value: s.to_string(),
                reason: "expected one of flex, wgpu, cuda",
            })
    }
}

#[cfg(feature = "wgpu")]
fn wgpu_device() -> Result<Device> {
    first_device(
        "wgpu",
        burn::tensor::DeviceType::Wgpu,
        "install a Vulkan/Metal/DX12 driver, or use --backend flex",
    )
}

#[cfg(not(feature = "wgpu"))]
fn wgpu_device() -> Result<Device> {
    Err(not_compiled("wgpu"))
}

#[cfg(feature = "cuda")]
fn cuda_device() -> Result<Device> {
    first_device(
        "cuda",
        burn::tensor::DeviceType::Cuda,
        "check the NVIDIA driver (nvidia-smi), or use --backend flex",
    )
}

#[cfg(not(feature = "cuda"))]
fn cuda_device() -> Result<Device> {
    Err(not_compiled("cuda"))
}

#[cfg(any(feature = "wgpu", feature = "cuda"))]
fn first_device(backend: &'static str, kind: burn::tensor::DeviceType, hint: &'static str) -> Result<Device> {
    // Enumerating loads the driver; a missing library panics inside the runtime on some
    // platforms, and that must reach the user as an error, not a crash.
    let found = std::panic::catch_unwind(|| Device::enumerate(kind).into_vec());
    match found {
        Ok(devices) => devices.into_iter().next().ok_or(Error::Backend {
            backend,
            reason: "no device found".into(),
            hint,
        }),
        Err(_) => Err(Error::Backend {
            backend,
            reason: "the runtime failed to start".into(),
            hint,
        }),
    }
}

#[cfg(any(not(feature = "wgpu"), not(feature = "cuda")))]
fn not_compiled(backend: &'static str) -> Error {
    Error::Backend {
        backend,
        reason: "not compiled into this build".into(),
        hint: match backend {
            "wgpu" => "rebuild with `--features wgpu`, or use --backend flex",
            _ => "rebuild with `--features cuda`, or use --backend flex",
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::Tensor;

    #[test]
    fn names_round_trip_and_unknown_names_are_errors() {
        for b in Backend::ALL {
            assert_eq!(b.name().parse::<Backend>().unwrap(), b);
            let json = serde_json::to_string(&b).unwrap();
            assert_eq!(json, format!("\"{}\"", b.name()));
        }
        assert!("tpu".parse::<Backend>().is_err());
        assert_eq!(Backend::default(), Backend::Flex);
    }

    #[test]
    fn flex_is_always_there_and_computes() {
        assert!(Backend::Flex.is_compiled());
        let device = Backend::Flex.train_device().unwrap();
        assert!(device.is_autodiff());
        let sum: f32 = Tensor::<1>::ones([4], &device).sum().into_scalar();
        assert_eq!(sum, 4.0);
    }

    #[test]
    fn a_missing_gpu_backend_is_an_error_with_a_hint() {
        for b in [Backend::Wgpu, Backend::Cuda] {
            if b.is_compiled() {
                eprintln!("skipped for {b}: compiled in; its availability depends on the machine");
                continue;
            }
            match b.device() {
                Err(Error::Backend { hint, .. }) => {
                    assert!(hint.contains("--features"), "{b}: hint {hint:?}")
                }
                other => panic!("{b}: expected a Backend error, got {other:?}"),
            }
        }
    }
}
