"""report.md, report.json and the plots of a study: the numbers computed by :mod:`.results`, the prose and layout in
the template report.md.j2 (docs/reference/compare.md has the definitions)."""

from __future__ import annotations

import json
import math
import pathlib

import jinja2
import numpy as np

from . import plots, stats
from .curves import by_task_agent
from .protocol import protocol_result
from .results import VS_SAC_COLUMNS, StudyResult, study_result, task_metrics
from .schema import AGENT_KINDS, PRIMARY_TASK, net_arch, shape_label

__all__ = ["render", "task_metrics", "write"]

# The agent a fidelity pair runs on both simulators, by its engine.
ENGINE_NAMES = {"sb3": "stable-baselines3 SAC", "sac": "Rust SAC"}


def engine_name(arm: str) -> str:
    """The agent an arm trains, in words: its engine's name."""
    return ENGINE_NAMES[AGENT_KINDS[arm].engine]


def _f(x: float | None, digits: int = 2) -> str:
    return f"{x:.{digits}f}" if x is not None and math.isfinite(x) else "-"


def _steps(values: list[float]) -> str:
    """Mean of the runs that reached a threshold, and how many did."""
    hit = [v for v in values if math.isfinite(v)]
    return f"{np.mean(hit):.0f} ({len(hit)}/{len(values)})" if hit else f"never (0/{len(values)})"


def _reached(values: list[float], digits: int = 0) -> str:
    """A number defined for the runs that reached a threshold (steps to it, what is held after it): mean [95% CI]
    over those runs, with how many they are."""
    hit = [v for v in values if math.isfinite(v)]
    return f"{stats.estimate(hit).fmt(digits)} ({len(hit)}/{len(values)})" if hit else f"never (0/{len(values)})"


def _template() -> jinja2.Template:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(pathlib.Path(__file__).parent), trim_blocks=True,
                             lstrip_blocks=True, keep_trailing_newline=True, undefined=jinja2.StrictUndefined,
                             autoescape=False)  # noqa: S701 - Markdown, not HTML
    env.filters.update(f=_f, steps=_steps, reached=_reached)
    return env.get_template("report.md.j2")


def render(r: StudyResult, plot_files: list[pathlib.Path]) -> str:
    """report.md's text."""
    final_agents = sorted({a for t in r.finals.values() for a in t})
    return _template().render(r=r, plots=plot_files, final_agents=final_agents, primary_task=PRIMARY_TASK,
                              protocol=protocol_result(r, by_task_agent(r.runs)),
                              fidelity_plot=plots.fidelity_plot, engine_name=engine_name, estimate=stats.estimate,
                              difference=stats.difference, vs_sac_columns=list(VS_SAC_COLUMNS),
                              shape_label=shape_label,
                              net_arch=net_arch, describe=lambda a: AGENT_KINDS[a].description)


def _json(x):
    """report.json: numpy numbers as floats."""
    return float(x)


def write(out: pathlib.Path) -> tuple[pathlib.Path, list[pathlib.Path]]:
    """Computes a study's results from the complete runs under ``out`` and writes report.md, report.json and the
    plots (out/plots/). Returns report.md's path and the plots'."""
    r = study_result(out)
    pdir = out / "plots"
    pdir.mkdir(exist_ok=True)
    files = plots.learning_curves(r.runs, pdir)
    files.append(plots.success_bars(r.runs, r.finals, pdir, r.multi_task))
    for task in r.fidelity_tasks:
        for fid in r.by_task[task].fidelity:
            runs = by_task_agent(r.runs)[task]
            files.append(plots.fidelity_curves(runs, task, fid.pair, engine_name(fid.pair[0]), pdir))
    (out / "report.md").write_text(render(r, files))
    (out / "report.json").write_text(json.dumps(r.to_json(), indent=1, default=_json))
    return out / "report.md", files

