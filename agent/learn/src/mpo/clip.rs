//! Gradient clipping by the global norm over all of a module's parameters (LEARNING.md
//! section 1: 40). burn's own `GradientClipping::Norm` clips each tensor on its own, which
//! changes the gradient's direction; this scales all of them by one factor.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::prelude::*;

/// Scales `grads` (those of `module`'s parameters) so that their global L2 norm is at most
/// `max_norm`; returns the norm before clipping (a metric worth logging).
pub fn clip_global_norm<M: Module>(grads: &mut GradientsParams, module: &M, max_norm: f32) -> f32 {
    let mut sum = SquaredSum { grads, total: None };
    module.visit(&mut sum);
    let Some(total) = sum.total else { return 0.0 };
    let norm = total.sqrt().into_scalar::<f32>();
    if norm > max_norm && norm.is_finite() {
        let scale = max_norm / norm;
        module.clone().map(&mut Scale { grads, scale });
    }
    norm
}

struct SquaredSum<'a> {
    grads: &'a GradientsParams,
    total: Option<Tensor<1>>,
}

impl ModuleVisitor for SquaredSum<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let s = g.square().sum();
            self.total = Some(match self.total.take() {
                Some(t) => t + s,
                None => s,
            });
        }
    }
}

struct Scale<'a> {
    grads: &'a mut GradientsParams,
    scale: f32,
}

impl ModuleMapper for Scale<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            self.grads.register(param.id, g.mul_scalar(self.scale));
        }
        param
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::module::Param;

    #[derive(Module, Debug)]
    struct Two {
        a: Param<Tensor<1>>,
        b: Param<Tensor<2>>,
    }

    /// Gradients (3) and (4) (norm 5) clipped to 1 become (0.6) and (0.8); below the bound they
    /// stay as they are.
    #[test]
    fn scales_all_gradients_by_one_factor() {
        let dev = Device::flex().autodiff();
        let m = Two {
            a: Param::from_tensor(Tensor::from_floats([1.0], &dev)),
            b: Param::from_tensor(Tensor::from_floats([[1.0]], &dev)),
        };
        let loss = m.a.val().mul_scalar(3.0).sum() + m.b.val().mul_scalar(4.0).sum();
        let mut grads = GradientsParams::from_grads(loss.backward(), &m);
        let norm = clip_global_norm(&mut grads, &m, 1.0);
        assert!((norm - 5.0).abs() < 1e-6, "norm {norm}");
        let a = grads.get::<1>(m.a.id).unwrap().into_scalar::<f32>();
        let b = grads.get::<2>(m.b.id).unwrap().into_scalar::<f32>();
        assert!(
            (a - 0.6).abs() < 1e-6 && (b - 0.8).abs() < 1e-6,
            "clipped {a}, {b}"
        );
        let again = clip_global_norm(&mut grads, &m, 10.0);
        assert!((again - 1.0).abs() < 1e-6, "norm after clipping {again}");
        let a2 = grads.get::<1>(m.a.id).unwrap().into_scalar::<f32>();
        assert_eq!(a, a2, "below the bound nothing changes");
    }
}
