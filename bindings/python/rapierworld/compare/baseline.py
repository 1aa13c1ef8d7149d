"""The stable-baselines3 SAC arms: the Rust SAC's hyperparameters, the same evaluation, the same metrics.csv schema
(written by a callback), on RapierWorld ("sb3") or on MuJoCo Meta-World v3 ("sb3-mujoco", the fidelity arm).

Two entry points (docs/reference/compare.md, "Entry points"):

- ``task``: ``RapierWorld/<task>-v3`` (with the run's ``fingers``), a fresh task vector per episode; evaluation
  episode k resets an env of the task with seed EVAL_SEED + k.
- ``mt1``: ``RapierWorld/MT1`` or ``Meta-World/MT1`` with ``seed`` = the run's seed, so both simulators train on the
  same 50 task vectors, drawn in the same order; evaluation episode k runs task vector k of those 50 (k <
  eval_episodes <= 50), the same tasks on both simulators.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import pathlib
import time
import warnings

import numpy as np

from .._native import DEFAULT_FINGERS
from .schema import CSV_COLUMNS, EVAL_SEED, MT1_TASKS, RUN_FILES, atomic_write, fmt, net_arch

METAWORLD_MISSING = ("the sb3-mujoco agent trains on MuJoCo Meta-World, which is not installed: "
                     "pip install \"./bindings[fidelity]\" (or pip install metaworld)")


def require_metaworld():
    """Imports Meta-World (which registers ``Meta-World/MT1``), or fails saying how to install it."""
    try:
        import metaworld
    except ImportError as e:
        raise RuntimeError(METAWORLD_MISSING) from e
    return metaworld


def _task_select_wrapper(env):
    """Meta-World's RandomTaskSelectWrapper inside a ``Meta-World/MT1`` env (it holds the 50 tasks)."""
    e = env
    while not hasattr(e, "toggle_sample_tasks_on_reset"):
        if not hasattr(e, "env"):
            raise RuntimeError("Meta-World/MT1 has no RandomTaskSelectWrapper: unsupported metaworld version")
        e = e.env
    return e


def run_fingers(simulator: str, fingers: str | None) -> str | None:
    """The finger model a run on ``simulator`` meets: ``fingers``, or ``DEFAULT_FINGERS`` where a RapierWorld run
    names none; a MuJoCo run's is MuJoCo's own (``fingers`` passed through, so that :func:`make_envs` refuses one)."""
    return (fingers or DEFAULT_FINGERS) if simulator == "rapier" else fingers


def make_envs(simulator: str, entry: str, task: str, seed: int, eval_episodes: int, fingers: str | None = None):
    """(training env, evaluation env, reset_eval(k) -> first observation of evaluation episode k); ``fingers`` is
    RapierWorld's finger model (None: ``rapierworld.DEFAULT_FINGERS``; MuJoCo's fingers are MuJoCo's own, so None
    there)."""
    import gymnasium as gym

    import rapierworld

    fingers = run_fingers(simulator, fingers)

    if entry == "task":
        if simulator != "rapier":
            raise ValueError(f"the {simulator} simulator is only available through the mt1 entry point")
        eval_env = rapierworld.RapierWorldEnv(task, fingers=fingers)
        return gym.make(rapierworld.env_id(task), fingers=fingers), eval_env, lambda k: eval_env.reset(seed=EVAL_SEED + k)[0]
    if entry != "mt1":
        raise ValueError(f"unknown entry point {entry!r}: expected 'task' or 'mt1'")
    if eval_episodes > MT1_TASKS:
        raise ValueError(f"the mt1 entry point evaluates on its {MT1_TASKS} task vectors: eval_episodes "
                         f"{eval_episodes} > {MT1_TASKS}")
    if simulator == "rapier":
        make = lambda: gym.make("RapierWorld/MT1", env_name=f"{task}-v3", seed=seed, fingers=fingers)  # noqa: E731
        eval_env = make()
        return make(), eval_env, lambda k: eval_env.reset(options={"task_index": k})[0]
    if simulator != "mujoco":
        raise ValueError(f"unknown simulator {simulator!r}: expected 'rapier' or 'mujoco'")
    if fingers is not None:
        raise ValueError(f"the finger model {fingers!r} is RapierWorld's: MuJoCo Meta-World has its own fingers")
    require_metaworld()
    # Meta-World's observations leave its own declared bounds, and its goal bounds are degenerate (docs/design/differences.md,
    # the quirks RapierWorld fixes): Gymnasium's env checker says so once per env; not a fault of the run
    warnings.filterwarnings("ignore", message=r".*(not within the observation space|maximum and minimum values are "
                            r"equal)")
    make = lambda: gym.make("Meta-World/MT1", env_name=f"{task}-v3", seed=seed)  # noqa: E731
    eval_env = make()
    select = _task_select_wrapper(eval_env)
    select.toggle_sample_tasks_on_reset(False)

    def reset_eval(k: int):
        select.unwrapped.set_task(select.tasks[k])
        return eval_env.reset()[0]

    return make(), eval_env, reset_eval


