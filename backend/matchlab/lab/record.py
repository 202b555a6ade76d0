"""Every lab session recorded as it is played: the filtered state at each camera frame, written
frame by frame as a matchlab tracking log (JSON Lines, :mod:`matchlab.io.tracking`) in the data
directory (``var/lab/sessions/``), so a crash of the loop keeps every frame written before it.

The lab writes the file; the application layer stores it as a match
(:func:`matchlab.services.lab_sessions.store_recording`): when the session ends, or at the next
start for a file a crash left behind (``*.partial.jsonl`` whose writer's process is gone). Each
file is one *part* of at most :data:`PART_FRAMES` frames (10 minutes at 60 Hz, under the upload
limit of 50 000 frames): a session of any length is stored as consecutive matches, each named
``...-partK``.

Team 0 is the left team, as everywhere; our team is named by its colour and strategy. The ball
is missing (empty ``x``, ``y``) in a frame where vision did not see it, and a robot that is not
tracked has no row. What the strategy asked for stays out of the frames (they hold where the
robots were, which is what an analysis reads); only the count of frames with targets is kept.
"""

from __future__ import annotations

import io
import json
import math
import os
import time
from collections.abc import Callable
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from matchlab.robots.league import League, league_constants
from matchlab.robots.state import WorldState

MIN_FRAMES = 10  # a session shorter than this is not worth a match row
PART_FRAMES = 36_000
PARTIAL = ".partial.jsonl"  # being written (or left by a crash); renamed to .jsonl when complete


def _g(v: float) -> str:
    return format(v, ".6g") if math.isfinite(v) else "null"


