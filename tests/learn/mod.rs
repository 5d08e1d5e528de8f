//! Integration tests of the learning core (`mujoban-learn`): tiny-budget training runs that
//! prove the learners learn, and bit-exact resume.

mod learning;
mod planner;

use burn::module::{Module, ModuleVisitor, Param};
use burn::prelude::*;

/// Every float parameter of a module, in visiting order.
fn params<M: Module>(m: &M) -> Vec<Vec<f32>> {
    struct Collect(Vec<Vec<f32>>);
    impl ModuleVisitor for Collect {
        fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
            self.0.push(p.val().into_data().try_to_vec::<f32>().unwrap());
        }
    }
    let mut c = Collect(Vec::new());
    m.visit(&mut c);
    c.0
}
