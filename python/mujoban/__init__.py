"""mujoban: physically embedded Sokoban (the "peg" Mujoban of Karkus et al. 2020) over a Rust
core, with Gymnasium interfaces.

- ``mujoban.make(...)`` or ``gymnasium.make("Mujoban-v0", ...)``: one physical environment
  (:class:`MujobanEnv`);
- ``mujoban.make_vec(n, ...)`` or ``gymnasium.make_vec("Mujoban-v0", n,
  vectorization_mode="vector_entry_point")``: a batch stepped in Rust (:class:`MujobanVectorEnv`);
- ``gymnasium.make("MujobanSokoban-v0")``: the abstract grid game (:class:`SokobanEnv`);
- :func:`generate`, :func:`solve`, :func:`parse_levels`, :func:`load_levels`: the level
  generator, the push-optimal solver and level files.

Errors from the Rust core are raised as :class:`Error` (a ``ValueError``) with its message.
"""

from __future__ import annotations

import gymnasium as gym

from . import _core
from ._core import (
    ACTION_NAMES,
    CONTROL_DT,
    EVAL_TIME_LIMIT,
    INSTRUCTION_TIME_LIMIT,
    MAX_BOXES,
    TRAIN_TIME_LIMIT,
    Error,
    episode_seed,
    generate,
    load_levels,
    next_episode_seed,
    parse_levels,
    solve,
)
from .env import MujobanEnv
from .sokoban import SokobanEnv
from .vector import MujobanVectorEnv

__all__ = [
    "ACTION_NAMES",
    "CONTROL_DT",
    "EVAL_TIME_LIMIT",
    "INSTRUCTION_TIME_LIMIT",
    "MAX_BOXES",
    "TRAIN_TIME_LIMIT",
    "Error",
    "MujobanEnv",
    "MujobanVectorEnv",
    "SokobanEnv",
    "episode_seed",
    "generate",
    "load_levels",
    "make",
    "make_vec",
    "next_episode_seed",
    "parse_levels",
    "solve",
]


def make(**kwargs) -> MujobanEnv:
    """A :class:`MujobanEnv` (keyword options as its constructor), without Gymnasium's
    wrappers; ``gymnasium.make("Mujoban-v0", **kwargs)`` adds its checkers."""
    return MujobanEnv(**kwargs)


def make_vec(num_envs: int = 16, **kwargs) -> MujobanVectorEnv:
    """A :class:`MujobanVectorEnv` of ``num_envs`` slots."""
    return MujobanVectorEnv(num_envs, **kwargs)


def _register() -> None:
    if "Mujoban-v0" not in gym.registry:
        gym.register(
            id="Mujoban-v0",
            entry_point="mujoban.env:MujobanEnv",
            vector_entry_point="mujoban.vector:MujobanVectorEnv",
        )
    if "MujobanSokoban-v0" not in gym.registry:
        gym.register(id="MujobanSokoban-v0", entry_point="mujoban.sokoban:SokobanEnv")


_register()
