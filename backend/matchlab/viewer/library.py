"""Where the viewer gets its matches: the store, through the app's shared LRU of decompressed
matches, plus what replaying needs beyond the arrays (timeline stops, ball owner per frame)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.events import timeline
from matchlab.events.possession import possession
from matchlab.model.match import Match
from matchlab.store import matches as match_store
from matchlab.store.cache import LRU
from matchlab.store.db import read_scope


@dataclass(frozen=True)
class MatchChoice:
    id: int
    label: str
    sha256: str


@dataclass(frozen=True, eq=False)
class ReplayData:
    """A match ready to replay: ``stops`` (K,) goal and kick-off frames; ``owner_team`` and
    ``owner_slot`` (T,) the player in possession (thesis §4.2; -1 when nobody is); ``control``
    the strategy and decisions of the controller that played it, if one did."""

    match_id: int
    match: Match
    stops: np.ndarray
    owner_team: np.ndarray
    owner_slot: np.ndarray
    control: tuple | None = None  # (Strategy, ControlTrack) of a match a controller played (left team)

    def owner(self, frame: int) -> tuple[int, int] | None:
        team = int(self.owner_team[frame])
        return None if team < 0 else (team, int(self.owner_slot[frame]))


def prepare(match_id: int, match: Match, control: tuple | None = None) -> ReplayData:
    pos = possession(match)
    return ReplayData(match_id, match, timeline.jump_frames(match), np.asarray(pos.team), np.asarray(pos.player),
                      control)


class MatchLibrary:
    """Stored matches by id for the viewer (reads go through ``match_cache``, shared with the API)."""

    def __init__(self, database_url: str, match_cache: LRU | None = None):
        self.database_url = database_url
        self.match_cache = match_cache or LRU(size=4)
        self._prepared: LRU[ReplayData] = LRU(size=4)

    def choices(self, limit: int = 500) -> list[MatchChoice]:
        with read_scope(self.database_url) as s:
            page = match_store.list_matches(s, limit=limit)
            return [MatchChoice(r.id, f"#{r.id} {r.team_left} {r.score_left}–{r.score_right} {r.team_right}", r.sha256)
                    for r in page.items]

    def load(self, match_id: int) -> ReplayData:
        """NotFoundError when the match is not stored."""
        with read_scope(self.database_url) as s:
            sha = match_store.get_match_row(s, match_id).sha256

        def load_match() -> Match:
            with read_scope(self.database_url) as s:
                return match_store.load_match(s, match_id)

        def build() -> ReplayData:
            from matchlab.services.control import load_track

            with read_scope(self.database_url) as s:
                found = load_track(s, match_id)
            return prepare(match_id, self.match_cache.get(match_id, load_match), None if found is None else found[:2])

        # keyed by content too: a deleted match's id can be given to a new one
        return self._prepared.get((match_id, sha), build)
