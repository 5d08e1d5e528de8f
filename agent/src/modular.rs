//! A modular agent made of one planner and one controller per slot: the planner speaks when
//! the instruction layer says a slot is pending (its instruction completed, timed out, or the
//! episode started), the controller turns the slot's goal into torques. Planning and control
//! run in parallel over slots (rayon); issuing goes through the layer's [`Instructions`],
//! the one implementation of completion and timeout.

use crate::agent::{Agent, Needs};
use crate::controller::Controller;
use crate::error::Result;
use crate::planner::Planner;
use mujoban_sim::Batch;
use mujoban_sim::instruction::{CompletionSource, Instruction, Instructions};
use rayon::prelude::*;

/// Makes a fresh module for a new slot.
pub type Factory<T> = Box<dyn Fn() -> Box<T> + Send + Sync>;

struct SlotModules {
    planner: Box<dyn Planner>,
    controller: Box<dyn Controller>,
    unsolvable: bool,
    plan: Option<Instruction>,
}

/// Planner + controller, per slot.
pub struct ModularAgent {
    name: String,
    make_planner: Factory<dyn Planner>,
    make_controller: Factory<dyn Controller>,
    slots: Vec<SlotModules>,
    needs: Needs,
    completion: CompletionSource,
}

impl ModularAgent {
    /// An agent named `name` whose slots get modules from the two factories.
    pub fn new(
        name: &str,
        make_planner: Factory<dyn Planner>,
        make_controller: Factory<dyn Controller>,
    ) -> ModularAgent {
        ModularAgent {
            name: name.to_string(),
            make_planner,
            make_controller,
            slots: Vec::new(),
            needs: Needs::default(),
            completion: CompletionSource::Privileged,
        }
    }

    /// Declares the observations the modules read (pixels for a learned controller).
    pub fn with_needs(mut self, needs: Needs) -> ModularAgent {
        self.needs = needs;
        self
    }

    /// Lets the controllers' completion predictors end instructions
    /// ([`CompletionSource::External`]) instead of the privileged test.
    pub fn with_completion(mut self, completion: CompletionSource) -> ModularAgent {
        self.completion = completion;
        self
    }

    fn ensure_slots(&mut self, n: usize) {
        while self.slots.len() < n {
            self.slots.push(SlotModules {
                planner: (self.make_planner)(),
                controller: (self.make_controller)(),
                unsolvable: false,
                plan: None,
            });
        }
        self.slots.truncate(n);
    }
}

impl Agent for ModularAgent {
    fn name(&self) -> &str {
        &self.name
    }

    fn needs(&self) -> Needs {
        self.needs
    }

    fn completion_source(&self) -> CompletionSource {
        self.completion
    }

    fn act(&mut self, batch: &Batch, instructions: &mut Instructions, actions: &mut [f32]) -> Result<()> {
        let n = batch.len();
        self.ensure_slots(n);
        let a = actions.len() / n.max(1);
        // The completion predictors speak first: an instruction they end is replanned now.
        if self.completion == CompletionSource::External {
            let running: &Instructions = instructions;
            let verdicts: Vec<bool> = self
                .slots
                .par_iter_mut()
                .enumerate()
                .map(|(i, s)| match running.goal(i) {
                    Some(goal) if !batch.is_first(i) && !batch.is_last(i) => {
                        s.controller.predict_completion(goal, &batch.slot(i)) == Some(true)
                    }
                    _ => false,
                })
                .collect();
            for (i, done) in verdicts.into_iter().enumerate() {
                if done {
                    instructions.report_completion(i, true, &batch.slot(i));
                }
            }
        }
        // Plan for pending slots (in parallel: the solver is the expensive part).
        let pending: &Instructions = instructions;
        self.slots.par_iter_mut().enumerate().for_each(|(i, s)| {
            if batch.is_first(i) {
                s.planner.reset();
                s.unsolvable = false;
            }
            s.plan = None;
            if pending.is_pending(i) && !batch.is_last(i) {
                s.plan = Some(s.planner.plan(&batch.slot(i)));
                s.unsolvable |= s.planner.stuck();
            }
        });
        for (i, s) in self.slots.iter().enumerate() {
            if let Some(instruction) = s.plan {
                instructions.issue(i, instruction, &batch.slot(i));
            }
        }
        let issued: &Instructions = instructions;
        self.slots
            .par_iter_mut()
            .zip(actions.par_chunks_mut(a.max(1)))
            .enumerate()
            .for_each(|(i, (s, action))| match issued.goal(i) {
                Some(goal) if !batch.is_last(i) => {
                    let obs = batch.slot(i);
                    if s.plan.is_some() {
                        s.controller.begin(goal, &obs);
                    }
                    s.controller.act(goal, &obs, action);
                }
                _ => action.fill(0.0),
            });
        Ok(())
    }

    fn unsolvable(&self, slot: usize) -> bool {
        self.slots.get(slot).is_some_and(|s| s.unsolvable)
    }
}