class SessionRecorder:
    """One session's frames, appended to ``directory`` as they come (in memory when None).

    ``team_names`` is (left, right) or a callable giving them, asked at the first frame (the
    side our robots defend may be found only after the start)."""

    def __init__(self, league: League, team_names: tuple[str, str] | Callable[[], tuple[str, str]], *,
                 started: float | None = None, directory: Path | None = None, extra: dict | None = None,
                 part_frames: int = PART_FRAMES):
        self.league = league
        self._names = team_names
        self.started = started if started is not None else time.time()
        self.directory = None if directory is None else Path(directory)
        self.extra = extra or {}
        self.part_frames = part_frames
        self.frames = 0  # in all parts
        self.parts: list[Path] = []  # finished files
        self.buffers: list[str] = []  # finished parts' text, when in memory
        self.targeted = 0
        self._fh = None
        self._path: Path | None = None
        self._part = 0
        self._part_frames = 0
        self._t0 = self._t_last = None
        self._pending: list[tuple[WorldState, tuple[int, int]]] = []

    @property
    def team_names(self) -> tuple[str, str]:
        return self._names() if callable(self._names) else self._names

    @team_names.setter
    def team_names(self, names: tuple[str, str]) -> None:
        self._names = names

    def __len__(self) -> int:
        return self.frames

    def stem(self) -> str:
        stamp = datetime.fromtimestamp(self.started, timezone.utc).strftime("%Y%m%d-%H%M%S")
        left, right = self.team_names
        return f"lab-{self.league.name}-{left}-v-{right}-{stamp}".replace(" ", "")

    # -- writing ------------------------------------------------------------------------------------
    def add(self, world: WorldState, score: tuple[int, int], targets: np.ndarray | None) -> None:
        """One frame; ``score`` (left team, right team) as the world's teams."""
        if self._t_last is not None and not world.t > self._t_last:
            return  # a repeated frame (a restarted vision clock) would break the log's time
        self._t_last = float(world.t)
        self.frames += 1
        self.targeted += targets is not None
        if self._fh is None and self._pending:  # the head needs the frame period: two frames
            first, self._pending = self._pending[0], []
            self._open_part(float(world.t) - float(first[0].t))
            self._write(*first)
        elif self._fh is None:
            self._pending.append((world, score))
            return
        self._write(world, score)
        if self._part_frames >= self.part_frames:
            self._close_part()

    def _open_part(self, frame_s: float) -> None:
        self._part += 1
        self._part_frames = 0
        self._t0 = None
        frame_s = min(max(frame_s, 1 / 240), 0.1)
        p = self.league.pitch
        left, right = self.team_names
        head = {"league": self.league.name, "teams": [left, right], "pitch_length": p.length, "pitch_width": p.width,
                "goal_width": p.goal_width, "constants": league_constants(self.league, frame_s).to_dict(),
                "played_at": datetime.fromtimestamp(self.started, timezone.utc).isoformat(timespec="seconds"),
                "lab": {**self.extra, "part": self._part}}
        if self.directory is not None:
            self.directory.mkdir(parents=True, exist_ok=True)
            self._path = self.directory / f"{self.stem()}-{os.getpid()}-part{self._part}{PARTIAL}"
            self._fh = open(self._path, "w", encoding="utf-8")
        else:
            self._fh = io.StringIO()
        self._fh.write(json.dumps({"matchlab_tracking": 1, "meta": head}, sort_keys=True) + "\n")

    def _write(self, world: WorldState, score: tuple[int, int]) -> None:
        t = float(world.t)
        if self._t0 is None:
            self._t0 = t
        i = self._part_frames
        self._part_frames += 1
        tail = f'"playmode":"play_on","score_left":{int(score[0])},"score_right":{int(score[1])}}}\n'
        head = f'{{"frame":{i},"t":{t - self._t0:.6f},'
        (bx, by), (bvx, bvy) = np.asarray(world.ball, dtype=float)[:2].tolist(), np.asarray(world.ball_vel, dtype=float)[:2].tolist()
        rows = [f'{head}"team":"ball","id":0,"x":{_g(bx)},"y":{_g(by)},"theta":null,"vx":{_g(bvx)},"vy":{_g(bvy)},{tail}']
        robots, vel = np.asarray(world.robots, dtype=float).tolist(), np.asarray(world.robot_vel, dtype=float).tolist()
        for side, team in ((0, "left"), (1, "right")):
            for k, (x, y, th) in enumerate(robots[side]):
                if math.isfinite(x) and math.isfinite(y):
                    vx, vy = vel[side][k][:2]
                    rows.append(f'{head}"team":"{team}","id":{k},"x":{_g(x)},"y":{_g(y)},"theta":{_g(th)},'
                                f'"vx":{_g(vx)},"vy":{_g(vy)},{tail}')
        self._fh.write("".join(rows))
        self._fh.flush()  # to the kernel at every frame: a killed process loses nothing written

    def _close_part(self) -> None:
        fh, self._fh = self._fh, None
        if fh is None:
            return
        if self._path is None:
            self.buffers.append(fh.getvalue())
        else:
            fh.close()
            done = self._path.with_name(self._path.name[: -len(PARTIAL)] + ".jsonl")
            os.replace(self._path, done)
            self.parts.append(done)
            self._path = None

    def finish(self) -> list[Path]:
        """Close the part being written (renamed ``.jsonl``: complete); every part's file."""
        if self._fh is None and self._pending:  # a one-frame session: written all the same
            first, self._pending = self._pending[0], []
            self._open_part(1 / 60)
            self._write(*first)
        self._close_part()
        return list(self.parts)

    # -- reading back -----------------------------------------------------------------------------
    def text(self, part: int = 0) -> str:
        """A finished part's tracking log (from memory or its file)."""
        if self.directory is None:
            return self.buffers[part]
        return self.parts[part].read_text(encoding="utf-8")

    def match(self, *, name: str, part: int = 0):
        """A finished part read back as a :class:`~matchlab.model.match.Match`, and its bytes."""
        from matchlab.io import read_match

        self.finish()
        data = self.text(part).encode()
        return read_match(data, name=name), data
