//! A modular agent made of one planner and one controller per slot: the planner speaks when
//! the instruction layer says a slot is pending (its instruction completed, timed out, or the
//! episode started), the controller turns the slot's goal into torques. Planning and control
//! run in parallel over slots (rayon); issuing goes through the layer's [`Instructions`],
//! the one implementation of completion and timeout. An agent may start each episode by
//! looking around ([`LookAround`]; again after each timed-out instruction and from each new
//! cell if it says so): it turns on the spot and plans nothing for those steps.

use crate::agent::{Agent, Needs};
use crate::controller::Controller;
use crate::error::Result;
use crate::perception::{LookAround, Perception, PushWatch, push_watch};
use crate::planner::Planner;
use mujoban_sim::config::ARENA_SIZE;
use mujoban_sim::glam;
use mujoban_sim::instruction::{CompletionSource, Instruction, Instructions};
use mujoban_sim::world::world_to_cell;
use mujoban_sim::{Batch, ObsView};
use rayon::prelude::*;

/// Makes a fresh module for a new slot.
pub type Factory<T> = Box<dyn Fn() -> Box<T> + Send + Sync>;

struct SlotModules {
    planner: Box<dyn Planner>,
    controller: Box<dyn Controller>,
    unsolvable: bool,
    plan: Option<Instruction>,
    /// The slot's timed-out instructions this episode, as last counted.
    timed_out: u32,
    /// Control steps of looking around still to come.
    look_left: u32,
    /// Whether this step is spent looking around.
    looking: bool,
    /// The cells the slot has looked around from this episode (row-major over the arena).
    visited: [bool; ARENA_SIZE * ARENA_SIZE],
    /// The running instruction's push on the estimate, until it completes.
    pushes: PushWatch,
}

/// Planner + controller, per slot.
pub struct ModularAgent {
    name: String,
    make_planner: Factory<dyn Planner>,
    make_controller: Factory<dyn Controller>,
    slots: Vec<SlotModules>,
    needs: Needs,
    completion: CompletionSource,
    perception: Option<Perception>,
    failure_feedback: bool,
    look_around: LookAround,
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
            perception: None,
            failure_feedback: true,
            look_around: LookAround::NONE,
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

    /// Puts learned perception in front of the planner: every module (planner, instruction
    /// goals, controller) then reads its estimate instead of the true abstract state. It reads
    /// egocentric pixels. The agent takes perception's [`Perception::look_around`].
    pub fn with_perception(mut self, perception: Perception) -> ModularAgent {
        self.look_around = perception.look_around();
        self.perception = Some(perception);
        self.needs.egocentric = true;
        self
    }

    /// Whether, with learned perception, the planner is told when its instruction timed out
    /// ([`Planner::failed`]; default true). With the true state it never is.
    pub fn with_failure_feedback(mut self, on: bool) -> ModularAgent {
        self.failure_feedback = on;
        self
    }

    /// Starts every episode (and, if it says so, follows every timed-out instruction and
    /// precedes planning from each new cell) by turning on the spot for `look_around` (no
    /// planning, no controller meanwhile); replaces what perception asked for.
    pub fn with_look_around(mut self, look_around: LookAround) -> ModularAgent {
        self.look_around = look_around;
        self
    }

    fn ensure_slots(&mut self, n: usize) {
        while self.slots.len() < n {
            self.slots.push(SlotModules {
                planner: (self.make_planner)(),
                controller: (self.make_controller)(),
                unsolvable: false,
                plan: None,
                timed_out: 0,
                look_left: 0,
                looking: false,
                visited: [false; ARENA_SIZE * ARENA_SIZE],
                pushes: PushWatch::default(),
            });
        }
        self.slots.truncate(n);
    }

