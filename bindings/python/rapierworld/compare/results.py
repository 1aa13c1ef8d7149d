"""What a study's report says, computed from its runs into typed results (report.py renders them through the
template report.md.j2; docs/reference/compare.md has the definitions). Every number here comes from the runs' metrics.csv and
evaluations.json, with the curve metrics of the Rust agents crate (metrics.py)."""

from __future__ import annotations

import json
import math
import pathlib
from dataclasses import asdict, dataclass, field

import numpy as np

from . import metrics, stats
from .continual import ContinualRow, continual_rows
from .curves import AXES, Run, by_task_agent, curve, load, module_end, stage_start
from .presets import budget_text
from .schema import AGENT_KINDS, PRIMARY_TASK, STUDY_RECORD, study_setup

BASELINE = "sac"  # transfer metrics and differences are against Rust SAC trained from scratch
# The fidelity comparison: the same SAC on RapierWorld and on MuJoCo Meta-World (docs/studies/fidelity.md), as pairs
# (RapierWorld arm, MuJoCo arm) of one agent: stable-baselines3's and the Rust one, and the Rust one on RapierWorld with
# contact-driven fingers (the drawer-close fix), with them on a compliant gripper base (the window-open fix), and with
# each finger split into claw and pad (the candidate fix of the window-close jam)
FIDELITY_PAIRS = (("sb3", "sb3-mujoco"), ("sac", "sac-mujoco"), ("sac-contact", "sac-mujoco"),
                  ("sac-compliant", "sac-mujoco"), ("sac-claws", "sac-mujoco"), ("sac-compliant-claws", "sac-mujoco"))
# The numbers the fidelity section compares, with the name each row has.
FIDELITY_ROWS = dict(final_success="final success", final_return="final return",
                     auc_success="mean success over the curve (AUC / span)", auc_return="mean return over the curve",
                     time_to_50="env steps to 50 % success", time_to_90="env steps to 90 % success",
                     held_90="evaluations at ≥ 90 % after the first")
# the rows defined only for the runs that reached the threshold (NaN for the others)
REACHED_ROWS = ("time_to_50", "time_to_90", "held_90")
# Below this many env steps per run, a run's wall clock is mostly start-up, random warm-up (no gradient steps)
# and evaluations: its env steps/s says nothing about training speed.
SPEED_MIN_STEPS = 50_000


def mean(values) -> float:
    """The mean of the finite values, NaN for none."""
    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.mean(v)) if v else math.nan


@dataclass
class Jumpstart:
    """A transferred policy's first evaluation minus SAC's mean step-0 evaluation."""
    success: float
    ret: float


@dataclass
class RunMetrics:
    """One run's numbers on one task."""
    seed: int
    wall_s: float
    steps_per_s: float
    axes: dict[str, metrics.CurveSummary]  # "task-local" and "cumulative"
    # HASAC's engine only: each module's end-of-phase evaluation, the jumpstarts, the transfer ratio
    modules: dict[str, dict] | None = None
    jumpstart_actor: Jumpstart | None = None
    jumpstart_rho_T: Jumpstart | None = None  # undefined on the first task and without hyper-actors
    transfer_ratio: float | None = None

    def __getitem__(self, axis: str) -> metrics.CurveSummary:
        return self.axes[axis]

    def to_json(self) -> dict:
        """report.json's per-run entry: the curve summaries under their axes' names, the rest beside them."""
        out = {axis: asdict(s) for axis, s in self.axes.items()}
        out.update(seed=self.seed, wall_s=self.wall_s, steps_per_s=self.steps_per_s)
        for key in ("modules", "jumpstart_actor", "jumpstart_rho_T", "transfer_ratio"):
            value = getattr(self, key)
            if value is not None:
                out[key] = asdict(value) if isinstance(value, Jumpstart) else value
        return out