def eval_by_index(eval_env, reset_eval):
    """``eval_env`` as the Rust agents evaluate on it: their evaluation episode k resets with seed EVAL_SEED + k,
    which this env maps to ``reset_eval(k)`` (on an mt1 entry point: task vector k), the episode the sb3 arms'
    :func:`evaluate` runs."""
    import gymnasium as gym

    class EvalByIndex(gym.Wrapper):
        def reset(self, *, seed=None, options=None):
            if seed is None or not 0 <= seed - EVAL_SEED < MT1_TASKS:
                raise ValueError(f"evaluation resets take seeds EVAL_SEED + k, k < {MT1_TASKS}; got {seed}")
            return reset_eval(seed - EVAL_SEED), {}

    return EvalByIndex(eval_env)


def evaluate(model, env, reset, episodes: int) -> tuple[float, float, float]:
    """Deterministic episodes ``reset(0..episodes-1)``: (mean return, success rate, mean first-success step)."""
    rets, firsts = [], []
    for k in range(episodes):
        obs = reset(k)
        ret, first = 0.0, None
        for t in range(1, 10**6):
            a, _ = model.predict(obs, deterministic=True)
            obs, r, term, trunc, info = env.step(a)
            ret += r
            if info["success"] and first is None:
                first = t
            if term or trunc:
                break
        rets.append(ret)
        firsts.append(first)
    ok = [x for x in firsts if x is not None]
    return float(np.mean(rets)), len(ok) / episodes, float(np.mean(ok)) if ok else math.nan


STATE = "sb3_state.json"  # the resume marker: written after the checkpoint it names


