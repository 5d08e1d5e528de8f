//! The two networks of continuous MPO on low-dimensional inputs, built from [`Mlp`]s: a
//! diagonal Gaussian policy and a state-action critic. (Discrete MPO uses plain MLPs: logits
//! and one Q per action.)

use crate::error::Result;
use crate::nn::{DiagGaussian, GaussianHead, GaussianHeadConfig, Mlp, MlpConfig};
use burn::prelude::*;

/// A diagonal Gaussian policy: an MLP torso and a [`GaussianHead`] (mean bounded to
/// `[-1, 1]` by a tanh, std `softplus(x) * init_std / ln 2 + min_std`).
#[derive(Module, Debug)]
pub struct GaussianPolicy {
    torso: Mlp,
    head: GaussianHead,
}

impl GaussianPolicy {
    /// A policy for `obs_dim` inputs and `action_dim` outputs.
    pub fn new(
        obs_dim: usize,
        action_dim: usize,
        hidden: &[usize],
        layer_norm: bool,
        init_std: f32,
        min_std: f32,
        device: &Device,
    ) -> Result<Self> {
        let torso = MlpConfig::new(obs_dim, hidden, None)
            .with_layer_norm(layer_norm)
            .init(device)?;
        let head = GaussianHeadConfig {
            input: *hidden.last().unwrap_or(&obs_dim),
            actions: action_dim,
            init_std,
            min_std,
            tanh_mean: true,
        }
        .init(device)?;
        Ok(GaussianPolicy { torso, head })
    }

    /// # Shapes
    /// - `obs`: `[B, obs_dim]`; returns Gaussians over `[B, action_dim]`.
    pub fn forward(&self, obs: Tensor<2>) -> DiagGaussian {
        self.head.forward(self.torso.forward(obs))
    }
}

/// A critic `Q(s, a)`: an MLP on the concatenated observation and action.
#[derive(Module, Debug)]
pub struct Critic {
    mlp: Mlp,
}

impl Critic {
    /// A critic for `obs_dim + action_dim` inputs.
    pub fn new(
        obs_dim: usize,
        action_dim: usize,
        hidden: &[usize],
        layer_norm: bool,
        device: &Device,
    ) -> Result<Self> {
        let mlp = MlpConfig::new(obs_dim + action_dim, hidden, Some(1))
            .with_layer_norm(layer_norm)
            .init(device)?;
        Ok(Critic { mlp })
    }

    /// # Shapes
    /// - `obs`: `[B, obs_dim]`, `action`: `[B, action_dim]`; returns `[B]`.
    pub fn forward(&self, obs: Tensor<2>, action: Tensor<2>) -> Tensor<1> {
        self.mlp
            .forward(Tensor::cat(vec![obs, action], 1))
            .squeeze_dim::<1>(1)
    }

    /// Q of the rows of `obs` (`[B, O]`) for `N` actions each (`[N, B, D]`, clipped to
    /// `[low, high]` first, as the env clips them): `[N, B]`.
    pub fn q_of_samples(&self, obs: Tensor<2>, actions: Tensor<3>, (low, high): (f32, f32)) -> Tensor<2> {
        let [n, b, d] = actions.dims();
        let [_, o] = obs.dims();
        let obs = obs.unsqueeze_dim::<3>(0).expand([n, b, o]).reshape([n * b, o]);
        self.forward(obs, actions.clamp(low, high).reshape([n * b, d]))
            .reshape([n, b])
    }
}

/// A `[B, width]` tensor from a row-major slice.
pub(crate) fn tensor2(values: &[f32], rows: usize, width: usize, device: &Device) -> Tensor<2> {
    Tensor::from_data(TensorData::new(values.to_vec(), [rows, width]), device)
}

/// A `[B]` tensor from a slice.
pub(crate) fn tensor1(values: &[f32], device: &Device) -> Tensor<1> {
    Tensor::from_data(TensorData::new(values.to_vec(), [values.len()]), device)
}

/// The values of a float tensor.
pub(crate) fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .try_to_vec::<f32>()
        .expect("float tensors read back as f32")
}

/// Builds modules with `build` from `seed` reproducibly: the backend's generator is global, so
/// seeding it, building and initialising every (lazy) parameter happen under one lock, never
/// interleaved with another learner's initialisation on another thread.
pub fn seeded_init<T>(
    device: &Device,
    seed: u64,
    build: impl FnOnce() -> Result<T>,
    modules: impl Fn(&T, &mut Touch),
) -> Result<T> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _guard = LOCK.lock().unwrap_or_else(|e| e.into_inner());
    device.seed(seed);
    let built = build()?;
    modules(&built, &mut Touch);
    Ok(built)
}

/// A visitor that reads every float parameter, forcing lazy initialisation.
pub struct Touch;

impl burn::module::ModuleVisitor for Touch {
    fn visit_float<const D: usize>(&mut self, param: &burn::module::Param<Tensor<D>>) {
        let _ = param.val();
    }
}
