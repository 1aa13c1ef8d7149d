"""report.md and report.json of a study, every number computed from the runs' metrics.csv and evaluations.json
(docs/compare.md has the definitions)."""

from __future__ import annotations

import json
import math
import pathlib

import numpy as np

from . import metrics, plots, stats
from .curves import AXES, Run, by_task_agent, curve, load, module_end, stage_start
from .schema import AGENT_KINDS, PRIMARY_TASK, net_arch, shape_label

BASELINE = "sac"  # transfer metrics and differences are against Rust SAC trained from scratch
# The fidelity comparison: the same stable-baselines3 SAC on RapierWorld and on MuJoCo Meta-World (docs/fidelity.md)
FIDELITY_ARMS = ("sb3", "sb3-mujoco")


def _f(x: float, digits: int = 2) -> str:
    return f"{x:.{digits}f}" if x is not None and math.isfinite(x) else "-"


def _json(x):
    """report.json: dataclasses (estimates, differences) as dicts, numpy numbers as floats."""
    return x.__dict__ if hasattr(x, "__dict__") else float(x)


def _mean(values) -> float:
    """The mean, NaN (printed "-") for no values."""
    v = [x for x in values if x is not None and math.isfinite(x)]
    return float(np.mean(v)) if v else math.nan


def _steps(values: list[float]) -> str:
    """Mean of the runs that reached a threshold, and how many did."""
    hit = [v for v in values if math.isfinite(v)]
    return f"{np.mean(hit):.0f} ({len(hit)}/{len(values)})" if hit else f"never (0/{len(values)})"


def task_metrics(by_agent: dict[str, list[Run]], task: str) -> dict:
    """Per agent, per run: the curve summaries on both axes, transfer and module numbers."""
    out: dict = {}
    base = by_agent.get(BASELINE, [])
    base_start = [curve(r, task, "task-local") for r in base]
    for agent, runs in by_agent.items():
        rows = []
        for r in runs:
            m = {axis: metrics.summary(curve(r, task, axis)) for axis in AXES}
            m["seed"] = r.seed
            m["wall_s"] = r.wall_s
            m["steps_per_s"] = r.steps * len(r.tasks) / r.wall_s if r.wall_s else math.nan
            if AGENT_KINDS[agent].engine == "hasac":
                local = curve(r, task, "task-local")
                m["modules"] = module_end(r, task)
                if base_start:
                    b_success = np.mean([c.success[0] for c in base_start])
                    b_ret = np.mean([c.ret[0] for c in base_start])
                    actor = stage_start(r, task, "task", "task_actor")
                    m["jumpstart_actor"] = dict(success=actor["success"] - b_success, ret=actor["ret"] - b_ret)
                    rho = stage_start(r, task, "module:reach", "hyper_actor_task")
                    if rho is not None and r.index(task) > 0:
                        m["jumpstart_rho_T"] = dict(success=rho["success"] - b_success, ret=rho["ret"] - b_ret)
                    # transfer ratio on the task-local axis, over the common span
                    b_area = np.mean([metrics.area(u.x, u.ret) for u in (metrics.until(c, local.x[-1]) for c in base_start)])
                    m["transfer_ratio"] = metrics.transfer_ratio(local, b_area)
            rows.append(m)
        out[agent] = rows
    return out


def final_success(tm: dict) -> dict[str, list[float]]:
    return {agent: [m["cumulative"]["final_success"] for m in rows] for agent, rows in tm.items()}


