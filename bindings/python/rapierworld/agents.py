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

import inspect
import json
import os
from typing import Any

import numpy as np

from . import _native
from .errors import InvalidArgument

AGENTS = ("sac", "hasac")
# The defaults of a run (evaluation interval and episodes, checkpoint interval, success threshold): the agents crate's
_DEFAULTS = _native.TRAIN_DEFAULTS
# The names of a run's files (agents/src/run/files.rs), by what each holds
FILES: dict[str, str] = _native.RUN_FILES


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
    (``"compliant"``) unless named; ``"kinematic"`` is the model of the committed studies that name none.
    ``module_version``: the modules' definition, one of ``MODULE_VERSIONS`` (docs/design/rewards.md, "Module
    versions"): ``DEFAULT_MODULE_VERSION`` (``"v3"``) unless named; ``"v1"`` is that of files that name none. Only
    module envs differ (``module``, HASAC's module phases).
    ``out`` that already holds a run is refused (``InvalidArgument``, nothing changed) unless ``resume`` continues it
    or ``overwrite`` replaces it.
    """
    return json.loads(_native.train_json(json.dumps(_spec(**locals()))))  # every argument, by name


def check(*args: Any, **kwargs: Any) -> None:
    """Checks what :func:`train` with these arguments (its signature) would refuse before its first step (names,
    configs, budgets on the evaluation grid, with the nearest valid budgets named), without training: raises the
    same ``InvalidArgument``. A study checks every run with it before it starts any."""
    _native.check_train_json(json.dumps(_spec(*args, **kwargs)))


check.__signature__ = inspect.signature(train).replace(return_annotation=None)  # help(check) shows train's


def _spec(*args: Any, **kwargs: Any) -> dict:
    """The TrainSpec (agents/src/spec.rs) of :func:`train`'s arguments (bound to its signature, its defaults filled
    in), as a dict; bad arguments raise. ``fingers=None`` leaves the spec without a finger model: an external env's
    (``SAC``) that is not one of RapierWorld's; ``module_version=None`` leaves it at v1 (the files' reading of no
    version), which only module envs see."""
    bound = inspect.signature(train).bind(*args, **kwargs)  # a TypeError names an argument train has not
    bound.apply_defaults()
    a = bound.arguments
    if a["agent"] not in AGENTS:
        raise InvalidArgument(f"unknown agent {a['agent']!r}: expected one of {AGENTS}")
    for name in ("steps", "seed", "eval_every", "eval_episodes", "checkpoint_every"):
        v, least = a[name], 0 if name == "seed" else 1
        if not isinstance(v, (int, np.integer)) or v < least:
            raise InvalidArgument(f"{name} must be a {'non-negative' if least == 0 else 'positive'} integer, got {v!r}")
    sac_cfg = sac_config(a["preset"] or "sb3", **(a["sac"] or {}))
    net_arch = a["net_arch"]
    if net_arch is not None:
        if isinstance(net_arch, (str, bytes)) or not all(isinstance(w, (int, np.integer)) for w in net_arch):
            raise InvalidArgument(f"net_arch must be a list of layer widths such as [400, 300], got {net_arch!r}")
        sac_cfg["net_arch"] = [int(w) for w in net_arch]
    hasac_cfg = None
    if a["hasac"] is not None or a["agent"] == "hasac":
        hasac_cfg = hasac_config(**(a["hasac"] or {}))
        hasac_cfg["sac"] = sac_cfg
    spec = {
        "agent": a["agent"], "task": a["task"], "module": a["module"], "steps": int(a["steps"]),
        "seed": int(a["seed"]), "out": os.fspath(a["out"]), "preset": a["preset"], "eval_every": int(a["eval_every"]),
        "eval_episodes": int(a["eval_episodes"]), "checkpoint_every": int(a["checkpoint_every"]),
        "resume": bool(a["resume"]), "overwrite": bool(a["overwrite"]), "progress": bool(a["progress"]),
        "sac": sac_cfg, "hasac": hasac_cfg, "elite": a["elite"], "success_threshold": float(a["success_threshold"]),
    }
    for key in ("label", "fingers", "module_version"):  # absent where None (see above)
        if a[key] is not None:
            spec[key] = str(a[key])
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


#: The agents crate's SAC defaults, stable-baselines3's ("sb3" preset): the defaults of :class:`SAC`'s arguments.
_SB3 = sac_config()
#: stable-baselines3 SAC's arguments that have no counterpart here, with the one value each accepts (stable-baselines3's
#: default, under which the algorithm is the one trained here) and why another is refused.
SB3_ONLY = {
    "action_noise": (None, "exploration is SAC's own sampling; no added action noise"),
    "replay_buffer_class": (None, "the replay buffer is Rust's"),
    "replay_buffer_kwargs": (None, "the replay buffer is Rust's"),
    "optimize_memory_usage": (False, "the replay buffer stores next observations as they are"),
    "n_steps": (1, "the critics learn from one-step returns"),
    "use_sde": (False, "the policy is SAC's Gaussian, not gSDE"),
    "sde_sample_freq": (-1, "the policy is SAC's Gaussian, not gSDE"),
    "use_sde_at_warmup": (False, "the policy is SAC's Gaussian, not gSDE"),
    "tensorboard_log": (None, "every evaluation is a row of metrics.csv in `out`"),
    "_init_setup_model": (True, "the model is set up at construction"),
}
#: SB3's policies for SAC and whether they apply: observations are flat vectors (Box spaces) and the networks MLPs.
POLICIES = ("MlpPolicy",)
DEVICES = ("auto", "cpu")


class SAC:
    """Rust SAC on any Gymnasium env with Box spaces, with stable-baselines3's signature and defaults::

        import gymnasium as gym
        from rapierworld.agents import SAC
        model = SAC("MlpPolicy", "Pendulum-v1", learning_rate=1e-3, seed=0, verbose=1)
        model.learn(total_timesteps=20_000, log_interval=4)
        model.save("sac_pendulum")                       # sac_pendulum.safetensors
        model = SAC.load("sac_pendulum")
        obs, _ = gym.make("Pendulum-v1").reset(seed=0)
        action, _states = model.predict(obs, deterministic=True)

    ``policy``: ``"MlpPolicy"`` (the only policy of a Box-observation SAC). ``env``: a Gymnasium env id (made twice:
    one env to train on, one to evaluate on) or one env (evaluated on ``eval_env``, or on a second env made from its
    ``spec``); a vector env is refused (training steps one env). The hyperparameters are stable-baselines3's, with
    its defaults; ``ent_coef`` is ``"auto"``, ``"auto_<init>"`` or a fixed number, ``target_entropy`` ``"auto"`` (−|A|)
    or a number, ``train_freq`` a number of steps (or ``(n, "step")``); ``policy_kwargs={"net_arch": ...}`` (or
    ``net_arch``) the hidden widths of actor and critics. stable-baselines3's arguments without a counterpart here
    (:data:`SB3_ONLY`) take only their default. ``verbose`` >= 1 prints a progress line (steps, rate, ETA, the last
    evaluation) on stderr, as ``progress_bar`` does; ``seed`` None draws a seed, kept in ``model.seed`` and
    config.json so that the run can be repeated. docs/reference/agents.md lists every difference from
    stable-baselines3 in one table.

    RapierWorld's own arguments (keyword only): ``eval_env``, ``eval_freq`` and ``n_eval_episodes`` (an evaluation
    every ``eval_freq`` env steps, ``n_eval_episodes`` deterministic episodes from the evaluation seeds),
    ``checkpoint_every``; ``out``, the run's directory (a temporary one, made at the first ``learn`` and deleted with
    the model, when None); ``name``, metrics.csv's ``task`` (default: the env's id), ``label`` its ``agent``
    (default ``sac``); ``overwrite`` replaces a run that ``out`` holds (else ``learn`` continues it); ``precision``
    ``"fp32"`` or ``"bf16"`` (opt-in, AMX; docs/reference/agents.md); ``ent_coef_min`` a floor under the learned α
    and ``ent_coef_hold`` the gradient steps during which a learned α stays at its initial value (neither in
    stable-baselines3; None).

    Training runs in Rust with the GIL released except while the Python env steps. It writes what
    ``rapierworld train`` writes into ``out``: metrics.csv, summary.json, config.json, checkpoint.safetensors every
    ``checkpoint_every`` steps and policy.safetensors. Actions are rescaled to the env's bounds, truncated episodes are
    bootstrapped and terminated ones not, as stable-baselines3 does (``rapierworld.external_env``). A second ``learn``
    continues from the last checkpoint (weights, optimisers, α and step count; the replay buffer starts empty, it is
    not saved). An exception the env raises reaches the caller as it was raised; the last checkpoint stays intact and
    ``learn`` continues from it.
    """

    def __init__(self, policy: str, env: Any, learning_rate: float = _SB3["learning_rate"],
                 buffer_size: int = _SB3["buffer_size"], learning_starts: int = _SB3["learning_starts"],
                 batch_size: int = _SB3["batch_size"], tau: float = _SB3["tau"], gamma: float = _SB3["gamma"],
                 train_freq: int | tuple[int, str] = _SB3["train_freq"],
                 gradient_steps: int = _SB3["gradient_steps"], action_noise: Any = None,
                 replay_buffer_class: Any = None, replay_buffer_kwargs: dict | None = None,
                 optimize_memory_usage: bool = False, n_steps: int = 1, ent_coef: str | float = "auto",
                 target_update_interval: int = _SB3["target_update_interval"], target_entropy: str | float = "auto",
                 use_sde: bool = False,
                 sde_sample_freq: int = -1, use_sde_at_warmup: bool = False, stats_window_size: int = 100,
                 tensorboard_log: str | None = None, policy_kwargs: dict | None = None, verbose: int = 0,
                 seed: int | None = None, device: str = "auto", _init_setup_model: bool = True, *,
                 net_arch: list[int] | None = None, eval_env: Any = None, eval_freq: int = _DEFAULTS["eval_every"],
                 n_eval_episodes: int = _DEFAULTS["eval_episodes"],
                 checkpoint_every: int = _DEFAULTS["checkpoint_every"], out: str | os.PathLike | None = None,
                 name: str | None = None, label: str | None = None, overwrite: bool = False,
                 precision: str = _SB3["precision"], ent_coef_min: float | None = _SB3["ent_coef_min"],
                 ent_coef_hold: int | None = _SB3["ent_coef_hold"]) -> None:
        from .external_env import BoxEnvAdapter

        given = locals()
        _check_sb3_only({k: given[k] for k in SB3_ONLY})
        _check_policy(policy)
        _check_device(device)
        if callable(learning_rate):
            raise InvalidArgument("learning_rate must be a number: a schedule (a callable) is not supported, the "
                                  "learning rate is constant")
        if not isinstance(verbose, (int, np.integer)) or verbose < 0:
            raise InvalidArgument(f"verbose must be 0, 1 or 2, got {verbose!r}")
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
            batch_size=int(batch_size), tau=float(tau), gamma=float(gamma), train_freq=_train_freq(train_freq),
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
        self.seed = _draw_seed() if seed is None else seed
        self.verbose, self.eval_freq, self.n_eval_episodes = int(verbose), eval_freq, n_eval_episodes
        self.checkpoint_every = checkpoint_every
        self.net_arch = net_arch
        self._out = None if out is None else os.fspath(out)
        self._tmp: Any = None  # the temporary run directory when out is None (deleted with the model)
        self.num_timesteps = 0
        self._policy: Policy | None = None
        self._loaded_from: str | None = None  # the file SAC.load read when no env was given (save copies it)
        _spec(**self._spec_args(1, resume=False))  # checks every argument now, not at learn()

    @property
    def out(self) -> str | None:
        """The run's directory: ``out`` as given, else a temporary one made at the first ``learn`` (None before)."""
        return self._out if self._out is not None else (self._tmp.name if self._tmp is not None else None)

    def _run_dir(self) -> str:
        """The run's directory, the temporary one made now if ``out`` was None."""
        if self.out is None:
            import tempfile

            self._tmp = tempfile.TemporaryDirectory(prefix="rapierworld-sac-")
        return self.out

    def _spec_args(self, steps: int, resume: bool, progress: bool = False) -> dict:
        return dict(agent="sac", task=self.env.name, steps=steps, seed=self.seed, out=self.out or "",
                    sac=self.sac, net_arch=self.net_arch, eval_every=self.eval_freq,
                    eval_episodes=self.n_eval_episodes, checkpoint_every=self.checkpoint_every,
                    resume=resume and not self._overwrite, overwrite=self._overwrite, progress=progress,
                    label=self.label, fingers=self.env.fingers, module_version=None)

    def learn(self, total_timesteps: int, callback: Any = None, log_interval: int = 4, tb_log_name: str = "SAC",
              reset_num_timesteps: bool = True, progress_bar: bool = False) -> SAC:
        """Trains ``total_timesteps`` env steps more and returns self; with ``progress_bar`` or ``verbose`` >= 1 a
        progress line (rate, ETA, the last evaluation) on stderr. stable-baselines3's ``callback`` is refused (the
        loop runs in Rust); ``log_interval`` and ``tb_log_name`` are accepted for its call signature and change
        nothing (the progress line is timed, there is no TensorBoard log); ``num_timesteps`` goes on counting over
        learn calls whatever ``reset_num_timesteps`` says (the run's step count is its checkpoint's)."""
        if self.env is None:
            raise InvalidArgument("this model was loaded without an env: SAC.load(path, env=...) to train it on")
        if callback is not None:
            raise InvalidArgument("callback is not supported: the training loop runs in Rust; evaluations are "
                                  "metrics.csv's rows (eval_freq, n_eval_episodes)")
        if not isinstance(total_timesteps, (int, np.integer)) or total_timesteps < 1:
            raise InvalidArgument(f"total_timesteps must be a positive integer, got {total_timesteps!r}")
        out = self._run_dir()
        resume = os.path.exists(os.path.join(out, FILES["checkpoint"]))
        progress = bool(progress_bar) or self.verbose >= 1
        spec = _spec(**self._spec_args(self.num_timesteps + int(total_timesteps), resume, progress))
        self.summary = json.loads(_native.train_external_json(json.dumps(spec), self.env, self.eval_env))
        self.num_timesteps, self._overwrite = self.summary["env_steps"], False  # a next learn() continues this run
        self._policy = Policy(os.path.join(out, FILES["policy"]), self.seed)
        return self

    def predict(self, observation, state: Any = None, episode_start: Any = None,
                deterministic: bool = False) -> tuple[np.ndarray, Any]:
        """The action for one observation, or for a batch (first axis), in the env's bounds: sampled from the policy,
        or its mean with ``deterministic`` (stable-baselines3's default and return value, ``(action, state)``;
        ``state`` and ``episode_start`` are for recurrent policies, passed through unused)."""
        if self._policy is None:
            raise InvalidArgument("predict() before learn(): train the model or SAC.load() one")
        obs = np.asarray(observation, dtype=np.float32)
        dim = self._policy.header.get("dims", {"obs": _native.OBS_DIM})["obs"]
        if obs.size == dim:
            return self._scale(self._policy.act(obs.reshape(dim), deterministic)), state
        if obs.ndim >= 2 and obs[0].size == dim:
            acts = [self._policy.act(o.reshape(dim), deterministic) for o in obs]
            return np.stack([self._scale(a) for a in acts]), state
        raise InvalidArgument(f"observation of shape {obs.shape}: the policy takes {dim} numbers (or a batch of them)")

    def _scale(self, a: np.ndarray) -> np.ndarray:
        from .external_env import scale_to_bounds

        bounds = self._policy.header.get("action_bounds")
        return scale_to_bounds(a, bounds["low"], bounds["high"]).astype(np.float32) if bounds else a

    def save(self, path: str | os.PathLike) -> None:
        """Writes the whole agent (networks, optimisers, α, the env's action bounds) to ``path``, one safetensors
        file, with the suffix ``.safetensors`` added when the name has none (as stable-baselines3 adds ``.zip``);
        ``SAC.load`` reads it."""
        import shutil

        src = self._loaded_from or (self.out and os.path.join(self.out, FILES["checkpoint"]))
        if not src or not os.path.exists(src):
            raise InvalidArgument("save() before learn(): nothing trained to save")
        shutil.copyfile(src, _agent_file(path))

    @classmethod
    def load(cls, path: str | os.PathLike, env: Any = None, device: str = "auto", **kwargs: Any) -> SAC:
        """A model from a file ``save`` wrote (``path``, or ``path`` with ``.safetensors`` added): it predicts at
        once; with ``env`` it also learns on, from the file's weights and optimiser state (into ``out``, a temporary
        directory when None), with ``kwargs`` the constructor's arguments."""
        _check_device(device)
        path = _existing_agent_file(path)
        policy = Policy(path)
        h = policy.header
        if h.get("kind") != "sac":
            raise InvalidArgument(f"{path} holds a {h.get('kind')} file, not a whole agent saved by SAC.save")
        if env is None:
            if kwargs:
                raise InvalidArgument(f"SAC.load without env takes no training arguments, got {sorted(kwargs)}")
            model = cls.__new__(cls)  # predicts only: no env to build the training side from
            model.env = model.eval_env = model._out = model._tmp = None
            model.seed, model._loaded_from = int(h["seed"]), path
        else:
            model = cls("MlpPolicy", env, **sac_kwargs(h["config"]), **{"seed": int(h["seed"]), **kwargs})
            _continue_from(path, h, model)
        model._policy, model.num_timesteps = policy, int(h["num_timesteps"])
        return model


