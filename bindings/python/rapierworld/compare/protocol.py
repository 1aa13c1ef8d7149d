"""A study's pre-registered endpoints and comparisons, where its preset names them (``final_window``, the number of
last evaluations the primary endpoint averages, and ``comparisons``, the primary family of arm pairs; the protocol of
docs/studies/sequence-learned.md):

- **final success** of a run on a task: the mean success over the task's last ``final_window`` evaluations on the
  cumulative axis (every step once), and per seed its mean over the study's tasks (the **mean final success**);
- **env steps to 90 %** on the cumulative axis, a run that never gets there counted at its task's end plus one
  evaluation interval (slower than any success);
- the paper's **average reward**, from the report's curve summaries, on both axes.

Every comparison is a difference of means (``stats.difference``: bootstrap interval, exact permutation p). The
primary family (each pair on the mean final success) is Holm-corrected as one family; each secondary family (one pair
on one endpoint over the tasks) on its own. ``claimed`` is the corrected p below ``ALPHA``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
from statsmodels.stats.multitest import multipletests

from . import metrics, stats
from .curves import Curve, Run, curve
from .results import StudyResult
from .schema import RUN_RECORD

ALPHA = 0.05
PRIMARY_SCOPE = "mean over the tasks"
# The secondary families of steps to 90 % and of the average reward (the protocol's): (a, b) pairs
SPEED_PAIRS = (("hasac", "sac"), ("hasac", "hasac-single"))
REWARD_PAIRS = (("hasac", "sac"),)


@dataclass
class Test:
    """One pre-registered comparison: arm ``a`` minus arm ``b`` on ``endpoint`` over ``scope`` (a task, or the
    mean over the tasks), with its Holm-corrected p within its family."""
    a: str
    b: str
    endpoint: str
    scope: str
    diff: stats.Difference
    p_holm: float

    @property
    def claimed(self) -> bool:
        return math.isfinite(self.p_holm) and self.p_holm < ALPHA


@dataclass
class ProtocolResult:
    window: int
    primary: list[Test]           # the primary family: each pair on the mean final success
    per_task: list[Test]          # each pair on each task's final success (a family per pair)
    speed: list[Test]             # SPEED_PAIRS on each task's env steps to 90 % (a family per pair)
    reward: list[Test]            # REWARD_PAIRS on each task's average reward, per axis (a family per pair and axis)
    most_on_drawer_close: bool | None  # the "most on drawer-close" claim's test (None without hasac and sac)
    isa: dict[str, dict[str, int]]     # arm -> instruction set -> complete runs

    @staticmethod
    def rows(tests: list[Test]) -> list[tuple[str, str, str, list[Test]]]:
        """Per-task tests as table rows: (a, b, endpoint, the tests in task order), one row per family."""
        out: dict[tuple[str, str, str], list[Test]] = {}
        for t in tests:
            out.setdefault((t.a, t.b, t.endpoint), []).append(t)
        return [(a, b, e, ts) for (a, b, e), ts in out.items()]


def final_window_success(c: Curve, window: int) -> float:
    """The mean success over a curve's last ``window`` evaluations, each step once."""
    once = metrics.each_step_once(c)
    return float(np.mean(once.success[-window:]))


def censored_time_to_90(c: Curve, eval_every: int) -> float:
    """The first step at ≥ 0.9 success, or the curve's end plus one evaluation interval if it never gets there."""
    t = metrics.time_to(c, 0.9)
    return t if math.isfinite(t) else float(c.x[-1] + eval_every)


def holm(tests: list[Test]) -> list[Test]:
    """``tests`` with their p corrected by Holm's step-down as one family (tests without a p keep NaN)."""
    finite = [k for k, t in enumerate(tests) if math.isfinite(t.diff.p)]
    if finite:
        corrected = multipletests([tests[k].diff.p for k in finite], alpha=ALPHA, method="holm")[1]
        for k, p in zip(finite, corrected):
            tests[k].p_holm = float(p)
    return tests


