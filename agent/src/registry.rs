//! The agent registry: agents named the way the paper's table composes them, from a
//! perception, a planner and a controller module (`true/oracle/scripted` is the classical
//! agent). The command line parses names into an [`AgentSpec`] and calls [`build_agent`].

use crate::agent::Agent;
use crate::classical::classical_agent;
use crate::error::{Error, Result};
use crate::learned_controller::LearnedController;
use crate::learned_planner::LearnedPlanner;
use crate::models::module_dir;
use crate::modular::Factory;
use crate::modular::ModularAgent;
use crate::oracle::OraclePlanner;
use crate::perception::explore::{Explore, ExploringPlanner};
use crate::perception::{LookAround, Perception};
use crate::planner::Planner;
use crate::scripted::ScriptedController;
use mujoban_learn::planner::Greedy;
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Where the abstract state the planner reads comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PerceptionKind {
    /// The true abstract state (privileged).
    #[default]
    True,
    /// The learned perception module (pixels and pose in).
    Learned,
}

/// What chooses the instructions.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlannerKind {
    /// The push-optimal solver of `levels`.
    #[default]
    Oracle,
    /// The learned DRC planner.
    Learned,
}

/// What turns instructions into torques.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ControllerKind {
    /// The scripted controller (privileged state).
    #[default]
    Scripted,
    /// The learned controller and completion predictor (pixels in).
    Learned,
}

/// One agent of the paper's table: perception, planner and controller.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct AgentSpec {
    /// Default true.
    pub perception: PerceptionKind,
    /// Default oracle.
    pub planner: PlannerKind,
    /// Default scripted.
    pub controller: ControllerKind,
}

impl AgentSpec {
    /// The classical agent: true perception, oracle planner, scripted controller.
    pub const CLASSICAL: AgentSpec = AgentSpec {
        perception: PerceptionKind::True,
        planner: PlannerKind::Oracle,
        controller: ControllerKind::Scripted,
    };

    /// The all-learned agent: learned perception, planner and controller.
    pub const ALL_LEARNED: AgentSpec = AgentSpec {
        perception: PerceptionKind::Learned,
        planner: PlannerKind::Learned,
        controller: ControllerKind::Learned,
    };
}

impl fmt::Display for AgentSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let p = match self.perception {
            PerceptionKind::True => "true",
            PerceptionKind::Learned => "learned",
        };
        let q = match self.planner {
            PlannerKind::Oracle => "oracle",
            PlannerKind::Learned => "learned",
        };
        let c = match self.controller {
            ControllerKind::Scripted => "scripted",
            ControllerKind::Learned => "learned",
        };
        write!(f, "{p}/{q}/{c}")
    }
}

fn parse_kind<T: Copy>(s: &str, what: &'static str, options: &[(&str, T)]) -> Result<T> {
    let s = s.trim().to_ascii_lowercase();
    options
        .iter()
        .find(|(name, _)| *name == s)
        .map(|(_, k)| *k)
        .ok_or_else(|| Error::UnknownModule {
            what,
            name: s,
            options: options.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", "),
        })
}

impl FromStr for PerceptionKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_kind(
            s,
            "perception",
            &[
                ("true", PerceptionKind::True),
                ("learned", PerceptionKind::Learned),
            ],
        )
    }
}

impl FromStr for PlannerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_kind(
            s,
            "planner",
            &[("oracle", PlannerKind::Oracle), ("learned", PlannerKind::Learned)],
        )
    }
}

impl FromStr for ControllerKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        parse_kind(
            s,
            "controller",
            &[
                ("scripted", ControllerKind::Scripted),
                ("learned", ControllerKind::Learned),
            ],
        )
    }
}

/// How a built agent's learned modules act, beyond which modules it has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AgentOptions {
    /// How a learned planner reads its action (default `None`: what the planner's
    /// `acting.toml` says, else [`Greedy::Safe`]; [`crate::PlannerActing::greedy`]).
    pub planner_greedy: Option<Greedy>,
    /// Whether a learned planner averages its network's outputs over the grid's symmetries
    /// (default `None`: what the planner's `acting.toml` says;
    /// [`crate::PlannerActing::average_symmetries`]).
    pub planner_symmetries: Option<bool>,
    /// With learned perception, whether the planner is told that an instruction timed out,
    /// so that it avoids that move from that estimated position for the rest of the episode
    /// (default true; [`ModularAgent::with_failure_feedback`]).
    pub failure_feedback: bool,
    /// With learned perception, how many control steps each episode starts by turning on the
    /// spot (default `None`: what perception's `acting.toml` says; [`LookAround::steps`]).
    pub look_around_steps: Option<u32>,
    /// With learned perception, whether the agent looks around again after each timed-out
    /// instruction (default `None`: perception's `acting.toml`; [`LookAround::after_timeout`]).
    pub look_after_timeout: Option<bool>,
    /// With learned perception, whether the agent looks around from each cell it is about
    /// to plan from for the first time (default `None`: perception's `acting.toml`;
    /// [`LookAround::at_new_cells`]).
    pub look_at_new_cells: Option<bool>,
    /// With learned perception, how many instructions of each episode the agent may spend
    /// exploring before its planner plans (default `None`: perception's `acting.toml`;
    /// [`Explore::moves`]).
    pub explore_moves: Option<u32>,
    /// With learned perception, how many instructions of each episode the agent may spend
    /// exploring while its estimate is a position the solver's pruning rules prove dead
    /// (default `None`: perception's `acting.toml`; [`Explore::when_dead`]).
    pub explore_when_dead: Option<u32>,
    /// With learned perception, whether the agent writes each push it completes into
    /// perception's estimate (default `None`: perception's `acting.toml`;
    /// [`Perception::moved_box`]).
    pub remember_pushes: Option<bool>,
}

