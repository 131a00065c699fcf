"""Statistics for the result tables: confidence intervals and Welch's test.

Kept small and dependency-free (numpy only; scipy is not a dependency).
Intervals over a handful of seeds are Student-t intervals (:func:`t_interval`):
a percentile bootstrap of the mean of 5 values covers the true mean only about
84% of the time at a nominal 95% (73% for 3 values), so it is kept for samples
of many episodes (:func:`bootstrap_ci`).  The tests are Welch's
unequal-variance t-test with the Welch-Satterthwaite degrees of freedom, its
p-value from the Student t distribution's regularised incomplete beta function.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def bootstrap_ci(values: Sequence[float], level: float = 0.95, resamples: int = 10_000,
                 seed: int = 0) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of ``values`` (NaN, NaN when empty).
    Seeded, so that a table rebuilt from the same runs prints the same intervals."""
    data = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if data.size == 0:
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    means = data[rng.integers(0, data.size, size=(resamples, data.size))].mean(axis=1)
    tail = (1 - level) / 2
    return float(np.quantile(means, tail)), float(np.quantile(means, 1 - tail))


def bootstrap_cell(values: Sequence[float], digits: int = 2) -> str:
    """``mean [low, high]`` of ``values`` with :func:`bootstrap_ci`'s 95% interval, for
    tables over many episodes."""
    low, high = bootstrap_ci(values)
    return f"{np.mean(values):.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def t_cell(values: Sequence[float | None], digits: int = 3) -> str:
    """``mean [low, high]`` over seeds with :func:`t_interval`'s 95% interval, for the result
    tables; missing and non-finite values are left out, one value has no interval, none is "-"."""
    data = [v for v in values if v is not None and np.isfinite(v)]
    if not data:
        return "-"
    if len(data) == 1:
        return f"{data[0]:.{digits}f}"
    low, high = t_interval(data)
    return f"{np.mean(data):.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def _betacf(a: float, b: float, x: float) -> float:
    # continued fraction of the incomplete beta function (modified Lentz)
    tiny, qab, qap, qam = 1e-300, a + b, a + 1.0, a - 1.0
    c, d = 1.0, 1.0 - qab * x / qap
    d = 1.0 / (d if abs(d) > tiny else tiny)
    h = d
    for m in range(1, 300):
        m2 = 2 * m
        for numerator in (m * (b - m) * x / ((qam + m2) * (a + m2)),
                          -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))):
            d = 1.0 + numerator * d
            d = 1.0 / (d if abs(d) > tiny else tiny)
            c = 1.0 + numerator / c
            c = c if abs(c) > tiny else tiny
            h *= d * c
        if abs(d * c - 1.0) < 1e-12:
            break
    return h


def incomplete_beta(a: float, b: float, x: float) -> float:
    """The regularised incomplete beta function I_x(a, b)."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x))
    if x < (a + 1.0) / (a + b + 2.0):
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b


def t_two_sided_p(t: float, dof: float) -> float:
    """P(|T| >= |t|) for Student's t with ``dof`` degrees of freedom."""
    return incomplete_beta(dof / 2, 0.5, dof / (dof + t * t))


def t_quantile(level: float, dof: float) -> float:
    """The t with P(|T| <= t) = ``level`` (bisection on :func:`t_two_sided_p`)."""
    low, high = 0.0, 1.0
    while t_two_sided_p(high, dof) > 1 - level:
        high *= 2
    for _ in range(200):
        middle = (low + high) / 2
        low, high = (middle, high) if t_two_sided_p(middle, dof) > 1 - level else (low, middle)
    return (low + high) / 2


def t_interval(values: Sequence[float], level: float = 0.95) -> tuple[float, float]:
    """Student-t interval of the mean of ``values`` (NaN, NaN with fewer than two)."""
    data = np.asarray([v for v in values if v is not None and np.isfinite(v)], dtype=float)
    if data.size < 2:
        return math.nan, math.nan
    half = t_quantile(level, data.size - 1) * data.std(ddof=1) / math.sqrt(data.size)
    return float(data.mean() - half), float(data.mean() + half)


def welch_test(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """Welch's two-sided t-test of equal means: (t, p).  Two constant samples give
    p = 1 when equal and p = 0 when not; fewer than two values in a sample give NaN."""
    x = np.asarray([v for v in a if v is not None and np.isfinite(v)], dtype=float)
    y = np.asarray([v for v in b if v is not None and np.isfinite(v)], dtype=float)
    if x.size < 2 or y.size < 2:
        return math.nan, math.nan
    vx, vy = x.var(ddof=1) / x.size, y.var(ddof=1) / y.size
    diff = x.mean() - y.mean()
    if vx + vy == 0:
        return (0.0, 1.0) if diff == 0 else (math.copysign(math.inf, diff), 0.0)
    t = diff / math.sqrt(vx + vy)
    dof = (vx + vy) ** 2 / (vx ** 2 / (x.size - 1) + vy ** 2 / (y.size - 1))
    return float(t), float(t_two_sided_p(t, dof))


def paired_test(a: Sequence[float], b: Sequence[float]) -> tuple[float, float]:
    """The paired two-sided t-test of ``a`` against ``b`` (the same seeds measured twice): (t, p)
    on the differences.  Constant differences give p = 1 when all zero and p = 0 otherwise;
    fewer than two pairs give NaN."""
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    if d.size < 2:
        return math.nan, math.nan
    sd = d.std(ddof=1)
    if sd == 0:
        return (0.0, 1.0) if d.mean() == 0 else (math.copysign(math.inf, d.mean()), 0.0)
    t = d.mean() / (sd / math.sqrt(d.size))
    return float(t), float(t_two_sided_p(t, d.size - 1))