def primary_section(tm: dict, task: str) -> list[str]:
    fs = final_success(tm)
    fr = {agent: [m["cumulative"]["final_return"] for m in rows] for agent, rows in tm.items()}
    lines = [f"## Primary endpoint: {task}", "",
             f"The paper claims HASAC beats SAC most on {task}, the last task of the sequence. The primary endpoint is "
             f"the final evaluation success on {task} at the end of its per-task budget (HASAC: its task actor after "
             "the task stage), compared with Rust SAC trained on it from scratch. Difference = mean(agent) − "
             "mean(SAC) with a 95 % bootstrap interval and an exact two-sided permutation p-value (the smallest "
             "p-value these sample sizes allow is given beside it).", "",
             "| agent | n | final success, mean [95% CI] | IQM | final return | difference vs SAC (success) | "
             "smallest attainable p |", "|---|---|---|---|---|---|---|"]
    for agent in sorted(fs):
        e = stats.estimate(fs[agent])
        d = stats.difference(fs[agent], fs.get(BASELINE, [])) if agent != BASELINE and BASELINE in fs else None
        lines.append(f"| {agent} | {e.n} | {e.fmt()} | {_f(stats.iqm(fs[agent]))} | {_f(np.mean(fr[agent]), 1)} | "
                     f"{d.fmt() if d else '-'} | {_f(stats.smallest_p(d.n_a, d.n_b)) if d else '-'} |")
    return lines + [""]


def task_section(task: str, tm: dict, runs: dict[str, list[Run]]) -> list[str]:
    lines = [f"## {task}", "", "Average reward (the paper's Table 2 layout: per run, the mean evaluation return of its "
             "curve over all its evaluations of this task, modules included; then mean, std, max, min over seeds):", "",
             "| agent | runs | mean | std | max | min |", "|---|---|---|---|---|---|"]
    for agent, ms in sorted(tm.items()):
        v = np.array([m["cumulative"]["average_reward"] for m in ms])
        lines.append(f"| {agent} | {len(v)} | {v.mean():.2f} | {v.std(ddof=0):.2f} | {v.max():.2f} | {v.min():.2f} |")
    lines += ["", "Final success, and steps to 50 % / 90 % success on both axes (mean over the runs that reached it, "
              "with how many did); wall-clock and env steps/s are per run (a sequence run: all its tasks), "
              "evaluations included:", "",
              "| agent | final success [95% CI] | IQM [95% CI] | asymptotic return | to 50% (task-local) | "
              "to 50% (cumulative) | to 90% (task-local) | to 90% (cumulative) | run wall-clock s | run env steps/s |",
              "|---|---|---|---|---|---|---|---|---|---|"]
    for agent, ms in sorted(tm.items()):
        s = [m["cumulative"]["final_success"] for m in ms]
        lines.append(
            f"| {agent} | {stats.estimate(s).fmt()} | {stats.estimate(s, 'iqm').fmt()} | "
            f"{_f(np.mean([m['cumulative']['asymptotic_return'] for m in ms]), 1)} | "
            f"{_steps([m['task-local']['time_to_50'] for m in ms])} | {_steps([m['cumulative']['time_to_50'] for m in ms])} | "
            f"{_steps([m['task-local']['time_to_90'] for m in ms])} | {_steps([m['cumulative']['time_to_90'] for m in ms])} | "
            f"{np.mean([m['wall_s'] for m in ms]):.0f} | {np.mean([m['steps_per_s'] for m in ms]):.0f} |")
    transfer = {a: ms for a, ms in tm.items() if ms and "jumpstart_actor" in ms[0]}
    if transfer:
        lines += ["", "Transfer against Rust SAC from scratch (Taylor & Stone 2009), on the task-local axis: jumpstart "
                  "= the transferred policy's first evaluation minus SAC's step-0 mean (ρ^T: trained on the tasks "
                  "before this one, evaluated at this task's start; actor: the actor handed to the task stage, at its "
                  "start); transfer ratio = area under the return curve ÷ SAC's mean area over the same span:", "",
                  "| agent | jumpstart ρ^T (success) | jumpstart ρ^T (return) | jumpstart actor (success) | "
                  "jumpstart actor (return) | transfer ratio [95% CI] |", "|---|---|---|---|---|---|"]
        for agent, ms in sorted(transfer.items()):
            rho = [m["jumpstart_rho_T"] for m in ms if "jumpstart_rho_T" in m]
            why = "no hyper-actors" if agent == "curriculum" else "first task: ρ^T untrained"
            rho_s = stats.estimate([j["success"] for j in rho]).fmt() if rho else f"- ({why})"
            rho_r = stats.estimate([j["ret"] for j in rho]).fmt(0) if rho else "-"
            lines.append(f"| {agent} | {rho_s} | {rho_r} | "
                         f"{stats.estimate([m['jumpstart_actor']['success'] for m in ms]).fmt()} | "
                         f"{stats.estimate([m['jumpstart_actor']['ret'] for m in ms]).fmt(0)} | "
                         f"{stats.estimate([m['transfer_ratio'] for m in ms]).fmt()} |")
        lines += ["", "Each module's own success on its module env at the end of its phase (the module's actor, "
                  "deterministic; mean over seeds):", "", "| agent | reach | pull-lever |", "|---|---|---|"]
        for agent, ms in sorted(transfer.items()):
            cells = [_f(_mean([m["modules"][mod]["success"] for m in ms if mod in m["modules"]]))
                     for mod in ("reach", "pull-lever")]
            lines.append(f"| {agent} | {cells[0]} | {cells[1]} |")
    hasac = runs.get("hasac", [])
    keys = sorted({k for r in hasac for k in r.outputs if k.endswith(f":{task}")})
    if keys:
        lines += ["", "HASAC's output policies on this task (final evaluations, evaluations.json; mean over seeds):", "",
                  "| policy | success | return |", "|---|---|---|"]
        for key in keys:
            vals = [r.outputs[key] for r in hasac if key in r.outputs]
            lines.append(f"| {key} | {np.mean([v['success_rate'] for v in vals]):.2f} | "
                         f"{np.mean([v['mean_return'] for v in vals]):.1f} |")
    return lines + [""]


