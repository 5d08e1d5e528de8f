//! The learned planner's network as a deployable module: a [`Drc`] with its config, saved as a
//! folder (`net.toml` + `weights.bpk`) and acting greedily on batches of abstract states.

use crate::error::Result;
use crate::nn::input::abstract_states;
use crate::nn::{Drc, DrcConfig};
use burn::module::Module;
use burn::prelude::*;
use mujoban_levels::rules::{self, Outcome};
use mujoban_levels::{Action, Grid, State};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use crate::run::{NET_FILE, WEIGHTS_FILE};

/// A planner network on a plain (inference) device.
#[derive(Clone, Debug)]
pub struct PlannerNet {
    config: DrcConfig,
    drc: Drc,
    device: Device,
}

impl PlannerNet {
    /// Wraps `drc` (built from `config`), moving it off autodiff for acting.
    pub fn new(config: DrcConfig, drc: &Drc) -> PlannerNet {
        PlannerNet {
            config,
            drc: drc.valid(),
            device: Device::flex(),
        }
    }

    /// A freshly initialised (untrained) network of shape `config`, its weights drawn from
    /// `seed` exactly as a training run with that seed starts.
    pub fn init(config: DrcConfig, seed: u64) -> Result<PlannerNet> {
        let device = Device::flex().autodiff();
        let drc = crate::train::nets::seeded_init(&device, seed, || config.init(&device), |m, t| m.visit(t))?;
        Ok(PlannerNet::new(config, &drc))
    }

    /// The network's shape.
    pub fn config(&self) -> &DrcConfig {
        &self.config
    }

    /// The network itself (plain device).
    pub fn drc(&self) -> &Drc {
        &self.drc
    }

    /// Loads a model folder written by [`PlannerNet::save`].
    pub fn load(dir: &Path) -> Result<PlannerNet> {
        let config: DrcConfig = crate::run::load_config(dir)?;
        let device = Device::flex();
        let drc = crate::run::load_weights(dir, config.init(&device)?)?;
        Ok(PlannerNet { config, drc, device })
    }

    /// Writes `net.toml` and `weights.bpk` into `dir` (created if missing), each atomically.
    pub fn save(&self, dir: &Path) -> Result<()> {
        crate::run::save_model(dir, &self.config, &self.drc)
    }

    /// Policy logits for `batch` states given as 0/1 bytes `[B, H, W, 4]`
    /// (`levels::encoding::encode`), flattened `[B * 5]` in `Action::ALL` order.
    pub fn logits(&self, states: &[u8], batch: usize) -> Result<Vec<f32>> {
        let [h, w] = self.config.grid;
        let x = abstract_states(states, batch, h, w, &self.device)?;
        Ok(self
            .drc
            .forward(x)
            .logits
            .into_data()
            .try_to_vec::<f32>()
            .expect("float logits"))
    }

    /// The greedy action of each of `batch` states (see [`PlannerNet::logits`]).
    pub fn greedy(&self, states: &[u8], batch: usize) -> Result<Vec<Action>> {
        let logits = self.logits(states, batch)?;
        Ok(logits.chunks(Action::COUNT).map(argmax).collect())
    }
}

/// How the greedy action is read from the logits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Greedy {
    /// The largest of the five logits, whatever it does (the raw policy).
    Any,
    /// The largest logit among the moves that change the position: moves into a wall or
    /// against an immovable box, and stay, are skipped (stay only if nothing moves). The
    /// shipped planner acts this way; it needs only the abstract state the planner reads.
    #[default]
    Legal,
}

/// The greedy action of one row of logits on the position `state` of `grid`.
pub fn choose(logits: &[f32], grid: &Grid, state: &State, greedy: Greedy) -> Action {
    match greedy {
        Greedy::Any => argmax(logits),
        Greedy::Legal => {
            let mut best: Option<Action> = None;
            for action in Action::ALL {
                let mut next = *state;
                let moves = !matches!(
                    rules::apply(grid, &mut next, action),
                    Outcome::Stayed | Outcome::Blocked
                );
                if moves && best.is_none_or(|b| logits[action.index()] > logits[b.index()]) {
                    best = Some(action);
                }
            }
            best.unwrap_or(Action::Stay)
        }
    }
}

/// The action of the largest logit (the first on ties).
pub fn argmax(logits: &[f32]) -> Action {
    let mut best = 0;
    for (i, &v) in logits.iter().enumerate() {
        if v > logits[best] {
            best = i;
        }
    }
    Action::from_index(best).expect("one logit per action")
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Level;

    #[test]
    fn legal_greedy_skips_walls_blocked_boxes_and_stay() {
        // East pushes a box into a box (blocked); stay is never chosen while something moves.
        let level: Level = "######\n#    #\n# @$$#\n#  ..#\n######\n".parse().unwrap();
        let (g, s) = (level.grid(), level.state());
        // Logits in N, E, S, W, stay order: the raw argmax is stay, then East, then North.
        let logits = [2.0, 3.0, 0.5, 1.0, 4.0];
        assert_eq!(choose(&logits, g, s, Greedy::Any), Action::Stay);
        assert_eq!(choose(&logits, g, s, Greedy::Legal), Action::North);
        let walled: Level = "#####\n#@$.#\n#####\n".parse().unwrap();
        let logits = [5.0, 0.0, 4.0, 3.0, 1.0];
        assert_eq!(
            choose(&logits, walled.grid(), walled.state(), Greedy::Legal),
            Action::East,
            "north, south and west are walls"
        );
    }
}
