"""Shared fixtures: small, fast configurations and a pixel-capable check."""

from __future__ import annotations

import numpy as np
import pytest

import mujoban


@pytest.fixture
def rng():
    return np.random.default_rng(1234)


def random_actions(rng: np.random.Generator, shape, hold: int = 5):
    """Random walker actions in [-1, 1], each held `hold` steps (as the Rust bench does)."""
    while True:
        a = rng.uniform(-1.0, 1.0, size=shape).astype(np.float32)
        for _ in range(hold):
            yield a


@pytest.fixture(scope="session")
def pixels_available() -> bool:
    """Whether a renderer can be opened (a Vulkan adapter, e.g. Mesa lavapipe)."""
    try:
        mujoban.MujobanEnv(difficulty=1, egocentric=16)
    except mujoban.Error as e:
        pytest.skip(f"no renderer on this machine: {e}")
    return True


def assert_obs_equal(a: dict, b: dict, where: str = "") -> None:
    assert a.keys() == b.keys(), where
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=f"{where} key {k}")
