//! Widening a trained DRC without changing what it computes (function-preserving growth, as
//! Net2WiderNet, Chen et al. 2016): a network with wider encoder convolutions, wider ConvLSTM
//! layers or a wider FC layer, whose old units keep their trained weights and whose new units
//! start from the wider network's own initialisation but with every weight from a new unit
//! into an old one set to zero. The old units then see exactly what they saw before, so the
//! wider network's outputs equal the trained one's bit for bit at the start; the new units'
//! outgoing weights get gradients from the first step (their activations are not zero) and
//! grow from there.
//!
//! Depth, ticks, grid, inputs, actions and the readout must match: only widths may grow.

use burn::module::Param;
use burn::nn::Linear;
use burn::nn::conv::Conv2d;
use burn::tensor::{Device, Tensor, TensorData};

use super::{Drc, DrcConfig, READOUT_CELLS};
use crate::error::{Error, Result};

/// Where each index of a new axis comes from: `Some(i)` the old axis's index `i`, `None` a
/// new unit.
type Map = Vec<Option<usize>>;

/// The identity over `n` indices (an axis that does not grow).
fn same(n: usize) -> Map {
    (0..n).map(Some).collect()
}

/// Consecutive segments of old widths `old` grown to widths `new`, each keeping its first
/// indices: e.g. the channels of a concatenation, or the four gate blocks of a ConvLSTM.
fn segments(old: &[usize], new: &[usize]) -> Map {
    let mut map = Vec::with_capacity(new.iter().sum());
    let mut start = 0;
    for (&o, &n) in old.iter().zip(new) {
        map.extend((0..n).map(|i| (i < o).then_some(start + i)));
        start += o;
    }
    map
}

/// The flattened `[channels, cells]` index of a map whose channels grow from `old` to `new`.
fn channel_major(old: usize, new: usize, cells: usize) -> Map {
    (0..new * cells).map(|j| (j / cells < old).then_some(j)).collect()
}

/// `fresh` with every element whose indices all map to `old` replaced by `old`'s element, and
/// every element of an old output unit (`out` axis maps to `Some`) reading a new input set to
/// zero; a new output unit's elements keep `fresh`'s values.
fn embed<const D: usize>(old: Tensor<D>, fresh: Tensor<D>, maps: [&Map; D], out: usize) -> Result<Tensor<D>> {
    let old_dims = old.dims();
    let new_dims = fresh.dims();
    for (axis, map) in maps.iter().enumerate() {
        let fits = map.len() == new_dims[axis] && map.iter().flatten().all(|&i| i < old_dims[axis]);
        if !fits {
            return Err(Error::Config {
                field: "net",
                value: format!("{old_dims:?} -> {new_dims:?}"),
                reason: "a widened parameter's index map does not fit its shapes",
            });
        }
    }
    let read = |t: Tensor<D>| -> Result<Vec<f32>> {
        t.into_data().try_to_vec::<f32>().map_err(|e| Error::Config {
            field: "net",
            value: format!("{e:?}"),
            reason: "a parameter could not be read",
        })
    };
    let device = fresh.device();
    let require_grad = fresh.is_require_grad();
    let old_values = read(old)?;
    let mut values = read(fresh)?;
    let strides = |dims: [usize; D]| {
        let mut s = [1usize; D];
        for a in (0..D.saturating_sub(1)).rev() {
            s[a] = s[a + 1] * dims[a + 1];
        }
        s
    };
    let (old_strides, new_strides) = (strides(old_dims), strides(new_dims));
    for (j, value) in values.iter_mut().enumerate() {
        let mut source = Some(0usize);
        for a in 0..D {
            let i = j / new_strides[a] % new_dims[a];
            source = match (source, maps[a][i]) {
                (Some(s), Some(o)) => Some(s + o * old_strides[a]),
                _ => None,
            };
        }
        match source {
            Some(s) => *value = old_values[s],
            None => {
                let unit = j / new_strides[out] % new_dims[out];
                if maps[out][unit].is_some() {
                    *value = 0.0;
                }
            }
        }
    }
    let values = TensorData::new(values, [new_dims.iter().product::<usize>()]);
    Ok(Tensor::<1>::from_data(values, &device)
        .reshape(new_dims)
        .set_require_grad(require_grad))
}