    /// With learned perception that asks for it ([`Perception::remember_pushes`]), writes
    /// every push completed since the last step into perception's estimate (the box moved
    /// from the cell the walker pushed it from to the cell the goal named), before anything
    /// plans on it. A push that timed out is not written: the box may not have moved.
    fn remember_pushes(&mut self, batch: &Batch, instructions: &Instructions) {
        let Some(p) = self.perception.as_mut().filter(|p| p.remember_pushes()) else {
            return;
        };
        let watches = self.slots.iter_mut().map(|s| &mut s.pushes);
        push_watch::write_completed(watches, batch, instructions, p);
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
        if let Some(p) = &mut self.perception {
            p.observe(batch)?;
        }
        let a = actions.len() / n.max(1);
        // The completion predictors speak first: an instruction they end is replanned now.
        if self.completion == CompletionSource::External {
            let perception = self.perception.as_ref();
            let view = |i: usize| perceived(batch, perception, i);
            let controllers = self.slots.par_iter_mut().map(|s| s.controller.as_mut());
            report_completions(controllers, batch, instructions, view);
        }
        self.remember_pushes(batch, instructions);
        let perception = self.perception.as_ref();
        let view = |i: usize| perceived(batch, perception, i);
        // Plan for pending slots (in parallel: the solver is the expensive part).
        // With an estimated state, a move that timed out is evidence that the estimate is
        // wrong there: the planner is told, so it can try another move (see
        // `Planner::failed`). With the true state a timeout is the controller's failure and the
        // planner is not told.
        let tell_failures = self.failure_feedback && self.perception.is_some();
        let pending: &Instructions = instructions;
        let look_around = self.look_around;
        self.slots.par_iter_mut().enumerate().for_each(|(i, s)| {
            let timed_out = pending.stats(i).timed_out;
            if batch.is_first(i) {
                s.planner.reset();
                s.controller.reset();
                s.unsolvable = false;
                s.timed_out = timed_out;
                s.look_left = look_around.steps;
                s.visited.fill(false);
            }
            if timed_out > s.timed_out {
                s.timed_out = timed_out;
                if tell_failures {
                    s.planner.failed();
                }
                if look_around.after_timeout {
                    s.look_left = look_around.steps;
                }
            }
            if look_around.at_new_cells {
                let [x, y, _] = *batch.slot(i).pose;
                if let Some((r, c)) = world_to_cell(glam::Vec2::new(x, y), ARENA_SIZE, ARENA_SIZE) {
                    // A cell is looked from once: by any look (the start's, a timeout's),
                    // or by one started here because the planner is about to plan from it.
                    let k = r * ARENA_SIZE + c;
                    if pending.is_pending(i) && s.look_left == 0 && !s.visited[k] {
                        s.look_left = look_around.steps;
                    }
                    s.visited[k] |= s.look_left > 0;
                }
            }
            s.looking = s.look_left > 0 && !batch.is_last(i);
            s.look_left = s.look_left.saturating_sub(1);
            s.plan = None;
            if pending.is_pending(i) && !batch.is_last(i) && !s.looking {
                s.plan = Some(s.planner.plan(&view(i)));
                s.unsolvable |= s.planner.stuck();
            }
        });
        for (i, s) in self.slots.iter_mut().enumerate() {
            if let Some(instruction) = s.plan {
                instructions.issue(i, instruction, &view(i));
                s.pushes
                    .issued(instructions.stats(i).issued, instructions.goal(i));
            }
        }
        let issued: &Instructions = instructions;
        self.slots
            .par_iter_mut()
            .zip(actions.par_chunks_mut(a.max(1)))
            .enumerate()
            .for_each(|(i, (s, action))| match issued.goal(i) {
                _ if s.looking => LookAround::action(action),
                Some(goal) if !batch.is_last(i) => {
                    let obs = view(i);
                    if s.plan.is_some() {
                        s.controller.begin(goal, &obs);
                    }
                    s.controller.act(goal, &obs, action);
                }
                _ => action.fill(0.0),
            });
        Ok(())
    }

    fn belief(&self, slot: usize) -> Option<&[u8]> {
        self.perception.as_ref().map(|p| p.estimate(slot).unwrap_or(&[]))
    }

    fn unsolvable(&self, slot: usize) -> bool {
        self.slots.get(slot).is_some_and(|s| s.unsolvable)
    }
}

/// The completion predictors' turn of a control step, before the controllers act: slot `i`'s
/// controller judges its running instruction at `view(i)` (not on an episode's first or last
/// step), and every instruction declared complete is ended in `instructions`. `controllers`
/// yields one controller per slot, in slot order.
pub(crate) fn report_completions<'c, 'o, C: Controller + ?Sized + 'c>(
    controllers: impl IndexedParallelIterator<Item = &'c mut C>,
    batch: &Batch,
    instructions: &mut Instructions,
    view: impl Fn(usize) -> ObsView<'o> + Sync,
) {
    let running: &Instructions = instructions;
    let verdicts: Vec<bool> = controllers
        .enumerate()
        .map(|(i, c)| match running.goal(i) {
            Some(goal) if !batch.is_first(i) && !batch.is_last(i) => {
                c.predict_completion(goal, &view(i)) == Some(true)
            }
            _ => false,
        })
        .collect();
    for (i, done) in verdicts.into_iter().enumerate() {
        if done {
            instructions.report_completion(i, true, &view(i));
        }
    }
}

/// Slot `i`'s observation as the agent's modules see it: with perception's estimate in place
/// of the true abstract state when the agent has learned perception.
fn perceived<'a>(batch: &'a Batch, perception: Option<&'a Perception>, i: usize) -> ObsView<'a> {
    let obs = batch.slot(i);
    match perception {
        Some(p) => ObsView {
            abstract_state: p
                .estimate(i)
                .expect("perception observes the batch before any module reads it"),
            ..obs
        },
        None => obs,
    }
}