def task_metrics(by_agent: dict[str, list[Run]], task: str) -> dict[str, list[RunMetrics]]:
    """Per agent, per run: the curve summaries on both axes, transfer and module numbers."""
    out: dict[str, list[RunMetrics]] = {}
    base_start = [curve(r, task, "task-local") for r in by_agent.get(BASELINE, [])]
    for agent, runs in by_agent.items():
        rows = []
        for r in runs:
            m = RunMetrics(seed=r.seed, wall_s=r.wall_s,
                           steps_per_s=r.steps * len(r.tasks) / r.wall_s if r.wall_s else math.nan,
                           axes={axis: metrics.summary(curve(r, task, axis)) for axis in AXES})
            if AGENT_KINDS[agent].engine == "hasac":
                local = curve(r, task, "task-local")
                m.modules = module_end(r, task)
                if base_start:
                    b_success = np.mean([c.success[0] for c in base_start])
                    b_ret = np.mean([c.ret[0] for c in base_start])
                    actor = stage_start(r, task, "task", "task_actor")
                    m.jumpstart_actor = Jumpstart(actor["success"] - b_success, actor["ret"] - b_ret)
                    rho = stage_start(r, task, "module:reach", "hyper_actor_task")
                    if rho is not None and r.index(task) > 0:
                        m.jumpstart_rho_T = Jumpstart(rho["success"] - b_success, rho["ret"] - b_ret)
                    # transfer ratio on the task-local axis, over the common span
                    b_area = np.mean([metrics.area(u.x, u.ret) for u in (metrics.until(c, local.x[-1])
                                                                         for c in base_start)])
                    m.transfer_ratio = metrics.transfer_ratio(local, b_area)
            rows.append(m)
        out[agent] = rows
    return out


def final_success(tm: dict[str, list[RunMetrics]]) -> dict[str, list[float]]:
    return {agent: [m["cumulative"].final_success for m in rows] for agent, rows in tm.items()}


@dataclass
class PrimaryRow:
    agent: str
    final_success: stats.Estimate
    iqm: float
    final_return: float
    difference: stats.Difference | None  # against SAC
    smallest_p: float | None


@dataclass
class AverageReward:
    """The paper's Table 2 cells of one agent: the runs' average rewards, and their mean, std, max and min."""
    agent: str
    values: list[float]

    @property
    def runs(self) -> int:
        return len(self.values)

    @property
    def mean(self) -> float:
        return float(np.mean(self.values))

    @property
    def std(self) -> float:
        return float(np.std(self.values, ddof=0))

    @property
    def max(self) -> float:
        return float(np.max(self.values))

    @property
    def min(self) -> float:
        return float(np.min(self.values))


@dataclass
class TaskRow:
    agent: str
    final_success: stats.Estimate
    final_iqm: stats.Estimate
    asymptotic_return: float
    # steps to 50 % / 90 % success per run (NaN: never), on each axis
    to_50: dict[str, list[float]]
    to_90: dict[str, list[float]]
    wall_s: float
    steps_per_s: float


@dataclass
class TransferRow:
    agent: str
    rho_success: stats.Estimate | None
    rho_return: stats.Estimate | None
    rho_missing: str  # why jumpstart ρ^T is undefined, where it is
    actor_success: stats.Estimate
    actor_return: stats.Estimate
    transfer_ratio: stats.Estimate
    reach: float     # the modules' own success at the end of their phases, mean over seeds
    pull_lever: float


@dataclass
class OutputRow:
    """One of HASAC's output policies on a task (evaluations.json), mean over seeds."""
    key: str
    success: float
    ret: float


@dataclass
class FidelityRow:
    key: str
    name: str
    digits: int
    arms: dict[str, list[float]]  # per arm, per run
    gap: stats.Difference | None   # RapierWorld − MuJoCo; None where a step count is undefined for some run
    only_reached: bool             # defined only for the runs that reached the threshold (REACHED_ROWS)


@dataclass
class Fidelity:
    pair: tuple[str, str]  # (RapierWorld arm, MuJoCo arm)
    rows: list[FidelityRow]
    n: tuple[int, int]
    smallest_p: float

    def to_json(self) -> dict:
        return dict(arms={a: {r.key: r.arms[a] for r in self.rows} for a in self.pair},
                    gaps={r.key: (asdict(r.gap) if r.gap else None) for r in self.rows}, n=self.n)


