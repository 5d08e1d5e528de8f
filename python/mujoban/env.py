"""``MujobanEnv``: one physically embedded Sokoban environment as a Gymnasium ``Env``."""

from __future__ import annotations

import os
from typing import Any, Mapping

import gymnasium as gym
import numpy as np

from . import _core, _options, _spaces


class MujobanEnv(gym.Env):
    """Peg Mujoban (the physical world of Karkus et al. 2020) over the Rust core.

    Observations are a dict: ``proprio`` (velocimeter, gyro, accelerometer in the head frame,
    9 floats), ``pose`` (x, y, yaw of the walker), ``egocentric`` / ``top_down`` RGB images if
    asked for, ``instruction`` (one-hot) and ``completed`` with the instruction layer, and the
    privileged ``abstract_state``, ``box_poses``, ``walker_velocity`` with ``privileged=True``.
    ``info`` always has the abstract state (10x10x4: wall, target, player, box), the box poses
    (``[num_boxes, 3]``), the walker velocity, ``solved``, ``diverged`` and ``episode_seed``.

    Episode ends: ``terminated`` when every box is on a pad (reward includes +10) or the
    physics diverged (``info["diverged"]``); ``truncated`` at ``time_limit`` control steps
    (0.05 s each).

    Seeding: ``reset(seed=s)`` plays episode seed ``episode_seed(s, 0)``, the same episode
    as slot 0 of ``MujobanVectorEnv.reset(seed=s)``; ``reset()`` continues with the next
    episode seed (as the vector env's auto-reset does); ``reset(options={"episode_seed": e})``
    plays raw episode seed ``e`` (slot ``i`` of a vector env is ``episode_seed(s, i)``).

    Instruction layer (``instruction=True``, the Rust ``sim::instruction::InstructionEnv``): the
    reward is the controller reward of AGENT.md (+4 on completing the current instruction, -5
    when it times out after 120 steps, a small penalty for moving backwards); the
    environment's reward is in ``info["env_reward"]``, the controller's discount (0 where an
    instruction ended by completion or timeout) in ``info["instruction_discount"]``. A new
    instruction is drawn after each completion or timeout (the episode goes on);
    ``issue(i)`` sets one, ending the current one.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 20}

    def __init__(
        self,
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
        render_mode: str | None = None,
        config: Mapping[str, Any] | None = None,
    ):
        if render_mode not in (None, "rgb_array"):
            raise _core.Error(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        ego = _options.image_size("egocentric", egocentric)
        top = _options.image_size("top_down", top_down)
        if render_mode == "rgb_array" and top is None:
            top = (128, 128)
            self._top_in_obs = top_down is not None
        else:
            self._top_in_obs = True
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
        # One slot of the Rust batched env (the same code path as MujobanVectorEnv).
        self._core = _core.VecEnv(config_json, 1, ego, top, bool(instruction))
        self._out = self._core.outputs()
        self._keys = _spaces.observation_keys(ego, top if self._top_in_obs else None, instruction, privileged)
        self._info_keys = _spaces.info_keys(instruction)
        self.observation_space = _spaces.observation_space(self._keys, ego, top)
        self.action_space = _spaces.action_space(self._core.action_dim)
        self._default_seed = None if seed is None else _options.check_seed(seed)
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
        elif self._default_seed is not None:
            episode = _core.episode_seed(self._default_seed, 0)
        else:
            episode = _options.draw_seed(self.np_random)
        self._core.reset_with_seeds([episode])
        self._episode_seed = episode
        return self._observation(), self._info()

    def step(self, action):
        a = np.ascontiguousarray(action, dtype=np.float32)
        if a.shape != self.action_space.shape:
            raise _core.Error(f"action has shape {a.shape}, the walker takes {self.action_space.shape}")
        self._core.step(a)
        out = self._out
        return (
            self._observation(),
            float(out["reward"][0]),
            bool(out["terminated"][0]),
            bool(out["truncated"][0]),
            self._info(),
        )

    def issue(self, instruction: int) -> None:
        """Issues instruction ``instruction`` (0 N, 1 E, 2 S, 3 W, 4 stay) from the current
        state (instruction layer only)."""
        self._core.issue(0, int(instruction))

    def level(self) -> str | None:
        """The current level in Sokoban text (padded to 10x10)."""
        return self._core.level(0)

    def render(self):
        """The top-down image ``[H, W, 3]`` (``render_mode="rgb_array"``)."""
        if self.render_mode != "rgb_array":
            return None
        return self._out["top_down"][0].copy()

    def _observation(self) -> dict[str, np.ndarray]:
        return {k: self._out[k][0].copy() for k in self._keys}

    def _info(self) -> dict[str, Any]:
        out = self._out
        info: dict[str, Any] = {k: out[k][0].copy() for k in self._info_keys}
        info["box_poses"] = info["box_poses"][: int(out["num_boxes"][0])]
        for k in ("solved", "diverged", "instruction_timed_out"):
            if k in info:
                info[k] = bool(info[k])
        # A numpy uint64 (not a Python int): Gymnasium's vector wrappers stack infos into arrays.
        info["episode_seed"] = np.uint64(info["episode_seed"])
        info["num_boxes"] = int(info["num_boxes"])
        for k in ("env_reward", "instruction_discount"):
            if k in info:
                info[k] = float(info[k])
        return info