def _check_sb3_only(given: dict) -> None:
    for key, value in given.items():
        default, why = SB3_ONLY[key]
        if value != default:
            raise InvalidArgument(f"{key}={value!r} is not supported ({why}); only stable-baselines3's default "
                                  f"{default!r} is accepted")


def _check_policy(policy: Any) -> None:
    if policy in POLICIES:
        return
    if isinstance(policy, str) and policy in ("CnnPolicy", "MultiInputPolicy"):
        raise InvalidArgument(f"policy {policy!r} is not supported: the Rust SAC takes flat Box observations with "
                              "'MlpPolicy' (flatten Dict observations with gymnasium.wrappers.FlattenObservation)")
    raise InvalidArgument(f"SAC's first argument is the policy, 'MlpPolicy', and the env comes second, as in "
                          f"stable-baselines3: SAC('MlpPolicy', env); got policy {policy!r}")


def _check_device(device: Any) -> None:
    if device not in DEVICES:
        raise InvalidArgument(f"device={device!r} is not supported: the Rust SAC trains on the CPU (device 'auto' "
                              "or 'cpu')")


def _train_freq(train_freq: Any) -> int:
    """stable-baselines3's ``train_freq``: a number of env steps, or ``(n, "step")``; ``(n, "episode")`` is refused."""
    if isinstance(train_freq, tuple) and len(train_freq) == 2:
        n, unit = train_freq
        if unit != "step":
            raise InvalidArgument(f"train_freq={train_freq!r} is not supported: the agent trains every n env steps, "
                                  "(n, 'step') or n")
        train_freq = n
    if not isinstance(train_freq, (int, np.integer)) or isinstance(train_freq, bool) or train_freq < 1:
        raise InvalidArgument(f"train_freq must be a positive number of env steps, got {train_freq!r}")
    return int(train_freq)


