//! The learned controller as a [`Controller`]: one slot's recurrent state over the shared
//! network, and its completion predictor's verdict each step.

use super::acting::ActingConfig;
use super::inputs::{FEATURES, IMAGE_BYTES, downsample, write_features};
use super::net::{ControllerNet, SlotState, StepOutput};
use crate::agent::Needs;
use crate::controller::Controller;
use crate::error::Result;
use crate::modular::{Factory, ModularAgent};
use crate::planner::Planner;
use mujoban_learn::nn::standard_normal;
use mujoban_learn::rng::SeededRng;
use mujoban_sim::ObsView;
use mujoban_sim::instruction::CompletionSource;
use mujoban_sim::instruction::{Goal, INSTRUCTION_TIME_LIMIT};
use std::path::Path;

/// Standard deviation of the Gaussian noise on the mean action during an instruction that
/// follows a timed-out one: the exploration noise the student acted with in training (the
/// DAgger runs' `explore_std`). The LSTM state restarts at every instruction and the mean
/// action is a function of the observation, so a retry from the state where the last attempt
/// stalled would otherwise repeat it step for step.
pub const RETRY_NOISE: f32 = 0.1;

/// The seed of the retry noise, drawn afresh at every episode start.
const NOISE_SEED: u64 = 0x7e7_2a11;

/// The learned controller and completion predictor of one slot.
///
/// Per step it runs the network once: [`Controller::predict_completion`] computes the step's
/// outputs and [`Controller::act`] uses them unless the instruction ended in between (then it
/// runs again from a fresh state with the new instruction), exactly as the DAgger run acted.
/// It acts with the mean action, plus [`RETRY_NOISE`] during an instruction that follows a
/// timed-out one (the noise is drawn from a fixed seed, restarted at every episode, so an
/// episode repeats whatever its slot ran before).
#[derive(Clone, Debug)]
pub struct LearnedController {
    net: ControllerNet,
    state: SlotState,
    steps: u32,
    previous_completion: bool,
    completed: bool,
    pending: Option<StepOutput>,
    image: Vec<u8>,
    features: Vec<f32>,
    retrying: bool,
    rng: SeededRng,
    acting: ActingConfig,
}

impl LearnedController {
    /// A controller acting with `net` under the default [`ActingConfig`].
    pub fn new(net: ControllerNet) -> LearnedController {
        LearnedController {
            state: net.initial_state(),
            net,
            steps: 0,
            previous_completion: false,
            completed: false,
            pending: None,
            image: vec![0; IMAGE_BYTES],
            features: vec![0.0; FEATURES],
            retrying: false,
            rng: SeededRng::new(NOISE_SEED),
            acting: ActingConfig::default(),
        }
    }

    /// The same controller reading its network's outputs as `acting` says.
    pub fn with_acting(self, acting: ActingConfig) -> LearnedController {
        LearnedController { acting, ..self }
    }

    /// Loads the model folder `dir`: the network ([`ControllerNet::load`]) and its optional
    /// `acting.toml` ([`ActingConfig::load`]).
    pub fn load(dir: &Path) -> Result<LearnedController> {
        if !mujoban_learn::run::has_weights(dir) {
            return Err(crate::error::Error::NotTrained {
                module: "controller",
                command: "mujoban train controller --preset cpu",
            });
        }
        let acting = ActingConfig::load(dir)?;
        Ok(LearnedController::new(ControllerNet::load(dir)?).with_acting(acting))
    }

    /// The modular agent `name` of this controller (cloned into every slot) and the planners
    /// `make_planner` makes: it reads egocentric pixels and lets the completion predictor end
    /// instructions.
    pub fn into_agent(self, name: &str, make_planner: Factory<dyn Planner>) -> ModularAgent {
        ModularAgent::new(name, make_planner, Box::new(move || Box::new(self.clone())))
            .with_needs(Needs {
                egocentric: true,
                top_down: false,
            })
            .with_completion(CompletionSource::External)
    }

    fn forward(&mut self, goal: &Goal, obs: &ObsView, previous_completion: bool) -> StepOutput {
        downsample(obs.egocentric, &mut self.image);
        write_features(goal, obs, previous_completion, self.steps, &mut self.features);
        let mut states = [&mut self.state];
        let out = self
            .net
            .step(&self.image, &self.features, &mut states)
            .expect("sizes fixed at construction");
        out[0]
    }
}

impl Controller for LearnedController {
    fn reset(&mut self) {
        self.state.fill(0.0);
        self.steps = 0;
        self.previous_completion = false;
        self.completed = false;
        self.pending = None;
        self.retrying = false;
        self.rng = SeededRng::new(NOISE_SEED);
    }

    fn begin(&mut self, _goal: &Goal, _obs: &ObsView) {
        self.retrying = !self.completed && self.steps >= INSTRUCTION_TIME_LIMIT;
        self.state.fill(0.0);
        self.steps = 0;
        self.previous_completion = std::mem::take(&mut self.completed);
        self.pending = None;
    }

    fn act(&mut self, goal: &Goal, obs: &ObsView, action: &mut [f32]) {
        let out = match self.pending.take() {
            Some(out) => out,
            None => {
                let previous = std::mem::take(&mut self.previous_completion);
                self.forward(goal, obs, previous)
            }
        };
        action[..2].copy_from_slice(&out.mean);
        if self.retrying {
            for (a, n) in action[..2].iter_mut().zip(standard_normal(2, &mut self.rng)) {
                *a = (*a + RETRY_NOISE * n).clamp(-1.0, 1.0);
            }
        }
        self.steps += 1;
    }

    fn predict_completion(&mut self, goal: &Goal, obs: &ObsView) -> Option<bool> {
        let out = self.forward(goal, obs, false);
        let done = out.completion > self.acting.completion_threshold;
        self.completed = done;
        self.pending = (!done).then_some(out);
        Some(done)
    }
}
