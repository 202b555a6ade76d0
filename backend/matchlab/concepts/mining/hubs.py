"""Hubs and their measures (thesis §4.1.3, §4.3.3-4.3.4, Table 4.9, Table 5.1).

A hub is a set of significant variables shared by a number of desirable primitives (its
*support*, the thesis's 'dimension of intersection' plus one). A primitive *contains* a hub when
every variable of the hub lies on its desired side. Over the labelled primitives (desirable +
undesirable, indifferent ones left out):

- specificity = desirable primitives containing the hub / all primitives containing it
  (hub 'A' of §4.3.4: 437/482);
- broadness = primitives containing the hub / labelled primitives (482/2036);
- rectangle number = hub size x support (Table 5.1, used to pick representatives).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from matchlab.concepts.mining.bitsets import count_containing
from matchlab.concepts.mining.incidence import LabelledIncidence
from matchlab.errors import AnalysisError

RANKINGS = ("rectangle", "specificity", "broadness", "support", "size")

# A hub shared by fewer desirable primitives than this is thin evidence: §4.7's largest hubs
# (28/28) describe "particular instances of the concept", and a handful of primitives can
# share a hub by chance (§4.8). Offered as a strategy, it carries the warning below.
THIN_SUPPORT = 10


def thin_evidence(support: int) -> str | None:
    """The warning for a hub of ``support`` desirable primitives, or None when it has enough."""
    if support >= THIN_SUPPORT:
        return None
    return (f"thin evidence: the hub is shared by {support} desirable primitive{'s' if support != 1 else ''} "
            f"(fewer than {THIN_SUPPORT}); it may describe a few passes or plays, not the concept (§4.7, §4.8)")


@dataclass(frozen=True)
class Hub:
    """A hub: variables (columns of an incidence matrix, ascending) with their relations and counts.

    ``support`` counts the desirable primitives containing it; ``undesirable`` the undesirable ones
    (None when only the desirable matrix was given). ``n_desirable`` / ``n_undesirable`` are the
    sizes of the set it was counted on.
    """

    indices: tuple[int, ...]
    variables: tuple[str, ...]
    relations: tuple[str, ...]
    support: int
    undesirable: int | None = None
    n_desirable: int | None = None
    n_undesirable: int | None = None

    @property
    def size(self) -> int:
        return len(self.indices)

    @property
    def rectangle_number(self) -> int:
        return self.size * self.support

    @property
    def contained(self) -> int | None:
        """Labelled primitives containing the hub (specificity's denominator, broadness's numerator)."""
        return None if self.undesirable is None else self.support + self.undesirable

    @property
    def specificity(self) -> float | None:
        c = self.contained
        return None if c is None or c == 0 else self.support / c

    @property
    def broadness(self) -> float | None:
        if self.contained is None or self.n_desirable is None or self.n_undesirable is None:
            return None
        total = self.n_desirable + self.n_undesirable
        return None if total == 0 else self.contained / total

    def describe(self) -> str:
        """Thesis notation, e.g. '<x25, x26; R>' (the relation R is the concept's, the same for all hubs)."""
        return "<" + ", ".join(self.variables) + "; R>"

    def to_dict(self) -> dict:
        return {
            "variables": list(self.variables),
            "indices": list(self.indices),
            "relations": list(self.relations),
            "support": self.support,
            "undesirable": self.undesirable,
            "n_desirable": self.n_desirable,
            "n_undesirable": self.n_undesirable,
            "size": self.size,
            "rectangle_number": self.rectangle_number,
            "specificity": self.specificity,
            "broadness": self.broadness,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "Hub":
        return cls(
            indices=tuple(int(i) for i in d["indices"]),
            variables=tuple(d["variables"]),
            relations=tuple(d["relations"]),
            support=int(d["support"]),
            undesirable=None if d.get("undesirable") is None else int(d["undesirable"]),
            n_desirable=None if d.get("n_desirable") is None else int(d["n_desirable"]),
            n_undesirable=None if d.get("n_undesirable") is None else int(d["n_undesirable"]),
        )


def rank_key(by: str):
    """Sort key (descending is better) for hubs: 'rectangle', 'specificity', 'broadness', 'support', 'size'.

    Ties fall back to rectangle number, support, size and finally the variable indices, so a ranking
    is deterministic.
    """
    if by not in RANKINGS:
        raise AnalysisError(f"unknown ranking {by!r}; expected one of {RANKINGS}")

    def key(h: Hub):
        primary = {
            "rectangle": h.rectangle_number,
            "specificity": -1.0 if h.specificity is None else h.specificity,
            "broadness": -1.0 if h.broadness is None else h.broadness,
            "support": h.support,
            "size": h.size,
        }[by]
        return (-primary, -h.rectangle_number, -h.support, -h.size, h.indices)

    return key


@dataclass(frozen=True)
class HubSet:
    """The hubs of one concept's incidence matrix, with the matrix's variables and sizes."""

    hubs: tuple[Hub, ...]
    variables: tuple[str, ...]
    relations: tuple[str, ...]
    n_desirable: int
    n_undesirable: int | None = None
    min_support: int = 1
    params: dict = field(default_factory=dict)  # how it was mined (engine, filters), JSON-safe

    def __len__(self) -> int:
        return len(self.hubs)

    def __iter__(self):
        return iter(self.hubs)

    def ranked(self, by: str = "rectangle") -> list[Hub]:
        return sorted(self.hubs, key=rank_key(by))

    def largest_per_support(self) -> dict[int, Hub]:
        """Table 4.9: for each support, the largest hub (ties: lowest variable indices)."""
        best: dict[int, Hub] = {}
        for h in self.hubs:
            b = best.get(h.support)
            if b is None or (h.size, tuple(-i for i in h.indices)) > (b.size, tuple(-i for i in b.indices)):
                best[h.support] = h
        return dict(sorted(best.items(), reverse=True))

    def variable_frequency(self) -> dict[str, int]:
        """In how many hubs each variable occurs (§4.4: x6 occurs in 58 of the 91 hubs)."""
        counts = np.zeros(len(self.variables), dtype=np.int64)
        for h in self.hubs:
            counts[list(h.indices)] += 1
        return {v: int(c) for v, c in zip(self.variables, counts)}

    def to_dict(self) -> dict:
        return {
            "variables": list(self.variables),
            "relations": list(self.relations),
            "n_desirable": self.n_desirable,
            "n_undesirable": self.n_undesirable,
            "min_support": self.min_support,
            "params": dict(self.params),
            "hubs": [h.to_dict() for h in self.hubs],
        }

    @classmethod
    def from_dict(cls, d: dict) -> "HubSet":
        return cls(
            hubs=tuple(Hub.from_dict(h) for h in d["hubs"]),
            variables=tuple(d["variables"]),
            relations=tuple(d["relations"]),
            n_desirable=int(d["n_desirable"]),
            n_undesirable=None if d.get("n_undesirable") is None else int(d["n_undesirable"]),
            min_support=int(d.get("min_support", 1)),
            params=dict(d.get("params", {})),
        )


def make_hub(
    indices: Iterable[int],
    variables: Sequence[str],
    relations: Sequence[str],
    support: int,
    undesirable: int | None = None,
    n_desirable: int | None = None,
    n_undesirable: int | None = None,
) -> Hub:
    idx = tuple(sorted(int(i) for i in indices))
    return Hub(
        idx, tuple(variables[i] for i in idx), tuple(relations[i] for i in idx),
        int(support), None if undesirable is None else int(undesirable), n_desirable, n_undesirable,
    )


def evaluate_hubs(hubs: Iterable[Hub] | Iterable[Sequence[int]], incidence: LabelledIncidence) -> list[Hub]:
    """Count each hub (a Hub or a sequence of column indices) on ``incidence`` (e.g. held-out primitives).

    Returns new Hubs whose support / undesirable / n_* describe that set (Table 4.13: hubs from
    25 + 25 training passes measured on all 2036).
    """
    index_sets = [tuple(h.indices) if isinstance(h, Hub) else tuple(h) for h in hubs]
    k = len(incidence.variables)
    masks = np.zeros((len(index_sets), k), dtype=bool)
    for r, idx in enumerate(index_sets):
        if any(not 0 <= i < k for i in idx):
            raise AnalysisError(f"hub {idx} refers to a column outside the {k} variables")
        masks[r, list(idx)] = True
    g = count_containing(incidence.desirable, masks)
    b = count_containing(incidence.undesirable, masks)
    nd, nu = len(incidence.desirable), len(incidence.undesirable)
    return [
        make_hub(idx, incidence.variables, incidence.relations, g[r], b[r], nd, nu)
        for r, idx in enumerate(index_sets)
    ]
