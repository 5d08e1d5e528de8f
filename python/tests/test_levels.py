"""The generator, the solver, level files and the abstract env, through Python."""

from __future__ import annotations

import numpy as np

import mujoban


def test_generate_is_seeded_and_sized():
    a = mujoban.generate(4, 123)
    assert a == mujoban.generate(4, 123)
    assert a != mujoban.generate(4, 124)
    rows = a.splitlines()
    assert len(rows) == 10 and all(len(r) <= 10 for r in rows)
    assert sum(r.count("$") + r.count("*") for r in rows) == 3, "difficulty 4 has 3 boxes"


def test_solver_solution_solves_the_abstract_env():
    for seed in range(5):
        level = mujoban.generate(5, seed)
        result = mujoban.solve(level)
        assert result["outcome"] == "solved", result
        assert len(result["actions"]) == len(result["moves"]) >= result["pushes"] >= 4
        env = mujoban.SokobanEnv(levels=level, max_steps=None)
        env.reset(seed=0)
        total, terminated = 0.0, False
        for i, a in enumerate(result["actions"]):
            assert not terminated, "solved before the last move"
            _, r, terminated, truncated, info = env.step(a)
            total += r
            assert not truncated
        assert terminated and total >= 10.0, (total, seed)


def test_unsolvable_and_limits():
    # The box is in a corner: no push can ever move it onto the target.
    dead = "#####\n#$  #\n#  .#\n#  @#\n#####"
    assert mujoban.solve(dead)["outcome"] == "unsolvable"
    r = mujoban.solve(mujoban.generate(5, 3), max_nodes=1)
    assert r["outcome"] in ("node_limit", "solved") and "expanded" in r


def test_parse_and_load_level_files(tmp_path):
    text = "; first\n#####\n#@$.#\n#####\n\n; second\n######\n#@ $.#\n######\n"
    parsed = mujoban.parse_levels(text)
    assert [(n, line) for n, line, _ in parsed] == [("first", 2), ("second", 7)]
    (tmp_path / "000.txt").write_text(text)
    (tmp_path / "001.txt").write_text("; third\n" + mujoban.generate(2, 5) + "\n")
    loaded = mujoban.load_levels(tmp_path)
    assert len(loaded) == 3 and loaded[0] == parsed[0][2]
    env = mujoban.MujobanEnv(boxoban_dir=tmp_path)
    _, info = env.reset(seed=0)
    assert info["abstract_state"].shape == (10, 10, 4)
    env = mujoban.MujobanEnv(level_file=tmp_path / "000.txt")
    env.reset(seed=0)


def test_abstract_env_semantics():
    env = mujoban.SokobanEnv(levels="#####\n#@$.#\n#####", max_steps=3)
    obs, _ = env.reset(seed=0)
    assert obs.dtype == np.uint8 and obs.shape == (10, 10, 4)
    _, r, term, trunc, info = env.step(3)
    assert (r, term, trunc, info["outcome"]) == (0.0, False, False, "blocked")
    _, r, term, trunc, info = env.step(1)
    assert (r, term, trunc, info["outcome"]) == (11.0, True, False, "pushed")
    env.reset(seed=0)
    for _ in range(2):
        assert not env.step(4)[3]
    assert env.step(4)[3], "truncated at max_steps"