def _reached(values: list[float]) -> str:
    """The runs' steps to a threshold: mean [95% CI] over the runs that reached it, with how many did."""
    hit = [v for v in values if math.isfinite(v)]
    return f"{stats.estimate(hit).fmt(0)} ({len(hit)}/{len(values)})" if hit else f"never (0/{len(values)})"


def fidelity_metrics(tm: dict) -> dict:
    """Per fidelity arm: the per-run numbers the fidelity section compares; and the gaps (RapierWorld − MuJoCo)."""
    keys = ("final_success", "final_return", "auc_success", "auc_return", "time_to_50", "time_to_90")
    arms = {a: {k: [m["task-local"][k] for m in tm[a]] for k in keys} for a in FIDELITY_ARMS}
    gaps = {}
    for k in keys:
        a, b = arms["sb3"][k], arms["sb3-mujoco"][k]
        # a gap in steps to a threshold is only defined when every run of both arms reached it
        if k.startswith("time_to") and not all(math.isfinite(v) for v in a + b):
            gaps[k] = None
        else:
            gaps[k] = stats.difference(a, b)
    return dict(arms=arms, gaps=gaps, n=tuple(len(tm[a]) for a in FIDELITY_ARMS))


def fidelity_section(task: str, tm: dict) -> list[str]:
    """stable-baselines3 SAC on RapierWorld against the same agent on MuJoCo Meta-World, through both MT1 entries."""
    if not all(a in tm for a in FIDELITY_ARMS):
        return []
    f = fidelity_metrics(tm)
    arms, gaps = f["arms"], f["gaps"]
    lines = [f"### Fidelity on {task}: RapierWorld (`sb3`) vs MuJoCo Meta-World (`sb3-mujoco`)", "",
             "The same stable-baselines3 SAC, hyperparameters and seeds on both simulators, through their MT1 entry "
             "points (the same 50 task vectors per seed, drawn in the same order; evaluation on the same task "
             "vectors). Steps to a threshold: mean [95% CI] over the runs that reached it, with how many did. Gap = "
             "mean(RapierWorld) − mean(MuJoCo), 95 % bootstrap interval and exact permutation p-value "
             f"(smallest attainable p with {f['n'][0]} vs {f['n'][1]} seeds: "
             f"{_f(stats.smallest_p(*f['n']))}); a gap in steps needs every run of both arms to reach the threshold.",
             "", "| | RapierWorld (sb3) | MuJoCo (sb3-mujoco) | gap RapierWorld − MuJoCo |", "|---|---|---|---|"]
    names = dict(final_success="final success", final_return="final return", auc_success="mean success over the "
                 "curve (AUC / span)", auc_return="mean return over the curve", time_to_50="env steps to 50 % success",
                 time_to_90="env steps to 90 % success")
    for key, name in names.items():
        digits = 0 if key in ("final_return", "auc_return") or key.startswith("time_to") else 2
        if key.startswith("time_to"):
            cells = [_reached(arms[a][key]) for a in FIDELITY_ARMS]
        else:
            cells = [stats.estimate(arms[a][key]).fmt(digits) for a in FIDELITY_ARMS]
        gap = gaps[key]
        lines.append(f"| {name} | {cells[0]} | {cells[1]} | {gap.fmt(digits) if gap else '- (not every run reached it)'} |")
    return lines + ["", f"![{task} fidelity](plots/{task}_fidelity.png)", ""]