def instruction_set(run: Run) -> str:
    """The widest SIMD set of the run's CPU (run.json's machine.cpu), as gemm picks its kernels."""
    try:
        simd = json.loads((run.dir / RUN_RECORD).read_text())["machine"]["cpu"].get("simd", [])
    except (OSError, KeyError, ValueError):
        return "unknown"
    return "avx512" if "avx512f" in simd else "avx2" if "avx2" in simd else "other" if simd else "unknown"


def protocol_result(result: StudyResult, data: dict[str, dict[str, list[Run]]]) -> ProtocolResult | None:
    """The pre-registered analysis of a study whose study.json names ``final_window`` and ``comparisons``; None for
    any other. ``data``: the complete runs by task and agent (curves.by_task_agent)."""
    study = result.study
    window, pairs = study.get("final_window"), [tuple(p) for p in study.get("comparisons") or []]
    if not window or not pairs:
        return None
    tasks, every = result.tasks, study.get("eval_every", 0)
    finals: dict[str, dict[str, dict[int, float]]] = {}
    speed: dict[str, dict[str, dict[int, float]]] = {}
    for task in tasks:
        for agent, runs in data[task].items():
            cs = {r.seed: curve(r, task, "cumulative") for r in runs}
            finals.setdefault(agent, {})[task] = {s: final_window_success(c, window) for s, c in cs.items()}
            speed.setdefault(agent, {})[task] = {s: censored_time_to_90(c, every) for s, c in cs.items()}

    def values(table: dict, agent: str, task: str) -> list[float]:
        return [v for _, v in sorted(table.get(agent, {}).get(task, {}).items())]

    def mean_over_tasks(agent: str) -> list[float]:
        seeds = set.intersection(*(set(finals.get(agent, {}).get(t, {})) for t in tasks)) if tasks else set()
        return [float(np.mean([finals[agent][t][s] for t in tasks])) for s in sorted(seeds)]

    def test(a, b, endpoint, scope, xa, xb) -> Test:
        return Test(a, b, endpoint, scope, stats.difference(xa, xb), math.nan)

    primary = holm([test(a, b, "final success", PRIMARY_SCOPE, mean_over_tasks(a), mean_over_tasks(b)) for a, b in pairs])
    per_task = [t for a, b in pairs for t in holm([test(a, b, "final success", task, values(finals, a, task),
                                                        values(finals, b, task)) for task in tasks])]
    present = set(finals)
    speed_tests = [t for a, b in SPEED_PAIRS if {a, b} <= present
                   for t in holm([test(a, b, "env steps to 90 % (cumulative)", task, values(speed, a, task),
                                       values(speed, b, task)) for task in tasks])]
    reward_tests = []
    for a, b in REWARD_PAIRS:
        if not {a, b} <= present:
            continue
        for axis in ("cumulative", "task-local"):
            family = []
            for task in tasks:
                ms = result.by_task[task].metrics
                family.append(test(a, b, f"average reward ({axis})", task,
                                   [m[axis].average_reward for m in sorted(ms[a], key=lambda m: m.seed)],
                                   [m[axis].average_reward for m in sorted(ms[b], key=lambda m: m.seed)]))
            reward_tests += holm(family)
    most = None
    hs = [t for t in per_task if (t.a, t.b) == ("hasac", "sac")]
    if hs and "drawer-close" in tasks:
        dc = next(t for t in hs if t.scope == "drawer-close")
        most = dc.claimed and all(dc.diff.value >= t.diff.value for t in hs)
    isa: dict[str, dict[str, int]] = {}
    for r in result.runs:
        counts, key = isa.setdefault(r.agent, {}), instruction_set(r)
        counts[key] = counts.get(key, 0) + 1
    return ProtocolResult(window, primary, per_task, speed_tests, reward_tests, most, isa)
