"""Bounded-range variables: a desirable interval instead of a one-sided threshold (thesis §4.3.2, §4.10.1).

The thesis notes that a variable "may only be useful over a particular range ... having one robot
close to the ball is a better strategy than having none near the ball, but having five is worse
than both", and leaves upper and lower bounds to future work. Definition used here:

- candidate bounds are quantiles of the *desirable* primitives' values at ``levels``
  (default 0, 0.1, ..., 1); every pair low <= high is a candidate interval [low, high];
- an interval's separation is Youden's J = P(in | desirable) - P(in | undesirable);
- the one-sided rule of a significant variable (x > Ma or x < Ma) has its own J;
- a variable gets the relation ``"in"`` when its best interval beats its one-sided J (0 when it is
  not significant) by at least ``min_gain``. Ties prefer the wider interval.

Values equal to a bound are inside; NaN is never inside. Fitted on training primitives, the
coarse quantile grid limits how much the bounds can overfit.
"""

from __future__ import annotations

import numpy as np

from matchlab.concepts.classify.labels import DESIRABLE, UNDESIRABLE, check_labels
from matchlab.concepts.classify.variables import SignificantVariable, VariableClasses
from matchlab.errors import AnalysisError

DEFAULT_LEVELS = tuple(np.round(np.linspace(0.0, 1.0, 11), 10))


def best_interval(good: np.ndarray, bad: np.ndarray, levels=DEFAULT_LEVELS) -> tuple[float, float, float]:
    """(low, high, J) of the best candidate interval for one variable (NaNs already removed)."""
    if len(good) == 0 or len(bad) == 0:
        return np.nan, np.nan, -np.inf
    q = np.unique(np.quantile(good, levels))
    gs, bs = np.sort(good), np.sort(bad)
    lo, hi = np.meshgrid(q, q, indexing="ij")
    g_in = (np.searchsorted(gs, hi, "right") - np.searchsorted(gs, lo, "left")) / len(gs)
    b_in = (np.searchsorted(bs, hi, "right") - np.searchsorted(bs, lo, "left")) / len(bs)
    j = np.where(lo <= hi, g_in - b_in, -np.inf)
    width = np.where(lo <= hi, hi - lo, -np.inf)
    flat = np.lexsort((-width.ravel(), -j.ravel()))[0]  # best J, then widest
    return float(lo.ravel()[flat]), float(hi.ravel()[flat]), float(j.ravel()[flat])


def one_sided_j(v: SignificantVariable, good: np.ndarray, bad: np.ndarray) -> float:
    return float(v.desired(good).mean() - v.desired(bad).mean())


def bounded_variables(
    X: np.ndarray, labels: np.ndarray, classes: VariableClasses, levels=DEFAULT_LEVELS, min_gain: float = 0.05
) -> VariableClasses:
    """Return ``classes`` with interval variables (relation "in") where they separate better.

    Significant variables whose interval beats the one-sided rule are replaced; other variables
    whose interval reaches J >= ``min_gain`` are added. Order follows the primitive columns.
    """
    X = np.asarray(X, dtype=float)
    lab = check_labels(labels, len(X))
    if X.shape[1] != len(classes.names):
        raise AnalysisError(f"primitives have {X.shape[1]} variables, the classification {len(classes.names)}")
    current = {v.index: v for v in classes.significant}
    out = []
    for i, name in enumerate(classes.names):
        col = X[:, i]
        good = col[(lab == DESIRABLE) & ~np.isnan(col)]
        bad = col[(lab == UNDESIRABLE) & ~np.isnan(col)]
        low, high, j = best_interval(good, bad, levels)
        v = current.get(i)
        base = 0.0 if v is None else one_sided_j(v, good, bad)
        if np.isfinite(j) and j >= base + min_gain:
            out.append(SignificantVariable(i, name, "in", classes.global_mean[i], low, high))
        elif v is not None:
            out.append(v)
    return classes.with_significant(out)
