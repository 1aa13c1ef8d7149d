"""Statistics over seeds, from scipy: means and interquartile means (``scipy.stats.trim_mean``, rliable's IQM) with
percentile bootstrap intervals (``scipy.stats.bootstrap``), and two-sample differences with their interval and an
exact permutation test (``scipy.stats.permutation_test``).

With n seeds a percentile bootstrap interval is built from resamples of n values, so it can only take a handful of
distinct values and under-covers for small n: with n = 3 it spans at most the range of the three values. The report
states n next to every interval and says what it is worth (docs/reference/compare.md)."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
from scipy import stats

CONFIDENCE = 0.95
RESAMPLES = 10_000


def iqm(values, axis=None) -> float:
    """Interquartile mean: the mean of the middle 50 % (25 % trimmed from each end, scipy's trim_mean)."""
    v = np.asarray(values, dtype=float)
    return stats.trim_mean(v, 0.25, axis=axis) if v.size else math.nan


def _finite(values) -> np.ndarray:
    """The finite values of a sample (runs that never reached a threshold are NaN, and a missing value None)."""
    return np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)


def _mean(x, axis=-1):
    return np.mean(x, axis=axis)


def _iqm(x, axis=-1):
    return stats.trim_mean(x, 0.25, axis=axis)


@dataclass(frozen=True)
class Estimate:
    value: float
    lo: float
    hi: float
    n: int

    def fmt(self, digits: int = 2) -> str:
        if not math.isfinite(self.value):
            return "-"
        return f"{self.value:.{digits}f} [{self.lo:.{digits}f}, {self.hi:.{digits}f}]"


def _bootstrap(samples: tuple, statistic, seed: int) -> tuple[float, float]:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # degenerate resamples (all values equal) are handled below
        res = stats.bootstrap(samples, statistic, confidence_level=CONFIDENCE, n_resamples=RESAMPLES,
                              method="percentile", vectorized=True, random_state=np.random.default_rng(seed))
    lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
    return lo, hi


def estimate(values, statistic: str = "mean", seed: int = 0) -> Estimate:
    """The mean (or IQM) over seeds with its 95 % percentile bootstrap interval; the interval is the point itself
    when fewer than 2 values or all equal."""
    v = _finite(values)
    f = _mean if statistic == "mean" else _iqm
    if v.size == 0:
        return Estimate(math.nan, math.nan, math.nan, 0)
    point = float(f(v))
    if v.size < 2 or np.ptp(v) == 0:
        return Estimate(point, point, point, int(v.size))
    lo, hi = _bootstrap((v,), f, seed)
    return Estimate(point, lo, hi, int(v.size))


@dataclass(frozen=True)
class Difference:
    """mean(a) − mean(b) with its bootstrap interval (independent samples) and an exact permutation p-value."""
    value: float
    lo: float
    hi: float
    p: float
    n_a: int
    n_b: int

    def fmt(self, digits: int = 2) -> str:
        if not math.isfinite(self.value):
            return "-"
        if not math.isfinite(self.p):  # one seed in an arm: a value, no interval and no test
            return f"{self.value:+.{digits}f} (n = {min(self.n_a, self.n_b)}: no interval, no p)"
        return f"{self.value:+.{digits}f} [{self.lo:+.{digits}f}, {self.hi:+.{digits}f}], p = {self.p:.2f}"


# Decimals a difference of means is rounded to before the permutation test compares it (far above float noise, far
# below any difference a success rate or a return can show)
STAT_DECIMALS = 9