def rho_t_section(runs: list[Run], tasks: list[str]) -> list[str]:
    seq = [r for r in runs if r.agent == "hasac" and len(r.tasks) > 1]
    if not seq:
        return []
    lines = ["## ρ^T on every task (the multi-task policy at the end of the sequence)", "",
             "HASAC's Hyper-Actor-Task after the whole sequence, evaluated on each task (the paper's multi-task bar), "
             "against each task's own final success of Rust SAC from scratch:", "",
             "| task | ρ^T success [95% CI] | ρ^T return | n |", "|---|---|---|---|"]
    for task in tasks:
        vals = [r.outputs[f"hyper_actor_task:{task}"] for r in seq if f"hyper_actor_task:{task}" in r.outputs]
        e = stats.estimate([v["success_rate"] for v in vals])
        lines.append(f"| {task} | {e.fmt()} | {_f(_mean([v['mean_return'] for v in vals]), 1)} | {e.n} |")
    return lines + [""]


# Below this many env steps per run, a run's wall clock is mostly start-up, random warm-up (no gradient steps)
# and evaluations: its env steps/s says nothing about training speed.
SPEED_MIN_STEPS = 50_000


def speed_caution(study: dict) -> list[str]:
    """The caution printed above small studies' env steps/s columns."""
    steps = max([study.get("steps") or 0, *(study.get("task_steps") or {}).values()])
    if not study or steps >= SPEED_MIN_STEPS:
        return []
    return [f"Caution: at {steps} env steps per run the env steps/s columns are dominated by start-up, the random "
            "warm-up (no gradient steps) and evaluations, and the agents' warm-ups differ: they are no speed "
            "comparison. Training speed is measured by `make bench-train` (docs/benchmarks.md).", ""]


def budget(study: dict) -> str:
    per_task = study.get("task_steps") or {}
    if per_task:
        return "env steps per run: " + ", ".join(f"{t} {n}" for t, n in per_task.items())
    return f"{study.get('steps')} env steps per run and task"