impl Default for AgentOptions {
    fn default() -> Self {
        AgentOptions {
            planner_greedy: None,
            planner_symmetries: None,
            failure_feedback: true,
            look_around_steps: None,
            look_after_timeout: None,
            look_at_new_cells: None,
            explore_moves: None,
            explore_when_dead: None,
            remember_pushes: None,
        }
    }
}

/// Builds the agent `spec` names with the default [`AgentOptions`]. A learned module that has
/// no trained weights yet is [`Error::NotTrained`], naming the command that trains it.
pub fn build_agent(spec: AgentSpec) -> Result<Box<dyn Agent>> {
    build_agent_with(spec, AgentOptions::default())
}

/// [`build_agent`] with `options`.
pub fn build_agent_with(spec: AgentSpec, options: AgentOptions) -> Result<Box<dyn Agent>> {
    if spec == AgentSpec::CLASSICAL {
        return Ok(Box::new(classical_agent()));
    }
    let perception = match spec.perception {
        PerceptionKind::True => None,
        PerceptionKind::Learned => Some(Perception::load(&module_dir("perception"))?),
    };
    let make_planner: Factory<dyn Planner> = match spec.planner {
        PlannerKind::Oracle => Box::new(|| Box::new(OraclePlanner::default())),
        PlannerKind::Learned => {
            let mut planner = LearnedPlanner::load(&module_dir("planner"))?;
            if let Some(greedy) = options.planner_greedy {
                planner = planner.with_greedy(greedy);
            }
            if let Some(on) = options.planner_symmetries {
                planner = planner.with_symmetries_averaged(on);
            }
            Box::new(move || Box::new(planner.clone()))
        }
    };
    // With learned perception the planner may explore first, and on dead estimates
    // (perception's `acting.toml`).
    let acting = perception.as_ref().map(|p| p.explore()).unwrap_or_default();
    let explore = Explore {
        moves: options.explore_moves.unwrap_or(acting.moves),
        when_dead: options.explore_when_dead.unwrap_or(acting.when_dead),
    };
    let make_planner: Factory<dyn Planner> = match perception.is_some() && explore.any() {
        true => Box::new(move || Box::new(ExploringPlanner::new(make_planner(), explore))),
        false => make_planner,
    };
    let name = spec.to_string();
    let agent = match spec.controller {
        ControllerKind::Scripted => ModularAgent::new(
            &name,
            make_planner,
            Box::new(|| Box::new(ScriptedController::default())),
        ),
        ControllerKind::Learned => {
            LearnedController::load(&module_dir("controller"))?.into_agent(&name, make_planner)
        }
    };
    Ok(Box::new(match perception {
        Some(p) => {
            let acting = p.look_around();
            let look_around = LookAround {
                steps: options.look_around_steps.unwrap_or(acting.steps),
                after_timeout: options.look_after_timeout.unwrap_or(acting.after_timeout),
                at_new_cells: options.look_at_new_cells.unwrap_or(acting.at_new_cells),
            };
            let remember = options.remember_pushes.unwrap_or(p.remember_pushes());
            agent
                .with_perception(p.with_remember_pushes(remember))
                .with_failure_feedback(options.failure_feedback)
                .with_look_around(look_around)
        }
        None => agent,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_bad_names_list_the_options() {
        assert_eq!(AgentSpec::default(), AgentSpec::CLASSICAL);
        assert_eq!(AgentSpec::CLASSICAL.to_string(), "true/oracle/scripted");
        assert_eq!("Learned".parse::<PlannerKind>().unwrap(), PlannerKind::Learned);
        let e = "magic".parse::<ControllerKind>().unwrap_err().to_string();
        assert!(e.contains("magic") && e.contains("scripted, learned"), "{e}");
    }

    #[test]
    fn missing_modules_name_the_command_that_trains_them() {
        let empty = std::env::temp_dir().join(format!("mujoban-no-model-{}", std::process::id()));
        let e = LearnedPlanner::load(&empty)
            .err()
            .expect("no weights there")
            .to_string();
        assert!(e.contains("mujoban train planner --preset cpu"), "{e}");
        let e = LearnedController::load(&empty)
            .expect_err("no weights there")
            .to_string();
        assert!(e.contains("mujoban train controller --preset cpu"), "{e}");
        let e = Perception::load(&empty)
            .err()
            .expect("no weights there")
            .to_string();
        assert!(e.contains("mujoban train perception --preset cpu"), "{e}");
        assert_eq!(
            build_agent(AgentSpec::CLASSICAL).unwrap().name(),
            "true/oracle/scripted"
        );
    }
}
