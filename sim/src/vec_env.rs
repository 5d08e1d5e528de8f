//! `B` environments stepped in parallel with rayon, writing the physical fields of a
//! [`Batch`] in place (the [`BatchEnv`] of the physics alone).
//!
//! Semantics:
//! - **Seeding**: [`VecEnv::reset`]`(seed)` seeds slot `i`'s first episode with
//!   [`slot_seed`]`(seed, i)`; later episodes of that slot follow
//!   [`next_episode_seed`](crate::next_episode_seed) unless [`BatchEnv::set_next_seed`] names
//!   another. A slot's trajectory therefore depends
//!   only on `(seed, i)` and its actions: a `VecEnv` of 1 equals slot 0 of a `VecEnv` of N,
//!   for any rayon thread count (each slot owns its rapier world; nothing is shared).
//! - **Auto-reset**: after a slot returns `Last`, its next `step` ignores the slot's action
//!   and starts its next episode, writing a `First` entry (reward 0, discount 1) with the new
//!   episode's first observation (the dm_env / envpool convention).
//! - Buffers are written in place on every call; no allocation per step.

use crate::batch::{Batch, MAX_BOXES};
use crate::batch_env::BatchEnv;
use crate::config::EnvConfig;
use crate::env::{Env, StepInfo, validate_action};
use crate::error::{Error, Result};
use crate::observation::{PROPRIO_LEN, finite_or_zero, write_abstract_state, write_walker};
use mujoban_levels::encoding::ABSTRACT_LEN;
use rayon::prelude::*;

/// The seed of slot `slot`'s first episode for `VecEnv::reset(seed)`.
pub fn slot_seed(seed: u64, slot: usize) -> u64 {
    crate::env::next_episode_seed(seed ^ (slot as u64).wrapping_mul(0xd6e8_feb8_6659_fd93))
}

/// A batch of environments.
pub struct VecEnv {
    envs: Vec<Env>,
    action_dim: usize,
    buffers: Batch,
    infos: Vec<StepInfo>,
    observations: bool,
}

impl VecEnv {
    /// `num_envs` environments of the same config.
    pub fn new(config: EnvConfig, num_envs: usize) -> Result<VecEnv> {
        if num_envs == 0 {
            return Err(Error::InvalidConfig {
                field: "num_envs",
                value: "0".into(),
                reason: "must be at least 1",
            });
        }
        VecEnv::from_configs(vec![config; num_envs])
    }

    /// One environment per config, slot `i` playing `configs[i]` (e.g. a mix of level
    /// sources). The configs must agree on the walker, so that every slot takes the same
    /// action components.
    pub fn from_configs(configs: Vec<EnvConfig>) -> Result<VecEnv> {
        if configs.is_empty() {
            return Err(Error::InvalidConfig {
                field: "num_envs",
                value: "0".into(),
                reason: "must be at least 1",
            });
        }
        if configs.iter().any(|c| c.walker != configs[0].walker) {
            return Err(Error::InvalidConfig {
                field: "walker",
                value: format!("{:?}", configs.iter().map(|c| c.walker).collect::<Vec<_>>()),
                reason: "every slot of a batch must have the same walker",
            });
        }
        let num_envs = configs.len();
        let envs = configs.into_iter().map(Env::new).collect::<Result<Vec<_>>>()?;
        Ok(VecEnv {
            action_dim: envs[0].action_dim(),
            envs,
            buffers: Batch::new(num_envs),
            infos: vec![StepInfo::FIRST; num_envs],
            observations: true,
        })
    }

    /// Whether steps write the observation buffers (default true). Turning it off leaves only
    /// step types, rewards, discounts and flags up to date (for physics benchmarks).
    pub fn set_write_observations(&mut self, on: bool) {
        self.observations = on;
    }

    /// Number of slots `B`.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false (a `VecEnv` has at least one slot).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Action components per slot.
    pub fn action_dim(&self) -> usize {
        self.action_dim
    }

    /// The slots' environments (for scenes and inspection).
    pub fn envs(&self) -> &[Env] {
        &self.envs
    }

    /// The slots' environments, mutably: for tests and tools that edit a world by hand
    /// (which voids the determinism guarantee). The batch is only refreshed by the next step.
    pub fn envs_mut(&mut self) -> &mut [Env] {
        &mut self.envs
    }

    /// The environments and the batch together, for a pixel layer that writes the image
    /// fields of the batch from the environments' scenes after each step.
    pub fn envs_and_batch_mut(&mut self) -> (&[Env], &mut Batch) {
        (&self.envs, &mut self.buffers)
    }

    /// The outputs of the last call.
    pub fn batch(&self) -> &Batch {
        &self.buffers
    }

