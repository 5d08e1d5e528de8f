//! Which parameters of a module a backward pass reached: the check behind every network's
//! "gradients reach every parameter" test, public so the learners' tests can use it too.

use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Gradients, Tensor};

/// The paths (`layers.0.weight`, ...) of the float parameters of `module` whose gradient in
/// `grads` is missing, all zero or not finite. An empty list means every parameter was reached.
pub fn params_without_grad<M: Module>(module: &M, grads: &Gradients) -> Vec<String> {
    let mut visitor = GradVisitor {
        grads,
        path: Vec::new(),
        missing: Vec::new(),
    };
    module.visit(&mut visitor);
    visitor.missing
}

/// [`params_without_grad`] over up to `attempts` fresh trials (each builds a network with new
/// random weights and inputs and runs a backward pass): the missing parameters of the last
/// trial, or none as soon as one trial reaches them all. A tiny network's ReLUs can all be
/// dead on a small random batch by chance (a few runs in a hundred), which says nothing about
/// its wiring; a parameter the graph never reaches is missing in every trial.
pub fn params_without_grad_in_trials<M: Module>(
    attempts: usize,
    mut trial: impl FnMut() -> (M, Gradients),
) -> Vec<String> {
    let mut missing = Vec::new();
    for _ in 0..attempts.max(1) {
        let (module, grads) = trial();
        missing = params_without_grad(&module, &grads);
        if missing.is_empty() {
            break;
        }
    }
    missing
}

struct GradVisitor<'a> {
    grads: &'a Gradients,
    path: Vec<String>,
    missing: Vec<String>,
}

impl ModuleVisitor for GradVisitor<'_> {
    fn enter_module(&mut self, name: &str, _container_type: &str) {
        self.path.push(name.to_string());
    }

    fn exit_module(&mut self, _name: &str, _container_type: &str) {
        self.path.pop();
    }

    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let reached = param.val().grad(self.grads).is_some_and(|g: Tensor<D>| {
            let abs_sum: f32 = g.abs().sum().into_scalar();
            abs_sum.is_finite() && abs_sum > 0.0
        });
        if !reached {
            let mut path = self.path.join(".");
            if path.is_empty() {
                path = format!("<param {}>", param.id);
            } else {
                path = format!("{path} ({:?})", param.shape().dims::<D>());
            }
            self.missing.push(path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::nn::{Linear, LinearConfig};
    use burn::tensor::Device;

    #[derive(Module, Debug)]
    struct TwoLayers {
        used: Linear,
        unused: Linear,
    }

    #[test]
    fn parameters_outside_the_graph_are_reported() {
        let device = Device::flex().autodiff();
        let net = TwoLayers {
            used: LinearConfig::new(3, 2).init(&device),
            unused: LinearConfig::new(3, 2).init(&device),
        };
        let grads = net
            .used
            .forward(Tensor::<2>::ones([4, 3], &device))
            .sum()
            .backward();
        let missing = params_without_grad(&net, &grads);
        assert_eq!(
            missing.len(),
            2,
            "expected unused.weight and unused.bias, got {missing:?}"
        );
        assert!(missing.iter().all(|p| p.starts_with("unused.")), "{missing:?}");
        // A zero gradient counts as missing too: the loss 0 * y reaches `used` with zeros.
        let grads = net
            .used
            .forward(Tensor::<2>::ones([4, 3], &device))
            .sum()
            .mul_scalar(0.0)
            .backward();
        assert_eq!(params_without_grad(&net, &grads).len(), 4);
    }
}
