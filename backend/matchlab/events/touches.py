"""Ball touches: kicks, tackles and goalie catches (the skills level of thesis Fig. 4.7).

RoboCup logs record every action exactly: each player's cumulative ``kick``, ``tackle`` and
``catch`` counters (:attr:`Match.counters`) increase in the frame after the one whose state the
action was applied to, and the player's state bits say so too (0x2 kicked, 0x1000 tackled,
0x10 caught; 0x4 / 0x2000 / 0x20 mark a failed attempt). A touch is recorded at its **contact
frame** ``f``: the last frame before the counter rises, in which the ball is still at the
player (within kickable distance for a kick); in frame ``f + 1`` it already moves with the new
velocity. A failed tackle also raises the counter (with the fault bit): it touched nothing
and is dropped. :func:`counter_check` compares counters and bits.

Tracking logs have no counters: :func:`infer_touches` finds frames where the ball's velocity
changes by more than its free-rolling decay explains while a player is near the ball.

Several players may touch the ball in the same frame (a scramble). Every action is a row (so
every counter rise is accounted for); the touch by the player closest to the ball is that
frame's ``primary`` one, which passes, shots and ownership use; ``touchers`` says how many
players touched the ball in that frame and ``contested`` whether both teams were among them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.model.match import Match

KICK, TACKLE, CATCH = 0, 1, 2
KIND_NAMES = ("kick", "tackle", "catch")

# rcssserver player STATE bits (types.h)
STATE_KICK, STATE_KICK_FAULT = 0x2, 0x4
STATE_CATCH, STATE_CATCH_FAULT = 0x10, 0x20
STATE_TACKLE, STATE_TACKLE_FAULT = 0x1000, 0x2000


@dataclass(frozen=True)
class Touches:
    """One row per action, by contact frame and then distance to the ball. ``frame`` (E,)
    int64 contact frame (T index); ``team`` (E,) int8; ``slot`` (E,) int16; ``kind`` (E,) int8
    (KICK, TACKLE, CATCH); ``primary`` (E,) bool the closest toucher of its frame; ``touchers``
    (E,) int16 players touching in that frame; ``contested`` (E,) bool both teams did."""

    frame: np.ndarray
    team: np.ndarray
    slot: np.ndarray
    kind: np.ndarray
    primary: np.ndarray
    touchers: np.ndarray
    contested: np.ndarray
    source: str  # "counters" or "inferred"

    def __len__(self) -> int:
        return int(self.frame.size)

    def subset(self, mask: np.ndarray) -> "Touches":
        return Touches(self.frame[mask], self.team[mask], self.slot[mask], self.kind[mask],
                       self.primary[mask], self.touchers[mask], self.contested[mask], self.source)

    def primaries(self) -> "Touches":
        """One touch per contact frame: the closest player's."""
        return self.subset(self.primary)

    def player_id(self) -> np.ndarray:
        """(E,) int64 a single integer per player: team * 1000 + slot."""
        return self.team.astype(np.int64) * 1000 + self.slot


def _rises(counters: np.ndarray) -> np.ndarray:
    """(T, 2, N) bool: the counter is higher than in the previous frame (never in frame 0)."""
    up = np.zeros(counters.shape, dtype=bool)
    up[1:] = counters[1:] > counters[:-1]
    return up


def action_rises(match: Match) -> dict[str, np.ndarray]:
    """(T, 2, N) bool per action name: the counter rose in that frame (successful actions only)."""
    if match.counters is None:
        raise AnalysisError("the match has no action counters (not a RoboCup log)")
    names = match.counter_names
    out = {}
    state = match.player_state if match.player_state is not None else np.zeros(match.players.shape[:3], np.int32)
    faults = {"kick": 0, "tackle": STATE_TACKLE_FAULT, "catch": STATE_CATCH_FAULT}
    for name in KIND_NAMES:
        if name not in names:
            continue
        up = _rises(match.counters[..., names.index(name)])
        if faults[name]:
            up &= (state & faults[name]) == 0
        out[name] = up
    return out


