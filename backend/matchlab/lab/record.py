"""Every lab session recorded as a match: the filtered state at each camera frame, written as a
matchlab tracking log (JSON Lines, :mod:`matchlab.io.tracking`) and stored like any upload, so it
shows in the matches list and feeds the analysis (the thesis's loop closed: a controller built
from hubs plays, its play is measured again).

Team 0 is the left team, as everywhere; our team is named by its colour and strategy. What the
strategy asked for (its targets, field frame) goes in the log's metadata summary only as counts;
the frames hold where the robots were, which is what an analysis reads.
"""

from __future__ import annotations

import io
import time
from datetime import datetime, timezone

import numpy as np

from matchlab.io import read_match
from matchlab.io.tracking import write_tracking_jsonl
from matchlab.model.match import Match, MatchMeta, TeamInfo
from matchlab.robots.league import League
from matchlab.robots.league import league_constants
from matchlab.robots.state import WorldState

MIN_FRAMES = 10  # a session shorter than this is not worth a match row


class SessionRecorder:
    def __init__(self, league: League, team_names: tuple[str, str], *, started: float | None = None):
        self.league = league
        self.team_names = team_names
        self.started = started if started is not None else time.time()
        self.t: list[float] = []
        self.ball: list[np.ndarray] = []
        self.ball_vel: list[np.ndarray] = []
        self.robots: list[np.ndarray] = []
        self.vel: list[np.ndarray] = []
        self.score: list[tuple[int, int]] = []
        self.targeted = 0

    def __len__(self) -> int:
        return len(self.t)

    def add(self, world: WorldState, score: tuple[int, int], targets: np.ndarray | None) -> None:
        """One frame; ``score`` (left team, right team) as the world's teams."""
        if self.t and world.t <= self.t[-1]:
            return  # a repeated frame (a restarted vision clock) would break the log's time
        self.t.append(float(world.t))
        self.ball.append(np.asarray(world.ball, dtype=float).copy())
        self.ball_vel.append(np.asarray(world.ball_vel, dtype=float).copy())
        self.robots.append(np.asarray(world.robots, dtype=float).copy())
        self.vel.append(np.asarray(world.robot_vel, dtype=float).copy())
        self.score.append(score)
        self.targeted += targets is not None

    def match(self, *, name: str, extra: dict | None = None) -> tuple[Match, bytes]:
        """The session as a :class:`Match` read back from its tracking log, and the log's bytes."""
        t = np.asarray(self.t) - self.t[0]
        dt = np.diff(t)
        rate = 1.0 / float(np.median(dt)) if len(dt) else 60.0
        robots = np.stack(self.robots)
        T, n = len(t), robots.shape[2]
        score = np.asarray(self.score, dtype=np.int16).reshape(T, 2)
        meta = MatchMeta(
            league=self.league.name, format="lab", format_version="1",
            teams=(TeamInfo(self.team_names[0], tuple(range(n))), TeamInfo(self.team_names[1], tuple(range(n)))),
            final_score=(int(score[-1, 0]), int(score[-1, 1])), pitch=self.league.pitch,
            constants=league_constants(self.league, 1.0 / rate), frame_rate_hz=round(rate, 3),
            source_name=name, played_at=datetime.fromtimestamp(self.started, timezone.utc).isoformat(timespec="seconds"),
        )
        m = Match(meta=meta, frame=np.arange(T, dtype=np.int64), t=t.round(6), ball=np.stack(self.ball),
                  players=robots[..., :2], playmode=np.zeros(T, dtype=np.int16), score=score,
                  stopped=np.zeros(T, dtype=bool), playmode_names=("play_on",), ball_vel=np.stack(self.ball_vel),
                  player_vel=np.stack(self.vel)[..., :2], body=robots[..., 2])
        m.validate()
        buf = io.StringIO()
        write_tracking_jsonl(m, buf, {"lab": extra or {}})
        data = buf.getvalue().encode()
        return read_match(data, name=name), data


def store_session(rec: SessionRecorder, database_url: str, *, extra: dict | None = None) -> dict | None:
    """Store a finished session as a match; ``{"match_id", "created", "frames", "name"}`` or None
    when it is too short to keep."""
    if len(rec) < MIN_FRAMES:
        return None
    from matchlab.store import matches
    from matchlab.store.db import session_scope, upgrade

    stamp = datetime.fromtimestamp(rec.started, timezone.utc).strftime("%Y%m%d-%H%M%S")
    name = f"lab-{rec.league.name}-{rec.team_names[0]}-v-{rec.team_names[1]}-{stamp}.jsonl".replace(" ", "")
    match, _data = rec.match(name=name, extra=extra)
    upgrade(database_url)
    blob = match.to_npz_bytes()  # before the write transaction, not inside it
    with session_scope(database_url) as session:
        row, created = matches.add_match(session, match, name=name, blob=blob)
        return {"match_id": row.id, "created": created, "frames": match.n_frames, "name": name}