def fidelity(tm: dict[str, list[RunMetrics]], pair: tuple[str, str]) -> Fidelity | None:
    """An agent on RapierWorld against the same agent on MuJoCo Meta-World (``pair``), when both arms ran."""
    if not all(a in tm for a in pair):
        return None
    rows = []
    for key, name in FIDELITY_ROWS.items():
        arms = {a: [getattr(m["task-local"], key) for m in tm[a]] for a in pair}
        a, b = arms[pair[0]], arms[pair[1]]
        steps = key.startswith("time_to")
        # a gap in steps to a threshold, or in what is held after it, is only defined when every run of both arms
        # reached it (otherwise it would compare different subsets of seeds)
        reached = key in REACHED_ROWS
        gap = None if reached and not all(math.isfinite(v) for v in a + b) else stats.difference(a, b)
        digits = 0 if key in ("final_return", "auc_return") or steps else 2
        rows.append(FidelityRow(key, name, digits, arms, gap, reached))
    n = (len(tm[pair[0]]), len(tm[pair[1]]))
    return Fidelity(pair, rows, n, stats.smallest_p(*n))


# The sequence protocol's comparisons with SAC from scratch on each task, the paper's claims (reward, success, speed):
# column -> (axis, CurveSummary field, whether it is a step count to a threshold)
VS_SAC_COLUMNS = {
    "average reward": ("cumulative", "average_reward", False),
    "final success": ("cumulative", "final_success", False),
    "to 50 % (task-local)": ("task-local", "time_to_50", True),
    "to 90 % (task-local)": ("task-local", "time_to_90", True),
    "to 50 % (cumulative)": ("cumulative", "time_to_50", True),
    "to 90 % (cumulative)": ("cumulative", "time_to_90", True),
}


@dataclass
class VsSacRow:
    """One agent against SAC from scratch on one task: per column of VS_SAC_COLUMNS, mean(agent) − mean(SAC) with its
    interval and permutation p; None for a step count some run of either never reached (the means would be over
    different seeds)."""
    agent: str
    cells: dict[str, stats.Difference | None]


def vs_sac(tm: dict[str, list[RunMetrics]]) -> list[VsSacRow]:
    if BASELINE not in tm:
        return []
    rows = []
    for agent in sorted(a for a in tm if a != BASELINE):
        cells: dict[str, stats.Difference | None] = {}
        for column, (axis, key, steps) in VS_SAC_COLUMNS.items():
            a = [getattr(m[axis], key) for m in tm[agent]]
            b = [getattr(m[axis], key) for m in tm[BASELINE]]
            cells[column] = None if steps and not all(math.isfinite(v) for v in a + b) else stats.difference(a, b)
        rows.append(VsSacRow(agent, cells))
    return rows


@dataclass
class TaskResult:
    task: str
    metrics: dict[str, list[RunMetrics]]
    average_reward: list[AverageReward]
    rows: list[TaskRow]
    transfer: list[TransferRow]
    outputs: list[OutputRow]
    fidelity: list[Fidelity]  # one per pair of FIDELITY_PAIRS that ran
    vs_sac: list[VsSacRow] = field(default_factory=list)  # every other agent against SAC from scratch


