"""A native Gymnasium vector env: N RapierWorld envs stepped on Rust threads, GIL released."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native
from .envs import DEFAULT_RENDER_SIZE, MAX_EPISODE_STEPS, RENDER_FPS, _check_options, _check_render, check_id_task
from .errors import InvalidArgument


class RapierWorldVectorEnv(VectorEnv):
    """``num_envs`` copies of one RapierWorld env configuration, stepped in Rust with the GIL released.

    ## Description

    Built by ``gymnasium.make_vec("RapierWorld/<task>-v3", num_envs=N, vectorization_mode="vector_entry_point")``.
    Each sub-env is a :class:`rapierworld.RapierWorldEnv` (its action and observation tables, rewards and starting
    state); the spaces are batched: actions ``(N, 4)``, observations ``(N, 39)``.

    ## Episode End

    Gymnasium 1.x's ``AutoresetMode.NEXT_STEP``: the step after a sub-env terminates or truncates resets it (its
    action is ignored) and returns its reset observation with reward 0 and both flags False. Results are
    bit-identical to ``SyncVectorEnv`` over N ``RapierWorldEnv`` with the same seeds (``reset(seed=s)`` seeds sub-env
    i with s + i), infos included: each info key maps to an array with a boolean ``_key`` mask, and sub-envs being
    reset have no entries.

    ## Arguments

    | argument | default | meaning |
    |---|---|---|
    | ``num_envs`` | | number of sub-envs |
    | ``max_episode_steps`` | 500 | the episode length of every sub-env (``make_vec`` fills it in from the registration) |
    | ``num_threads`` | None | Rust worker threads: one per available core, never more than ``num_envs`` |
    | ``id_task`` | None | the task the Gymnasium id names (``make_vec`` fills it in); a ``task`` other than it is refused |
    | others | | :class:`RapierWorldEnv`'s (``task``, ``module``, ``reward_mode``, ``render_mode``, ...) |

    ## Version History

    * v0: the native vector env of the four tasks and their modules.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS, "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        task: str = "drawer-open",
        module: str | None = None,
        reward_mode: str = "metaworld",
        terminate_on_success: bool = False,
        render_mode: str | None = None,
        max_episode_steps: int = MAX_EPISODE_STEPS,
        num_threads: int | None = None,
        width: int = DEFAULT_RENDER_SIZE,
        height: int = DEFAULT_RENDER_SIZE,
        goal_observable: bool = True,
        horizon: int | None = None,
        fingers: str = _native.DEFAULT_FINGERS,
        module_version: str = _native.DEFAULT_MODULE_VERSION,
        id_task: str | None = None,
    ) -> None:
        _check_render(render_mode, width, height)
        if horizon is not None:
            # gymnasium.make_vec hands the registered kwargs (horizon=None) and the caller's to this constructor
            raise InvalidArgument(f"the episode length is max_episode_steps: pass max_episode_steps={horizon!r}, "
                                  f"not horizon={horizon!r}")
        if not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise InvalidArgument(f"num_envs must be a positive integer, got {num_envs!r}")
        if not isinstance(max_episode_steps, (int, np.integer)) or max_episode_steps < 1:
            raise InvalidArgument(f"max_episode_steps must be a positive integer, got {max_episode_steps!r}")
        if num_threads is not None and (not isinstance(num_threads, (int, np.integer)) or num_threads < 1):
            raise InvalidArgument(f"num_threads must be a positive integer or None, got {num_threads!r}")
        config = _native.EnvConfig(
            str(task), module=None if module is None else str(module), reward_mode=str(reward_mode),
            terminate_on_success=bool(terminate_on_success), horizon=int(max_episode_steps),
            goal_observable=bool(goal_observable), fingers=str(fingers), module_version=str(module_version))
        self._venv = _native.VecEnv(config, int(num_envs), 0 if num_threads is None else int(num_threads))
        self.task = self._venv.task
        check_id_task(id_task, self.task)
        self.module = self._venv.module
        self.fingers = self._venv.fingers
        self.module_version = self._venv.module_version
        self.num_envs = int(num_envs)
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)
        low, high = self._venv.observation_bounds()
        self.single_observation_space = spaces.Box(low, high, dtype=np.float32)
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)

    @property
    def num_threads(self) -> int:
        return self._venv.num_threads

    def reset(self, *, seed: int | Sequence[int | None] | None = None, options: dict[str, Any] | None = None):
        _check_options(options)
        if seed is None:
            seeds: list[int | None] = [None] * self.num_envs
        elif isinstance(seed, (int, np.integer)):
            self._np_random, self._np_random_seed = seeding.np_random(int(seed))
            seeds = [int(seed) + i for i in range(self.num_envs)]
        else:
            seeds = [None if s is None else int(s) for s in seed]
            if len(seeds) != self.num_envs:
                raise InvalidArgument(f"reset got {len(seeds)} seeds for {self.num_envs} envs")
        if any(s is not None and s < 0 for s in seeds):
            raise InvalidArgument(f"seeds must be non-negative, got {seed!r}")
        return self._venv.reset(seeds), {}

    def step(self, actions):
        obs, rewards, terminated, truncated, values, reset = self._venv.step(actions)
        return obs, rewards, terminated, truncated, _vector_infos(values, reset)

    def render(self):
        """A tuple of RGB images, one per sub-env (as SyncVectorEnv returns), or None without render_mode."""
        if self.render_mode is None:
            return None
        return tuple(self._venv.render(i, self.width, self.height) for i in range(self.num_envs))

    def elapsed_steps(self) -> np.ndarray:
        return np.asarray(self._venv.elapsed_steps(), dtype=np.int64)

    def set_task_vector(self, index: int, vector) -> None:
        self._venv.set_task_vector(int(index), None if vector is None else tuple(float(x) for x in vector))

    def close_extras(self, **kwargs: Any) -> None:
        # Dropping the native object joins its worker threads.
        self._venv = None


#: "_<key>" for each info key, built once: the info dict is built on every step.
_MASK_NAMES: dict[str, str] = {}


def _vector_infos(values: dict, reset: np.ndarray) -> dict:
    """Gymnasium's vector info dict: each key's array over the sub-envs, and a boolean ``_key`` array saying which
    sub-envs have it; the sub-envs being reset this step (next-step autoreset) have none, so the dict is empty when
    every sub-env was reset."""
    present = ~reset
    if not present.any():
        return {}
    infos: dict = {}
    for key, v in values.items():
        infos[key] = v
        infos[_MASK_NAMES.get(key) or _MASK_NAMES.setdefault(key, "_" + key)] = present
    modules = np.array(values["active_module"], dtype=object)
    if reset.any():
        modules[reset] = None
    infos["active_module"] = modules
    return infos
