//! The recurrent core of the ResNet-LSTM networks: burn's batch-first LSTM, unrolled over a
//! sequence with the state reset where an episode starts inside the sequence (replayed
//! sequences cross episode boundaries).

use burn::module::Module;
use burn::nn::{Lstm, LstmConfig, LstmState};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The LSTM state carried between calls: cell and hidden, each `[B, hidden]`.
pub type CoreState = LstmState<2>;

/// The shape of an [`LstmCore`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LstmCoreConfig {
    /// Input features per step (default 256).
    pub input: usize,
    /// Hidden (and output) features (default 256).
    pub hidden: usize,
}

impl Default for LstmCoreConfig {
    fn default() -> Self {
        Self {
            input: 256,
            hidden: 256,
        }
    }
}

impl LstmCoreConfig {
    /// Validates the config and builds the core on `device`.
    pub fn init(&self, device: &Device) -> Result<LstmCore> {
        for (field, value) in [("lstm.input", self.input), ("lstm.hidden", self.hidden)] {
            if value == 0 {
                return Err(Error::Config {
                    field,
                    value: "0".into(),
                    reason: "must be positive",
                });
            }
        }
        Ok(LstmCore {
            lstm: LstmConfig::new(self.input, self.hidden, true).init(device),
            hidden: self.hidden,
        })
    }
}

/// An LSTM over `[B, T, input]` sequences, built by [`LstmCoreConfig::init`].
#[derive(Module, Debug)]
pub struct LstmCore {
    lstm: Lstm,
    hidden: usize,
}

impl LstmCore {
    /// Hidden (and output) features.
    pub fn hidden_size(&self) -> usize {
        self.hidden
    }

    /// The zero state of `batch` sequences, as at an episode's start.
    pub fn initial_state(&self, batch: usize, device: &Device) -> CoreState {
        let zeros = Tensor::zeros([batch, self.hidden], device);
        LstmState::new(zeros.clone(), zeros)
    }

    /// Unrolls the LSTM from `state` (zeros if `None`). Where `starts[b, t]` is 1 the state is
    /// zeroed before step `t` of sequence `b` (an episode starts there); 0 keeps it.
    ///
    /// # Shapes
    /// - `x`: `[B, T, input]`
    /// - `starts`: `[B, T]`, 0 or 1
    /// - output: `[B, T, hidden]` and the state after step `T - 1` (`[B, hidden]` each)
    pub fn forward(
        &self,
        x: Tensor<3>,
        state: Option<CoreState>,
        starts: Option<Tensor<2>>,
    ) -> (Tensor<3>, CoreState) {
        let Some(starts) = starts else {
            return self.lstm.forward(x, state);
        };
        let [batch, steps, _] = x.dims();
        let device = x.device();
        let mut state = state.unwrap_or_else(|| self.initial_state(batch, &device));
        let mut outputs = Vec::with_capacity(steps);
        for t in 0..steps {
            let keep = starts.clone().narrow(1, t, 1).neg().add_scalar(1.0); // [B, 1]
            let carried = LstmState::new(state.cell * keep.clone(), state.hidden * keep);
            let (out, next) = self.lstm.forward(x.clone().narrow(1, t, 1), Some(carried));
            outputs.push(out);
            state = next;
        }
        (Tensor::cat(outputs, 1), state)
    }

    /// One step, as when acting.
    ///
    /// # Shapes
    /// - `x`: `[B, input]`
    /// - output: `[B, hidden]` and the next state
    pub fn step(&self, x: Tensor<2>, state: Option<CoreState>) -> (Tensor<2>, CoreState) {
        let (out, state) = self.lstm.forward(x.unsqueeze_dim(1), state);
        (out.squeeze_dim(1), state)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad;
    use burn::tensor::{Distribution, TensorData};

    fn close(a: Tensor<2>, b: Tensor<2>) -> f32 {
        (a - b).abs().max().into_scalar()
    }

    #[test]
    fn shapes_and_resets() {
        let device = Device::flex();
        let core = LstmCoreConfig { input: 3, hidden: 5 }.init(&device).unwrap();
        let x = Tensor::<3>::random([2, 4, 3], Distribution::Normal(0.0, 1.0), &device);
        let (out, state) = core.forward(x.clone(), None, None);
        assert_eq!(out.dims(), [2, 4, 5]);
        assert_eq!(state.hidden.dims(), [2, 5]);

        // No starts equals the plain unroll; a start at t = 2 equals a fresh unroll from t = 2.
        let none = Tensor::<2>::zeros([2, 4], &device);
        let (same, _) = core.forward(x.clone(), None, Some(none));
        let diff = (same - out.clone()).abs().max().into_scalar::<f32>();
        assert!(diff < 1e-6, "masked unroll without starts differs by {diff}");
        let starts = Tensor::<2>::from_data(
            TensorData::new(vec![0.0f32, 0., 1., 0., 0., 0., 0., 0.], [2, 4]),
            &device,
        );
        let (reset, _) = core.forward(x.clone(), None, Some(starts));
        let (fresh, _) = core.forward(x.clone().narrow(1, 2, 2), None, None);
        let row = |t: Tensor<3>, b: usize, s: usize| t.narrow(0, b, 1).narrow(1, s, 1).reshape([1, 5]);
        let d_reset = close(row(reset.clone(), 0, 2), row(fresh.clone(), 0, 0));
        assert!(
            d_reset < 1e-6,
            "reset step differs from a fresh start by {d_reset}"
        );
        let d_other = close(row(reset, 1, 2), row(out.clone(), 1, 2));
        assert!(d_other < 1e-6, "an unreset sequence changed by {d_other}");

        let (one, _) = core.step(x.narrow(1, 0, 1).reshape([2, 3]), None);
        let d_step = close(one, Tensor::cat(vec![row(out.clone(), 0, 0), row(out, 1, 0)], 0));
        assert!(d_step < 1e-6, "step differs from the unroll by {d_step}");
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        let device = Device::flex().autodiff();
        let core = LstmCoreConfig { input: 3, hidden: 4 }.init(&device).unwrap();
        let x = Tensor::<3>::random([2, 3, 3], Distribution::Normal(0.0, 1.0), &device);
        let starts =
            Tensor::<2>::from_data(TensorData::new(vec![1.0f32, 0., 1., 1., 0., 0.], [2, 3]), &device);
        let (out, _) = core.forward(x, None, Some(starts));
        let grads = out.sum().backward();
        let missing = params_without_grad(&core, &grads);
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }
}
