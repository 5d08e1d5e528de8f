"""Scale-out with Ray: one ``MujobanVectorEnv`` per Ray actor (one actor per CPU of the
cluster), each collecting rollouts with a random policy; the driver gathers them all.

Local run (starts a Ray instance on this machine, loopback only)::

    python examples/ray_rollouts.py --steps 200

On a cluster: start Ray on every machine (``ray start --head`` on one,
``ray start --address=HEAD:6379`` on the others, each with ``pip install ./python``), then
run this script on any of them with ``--address auto`` (or set ``RAY_ADDRESS``). The actor
count defaults to the cluster's CPU count, so the same command uses every machine.

Ray runs its workers at nice 15 (its ``worker_niceness`` default): on a machine shared with
other work they then get a fraction of a core (measured here: 709 instead of 4,076 env
steps/s per actor at a load of 8 on 2 cores). A Ray started by this script uses nice 0; for a
cluster, export ``RAY_worker_niceness=0`` before ``ray start``.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
import ray

import mujoban


@ray.remote(num_cpus=1, runtime_env={"env_vars": {"RAYON_NUM_THREADS": "1"}})
class RolloutWorker:
    """One vector env in one process; rayon runs on the one core Ray gives the actor."""

    def __init__(self, num_envs: int, seed: int, env_kwargs: dict):
        self.env = mujoban.MujobanVectorEnv(num_envs, **env_kwargs)
        self.obs, _ = self.env.reset(seed=seed)
        self.rng = np.random.default_rng(seed)

    def ready(self) -> int:
        """Returns the slot count once the constructor has run (to time rollouts alone)."""
        return self.env.num_envs

    def rollout(self, steps: int) -> dict:
        """``steps`` vector steps of a random policy: observations, actions, rewards and flags
        as ``[steps, num_envs, ...]`` arrays, plus counts and the wall time."""
        n, a_dim = self.env.action_space.shape
        out = {
            "pose": np.empty((steps, n, 3), np.float32),
            "actions": np.empty((steps, n, a_dim), np.float32),
            "rewards": np.empty((steps, n), np.float32),
            "terminated": np.empty((steps, n), bool),
            "truncated": np.empty((steps, n), bool),
        }
        start = time.perf_counter()
        for t in range(steps):
            a = self.rng.uniform(-1, 1, (n, a_dim)).astype(np.float32)
            out["pose"][t] = self.obs["pose"]
            self.obs, r, term, trunc, _ = self.env.step(a)
            out["actions"][t], out["rewards"][t] = a, r
            out["terminated"][t], out["truncated"][t] = term, trunc
        out["wall_s"] = time.perf_counter() - start
        out["env_steps"] = steps * n
        return out


def run(address: str | None, workers: int | None, num_envs: int, steps: int, seed: int, env_kwargs: dict) -> dict:
    """Starts or joins Ray, runs one rollout per actor and returns the totals."""
    if not ray.is_initialized():
        if address is None:
            os.environ.setdefault("RAY_worker_niceness", "0")
        ray.init(address=address, include_dashboard=False, log_to_driver=False)
    if workers is None:
        workers = max(1, int(ray.cluster_resources().get("CPU", 1)))
    actors = [
        RolloutWorker.remote(num_envs, mujoban.episode_seed(seed, k), env_kwargs) for k in range(workers)
    ]
    ray.get([w.ready.remote() for w in actors])
    start = time.perf_counter()
    results = ray.get([w.rollout.remote(steps) for w in actors])
    wall = time.perf_counter() - start
    env_steps = sum(r["env_steps"] for r in results)
    episodes = sum(int(r["terminated"].sum() + r["truncated"].sum()) for r in results)
    first_poses = [r["pose"][0].tobytes() for r in results]
    return {
        "workers": workers,
        "env_steps": env_steps,
        "episodes_ended": episodes,
        "wall_s": wall,
        "steps_per_s": env_steps / wall,
        "distinct_worker_streams": len(set(first_poses)),
        "rollouts": results,
    }


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--address", default=None, help="Ray address ('auto' for a running cluster); default: start a local Ray")
    p.add_argument("--workers", type=int, default=None, help="actors (default: the cluster's CPUs)")
    p.add_argument("--num-envs", type=int, default=16, help="environments per actor")
    p.add_argument("--steps", type=int, default=200, help="vector steps per actor")
    p.add_argument("--difficulty", type=int, default=5)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()
    r = run(args.address, args.workers, args.num_envs, args.steps, args.seed, {"difficulty": args.difficulty})
    print(
        f"{r['workers']} actors x {args.num_envs} envs: {r['env_steps']} env steps in {r['wall_s']:.2f} s "
        f"({r['steps_per_s']:.0f} steps/s, actor start-up excluded), {r['episodes_ended']} episodes ended"
    )


if __name__ == "__main__":
    main()
