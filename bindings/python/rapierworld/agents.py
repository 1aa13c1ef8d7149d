"""The Rust agents (SAC, HASAC) from Python. Training runs in Rust with the GIL released.

    from rapierworld import agents
    summary = agents.train(agent="hasac", task="drawer-open", steps=20_000, seed=0, out="runs/hasac-0")
    policy = agents.load_policy("runs/hasac-0/hasac/drawer-open/task_actor.safetensors")
    action = policy.act(obs)                       # deterministic tanh(mu)
    print(policy.evaluate("drawer-open", episodes=10)["success_rate"])

Outputs of a run (in ``out``): metrics.csv (one row per evaluation: step, wall_s, episodes, train_return,
eval_return, eval_success_rate, eval_first_success, agent, task, phase, policy), summary.json (the
returned dict: curve and transfer metrics, final evaluation, phases), config.json and checkpoints. See
docs/reference/agents.md and docs/design/hasac.md.
"""

from __future__ import annotations

import json
import os
from typing import Any

import numpy as np

from . import _native
from .errors import InvalidArgument

AGENTS = ("sac", "hasac")
# The defaults of a run (evaluation interval and episodes, checkpoint interval, success threshold): the agents crate's
_DEFAULTS = _native.TRAIN_DEFAULTS


def sac_config(preset: str = "sb3", **overrides: Any) -> dict:
    """SAC hyperparameters of a preset ("sb3": stable-baselines3's defaults; "paper": HASAC Table 1),
    with overrides (e.g. ``net_arch=[400, 300]``: the hidden-layer widths of actor and critics, as
    stable-baselines3's ``net_arch``). Unknown keys raise InvalidArgument."""
    cfg = json.loads(_native.sac_config_json(preset))
    unknown = sorted(set(overrides) - set(cfg))
    if unknown:
        raise InvalidArgument(f"unknown SAC option(s) {unknown}; known: {sorted(cfg)}")
    cfg.update(overrides)
    return cfg


def hasac_config(**overrides: Any) -> dict:
    """HASAC's curriculum configuration (task order, module fractions, elite buffer, transfer options, hyper-actors
    on/off) with overrides; ``transfer`` and ``elite`` may be partial dicts (merged into the defaults)."""
    cfg = json.loads(_native.hasac_config_json())
    unknown = sorted(set(overrides) - set(cfg))
    if unknown:
        raise InvalidArgument(f"unknown HASAC option(s) {unknown}; known: {sorted(cfg)}")
    for key in ("transfer", "elite"):
        if isinstance(overrides.get(key), dict):
            sub = dict(overrides.pop(key))
            bad = sorted(set(sub) - set(cfg[key]))
            if bad:
                raise InvalidArgument(f"unknown HASAC {key} option(s) {bad}; known: {sorted(cfg[key])}")
            cfg[key].update(sub)
    cfg.update(overrides)
    return cfg


def train(agent: str, task: str, steps: int, seed: int, out: str | os.PathLike, *, module: str | None = None,
          preset: str | None = None, sac: dict | None = None, hasac: dict | None = None, elite: dict | None = None,
          eval_every: int = _DEFAULTS["eval_every"], eval_episodes: int = _DEFAULTS["eval_episodes"],
          checkpoint_every: int = _DEFAULTS["checkpoint_every"], resume: bool = False, overwrite: bool = False,
          progress: bool = True, success_threshold: float = _DEFAULTS["success_threshold"],
          net_arch: list[int] | None = None) -> dict:
    """Trains a Rust agent and returns its summary (summary.json) as a dict.

    ``agent``: "sac" or "hasac". ``task``: a task name (HASAC also "all": the paper's task sequence).
    ``steps``: env-step budget (HASAC: per task, module steps included). ``sac``: a full or partial SAC
    config dict (see :func:`sac_config`); ``preset`` picks its base. ``hasac``: curriculum overrides (see
    :func:`hasac_config`). ``elite``: SAC only, replay with HASAC's elite buffer (``hasac_config()["elite"]``).
    ``net_arch``: hidden-layer widths of actor and critics (e.g. ``[400, 300]``), shorthand for ``sac["net_arch"]``.
    ``out`` that already holds a run is refused (``InvalidArgument``, nothing changed) unless ``resume`` continues it
    or ``overwrite`` replaces it.
    """
    return json.loads(_native.train_json(json.dumps(_spec(**locals()))))  # every argument, by name


