"""RLlib PPO on the instruction-conditioned Mujoban env (the controller's task of the modular
agent: reach the cell, or push the box, named by a random one-hot instruction).

Physics only, observations flattened: proprio, pose, the instruction and completion signal,
and the privileged abstract state / box poses / walker velocity (the paper's controller sees
egocentric pixels instead; pass ``--egocentric 64`` and a CNN model for that).

Local run::

    python examples/rllib_ppo.py --iterations 20

On a cluster: start Ray on every machine (``pip install ./python`` and ``ray[rllib]`` and
``torch`` on each), run with ``--address auto`` and raise ``--env-runners`` to the number of
CPUs you want sampling.
"""

from __future__ import annotations

import argparse
import os

import gymnasium as gym
import ray
from ray.rllib.algorithms.ppo import PPOConfig
from ray.tune.registry import register_env

import mujoban

ENV_NAME = "mujoban-instruction"


def make_env(cfg: dict) -> gym.Env:
    env = mujoban.MujobanEnv(
        difficulty=cfg.get("difficulty", 1),
        time_limit=cfg.get("time_limit", 300),
        instruction=True,
        privileged=True,
    )
    return gym.wrappers.FlattenObservation(env)


def build(env_runners: int, batch: int, difficulty: int, time_limit: int):
    """A PPO algorithm on the instruction env (RLlib's new API stack, torch)."""
    register_env(ENV_NAME, make_env)
    config = (
        PPOConfig()
        .environment(ENV_NAME, env_config={"difficulty": difficulty, "time_limit": time_limit})
        .env_runners(num_env_runners=env_runners, num_envs_per_env_runner=1, rollout_fragment_length="auto")
        .training(train_batch_size_per_learner=batch, minibatch_size=max(32, batch // 4), num_epochs=2, lr=3e-4)
        .debugging(seed=0)
    )
    return config.build_algo()


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--address", default=None, help="Ray address ('auto' for a running cluster)")
    p.add_argument("--iterations", type=int, default=20)
    p.add_argument("--env-runners", type=int, default=1)
    p.add_argument("--batch", type=int, default=4000, help="env steps per training iteration")
    p.add_argument("--difficulty", type=int, default=1)
    p.add_argument("--time-limit", type=int, default=300)
    args = p.parse_args()
    if args.address is None:
        # Ray's workers default to nice 15, which starves them on a machine shared with other work.
        os.environ.setdefault("RAY_worker_niceness", "0")
    ray.init(address=args.address, include_dashboard=False, log_to_driver=False)
    algo = build(args.env_runners, args.batch, args.difficulty, args.time_limit)
    for i in range(args.iterations):
        result = algo.train()
        runners = result.get("env_runners", {})
        print(
            f"iteration {i + 1}: env steps {runners.get('num_env_steps_sampled_lifetime')}, "
            f"episode return mean {runners.get('episode_return_mean')}"
        )
    algo.stop()
    ray.shutdown()


if __name__ == "__main__":
    main()