/// [`embed`] applied to a parameter's value, keeping the wider parameter's id and training state.
fn param<const D: usize>(
    old: &Param<Tensor<D>>,
    fresh: Param<Tensor<D>>,
    maps: [&Map; D],
    out: usize,
) -> Result<Param<Tensor<D>>> {
    let value = embed(old.val(), fresh.val(), maps, out)?;
    Ok(fresh.map(|_| value))
}

/// A convolution with input channels from `cin` and output channels from `cout`.
fn conv(old: &Conv2d, fresh: Conv2d, cin: &Map, cout: &Map) -> Result<Conv2d> {
    let [_, _, kh, kw] = old.weight.dims();
    let (kh, kw) = (same(kh), same(kw));
    let weight = param(&old.weight, fresh.weight.clone(), [cout, cin, &kh, &kw], 0)?;
    let bias = match (&old.bias, fresh.bias.clone()) {
        (Some(o), Some(f)) => Some(param(o, f, [cout], 0)?),
        (_, b) => b,
    };
    Ok(Conv2d {
        weight,
        bias,
        ..fresh
    })
}

/// A linear layer (burn's weight is `[inputs, outputs]`).
fn linear(old: &Linear, fresh: Linear, input: &Map, output: &Map) -> Result<Linear> {
    let weight = param(&old.weight, fresh.weight.clone(), [input, output], 1)?;
    let bias = match (&old.bias, fresh.bias.clone()) {
        (Some(o), Some(f)) => Some(param(o, f, [output], 0)?),
        (_, b) => b,
    };
    Ok(Linear { weight, bias })
}

