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
    stable-baselines3's ``net_arch``; ``precision="bf16"``: the training passes' products with bf16 operands on AMX,
    docs/reference/agents.md). Unknown keys raise InvalidArgument."""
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
          net_arch: list[int] | None = None, label: str | None = None,
          fingers: str = _native.DEFAULT_FINGERS, module_version: str = _native.DEFAULT_MODULE_VERSION) -> dict:
    """Trains a Rust agent and returns its summary (summary.json) as a dict.

    ``agent``: "sac" or "hasac". ``task``: a task name (HASAC also "all": the paper's task sequence).
    ``steps``: env-step budget (HASAC: per task, module steps included). ``sac``: a full or partial SAC
    config dict (see :func:`sac_config`); ``preset`` picks its base. ``hasac``: curriculum overrides (see
    :func:`hasac_config`). ``elite``: SAC only, replay with HASAC's elite buffer (``hasac_config()["elite"]``).
    ``net_arch``: hidden-layer widths of actor and critics (e.g. ``[400, 300]``), shorthand for ``sac["net_arch"]``.
    ``label``: metrics.csv's ``agent`` column, where it is not the algorithm's name (a comparison's arm).
    ``fingers``: the envs' finger model, one of ``FINGER_MODELS`` (docs/design/physics.md): ``DEFAULT_FINGERS``
    (``"compliant"``) unless named; ``"kinematic"`` is the model of every run before 2026-12-24.
    ``module_version``: the modules' definition, one of ``MODULE_VERSIONS`` (docs/design/rewards.md, "Module
    versions"): ``DEFAULT_MODULE_VERSION`` (``"v3"``) unless named; ``"v1"`` is every run's before 2026-12-24. Only
    module envs differ (``module``, HASAC's module phases).
    ``out`` that already holds a run is refused (``InvalidArgument``, nothing changed) unless ``resume`` continues it
    or ``overwrite`` replaces it.
    """
    return json.loads(_native.train_json(json.dumps(_spec(**locals()))))  # every argument, by name


def check(agent: str, task: str, steps: int, seed: int, out: str | os.PathLike, *, module: str | None = None,
          preset: str | None = None, sac: dict | None = None, hasac: dict | None = None, elite: dict | None = None,
          eval_every: int = _DEFAULTS["eval_every"], eval_episodes: int = _DEFAULTS["eval_episodes"],
          checkpoint_every: int = _DEFAULTS["checkpoint_every"], resume: bool = False, overwrite: bool = False,
          progress: bool = True, success_threshold: float = _DEFAULTS["success_threshold"],
          net_arch: list[int] | None = None, label: str | None = None,
          fingers: str = _native.DEFAULT_FINGERS, module_version: str = _native.DEFAULT_MODULE_VERSION) -> None:
    """Checks what :func:`train` with these arguments would refuse before its first step (names, configs, budgets
    on the evaluation grid, with the nearest valid budgets named), without training: raises the same
    ``InvalidArgument``. A study checks every run with it before it starts any."""
    _native.check_train_json(json.dumps(_spec(**locals())))  # every argument, by name


def _spec(agent: str, task: str, steps: int, seed: int, out: str | os.PathLike, *, module: str | None = None,
          preset: str | None = None, sac: dict | None = None, hasac: dict | None = None, elite: dict | None = None,
          eval_every: int = _DEFAULTS["eval_every"], eval_episodes: int = _DEFAULTS["eval_episodes"],
          checkpoint_every: int = _DEFAULTS["checkpoint_every"], resume: bool = False, overwrite: bool = False,
          progress: bool = True, success_threshold: float = _DEFAULTS["success_threshold"],
          net_arch: list[int] | None = None, label: str | None = None, fingers: str | None = None,
          module_version: str | None = None) -> dict:
    """The TrainSpec (agents/src/spec.rs) of :func:`train`'s arguments, as a dict; bad arguments raise. ``fingers``
    None leaves the spec without a finger model: an external env's (``SAC``) that is not one of RapierWorld's;
    ``module_version`` None leaves it at v1 (the files' reading of no version), which only module envs see."""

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
    if label is not None:
        spec["label"] = str(label)
    if fingers is not None:
        spec["fingers"] = str(fingers)
    if module_version is not None:
        spec["module_version"] = str(module_version)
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


class SAC:
    """Rust SAC on any Gymnasium env with Box spaces, in stable-baselines3's shape::

        from rapierworld.agents import SAC
        model = SAC("Pendulum-v1", net_arch=[64, 64], learning_rate=1e-3, seed=0)
        model.learn(20_000, progress_bar=True)
        action, _ = model.predict(obs, deterministic=True)
        model.save("pendulum.safetensors")
        model = SAC.load("pendulum.safetensors")

    ``env``: a Gymnasium env id (made twice: one env to train on, one to evaluate on) or an env (evaluated on
    ``eval_env``, or on a second env made from its ``spec``). ``name``: metrics.csv's ``task`` (default: the env's
    id), ``label`` its ``agent`` (default ``sac``); ``overwrite`` replaces a run that ``out`` holds (else ``learn``
    continues it). The hyperparameters are stable-baselines3's, with its
    defaults; ``ent_coef`` is ``"auto"``, ``"auto_<init>"`` or a fixed number, ``target_entropy`` ``"auto"`` (−|A|) or
    a number; ``net_arch`` (or ``policy_kwargs={"net_arch": ...}``) the hidden widths of actor and critics;
    ``precision`` ``"fp32"`` or ``"bf16"`` (opt-in, AMX; docs/reference/agents.md); ``ent_coef_min`` a floor under the
    learned α and ``ent_coef_hold`` the gradient steps during which a learned α stays at its initial value (neither
    in stable-baselines3; None).

    Training runs in Rust with the GIL released except while the Python env steps. It writes what
    ``rapierworld train`` writes into ``out`` (a new temporary directory when None): metrics.csv with an evaluation
    every ``eval_freq`` env steps (``n_eval_episodes`` deterministic episodes from the evaluation seeds), summary.json,
    config.json, checkpoint.safetensors every ``checkpoint_every`` steps and policy.safetensors. Actions are rescaled
    to the env's bounds, truncated episodes are bootstrapped and terminated ones not, as stable-baselines3 does
    (``rapierworld.external_env``). A second ``learn`` continues from the last checkpoint (weights, optimisers, α
    and step count; the replay buffer starts empty, it is not saved). An exception the env raises reaches the caller
    as it was raised; the last checkpoint stays intact and ``learn`` continues from it.
    """

    def __init__(self, env: Any, *, net_arch: list[int] | None = None, learning_rate: float = 3e-4,
                 buffer_size: int = 1_000_000, learning_starts: int = 100, batch_size: int = 256, tau: float = 0.005,
                 gamma: float = 0.99, train_freq: int = 1, gradient_steps: int = 1, ent_coef: str | float = "auto",
                 target_update_interval: int = 1, target_entropy: str | float = "auto", seed: int = 0,
                 eval_env: Any = None, eval_freq: int = _DEFAULTS["eval_every"],
                 n_eval_episodes: int = _DEFAULTS["eval_episodes"],
                 checkpoint_every: int = _DEFAULTS["checkpoint_every"], out: str | os.PathLike | None = None,
                 policy_kwargs: dict | None = None, name: str | None = None, label: str | None = None,
                 overwrite: bool = False, precision: str = "fp32", ent_coef_min: float | None = None,
                 ent_coef_hold: int | None = None) -> None:
        from .external_env import BoxEnvAdapter

        kwargs = dict(policy_kwargs or {})
        unknown = sorted(set(kwargs) - {"net_arch"})
        if unknown:
            raise InvalidArgument(f"policy_kwargs {unknown} are not supported: only net_arch")
        if net_arch is None:
            net_arch = kwargs.get("net_arch", sac_config()["net_arch"])
        auto, init = _ent_coef(ent_coef)
        if not (target_entropy == "auto" or isinstance(target_entropy, (int, float))):
            raise InvalidArgument(f"target_entropy must be 'auto' or a number, got {target_entropy!r}")
        self.sac = sac_config(
            learning_rate=float(learning_rate), buffer_size=int(buffer_size), learning_starts=int(learning_starts),
            batch_size=int(batch_size), tau=float(tau), gamma=float(gamma), train_freq=int(train_freq),
            gradient_steps=int(gradient_steps), ent_coef_init=init, auto_entropy=auto,
            target_update_interval=int(target_update_interval),
            target_entropy=None if target_entropy == "auto" else float(target_entropy), precision=precision,
            ent_coef_min=None if ent_coef_min is None else float(ent_coef_min),
            ent_coef_hold=None if ent_coef_hold is None else int(ent_coef_hold))
        train_env, eval_env = _envs(env, eval_env)
        self.env, self.eval_env = BoxEnvAdapter(train_env, name), BoxEnvAdapter(eval_env, name)
        self.label, self._overwrite = label, bool(overwrite)
        if (self.eval_env.obs_dim, self.eval_env.act_dim) != (self.env.obs_dim, self.env.act_dim):
            raise InvalidArgument("eval_env's spaces differ from env's")
        if self.eval_env.fingers != self.env.fingers:
            raise InvalidArgument(f"eval_env runs RapierWorld's {self.eval_env.fingers} finger model, env the "
                                  f"{self.env.fingers} one: evaluate on the physics the agent trains on")
        if self.env.module and self.eval_env.module and self.env.module[0] == self.eval_env.module[0] \
                and self.env.module[1] != self.eval_env.module[1]:
            raise InvalidArgument(f"eval_env runs module version {self.eval_env.module[1]} of the {self.env.module[0]} "
                                  f"module, env version {self.env.module[1]}: evaluate on the module the agent trains on")
        self.seed, self.eval_freq, self.n_eval_episodes = seed, eval_freq, n_eval_episodes
        self.checkpoint_every = checkpoint_every
        self.net_arch = net_arch
        if out is None:
            import tempfile

            out = tempfile.mkdtemp(prefix="rapierworld-sac-")
        self.out = os.fspath(out)
        self.num_timesteps = 0
        self._policy: Policy | None = None
        self._loaded_from: str | None = None  # the file SAC.load read when no env was given (save copies it)
        _spec(**self._spec_args(1, resume=False))  # checks every argument now, not at learn()

    def _spec_args(self, steps: int, resume: bool, progress: bool = False) -> dict:
        return dict(agent="sac", task=self.env.name, steps=steps, seed=self.seed, out=self.out, sac=self.sac,
                    net_arch=self.net_arch, eval_every=self.eval_freq, eval_episodes=self.n_eval_episodes,
                    checkpoint_every=self.checkpoint_every, resume=resume and not self._overwrite,
                    overwrite=self._overwrite, progress=progress, label=self.label, fingers=self.env.fingers)

    def learn(self, total_timesteps: int, progress_bar: bool = False) -> SAC:
        """Trains ``total_timesteps`` env steps more (rate and ETA on stderr with ``progress_bar``); returns self."""
        if self.env is None:
            raise InvalidArgument("this model was loaded without an env: SAC.load(path, env=...) to train it on")
        if not isinstance(total_timesteps, (int, np.integer)) or total_timesteps < 1:
            raise InvalidArgument(f"total_timesteps must be a positive integer, got {total_timesteps!r}")
        resume = os.path.exists(os.path.join(self.out, "checkpoint.safetensors"))
        spec = _spec(**self._spec_args(self.num_timesteps + int(total_timesteps), resume, progress_bar))
        self.summary = json.loads(_native.train_external_json(json.dumps(spec), self.env, self.eval_env))
        self.num_timesteps, self._overwrite = self.summary["env_steps"], False  # a next learn() continues this run
        self._policy = Policy(os.path.join(self.out, "policy.safetensors"), self.seed)
        return self

    def predict(self, observation, deterministic: bool = True) -> tuple[np.ndarray, None]:
        """The action for one observation, or for a batch (first axis), in the env's bounds; (action, None) as
        stable-baselines3 returns it."""
        if self._policy is None:
            raise InvalidArgument("predict() before learn(): train the model or SAC.load() one")
        obs = np.asarray(observation, dtype=np.float32)
        dim = self._policy.header.get("dims", {"obs": _native.OBS_DIM})["obs"]
        if obs.size == dim:
            return self._scale(self._policy.act(obs.reshape(dim), deterministic)), None
        if obs.ndim >= 2 and obs[0].size == dim:
            acts = [self._policy.act(o.reshape(dim), deterministic) for o in obs]
            return np.stack([self._scale(a) for a in acts]), None
        raise InvalidArgument(f"observation of shape {obs.shape}: the policy takes {dim} numbers (or a batch of them)")

    def _scale(self, a: np.ndarray) -> np.ndarray:
        from .external_env import scale_to_bounds

        bounds = self._policy.header.get("action_bounds")
        return scale_to_bounds(a, bounds["low"], bounds["high"]).astype(np.float32) if bounds else a

    def save(self, path: str | os.PathLike) -> None:
        """Writes the whole agent (networks, optimisers, α, the env's action bounds) to ``path``, one safetensors
        file; ``SAC.load`` reads it."""
        import shutil

        src = self._loaded_from or os.path.join(self.out, "checkpoint.safetensors")
        if not os.path.exists(src):
            raise InvalidArgument("save() before learn(): nothing trained to save")
        shutil.copyfile(src, os.fspath(path))

    @classmethod
    def load(cls, path: str | os.PathLike, env: Any = None, **kwargs: Any) -> SAC:
        """A model from a file ``save`` wrote: it predicts at once; with ``env`` it also learns on, from the file's
        weights and optimiser state (into ``out``, a new temporary directory when None)."""
        policy = Policy(path)
        h = policy.header
        if h.get("kind") != "sac":
            raise InvalidArgument(f"{os.fspath(path)} holds a {h.get('kind')} file, not a whole agent saved by SAC.save")
        if env is None:
            if kwargs:
                raise InvalidArgument(f"SAC.load without env takes no training arguments, got {sorted(kwargs)}")
            model = cls.__new__(cls)  # predicts only: no env to build the training side from
            model.env = model.eval_env = model.out = None
            model.seed, model._loaded_from = int(h["seed"]), os.fspath(path)
        else:
            model = cls(env, **sac_kwargs(h["config"]), **{"seed": int(h["seed"]), **kwargs})
            _continue_from(path, h, model)
        model._policy, model.num_timesteps = policy, int(h["num_timesteps"])
        return model


def sac_kwargs(config: dict) -> dict:
    """:class:`SAC`'s keyword arguments for a SAC config dict (:func:`sac_config`'s, or a checkpoint header's)."""
    cfg = dict(config)
    init, auto, te = cfg.pop("ent_coef_init"), cfg.pop("auto_entropy"), cfg.pop("target_entropy")
    cfg.pop("parallel_critics", None)
    return dict(cfg, ent_coef=f"auto_{init}" if auto else init, target_entropy="auto" if te is None else te)


def _ent_coef(ent_coef: str | float) -> tuple[bool, float]:
    """stable-baselines3's ``ent_coef``: "auto" (learned, from 1.0), "auto_<init>" or a fixed number."""
    if isinstance(ent_coef, str) and (ent_coef == "auto" or ent_coef.startswith("auto_")):
        try:
            return True, 1.0 if ent_coef == "auto" else float(ent_coef[5:])
        except ValueError:
            pass
    elif isinstance(ent_coef, (int, float)) and not isinstance(ent_coef, bool):
        return False, float(ent_coef)
    raise InvalidArgument(f"ent_coef must be 'auto', 'auto_<init>' or a number, got {ent_coef!r}")


def _envs(env: Any, eval_env: Any) -> tuple[Any, Any]:
    """The env to train on and the one to evaluate on (never the same object: evaluation would cut training episodes)."""
    import gymnasium

    if isinstance(env, str):
        return gymnasium.make(env), eval_env if eval_env is not None else gymnasium.make(env)
    if eval_env is None:
        spec = getattr(env, "spec", None)
        if spec is None:
            raise InvalidArgument("this env has no spec to make an evaluation env from: pass eval_env=")
        eval_env = gymnasium.make(spec)
    if eval_env is env:
        raise InvalidArgument("eval_env must be another env than env (evaluation episodes would cut training ones)")
    return env, eval_env


def _continue_from(path: str | os.PathLike, header: dict, model: SAC) -> None:
    """Sets up ``model.out`` so that its next ``learn`` resumes from the agent file ``path``: the file as the run's
    checkpoint, and a metrics.csv with no rows (the loaded run's rows stay with it)."""
    import shutil

    if header["task"] != model.env.name:
        raise InvalidArgument(f"{os.fspath(path)} was trained on {header['task']}, not on {model.env.name}")
    os.makedirs(model.out, exist_ok=True)
    shutil.copyfile(os.fspath(path), os.path.join(model.out, "checkpoint.safetensors"))
    with open(os.path.join(model.out, "metrics.csv"), "w") as f:
        f.write(_native.CSV_HEADER + "\n")
