"""Any Gymnasium env with Box spaces as the Rust agents see it (``rapierworld.agents.SAC`` trains on it).

The Rust side (bindings/src/external.rs) implements its ``Env`` over a :class:`BoxEnvAdapter`: it takes the GIL only
for the adapter's ``reset`` and ``step`` and releases it while the networks learn. The adapter does what
stable-baselines3 does around an env:

- observations are flattened to float32 vectors (stable-baselines3's ``FlattenExtractor``);
- the agent acts in [-1, 1] per component, and the action is rescaled to the env's bounds,
  ``low + (a + 1) / 2 * (high - low)`` (``BasePolicy.unscale_action``); so the replay holds [-1, 1] actions, as
  stable-baselines3's does;
- ``terminated`` and ``truncated`` pass through unchanged: the learner bootstraps from a truncated transition's next
  observation and not from a terminated one (stable-baselines3's ``handle_timeout_termination``);
- success is the info's ``success`` (Meta-World) or ``is_success`` (Gymnasium-Robotics, stable-baselines3's
  convention), 0 where the env reports neither.

What it refuses, with the reason in words: an env without Box observation and action spaces (Discrete, Dict, ...),
action bounds that are not finite, and on every step an observation of the wrong size or with NaN or infinity, or a
reward that is not a finite number.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import InvalidArgument

#: The info keys read as success, first present wins.
SUCCESS_KEYS = ("success", "is_success")


def env_name(env: Any) -> str:
    """The name a run writes in metrics.csv's ``task`` column: the env's Gymnasium id (with Meta-World's task for
    ``Meta-World/MT1``), or its class name."""
    spec = getattr(env, "spec", None)
    if spec is not None and getattr(spec, "id", None):
        task = (getattr(spec, "kwargs", None) or {}).get("env_name")
        return f"{spec.id}:{task}" if task else spec.id
    return type(getattr(env, "unwrapped", env)).__name__


def rapierworld_fingers(env: Any) -> str | None:
    """The finger model of one of RapierWorld's own Gymnasium envs (under any wrappers), None for any other env: a
    run records it in its checkpoints, so that ``Policy.evaluate`` and a resume meet the physics it trained on."""
    from .envs import RapierWorldEnv, RapierWorldMT1Env

    inner = getattr(env, "unwrapped", env)
    return inner.fingers if isinstance(inner, (RapierWorldEnv, RapierWorldMT1Env)) else None


def rapierworld_module(env: Any) -> tuple[str, str] | None:
    """(module, module version) of one of RapierWorld's own module envs (under any wrappers), None for a whole task or
    any other env: an agent trained on one is evaluated on the same module definition."""
    from .envs import RapierWorldEnv

    inner = getattr(env, "unwrapped", env)
    if isinstance(inner, RapierWorldEnv) and inner.module is not None:
        return inner.module, inner.module_version
    return None


def scale_to_bounds(action, low, high) -> np.ndarray:
    """An action in [-1, 1] per component rescaled to the bounds [low, high] (stable-baselines3's ``unscale_action``):
    ``low + (a + 1) / 2 * (high - low)``."""
    a = np.clip(np.asarray(action, dtype=np.float64), -1.0, 1.0)
    return np.asarray(low, dtype=np.float64) + 0.5 * (a + 1.0) * (np.asarray(high, dtype=np.float64) - low)


def _box(space: Any, what: str):
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        return space
    kind = type(space).__name__
    if what == "action":
        # SAC's policy is a squashed Gaussian over a continuous action: no wrapper turns a discrete action into one
        raise InvalidArgument(
            f"the env's action space is {kind}: SAC (the Rust one, as stable-baselines3's) acts in a continuous Box "
            "action space only; for discrete actions use an algorithm made for them (e.g. stable-baselines3's DQN or "
            "PPO)"
        )
    raise InvalidArgument(
        f"the env's observation space is {kind}: the Rust agents need a Box observation space; flatten it into one "
        "first (gymnasium.wrappers.FlattenObservation)"
    )


class BoxEnvAdapter:
    """A Gymnasium env with Box spaces, flattened and rescaled for the Rust agents (see the module's docs)."""

    def __init__(self, env: Any, name: str | None = None) -> None:
        obs_space = _box(getattr(env, "observation_space", None), "observation")
        act_space = _box(getattr(env, "action_space", None), "action")
        if len(act_space.shape) != 1:
            raise InvalidArgument(f"the env's action space must be one-dimensional, got shape {act_space.shape}")
        low, high = act_space.low.astype(np.float64), act_space.high.astype(np.float64)
        if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high)) and np.all(high > low)):
            raise InvalidArgument(
                f"the env's action bounds must be finite with high > low (SAC squashes its actions into them), got "
                f"low {act_space.low}, high {act_space.high}"
            )
        self.env = env
        self.name = name or env_name(env)
        self.fingers = rapierworld_fingers(env)
        self.module = rapierworld_module(env)
        self._obs_shape = tuple(obs_space.shape)
        self.obs_dim = int(np.prod(self._obs_shape, dtype=np.int64))
        self.act_dim = int(act_space.shape[0])
        if self.obs_dim == 0 or self.act_dim == 0:
            raise InvalidArgument(f"the env's spaces must not be empty: observation {self._obs_shape}, action "
                                  f"{act_space.shape}")
        self.obs_low = obs_space.low.astype(np.float32).ravel().tolist()
        self.obs_high = obs_space.high.astype(np.float32).ravel().tolist()
        self.action_low, self.action_high = low, high
        spec = getattr(env, "spec", None)
        self.horizon = int(spec.max_episode_steps) if spec is not None and spec.max_episode_steps else 2**32 - 1
        self.steps = 0  # env steps since construction, to say where a bad value came from

    def scale_action(self, action: np.ndarray) -> np.ndarray:
        """[-1, 1] per component to the env's bounds, in the action space's dtype."""
        return scale_to_bounds(action, self.action_low, self.action_high).astype(self.env.action_space.dtype, copy=False)

    def observation(self, obs: Any, where: str) -> np.ndarray:
        """``obs`` as a flat float32 vector, checked: the observation space's size, every value finite."""
        o = np.asarray(obs, dtype=np.float32)
        if o.size != self.obs_dim:
            raise InvalidArgument(
                f"the env returned an observation of shape {o.shape} from {where}; its observation space has shape "
                f"{self._obs_shape}"
            )
        o = o.reshape(self.obs_dim)
        if not np.all(np.isfinite(o)):
            bad = int(np.flatnonzero(~np.isfinite(o))[0])
            raise InvalidArgument(f"the env returned a non-finite observation from {where}: component {bad} is {o[bad]}")
        return o

    def reset(self, seed: int | None) -> np.ndarray:
        obs, _ = self.env.reset(seed=None if seed is None else int(seed))
        return self.observation(obs, "reset()")

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, float]:
        """One env step with ``action`` in [-1, 1]: (observation, reward, terminated, truncated, success)."""
        self.steps += 1
        obs, reward, terminated, truncated, info = self.env.step(self.scale_action(action))
        where = f"step() (env step {self.steps})"
        r = float(reward)
        if not np.isfinite(r):
            raise InvalidArgument(f"the env returned a non-finite reward ({r}) from {where}")
        success = next((float(info[k]) for k in SUCCESS_KEYS if k in info), 0.0)
        return self.observation(obs, where), r, bool(terminated), bool(truncated), success
