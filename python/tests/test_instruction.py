"""The instruction layer as an env option: one-hot instruction, controller rewards,
completion and timeout."""

from __future__ import annotations

import numpy as np

import mujoban

GRID = 10
N, E, S, W, STAY = range(5)
DELTAS = {N: (-1, 0), E: (0, 1), S: (1, 0), W: (0, -1)}


def feasible_move(abstract_state):
    """A move from the player's cell onto free floor (no wall, no box), or None."""
    (r, c), = np.argwhere(abstract_state[..., 2] == 1)
    for a, (dr, dc) in DELTAS.items():
        cell = abstract_state[r + dr, c + dc]
        if cell[0] == 0 and cell[3] == 0:
            return a
    return None


def env_with_a_free_move(**kwargs):
    """An instruction env reset on the first seed whose start cell has a free neighbour, and
    that move."""
    env = mujoban.MujobanEnv(difficulty=5, instruction=True, time_limit=500, **kwargs)
    for seed in range(50):
        _, info = env.reset(seed=seed)
        move = feasible_move(info["abstract_state"])
        if move is not None:
            return env, move
    raise AssertionError("no seed in 0..50 starts next to free floor")


def test_observation_carries_a_one_hot_instruction():
    env = mujoban.MujobanEnv(difficulty=3, instruction=True)
    obs, info = env.reset(seed=4)
    assert obs["instruction"].shape == (5,) and obs["instruction"].sum() == 1.0
    assert obs["completed"].tolist() == [0.0]
    assert "env_reward" in info and "instruction_timed_out" in info
    assert info["instruction_discount"] == 1.0


def test_stay_completes_with_the_completion_reward():
    env = mujoban.MujobanEnv(difficulty=1, instruction=True, config={"spawn_yaw": 0.0})
    env.reset(seed=0)
    env.issue(STAY)
    obs, reward, *_ , info = env.step(np.zeros(2, np.float32))
    assert obs["completed"].tolist() == [1.0], "the walker spawns on its cell centre"
    assert abs(reward - 4.0) < 0.05, reward
    assert info["instruction_discount"] == 0.0, "a completed instruction ends the controller's episode"
    assert obs["instruction"].sum() == 1.0, "a next instruction was issued"


def test_an_unexecuted_move_times_out_after_120_steps_with_minus_5():
    env, move = env_with_a_free_move()
    env.issue(move)
    zero = np.zeros(2, np.float32)
    for t in range(1, mujoban.INSTRUCTION_TIME_LIMIT + 1):
        obs, reward, term, trunc, info = env.step(zero)
        assert not (term or trunc)
        if t < mujoban.INSTRUCTION_TIME_LIMIT:
            assert not info["instruction_timed_out"] and obs["completed"][0] == 0.0, t
            assert info["instruction_discount"] == 1.0, t
    assert info["instruction_timed_out"] and info["instruction_discount"] == 0.0
    assert abs(reward - -5.0) < 0.05, reward
    assert info["env_reward"] == 0.0


def test_rolling_onto_the_target_cell_completes_the_move():
    _, move = env_with_a_free_move()
    heading = {N: np.pi / 2, E: 0.0, S: -np.pi / 2, W: np.pi}[move]
    # Spawn facing the move (the level depends on the seed only), then roll forward (u < 0).
    env, again = env_with_a_free_move(config={"spawn_yaw": heading})
    assert again == move
    env.issue(move)
    completed_at = None
    for t in range(1, mujoban.INSTRUCTION_TIME_LIMIT + 1):
        obs, reward, *_ = env.step(np.array([-0.5, 0.0], np.float32))
        if obs["completed"][0] == 1.0:
            completed_at = t
            break
    assert completed_at is not None, "rolling straight ahead reaches the neighbouring cell centre"
    assert reward > 3.9, reward


def test_every_episode_starts_with_a_drawn_instruction_after_autoreset():
    vec = mujoban.MujobanVectorEnv(2, difficulty=1, instruction=True, time_limit=3)
    obs, _ = vec.reset(seed=0)
    assert (obs["instruction"].sum(axis=1) == 1.0).all()
    zero = np.zeros(vec.action_space.shape, np.float32)
    for _ in range(3):
        obs, rew, term, trunc, info = vec.step(zero)
    assert trunc.all()
    obs, rew, term, trunc, info = vec.step(zero)
    assert info["first"].all() and (rew == 0.0).all()
    assert (obs["instruction"].sum(axis=1) == 1.0).all(), "a fresh instruction per new episode"
    assert (obs["completed"] == 0.0).all() and (info["instruction_discount"] == 1.0).all()
    assert not info["instruction_timed_out"].any()
