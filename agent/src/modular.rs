//! A modular agent: a planner issues instructions, a controller executes them, and the
//! privileged completion test (or the 120-step instruction limit, forcing completion as at
//! evaluation) decides when the planner speaks again.

use crate::agent::{Agent, AgentStats};
use crate::planner::Planner;
use mujoban_sim::TimeStep;
use mujoban_sim::instruction::{Controller, Goal, INSTRUCTION_TIME_LIMIT, Instruction};

/// Planner + controller.
pub struct ModularAgent {
    name: String,
    planner: Box<dyn Planner>,
    controller: Box<dyn Controller + Send>,
    limit: u32,
    goal: Option<Goal>,
    steps: u32,
    stats: AgentStats,
}

impl ModularAgent {
    /// An agent named `name` from its two modules.
    pub fn new(
        name: &str,
        planner: Box<dyn Planner>,
        controller: Box<dyn Controller + Send>,
    ) -> ModularAgent {
        ModularAgent {
            name: name.to_string(),
            planner,
            controller,
            limit: INSTRUCTION_TIME_LIMIT,
            goal: None,
            steps: 0,
            stats: AgentStats::default(),
        }
    }

    /// The goal being pursued.
    pub fn goal(&self) -> Option<&Goal> {
        self.goal.as_ref()
    }
}

impl Agent for ModularAgent {
    fn name(&self) -> &str {
        &self.name
    }

    fn reset(&mut self, _first: &TimeStep) {
        self.planner.reset();
        self.goal = None;
        self.steps = 0;
        self.stats = AgentStats::default();
    }

    fn act(&mut self, ts: &TimeStep, action: &mut [f32]) {
        let obs = &ts.observation;
        if let Some(goal) = &self.goal {
            if goal.is_complete(obs) {
                self.stats.completed += 1;
                self.goal = None;
            } else if self.steps >= self.limit {
                self.stats.timed_out += 1;
                self.goal = None;
            }
        }
        if self.goal.is_none() {
            let instruction = self.planner.plan(obs);
            self.stats.unsolvable |= self.planner.stuck();
            let goal = Goal::new(instruction, obs);
            self.controller.begin(&goal, obs);
            self.stats.issued += 1;
            self.steps = 0;
            self.goal = Some(goal);
        }
        let goal = self.goal.as_ref().expect("set above");
        self.controller.act(goal, obs, action);
        self.steps += 1;
    }

    fn instruction(&self) -> Option<Instruction> {
        self.goal.map(|g| g.instruction)
    }

    fn stats(&self) -> AgentStats {
        self.stats
    }
}
