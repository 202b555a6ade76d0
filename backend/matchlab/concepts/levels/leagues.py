"""Variables and hubs common to two leagues (thesis §4.10, Tables 4.18-4.21).

Team-size scaling (§4.10.1): a variable counting players of an 11-a-side team is scaled to its
5-a-side equivalent by the team-size ratio, value x 5 / 11, and so is its threshold: "comparable
to using a ratio based variable of players to team size in the initial analysis". Percentages and
durations are not scaled. (Variables indexed by opponent rank, 'closer than the k-th opponent',
also change in number between team sizes; mapping those is left to whoever defines them.)

Common hubs: each league's primitives are classified on their own (their own Ma); variables
significant in both with the same relation are kept, those on opposite sides of the mean
dropped. The desirable incidence matrices of both leagues over the kept variables are stacked,
and the common hubs are its maximal hubs contained by at least one desirable primitive of each
league (Table 4.18: 8 RoboCup + 6 Mirosot desirable primitives, x4 shared by 13 of them). The
value reported for a common variable is the larger of the two thresholds for '>' and the
smaller for '<' (Table 4.19).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from matchlab.concepts.classify.variables import SignificantVariable, VariableClasses
from matchlab.concepts.mining.closed import iter_closed
from matchlab.concepts.mining.hubs import HubSet, make_hub
from matchlab.concepts.mining.incidence import incidence
from matchlab.errors import AnalysisError


def team_size_ratio(from_size: int = 11, to_size: int = 5) -> float:
    if from_size <= 0 or to_size <= 0:
        raise AnalysisError(f"team sizes must be positive, got {from_size} and {to_size}")
    return to_size / from_size


def scale_counts(X: np.ndarray, columns: Sequence[int], from_size: int = 11, to_size: int = 5) -> np.ndarray:
    """Copy of primitives (n, m) with the player-count ``columns`` scaled by to_size / from_size."""
    out = np.array(X, dtype=float, copy=True)
    out[:, list(columns)] *= team_size_ratio(from_size, to_size)
    return out


def scale_variable(v: SignificantVariable, from_size: int = 11, to_size: int = 5) -> SignificantVariable:
    """A count variable's threshold (and interval) scaled by the team-size ratio."""
    r = team_size_ratio(from_size, to_size)
    return SignificantVariable(
        v.index, v.name, v.relation, v.threshold * r,
        None if v.low is None else v.low * r, None if v.high is None else v.high * r,
    )


@dataclass(frozen=True)
class SharedVariable:
    """A variable significant in both leagues with the same relation (Tables 4.19, 4.21)."""

    name: str
    relation: str
    threshold_a: float
    threshold_b: float

    @property
    def value(self) -> float:
        """Table 4.19: the larger threshold for '>', the smaller for '<'."""
        return max(self.threshold_a, self.threshold_b) if self.relation == ">" else min(self.threshold_a, self.threshold_b)

    def to_dict(self) -> dict:
        return {"name": self.name, "relation": self.relation, "threshold_a": self.threshold_a,
                "threshold_b": self.threshold_b, "value": self.value}

    @classmethod
    def from_dict(cls, d: dict) -> "SharedVariable":
        return cls(str(d["name"]), str(d["relation"]), float(d["threshold_a"]), float(d["threshold_b"]))


def shared_variables(a: VariableClasses, b: VariableClasses) -> tuple[list[SharedVariable], list[str]]:
    """(variables significant in both with the same relation, names on opposite sides in the two)."""
    sig_b = {v.name: v for v in b.significant}
    same, opposite = [], []
    for v in a.significant:
        w = sig_b.get(v.name)
        if w is None:
            continue
        if v.relation == w.relation and v.relation != "in":
            same.append(SharedVariable(v.name, v.relation, v.threshold, w.threshold))
        else:
            opposite.append(v.name)
    return same, opposite


@dataclass(frozen=True)
class CommonHubs:
    """Hubs common to two leagues; ``support_a`` / ``support_b`` per hub, in ``hubs`` order."""

    hubs: HubSet
    support_a: tuple[int, ...]
    support_b: tuple[int, ...]
    variables: tuple[SharedVariable, ...]
    opposite: tuple[str, ...]

    def to_dict(self) -> dict:
        return {
            "hubs": self.hubs.to_dict(), "support_a": list(self.support_a), "support_b": list(self.support_b),
            "variables": [v.to_dict() for v in self.variables], "opposite": list(self.opposite),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "CommonHubs":
        return cls(
            HubSet.from_dict(d["hubs"]), tuple(int(x) for x in d["support_a"]), tuple(int(x) for x in d["support_b"]),
            tuple(SharedVariable.from_dict(v) for v in d["variables"]), tuple(d["opposite"]),
        )


def common_hubs(
    X_a: np.ndarray, desirable_a: np.ndarray, classes_a: VariableClasses,
    X_b: np.ndarray, desirable_b: np.ndarray, classes_b: VariableClasses,
) -> CommonHubs:
    """Common hubs of league a and league b (see the module docstring).

    ``X_a`` (n_a, m_a) and ``X_b`` (n_b, m_b) are the primitives (count variables already scaled
    with :func:`scale_counts`), ``desirable_*`` (n,) bool their desirable rows, ``classes_*`` each
    league's own classification. Variables are matched by name.
    """
    same, opposite = shared_variables(classes_a, classes_b)
    sig_a = {v.name: v for v in classes_a.significant}
    sig_b = {v.name: v for v in classes_b.significant}
    names = tuple(v.name for v in same)
    relations = tuple(v.relation for v in same)
    inc_a = incidence(np.asarray(X_a, float)[np.asarray(desirable_a, bool)], [sig_a[n] for n in names])
    inc_b = incidence(np.asarray(X_b, float)[np.asarray(desirable_b, bool)], [sig_b[n] for n in names])
    stacked = np.concatenate([inc_a, inc_b])
    na = len(inc_a)
    hubs, sa, sb = [], [], []
    if names and len(stacked):
        for masks, supports in iter_closed(stacked):
            for mask, s in zip(masks, supports):
                rows = stacked[:, mask].all(axis=1)
                in_a, in_b = int(rows[:na].sum()), int(rows[na:].sum())
                if in_a and in_b:
                    hubs.append(make_hub(np.flatnonzero(mask), names, relations, s, n_desirable=len(stacked)))
                    sa.append(in_a)
                    sb.append(in_b)
    order = sorted(range(len(hubs)), key=lambda i: (-hubs[i].support, -hubs[i].size, hubs[i].indices))
    hub_set = HubSet(tuple(hubs[i] for i in order), names, relations, len(stacked))
    return CommonHubs(hub_set, tuple(sa[i] for i in order), tuple(sb[i] for i in order), tuple(same), tuple(opposite))
