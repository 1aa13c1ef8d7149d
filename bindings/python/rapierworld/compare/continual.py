"""Continual World's metrics of a task sequence (Wołczyk et al. 2021, "Continual World: A Robotic Benchmark For
Continual Reinforcement Learning", the field's reference for Meta-World sequences), from the runs' raw metrics.

- **Forward transfer** of an agent on task i: FT_i = (AUC_i − AUC_i^b) / (1 − AUC_i^b), where AUC_i is the normalized
  area under the agent's success curve over its budget on task i (every sample it used there, module stages included:
  the cumulative axis, so area / span of [i·B, (i + 1)·B]) and AUC_i^b the single-task reference's (SAC from scratch on
  task i, mean over its seeds). 0: as fast as learning from scratch; 1: solved from the first step; negative: slower.
  Undefined (NaN) where the reference is at 1 over its whole curve.
- **Forgetting** of HASAC's multi-task policy ρ^T on task i: its success on task i at the end of its training on task
  i (the last evaluation of ρ^T in that task's stage) minus its success on task i at the end of the sequence
  (evaluations.json). The last task has none: it ends the sequence.
- **Average performance** of ρ^T at the end: the mean over the tasks of its success after the sequence (the multi-task
  bar's "hasac ρ^T" row, :func:`results.multi_task_success`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import stats
from .curves import Run
from .schema import AGENT_KINDS, num

BASELINE = "sac"
RHO_T = "hyper_actor_task"  # the policy name of ρ^T in metrics.csv and evaluations.json


def forward_transfer(auc: float, reference_auc: float) -> float:
    """FT = (AUC − AUC_b) / (1 − AUC_b); NaN where the reference's AUC is 1 (nothing left to transfer)."""
    return (auc - reference_auc) / (1.0 - reference_auc) if reference_auc < 1.0 else math.nan


def forgetting(run: Run, task: str) -> float:
    """ρ^T's success on ``task`` at the end of its training there minus after the whole sequence (NaN for the last
    task or where either evaluation is missing)."""
    if run.index(task) == len(run.tasks) - 1:
        return math.nan
    stage = [r for r in run.task_rows(task) if r["phase"] == "task" and r["policy"] == RHO_T]
    end = run.outputs.get(f"{RHO_T}:{task}")
    if not stage or end is None:
        return math.nan
    return num(stage[-1]["eval_success_rate"]) - float(end["success_rate"])


@dataclass
class ContinualRow:
    """One agent on one task: forward transfer over seeds (mean [95 % CI]) and, for HASAC's ρ^T, forgetting."""
    task: str
    agent: str
    forward_transfer: stats.Estimate
    forgetting: stats.Estimate | None


def continual_rows(task: str, auc_success: dict[str, list[float]], runs: dict[str, list[Run]]) -> list[ContinualRow]:
    """Every non-reference agent's forward transfer on ``task`` from the per-run normalized success areas on the
    cumulative axis (``auc_success``: agent -> per run), and HASAC's forgetting from its sequence ``runs``."""
    reference = auc_success.get(BASELINE)
    if not reference:
        return []
    ref = float(np.mean(reference))
    rows = []
    for agent in sorted(a for a in auc_success if a != BASELINE):
        ft = stats.estimate([forward_transfer(a, ref) for a in auc_success[agent]])
        sequence = [r for r in runs.get(agent, []) if len(r.tasks) > 1 and AGENT_KINDS[agent].engine == "hasac"]
        forgot = [forgetting(r, task) for r in sequence if r.outputs]
        forgot = [f for f in forgot if math.isfinite(f)]
        rows.append(ContinualRow(task, agent, ft, stats.estimate(forgot) if forgot else None))
    return rows