def touches_from_counters(match: Match) -> Touches:
    """Every successful kick, tackle and catch of a RoboCup log, from its counters."""
    rises = action_rises(match)
    parts = []
    for kind, name in enumerate(KIND_NAMES):
        if name in rises:
            f, t, k = np.nonzero(rises[name])
            parts.append((f - 1, t, k, np.full(f.size, kind)))
    if not parts:
        return _empty("counters")
    f, t, k, kind = (np.concatenate(x) for x in zip(*parts))
    return _one_per_frame(match, f, t, k, kind, "counters")


def _one_per_frame(match: Match, f, t, k, kind, source: str) -> Touches:
    f = np.maximum(f, 0)
    d = np.linalg.norm(match.players[f, t, k] - match.ball[f], axis=-1)
    d = np.where(np.isnan(d), np.inf, d)
    order = np.lexsort((d, f))
    f, t, k, kind = f[order], t[order], k[order], kind[order]
    first = np.ones(f.size, dtype=bool)
    first[1:] = f[1:] != f[:-1]
    starts = np.flatnonzero(first)
    group = np.cumsum(first) - 1
    per_frame = np.diff(np.append(starts, f.size))
    right = np.add.reduceat(t.astype(np.int64), starts) if f.size else np.zeros(0, np.int64)
    contested = ((right > 0) & (right < per_frame))[group]
    return Touches(f.astype(np.int64), t.astype(np.int8), k.astype(np.int16), kind.astype(np.int8),
                   first, per_frame[group].astype(np.int16), contested, source)


def _empty(source: str) -> Touches:
    z = np.zeros(0, dtype=np.int64)
    return Touches(z, z.astype(np.int8), z.astype(np.int16), z.astype(np.int8), z.astype(bool),
                   z.astype(np.int16), z.astype(bool), source)


def ball_decay(match: Match) -> float:
    """Per-frame factor by which a free ball's speed shrinks.

    RoboCup: ``server_param.ball_decay`` (0.94 per 100 ms cycle). Elsewhere
    ``constants.extra["ball_decay"]`` when given, else the RoboCup value rescaled to the log's
    frame rate (0.94 per 0.1 s), a reasonable carpet-and-golf-ball guess.
    """
    sp = (match.meta.params or {}).get("server_param") or {}
    if "ball_decay" in sp:
        return float(sp["ball_decay"])
    extra = match.meta.constants.extra or {}
    if extra.get("ball_decay"):
        return float(extra["ball_decay"])
    rate = match.meta.frame_rate_hz or 10.0
    return float(0.94 ** (10.0 / rate))


def ball_velocity(match: Match) -> np.ndarray:
    """(T, 2) m/s: the log's ball velocity, or backward differences of the ball's position."""
    if match.ball_vel is not None and np.isfinite(match.ball_vel).any():
        return match.ball_vel
    T = match.n_frames
    v = np.zeros_like(match.ball)
    dt = np.diff(match.t)
    good = dt > 0
    v[1:][good] = np.diff(match.ball, axis=0)[good] / dt[good][:, None]
    # Repeated frames (clock stopped) keep the last velocity.
    idx = np.where(np.concatenate([[True], good]), np.arange(T), 0)
    np.maximum.accumulate(idx, out=idx)
    v = v[idx]
    return v


