"""Variable classification by comparing averages (thesis §4.3.2, Listings 4.5-4.6, Tables 4.5-4.7).

For each variable i the global average Ma_i (over *all* primitives, indifferent ones included),
the desirable average Ga_i, the undesirable average Ba_i and the range of values are measured.

- significant: Ga and Ba lie strictly on opposite sides of Ma. The relation is ``">"`` when
  Ga > Ma > Ba (the desirable primitives hold larger values) and ``"<"`` when Ga < Ma < Ba; the
  threshold is Ma (Table 4.7).
- common: |Ga - Ba| is below ``common_tolerance`` (5 %) of the range, or the variable is constant
  (Table 4.6: x60-x66 are always 0). Its value is Ma.
- discarded: neither.

The two tests are independent, as in the thesis: x43 of Table 4.5 (Ma 10.98, Ga 10.98,
Ba 10.99) is both common (Table 4.6) and significant with ``"<"`` (Table 4.7).

Missing values (NaN) are left out of every average and of the range. A third relation,
``"in"`` with an interval, comes from :mod:`matchlab.concepts.classify.intervals`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np

from matchlab.concepts.classify.labels import DESIRABLE, UNDESIRABLE, check_labels
from matchlab.errors import AnalysisError

RELATIONS = (">", "<", "in")


def _num(x) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def _flt(x) -> float:
    return math.nan if x is None else float(x)


@dataclass(frozen=True)
class SignificantVariable:
    """A classifier variable: the desired side of its threshold (Table 4.7).

    ``index`` is the column in the primitives matrix. With relation ``">"`` a primitive is on the
    desired side when x > threshold, with ``"<"`` when x < threshold, and with ``"in"`` when
    low <= x <= high (threshold then still holds Ma, for reference).
    """

    index: int
    name: str
    relation: str
    threshold: float
    low: float | None = None
    high: float | None = None

    def __post_init__(self):
        if self.relation not in RELATIONS:
            raise AnalysisError(f"relation must be one of {RELATIONS}, got {self.relation!r}")
        if self.relation == "in" and (self.low is None or self.high is None or self.low > self.high):
            raise AnalysisError(f"variable {self.name!r}: relation 'in' needs low <= high")

    def desired(self, values: np.ndarray) -> np.ndarray:
        """(n,) float -> (n,) bool: which values lie on the desired side (NaN never does)."""
        v = np.asarray(values, dtype=float)
        with np.errstate(invalid="ignore"):
            if self.relation == ">":
                return v > self.threshold
            if self.relation == "<":
                return v < self.threshold
            return (v >= self.low) & (v <= self.high)

    def describe(self) -> str:
        if self.relation == "in":
            return f"{self.low:g} <= {self.name} <= {self.high:g}"
        return f"{self.name} {self.relation} {self.threshold:g}"

    def to_dict(self) -> dict:
        d = {"index": self.index, "name": self.name, "relation": self.relation, "threshold": _num(self.threshold)}
        if self.relation == "in":
            d.update(low=self.low, high=self.high)
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "SignificantVariable":
        return cls(int(d["index"]), str(d["name"]), str(d["relation"]), _flt(d["threshold"]), d.get("low"), d.get("high"))


@dataclass(frozen=True)
class CommonVariable:
    """A variable common to desirable and undesirable primitives (Table 4.6): its value is Ma."""

    index: int
    name: str
    value: float
    spread: float  # |Ga - Ba|, for reference

    def to_dict(self) -> dict:
        return {"index": self.index, "name": self.name, "value": _num(self.value), "spread": _num(self.spread)}

    @classmethod
    def from_dict(cls, d: dict) -> "CommonVariable":
        return cls(int(d["index"]), str(d["name"]), _flt(d["value"]), _flt(d["spread"]))


@dataclass(frozen=True)
class VariableClasses:
    """Output of the classification block (§4.1.2): averages, ranges, significant and common variables."""

    names: tuple[str, ...]
    global_mean: tuple[float, ...]  # Ma
    desirable_mean: tuple[float, ...]  # Ga
    undesirable_mean: tuple[float, ...]  # Ba
    value_range: tuple[float, ...]
    significant: tuple[SignificantVariable, ...]
    common: tuple[CommonVariable, ...]
    common_tolerance: float = 0.05
    n_desirable: int = 0
    n_undesirable: int = 0
    n_indifferent: int = 0

    @property
    def significant_names(self) -> tuple[str, ...]:
        return tuple(v.name for v in self.significant)

    @property
    def significant_indices(self) -> np.ndarray:
        return np.array([v.index for v in self.significant], dtype=np.int64)

    @property
    def discarded(self) -> tuple[str, ...]:
        keep = {v.index for v in self.significant} | {v.index for v in self.common}
        return tuple(n for i, n in enumerate(self.names) if i not in keep)

    def with_significant(self, significant: Sequence[SignificantVariable]) -> "VariableClasses":
        return replace(self, significant=tuple(significant))

    def to_dict(self) -> dict:
        return {
            "names": list(self.names),
            "global_mean": [_num(x) for x in self.global_mean],
            "desirable_mean": [_num(x) for x in self.desirable_mean],
            "undesirable_mean": [_num(x) for x in self.undesirable_mean],
            "value_range": [_num(x) for x in self.value_range],
            "significant": [v.to_dict() for v in self.significant],
            "common": [v.to_dict() for v in self.common],
            "common_tolerance": self.common_tolerance,
            "n_desirable": self.n_desirable,
            "n_undesirable": self.n_undesirable,
            "n_indifferent": self.n_indifferent,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "VariableClasses":
        return cls(
            names=tuple(d["names"]),
            global_mean=tuple(_flt(x) for x in d["global_mean"]),
            desirable_mean=tuple(_flt(x) for x in d["desirable_mean"]),
            undesirable_mean=tuple(_flt(x) for x in d["undesirable_mean"]),
            value_range=tuple(_flt(x) for x in d["value_range"]),
            significant=tuple(SignificantVariable.from_dict(v) for v in d["significant"]),
            common=tuple(CommonVariable.from_dict(v) for v in d["common"]),
            common_tolerance=float(d.get("common_tolerance", 0.05)),
            n_desirable=int(d.get("n_desirable", 0)),
            n_undesirable=int(d.get("n_undesirable", 0)),
            n_indifferent=int(d.get("n_indifferent", 0)),
        )


def variable_names(m: int, names: Sequence[str] | None) -> tuple[str, ...]:
    """The given names (checked against m) or x1..xm, the thesis's notation."""
    if names is None:
        return tuple(f"x{i + 1}" for i in range(m))
    if len(names) != m:
        raise AnalysisError(f"expected {m} variable names, got {len(names)}")
    return tuple(str(n) for n in names)


