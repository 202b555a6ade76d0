"""The next strategy's plays from hubs mined on our own matches (thesis §5.2 as the learning loop
of Fig. 5.4 applies it, :mod:`matchlab.services.learning`).

§5.2: "Ignoring variables which are purely observable, we select [...] the most significant hubs
from the IN HOME and IN AWAY play concepts [...] We add to these the common variables measured
for each concept". The possession sub-plays (IHIP, IHOP / IAIP, IAOP) fall in one half each and
give candidates for that half's play. Pure: hubs and variable classes in, a
:class:`~matchlab.control.strategy.PlayRepresentative` out.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from matchlab.concepts.catalogue import strategy_catalogue
from matchlab.concepts.classify.variables import VariableClasses
from matchlab.concepts.mining.hubs import Hub
from matchlab.control.hubs import HubVariable, representative_from_hub
from matchlab.control.strategy import PlayRepresentative
from matchlab.control.variables import rebuildable
from matchlab.errors import AnalysisError

# The controller rebuilds two plays (§5.3); their possession sub-plays fall in the same half
PLAY_CONCEPTS = {"IN HOME": ("IN HOME", "IHIP", "IHOP"), "IN AWAY": ("IN AWAY", "IAIP", "IAOP")}


@dataclass(frozen=True, eq=False)
class Pick:
    """The hub a play of the next strategy comes from."""

    play: str
    concept: str
    hub: Hub
    source: str  # "closed" or "ranked": which list of the run holds it
    rebuildable: tuple[str, ...]

    def brief(self) -> dict:
        h = self.hub
        return {"play": self.play, "concept": self.concept, "variables": list(h.variables),
                "relations": list(h.relations), "rebuildable": list(self.rebuildable), "support": h.support,
                "specificity": h.specificity, "rectangle_number": h.rectangle_number,
                "rebuildable_rectangle": len(self.rebuildable) * h.support}


def _separation(classes: VariableClasses) -> dict[str, float]:
    """|Ga - Ba| / range per variable: how far apart the desirable and undesirable averages are."""
    out = {}
    for name, ga, ba, rng in zip(classes.names, classes.desirable_mean, classes.undesirable_mean,
                                 classes.value_range):
        sep = abs(ga - ba) / rng if rng and math.isfinite(rng) and rng > 0 else 0.0
        out[name] = sep if math.isfinite(sep) else 0.0
    return out


def representative(concept: str, names: Sequence[str], relations: Sequence[str], classes: VariableClasses, n: int,
                   source: str) -> PlayRepresentative:
    """A play representative of hub variables ``names`` (what :func:`control.hub_representative`
    makes of a stored hub, §5.2): each at its threshold, plus the concept's common variables."""
    thresholds = {v.name: v.threshold for v in classes.significant}
    own = [HubVariable(v, r, float(thresholds[v])) for v, r in zip(names, relations) if v in thresholds]
    common = [HubVariable(c.name, "=", float(c.value)) for c in classes.common
              if c.value is not None and _exists(c.name, n)]
    return representative_from_hub(concept, own, common, sizes=(n, n), source=source)


def _exists(name: str, n: int) -> bool:
    """False for Table 4.4's variables of a rank an ``n``-a-side match cannot have (closer than the
    7th opponent, marked by 6 players, with 5 a side): constant there, so always common, and
    nothing for a controller to do."""
    try:
        rank = strategy_catalogue().get(name).team_size.rank
    except KeyError:
        return True
    return rank is None or rank <= n


def best_pick(play: str, candidates: Mapping[str, tuple[Sequence[tuple[str, Hub]], VariableClasses]], n: int,
              label: str, max_variables: int = 7) -> tuple[Pick, PlayRepresentative] | None:
    """(Pick, representative) of the largest rebuildable hub of ``play``'s concepts, or None.

    ``candidates``: per concept mined, its hubs as (source, hub) and its variable classes.

    A hub mined from a few matches holds most variables (nearly every one separates two
    primitives); the representative keeps its ``max_variables`` rebuildable variables whose
    desirable and undesirable averages lie furthest apart (Table 5.1's hold 5 to 7). Every
    primitive holding the hub holds that part of it, so it is a hub of at least the same support;
    hubs are ranked by the rectangle of what is kept (variables kept x support).
    """
    best = None
    for concept in PLAY_CONCEPTS[play]:
        if concept not in candidates:
            continue
        pool, classes = candidates[concept]
        sep = _separation(classes)
        for source, hub in pool:
            names = sorted((v for v in hub.variables if rebuildable(v)), key=lambda v: -sep.get(v, 0.0))
            names = tuple(names[:max_variables])
            if not names:
                continue
            key = (len(names) * hub.support, hub.specificity or 0.0, hub.support, -hub.size)
            if best is None or key > best[0]:
                best = (key, Pick(play, concept, hub, source, names), classes)
    if best is None:
        return None
    _, pick, classes = best
    rel = dict(zip(pick.hub.variables, pick.hub.relations))
    try:
        rep = representative(pick.concept, pick.rebuildable, [rel[v] for v in pick.rebuildable], classes, n,
                             f"{label} {pick.concept} hub")
    except AnalysisError:
        return None
    return pick, rep
