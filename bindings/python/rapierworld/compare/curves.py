"""Runs on disk, and the learning curves read out of them on the comparison's two x-axes.

- ``task-local``: env steps on the target task itself. A from-scratch agent's x is its step; for HASAC and the
  curriculum ablation x = 0 is the start of task i's task stage, and everything before (earlier tasks, task i's
  modules) counts as pretraining (the target-task view of Taylor & Stone 2009). Only the task stage is on this axis.
- ``cumulative``: every env step the agent has taken, from the start of its run. A from-scratch agent's x is its step
  on the task; a sequence run's x on task i is i · B + its step within task i (B the per-task budget, modules
  included), so earlier tasks are counted. In the single protocol (a one-task sequence) it is the step within the task.

Every run's evaluations of one (task, agent) must lie on one grid: :func:`stack` fails loudly otherwise.
"""

from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass, field

import numpy as np

from .schema import AGENT_KINDS, RUN_FILES, RUN_RECORD, SEQUENCE_DIR, curve_policy, num, read_csv

AXES = ("task-local", "cumulative")
AXIS_LABELS = {
    "task-local": "task-local env steps (earlier tasks and modules = pretraining)",
    "cumulative": "cumulative env steps (every sample counted, earlier tasks included)",
}


@dataclass
class Run:
    """One complete run: a from-scratch run of one task, or one sequence run over several tasks."""
    agent: str
    seed: int
    tasks: list[str]
    steps: int                     # env-step budget per task
    rows: list[dict]
    wall_s: float
    dir: pathlib.Path
    outputs: dict = field(default_factory=dict)  # HASAC's evaluations.json: name -> result

    def task_rows(self, task: str) -> list[dict]:
        return [r for r in self.rows if r["task"] == task]

    def index(self, task: str) -> int:
        return self.tasks.index(task)


@dataclass
class Curve:
    x: np.ndarray
    success: np.ndarray
    ret: np.ndarray
    first: np.ndarray

    def __len__(self) -> int:
        return len(self.x)


def is_complete(d: pathlib.Path) -> bool:
    try:
        return bool(json.loads((d / RUN_RECORD).read_text()).get("complete", False))
    except (OSError, ValueError):
        return False


def load(out: pathlib.Path) -> list[Run]:
    """Every complete run under ``out`` (``<task>/<agent>/seed<k>`` and ``sequence/<agent>/seed<k>``)."""
    if not out.is_dir():
        raise FileNotFoundError(f"{out} is not a results directory (run `python -m rapierworld.compare run` first)")
    runs = []
    for run_json in sorted(out.glob("*/*/seed*/run.json")):
        d = run_json.parent
        if not is_complete(d):
            continue
        rec = json.loads(run_json.read_text())
        rows = read_csv(d / RUN_FILES["metrics"])
        tasks = rec["tasks"] if d.parent.parent.name == SEQUENCE_DIR else [d.parent.parent.name]
        outputs = {}
        if (d / RUN_FILES["evaluations"]).exists():
            outputs = dict(json.loads((d / RUN_FILES["evaluations"]).read_text()))
        runs.append(Run(agent=d.parent.name, seed=int(d.name[4:]), tasks=tasks, steps=int(rec["steps"]), rows=rows,
                        wall_s=float(rec.get("wall_s") or num(rows[-1]["wall_s"])), dir=d, outputs=outputs))
    return runs


def _curve(rows: list[dict], x: list[float]) -> Curve:
    return Curve(np.asarray(x, dtype=float), np.array([num(r["eval_success_rate"]) for r in rows]),
                 np.array([num(r["eval_return"]) for r in rows]), np.array([num(r["eval_first_success"]) for r in rows]))


def curve(run: Run, task: str, axis: str, policy: str | None = None) -> Curve:
    """The run's learning curve on ``task`` along ``axis``: its curve policy in each stage (schema.curve_policy),
    or ``policy`` where given (e.g. "hyper_actor_task")."""
    if axis not in AXES:
        raise ValueError(f"unknown axis {axis!r}: expected one of {AXES}")
    rows = run.task_rows(task)
    sequential = AGENT_KINDS[run.agent].engine == "hasac"
    pick = [r for r in rows if r["policy"] == (policy or curve_policy(run.agent, r["phase"]))]
    if axis == "task-local":
        if sequential:
            pick = [r for r in pick if r["phase"] == "task"]
            start = min((int(r["step"]) for r in pick), default=0)
            return _curve(pick, [int(r["step"]) - start for r in pick])
        return _curve(pick, [int(r["step"]) for r in pick])
    offset = run.index(task) * run.steps
    return _curve(pick, [offset + int(r["step"]) for r in pick])


def module_end(run: Run, task: str) -> dict[str, dict]:
    """Each module's own success and return on its module env at the end of its phase (policy module_actor)."""
    out = {}
    for module in ("reach", "pull-lever"):
        rows = [r for r in run.task_rows(task) if r["phase"] == f"module:{module}" and r["policy"] == "module_actor"]
        if rows:
            out[module] = dict(success=num(rows[-1]["eval_success_rate"]), ret=num(rows[-1]["eval_return"]),
                               step=int(rows[-1]["step"]))
    return out


def stage_start(run: Run, task: str, phase: str, policy: str) -> dict | None:
    """The evaluation of ``policy`` at the start of ``phase`` on ``task`` (a jumpstart point)."""
    for r in run.task_rows(task):
        if r["phase"] == phase and r["policy"] == policy:
            return dict(success=num(r["eval_success_rate"]), ret=num(r["eval_return"]), step=int(r["step"]))
    return None


def stack(curves: list[Curve], what: str, key: str) -> tuple[np.ndarray, np.ndarray]:
    """(x, values[seed, point]) of several runs' curves; raises if their evaluation grids differ."""
    if not curves:
        raise ValueError(f"{what}: no runs")
    x = curves[0].x
    for i, c in enumerate(curves[1:], 1):
        if len(c.x) != len(x) or not np.array_equal(c.x, x):
            raise ValueError(f"{what}: run {i} evaluates at {len(c.x)} points {c.x[:6].tolist()}..., run 0 at "
                             f"{len(x)} points {x[:6].tolist()}...: the evaluation grids differ (same steps, "
                             "eval_every and module budgets needed)")
    return x, np.stack([getattr(c, key) for c in curves])


def by_task_agent(runs: list[Run]) -> dict[str, dict[str, list[Run]]]:
    """{task: {agent: [runs]}}, tasks in the sequence order of the study."""
    out: dict[str, dict[str, list[Run]]] = {}
    for run in sorted(runs, key=lambda r: (r.agent, r.seed)):
        for task in run.tasks:
            out.setdefault(task, {}).setdefault(run.agent, []).append(run)
    return out
