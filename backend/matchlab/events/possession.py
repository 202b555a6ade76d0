"""Ball possession in every frame (thesis §4.2: "a player has possession of the ball if it is
within a kickable distance").

Two readings are kept apart:

- **possession** is geometric and instantaneous: the players within kickable distance of the
  ball in that frame. ``team`` is the team of the closest such player; a frame where players
  of both teams can kick the ball is ``contested``. This is what the plays IN POSSESSION /
  OUT OF POSSESSION switch on (:mod:`matchlab.concepts.measure.primitives`).
- **ownership** is the team that last had the ball to itself: sole possession or a touch, carried
  forward while the ball travels between players, handed to the restarting team when a
  restart is awarded, and reset at every break in play. The thesis's "percentage of primitive
  spent in possession" (x3, whose mean over teams is exactly 50 %, Table 4.5) and "ball
  ownership time" (x5) need this reading, since a pass in flight still belongs to the passer.

Frames while the clock is stopped (and other dead frames, :func:`~matchlab.events.playmodes.live_mask`)
keep their geometric possession but are owned by nobody: the ball is waiting for a restart.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.events.playmodes import live_mask, restart_team, segments
from matchlab.model.match import Match


def kickable_distance(match: Match, override: float | None = None) -> np.ndarray:
    """(T, 2, N) float, m: centre-to-centre distance within which each player can kick the ball.

    RoboCup: player size + ball size + kickable margin of the player's heterogeneous type in that
    frame (``meta.params["player_types"]`` indexed by :attr:`Match.player_type`; types change
    when the coach substitutes). Other leagues, or RoboCup logs without types:
    ``meta.constants.kickable_distance``. ``override`` replaces every value (a configurable
    possession radius for tracking data).
    """
    shape = match.players.shape[:3]
    if override is not None:
        if not override > 0:
            raise AnalysisError(f"kickable distance must be positive, got {override}")
        return np.full(shape, float(override))
    base = float(match.meta.constants.kickable_distance)
    types = match.meta.params.get("player_types") if match.meta.params else None
    if not types or match.player_type is None:
        return np.full(shape, base)
    sp = match.meta.params.get("server_param", {}) or {}
    ball = float(sp.get("ball_size", match.meta.constants.ball_radius))
    ids = [int(t.get("id", i)) for i, t in enumerate(types)]
    lut = np.full(max(ids) + 1, base)
    for i, t in zip(ids, types):
        size = float(t.get("player_size", sp.get("player_size", match.meta.constants.player_radius)))
        margin = float(t.get("kickable_margin", sp.get("kickable_margin", base - size - ball)))
        lut[i] = size + ball + margin
    pt = match.player_type.astype(np.int64)
    known = (pt >= 0) & (pt < lut.size)
    return np.where(known, lut[np.clip(pt, 0, lut.size - 1)], base)


@dataclass(frozen=True, eq=False)
class Possession:
    """Per-frame possession and ownership of one match (shapes: T frames, 2 teams, N slots).

    ``distance`` (T, 2, N) m from each player to the ball (NaN when absent); ``kickable``
    (T, 2, N) bool; ``team`` (T,) int8 team of the closest kickable player, -1 when nobody can
    kick the ball; ``player`` (T,) int16 that player's slot (-1); ``contested`` (T,) bool both
    teams have a kickable player; ``live`` (T,) bool ball in play (see
    :mod:`matchlab.events.playmodes`); ``owner`` (T,) int8 ball ownership (-1 in dead frames and
    before anyone has had the ball after a break).
    """

    distance: np.ndarray
    reach: np.ndarray
    kickable: np.ndarray
    team: np.ndarray
    player: np.ndarray
    contested: np.ndarray
    live: np.ndarray
    owner: np.ndarray

    def in_possession(self, team: int) -> np.ndarray:
        """(T,) bool: a player of ``team`` is within kickable distance (contested frames count)."""
        return self.kickable[:, team].any(axis=1)

    def owned_pct(self) -> tuple[float, float]:
        """Each team's share (%) of the live frames owned by someone; the two add up to 100."""
        counts = np.bincount(self.owner[self.owner >= 0].astype(np.int64), minlength=2)[:2]
        total = counts.sum()
        if total == 0:
            return (0.0, 0.0)
        return (float(100.0 * counts[0] / total), float(100.0 * counts[1] / total))


def possession(match: Match, kickable: np.ndarray | float | None = None,
               touch_frames: np.ndarray | None = None, touch_teams: np.ndarray | None = None) -> Possession:
    """Possession of every frame, vectorised over the whole match.

    ``kickable``: (T, 2, N) distances from :func:`kickable_distance`, a single radius, or None
    for the league's. ``touch_frames``/``touch_teams`` (optional, from
    :mod:`matchlab.events.touches`): touches give ownership even where nobody is within kickable
    distance (a tackle reaches 2 m in RoboCup).
    """
    if kickable is None or np.isscalar(kickable):
        reach = kickable_distance(match, None if kickable is None else float(kickable))
    else:
        reach = np.asarray(kickable, dtype=np.float64)
        if reach.shape != match.players.shape[:3]:
            raise AnalysisError(f"kickable: expected {match.players.shape[:3]}, got {reach.shape}")
    d = np.linalg.norm(match.players - match.ball[:, None, None, :], axis=-1)
    can = d <= reach  # NaN distances compare False: absent players never possess
    T, _, N = d.shape
    masked = np.where(can, d, np.inf).reshape(T, 2 * N)
    best = np.argmin(masked, axis=1)
    anyone = np.isfinite(masked[np.arange(T), best])
    team = np.where(anyone, best // N, -1).astype(np.int8)
    player = np.where(anyone, best % N, -1).astype(np.int16)
    by_team = can.any(axis=2)
    contested = by_team.all(axis=1)
    live = live_mask(match)
    owner = _ownership(match, live, np.where(contested, -1, team), touch_frames, touch_teams)
    return Possession(d, reach, can, team, player, contested, live, owner)


def _ownership(match: Match, live: np.ndarray, sole: np.ndarray,
               touch_frames: np.ndarray | None, touch_teams: np.ndarray | None) -> np.ndarray:
    """Forward-fill the last team with the ball to itself within each stretch of play."""
    T = sole.size
    mark = sole.astype(np.int8).copy()
    if touch_frames is not None and len(touch_frames):
        # A touch at contact frame f gives the ball to the toucher from f on (later wins).
        mark[np.asarray(touch_frames)] = np.asarray(touch_teams, dtype=np.int8)
    seg = segments(match, live)
    start = np.zeros(T, dtype=bool)
    start[0] = True
    start[1:] = seg[1:] != seg[:-1]
    restart = restart_team(match)
    # The restarting team owns a set piece until somebody has the ball.
    mark = np.where((mark < 0) & start, restart, mark)
    has = (mark >= 0) | start
    idx = np.where(has, np.arange(T), 0)
    np.maximum.accumulate(idx, out=idx)
    owner = mark[idx]
    return np.where(live, owner, -1).astype(np.int8)
