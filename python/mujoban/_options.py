"""Environment options: keyword arguments -> the Rust ``sim::EnvConfig`` (as JSON), pixel sizes
and seeds.

The Rust defaults are the one definition: the config starts from ``_core.default_env_config()``
and only the fields a caller names are replaced, so a default changed in Rust is a default
changed here.
"""

from __future__ import annotations

import json
import os
from typing import Any, Mapping

import numpy as np

from . import _core

# Training seeds must never have bit 63 set (evaluation seeds do).
TRAIN_SEED_MASK = (1 << 63) - 1

_WALKERS = {"rolling_ball": "RollingBall", "jumping_ball": "JumpingBall"}


def level_source(
    difficulty: int | None = None,
    level_file: str | os.PathLike | None = None,
    boxoban_dir: str | os.PathLike | None = None,
    levels: str | None = None,
) -> dict[str, Any]:
    """The ``sim::LevelSource`` of at most one of: generated levels of ``difficulty`` (1-5, the
    default 5), a level file, a Boxoban directory or level text."""
    given = [
        name
        for name, v in (("level_file", level_file), ("boxoban_dir", boxoban_dir), ("levels", levels))
        if v is not None
    ]
    if len(given) > 1 or (given and difficulty is not None):
        named = given + (["difficulty"] if difficulty is not None else [])
        raise _core.Error(f"give at most one level source, got {', '.join(named)}")
    if level_file is not None:
        return {"File": {"path": os.fspath(level_file)}}
    if boxoban_dir is not None:
        return {"Boxoban": {"dir": os.fspath(boxoban_dir)}}
    if levels is not None:
        return {"Inline": {"text": str(levels)}}
    d = 5 if difficulty is None else difficulty
    if isinstance(d, bool) or not isinstance(d, (int, np.integer)):
        raise _core.Error(f"difficulty must be an integer 1-5, got {d!r}")
    # The config names a difficulty by its Rust name ("Easy" ... "Hard"); Rust maps the number.
    return {"Generated": {"difficulty": _core.difficulty_name(int(d))}}


def env_config_json(
    *,
    difficulty: int | None = None,
    level_file: str | os.PathLike | None = None,
    boxoban_dir: str | os.PathLike | None = None,
    levels: str | None = None,
    pegs: bool | None = None,
    walker: str | None = None,
    time_limit: int | None = None,
    config: Mapping[str, Any] | None = None,
) -> str:
    """The JSON of a ``sim::EnvConfig``: Rust defaults, then the named options, then
    ``config`` (any other field of ``EnvConfig``, e.g. ``{"physics": {"substep": 0.01}}``)."""
    base = json.loads(_core.default_env_config())
    base["level"] = level_source(difficulty, level_file, boxoban_dir, levels)
    if pegs is not None:
        base["pegs"] = bool(pegs)
    if walker is not None:
        if walker not in _WALKERS:
            raise _core.Error(f"walker must be one of {sorted(_WALKERS)}, got {walker!r}")
        base["walker"] = _WALKERS[walker]
    if time_limit is not None:
        if isinstance(time_limit, bool) or not isinstance(time_limit, (int, np.integer)) or time_limit < 0:
            raise _core.Error(f"time_limit must be a positive number of control steps, got {time_limit!r}")
        base["time_limit"] = int(time_limit)
    if config:
        _merge(base, config, "config")
    return json.dumps(base)


def _merge(base: dict, overrides: Mapping[str, Any], where: str) -> None:
    for key, value in overrides.items():
        if key not in base:
            raise _core.Error(f"unknown field {where}.{key}; fields: {sorted(base)}")
        if isinstance(base[key], dict) and isinstance(value, Mapping):
            _merge(base[key], value, f"{where}.{key}")
        else:
            base[key] = value


def image_size(name: str, size: int | tuple[int, int] | None) -> tuple[int, int] | None:
    """``(width, height)`` of an image option given as a side or a pair, or ``None``."""
    if size is None:
        return None
    if isinstance(size, (int, np.integer)) and not isinstance(size, bool):
        w = h = int(size)
    else:
        try:
            w, h = (int(x) for x in size)
        except (TypeError, ValueError):
            raise _core.Error(f"{name} must be a side in pixels or (width, height), got {size!r}") from None
    if w <= 0 or h <= 0:
        raise _core.Error(f"{name} = {size!r}: sizes must be positive")
    return (w, h)


def check_seed(seed: Any) -> int:
    """A seed as a Python int in [0, 2**64), or a ``mujoban.Error``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) < 1 << 64:
        raise _core.Error(f"seed must be an integer in [0, 2**64), got {seed!r}")
    return int(seed)


def draw_seed(rng: np.random.Generator) -> int:
    """A fresh training seed (bit 63 clear) from ``rng``."""
    return int(rng.integers(0, TRAIN_SEED_MASK, dtype=np.uint64, endpoint=True))