def task_result(task: str, by_agent: dict[str, list[Run]]) -> TaskResult:
    tm = task_metrics(by_agent, task)
    agents = sorted(tm)
    average = [AverageReward(a, [m["cumulative"].average_reward for m in tm[a]]) for a in agents]
    rows = []
    for a in agents:
        ms = tm[a]
        s = [m["cumulative"].final_success for m in ms]
        rows.append(TaskRow(
            a, stats.estimate(s), stats.estimate(s, "iqm"), float(np.mean([m["cumulative"].asymptotic_return for m in ms])),
            {axis: [m[axis].time_to_50 for m in ms] for axis in AXES},
            {axis: [m[axis].time_to_90 for m in ms] for axis in AXES},
            float(np.mean([m.wall_s for m in ms])), float(np.mean([m.steps_per_s for m in ms]))))
    transfer = []
    for a in agents:
        ms = tm[a]
        if not ms or ms[0].jumpstart_actor is None:
            continue
        rho = [m.jumpstart_rho_T for m in ms if m.jumpstart_rho_T is not None]
        transfer.append(TransferRow(
            a, stats.estimate([j.success for j in rho]) if rho else None,
            stats.estimate([j.ret for j in rho]) if rho else None,
            "first task: ρ^T untrained" if AGENT_KINDS[a].hyper_actors else "no hyper-actors",
            stats.estimate([m.jumpstart_actor.success for m in ms]), stats.estimate([m.jumpstart_actor.ret for m in ms]),
            stats.estimate([m.transfer_ratio for m in ms]),
            mean(m.modules["reach"]["success"] for m in ms if "reach" in m.modules),
            mean(m.modules["pull-lever"]["success"] for m in ms if "pull-lever" in m.modules)))
    hasac = by_agent.get("hasac", [])
    keys = sorted({k for r in hasac for k in r.outputs if k.endswith(f":{task}")})
    outputs = []
    for key in keys:
        vals = [r.outputs[key] for r in hasac if key in r.outputs]
        outputs.append(OutputRow(key, float(np.mean([v["success_rate"] for v in vals])),
                                 float(np.mean([v["mean_return"] for v in vals]))))
    pairs = [f for f in (fidelity(tm, pair) for pair in FIDELITY_PAIRS) if f is not None]
    return TaskResult(task, tm, average, rows, transfer, outputs, pairs, vs_sac(tm))


@dataclass
class RhoTRow:
    task: str
    success: stats.Estimate
    ret: float


@dataclass
class StudyResult:
    name: str
    study: dict  # study.json (empty when the directory has none)
    runs: list[Run] = field(repr=False)
    tasks: list[str]
    agents: list[str]          # every agent that ran, sorted
    seeds_per_cell: list[int]  # the distinct numbers of seeds per agent and task
    by_task: dict[str, TaskResult]
    finals: dict[str, dict[str, list[float]]]  # task -> agent (and "hasac ρ^T") -> final success per run
    primary: list[PrimaryRow] | None           # the sequence protocol's primary endpoint, on PRIMARY_TASK
    rho_t: list[RhoTRow] | None                # HASAC's ρ^T on every task after a sequence run
    # the sequence protocol's multi-task success: agent (and "hasac ρ^T") -> per seed, the mean final success over
    # every task of the study (the paper's "multi-task learning" bar); None for the single protocol
    multi_task: dict[str, list[float]] | None = None
    # the sequence protocol's spread over seeds against SAC's (the paper's lower-variance claim): task -> rows
    spread: dict[str, list[SpreadRow]] | None = None
    # the sequence protocol's Continual World metrics (continual.py): task -> forward transfer and ρ^T's forgetting
    continual: dict[str, list[ContinualRow]] | None = None

    @property
    def has_sequence(self) -> bool:
        return self.rho_t is not None

    @property
    def fidelity_tasks(self) -> list[str]:
        return [t for t in self.tasks if self.by_task[t].fidelity]

    @property
    def budget(self) -> str:
        return budget_text(self.study)

    @property
    def speed_caution_steps(self) -> int | None:
        """The per-run budget when it is too small for env steps/s to say anything about training speed."""
        steps = max([self.study.get("steps") or 0, *(self.study.get("task_steps") or {}).values()])
        return steps if self.study and steps < SPEED_MIN_STEPS else None

    def to_json(self) -> dict:
        out: dict = {t: {a: [m.to_json() for m in ms] for a, ms in r.metrics.items()} for t, r in self.by_task.items()}
        if self.fidelity_tasks:
            out["fidelity"] = {t: {f.pair[0]: f.to_json() for f in self.by_task[t].fidelity} for t in self.fidelity_tasks}
        return out


@dataclass
class SpreadRow:
    """One agent's spread over seeds on one task against SAC's: of the final success, and of the paper's average
    reward."""
    agent: str
    final_success: stats.Spread
    average_reward: stats.Spread


