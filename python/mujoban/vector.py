"""``MujobanVectorEnv``: a batch of physical environments as a ``gymnasium.vector.VectorEnv``,
stepped in Rust with rayon while the GIL is released."""

from __future__ import annotations

import os
from typing import Any, Mapping

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _core, _options, _spaces


class MujobanVectorEnv(VectorEnv):
    """``num_envs`` Mujoban environments in one Rust ``VecEnv`` (options as ``MujobanEnv``).

    **Autoreset mode: ``AutoresetMode.NEXT_STEP``** (``metadata["autoreset_mode"]``). When slot
    ``i`` terminates or truncates, the *next* ``step`` ignores ``actions[i]`` and returns the
    first observation of its next episode with reward 0 and ``terminated = truncated = False``
    (``info["first"][i]`` is True). The final observation of the ended episode is the one
    returned with ``terminated`` / ``truncated`` set.

    Seeding: ``reset(seed=s)`` seeds slot ``i`` with ``episode_seed(s, i)``; a slot's later
    episodes follow ``next_episode_seed``. Slot ``i`` therefore equals a ``MujobanEnv`` reset
    with ``options={"episode_seed": episode_seed(s, i)}`` and then plain ``reset()`` calls,
    for any number of threads. ``reset(seed=[s0, s1, ...])`` (one per slot, ``None`` for a
    drawn one) gives slot ``i`` the episode of ``MujobanEnv.reset(seed=s_i)``. ``reset()``
    without a seed starts every slot's next episode (``next_episode_seed`` of its current
    one), as ``MujobanEnv.reset()`` does.

    Buffers: the Rust core writes every step into numpy arrays allocated once. With
    ``copy=True`` (the default, as Gymnasium's vector envs) ``step`` returns copies; with
    ``copy=False`` it returns those arrays themselves, which the next ``step`` overwrites (no
    allocation and no copy per step on the Python side).

    ``info`` holds ``[num_envs, ...]`` arrays (abstract state, box poses padded to
    ``MAX_BOXES`` with ``num_boxes``, walker velocity, solved, diverged, first, episode seed;
    with the instruction layer ``env_reward``, ``instruction_discount`` and
    ``instruction_timed_out``), each with its
    Gymnasium ``_key`` mask (all True).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 16,
        *,
        difficulty: int | None = None,
        level_file: str | os.PathLike | None = None,
        boxoban_dir: str | os.PathLike | None = None,
        levels: str | None = None,
        pegs: bool | None = None,
        walker: str | None = None,
        time_limit: int | None = None,
        egocentric: int | tuple[int, int] | None = None,
        top_down: int | tuple[int, int] | None = None,
        instruction: bool = False,
        privileged: bool = False,
        seed: int | None = None,
        copy: bool = True,
        observations: bool = True,
        config: Mapping[str, Any] | None = None,
    ):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 0:
            raise _core.Error(f"num_envs must be a positive integer, got {num_envs!r}")
        ego = _options.image_size("egocentric", egocentric)
        top = _options.image_size("top_down", top_down)
        config_json = _options.env_config_json(
            difficulty=difficulty,
            level_file=level_file,
            boxoban_dir=boxoban_dir,
            levels=levels,
            pegs=pegs,
            walker=walker,
            time_limit=time_limit,
            config=config,
        )
        self._core = _core.VecEnv(config_json, int(num_envs), ego, top, bool(instruction), bool(observations))
        self._out = self._core.outputs()
        self._keys = _spaces.observation_keys(ego, top, instruction, privileged)
        self._info_keys = _spaces.info_keys(instruction) + ("first",)
        self.num_envs = int(num_envs)
        self.single_observation_space = _spaces.observation_space(self._keys, ego, top)
        self.single_action_space = _spaces.action_space(self._core.action_dim)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._copy = bool(copy)
        self._default_seed = None if seed is None else _options.check_seed(seed)
        self._started = False
        self._obs_view = {k: self._out[k] for k in self._keys}
        self._mask = np.ones(self.num_envs, dtype=bool)

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        if options:
            raise _core.Error(f"unknown reset options {sorted(options)}")
        if isinstance(seed, (list, tuple, np.ndarray)):
            # Slot i plays what MujobanEnv.reset(seed=seed[i]) plays; None draws a seed.
            super().reset(seed=None)
            episodes = [
                _options.draw_seed(self.np_random) if s is None else _core.episode_seed(_options.check_seed(s), 0)
                for s in seed
            ]
            self._core.reset_with_seeds(episodes)
        else:
            super().reset(seed=seed)
            if seed is not None:
                self._core.reset(_options.check_seed(seed))
            elif self._started:
                current = self._out["episode_seed"]
                self._core.reset_with_seeds([_core.next_episode_seed(int(s)) for s in current])
            elif self._default_seed is not None:
                self._core.reset(self._default_seed)
            else:
                self._core.reset(_options.draw_seed(self.np_random))
        self._started = True
        return self._observation(), self._info()

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise _core.Error(f"actions have shape {a.shape}, expected {self.action_space.shape}")
        self._core.step(a)
        out = self._out
        if self._copy:
            return self._observation(), out["reward"].copy(), out["terminated"].copy(), out["truncated"].copy(), self._info()
        return self._obs_view, out["reward"], out["terminated"], out["truncated"], self._info()

    def issue(self, slot: int, instruction: int) -> None:
        """Issues instruction ``instruction`` (0 N, 1 E, 2 S, 3 W, 4 stay) to slot ``slot``
        from its current state (instruction layer only)."""
        self._core.issue(int(slot), int(instruction))

    def level(self, slot: int) -> str | None:
        """Slot ``slot``'s current level in Sokoban text (padded to 10x10)."""
        return self._core.level(int(slot))

    def _observation(self) -> dict[str, np.ndarray]:
        if self._copy:
            return {k: v.copy() for k, v in self._obs_view.items()}
        return self._obs_view

    def _info(self) -> dict[str, Any]:
        info: dict[str, Any] = {}
        for k in self._info_keys:
            v = self._out[k]
            info[k] = v.copy() if self._copy else v
            info["_" + k] = self._mask
        return info