impl Drc {
    /// This network grown to `wider`'s widths (`wider.init(device)` supplies the new units'
    /// initial weights), computing the same outputs as `self` (of shape `own`).
    ///
    /// # Errors
    /// When `wider` differs from `own` in anything but the encoder widths, the hidden width
    /// and the FC width, or makes any of them narrower.
    pub fn widened(&self, own: &DrcConfig, wider: &DrcConfig, device: &Device) -> Result<Drc> {
        let same_shape = DrcConfig {
            encoder: wider.encoder.clone(),
            hidden: wider.hidden,
            fc: wider.fc,
            dead_head: wider.dead_head,
            ..own.clone()
        } == *wider;
        let grows = own.encoder.len() == wider.encoder.len()
            && own.encoder.iter().zip(&wider.encoder).all(|(o, n)| o <= n)
            && own.hidden <= wider.hidden
            && own.fc <= wider.fc
            && own.dead_head == wider.dead_head;
        if !same_shape || !grows {
            return Err(Error::Config {
                field: "net",
                value: format!("{own:?} -> {wider:?}"),
                reason: "a DRC may only be widened: encoder, hidden and fc widths may grow, nothing else may change",
            });
        }
        let mut fresh = wider.init(device)?;
        let [h, w] = own.grid;
        let (c, wc) = (own.hidden, wider.hidden);
        let hidden = segments(&[c], &[wc]);
        let fc = segments(&[own.fc], &[wider.fc]);

        let mut cin = same(own.input_channels);
        for (d, (old, new)) in self.encoder.iter().zip(fresh.encoder.iter_mut()).enumerate() {
            let cout = segments(&[own.encoder[d]], &[wider.encoder[d]]);
            *new = conv(old, new.clone(), &cin, &cout)?;
            cin = cout;
        }
        let (e, we) = (
            *own.encoder.last().expect("validated"),
            *wider.encoder.last().expect("validated"),
        );
        // The cell reads [encoding, the layer below (or the top-down skip), inject, own hidden]
        // and writes the four gate blocks i, f, o, g.
        let cell_in = segments(&[e, c, c, c], &[we, wc, wc, wc]);
        let gates = segments(&[c; 4], &[wc; 4]);
        for (old, new) in self.cells.iter().zip(fresh.cells.iter_mut()) {
            new.gates = conv(&old.gates, new.gates.clone(), &cell_in, &gates)?;
        }
        let pooled = segments(&[c, c], &[wc, wc]);
        for (old, new) in self.inject.iter().zip(fresh.inject.iter_mut()) {
            *new = linear(old, new.clone(), &pooled, &hidden)?;
        }
        let (rows, cols) = (same(h), same(w));
        let old_states = self.initial_cell.iter().chain(&self.initial_hidden);
        let new_states = fresh
            .initial_cell
            .iter_mut()
            .chain(fresh.initial_hidden.iter_mut());
        for (old, new) in old_states.zip(new_states) {
            *new = param(old, new.clone(), [&hidden, &rows, &cols], 0)?;
        }
        fresh.fc = linear(&self.fc, fresh.fc.clone(), &channel_major(c, wc, h * w), &fc)?;
        if let (Some(old), Some(new)) = (&self.readout, fresh.readout.clone()) {
            let reads = segments(&[c; READOUT_CELLS], &[wc; READOUT_CELLS]);
            fresh.readout = Some(linear(old, new, &reads, &fc)?);
        }
        let actions = same(own.actions);
        fresh.policy = linear(&self.policy, fresh.policy.clone(), &fc, &actions)?;
        fresh.q = linear(&self.q, fresh.q.clone(), &fc, &actions)?;
        if let (Some(old), Some(new)) = (&self.dead, fresh.dead.clone()) {
            fresh.dead = Some(linear(old, new, &fc, &actions)?);
        }
        Ok(fresh)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::module::Module;
    use burn::tensor::Distribution;

    fn small() -> DrcConfig {
        DrcConfig {
            grid: [5, 4],
            encoder: vec![3, 4],
            hidden: 3,
            fc: 8,
            player_readout: true,
            dead_head: true,
            ..DrcConfig::new(2, 3)
        }
    }

    fn states(device: &Device) -> Tensor<4> {
        // One player per sample, so the readout reads real cells.
        let mut x = Tensor::<4>::random([3, 4, 5, 4], Distribution::Bernoulli(0.3), device);
        let player = Tensor::<4>::zeros([3, 1, 5, 4], device)
            .slice_assign([0..3, 0..1, 2..3, 1..2], Tensor::<4>::ones([3, 1, 1, 1], device));
        x = x.slice_assign([0..3, 2..3, 0..5, 0..4], player);
        x
    }

    fn max_diff(a: Tensor<2>, b: Tensor<2>) -> f32 {
        (a - b).abs().max().into_scalar()
    }

    #[test]
    fn a_widened_network_computes_what_the_narrow_one_did_and_its_new_units_learn() {
        let device = Device::flex();
        let own = small();
        let narrow = own.init(&device).unwrap();
        let wider = DrcConfig {
            encoder: vec![5, 6],
            hidden: 5,
            fc: 12,
            ..own.clone()
        };
        let grown = narrow.widened(&own, &wider, &device).unwrap();
        assert!(grown.num_params() > narrow.num_params());
        let x = states(&device);
        let (a, b) = (narrow.forward(x.clone()), grown.forward(x.clone()));
        assert!(max_diff(a.logits, b.logits.clone()) < 1e-5, "policy changed");
        assert!(max_diff(a.q, b.q) < 1e-5, "Q changed");
        assert!(
            max_diff(a.dead.unwrap(), b.dead.unwrap()) < 1e-5,
            "dead head changed"
        );
        // The new units are not dead: a fresh init of the wide shape computes something else,
        // and every parameter of the grown network gets a gradient.
        let other = wider.init(&device).unwrap().forward(x.clone()).logits;
        assert!(max_diff(other, b.logits) > 1e-4);
        let ad = Device::flex().autodiff();
        let missing = crate::nn::params_without_grad_in_trials(3, || {
            let grown = own.init(&ad).unwrap().widened(&own, &wider, &ad).unwrap();
            let out = grown.forward(states(&ad));
            let dead = out.dead.expect("a dead head");
            let grads = (out.logits.sum() + out.q.powf_scalar(2.0).sum() + dead.sum()).backward();
            (grown, grads)
        });
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }

    #[test]
    fn only_widths_may_grow() {
        let device = Device::flex();
        let own = small();
        let net = own.init(&device).unwrap();
        let narrower = DrcConfig {
            hidden: 2,
            ..own.clone()
        };
        let deeper = DrcConfig {
            depth: 3,
            ..own.clone()
        };
        let no_readout = DrcConfig {
            player_readout: false,
            ..own.clone()
        };
        for bad in [narrower, deeper, no_readout] {
            assert!(net.widened(&own, &bad, &device).is_err(), "{bad:?}");
        }
        assert!(
            net.widened(&own, &own, &device).is_ok(),
            "the same shape is a copy"
        );
    }
}
