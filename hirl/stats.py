"""Confidence intervals over seeds.

Every curve and table cell of the book is a mean over independent seeds with a
95% confidence interval from Student's t distribution (scipy.stats), the usual
choice for a handful of runs whose values need not be normal but whose mean
nearly is. With one seed, or identical values, the interval collapses to the
mean.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import stats

from .validation import check_array, check_real

__all__ = ["MeanCI", "mean_ci", "format_ci", "greater"]


@dataclass(frozen=True)
class MeanCI:
    """Mean and two-sided confidence interval (arrays, or floats for 1-D input)."""

    mean: np.ndarray
    low: np.ndarray
    high: np.ndarray
    n: int
    level: float

    @property
    def half_width(self):
        return (self.high - self.low) / 2

    def as_dict(self) -> dict:
        def f(x):
            return np.asarray(x).tolist()
        return {"mean": f(self.mean), "ci_low": f(self.low), "ci_high": f(self.high),
                "n": self.n, "level": self.level}


def mean_ci(values, axis: int = 0, level: float = 0.95) -> MeanCI:
    """Mean of ``values`` along ``axis`` (the seeds) with a t confidence interval."""
    x = check_array("values", values, finite=False)
    if x.ndim and not -x.ndim <= axis < x.ndim:
        raise ValueError(f"axis {axis} is out of range for values of shape {x.shape}")
    if x.ndim == 0 or x.shape[axis] == 0:
        raise ValueError("mean_ci needs at least one value along the seed axis")
    if not np.all(np.isfinite(x)):
        raise ValueError("mean_ci got NaN or infinite values")
    if not 0 < level < 1:
        raise ValueError(f"level must lie in (0, 1), got {level}")
    n = x.shape[axis]
    m = x.mean(axis=axis)
    if n == 1:
        return MeanCI(m, m, m, 1, level)
    sem = x.std(axis=axis, ddof=1) / np.sqrt(n)
    h = stats.t.ppf(0.5 + level / 2, df=n - 1) * sem
    return MeanCI(m, m - h, m + h, n, level)


def format_ci(ci: MeanCI, digits: int = 3) -> str:
    """'0.912 [0.880, 0.944]' for a scalar interval."""
    return f"{float(ci.mean):.{digits}f} [{float(ci.low):.{digits}f}, {float(ci.high):.{digits}f}]"


def greater(a, b, alpha: float = 0.05) -> tuple[bool, float]:
    """Is the mean of ``a`` greater than that of ``b``? Welch's one-sided t-test.

    Returns ``(p < alpha, p)``. With identical constant samples the answer is no.
    """
    a = check_array("a", a, ndim=1)
    b = check_array("b", b, ndim=1)
    check_real("alpha", alpha, low=0.0, high=1.0, low_open=True, high_open=True)
    if a.size < 2 or b.size < 2:
        raise ValueError("greater needs at least two values in each sample")
    if np.ptp(a) == 0 and np.ptp(b) == 0:
        return bool(a[0] > b[0]), 0.0 if a[0] > b[0] else 1.0
    import warnings

    with warnings.catch_warnings():
        # one constant sample (a method that never learns) makes scipy warn about
        # precision; the test is still well defined through the other sample's variance
        warnings.simplefilter("ignore", RuntimeWarning)
        p = float(stats.ttest_ind(a, b, equal_var=False, alternative="greater").pvalue)
    return p < alpha, p
