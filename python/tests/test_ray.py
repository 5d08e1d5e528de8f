"""Smoke tests of the Ray examples on a local Ray (skipped, and reported so, where Ray or
RLlib and torch are not installed)."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def load(name: str):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def ray():
    ray = pytest.importorskip("ray", reason="Ray is optional: pip install ray")
    os.environ.setdefault("RAY_worker_niceness", "0")
    ray.init(include_dashboard=False, log_to_driver=False, num_cpus=2)
    yield ray
    ray.shutdown()


def test_vector_envs_as_ray_actors_collect_rollouts(ray):
    ex = load("ray_rollouts")
    r = ex.run(None, workers=2, num_envs=4, steps=60, seed=0, env_kwargs={"difficulty": 1, "time_limit": 25})
    assert r["workers"] == 2 and r["env_steps"] == 2 * 4 * 60
    assert r["distinct_worker_streams"] == 2, "each actor plays its own seeds"
    assert r["episodes_ended"] >= 2 * 4 * 2, "a 25-step limit ends every slot twice in 60 steps"
    for roll in r["rollouts"]:
        assert roll["pose"].shape == (60, 4, 3) and np.isfinite(roll["pose"]).all()
        assert roll["truncated"].sum() >= 4 * 2


def test_rllib_ppo_trains_one_iteration_on_the_instruction_env():
    """Runs the example script in a fresh process: torch imports triton, which bundles its own
    LLVM and crashes a process that has already loaded Mesa lavapipe's (the pixel tests)."""
    pytest.importorskip("ray.rllib", reason="RLlib is optional: pip install 'ray[rllib]' torch")
    pytest.importorskip("torch", reason="RLlib needs torch: pip install torch")
    cmd = [sys.executable, str(EXAMPLES / "rllib_ppo.py"), "--iterations", "1", "--batch", "256", "--time-limit", "100"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    m = re.search(r"iteration 1: env steps ([\d.]+), episode return mean (\S+)", done.stdout)
    assert m, done.stdout[-3000:]
    assert float(m.group(1)) >= 256