def difference(a, b, seed: int = 0) -> Difference:
    a, b = _finite(a), _finite(b)
    if a.size == 0 or b.size == 0:
        return Difference(math.nan, math.nan, math.nan, math.nan, int(a.size), int(b.size))
    d = float(a.mean() - b.mean())

    def stat(x, y, axis=-1):
        return np.mean(x, axis=axis) - np.mean(y, axis=axis)

    def rounded_stat(x, y, axis=-1):
        # the permutation test's: relabellings whose difference is the same number give the same float (unrounded,
        # the sums' last bits follow the order of the values, and ties, which success rates have many of, count as
        # more or less extreme than they are: a p of 0.97 where the exact one is 1)
        return np.round(stat(x, y, axis), STAT_DECIMALS)

    if np.ptp(np.concatenate([a, b])) == 0:
        return Difference(d, d, d, 1.0, int(a.size), int(b.size))
    if a.size < 2 or b.size < 2:  # no interval and no test from one seed
        return Difference(d, d, d, math.nan, int(a.size), int(b.size))
    lo, hi = _bootstrap((a, b), stat, seed)
    # exact when the number of distinct relabellings is below n_resamples (always, at a few seeds per arm)
    p = float(stats.permutation_test((a, b), rounded_stat, permutation_type="independent", alternative="two-sided",
                                     vectorized=True, n_resamples=RESAMPLES,
                                     random_state=np.random.default_rng(seed)).pvalue)
    return Difference(d, lo, hi, p, int(a.size), int(b.size))


@dataclass(frozen=True)
class Spread:
    """The spread over seeds of two samples, as standard deviations (ddof 0, as the paper's Table 2), and the
    Brown–Forsythe test that they are equal (``scipy.stats.levene`` centred on the median, robust to the skewed and
    bounded values a success rate takes)."""
    sd_a: float
    sd_b: float
    p: float
    n_a: int
    n_b: int

    def fmt(self, digits: int = 2) -> str:
        if not math.isfinite(self.p):
            return f"{self.sd_a:.{digits}f} against {self.sd_b:.{digits}f} (n = {min(self.n_a, self.n_b)}: no test)"
        return f"{self.sd_a:.{digits}f} against {self.sd_b:.{digits}f}, p = {self.p:.2f}"


def spread(a, b) -> Spread:
    """Whether sample ``a`` varies less or more over seeds than ``b``: both standard deviations and the
    Brown–Forsythe p-value (1 where neither varies at all; NaN with fewer than 2 values in either). Where the absolute
    deviations are constant within each sample but differ between them, the test's F is infinite and scipy's p 0; the
    p is then the smallest an exact permutation test of the deviations gives (the two sets are perfectly separated),
    not a certainty the seeds cannot give."""
    a, b = _finite(a), _finite(b)
    sd_a = float(np.std(a)) if a.size else math.nan
    sd_b = float(np.std(b)) if b.size else math.nan
    if a.size < 2 or b.size < 2:
        return Spread(sd_a, sd_b, math.nan, int(a.size), int(b.size))
    dev_a, dev_b = np.abs(a - np.median(a)), np.abs(b - np.median(b))
    if np.ptp(np.concatenate([dev_a, dev_b])) == 0:  # equal absolute deviations everywhere: nothing to tell apart
        return Spread(sd_a, sd_b, 1.0, int(a.size), int(b.size))
    if np.ptp(dev_a) == 0 and np.ptp(dev_b) == 0:  # constant within each, different between: F infinite
        return Spread(sd_a, sd_b, smallest_p(a.size, b.size), int(a.size), int(b.size))
    p = float(stats.levene(a, b, center="median").pvalue)
    return Spread(sd_a, sd_b, p, int(a.size), int(b.size))


def smallest_p(n_a: int, n_b: int) -> float:
    """The smallest two-sided p-value an exact permutation test can give with these sample sizes."""
    return min(1.0, 2.0 / math.comb(n_a + n_b, n_a)) if n_a and n_b else math.nan


def band(ys: np.ndarray, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean and 95 % bootstrap band over seeds (rows) at every evaluation point (columns)."""
    ests = [estimate(ys[:, j], seed=seed) for j in range(ys.shape[1])]
    return (np.array([e.value for e in ests]), np.array([e.lo for e in ests]), np.array([e.hi for e in ests]))
