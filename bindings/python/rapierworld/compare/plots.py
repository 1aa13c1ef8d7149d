"""Plots of a study: per task, success and return curves (mean and 95 % bootstrap band over seeds) on both x-axes
side by side; final success bars per task and agent with HASAC's multi-task policy rho^T."""

from __future__ import annotations

import math
import pathlib

import numpy as np

from . import stats
from .curves import AXES, AXIS_LABELS, Run, by_task_agent, curve, stack


def _setup():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def learning_curves(runs: list[Run], out: pathlib.Path) -> list[pathlib.Path]:
    plt = _setup()
    files = []
    for task, by_agent in by_task_agent(runs).items():
        for key, label in (("success", "evaluation success rate"), ("ret", "evaluation return")):
            fig, axes = plt.subplots(1, len(AXES), figsize=(6 * len(AXES), 4), sharey=True)
            for ax, axis in zip(axes, AXES):
                for agent, rs in sorted(by_agent.items()):
                    x, ys = stack([curve(r, task, axis) for r in rs], f"{task} {agent} ({axis})", key)
                    m, lo, hi = stats.band(ys)
                    ax.plot(x, m, label=f"{agent} (n={len(rs)})")
                    ax.fill_between(x, lo, hi, alpha=0.2)
                ax.set_xlabel(AXIS_LABELS[axis])
                ax.set_title(f"{task}: {axis} axis")
                ax.grid(alpha=0.3)
            axes[0].set_ylabel(f"{label} (mean, 95% bootstrap band)")
            axes[-1].legend(fontsize=8)
            fig.tight_layout()
            path = out / f"{task}_{'success' if key == 'success' else 'return'}.png"
            fig.savefig(path, dpi=100)
            plt.close(fig)
            files.append(path)
    return files


def fidelity_plot(task: str, rapier_arm: str) -> str:
    """The file name of a fidelity pair's plot (the stable-baselines3 pair keeps the name it had alone)."""
    return f"{task}_fidelity.png" if rapier_arm == "sb3" else f"{task}_fidelity_{rapier_arm}.png"


def fidelity_curves(by_agent: dict[str, list[Run]], task: str, pair: tuple[str, str], agent_name: str,
                    out: pathlib.Path) -> pathlib.Path:
    """One fidelity pair on one task: success and return curves of the agent on RapierWorld and on MuJoCo Meta-World
    (mean and 95 % bootstrap band over seeds)."""
    plt = _setup()
    fig, axes = plt.subplots(1, 2, figsize=(12, 4))
    for ax, (key, label) in zip(axes, (("success", "evaluation success rate"), ("ret", "evaluation return"))):
        for agent, name in zip(pair, ("RapierWorld", "MuJoCo Meta-World")):
            rs = by_agent[agent]
            x, ys = stack([curve(r, task, "task-local") for r in rs], f"{task} {agent}", key)
            m, lo, hi = stats.band(ys)
            ax.plot(x, m, label=f"{name} ({agent}, n={len(rs)})")
            ax.fill_between(x, lo, hi, alpha=0.2)
        ax.set_xlabel("env steps")
        ax.set_ylabel(f"{label} (mean, 95% bootstrap band)")
        ax.grid(alpha=0.3)
    axes[0].set_ylim(-0.02, 1.02)
    axes[0].set_title(f"{task}: {agent_name}, success")
    axes[1].set_title(f"{task}: {agent_name}, return")
    axes[1].legend(fontsize=8)
    fig.tight_layout()
    path = out / fidelity_plot(task, pair[0])
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path


def success_bars(runs: list[Run], finals: dict, out: pathlib.Path,
                 multi_task: dict[str, list[float]] | None = None) -> pathlib.Path:
    """``finals[task][group]`` = list of final success values (one per seed); ``multi_task[group]``, where given, the
    per-seed means over every task, drawn as one more cluster (the paper's figure of average success rates: the
    tasks and multi-task learning)."""
    plt = _setup()
    if multi_task:
        finals = {**finals, "mean over the tasks": multi_task}
    tasks = list(finals)
    groups = sorted({g for t in finals.values() for g in t})
    fig, ax = plt.subplots(figsize=(max(7, 2 * len(tasks)), 4))
    w = 0.8 / max(len(groups), 1)
    for gi, g in enumerate(groups):
        means, errs = [], []
        for task in tasks:
            e = stats.estimate(finals[task].get(g, []))
            m = e.value if math.isfinite(e.value) else 0.0
            means.append(m)
            errs.append((m - e.lo, e.hi - m) if math.isfinite(e.value) else (0.0, 0.0))
        ax.bar(np.arange(len(tasks)) + gi * w, means, w, yerr=np.array(errs).T, capsize=3, label=g)
    ax.set_xticks(np.arange(len(tasks)) + w * (len(groups) - 1) / 2, tasks)
    ax.set_ylim(0, 1.05)
    ax.set_ylabel("final evaluation success rate")
    ax.set_title("final success (mean, 95% bootstrap CI over seeds)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    path = out / "success_bars.png"
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
