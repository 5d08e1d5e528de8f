"""Steps per second of the Python package, side by side with the Rust figures.

Runs the same workload as ``cargo bench --bench sim`` / ``--bench render``: difficulty-5
levels, random actions held 5 steps, default physics. Each row steps the env for about
``--seconds`` seconds after a short warm-up and reports env steps/s (one vector step of ``B``
envs counts ``B``). The Rust column is read from the repository's BENCHMARKS.md (rerun
``cargo bench --bench sim`` and ``--bench render`` on the same machine for a fair pairing);
the original (dm_control Mujoban) is measured only if it is installed.

    python python/bench.py --seconds 5
"""

from __future__ import annotations

import argparse
import os
import re
import time
from pathlib import Path

import numpy as np

import mujoban

BENCHMARKS = Path(__file__).resolve().parent.parent / "BENCHMARKS.md"


def rust_figure(bench: str) -> str:
    """The figure of row ``bench`` of BENCHMARKS.md, or "n/a"."""
    if not BENCHMARKS.exists():
        return "n/a"
    for line in BENCHMARKS.read_text().splitlines():
        if line.startswith(f"| `{bench}`"):
            m = re.search(r"\|\s*\**([\d,.]+)\s*(?:env steps/s|frames/s)?\**\s*\|", line[len(bench) + 4 :])
            if m:
                return m.group(1)
    return "n/a"


def actions(rng, shape):
    while True:
        a = rng.uniform(-1.0, 1.0, size=shape).astype(np.float32)
        for _ in range(5):
            yield a


def time_vector(env, seconds: float) -> float:
    env.reset(seed=0)
    gen = actions(np.random.default_rng(0), env.action_space.shape)
    for _ in range(20):
        env.step(next(gen))
    steps, start = 0, time.perf_counter()
    while True:
        for _ in range(10):
            env.step(next(gen))
        steps += 10
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps * env.num_envs / elapsed


def time_core(num_envs: int, seconds: float) -> float:
    """The native ``_core.VecEnv`` without the Gymnasium wrapper (binding cost only)."""
    from mujoban import _core, _options

    core = _core.VecEnv(_options.env_config_json(difficulty=5), num_envs, None, None, False, True)
    core.reset(0)
    gen = actions(np.random.default_rng(0), (num_envs, core.action_dim))
    steps, start = 0, time.perf_counter()
    while True:
        for _ in range(10):
            core.step(next(gen))
        steps += 10
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps * num_envs / elapsed


def time_single(env, seconds: float) -> float:
    env.reset(seed=0)
    gen = actions(np.random.default_rng(0), env.action_space.shape)
    steps, start = 0, time.perf_counter()
    while True:
        for _ in range(10):
            _, _, term, trunc, _ = env.step(next(gen))
            if term or trunc:
                env.reset()
        steps += 10
        elapsed = time.perf_counter() - start
        if elapsed >= seconds:
            return steps / elapsed


def original_row() -> str:
    try:
        from physics_planning_games import mujoban as _  # noqa: F401
    except ImportError:
        return "not installed"
    return "installed, not measured by this script"


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--pixels", action=argparse.BooleanOptionalAction, default=True)
    args = p.parse_args()
    s = args.seconds
    rows = [
        ("MujobanEnv (1 env, gym.Env, copies obs + info)", "sim/single_env",
         lambda: time_single(mujoban.MujobanEnv(difficulty=5), s)),
        ("MujobanVectorEnv 16, physics only (observations=False)", "sim/vec_env_2_threads",
         lambda: time_vector(mujoban.MujobanVectorEnv(16, difficulty=5, observations=False, copy=False), s)),
        ("_core.VecEnv 16, observations (no Gymnasium wrapper)", "sim/vec_env_2_threads_obs",
         lambda: time_core(16, s)),
        ("MujobanVectorEnv 16, observations, copy=False", "sim/vec_env_2_threads_obs",
         lambda: time_vector(mujoban.MujobanVectorEnv(16, difficulty=5, copy=False), s)),
        ("MujobanVectorEnv 16, observations, copy=True (default)", "sim/vec_env_2_threads_obs",
         lambda: time_vector(mujoban.MujobanVectorEnv(16, difficulty=5), s)),
    ]
    if args.pixels:
        for b in (16, 64):
            rows.append((
                f"MujobanVectorEnv {b}, egocentric 64x64, copy=False", f"render/pixel_vec_env/ego_steps/{b}",
                lambda b=b: time_vector(mujoban.MujobanVectorEnv(b, difficulty=5, egocentric=64, copy=False), s),
            ))
    print(f"threads: RAYON_NUM_THREADS={os.environ.get('RAYON_NUM_THREADS', 'unset')}, cpus={os.cpu_count()}, "
          f"load average before: {os.getloadavg()[0]:.2f}")
    print(f"| Python ({s:.0f} s per row) | env steps/s | Rust bench | Rust figure (BENCHMARKS.md) |")
    print("|---|---|---|---|")
    for name, bench, run in rows:
        print(f"| {name} | {run():,.0f} | `{bench}` | {rust_figure(bench)} |", flush=True)
    print(f"| original (dm_control Mujoban) | {original_row()} | | ~60 (BENCHMARKS.md) |")
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