def _metrics_until(path: pathlib.Path, step: int) -> float:
    """Cuts metrics.csv back to the rows up to ``step`` (a resume); returns the last kept row's wall_s."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))[1:]
    keep = [r for r in rows if int(r[0]) <= step]
    text = io.StringIO(newline="")
    csv.writer(text).writerows([CSV_COLUMNS, *keep])
    atomic_write(path, text.getvalue())
    return float(keep[-1][1]) if keep else 0.0


def sb3_train(task: str, seed: int, steps: int, sac: dict, eval_every: int, eval_episodes: int,
              out: pathlib.Path, *, agent: str = "sb3", simulator: str = "rapier", entry: str = "task",
              checkpoint_every: int | None = None, resume: bool = False, fingers: str | None = None) -> dict:
    """Trains stable-baselines3 SAC on ``task`` and writes ``out/metrics.csv``, ``config.json``, ``summary.json`` (the
    Rust runs' schema) and ``sb3_model.zip``; returns the summary.

    With ``checkpoint_every`` it saves the model (networks, optimisers, entropy coefficient, counters) every that
    many env steps as ``sb3_checkpoint-<step>.zip``, then ``sb3_state.json`` naming it. ``resume`` continues from the
    state's checkpoint as the Rust SAC does (docs/reference/agents.md): metrics.csv is cut back to its step, the replay buffer
    (not stored) refills ``learning_starts`` transitions with the policy acting before updates start again, and the
    random stream restarts from seed + step."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.callbacks import BaseCallback

    fingers = run_fingers(simulator, fingers)
    env, eval_env, reset_eval = make_envs(simulator, entry, task, seed, eval_episodes, fingers)
    start = time.perf_counter()
    metrics = out / RUN_FILES["metrics"]
    state = json.loads((out / STATE).read_text()) if resume else dict(step=0, episodes=0, recent=[])
    wall_offset = _metrics_until(metrics, state["step"]) if resume else 0.0
    f = open(metrics, "a" if resume else "w", newline="")
    writer = csv.writer(f)
    if not resume:
        writer.writerow(CSV_COLUMNS)

    class Log(BaseCallback):
        def __init__(self):
            super().__init__()
            self.episodes, self.recent, self.ret = state["episodes"], list(state["recent"]), 0.0
            self.refill = resume  # no updates until the new replay buffer holds more than learning_starts
            self.eval_s, self.last_eval = 0.0, {}

        def row(self, step):
            t = time.perf_counter()
            ret, succ, first = evaluate(self.model, eval_env, reset_eval, eval_episodes)
            self.eval_s += time.perf_counter() - t
            self.last_eval = dict(episodes=eval_episodes, mean_return=ret, success_rate=succ,
                                  mean_first_success=None if math.isnan(first) else first)
            train = float(np.mean(self.recent)) if self.recent else math.nan
            writer.writerow([step, f"{wall_offset + time.perf_counter() - start:.3f}", self.episodes, fmt(train),
                             fmt(ret), fmt(succ), fmt(first), agent, task, "task", "agent"])
            f.flush()

        def checkpoint(self, step):
            name = f"sb3_checkpoint-{step}.zip"
            self.model.save(out / f".{name}.part.zip")
            os.replace(out / f".{name}.part.zip", out / name)
            atomic_write(out / STATE, json.dumps(dict(step=step, episodes=self.episodes, recent=self.recent,
                                                       checkpoint=name)))

        def _on_training_start(self):
            if self.refill:
                self.model.gradient_steps = 0
            else:
                self.row(0)

        def _on_step(self):
            if self.refill and self.model.replay_buffer.size() + 1 > sac["learning_starts"]:
                self.model.gradient_steps, self.refill = sac["gradient_steps"], False
            self.ret += float(self.locals["rewards"][0])
            if self.locals["dones"][0]:
                self.episodes += 1
                self.recent = (self.recent + [self.ret])[-10:]
                self.ret = 0.0
            if self.num_timesteps % eval_every == 0 or self.num_timesteps == steps:
                self.row(self.num_timesteps)
            if checkpoint_every and (self.num_timesteps % checkpoint_every == 0 or self.num_timesteps == steps):
                self.checkpoint(self.num_timesteps)
            return True

    if resume:
        model = SAC.load(out / state["checkpoint"], env=env, device="cpu")
        model.set_random_seed(seed + state["step"])
    else:
        model = SAC("MlpPolicy", env, learning_rate=sac["learning_rate"], buffer_size=sac["buffer_size"],
                    learning_starts=sac["learning_starts"], batch_size=sac["batch_size"], tau=sac["tau"],
                    gamma=sac["gamma"], train_freq=sac["train_freq"], gradient_steps=sac["gradient_steps"],
                    ent_coef="auto", target_update_interval=sac["target_update_interval"], target_entropy="auto",
                    policy_kwargs=dict(net_arch=list(net_arch(sac))), seed=seed, device="cpu", verbose=0)
    log = Log()
    spec = dict(agent=agent, task=task, seed=seed, steps=steps, eval_every=eval_every, eval_episodes=eval_episodes,
                checkpoint_every=checkpoint_every, simulator=simulator, entry=entry, resume=resume)
    if fingers not in (None, "kinematic"):
        # as the Rust runs' config.json: the model is named where it is not the kinematic one (every earlier file's)
        spec["fingers"] = fingers
    atomic_write(out / RUN_FILES["config"], json.dumps(dict(spec=spec, sac=sac), indent=2))
    try:
        model.learn(total_timesteps=steps - state["step"], callback=log, reset_num_timesteps=not resume)
    finally:
        f.close()
    model.save(out / "sb3_model.zip")
    wall = time.perf_counter() - start
    summary = _summary(metrics, spec, sac, wall_offset + wall, (steps - state["step"]) / max(wall - log.eval_s, 1e-9),
                       log.last_eval)
    atomic_write(out / RUN_FILES["summary"], json.dumps(summary, indent=2))
    return summary


def _summary(metrics_csv: pathlib.Path, spec: dict, sac: dict, wall_s: float, train_steps_per_s: float,
             final_eval: dict) -> dict:
    """summary.json of a stable-baselines3 run, in the Rust runs' schema (agents/src/spec.rs, Summary): the curve
    metrics of its success and return curves (the Rust implementation, metrics.curve_metrics), its final
    evaluation (without per-episode lists), wall time and training env steps/s (evaluations excluded)."""
    import rapierworld

    from .metrics import curve_metrics

    with open(metrics_csv, newline="") as f:
        rows = list(csv.DictReader(f))
    x = [int(r["step"]) for r in rows]
    if not final_eval:  # finished from its final checkpoint: this invocation evaluated nothing; metrics.csv has it
        last = rows[-1]
        first = float(last["eval_first_success"]) if last["eval_first_success"] else None
        final_eval = dict(episodes=spec["eval_episodes"], mean_return=float(last["eval_return"]),
                          success_rate=float(last["eval_success_rate"]), mean_first_success=first)
    success = curve_metrics(x, [float(r["eval_success_rate"]) for r in rows], 0.9)
    ret = curve_metrics(x, [float(r["eval_return"]) for r in rows])
    return dict(agent=spec["agent"], task=spec["task"], module=None, seed=spec["seed"], env_steps=spec["steps"],
                wall_s=wall_s, train_steps_per_s=train_steps_per_s, success=success, eval_return=ret,
                final_eval=final_eval, phases=[], outputs=[], config=sac, version=rapierworld.__version__)
