//! The learned planner in the physical world: the DRC of `mujoban-learn` choosing each next
//! instruction greedily from the slot's abstract state (true or estimated), by one of the
//! [`Greedy`] rules (the model folder's `acting.toml` names it; `Safe` where it does not).
//! The network is feed-forward, so replanning on a new state is just the next call; the
//! only memory is the positions the episode has met and how often, which every rule but
//! `Greedy::Any` and `Greedy::Legal` reads ([`Greedy::remembers`]), and the moves that timed
//! out ([`Planner::failed`]), which every rule but `Greedy::Any` avoids from the position
//! they failed in while another move exists. The `acting.toml` may also ask for the
//! network's outputs averaged over the grid's symmetries ([`PlannerActing`]).

use crate::error::{Error, Result};
use crate::planner::Planner;
use mujoban_learn::planner::net::{Greedy, argmax as choose_any, choose_avoiding};
use mujoban_learn::planner::{PlannerNet, Visits};
use mujoban_levels::State;
use mujoban_sim::ObsView;
use mujoban_sim::instruction::Instruction;
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// How a planner model folder's network is read; every field has a default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerActing {
    /// Whether the network's outputs are averaged over the eight symmetries of the grid
    /// (default `false`; [`PlannerNet::with_symmetries_averaged`]).
    pub average_symmetries: bool,
    /// How the action is read from the outputs (default [`Greedy::Safe`]).
    pub greedy: Greedy,
}

impl PlannerActing {
    /// The settings of the model folder `dir`: its `acting.toml`, or the defaults where the
    /// folder has none.
    pub fn load(dir: &Path) -> Result<PlannerActing> {
        crate::models::load_acting(dir)
    }
}

/// A greedy DRC planner sharing one network between slots.
#[derive(Clone)]
pub struct LearnedPlanner {
    net: Arc<PlannerNet>,
    greedy: Greedy,
    /// The positions planned from since the last reset, with how often.
    visits: Visits,
    /// The last position planned from and the move chosen there.
    last: Option<(State, Instruction)>,
    /// Per position, the moves that timed out from it since the last reset.
    failed: HashMap<State, Vec<Instruction>>,
}

impl LearnedPlanner {
    /// The planner whose model folder is `dir` (`net.toml` + `weights.bpk`, as
    /// `mujoban train planner` writes under `model/`), read as its `acting.toml` says
    /// ([`PlannerActing`]: the symmetries and the [`Greedy`] rule).
    pub fn load(dir: &Path) -> Result<LearnedPlanner> {
        if !mujoban_learn::run::has_weights(dir) {
            return Err(Error::NotTrained {
                module: "planner",
                command: "mujoban train planner --preset cpu",
            });
        }
        let acting = PlannerActing::load(dir)?;
        let net = PlannerNet::load(dir)
            .map_err(|e| Error::Model(e.to_string()))?
            .with_symmetries_averaged(acting.average_symmetries);
        let c = net.config();
        let side = mujoban_levels::difficulty::PADDED_SIZE;
        if c.grid != [side, side] || c.input_channels != mujoban_levels::CHANNELS {
            return Err(Error::Model(format!(
                "{}: a planner for {:?} x {} inputs; the world's abstract state is {side}x{side}x{}",
                dir.display(),
                c.grid,
                c.input_channels,
                mujoban_levels::CHANNELS
            )));
        }
        Ok(LearnedPlanner {
            net: Arc::new(net),
            greedy: acting.greedy,
            visits: Visits::new(),
            last: None,
            failed: HashMap::new(),
        })
    }

    /// The same planner reading its action by `greedy`.
    pub fn with_greedy(self, greedy: Greedy) -> LearnedPlanner {
        LearnedPlanner { greedy, ..self }
    }

    /// The same planner, its network's outputs averaged over the grid's symmetries when
    /// `on` (see [`PlannerActing::average_symmetries`]).
    pub fn with_symmetries_averaged(self, on: bool) -> LearnedPlanner {
        let net = (*self.net).clone().with_symmetries_averaged(on);
        LearnedPlanner {
            net: Arc::new(net),
            ..self
        }
    }
}

impl Planner for LearnedPlanner {
    fn reset(&mut self) {
        self.visits.clear();
        self.last = None;
        self.failed.clear();
    }

    fn failed(&mut self) {
        if let Some((state, action)) = self.last.take() {
            let moves = self.failed.entry(state).or_default();
            if !moves.contains(&action) {
                moves.push(action);
            }
        }
    }

    fn plan(&mut self, obs: &ObsView) -> Instruction {
        let (logits, dead) = self
            .net
            .heads(obs.abstract_state, 1)
            .expect("the input shape was checked at load: 10x10x4 abstract states");
        match obs.abstract_view().decode() {
            Some((grid, state)) => {
                self.visits.enter(state);
                let avoid = self.failed.get(&state).map_or(&[][..], Vec::as_slice);
                let action = choose_avoiding(
                    &logits,
                    dead.as_deref(),
                    &grid,
                    &state,
                    self.greedy,
                    &self.visits,
                    avoid,
                );
                self.last = Some((state, action));
                action
            }
            // Not a readable position (e.g. a perception estimate with two players).
            None => {
                self.last = None;
                choose_any(&logits)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::ACTING_FILE;

    #[test]
    fn acting_reads_the_symmetry_average_and_the_rule_defaults_without_a_file_and_names_a_bad_key() {
        let dir = std::env::temp_dir().join(format!("mujoban-planner-acting-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        assert!(!PlannerActing::load(&dir).unwrap().average_symmetries);
        std::fs::write(dir.join(ACTING_FILE), "average_symmetries = true\n").unwrap();
        assert!(PlannerActing::load(&dir).unwrap().average_symmetries);
        assert_eq!(PlannerActing::load(&dir).unwrap().greedy, Greedy::Safe);
        std::fs::write(dir.join(ACTING_FILE), "greedy = \"checked\"\n").unwrap();
        assert_eq!(PlannerActing::load(&dir).unwrap().greedy, Greedy::Checked);
        std::fs::write(dir.join(ACTING_FILE), "greedy = \"sure\"\n").unwrap();
        let err = PlannerActing::load(&dir).unwrap_err().to_string();
        assert!(err.contains(ACTING_FILE) && err.contains("sure"), "{err}");
        std::fs::write(dir.join(ACTING_FILE), "symmetries = 8\n").unwrap();
        let err = PlannerActing::load(&dir).unwrap_err().to_string();
        assert!(err.contains(ACTING_FILE) && err.contains("symmetries"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
