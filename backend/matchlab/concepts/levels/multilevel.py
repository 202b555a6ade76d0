"""Propagation of variables and hubs across levels (thesis §4.9, Tables 4.15-4.17).

A level N+1 concept γ (IN HOME) and its two level N sub-concepts α, β (IHIP, IHOP):

- variable mapping (Table 4.15): a variable *appears* in a concept when it is in at least one of
  its hubs. Over all variables: insignificant = in none of the three concepts, partially
  significant = in one or two, significant = in all three; conflicting = significant with the
  same relation in α and β but the opposite one in γ;
- aggregate match (Table 4.16): every OR-aggregate (union) of an α hub and a β hub is compared
  with every γ hub. Hubs are sets of (variable, relation) items, so a variable on the other side
  of the mean does not match. The match of an aggregate A to a γ hub G is the share of G's
  variables matched, less one share per variable of A not in G:
  ``1 - |G Δ A| / |G|`` (floored at 0). §4.9.1: a 5-variable G inside a 6-variable A is an 80 %
  match; a 3-variable A inside a 6-variable G is 50 %. Each γ hub keeps its best match;
- refined match (Table 4.17): the same with the partially significant variables removed from
  every hub first.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from matchlab.concepts.mining.bitsets import pack_bits
from matchlab.concepts.mining.hubs import Hub, HubSet

# Table 4.16's columns, in percent; the last bin includes 100.
BINS = ((50, 60), (60, 70), (70, 80), (80, 85), (85, 90), (90, 95), (95, 100))


def appearing(hubs: HubSet | Iterable[Hub]) -> dict[str, str]:
    """Variable -> relation for every variable in at least one hub."""
    out: dict[str, str] = {}
    for h in hubs:
        out.update(zip(h.variables, h.relations))
    return out


@dataclass(frozen=True)
class VariableMapping:
    """Table 4.15 for one (γ, α, β) trio."""

    insignificant: tuple[str, ...]
    partial: tuple[str, ...]
    significant: tuple[str, ...]
    conflicting: tuple[str, ...]

    def counts(self) -> dict[str, int]:
        return {k: len(getattr(self, k)) for k in ("insignificant", "partial", "significant", "conflicting")}

    def to_dict(self) -> dict:
        return {k: list(getattr(self, k)) for k in ("insignificant", "partial", "significant", "conflicting")}

    @classmethod
    def from_dict(cls, d: dict) -> "VariableMapping":
        return cls(*(tuple(d[k]) for k in ("insignificant", "partial", "significant", "conflicting")))


def map_variables(gamma: HubSet, alpha: HubSet, beta: HubSet, variables: Sequence[str]) -> VariableMapping:
    """Table 4.15 over ``variables`` (all the variables measured, e.g. the 66 of §4.4)."""
    g, a, b = appearing(gamma), appearing(alpha), appearing(beta)
    groups: dict[int, list[str]] = {0: [], 1: [], 2: [], 3: []}
    for v in variables:
        groups[(v in g) + (v in a) + (v in b)].append(v)
    conflicting = [v for v in groups[3] if a[v] == b[v] != g[v]]
    return VariableMapping(tuple(groups[0]), tuple(groups[1] + groups[2]), tuple(groups[3]), tuple(conflicting))


@dataclass(frozen=True)
class AggregateMatch:
    """Table 4.16 / 4.17 row: the best match (0-1) of each γ hub and their histogram."""

    best: tuple[float, ...]  # per γ hub, in γ's order
    n_gamma: int

    @property
    def exact(self) -> int:
        """γ hubs described exactly (§4.9.2: 228 of 355)."""
        return int(sum(1 for m in self.best if m >= 1 - 1e-12))

    def histogram(self) -> dict[str, int]:
        """Counts per Table 4.16 bin ('50-60' ... '95-100') plus 'below 50'."""
        pct = np.round(np.asarray(self.best, dtype=float) * 100, 9)
        out = {"below 50": int((pct < BINS[0][0]).sum())}
        for lo, hi in BINS:
            upper = pct <= hi if hi == 100 else pct < hi
            out[f"{lo}-{hi}"] = int(((pct >= lo) & upper).sum())
        return out

    def to_dict(self) -> dict:
        return {"best": list(self.best), "n_gamma": self.n_gamma, "exact": self.exact, "histogram": self.histogram()}

    @classmethod
    def from_dict(cls, d: dict) -> "AggregateMatch":
        return cls(tuple(float(x) for x in d["best"]), int(d["n_gamma"]))


def match_fraction(gamma_items: set, aggregate_items: set) -> float:
    """§4.9.1's measure for one pair: 1 - |G Δ A| / |G|, at least 0."""
    if not gamma_items:
        return 0.0
    return max(0.0, 1.0 - len(gamma_items ^ aggregate_items) / len(gamma_items))


def _items(hub: Hub, drop: set[str]) -> frozenset[tuple[str, str]]:
    return frozenset((v, r) for v, r in zip(hub.variables, hub.relations) if v not in drop)


def aggregate_match(
    gamma: HubSet | Sequence[Hub],
    alpha: HubSet | Sequence[Hub],
    beta: HubSet | Sequence[Hub],
    ignore: Iterable[str] = (),
    include_single: bool = False,
) -> AggregateMatch:
    """Best OR-aggregate match of every γ hub (Table 4.16); ``ignore`` variables are removed first
    (pass the partially significant ones for Table 4.17). ``include_single`` also offers each α or
    β hub on its own as an aggregate (the thesis combines one of each)."""
    drop = set(ignore)
    g_sets = [s for s in (_items(h, drop) for h in gamma) if s]
    a_sets = list({_items(h, drop) for h in alpha})
    b_sets = list({_items(h, drop) for h in beta})
    if include_single:
        a_sets.append(frozenset())
        b_sets.append(frozenset())
    universe = sorted(set().union(*g_sets, *a_sets, *b_sets)) if (g_sets or a_sets or b_sets) else []
    pos = {item: i for i, item in enumerate(universe)}

    def pack(sets):
        bits = np.zeros((len(sets), max(1, len(universe))), dtype=bool)
        for r, s in enumerate(sets):
            bits[r, [pos[i] for i in s]] = True
        return pack_bits(bits)

    G, A, B = pack(g_sets), pack(a_sets), pack(b_sets)
    best = []
    for r, gs in enumerate(g_sets):
        size = len(gs)
        top = 0.0
        for start in range(0, len(A), 256):  # a block of α hubs against all β hubs
            union = A[start:start + 256, None, :] | B[None, :, :]
            diff = np.bitwise_count(union ^ G[r]).sum(-1)
            if diff.size:
                top = max(top, 1.0 - float(diff.min()) / size)
        best.append(max(0.0, top))
    return AggregateMatch(tuple(best), len(g_sets))
