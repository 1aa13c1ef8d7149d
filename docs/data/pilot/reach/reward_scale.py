"""Reach pilot (issue 23): the reach module's reward scaled by C, Rust SAC with the studies' settings.

Why the scale: under stable-baselines3's automatic entropy coefficient, log α is learned by Adam from 1.0 with the
actor's learning rate, and while the policy's entropy stays above the target (−|A|) the gradient's sign never changes,
so Adam moves log α by about lr per gradient step whatever the rewards are: α ≈ exp(−lr · (t − learning_starts)),
0.301 at 5 000 env steps, 0.067 at 10 000, 0.015 at 15 000 in every window-close run of the `peak-zen3` pilot
(progress.log). What the rewards set is the temperature that α is relative to: scaling every reward by C is the same
learning problem as α / C. The `peak-alpha0.05-hold25k` pilot found that the window-close reach needs α near 0.05
through 15 000–25 000 steps; with C the automatic α gives α / C = 0.05 at
t = learning_starts + ln(1 / (0.05 C)) / lr (C = 0.1: 18 700 steps), without departing from stable-baselines3's
defaults.

Each run: ``rapierworld.agents.SAC`` (the Rust SAC through the Gymnasium API; stable-baselines3's defaults,
net_arch [64, 64], learning_starts 1 000) on ``RapierWorld/<task>-v1`` with ``module="reach"``, its rewards multiplied
by C (``gymnasium.wrappers.TransformReward``), evaluated every 5 000 env steps with 20 deterministic episodes on an
unscaled env (success is the module's own), 50 000 env steps. Raw metrics in ``docs/data/pilot/reach/LABEL/TASK-sSEED/``
(metrics.csv, summary.json, config.json; progress.log: the progress lines with α).

    python docs/data/pilot/reach/reward_scale.py C LABEL [--tasks window-close ...] [--seeds 100 ...] [--steps N]
        [--fingers kinematic|contact-driven|compliant|...]

With C = 1 it is the reach pilot itself through the Gymnasium API (`peak-py`), and ``--fingers`` runs it on another
finger model (`peak-py-compliant`: what the reach module's learning does if the compliant model became the default).
"""

from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import sys

import gymnasium

import rapierworld
from rapierworld.agents import SAC

HERE = pathlib.Path(__file__).resolve().parent


def run(task: str, seed: int, scale: float, steps: int, out: pathlib.Path, fingers: str = "kinematic",
        module_version: str = "v1") -> None:
    # the committed runs' module version v1 (the default until 2026-12-24), whatever the ids' latest default
    env_id = rapierworld.env_id(task)
    kwargs = dict(module="reach", fingers=fingers, module_version=module_version)
    train_env = gymnasium.wrappers.TransformReward(gymnasium.make(env_id, **kwargs), lambda r: scale * r)
    eval_env = gymnasium.make(env_id, **kwargs)
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    model = SAC("MlpPolicy", train_env, eval_env=eval_env, net_arch=[64, 64], learning_starts=1000, seed=seed, eval_freq=5000,
                n_eval_episodes=20, checkpoint_every=steps, out=out / "run", name=task, label=f"sac-reach-x{scale:g}")
    with open(out / "progress.log", "w") as log:
        fd = os.dup(2)
        os.dup2(log.fileno(), 2)  # the Rust progress lines go to fd 2
        try:
            model.learn(steps, progress_bar=True)
        finally:
            os.dup2(fd, 2)
            os.close(fd)
    for name in ("metrics.csv", "summary.json", "config.json"):
        shutil.move(out / "run" / name, out / name)
    shutil.rmtree(out / "run")  # checkpoints and policy are not committed


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scale", type=float)
    p.add_argument("label")
    p.add_argument("--tasks", nargs="+", default=["window-close"])
    p.add_argument("--seeds", nargs="+", type=int, default=[100, 101, 102, 103, 104])
    p.add_argument("--steps", type=int, default=50_000)
    p.add_argument("--fingers", default="kinematic", help="the finger model (rapierworld.FINGER_MODELS)")
    a = p.parse_args()
    for task in a.tasks:
        for seed in a.seeds:
            out = HERE / a.label / f"{task}-s{seed}"
            run(task, seed, a.scale, a.steps, out, a.fingers)
            rows = (out / "metrics.csv").read_text().splitlines()
            print(f"{a.label} {task} seed {seed}: {len(rows) - 1} evaluations, last: {rows[-1]}", file=sys.stderr)


if __name__ == "__main__":
    main()