def _draw_seed() -> int:
    """A seed for ``seed=None``: drawn from the OS's entropy, in the range every seed argument takes."""
    import secrets

    return secrets.randbelow(2**31)


def _agent_file(path: str | os.PathLike) -> str:
    """``path`` with ``.safetensors`` added when its name has no suffix."""
    p = os.fspath(path)
    return p if os.path.splitext(p)[1] else p + ".safetensors"


def _existing_agent_file(path: str | os.PathLike) -> str:
    """The file ``SAC.load(path)`` reads: ``path`` itself, else ``path`` with ``.safetensors`` added (what
    ``save(path)`` wrote)."""
    p = os.fspath(path)
    return p if os.path.exists(p) or not os.path.exists(_agent_file(p)) else _agent_file(p)


def sac_kwargs(config: dict) -> dict:
    """:class:`SAC`'s keyword arguments for a SAC config dict (:func:`sac_config`'s, or a checkpoint header's)."""
    cfg = dict(config)
    init, auto, te = cfg.pop("ent_coef_init"), cfg.pop("auto_entropy"), cfg.pop("target_entropy")
    cfg.pop("parallel_critics", None)
    return dict(cfg, ent_coef=f"auto_{init}" if auto else init, target_entropy="auto" if te is None else te)


def _ent_coef(ent_coef: str | float) -> tuple[bool, float]:
    """stable-baselines3's ``ent_coef``: text as the CLI's ``--ent-coef`` reads it ("auto": learned from the default
    initial value, "auto_<init>", a positive number; the agents crate's ``SacConfig::parse_ent_coef``), or a fixed
    number."""
    if isinstance(ent_coef, str):
        auto, value = _native.parse_ent_coef(ent_coef)
        return auto, value
    if isinstance(ent_coef, (int, float)) and not isinstance(ent_coef, bool):
        return False, float(ent_coef)
    raise InvalidArgument(f"ent_coef must be 'auto', 'auto_<init>' or a number, got {ent_coef!r}")


def _envs(env: Any, eval_env: Any) -> tuple[Any, Any]:
    """The env to train on and the one to evaluate on (never the same object: evaluation would cut training episodes)."""
    import gymnasium

    for e, what in ((env, "env"), (eval_env, "eval_env")):
        if isinstance(e, gymnasium.vector.VectorEnv) or hasattr(e, "num_envs"):  # Gymnasium's or stable-baselines3's
            raise InvalidArgument(
                f"{what} is a vector env of {getattr(e, 'num_envs', '?')} envs: the Rust SAC steps one env (as "
                "stable-baselines3's with n_envs=1); pass one env (gymnasium.make(id)) or the env's id")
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
    out = model._run_dir()
    os.makedirs(out, exist_ok=True)
    shutil.copyfile(os.fspath(path), os.path.join(out, FILES["checkpoint"]))
    with open(os.path.join(out, FILES["metrics"]), "w") as f:
        f.write(_native.CSV_HEADER + "\n")
