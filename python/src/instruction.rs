//! The instruction layer of `sim::instruction` as an environment option: every slot holds an
//! instruction (one of the five abstract actions); after each step the layer checks its
//! privileged completion test, scores the step with the controller reward (AGENT.md section 2:
//! +4 on completion, -5 on a timeout after `INSTRUCTION_TIME_LIMIT` steps, a small penalty for
//! moving backwards) and issues the next instruction when one completes or times out.
//!
//! Instructions are drawn uniformly from a stream seeded by the slot's episode seed, so they are
//! as reproducible as the episode; Python may override one at any time ([`InstructionLayer::issue`]).
//! An instruction timeout does not end the environment episode (the batched env cannot reset a
//! single slot); it is reported in `instruction_timed_out` with the -5 in the reward.

use mujoban_levels::Action;
use mujoban_sim::glam::Vec2;
use mujoban_sim::instruction::{ControllerReward, Goal, INSTRUCTION_TIME_LIMIT, Instruction};
use mujoban_sim::{Env, Observation, next_episode_seed};

/// Mixed into the episode seed so the instruction stream is independent of the level's.
const INSTRUCTION_STREAM: u64 = 0x696e_7374_7275_0001;

/// One slot's instruction state.
#[derive(Clone, Debug)]
pub struct Slot {
    goal: Option<Goal>,
    steps: u32,
    stream: u64,
    completed: bool,
    timed_out: bool,
    reward: f32,
}

impl Slot {
    /// The instruction being pursued now (stay before the first reset).
    pub fn instruction(&self) -> Instruction {
        self.goal.map_or(Instruction::Stay, |g| g.instruction)
    }

    /// Whether the previous instruction completed on the last step.
    pub fn completed(&self) -> bool {
        self.completed
    }

    /// Whether the previous instruction timed out on the last step.
    pub fn timed_out(&self) -> bool {
        self.timed_out
    }

    /// The controller reward of the last step.
    pub fn reward(&self) -> f32 {
        self.reward
    }

    fn draw(&mut self) -> Instruction {
        self.stream = next_episode_seed(self.stream);
        Action::ALL[(self.stream % Action::COUNT as u64) as usize]
    }
}

/// The instruction state of every slot of an environment or batch.
pub struct InstructionLayer {
    slots: Vec<Slot>,
    reward: ControllerReward,
    limit: u32,
    obs: Observation,
}

impl InstructionLayer {
    /// A layer of `slots` slots with the default controller reward and time limit.
    pub fn new(slots: usize) -> InstructionLayer {
        let slot = Slot {
            goal: None,
            steps: 0,
            stream: 0,
            completed: false,
            timed_out: false,
            reward: 0.0,
        };
        InstructionLayer {
            slots: vec![slot; slots],
            reward: ControllerReward::default(),
            limit: INSTRUCTION_TIME_LIMIT,
            obs: Observation::empty(0),
        }
    }

    /// Every slot's state.
    pub fn slots(&self) -> &[Slot] {
        &self.slots
    }

    /// Advances slot `i` after a reset or step of its environment `env`: the first step of an
    /// episode (`first`: a reset or auto-reset) draws a fresh instruction; any other step
    /// scores the current one.
    pub fn update(&mut self, i: usize, env: &Env, first: bool) {
        env.observe(&mut self.obs);
        let slot = &mut self.slots[i];
        slot.completed = false;
        slot.timed_out = false;
        slot.reward = 0.0;
        if first || slot.goal.is_none() {
            slot.stream = env.episode_seed().unwrap_or(0) ^ INSTRUCTION_STREAM;
            let next = slot.draw();
            slot.goal = Some(Goal::new(next, &self.obs));
            slot.steps = 0;
            return;
        }
        let Some(goal) = slot.goal else { return };
        slot.steps += 1;
        slot.completed = goal.is_complete(&self.obs);
        slot.timed_out = !slot.completed && slot.steps >= self.limit;
        let v = &self.obs.walker_velocity;
        slot.reward = self
            .reward
            .reward(&goal, Vec2::new(v[0], v[1]), slot.completed, slot.timed_out);
        if slot.completed || slot.timed_out {
            let next = slot.draw();
            slot.goal = Some(Goal::new(next, &self.obs));
            slot.steps = 0;
        }
    }

    /// Issues `instruction` to slot `i` now, from its environment's current state; an error
    /// before the first reset.
    pub fn issue(&mut self, i: usize, env: &Env, instruction: Instruction) -> Result<(), String> {
        if env.level().is_none() {
            return Err("issue called before reset".into());
        }
        env.observe(&mut self.obs);
        let slot = &mut self.slots[i];
        slot.goal = Some(Goal::new(instruction, &self.obs));
        slot.steps = 0;
        Ok(())
    }
}
