"""The vector env equals single envs slot by slot (auto-reset included), and follows
Gymnasium's NEXT_STEP autoreset and copy conventions."""

from __future__ import annotations

import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import mujoban

from conftest import assert_obs_equal, random_actions


def compare_with_singles(kw, num_envs=4, steps=120, seed=7):
    vec = mujoban.MujobanVectorEnv(num_envs, **kw)
    singles = [mujoban.MujobanEnv(**kw) for _ in range(num_envs)]
    obs, info = vec.reset(seed=seed)
    for i, env in enumerate(singles):
        o, inf = env.reset(options={"episode_seed": mujoban.episode_seed(seed, i)})
        assert_obs_equal({k: v[i] for k, v in obs.items()}, o, f"reset slot {i}")
        assert info["episode_seed"][i] == inf["episode_seed"]
    pending_reset = [False] * num_envs
    actions = random_actions(np.random.default_rng(3), vec.action_space.shape)
    ends = 0
    for t in range(steps):
        a = next(actions)
        obs, rew, term, trunc, info = vec.step(a)
        for i, env in enumerate(singles):
            where = f"step {t} slot {i}"
            if pending_reset[i]:
                o, inf = env.reset()
                r, te, tr = 0.0, False, False
                assert info["first"][i], where
                pending_reset[i] = False
            else:
                o, r, te, tr, inf = env.step(a[i])
                assert not info["first"][i], where
            assert_obs_equal({k: v[i] for k, v in obs.items()}, o, where)
            assert (rew[i], term[i], trunc[i]) == (np.float32(r), te, tr), where
            np.testing.assert_array_equal(info["abstract_state"][i], inf["abstract_state"], where)
            assert info["episode_seed"][i] == inf["episode_seed"], where
            if te or tr:
                pending_reset[i] = True
                ends += 1
    return ends


def test_vector_equals_single_envs_across_autoresets():
    ends = compare_with_singles({"difficulty": 3, "time_limit": 45, "privileged": True})
    assert ends >= 8, f"every slot truncated at least twice in 120 steps, got {ends} ends"


def test_vector_equals_single_envs_with_instructions():
    ends = compare_with_singles({"difficulty": 2, "time_limit": 70, "instruction": True})
    assert ends >= 4


def test_vector_equals_single_envs_with_pixels(pixels_available):
    compare_with_singles({"difficulty": 1, "time_limit": 15, "egocentric": 24}, num_envs=3, steps=20)


def test_next_step_autoreset_contract():
    vec = mujoban.MujobanVectorEnv(2, difficulty=1, time_limit=3)
    assert vec.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    vec.reset(seed=0)
    zero = np.zeros(vec.action_space.shape, np.float32)
    for _ in range(2):
        _, _, term, trunc, _ = vec.step(zero)
        assert not trunc.any()
    _, _, term, trunc, info = vec.step(zero)
    assert trunc.all() and not term.any()
    seeds = info["episode_seed"].copy()
    _, rew, term, trunc, info = vec.step(np.ones_like(zero))
    assert info["first"].all() and not term.any() and not trunc.any() and (rew == 0).all()
    assert [mujoban.next_episode_seed(int(s)) for s in seeds] == info["episode_seed"].tolist()
    assert info["_first"].all()


def test_copy_false_returns_the_same_arrays_and_copy_true_fresh_ones():
    shared = mujoban.MujobanVectorEnv(2, difficulty=1, copy=False)
    o1, _ = shared.reset(seed=1)
    a = np.zeros(shared.action_space.shape, np.float32)
    o2, r2, *_ = shared.step(a)
    o3, r3, *_ = shared.step(a)
    assert o2["pose"] is o3["pose"] and r2 is r3
    fresh = mujoban.MujobanVectorEnv(2, difficulty=1)
    fresh.reset(seed=1)
    p2 = fresh.step(a)[0]["pose"]
    p3 = fresh.step(a)[0]["pose"]
    assert p2 is not p3
    np.testing.assert_array_equal(p3, o3["pose"])


def test_seed_lists_seed_each_slot_as_a_single_env():
    kw = {"difficulty": 3, "time_limit": 20, "instruction": True}
    vec = mujoban.MujobanVectorEnv(3, **kw)
    obs, info = vec.reset(seed=[11, 4, 11])
    singles = [mujoban.MujobanEnv(**kw) for _ in range(3)]
    for i, (env, s) in enumerate(zip(singles, [11, 4, 11])):
        o, inf = env.reset(seed=s)
        assert_obs_equal({k: v[i] for k, v in obs.items()}, o, f"slot {i}")
        assert info["episode_seed"][i] == inf["episode_seed"] == mujoban.episode_seed(s, 0)
    actions = random_actions(np.random.default_rng(2), vec.action_space.shape)
    for t in range(25):  # slots 0 and 2: same seed, same actions => same trajectory
        a = next(actions).copy()
        a[2] = a[0]
        obs, rew, *_ = vec.step(a)
        assert_obs_equal({k: v[0] for k, v in obs.items()}, {k: v[2] for k, v in obs.items()}, f"step {t}")
        assert rew[0] == rew[2], f"step {t}"
    assert not np.array_equal(obs["pose"][0], obs["pose"][1])
    _, info = vec.reset(seed=[None, 4, None])
    assert info["episode_seed"][1] == mujoban.episode_seed(4, 0)
    assert info["episode_seed"][0] != info["episode_seed"][2], "None draws a fresh seed per slot"
    with pytest.raises(mujoban.Error, match=r"batch buffer seeds has 2 elements, expected 3"):
        vec.reset(seed=[1, 2])


def test_reset_without_seed_starts_every_slots_next_episode():
    vec = mujoban.MujobanVectorEnv(2, difficulty=1, time_limit=5)
    _, info = vec.reset(seed=5)
    first = info["episode_seed"].copy()
    assert first.tolist() == [mujoban.episode_seed(5, i) for i in range(2)]
    zero = np.zeros(vec.action_space.shape, np.float32)
    for _ in range(6):  # one auto-reset in every slot
        _, _, _, _, info = vec.step(zero)
    assert info["first"].all()
    current = info["episode_seed"].copy()
    b, info = vec.reset()
    assert info["episode_seed"].tolist() == [mujoban.next_episode_seed(int(s)) for s in current]
    single = mujoban.MujobanEnv(difficulty=1, time_limit=5)
    o, _ = single.reset(options={"episode_seed": int(info["episode_seed"][1])})
    assert_obs_equal({k: v[1] for k, v in b.items()}, o)


def test_vector_envs_step_concurrently_from_python_threads():
    """Stepping releases the GIL; two envs stepped from two threads at once give exactly the
    trajectories they give one after the other."""
    import threading

    def run(seed, out):
        vec = mujoban.MujobanVectorEnv(4, difficulty=2, time_limit=30)
        vec.reset(seed=seed)
        gen = random_actions(np.random.default_rng(seed), vec.action_space.shape)
        out.extend(vec.step(next(gen))[0]["pose"] for _ in range(80))

    sequential = {s: [] for s in (1, 2)}
    for s in sequential:
        run(s, sequential[s])
    threaded = {s: [] for s in (1, 2)}
    threads = [threading.Thread(target=run, args=(s, threaded[s])) for s in threaded]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for s in (1, 2):
        assert len(threaded[s]) == 80
        np.testing.assert_array_equal(np.stack(threaded[s]), np.stack(sequential[s]))
    assert not np.array_equal(sequential[1][-1], sequential[2][-1])