def check(agent: str, task: str, steps: int, seed: int, out: str | os.PathLike, *, module: str | None = None,
          preset: str | None = None, sac: dict | None = None, hasac: dict | None = None, elite: dict | None = None,
          eval_every: int = _DEFAULTS["eval_every"], eval_episodes: int = _DEFAULTS["eval_episodes"],
          checkpoint_every: int = _DEFAULTS["checkpoint_every"], resume: bool = False, overwrite: bool = False,
          progress: bool = True, success_threshold: float = _DEFAULTS["success_threshold"],
          net_arch: list[int] | None = None) -> None:
    """Checks what :func:`train` with these arguments would refuse before its first step (names, configs, budgets
    on the evaluation grid, with the nearest valid budgets named), without training: raises the same
    ``InvalidArgument``. A study checks every run with it before it starts any."""
    _native.check_train_json(json.dumps(_spec(**locals())))  # every argument, by name


def _spec(agent: str, task: str, steps: int, seed: int, out: str | os.PathLike, *, module: str | None = None,
          preset: str | None = None, sac: dict | None = None, hasac: dict | None = None, elite: dict | None = None,
          eval_every: int = _DEFAULTS["eval_every"], eval_episodes: int = _DEFAULTS["eval_episodes"],
          checkpoint_every: int = _DEFAULTS["checkpoint_every"], resume: bool = False, overwrite: bool = False,
          progress: bool = True, success_threshold: float = _DEFAULTS["success_threshold"],
          net_arch: list[int] | None = None) -> dict:
    """The TrainSpec (agents/src/spec.rs) of :func:`train`'s arguments, as a dict; bad arguments raise."""

    if agent not in AGENTS:
        raise InvalidArgument(f"unknown agent {agent!r}: expected one of {AGENTS}")
    for name, v in (("steps", steps), ("seed", seed), ("eval_every", eval_every), ("eval_episodes", eval_episodes),
                    ("checkpoint_every", checkpoint_every)):
        if not isinstance(v, (int, np.integer)) or v < (0 if name == "seed" else 1):
            raise InvalidArgument(f"{name} must be a {'non-negative' if name == 'seed' else 'positive'} integer, got {v!r}")
    sac_cfg = sac_config(preset or "sb3", **(sac or {}))
    if net_arch is not None:
        if isinstance(net_arch, (str, bytes)) or not all(isinstance(w, (int, np.integer)) for w in net_arch):
            raise InvalidArgument(f"net_arch must be a list of layer widths such as [400, 300], got {net_arch!r}")
        sac_cfg["net_arch"] = [int(w) for w in net_arch]
    hasac_cfg = None
    if hasac is not None or agent == "hasac":
        hasac_cfg = hasac_config(**(hasac or {}))
        hasac_cfg["sac"] = sac_cfg
    spec = {
        "agent": agent, "task": task, "module": module, "steps": int(steps), "seed": int(seed),
        "out": os.fspath(out), "preset": preset, "eval_every": int(eval_every), "eval_episodes": int(eval_episodes),
        "checkpoint_every": int(checkpoint_every), "resume": bool(resume), "overwrite": bool(overwrite),
        "progress": bool(progress),
        "sac": sac_cfg, "hasac": hasac_cfg, "elite": elite, "success_threshold": float(success_threshold),
    }
    return spec


class Policy:
    """A trained actor loaded from any checkpoint written by training (agent, task actor, hyper-actor)."""

    def __init__(self, path: str | os.PathLike, seed: int = 0) -> None:
        self._p = _native.Policy(os.fspath(path), int(seed))
        self.header: dict = json.loads(self._p.header_json)

    def act(self, obs, deterministic: bool = True) -> np.ndarray:
        """The action (4 float32) for one observation (39 floats)."""
        return self._p.act(obs, deterministic)

    def evaluate(self, task: str | None = None, module: str | None = None, episodes: int = 10) -> dict:
        """Deterministic episodes from the evaluation seeds; returns success_rate, mean_return, ..."""
        return json.loads(self._p.evaluate_json(task or self.header["task"], module, int(episodes)))

    def __repr__(self) -> str:
        h = self.header
        return f"Policy({h['algorithm']} {h['role']} {h['task']}, net_arch {h['config']['net_arch']})"


def load_policy(path: str | os.PathLike, seed: int = 0) -> Policy:
    return Policy(path, seed)