def infer_touches(match: Match, reach: np.ndarray, *, min_dv: float | None = None,
                  reach_factor: float = 1.0, merge_runs: bool = False) -> Touches:
    """Kicks inferred from the ball's motion, for logs without action counters.

    A kick is assumed between frames ``f - 1`` and ``f`` when the ball's velocity at ``f``
    differs from the decayed velocity at ``f - 1`` by more than ``min_dv`` (m/s; default 3.5 %
    of the league's top ball speed, about 1 m/s in RoboCup, or 0.3 m/s when unknown) and some
    player is within ``reach_factor`` × his kickable distance (``reach``, (T, 2, N) m) of the
    ball at ``f - 1``; the closest such player kicked it. ``merge_runs`` keeps only the first of
    consecutive such frames (for noisy camera data where one kick spreads over two frames).

    On the shared RoboCup logs with their counters hidden this finds the counters' kicks (same
    player, same frame) with a precision of about 0.98 and a recall of 0.83-0.96: the misses
    are soft touches that change the ball's velocity less than the server's ball noise.
    """
    T = match.n_frames
    if T < 2:
        return _empty("inferred")
    v = ball_velocity(match)
    decay = ball_decay(match)
    top = match.meta.constants.ball_max_speed
    thr = float(min_dv) if min_dv is not None else (0.035 * top if top > 0 else 0.3)
    dv = np.zeros(T)
    dv[1:] = np.linalg.norm(v[1:] - decay * v[:-1], axis=1)
    jump = (dv > thr) & ~match.stopped
    jump[0] = False
    if merge_runs:
        jump[1:] &= ~jump[:-1].copy()
    f = np.flatnonzero(jump)
    c = f - 1
    d = np.linalg.norm(match.players[c] - match.ball[c][:, None, None, :], axis=-1)
    near = d <= reach_factor * reach[c]
    # an explicit width: reshape(0, -1) cannot infer it when no frame has a velocity jump
    d = np.where(near, d, np.inf).reshape(c.size, 2 * match.n_slots)
    best = np.argmin(d, axis=1) if c.size else np.zeros(0, np.int64)
    ok = np.isfinite(d[np.arange(c.size), best]) if c.size else np.zeros(0, bool)
    N = match.n_slots
    c, best = c[ok], best[ok]
    return Touches(c.astype(np.int64), (best // N).astype(np.int8), (best % N).astype(np.int16),
                   np.full(c.size, KICK, np.int8), np.ones(c.size, bool), np.ones(c.size, np.int16),
                   np.zeros(c.size, bool), "inferred")


@dataclass(frozen=True)
class CounterCheck:
    """How the action counters and the state bits agree, per action (RoboCup logs).

    ``counter``: counter rises; ``bit``: frames with the success bit set that start a run of it
    (a tackle's bit stays set while the player is frozen); ``both``: rises whose frame carries
    the bit; ``counter_only`` / ``bit_only`` the rest.
    """

    counter: dict[str, int]
    bit: dict[str, int]
    both: dict[str, int]
    counter_only: dict[str, int]
    bit_only: dict[str, int]

    def agreement(self, name: str) -> float:
        n = self.counter[name] + self.bit_only[name]
        return 1.0 if n == 0 else self.both[name] / n


def counter_check(match: Match) -> CounterCheck:
    """Compare each successful action counter rise with the player's state bit in that frame.

    Disagreements are expected and rare: a kick in cycle 3000 (at half time, which has no show
    line) raises the counter in cycle 3001's frame without the bit, and a failed kick during a
    stoppage sets the kick bit together with the fault bit without counting.
    """
    if match.counters is None or match.player_state is None:
        raise AnalysisError("the match has no action counters and state bits")
    rises = action_rises(match)
    st = match.player_state
    bits = {"kick": (STATE_KICK, STATE_KICK_FAULT), "tackle": (STATE_TACKLE, STATE_TACKLE_FAULT),
            "catch": (STATE_CATCH, STATE_CATCH_FAULT)}
    out: dict[str, dict[str, int]] = {k: {} for k in ("counter", "bit", "both", "counter_only", "bit_only")}
    for name, up in rises.items():
        ok_bit, fault = bits[name]
        on = ((st & ok_bit) != 0) & ((st & fault) == 0)
        first = on.copy()
        first[1:] &= ~on[:-1]
        bit = first if name == "tackle" else on
        out["counter"][name] = int(up.sum())
        out["bit"][name] = int(bit.sum())
        out["both"][name] = int((up & on).sum())
        out["counter_only"][name] = int((up & ~on).sum())
        out["bit_only"][name] = int((bit & ~up).sum())
    return CounterCheck(**out)


def touches(match: Match, reach: np.ndarray) -> Touches:
    """Touches from the counters when the log has them, else inferred from the ball's motion."""
    if match.counters is not None and any(n in match.counter_names for n in KIND_NAMES):
        return touches_from_counters(match)
    return infer_touches(match, reach)