def _nanmean(x: np.ndarray) -> np.ndarray:
    count = np.sum(~np.isnan(x), axis=0)
    total = np.nansum(x, axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def classify_averages(
    global_mean: np.ndarray,
    desirable_mean: np.ndarray,
    undesirable_mean: np.ndarray,
    value_range: np.ndarray,
    names: Sequence[str],
    common_tolerance: float = 0.05,
) -> tuple[tuple[SignificantVariable, ...], tuple[CommonVariable, ...]]:
    """Listing 4.6 on given averages (each (m,) float); returns (significant, common)."""
    ma, ga, ba, rng = (np.asarray(a, dtype=float) for a in (global_mean, desirable_mean, undesirable_mean, value_range))
    with np.errstate(invalid="ignore"):
        greater = (ga > ma) & (ba < ma)
        less = (ga < ma) & (ba > ma)
        spread = np.abs(ga - ba)
        common = np.isfinite(spread) & ((spread < common_tolerance * rng) | (rng == 0))
    significant = tuple(
        SignificantVariable(int(i), names[i], ">" if greater[i] else "<", float(ma[i]))
        for i in np.flatnonzero(greater | less)
    )
    commons = tuple(CommonVariable(int(i), names[i], float(ma[i]), float(spread[i])) for i in np.flatnonzero(common))
    return significant, commons


def classify_variables(
    X: np.ndarray,
    labels: np.ndarray,
    names: Sequence[str] | None = None,
    common_tolerance: float = 0.05,
) -> VariableClasses:
    """Listings 4.5-4.6: averages, ranges and the significant / common variables.

    ``X`` is (n, m) float (primitives x variables, NaN for a missing value), ``labels`` (n,) int8
    from :mod:`matchlab.concepts.classify.labels`. Needs at least one desirable and one undesirable
    primitive.
    """
    X = np.asarray(X, dtype=float)
    if X.ndim != 2:
        raise AnalysisError(f"primitives must be a 2-D array (primitives x variables), got shape {X.shape}")
    lab = check_labels(labels, len(X))
    good, bad = lab == DESIRABLE, lab == UNDESIRABLE
    if not good.any() or not bad.any():
        raise AnalysisError(
            f"need desirable and undesirable primitives, got {int(good.sum())} and {int(bad.sum())}"
        )
    names = variable_names(X.shape[1], names)
    ma, ga, ba = _nanmean(X), _nanmean(X[good]), _nanmean(X[bad])
    finite = np.where(np.isnan(X), np.nan, X)
    with np.errstate(invalid="ignore"):
        all_nan = np.isnan(finite).all(axis=0)
        hi = np.where(all_nan, np.nan, np.nanmax(np.where(all_nan, 0, finite), axis=0))
        lo = np.where(all_nan, np.nan, np.nanmin(np.where(all_nan, 0, finite), axis=0))
    rng = hi - lo
    significant, common = classify_averages(ma, ga, ba, rng, names, common_tolerance)
    return VariableClasses(
        names=names,
        global_mean=tuple(map(float, ma)),
        desirable_mean=tuple(map(float, ga)),
        undesirable_mean=tuple(map(float, ba)),
        value_range=tuple(map(float, rng)),
        significant=significant,
        common=common,
        common_tolerance=float(common_tolerance),
        n_desirable=int(good.sum()),
        n_undesirable=int(bad.sum()),
        n_indifferent=int(len(lab) - good.sum() - bad.sum()),
    )
