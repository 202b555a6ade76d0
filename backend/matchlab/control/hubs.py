"""Representatives from mined hubs (thesis §5.2): "Ignoring variables which are purely
observable, we select [...] hubs [...]. We add to these the common variables measured for each
concept, then rescale all the variables from 11-a-side to 5-a-side values, as done previously in
section 4.10."

:func:`representative_from_hub` takes a hub as stored (variables with their relations and
thresholds) and its concept's common variables, and returns a :class:`PlayRepresentative`:

- variables a controller cannot rebuild (observable ones such as passes, and controllable ones
  that are not robots in a region, such as team area) are left out and named in ``notes``; a hub
  left with none of its own raises :class:`AnalysisError`;
- counts of players are scaled by the team-size ratio and "closer than the k-th opponent" moves
  to rank round(k x 5 / 11) (:mod:`matchlab.concepts.catalogue.scaling`); when several
  11-a-side variables land on one 5-a-side variable, the strictest value is kept (the lowest for
  '<', the highest for '>': §5.2's "the lowest, or highest, value of the three can be used as
  appropriate");
- percentages of player turns keep their value; every value becomes robots as in Table 5.3;
- common variables join with relation '='.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from matchlab.concepts.catalogue import strategy_catalogue
from matchlab.concepts.catalogue.scaling import equivalent_rank, scale_value
from matchlab.control.strategy import PlayRepresentative, requirement
from matchlab.control.variables import CHAPTER5, rebuildable
from matchlab.errors import AnalysisError

# play concepts whose validity is a half of the pitch (the sub-plays by possession fall in one)
PLAY_OF_CONCEPT = {"IN HOME": "IN HOME", "IHIP": "IN HOME", "IHOP": "IN HOME",
                   "IN AWAY": "IN AWAY", "IAIP": "IN AWAY", "IAOP": "IN AWAY"}
_LABELS = {name: label for label, name in CHAPTER5.items()}


@dataclass(frozen=True)
class HubVariable:
    """One variable of a stored hub, or a common variable (relation '=')."""

    name: str
    relation: str
    value: float


def _rescaled(name: str, value: float, sizes: tuple[int, int]) -> tuple[str, float]:
    """The variable and value a team of ``sizes[1]`` shows for one measured with ``sizes[0]``."""
    try:
        var = strategy_catalogue().get(name)
    except KeyError:  # ch. 5's inverse of x8: a percentage, the same at any team size
        return name, float(value)
    if sizes[0] == sizes[1]:
        return var.name, float(value)
    out = float(scale_value(var, value, home=sizes))
    rank = equivalent_rank(var, home=sizes)
    ts = var.team_size
    if rank is not None and ts.rank is not None and ts.rank_of == "opponent":
        name = var.name[: var.name.rindex("_") + 1] + str(rank)
        return name, out
    return var.name, out


def representative_from_hub(concept: str, variables: Sequence[HubVariable], common: Sequence[HubVariable] = (), *,
                            sizes: tuple[int, int] = (11, 5), source: str = "") -> PlayRepresentative:
    """A play representative from a hub and its concept's common variables (module docstring).

    ``concept`` is the hub's play concept (IN HOME, IN AWAY or one of their possession
    sub-plays); ``sizes`` (measured, controlled) team sizes.
    """
    play = PLAY_OF_CONCEPT.get(concept)
    if play is None:
        raise AnalysisError(f"a strategy is built from play hubs ({', '.join(PLAY_OF_CONCEPT)}), not {concept!r}")
    cat = strategy_catalogue()
    notes, merged = [], {}
    own = 0
    for group, is_common in ((variables, False), (common, True)):
        for hv in group:
            if not rebuildable(hv.name):
                try:
                    v = cat.get(hv.name)
                    what = f"{v.alias} ({v.name})"
                except KeyError:
                    what = hv.name
                notes.append(f"{what} left out: a controller cannot rebuild it")
                continue
            relation = "=" if is_common else hv.relation
            if relation not in (">", "<", "="):
                notes.append(f"{hv.name}: relation {relation!r} left out")
                continue
            name, value = _rescaled(hv.name, hv.value, sizes)
            key = (name, relation)
            if key in merged and merged[key] != value:
                keep = min(merged[key], value) if relation == "<" else max(merged[key], value)
                notes.append(f"{name} {relation}: {sizes[0]}-a-side variables on one {sizes[1]}-a-side "
                             f"variable, kept {keep:.3g}")
                value = keep
            merged[key] = value
            own += not is_common
    if own == 0:
        raise AnalysisError(f"{source or 'the hub'} has no variable a controller can rebuild "
                            f"({'; '.join(notes) or 'no variables'})")
    # chapter 5's own numbers on a 5-a-side team, the variable's name otherwise (Table 4.4's
    # numbers would say the 11-a-side variable)
    labels = _LABELS if sizes[1] == 5 else {}
    reqs = tuple(requirement(name, rel, value, label=labels.get(name, name), team_size=sizes[1])
                 for (name, rel), value in merged.items())
    return PlayRepresentative(play, reqs, source, None, tuple(notes))


def rescaled(strategy, team_size: int):
    """A strategy written for ``strategy.team_size`` robots rewritten for ``team_size``: counts
    scaled by the team-size ratio and ranks moved (the inverse of §4.10's 11 -> 5 when going up;
    used to run Table 5.1's strategies 11 a side)."""
    from matchlab.control.strategy import Strategy

    sizes = (strategy.team_size, int(team_size))
    plays = []
    for rep in strategy.plays:
        raw = [HubVariable(r.name, r.relation, r.value * 100.0 / sizes[0] if r.variable.kind == "percent" else r.value)
               for r in rep.requirements]
        hub = [v for v in raw if v.relation != "="]
        common = [v for v in raw if v.relation == "="]
        plays.append(representative_from_hub(rep.play, hub, common, sizes=sizes, source=f"{rep.source}, {sizes[0]} -> "
                                             f"{sizes[1]} a side"))
    return Strategy(f"{strategy.name} ({sizes[1]} a side)", tuple(plays), strategy.description, sizes[1])
