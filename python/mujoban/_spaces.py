"""The observation and action spaces of the physical environment, and the mapping from the
native output arrays to observations and infos (one definition for the single and the vector
env)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from . import _core

GRID = 10
CHANNELS = 4

# Output arrays that are observations (always, with `privileged=True`, per option).
_ALWAYS = ("proprio", "pose")
_PRIVILEGED = ("abstract_state", "box_poses", "walker_velocity")
# Output arrays reported in `info`.
_INFO = ("abstract_state", "box_poses", "num_boxes", "walker_velocity", "solved", "diverged", "episode_seed")
_INSTRUCTION_INFO = ("env_reward", "instruction_discount", "instruction_timed_out")


def observation_keys(egocentric, top_down, instruction: bool, privileged: bool) -> tuple[str, ...]:
    """The keys of the observation dict, in order."""
    keys = list(_ALWAYS)
    if egocentric is not None:
        keys.append("egocentric")
    if top_down is not None:
        keys.append("top_down")
    if instruction:
        keys += ["instruction", "completed"]
    if privileged:
        keys += list(_PRIVILEGED)
    return tuple(keys)


def info_keys(instruction: bool) -> tuple[str, ...]:
    """The keys of `info` taken from the output arrays."""
    return _INFO + (_INSTRUCTION_INFO if instruction else ())


def observation_space(keys, egocentric, top_down) -> spaces.Dict:
    """The single-environment observation space of `keys`."""
    inf = np.float32(np.inf)

    def image(size):
        w, h = size
        return spaces.Box(0, 255, (h, w, 3), np.uint8)

    table: dict[str, Any] = {
        "proprio": spaces.Box(-inf, inf, (_core.PROPRIO_LEN,), np.float32),
        "pose": spaces.Box(-inf, inf, (3,), np.float32),
        "walker_velocity": spaces.Box(-inf, inf, (6,), np.float32),
        "abstract_state": spaces.Box(0, 1, (GRID, GRID, CHANNELS), np.uint8),
        "box_poses": spaces.Box(-inf, inf, (_core.MAX_BOXES, 3), np.float32),
        "instruction": spaces.Box(0.0, 1.0, (_core.NUM_INSTRUCTIONS,), np.float32),
        "completed": spaces.Box(0.0, 1.0, (1,), np.float32),
    }
    if egocentric is not None:
        table["egocentric"] = image(egocentric)
    if top_down is not None:
        table["top_down"] = image(top_down)
    return spaces.Dict({k: table[k] for k in keys})


def action_space(action_dim: int) -> spaces.Box:
    """Walker actions: `[roll, steer]` (rolling ball) or `[roll, steer, kick]`, each in
    [-1, 1]."""
    return spaces.Box(-1.0, 1.0, (action_dim,), np.float32)
