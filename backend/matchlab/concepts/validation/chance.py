"""How likely a hub is to occur by chance (thesis §4.8, Fig. 4.16).

The thesis estimates each variable's probability of occurring (lying on its desired side) over
a sample of primitives, measures linked variables together, and multiplies: the chance that a
primitive contains a hub. A measured hub whose frequency (support / desirable primitives) lies
above that curve is unlikely to be a chance occurrence.

Estimate used here: p_j = fraction of *all* given primitives (desirable and undesirable stacked)
on the desired side of variable j; for a hub, variables listed together in ``groups`` (linked
variables, e.g. the players closer to the ball than each opponent) contribute the measured joint
fraction of the hub's variables of that group, and the others the product of their p_j (an
independence assumption). :func:`chance_p_value` turns that into the binomial probability of at
least the observed support among the desirable primitives.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import numpy as np
from scipy.stats import binom

from matchlab.concepts.mining.hubs import Hub, HubSet
from matchlab.errors import AnalysisError


def chance_probability(hub: Hub | Sequence[int], matrix: np.ndarray, groups: Iterable[Sequence[int]] = ()) -> float:
    """P(a primitive contains the hub by chance); ``matrix`` (n, k) bool over all primitives."""
    m = np.asarray(matrix, dtype=bool)
    if m.ndim != 2 or len(m) == 0:
        raise AnalysisError(f"need a non-empty (n, k) incidence matrix, got shape {m.shape}")
    idx = set(hub.indices if isinstance(hub, Hub) else (int(i) for i in hub))
    p = 1.0
    for group in groups:
        linked = sorted(idx & set(int(g) for g in group))
        if linked:
            p *= float(m[:, linked].all(axis=1).mean())
            idx -= set(linked)
    for j in sorted(idx):
        p *= float(m[:, j].mean())
    return p


def chance_p_value(hub: Hub, matrix: np.ndarray, groups: Iterable[Sequence[int]] = ()) -> float:
    """P(at least ``hub.support`` of its ``n_desirable`` primitives contain it by chance)."""
    if hub.n_desirable is None:
        raise AnalysisError("the hub's number of desirable primitives is unknown")
    return float(binom.sf(hub.support - 1, hub.n_desirable, chance_probability(hub, matrix, groups)))


def chance_curve(hubs: HubSet, matrix: np.ndarray, groups: Iterable[Sequence[int]] = ()) -> dict[int, tuple[float, float]]:
    """Fig. 4.16: for each hub size, (frequency of the most frequent hub of that size, its chance probability)."""
    groups = [tuple(g) for g in groups]
    best: dict[int, Hub] = {}
    for h in hubs.hubs:
        b = best.get(h.size)
        if b is None or (h.support, tuple(-i for i in h.indices)) > (b.support, tuple(-i for i in b.indices)):
            best[h.size] = h
    return {
        size: (h.support / max(hubs.n_desirable, 1), chance_probability(h, matrix, groups))
        for size, h in sorted(best.items())
    }
