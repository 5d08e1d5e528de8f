//! Evaluation: greedy episodes on evaluation seeds (bit 63 set), never used in training.

use super::Policy;
use crate::env::{BatchStep, VecTask, eval_seed};
use crate::error::Result;
use crate::rng::SeededRng;

/// What an evaluation measured.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EvalResult {
    /// Episodes run.
    pub episodes: u64,
    /// Mean undiscounted return.
    pub mean_return: f64,
    /// Share of episodes that succeeded.
    pub success_rate: f64,
    /// Mean episode length, env steps.
    pub mean_length: f64,
}

/// Runs `episodes` greedy episodes of `policy` on `env`, with evaluation seeds
/// `eval_seed(first .. first + episodes)`. Slots run rounds of one episode each; a slot whose
/// episode ended keeps stepping until its round is over, its results ignored.
pub fn evaluate<E: VecTask, P: Policy>(
    env: &mut E,
    policy: &P,
    episodes: u64,
    first: u64,
) -> Result<EvalResult> {
    let spec = env.spec();
    let b = env.batch();
    let width = spec.action.width();
    let mut obs = vec![0.0; b * spec.obs_dim];
    let mut actions = vec![0.0; b * width];
    let mut out = BatchStep::new(b, spec.obs_dim);
    let mut rng = SeededRng::new(0); // unused by greedy acting
    let (mut done, mut ret_sum, mut wins, mut len_sum) = (0u64, 0.0f64, 0u64, 0u64);
    while done < episodes {
        let n = (episodes - done).min(b as u64) as usize;
        let slots: Vec<usize> = (0..b).collect();
        let seeds: Vec<u64> = (0..b as u64).map(|i| eval_seed(first + done + i)).collect();
        env.reset(&slots, &seeds, &mut obs)?;
        let mut live = vec![true; n];
        let mut ret = vec![0.0f64; n];
        let mut len = vec![0u64; n];
        while live.iter().any(|&l| l) {
            policy.act(&obs, b, false, &mut rng, &mut actions);
            env.step(&actions, &mut out)?;
            for i in 0..n {
                if !live[i] || out.idle[i] {
                    continue;
                }
                len[i] += 1;
                if out.dropped[i] {
                    live[i] = false;
                    continue;
                }
                ret[i] += out.reward[i] as f64;
                if out.terminal[i] || out.truncated[i] {
                    live[i] = false;
                    wins += out.success[i] as u64;
                }
            }
            obs.copy_from_slice(&out.obs);
        }
        ret_sum += ret.iter().sum::<f64>();
        len_sum += len.iter().sum::<u64>();
        done += n as u64;
    }
    Ok(EvalResult {
        episodes,
        mean_return: ret_sum / episodes.max(1) as f64,
        success_rate: wins as f64 / episodes.max(1) as f64,
        mean_length: len_sum as f64 / episodes.max(1) as f64,
    })
}
