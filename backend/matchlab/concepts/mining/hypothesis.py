"""Hypotheses: a hub turned into a classifier of new primitives (thesis §4.1.3, §4.3.4).

"A hypothesis is a generalisation of a set of primitives into an associated concept ... used to
classify future data." Here it is the hub's variables with their relations and thresholds (Ma of
the training primitives) and, optionally, the concept's common variables: a primitive is
classified desirable when every hub variable lies on its desired side and, if common variables
are used, each of them is within ``common_tolerance`` of the variable's range from its value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.concepts.classify.labels import DESIRABLE, UNDESIRABLE
from matchlab.concepts.classify.variables import CommonVariable, SignificantVariable, VariableClasses
from matchlab.concepts.mining.hubs import Hub
from matchlab.errors import AnalysisError


@dataclass(frozen=True)
class Hypothesis:
    """Classify primitives (rows of the primitives x variables matrix) as desirable or not."""

    concept: str
    variables: tuple[SignificantVariable, ...]
    common: tuple[CommonVariable, ...] = ()
    common_ranges: tuple[float, ...] = ()  # range of each common variable (the tolerance's unit)
    common_tolerance: float = 0.05

    def __post_init__(self):
        if not self.variables:
            raise AnalysisError("a hypothesis needs at least one variable")
        if len(self.common_ranges) != len(self.common):
            raise AnalysisError("one range per common variable is needed")

    def contains(self, X: np.ndarray) -> np.ndarray:
        """(n, m) or (m,) float primitives -> (n,) bool (or a bool for one primitive)."""
        arr = np.asarray(X, dtype=float)
        rows = np.atleast_2d(arr)
        needed = max([v.index for v in self.variables] + [c.index for c in self.common])
        if rows.shape[1] <= needed:
            raise AnalysisError(f"primitives have {rows.shape[1]} variables; the hypothesis uses column {needed}")
        ok = np.ones(len(rows), dtype=bool)
        for v in self.variables:
            ok &= v.desired(rows[:, v.index])
        for c, rng in zip(self.common, self.common_ranges):
            with np.errstate(invalid="ignore"):
                ok &= np.abs(rows[:, c.index] - c.value) <= self.common_tolerance * rng
        return bool(ok[0]) if arr.ndim == 1 else ok

    def classify(self, X: np.ndarray) -> np.ndarray:
        """(n, m) float -> (n,) int8: DESIRABLE where the hypothesis holds, UNDESIRABLE elsewhere."""
        return np.where(np.atleast_1d(self.contains(np.atleast_2d(X))), DESIRABLE, UNDESIRABLE).astype(np.int8)

    def to_dict(self) -> dict:
        return {
            "concept": self.concept,
            "variables": [v.to_dict() for v in self.variables],
            "common": [c.to_dict() for c in self.common],
            "common_ranges": list(self.common_ranges),
            "common_tolerance": self.common_tolerance,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Hypothesis":
        return cls(
            str(d["concept"]),
            tuple(SignificantVariable.from_dict(v) for v in d["variables"]),
            tuple(CommonVariable.from_dict(c) for c in d.get("common", ())),
            tuple(float(r) for r in d.get("common_ranges", ())),
            float(d.get("common_tolerance", 0.05)),
        )


def hub_variables(hub: Hub, classes: VariableClasses) -> tuple[SignificantVariable, ...]:
    """The significant variables (relation, threshold, column) named by a hub."""
    by_name = {v.name: v for v in classes.significant}
    missing = [n for n in hub.variables if n not in by_name]
    if missing:
        raise AnalysisError(f"hub variables {missing} are not significant in this classification")
    return tuple(by_name[n] for n in hub.variables)


def hypothesis_from_hub(hub: Hub, classes: VariableClasses, concept: str = "", use_common: bool = False) -> Hypothesis:
    """§4.1.3: a hub (plus, if asked, the common variables) as a classifier."""
    common = classes.common if use_common else ()
    ranges = tuple(classes.value_range[c.index] for c in common)
    return Hypothesis(concept, hub_variables(hub, classes), tuple(common), ranges, classes.common_tolerance)
