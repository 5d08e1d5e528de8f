"""Bad arguments raise mujoban.Error (a ValueError) carrying the Rust error's message; the
interpreter survives every one of them."""

from __future__ import annotations

import numpy as np
import pytest

import mujoban


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"difficulty": 6}, r"difficulty must be 1-5, got 6"),
        ({"difficulty": 300}, r"difficulty must be 1-5, got 300"),
        ({"time_limit": 0}, r"time_limit = 0 steps: must be at least 1 step"),
        ({"config": {"physics": {"substep": 0.03}}}, r"physics\.substep = 0\.03"),
        ({"config": {"physics": {"solver_iterations": 0}}}, r"solver_iterations = 0: must be in 1\.\.=64"),
        ({"config": {"pad_tolerance": 0.7}}, r"pad_tolerance = 0\.7: must be in \[0, 0\.5\) m"),
        ({"config": {"no_such_field": 1}}, r"unknown field config\.no_such_field"),
        ({"walker": "unicycle"}, r"walker must be one of"),
        ({"level_file": "/nonexistent/levels.txt"}, r"/nonexistent/levels\.txt"),
        ({"levels": "#####\n#@$x#\n#####"}, r"unknown character 'x' at line 2, column 4"),
        ({"levels": "#####\n#@ .#\n#####"}, r"level starting at line 1: the level has 0 boxes but 1 targets"),
        ({"levels": "#" * 12 + "\n#@$.       #\n" + "#" * 12}, r"cannot pad to 10x10"),
        ({"difficulty": 2, "levels": "#"}, r"at most one level source"),
        ({"egocentric": 0}, r"egocentric = 0: sizes must be positive"),
        ({"egocentric": 5000}, r"width .*must be in 1\.\.=4096"),
    ],
)
def test_bad_options_raise_with_the_rust_message(kwargs, message):
    with pytest.raises(mujoban.Error, match=message):
        mujoban.MujobanEnv(**kwargs)
    assert issubclass(mujoban.Error, ValueError)


def test_bad_vector_options():
    with pytest.raises(mujoban.Error, match=r"num_envs = 0: must be at least 1"):
        mujoban.MujobanVectorEnv(0)
    with pytest.raises(mujoban.Error, match=r"instruction layer needs observations"):
        mujoban.MujobanVectorEnv(2, instruction=True, observations=False)


def test_bad_actions():
    env = mujoban.MujobanEnv(difficulty=1)
    with pytest.raises(mujoban.Error, match="step called before reset"):
        env.step(np.zeros(2, np.float32))
    env.reset(seed=0)
    with pytest.raises(mujoban.Error, match=r"action has shape \(3,\)"):
        env.step(np.zeros(3, np.float32))
    with pytest.raises(mujoban.Error, match=r"action component 1 is not finite \(NaN\)"):
        env.step(np.array([0.0, np.nan], np.float32))
    vec = mujoban.MujobanVectorEnv(3, difficulty=1)
    vec.reset(seed=0)
    with pytest.raises(mujoban.Error, match=r"actions have shape \(2, 2\)"):
        vec.step(np.zeros((2, 2), np.float32))
    with pytest.raises(mujoban.Error, match=r"action component 0 is not finite \(inf\)"):
        vec.step(np.array([[0, 0], [np.inf, 0], [0, 0]], np.float32))
    obs, *_ = vec.step(np.zeros((3, 2), np.float32))
    assert np.isfinite(obs["pose"]).all(), "the env still works after refused steps"


def test_bad_seeds_and_reset_options():
    env = mujoban.MujobanEnv(difficulty=1)
    with pytest.raises(mujoban.Error, match=r"seed must be an integer in \[0, 2\*\*64\)"):
        env.reset(options={"episode_seed": -1})
    with pytest.raises(mujoban.Error, match="unknown reset options"):
        env.reset(options={"level": 3})


def test_bad_instructions():
    with pytest.raises(mujoban.Error, match="no instruction layer"):
        env = mujoban.MujobanEnv(difficulty=1)
        env.reset(seed=0)
        env.issue(1)
    env = mujoban.MujobanEnv(difficulty=1, instruction=True)
    with pytest.raises(mujoban.Error, match="issue called before reset"):
        env.issue(1)
    env.reset(seed=0)
    with pytest.raises(mujoban.Error, match=r"instruction index 7 out of range: must be in 0\.\.5"):
        env.issue(7)
    vec = mujoban.MujobanVectorEnv(2, difficulty=1, instruction=True)
    vec.reset(seed=0)
    with pytest.raises(mujoban.Error, match="slot 5 out of range: the batch has 2"):
        vec.issue(5, 0)


def test_bad_levels_api_arguments():
    with pytest.raises(mujoban.Error, match="difficulty must be 1-5, got 0"):
        mujoban.generate(0, 1)
    with pytest.raises(mujoban.Error, match="unknown character"):
        mujoban.solve("#####\n#@$?#\n#####")
    with pytest.raises(mujoban.Error, match="time_limit_s = -1"):
        mujoban.solve(mujoban.generate(1, 0), time_limit_s=-1.0)
    with pytest.raises(mujoban.Error, match="nonexistent"):
        mujoban.load_levels("/nonexistent")
    soko = mujoban.SokobanEnv(difficulty=1)
    soko.reset(seed=0)
    with pytest.raises(mujoban.Error, match="out of range"):
        soko.step(5)
    with pytest.raises(mujoban.Error, match="integer 0-4"):
        soko.step(1.5)


def test_read_only_output_arrays_raise_instead_of_crashing():
    vec = mujoban.MujobanVectorEnv(2, difficulty=1, copy=False)
    obs, _ = vec.reset(seed=0)
    obs["pose"].flags.writeable = False
    with pytest.raises(mujoban.Error, match="output array not writable"):
        vec.step(np.zeros((2, 2), np.float32))
    obs["pose"].flags.writeable = True
    vec.step(np.zeros((2, 2), np.float32))
