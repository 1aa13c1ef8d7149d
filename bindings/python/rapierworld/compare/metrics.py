"""Learning-curve metrics of one run on one task (Taylor & Stone 2009, the HASAC paper's list; docs/reference/compare.md has
the formulas). Curves come from :mod:`.curves`; statistics over seeds from :mod:`.stats`."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np

from .. import _native
from .curves import Curve


def curve_metrics(x, y, threshold: float | None = None) -> dict:
    """Rust's metrics of one curve (agents/src/metrics.rs, the one implementation): initial, asymptotic (mean of the
    last 3), auc_mean (area / span), area (trapezoidal), and with a threshold time_to_threshold; None where
    undefined."""
    return json.loads(_native.curve_metrics_json([int(v) for v in x], [float(v) for v in y], threshold))


def area(x: np.ndarray, y: np.ndarray) -> float:
    """Trapezoidal area under (x, y)."""
    return curve_metrics(x, y)["area"]


def auc(c: Curve, key: str = "success") -> float:
    """Time-averaged value: area / span (the value itself for a single point)."""
    m = curve_metrics(c.x, getattr(c, key))["auc_mean"]
    return math.nan if m is None else m


def until(c: Curve, end: float) -> Curve:
    keep = c.x <= end
    return Curve(c.x[keep], c.success[keep], c.ret[keep], c.first[keep])


def each_step_once(c: Curve) -> Curve:
    """The curve with each env step once: at a phase boundary a curve holds the end of one phase and the start of the
    next at the same step, and the later one (the policy the curve goes on with) is kept."""
    once = np.r_[c.x[1:] != c.x[:-1], True] if len(c) else np.zeros(0, dtype=bool)
    return Curve(c.x[once], c.success[once], c.ret[once], c.first[once])


def time_to(c: Curve, threshold: float) -> float:
    """The first x with success ≥ threshold, each step once (:func:`each_step_once`); NaN if never."""
    c = each_step_once(c)
    t = curve_metrics(c.x, c.success, threshold)["time_to_threshold"]
    return math.nan if t is None else float(t)


def transfer_ratio(run: Curve, base_area: float, key: str = "ret") -> float:
    """Area under the run's curve ÷ the baseline's mean area over the same span."""
    return area(run.x, getattr(run, key)) / base_area if base_area else math.nan


@dataclass
class CurveSummary:
    """Per-run numbers of one curve (NaN where undefined)."""
    average_reward: float      # mean return over its evaluation steps, each once (the paper's "average reward")
    final_success: float
    final_return: float
    asymptotic_success: float  # mean of the last 3 evaluations
    asymptotic_return: float
    auc_success: float         # area / span
    auc_return: float
    time_to_50: float          # first env step with success ≥ 0.5
    time_to_90: float
    held_90: float             # of the evaluations after the first at ≥ 0.9, the fraction at ≥ 0.9 (NaN: none)
    first_success: float       # the last evaluation's mean first-success step


def held(c: Curve, first: float, threshold: float) -> float:
    """Whether a learned task stays learned: of the evaluations at steps after ``first`` (the step at which success
    first reached ``threshold``, Rust's crossing), the fraction with success ≥ threshold; NaN if it never reached it
    or no evaluation follows. Where two runs reach the threshold equally fast, this is what tells a held policy from
    one that keeps losing it (the mean success over the curve mixes both)."""
    if not math.isfinite(first):
        return math.nan
    after = c.success[c.x > first]
    return float(np.mean(after >= threshold)) if len(after) else math.nan


def summary(c: Curve) -> CurveSummary:
    """Rust's curve metrics of a curve's success and return, its final values and its average reward. The average
    reward, the steps to a threshold and what is held after it count each env step once (:func:`each_step_once`);
    the areas keep both evaluations of a boundary step, each bounding the span of its own phase."""
    success, ret = curve_metrics(c.x, c.success), curve_metrics(c.x, c.ret)
    once = each_step_once(c)

    def nan(v) -> float:
        return math.nan if v is None else float(v)

    half, to_90 = time_to(once, 0.5), time_to(once, 0.9)
    return CurveSummary(
        average_reward=float(np.nanmean(once.ret)),
        final_success=float(c.success[-1]),
        final_return=float(c.ret[-1]),
        asymptotic_success=nan(success["asymptotic"]),
        asymptotic_return=nan(ret["asymptotic"]),
        auc_success=nan(success["auc_mean"]),
        auc_return=nan(ret["auc_mean"]),
        time_to_50=half,
        time_to_90=to_90,
        held_90=held(once, to_90, 0.9),
        first_success=float(c.first[-1]),
    )
