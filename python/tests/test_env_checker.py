"""Gymnasium's own checkers pass on every environment the package registers."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import mujoban


@pytest.mark.parametrize(
    "kwargs",
    [
        {"difficulty": 1},
        {"difficulty": 5, "privileged": True},
        {"difficulty": 2, "instruction": True, "walker": "jumping_ball", "pegs": False},
    ],
    ids=["d1", "d5-privileged", "instruction-jumping-nopegs"],
)
def test_check_env_physics(kwargs):
    env = mujoban.MujobanEnv(**kwargs)
    check_env(env, skip_render_check=True)


def test_check_env_pixels(pixels_available):
    env = mujoban.MujobanEnv(difficulty=1, egocentric=32, top_down=24, render_mode="rgb_array")
    check_env(env)
    obs, _ = env.reset(seed=3)
    assert obs["egocentric"].shape == (32, 32, 3) and obs["egocentric"].dtype == np.uint8
    assert obs["top_down"].shape == (24, 24, 3)
    assert obs["egocentric"].std() > 0, "a rendered view is not one flat colour"
    assert env.render().shape == (24, 24, 3)


def test_check_env_sokoban():
    check_env(mujoban.SokobanEnv(difficulty=3), skip_render_check=True)


def test_registered_ids_make_checked_envs():
    env = gym.make("Mujoban-v0", difficulty=1, time_limit=50)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert info["abstract_state"].shape == (10, 10, 4)
    assert info["box_poses"].shape == (1, 3), "difficulty 1 has one box"
    vec = gym.make_vec("Mujoban-v0", num_envs=3, vectorization_mode="vector_entry_point", difficulty=1)
    assert isinstance(vec.unwrapped, mujoban.MujobanVectorEnv) and vec.num_envs == 3
    obs, _ = vec.reset(seed=0)
    assert vec.observation_space.contains(obs)
    soko = gym.make("MujobanSokoban-v0", difficulty=2)
    obs, _ = soko.reset(seed=0)
    assert obs.shape == (10, 10, 4)


def test_time_limit_truncates_and_nothing_else_ends_a_random_episode(rng):
    env = mujoban.MujobanEnv(difficulty=5, time_limit=30)
    env.reset(seed=11)
    for t in range(1, 31):
        _, _, terminated, truncated, info = env.step(env.action_space.sample())
        if t < 30:
            assert not (terminated or truncated), t
    assert truncated and not terminated and not info["solved"]
