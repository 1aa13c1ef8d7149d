"""Learning-curve metrics of one run on one task (Taylor & Stone 2009, the HASAC paper's list; docs/compare.md has
the formulas). Curves come from :mod:`.curves`; statistics over seeds from :mod:`.stats`."""

from __future__ import annotations

import math

import numpy as np

from .curves import Curve


def area(x: np.ndarray, y: np.ndarray) -> float:
    """Trapezoidal area under (x, y)."""
    return float(np.sum(np.diff(x) * (y[1:] + y[:-1]) / 2)) if len(x) > 1 else 0.0


def auc(c: Curve, key: str = "success") -> float:
    """Time-averaged value: area / span (the value itself for a single point)."""
    y = getattr(c, key)
    span = c.x[-1] - c.x[0] if len(c) else 0
    return area(c.x, y) / span if span > 0 else (float(y[0]) if len(c) else math.nan)


def until(c: Curve, end: float) -> Curve:
    keep = c.x <= end
    return Curve(c.x[keep], c.success[keep], c.ret[keep], c.first[keep])


def time_to(c: Curve, threshold: float) -> float:
    """The first x with success ≥ threshold; NaN if never."""
    hit = np.nonzero(c.success >= threshold)[0]
    return float(c.x[hit[0]]) if len(hit) else math.nan


def transfer_ratio(run: Curve, base_area: float, key: str = "ret") -> float:
    """Area under the run's curve ÷ the baseline's mean area over the same span."""
    return area(run.x, getattr(run, key)) / base_area if base_area else math.nan


def summary(c: Curve) -> dict:
    """Per-run numbers of one curve."""
    return dict(
        average_reward=float(np.nanmean(c.ret)),
        final_success=float(c.success[-1]),
        final_return=float(c.ret[-1]),
        asymptotic_success=float(np.mean(c.success[-3:])),
        asymptotic_return=float(np.mean(c.ret[-3:])),
        auc_success=auc(c, "success"),
        auc_return=auc(c, "ret"),
        time_to_50=time_to(c, 0.5),
        time_to_90=time_to(c, 0.9),
        first_success=float(c.first[-1]),
    )
