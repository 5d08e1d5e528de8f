"""``SokobanEnv``: the abstract Sokoban environment (grid moves, the physical world's reward)
as a Gymnasium ``Env``, on the same levels as the physical environment."""

from __future__ import annotations

import os
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _core, _options, _spaces


class SokobanEnv(gym.Env):
    """Abstract Sokoban on a 10x10 grid: actions 0 N, 1 E, 2 S, 3 W, 4 stay (the instruction
    order); observation ``[10, 10, 4]`` 0/1 bytes (wall, target, player, box); reward +1 per box
    onto a target, -1 per box off, +10 on the solve. ``terminated`` on the solve, ``truncated``
    after ``max_steps`` (default 120; ``None`` for no limit). ``info["outcome"]`` is "moved",
    "pushed", "blocked" or "stayed".

    Episode seed ``e`` plays the level of the physical environment's episode ``e``; seeding
    follows ``MujobanEnv`` (``reset(seed=s)`` plays ``episode_seed(s, 0)``).
    """

    metadata = {"render_modes": ["ansi"]}

    def __init__(
        self,
        *,
        difficulty: int | None = None,
        level_file: str | os.PathLike | None = None,
        boxoban_dir: str | os.PathLike | None = None,
        levels: str | None = None,
        max_steps: int | None = 120,
        render_mode: str | None = None,
    ):
        import json

        if render_mode not in (None, "ansi"):
            raise _core.Error(f"render_mode must be None or 'ansi', got {render_mode!r}")
        self.render_mode = render_mode
        source = _options.level_source(difficulty, level_file, boxoban_dir, levels)
        if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, (int, np.integer)) or max_steps < 0):
            raise _core.Error(f"max_steps must be a positive integer or None, got {max_steps!r}")
        self._core = _core.SokobanEnv(json.dumps(source), None if max_steps is None else int(max_steps))
        self.observation_space = spaces.Box(0, 1, (_spaces.GRID, _spaces.GRID, _spaces.CHANNELS), np.uint8)
        self.action_space = spaces.Discrete(_core.NUM_INSTRUCTIONS)
        self._episode_seed: int | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        raw = options.pop("episode_seed", None)
        if options:
            raise _core.Error(f"unknown reset options {sorted(options)}; known: ['episode_seed']")
        if raw is not None:
            episode = _options.check_seed(raw)
        elif seed is not None:
            episode = _core.episode_seed(_options.check_seed(seed), 0)
        elif self._episode_seed is not None:
            episode = _core.next_episode_seed(self._episode_seed)
        else:
            episode = _options.draw_seed(self.np_random)
        self._core.reset(episode)
        self._episode_seed = episode
        return self._core.observation.copy(), {"episode_seed": np.uint64(episode)}

    def step(self, action):
        if isinstance(action, (bool, np.bool_)) or not isinstance(action, (int, np.integer)):
            arr = np.asarray(action)
            if arr.shape != () or not np.issubdtype(arr.dtype, np.integer):
                raise _core.Error(f"action must be an integer 0-4, got {action!r}")
            action = int(arr)
        if action < 0:
            raise _core.Error(f"instruction index {action} out of range: must be in 0..5 (N, E, S, W, stay)")
        reward, solved, truncated, outcome = self._core.step(int(action))
        return self._core.observation.copy(), float(reward), solved, truncated, {"outcome": outcome}

    def level(self) -> str:
        """The current position in Sokoban text."""
        return self._core.level()

    def render(self):
        """The position as text (``render_mode="ansi"``)."""
        return self._core.level() if self.render_mode == "ansi" else None