def write(out: pathlib.Path) -> tuple[pathlib.Path, list[pathlib.Path]]:
    runs = load(out)
    if not runs:
        raise FileNotFoundError(f"no complete runs under {out}")
    study = json.loads((out / "study.json").read_text()) if (out / "study.json").exists() else {}
    data = by_task_agent(runs)
    tasks = [t for t in study.get("tasks", []) if t in data] + [t for t in data if t not in study.get("tasks", [])]
    pdir = out / "plots"
    pdir.mkdir(exist_ok=True)
    files = plots.learning_curves(runs, pdir)
    tms = {task: task_metrics(data[task], task) for task in tasks}
    finals = {task: final_success(tms[task]) for task in tasks}
    seq = [r for r in runs if r.agent == "hasac" and len(r.tasks) > 1]
    for task in tasks:
        vals = [r.outputs[f"hyper_actor_task:{task}"]["success_rate"] for r in seq if f"hyper_actor_task:{task}" in r.outputs]
        if vals:
            finals[task]["hasac ρ^T"] = vals
    files.append(plots.success_bars(runs, finals, pdir))
    n = sorted({len(rs) for t in data.values() for rs in t.values()})
    lines = [f"# Comparison report: {out.name}", "",
             "Generated by `python -m rapierworld.compare report` from the runs' metrics.csv and evaluations.json.", "",
             "Setup: " + (f"preset `{study.get('preset')}`, {study.get('protocol', 'single')} protocol, "
                          f"tasks {', '.join(tasks)}, {study.get('seeds')} seeds, {budget(study)}, networks "
                          f"{shape_label(study.get('sac') or {})} (net_arch {list(net_arch(study.get('sac') or {}))}), "
                          f"entry point {study.get('entry', 'task')}, SAC overrides {study.get('sac')}, "
                          f"HASAC overrides {study.get('hasac')}, evaluation every {study.get('eval_every')} env steps "
                          f"with {study.get('eval_episodes')} deterministic episodes." if study else "(no study.json)"), "",
             *speed_caution(study),
             "Agents: " + "; ".join(f"`{a}`: {AGENT_KINDS[a].description}" for a in sorted({r.agent for r in runs})) +
             ".", "",
             "Curves: SAC agents are evaluated as they train; HASAC's curve is ρ^{M_i} on the full task during the "
             "module stages and the task actor during the task stage (the curriculum ablation: the module's actor "
             "on the full task, then the task actor); docs/compare.md.",
             "Axes: task-local (earlier tasks and modules count as pretraining) and cumulative (every env step "
             "counted, earlier tasks included).", "",
             *(["`hasac ρ^T`: HASAC's Hyper-Actor-Task, the one multi-task policy trained alongside every task stage "
                "of the sequence against that task's critics and kept from task to task (docs/hasac.md); it is "
                "evaluated on every task once the whole sequence is done, so it has a final success but no curve.", ""]
               if seq else []),
             f"Statistics: n = {', '.join(map(str, n))} seeds per agent and task. Intervals are 95 % percentile bootstrap "
             "intervals over seeds (scipy.stats.bootstrap); IQM is the 25 %-trimmed mean (scipy.stats.trim_mean, "
             "rliable's estimator; with n < 4 it equals the mean). With so few seeds an interval can take only a "
             "few distinct values and under-covers: it shows the spread of these seeds, not a population interval, "
             "and a difference is only supported where its interval excludes 0 and its permutation p-value is small.",
             ""]
    if PRIMARY_TASK in tms and study.get("protocol") == "sequence":
        lines += primary_section(tms[PRIMARY_TASK], PRIMARY_TASK)
    lines += ["## Final success on every task", "", "| agent | " + " | ".join(tasks) + " |",
              "|---|" + "---|" * len(tasks)]
    for agent in sorted({a for t in finals.values() for a in t}):
        lines.append(f"| {agent} | " + " | ".join(stats.estimate(finals[t].get(agent, [])).fmt() for t in tasks) + " |")
    lines.append("")
    fidelity_tasks = [t for t in tasks if all(a in tms[t] for a in FIDELITY_ARMS)]
    if fidelity_tasks:
        lines += ["## Fidelity: stable-baselines3 SAC on RapierWorld and on MuJoCo Meta-World v3", ""]
        for task in fidelity_tasks:
            lines += fidelity_section(task, tms[task])
            files.append(plots.fidelity_curves(data[task], task, pdir))
    for task in tasks:
        lines += task_section(task, tms[task], data[task])
    lines += rho_t_section(runs, tasks)
    lines += ["## Plots", ""] + [f"![{p.stem}](plots/{p.name})" for p in files] + [""]
    (out / "report.md").write_text("\n".join(lines))
    summary = dict(tms)
    if fidelity_tasks:
        summary["fidelity"] = {t: fidelity_metrics(tms[t]) for t in fidelity_tasks}
    (out / "report.json").write_text(json.dumps(summary, indent=1, default=_json))
    return out / "report.md", files