    /// Resets every slot, slot `i` with [`slot_seed`]`(seed, i)`.
    pub fn reset(&mut self, seed: u64) -> Result<&Batch> {
        self.run(|i, env, _| env.reset_info(slot_seed(seed, i)), None)?;
        Ok(&self.buffers)
    }

    /// Resets slot `i` with `seeds[i]`.
    pub fn reset_with_seeds(&mut self, seeds: &[u64]) -> Result<&Batch> {
        if seeds.len() != self.envs.len() {
            return Err(Error::BatchShape {
                name: "seeds",
                expected: self.envs.len(),
                got: seeds.len(),
            });
        }
        self.run(|i, env, _| env.reset_info(seeds[i]), None)?;
        Ok(&self.buffers)
    }

    /// Steps every slot; `actions` is `[B * action_dim]`, slot-major.
    pub fn step(&mut self, actions: &[f32]) -> Result<&Batch> {
        let (b, a) = (self.envs.len(), self.action_dim);
        if actions.len() != b * a {
            return Err(Error::BatchShape {
                name: "actions",
                expected: b * a,
                got: actions.len(),
            });
        }
        for chunk in actions.chunks(a) {
            validate_action(chunk, a)?;
        }
        self.run(|_, env, action| env.step_info(action), Some(actions))?;
        Ok(&self.buffers)
    }

    /// Runs `f` on every slot in parallel, writing the observation buffers in place, then
    /// scatters the step infos into the scalar buffers. No allocation.
    fn run(
        &mut self,
        f: impl Fn(usize, &mut Env, &[f32]) -> Result<StepInfo> + Sync,
        actions: Option<&[f32]>,
    ) -> Result<()> {
        let a = self.action_dim;
        let obs = self.observations;
        let buf = &mut self.buffers;
        (
            self.envs.par_iter_mut(),
            self.infos.par_iter_mut(),
            buf.pose.par_chunks_mut(3),
            buf.proprio.par_chunks_mut(PROPRIO_LEN),
            buf.walker_velocity.par_chunks_mut(6),
            buf.abstract_state.par_chunks_mut(ABSTRACT_LEN),
            buf.box_poses.par_chunks_mut(MAX_BOXES * 3),
            buf.num_boxes.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .try_for_each(|(i, (env, info, pose, proprio, vel, abs, boxes, nb))| {
                let action = actions.map_or(&[][..], |acts| &acts[i * a..(i + 1) * a]);
                *info = f(i, env, action)?;
                if obs {
                    write_observation(env, pose, proprio, vel, abs, boxes, nb);
                }
                Ok::<(), Error>(())
            })?;
        for (i, info) in self.infos.iter().enumerate() {
            buf.step_types[i] = info.step_type as u8;
            buf.rewards[i] = info.reward;
            buf.discounts[i] = info.discount;
            buf.solved[i] = info.solved as u8;
            buf.truncated[i] = info.truncated as u8;
            buf.diverged[i] = info.diverged as u8;
        }
        Ok(())
    }
}

impl BatchEnv for VecEnv {
    type Error = Error;

    fn num_slots(&self) -> usize {
        self.envs.len()
    }

    fn action_dim(&self) -> usize {
        self.action_dim
    }

    fn reset(&mut self, seed: u64) -> Result<&Batch> {
        VecEnv::reset(self, seed)
    }

    fn reset_with_seeds(&mut self, seeds: &[u64]) -> Result<&Batch> {
        VecEnv::reset_with_seeds(self, seeds)
    }

    fn set_next_seed(&mut self, slot: usize, seed: u64) {
        self.envs[slot].set_next_seed(seed);
    }

    fn step(&mut self, actions: &[f32]) -> Result<&Batch> {
        VecEnv::step(self, actions)
    }

    fn batch(&self) -> &Batch {
        &self.buffers
    }

    fn envs(&self) -> &[Env] {
        &self.envs
    }
}

fn write_observation(
    env: &Env,
    pose: &mut [f32],
    proprio: &mut [f32],
    velocity: &mut [f32],
    abstract_state: &mut [u8],
    box_poses: &mut [f32],
    num_boxes: &mut u8,
) {
    let ep = env.episode();
    let (mut p, mut q, mut v) = ([0.0; PROPRIO_LEN], [0.0; 3], [0.0; 6]);
    write_walker(&ep.world, &mut p, &mut q, &mut v);
    proprio.copy_from_slice(&p);
    pose.copy_from_slice(&q);
    velocity.copy_from_slice(&v);
    write_abstract_state(&ep.level, &ep.world, ep.player, abstract_state);
    box_poses.fill(0.0);
    *num_boxes = ep.world.box_positions().len().min(u8::MAX as usize) as u8;
    for (dst, b) in box_poses.chunks_mut(3).zip(ep.world.box_positions()) {
        dst.copy_from_slice(&b.to_array().map(finite_or_zero));
    }
}
