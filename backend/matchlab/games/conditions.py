"""The seven winning conditions of the Space-Time Possession Game (thesis §3.2.1, i-vii).

i.   the team that holds the largest distributed area after N clock ticks;
ii.  the team that holds the largest contiguous area after N clock ticks;
iii. the first team to hold M distributed grid squares;
iv.  the first team to hold M contiguous grid squares;
v.   the first team to hold M distributed grid squares for N clock ticks;
vi.  the first team to hold M contiguous grid squares for N clock ticks;
vii. the first team to link either end of the pitch with one contiguous set of claimed squares.

Readings (the thesis lists the conditions without details):

- "Hold" means own exclusively (shared cells count for neither side, see :mod:`.grid`).
- "Contiguous" is 8-connected by default, matching the 8-neighbourhood players move in.
- A condition is checked at the end of every tick (after every player has moved), from tick 1;
  the opening position, symmetric by construction, is not judged.
- When both teams meet a "first to" condition at the same tick, the larger measure (area, or
  distributed area for vii) wins; equal measures are a draw. A game that reaches the tick limit
  without a winner under iii-vii is a draw. "For N clock ticks" (v, vi) means N consecutive
  ticks at or above M.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.games.grid import contiguous_area, distributed_areas, links_ends

KINDS = {
    "i": "largest-area",
    "ii": "largest-contiguous",
    "iii": "first-to-area",
    "iv": "first-to-contiguous",
    "v": "hold-area",
    "vi": "hold-contiguous",
    "vii": "link-ends",
}
_NEEDS_CELLS = {"first-to-area", "first-to-contiguous", "hold-area", "hold-contiguous"}


@dataclass(frozen=True)
class WinCondition:
    """One of the conditions i-vii. ``cells`` is M (iii-vi), ``hold`` is N (v, vi).

    For i and ii, N is the game length (``StpgConfig.ticks``); for iii-vii that length is the
    limit after which the game is drawn.
    """

    kind: str = "largest-area"
    cells: int = 0
    hold: int = 0
    connectivity: int = 8

    def __post_init__(self) -> None:
        kind = KINDS.get(self.kind, self.kind)
        if kind not in KINDS.values():
            raise AnalysisError(f"unknown winning condition {self.kind!r}; expected one of "
                                f"{sorted(KINDS)} or {sorted(KINDS.values())}")
        object.__setattr__(self, "kind", kind)
        if kind in _NEEDS_CELLS and self.cells < 1:
            raise AnalysisError(f"condition {kind} needs cells (M) >= 1, got {self.cells}")
        if kind.startswith("hold") and self.hold < 1:
            raise AnalysisError(f"condition {kind} needs hold (N) >= 1, got {self.hold}")

    @property
    def contiguous(self) -> bool:
        return self.kind.endswith("contiguous")


def measure(cond: WinCondition, own: np.ndarray) -> np.ndarray:
    """(2,) int: what the condition compares for one ownership map own (H, W).

    Distributed or contiguous area; for link-ends, 1 where the team links the ends.
    """
    if cond.kind == "link-ends":
        return np.array([links_ends(own, t, cond.connectivity) for t in (0, 1)], dtype=np.int64)
    if cond.contiguous:
        return np.array([contiguous_area(own, t, cond.connectivity) for t in (0, 1)])
    return distributed_areas(own).astype(np.int64)


def _larger(values: np.ndarray) -> int | None:
    if values[0] == values[1]:
        return None
    return int(np.argmax(values))


class Referee:
    """Judges a condition tick by tick: ``judge(tick, own)`` -> (finished, winner or None)."""

    def __init__(self, cond: WinCondition, ticks: int):
        self.cond = cond
        self.ticks = ticks
        self._run = np.zeros(2, dtype=np.int64)  # consecutive ticks at or above M (v, vi)

    def judge(self, tick: int, own: np.ndarray) -> tuple[bool, int | None]:
        cond = self.cond
        value = measure(cond, own)
        last = tick >= self.ticks
        if cond.kind in ("largest-area", "largest-contiguous"):
            return (True, _larger(value)) if last else (False, None)
        if cond.kind == "link-ends":
            met = value.astype(bool)
            tiebreak = distributed_areas(own)
        else:
            met = value >= cond.cells
            tiebreak = value
            if cond.kind.startswith("hold"):
                self._run = np.where(met, self._run + 1, 0)
                met = self._run >= cond.hold
        if met.all():
            return True, _larger(tiebreak)
        if met.any():
            return True, int(np.argmax(met))
        return last, None
