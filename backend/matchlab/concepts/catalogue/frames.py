"""Per-frame quantities of one match, computed once and shared by every variable (Listing 4.2).

A :class:`FrameTable` holds a match restricted to the frames some primitive needs (``frames``,
sorted T indices; F of them) and computes named **columns** on demand, each an array whose
first axis is F. Columns are built by functions registered with :func:`column` in the modules
of this package (counts, space, marking, play); each is computed once per table and cached, so
a variable's cost is an aggregation, never a second pass over the frames.

Team-view columns have a team axis right after the frame axis: index ``h`` gives the value
"seen from team h" (h is home, 1 - h the opponents).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.events.detect import MatchEvents
from matchlab.model.match import Match

_BUILDERS: dict[str, Callable[["FrameTable"], np.ndarray]] = {}
MAX_RANK = 11  # the thesis's tables count up to the 11th opponent


def column(name: str):
    """Register ``fn(table) -> (F, ...) array`` as the builder of column ``name``."""

    def deco(fn):
        if name in _BUILDERS:
            raise ValueError(f"column {name!r} registered twice")
        _BUILDERS[name] = fn
        return fn

    return deco


def column_names() -> tuple[str, ...]:
    return tuple(sorted(_BUILDERS))


class FrameTable:
    """One match on a subset of its frames, with lazily computed, cached columns."""

    def __init__(self, match: Match, events: MatchEvents, frames: np.ndarray):
        frames = np.asarray(frames, dtype=np.int64)
        if frames.ndim != 1 or (frames.size and (np.any(np.diff(frames) <= 0) or frames[0] < 0
                                                or frames[-1] >= match.n_frames)):
            raise AnalysisError("frames must be ascending unique frame indices of the match")
        self.match = match
        self.events = events
        self.frames = frames
        self.pitch = match.pitch
        self.ball = match.ball[frames]  # (F, 2)
        self.players = match.players[frames]  # (F, 2, N, 2)
        self.present = ~np.isnan(self.players[..., 0])  # (F, 2, N)
        self._cache: dict[str, np.ndarray] = {}

    @property
    def n(self) -> int:
        return int(self.frames.size)

    @property
    def n_slots(self) -> int:
        return int(self.players.shape[2])

    def position(self, frames: np.ndarray) -> np.ndarray:
        """Rows of this table holding the given T indices (they must be in it)."""
        frames = np.asarray(frames, dtype=np.int64)
        if frames.size == 0:
            return np.zeros(0, dtype=np.int64)
        pos = np.searchsorted(self.frames, frames)
        if self.n == 0 or np.any(pos >= self.n) or np.any(self.frames[np.minimum(pos, self.n - 1)] != frames):
            raise AnalysisError("a primitive needs a frame the frame table does not hold")
        return pos

    def get(self, name: str) -> np.ndarray:
        if name not in self._cache:
            try:
                build = _BUILDERS[name]
            except KeyError:
                raise AnalysisError(f"unknown per-frame column {name!r}") from None
            self._cache[name] = build(self)
        return self._cache[name]