def spread_rows(result: TaskResult, fs: dict[str, list[float]]) -> list[SpreadRow]:
    """``fs``: the task's final success per agent (StudyResult.finals' entry, computed once; its "hasac ρ^T" has no
    curve, so no average reward, and is left out)."""
    avg = {a.agent: a.values for a in result.average_reward}
    return [SpreadRow(a, stats.spread(fs[a], fs[BASELINE]), stats.spread(avg[a], avg[BASELINE]))
            for a in sorted(avg) if a != BASELINE and BASELINE in avg]


def multi_task_success(by_task: dict[str, TaskResult], seq: list[Run]) -> dict[str, list[float]]:
    """Per agent, one value per seed: the mean of its final success over every task (only seeds that ran them all;
    the paper's "multi-task learning" bar, its Figure of average success rates); for HASAC's ρ^T, per sequence run,
    the mean of its success on every task after the sequence."""
    tasks = list(by_task)
    per: dict[str, dict[int, dict[str, float]]] = {}
    for task, result in by_task.items():
        for agent, ms in result.metrics.items():
            for m in ms:
                per.setdefault(agent, {}).setdefault(m.seed, {})[task] = m["cumulative"].final_success
    out = {agent: [float(np.mean(list(v.values()))) for _, v in sorted(seeds.items()) if len(v) == len(tasks)]
           for agent, seeds in sorted(per.items())}
    rho = [[r.outputs[f"hyper_actor_task:{t}"]["success_rate"] for t in tasks] for r in sorted(seq, key=lambda r: r.seed)
           if all(f"hyper_actor_task:{t}" in r.outputs for t in tasks)]
    if rho:
        out["hasac ρ^T"] = [float(np.mean(v)) for v in rho]
    return out


def primary(tm: dict[str, list[RunMetrics]]) -> list[PrimaryRow]:
    fs = final_success(tm)
    rows = []
    for agent in sorted(fs):
        d = stats.difference(fs[agent], fs[BASELINE]) if agent != BASELINE and BASELINE in fs else None
        rows.append(PrimaryRow(agent, stats.estimate(fs[agent]), stats.iqm(fs[agent]),
                               float(np.mean([m["cumulative"].final_return for m in tm[agent]])), d,
                               stats.smallest_p(d.n_a, d.n_b) if d else None))
    return rows


def study_result(out: pathlib.Path) -> StudyResult:
    """Every number of a study's report, from the complete runs under ``out``."""
    runs = load(out)
    if not runs:
        raise FileNotFoundError(f"no complete runs under {out}")
    study = study_setup(json.loads((out / STUDY_RECORD).read_text())) if (out / STUDY_RECORD).exists() else {}
    data = by_task_agent(runs)
    tasks = [t for t in study.get("tasks", []) if t in data] + [t for t in data if t not in study.get("tasks", [])]
    by_task = {task: task_result(task, data[task]) for task in tasks}
    finals = {task: final_success(by_task[task].metrics) for task in tasks}
    seq = [r for r in runs if r.agent == "hasac" and len(r.tasks) > 1]
    rho_t = None
    if seq:
        rho_t = []
        for task in tasks:
            vals = [r.outputs[f"hyper_actor_task:{task}"] for r in seq if f"hyper_actor_task:{task}" in r.outputs]
            if vals:
                finals[task]["hasac ρ^T"] = [v["success_rate"] for v in vals]
            rho_t.append(RhoTRow(task, stats.estimate([v["success_rate"] for v in vals]),
                                 mean(v["mean_return"] for v in vals)))
    prim = (primary(by_task[PRIMARY_TASK].metrics) if PRIMARY_TASK in by_task and study.get("protocol") == "sequence"
            else None)
    sequence = study.get("protocol") == "sequence"
    multi = multi_task_success(by_task, seq) if sequence and len(tasks) > 1 else None
    spread = {task: spread_rows(by_task[task], finals[task]) for task in tasks} if sequence else None
    continual = ({task: continual_rows(task, {a: [m["cumulative"].auc_success for m in ms]
                                              for a, ms in by_task[task].metrics.items()}, data[task])
                  for task in tasks} if sequence else None)
    n = sorted({len(rs) for t in data.values() for rs in t.values()})
    return StudyResult(out.name, study, runs, tasks, sorted({r.agent for r in runs}), n, by_task, finals, prim, rho_t,
                       multi, spread, continual)
