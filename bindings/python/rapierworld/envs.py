"""Gymnasium environments over the Rust core: one task or module (:class:`RapierWorldEnv`) and
Meta-World's multi-task MT1 entry (:class:`RapierWorldMT1Env`)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import seeding

from . import _native
from .errors import InvalidArgument

#: Env steps per second of simulated time (one env step is ``_native.ENV_DT``, 0.0125 s, as in Meta-World).
RENDER_FPS = round(1 / _native.ENV_DT)
#: Meta-World's default render size.
DEFAULT_RENDER_SIZE = 480
#: The Rust env's horizon when it keeps no limit of its own (``horizon=None``): the largest u32.
UNBOUNDED = 2**32 - 1

#: Meta-World's episode length (``max_path_length``), the default of ``max_episode_steps``.
MAX_EPISODE_STEPS: int = _native.MAX_EPISODE_STEPS


def _check_seed(seed: Any) -> None:
    """A reset seed is None or an integer in [0, 2**64) (the Rust generator's seed)."""
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, (int, np.integer))
                             or not 0 <= int(seed) < 2**64):
        raise InvalidArgument(f"reset seed must be None or an integer in [0, 2**64), got {seed!r}")


def _check_render(render_mode: str | None, width: int, height: int) -> None:
    if render_mode not in (None, "rgb_array"):
        raise InvalidArgument(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
    for name, v in (("width", width), ("height", height)):
        if not isinstance(v, (int, np.integer)) or not 1 <= v <= 2048:
            raise InvalidArgument(f"{name} must be an integer in 1..2048, got {v!r}")


def _check_options(options: dict[str, Any] | None, allowed: tuple[str, ...] = ()) -> dict[str, Any]:
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise InvalidArgument(f"options must be a dict or None, got {type(options).__name__}")
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise InvalidArgument(f"unknown reset option(s) {unknown}; accepted: {list(allowed)}")
    return options


def _built_by_make(cls: type[gym.Env], kwargs: dict[str, Any]) -> gym.Env:
    """What ``gymnasium.make`` builds. The registered entry points are the functions below, not the classes, so that
    make passes ``render_mode`` through unchanged: given a class whose ``metadata`` lacks "human", make would swap
    ``render_mode="human"`` for "rgb_array" and add its HumanRendering wrapper, which fails only at the first
    ``reset()`` where pygame or a display is missing. Here "human" is refused at construction, and
    "rgb_array_list" gets Gymnasium's RenderCollection, as make gives it for a class entry point."""
    render_mode = kwargs.get("render_mode")
    if render_mode == "human":
        raise InvalidArgument(
            "render_mode='human' is not supported (RapierWorld renders off-screen); supported: None, 'rgb_array', "
            "'rgb_array_list'. To watch an episode, write a video (python -m rapierworld.video) or wrap an "
            "rgb_array env: gymnasium.wrappers.HumanRendering(gymnasium.make(env_id, render_mode='rgb_array')), "
            "which needs pygame and a display")
    if render_mode == "rgb_array_list":
        return gym.wrappers.RenderCollection(cls(**{**kwargs, "render_mode": "rgb_array"}))
    return cls(**kwargs)


def check_id_task(id_task: str | None, env_task: str) -> None:
    """Refuses an env whose task (``env_task``, the Rust side's name for it) is not the one its Gymnasium id names
    (``id_task``, registered with the id): ``gymnasium.make("RapierWorld/drawer-open-v3", task="window-open")`` would
    otherwise be window-open under drawer-open's id, and every record that names the task by the id would be wrong."""
    if id_task is not None and env_task != id_task:
        raise InvalidArgument(
            f"this id is the {id_task} task's, but task={env_task!r} was passed: make the {env_task} task by its own id, "
            f"gymnasium.make(rapierworld.env_id({env_task!r}))")


def check_no_horizon(kwargs: dict[str, Any]) -> None:
    """Refuses ``horizon`` under ``gymnasium.make``: there the episode length is ``max_episode_steps`` alone
    (Gymnasium's TimeLimit truncates), and a horizon of the caller's would disagree with it. The registered kwargs
    carry ``horizon=None``, so a value here is the caller's."""
    horizon = kwargs.get("horizon")
    if horizon is not None:
        raise InvalidArgument(
            f"under gymnasium.make the episode length is max_episode_steps (Gymnasium's TimeLimit): pass "
            f"max_episode_steps={horizon!r}, not horizon={horizon!r}")


def task_env_from_make(**kwargs: Any) -> gym.Env:
    """The entry point of ``RapierWorld/<task>-v<N>``: :class:`RapierWorldEnv` (see :func:`_built_by_make`), of the
    task the id names."""
    id_task = kwargs.pop("id_task", None)
    check_no_horizon(kwargs)
    env = _built_by_make(RapierWorldEnv, kwargs)
    try:
        check_id_task(id_task, env.unwrapped.task)
    except InvalidArgument:
        env.close()
        raise
    return env


def mt1_env_from_make(**kwargs: Any) -> gym.Env:
    """The entry point of ``RapierWorld/MT1``: :class:`RapierWorldMT1Env` (see :func:`_built_by_make`)."""
    check_no_horizon(kwargs)
    if "env_name" not in kwargs:
        names = ", ".join(f"{t}-v3" for t in _native.TASKS)
        raise InvalidArgument(f"RapierWorld/MT1 needs env_name, the task ({names}), as Meta-World/MT1 does: "
                              "gymnasium.make('RapierWorld/MT1', env_name='drawer-open-v3')")
    return _built_by_make(RapierWorldMT1Env, kwargs)


class RapierWorldEnv(gym.Env):
    """One Meta-World v3 task (or one of its HASAC modules) simulated by rapier in Rust.

    ## Description

    A Sawyer gripper above a table moves a drawer (``drawer-open``, ``drawer-close``) or a sliding window
    (``window-open``, ``window-close``), as Meta-World v3's tasks of the same names: the same observation layout,
    reward formulas and success tests, on rapier physics (docs/design/physics.md, docs/design/differences.md). A module
    (``module="reach"`` or ``"pull-lever"``) is one stage of the task as its own environment with its own start,
    reward and success test (docs/design/rewards.md).

    ## Action Space

    ``Box(-1, 1, (4,), float32)``; values outside [-1, 1] are clipped, NaN/inf or a wrong shape raise ``InvalidAction``.

    | index | action | unit |
    |---|---|---|
    | 0, 1, 2 | hand displacement target Δx, Δy, Δz | 1/100 m per env step at ±1 (the mocap moves 1 cm) |
    | 3 | gripper effort: +1 closes, -1 opens | torque command, unitless |

    ## Observation Space

    ``Box(low, high, (39,), float32)``; the declared bounds contain every observation.

    | index | observation | unit |
    |---|---|---|
    | 0, 1, 2 | hand body position x, y, z (Meta-World 3.1's ``get_endeff_pos``; not the tool-centre point) | m |
    | 3 | gripper opening, 0 closed to 1 open | unitless |
    | 4, 5, 6 | object point: the drawer handle or the window handle | m |
    | 7, 8, 9, 10 | object orientation quaternion (w, x, y, z) | unitless |
    | 11-17 | zeros (Meta-World's second-object slot) | - |
    | 18-35 | indices 0-17 of the previous step | as above |
    | 36, 37, 38 | goal position (zeros with ``goal_observable=False``) | m |

    The rewards use the tool-centre point, the fingertips' midpoint, 4.5 cm below the hand body.

    ## Rewards

    ``reward_mode="metaworld"``: Meta-World v3's reward of the task, in [0, 10] (drawer-open 5 (R_cage + R_open);
    drawer-close 10 at success else 10·H(R_reach, R_place); the windows 10·H(R_reach, R_place), H the Hamacher
    product); for a module, the module's dense reward (both in [0, 1]; module version v3's reach: R_reach − 1, in
    [−1, 0]). ``"modular"``: the staged reach-then-pull
    reward of the whole task, in [0, 10]. Every formula is in docs/design/rewards.md.

    ## Starting State

    ``reset(seed=S)`` draws the task vector (the drawer or window position) uniformly from Meta-World's box for the
    task with the env's own generator, seeded by S, and places the hand at Meta-World's ``hand_init_pos``; a module
    starts where the previous stage ends. ``set_task_vector`` fixes the vector for the following resets.

    ## Episode End

    Truncation after ``max_episode_steps`` env steps (500, Meta-World's ``max_path_length``); with
    ``terminate_on_success`` the episode terminates at the first success, as module version v3's reach module always
    does. ``info["success"]`` is Meta-World's
    success test (1.0 or 0.0).

    ## Arguments

    ``gymnasium.make("RapierWorld/<task>-v3", **kwargs)``:

    | argument | default | meaning |
    |---|---|---|
    | ``module`` | None | None for the whole task, ``"reach"`` or ``"pull-lever"`` |
    | ``reward_mode`` | ``"metaworld"`` | ``"metaworld"`` or ``"modular"`` (above) |
    | ``terminate_on_success`` | False | terminate at the first success |
    | ``render_mode`` | None | None or ``"rgb_array"`` |
    | ``width``, ``height`` | 480 | render size in pixels |
    | ``goal_observable`` | True | put the goal in obs[36:39] (Meta-World's MT1 does) |
    | ``fingers`` | ``DEFAULT_FINGERS`` (``"compliant"``) | the finger model, one of ``FINGER_MODELS`` (physics.md) |
    | ``module_version`` | ``DEFAULT_MODULE_VERSION`` (``"v3"``) | the modules' definition, one of ``MODULE_VERSIONS`` |
    | ``max_episode_steps`` | 500 | the episode length: truncation after this many env steps |

    ``max_episode_steps`` is the one setting of the episode length, for ``gymnasium.make`` (Gymnasium's TimeLimit
    truncates; the Rust env keeps no limit of its own) and ``gymnasium.make_vec`` (the Rust sub-envs truncate)
    alike. ``horizon`` belongs to direct construction, ``RapierWorldEnv(horizon=N)`` (default 500; a step past it
    raises ``EpisodeOver``); ``gymnasium.make`` refuses it with ``InvalidArgument``.

    ## Version History

    * v3: the default module version is ``"v3"``: as v2, and the reach module is a
      shortest-path problem, reward R_reach − 1 in [−1, 0] a step and the episode terminated at the first reach
      success (docs/design/rewards.md, "Module versions"); the whole tasks as v1. ``module_version="v2"`` gives v2's
      module envs bit for bit.
    * v2: the default module version is ``"v2"``: window-close's reach point 4 cm lower (at
      window-open's height above the hand's floor) and the reach module's gripper held in the task's state (a₄
      ignored), docs/design/rewards.md, "Module versions"; the whole tasks as v1. ``module_version="v1"`` gives v1's
      module envs bit for bit.
    * v1: the default finger model is ``"compliant"`` (contact-driven fingers on a gripper base
      that yields: the fidelity study's two fixes, docs/design/physics.md); everything else as v0.
    * v0: the four Meta-World v3 tasks and their reach and pull-lever modules on rapier, by default on the kinematic
      finger model (``fingers="kinematic"``). In every version the reach module succeeds within a 5 cm ball around
      its reach point and pull-lever starts anywhere clear in that ball.
      Direct construction (``RapierWorldEnv(...)``, ``RapierWorldVectorEnv(...)``) and ``RapierWorld/MT1`` follow the
      default model, ``DEFAULT_FINGERS``; ``fingers="kinematic"`` gives v0's dynamics bit for bit (the golden
      trajectories pin every model).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": RENDER_FPS}

    def __init__(
        self,
        task: str = "drawer-open",
        module: str | None = None,
        reward_mode: str = "metaworld",
        terminate_on_success: bool = False,
        render_mode: str | None = None,
        horizon: int | None = MAX_EPISODE_STEPS,
        width: int = DEFAULT_RENDER_SIZE,
        height: int = DEFAULT_RENDER_SIZE,
        goal_observable: bool = True,
        fingers: str = _native.DEFAULT_FINGERS,
        module_version: str = _native.DEFAULT_MODULE_VERSION,
    ) -> None:
        _check_render(render_mode, width, height)
        if horizon is not None and (not isinstance(horizon, (int, np.integer)) or not 1 <= horizon < UNBOUNDED):
            raise InvalidArgument(f"horizon must be a positive integer (or None), got {horizon!r}")
        # the registered ids pass horizon=None (check_no_horizon refuses another): under gymnasium.make the episode
        # length is max_episode_steps alone (Gymnasium's TimeLimit truncates), the Rust env keeps no limit of its own
        self._env = _native.Env(_native.EnvConfig(
            str(task), module=None if module is None else str(module), reward_mode=str(reward_mode),
            terminate_on_success=bool(terminate_on_success), horizon=UNBOUNDED if horizon is None else int(horizon),
            goal_observable=bool(goal_observable), fingers=str(fingers), module_version=str(module_version)))
        self.task = self._env.task
        self.module = self._env.module
        self.fingers = self._env.fingers
        self.module_version = self._env.module_version
        self.reward_mode = reward_mode
        self.render_mode = render_mode
        self.width, self.height = int(width), int(height)
        low, high = self._env.observation_bounds()
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(4,), dtype=np.float32)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Starts an episode. ``seed`` fixes the task vector sampled for it (and reseeds
        ``np_random``); without it the env's generator continues."""
        _check_options(options)
        _check_seed(seed)
        super().reset(seed=seed)
        return self._env.reset(seed), {}

    def step(self, action):
        return self._env.step(action)

    def render(self):
        """An RGB image (height × width × 3, uint8) with render_mode="rgb_array"; None otherwise."""
        if self.render_mode is None:
            gym.logger.warn("render() called with render_mode=None; pass render_mode='rgb_array' to make().")
            return None
        return self._env.render(self.width, self.height)

    # Read-only views of the Rust state, for analysis and tests.
    @property
    def task_vector(self) -> tuple[float, float, float] | None:
        """The current episode's task vector (the drawer or window position)."""
        v = self._env.task_vector
        return None if v is None else tuple(v)

    @property
    def target(self) -> tuple[float, float, float] | None:
        v = self._env.target
        return None if v is None else tuple(v)

    @property
    def elapsed_steps(self) -> int:
        return self._env.elapsed_steps

    def set_task_vector(self, vector) -> None:
        """Fixes the task vector of later resets (None: sample one per reset)."""
        self._env.set_task_vector(None if vector is None else tuple(float(x) for x in vector))


class RapierWorldMT1Env(RapierWorldEnv):
    """Drop-in for ``gymnasium.make("Meta-World/MT1", env_name=..., seed=S)``.

    ## Description

    One task of Meta-World's MT1 benchmark: the task of ``env_name`` with 50 fixed task vectors, one of which each
    reset loads. Action space, observation space (goal observable), rewards and episode end are
    :class:`RapierWorldEnv`'s.

    ## Starting State

    At construction the env builds the same 50 task vectors as Meta-World for the same ``seed`` (MT19937,
    docs/reference/metaworld.md, MT1; bit-identical). Each ``reset`` draws one task uniformly with replacement from
    ``np_random`` (PCG64 seeded with ``seed``), as Meta-World's RandomTaskSelectWrapper does, so ``seed=0`` gives
    Meta-World's task sequence 42, 31, 25, ... Unlike Meta-World, ``reset(seed=X)`` is honoured: it reseeds the task
    choice with X. ``reset(options={"task_index": k})`` loads task k instead of drawing one; ``info["task_index"]``
    says which task the episode runs. With ``seed=None`` both the task vectors and the choice are nondeterministic,
    as in Meta-World.

    ## Arguments

    | argument | default | meaning |
    |---|---|---|
    | ``env_name`` | (required, as in ``Meta-World/MT1``) | the task, Meta-World's name (the ``-v3`` suffix is optional) |
    | ``seed`` | None | the task vectors' and the task choice's seed, an integer in [0, 2³²) |
    | others | | :class:`RapierWorldEnv`'s (``module``, ``reward_mode``, ``render_mode``, ...) |

    ## Version History

    * v3: the default module version is ``"v3"``: as v2, and the reach module is a
      shortest-path problem, reward R_reach − 1 in [−1, 0] a step and the episode terminated at the first reach
      success (docs/design/rewards.md, "Module versions"); the whole tasks as v1. ``module_version="v2"`` gives v2's
      module envs bit for bit.
    * v0 (``RapierWorld/MT1``): Meta-World v3's MT1 for the four tasks.
    """

    NUM_TASKS = _native.MT1_TASKS

    def __init__(self, env_name: str, seed: int | None = None, **kwargs: Any) -> None:
        if "task" in kwargs:
            raise InvalidArgument("MT1 takes env_name (e.g. 'drawer-open-v3'), not task")
        if seed is not None and (not isinstance(seed, (int, np.integer)) or not 0 <= seed < 2**32):
            raise InvalidArgument(f"MT1 seed must be an integer in [0, 2**32) or None, got {seed!r}")
        super().__init__(task=env_name, **kwargs)
        self.env_name = env_name
        task_seed = int(seed) if seed is not None else int(np.random.SeedSequence().generate_state(1)[0])
        self.tasks = _native.mt1_task_vectors_for(self.task, task_seed)
        self._np_random, self._np_random_seed = seeding.np_random(None if seed is None else int(seed))
        if seed is not None:
            self.action_space.seed(int(seed))
            self.observation_space.seed(int(seed))
        self.task_index: int | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        options = _check_options(options, allowed=("task_index",))
        _check_seed(seed)
        gym.Env.reset(self, seed=seed)
        if "task_index" in options:
            k = options["task_index"]
            if not isinstance(k, (int, np.integer)) or not 0 <= k < self.NUM_TASKS:
                raise InvalidArgument(f"task_index must be an integer in 0..{self.NUM_TASKS - 1}, got {k!r}")
            index = int(k)
        else:
            index = int(self.np_random.choice(self.NUM_TASKS))
        self.task_index = index
        self._env.set_task_vector(tuple(float(x) for x in self.tasks[index]))
        return self._env.reset(seed), {"task_index": index}
