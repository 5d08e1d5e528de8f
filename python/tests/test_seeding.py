"""Same seed, same actions => bit-identical trajectories; different seeds differ."""

from __future__ import annotations

import numpy as np

import mujoban

from conftest import assert_obs_equal, random_actions


def rollout(env, seed, steps, action_seed=5):
    obs, info = env.reset(seed=seed)
    traj = [(obs, 0.0, False, False, info["episode_seed"])]
    actions = random_actions(np.random.default_rng(action_seed), env.action_space.shape)
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(next(actions))
        traj.append((obs, r, term, trunc, info["episode_seed"]))
        if term or trunc:
            obs, info = env.reset()
            traj.append((obs, 0.0, False, False, info["episode_seed"]))
    return traj


def assert_same(a, b):
    assert len(a) == len(b)
    for i, (x, y) in enumerate(zip(a, b)):
        assert_obs_equal(x[0], y[0], f"step {i}")
        assert x[1:] == y[1:], f"step {i}"


def test_same_seed_identical_trajectory_across_instances_and_episodes():
    kw = {"difficulty": 4, "time_limit": 60, "instruction": True, "privileged": True}
    a = rollout(mujoban.MujobanEnv(**kw), seed=42, steps=150)
    b = rollout(mujoban.MujobanEnv(**kw), seed=42, steps=150)
    assert_same(a, b)
    seeds = {t[4] for t in a}
    assert len(seeds) == 3, f"150 steps with a 60-step limit span 3 episodes, got {seeds}"
    env = mujoban.MujobanEnv(**kw)
    rollout(env, seed=9, steps=10)
    assert_same(rollout(env, seed=42, steps=150), a)


def test_different_seeds_differ():
    a = rollout(mujoban.MujobanEnv(difficulty=5), seed=1, steps=20)
    b = rollout(mujoban.MujobanEnv(difficulty=5), seed=2, steps=20)
    assert not np.array_equal(a[0][0]["pose"], b[0][0]["pose"])


def test_constructor_seed_and_episode_seed_option():
    a = mujoban.MujobanEnv(difficulty=3, seed=77)
    b = mujoban.MujobanEnv(difficulty=3)
    obs_a, info_a = a.reset()
    obs_b, info_b = b.reset(seed=77)
    assert_obs_equal(obs_a, obs_b)
    assert info_a["episode_seed"] == info_b["episode_seed"] == mujoban.episode_seed(77, 0)
    obs_c, info_c = b.reset(options={"episode_seed": info_a["episode_seed"]})
    assert_obs_equal(obs_a, obs_c)
    _, info_next = a.reset()
    assert info_next["episode_seed"] == mujoban.next_episode_seed(info_a["episode_seed"])


def test_unseeded_resets_draw_distinct_training_seeds():
    seeds = set()
    for _ in range(5):
        _, info = mujoban.MujobanEnv(difficulty=1).reset()
        seeds.add(int(info["episode_seed"]))
        assert info["episode_seed"] < 2**63, "training seeds never have bit 63 set"
    assert len(seeds) == 5


def test_abstract_env_seeding_and_level_match():
    s1, s2 = mujoban.SokobanEnv(difficulty=5), mujoban.SokobanEnv(difficulty=5)
    o1, i1 = s1.reset(seed=8)
    o2, _ = s2.reset(seed=8)
    np.testing.assert_array_equal(o1, o2)
    phys = mujoban.MujobanEnv(difficulty=5)
    _, info = phys.reset(seed=8)
    assert phys.level() == s1.level(), "episode seed e plays one level in both envs"
    np.testing.assert_array_equal(info["abstract_state"][..., [0, 1, 3]], o1[..., [0, 1, 3]])
