"""matchlab's generic tracking format, for Mirosot/Simurosot-style robot logs and converted data.

One row per object per frame, as CSV or JSON Lines. Columns (CSV header / JSON keys):

==========  ========  =============================================================
``frame``   int       frame number (rows of one frame share it; frames ascend)
``t``       float     seconds since the start
``team``    str       ``left``, ``right`` or ``ball``
``id``      int       robot id / shirt number (ignored for the ball)
``x``       float     metres, origin at the centre spot, left team defends x < 0
``y``       float     metres, right-handed with x
``theta``   float     heading in radians, counter-clockwise from +x (empty for the ball)
==========  ========  =============================================================

A ball row with empty ``x`` and ``y`` is a frame where the ball was not seen (NaN).

Optional columns: ``vx``, ``vy`` (m/s), ``playmode`` (string), ``score_left``,
``score_right``. Metadata comes first: in CSV as ``# key: value`` comment lines, in JSON
Lines as a first object ``{"matchlab_tracking": 1, "meta": {...}}``. Keys: ``league``
(mirosot, simurosot, vss, ...), ``teams`` (two names, left first), ``frame_rate_hz``,
``pitch_length``, ``pitch_width``, ``goal_width`` (defaults from the league), ``final_score``
(``2-1``; defaults to the last score columns), ``played_at`` (ISO 8601), ``constants``
(a JSON object of :class:`~matchlab.model.pitch.LeagueConstants` fields; league defaults
otherwise). Consecutive frames with the same ``t`` are repeats while the clock is stopped.

Example::

    # matchlab-tracking: 1
    # league: mirosot
    # teams: Blue, Yellow
    # frame_rate_hz: 30
    frame,t,team,id,x,y,theta
    0,0.0,ball,0,0.0,0.0,
    0,0.0,left,1,-0.9,0.0,0.0
    0,0.0,right,1,0.9,0.0,3.14159
"""

from __future__ import annotations

import csv
import io
import json
import math
from array import array
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np

from matchlab.errors import LogFormatError
from matchlab.io.limits import exceeded
from matchlab.io.source import LogSource
from matchlab.model.match import Match, MatchMeta, TeamInfo
from matchlab.model.pitch import LEAGUE_CONSTANTS, LEAGUE_PITCHES, MIROSOT_CONSTANTS, LeagueConstants, Pitch

REQUIRED = ("frame", "t", "team", "id", "x", "y", "theta")
OPTIONAL = ("vx", "vy", "playmode", "score_left", "score_right")
_TEAMS = {"left": 0, "right": 1, "l": 0, "r": 1, "0": 0, "1": 1}
BALL = 2
# Format constraints (not settings): play modes are stored as int16 codes; scores as int16.
MAX_PLAYMODES = 1000
MAX_PLAYMODE_CHARS = 64
MAX_SCORE = 32767
MAX_INTEGER = 2**53  # frame numbers and ids are read through float: exact up to here


def sniff(head: bytes, name: str = "") -> str | None:
    """'tracking-csv', 'tracking-jsonl' or None from the first bytes."""
    text = head.lstrip()
    if text.startswith(b"{") and b"matchlab_tracking" in text.split(b"\n", 1)[0]:
        return "tracking-jsonl"
    if text.startswith(b"# matchlab-tracking") or text.startswith(b"frame,t,team,id"):
        return "tracking-csv"
    return None


def _fail(src: LogSource, msg: str, line: int | None = None) -> LogFormatError:
    return LogFormatError(msg, source=src.name, line=line)


def _shown(value) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


class _Rows:
    """The rows of a tracking log as compact columns (8 bytes a value, not a dict a row), with
    the limits on frames, rows and players checked as each row arrives."""

    def __init__(self, src: LogSource):
        self.src = src
        lim = src.limits
        self.max_frames = lim.max_frames
        self.max_players = lim.max_players_per_team
        self.max_rows = lim.max_frames * (2 * lim.max_players_per_team + 1)
        self.frame, self.id = array("q"), array("q")
        self.team = array("b")
        self.t, self.x, self.y, self.theta, self.vx, self.vy = (array("d") for _ in range(6))
        self.mode = array("i")  # index into self.modes, -1 where the row gives none
        self.modes: dict[str, int] = {}
        self.score_l, self.score_r = array("i"), array("i")  # -1 where the row gives none
        self.ids: tuple[set[int], set[int]] = (set(), set())
        self.frames = 0
        self._last: int | None = None

    def __len__(self) -> int:
        return len(self.frame)

    def number(self, value, key: str, line: int, *, optional: bool = False) -> float:
        if value is None or value == "":
            if optional:
                return math.nan
            raise _fail(self.src, f"field '{key}' is empty", line)
        try:
            v = float(value)
        except (TypeError, ValueError, OverflowError):
            raise _fail(self.src, f"field '{key}' is not a number: {_shown(value)}", line) from None
        if not math.isfinite(v) and not (optional and math.isnan(v)):
            raise _fail(self.src, f"field '{key}' is not a finite number: {_shown(value)}", line)
        return v

    def integer(self, value, key: str, line: int) -> int:
        try:
            v = float(value)
        except (TypeError, ValueError, OverflowError):
            v = math.nan
        if not (math.isfinite(v) and abs(v) <= MAX_INTEGER):
            raise _fail(self.src, f"field '{key}' is not an integer: {_shown(value)}", line)
        return int(v)

    def add(self, line: int, get: Callable[[str], object]) -> None:
        src = self.src
        frame = self.integer(get("frame"), "frame", line)
        if frame != self._last:
            if self._last is not None and frame < self._last:
                raise _fail(src, f"frame {frame} comes after frame {self._last} (frames must ascend)", line)
            self.frames += 1
            if self.frames > self.max_frames:
                raise exceeded("more frames than the limit", "max_frames", self.max_frames, source=src.name, line=line)
            self._last = frame
            self.t.append(self.number(get("t"), "t", line))
        else:
            self.t.append(self.t[-1])  # a frame's time is its first row's
        raw_team = get("team")
        name = str(raw_team).strip().lower()
        team = BALL if name == "ball" else _TEAMS.get(name, -1)
        if team < 0:
            raise _fail(src, f"field 'team' must be left, right or ball, not {_shown(raw_team)}", line)
        unseen = team == BALL  # a ball row with empty x, y: not seen in that frame (NaN)
        x, y = self.number(get("x"), "x", line, optional=unseen), self.number(get("y"), "y", line, optional=unseen)
        theta = self.number(get("theta"), "theta", line, optional=True)
        vx, vy = self.number(get("vx"), "vx", line, optional=True), self.number(get("vy"), "vy", line, optional=True)
        rid = 0
        if team != BALL:
            rid = self.integer(get("id"), "id", line)
            ids = self.ids[team]
            if rid not in ids:
                ids.add(rid)
                if len(ids) > self.max_players:
                    raise exceeded(f"more than {self.max_players} player ids for the {('left', 'right')[team]} team",
                                   "max_players_per_team", self.max_players, source=src.name, line=line)
        mode = get("playmode")
        code = -1
        if mode not in (None, ""):
            mode = str(mode)
            if len(mode) > MAX_PLAYMODE_CHARS:
                raise _fail(src, f"field 'playmode' is longer than {MAX_PLAYMODE_CHARS} characters", line)
            code = self.modes.setdefault(mode, len(self.modes))
            if len(self.modes) > MAX_PLAYMODES:
                raise _fail(src, f"more than {MAX_PLAYMODES} different play modes", line)
        sl, sr = get("score_left"), get("score_right")
        if sl not in (None, "") and sr not in (None, ""):
            sl, sr = self.score(sl, "score_left", line), self.score(sr, "score_right", line)
        else:
            sl = sr = -1
        if len(self.frame) >= self.max_rows:
            raise exceeded(f"more rows than {self.max_frames} frames of 2 x {self.max_players} players and a ball",
                           "max_frames", self.max_frames, source=src.name, line=line)
        self.frame.append(frame)
        self.team.append(team)
        self.id.append(rid)
        for col, v in ((self.x, x), (self.y, y), (self.theta, theta), (self.vx, vx), (self.vy, vy)):
            col.append(v)
        self.mode.append(code)
        self.score_l.append(sl)
        self.score_r.append(sr)

    def score(self, value, key: str, line: int) -> int:
        v = self.number(value, key, line)
        if not 0 <= v <= MAX_SCORE:
            raise _fail(self.src, f"field '{key}' must be a score from 0 to {MAX_SCORE}, not {_shown(value)}", line)
        return int(v)


class _Meta(dict):
    """Metadata as read, with its size counted against ``max_meta_bytes`` as it grows."""

    def __init__(self, src: LogSource):
        super().__init__()
        self.src = src
        self.size = 0

    def count(self, size: int, line: int) -> None:
        self.size += size
        limit = self.src.limits.max_meta_bytes
        if self.size > limit:
            raise exceeded("metadata larger than the limit", "max_meta_bytes", limit, source=self.src.name, line=line)


def _text_lines(src: LogSource) -> Iterator[tuple[int, str]]:
    for first, lines in src.line_batches():
        for k, raw in enumerate(lines):
            try:
                yield first + k, raw.decode("utf-8")
            except UnicodeDecodeError as exc:
                raise _fail(src, f"not UTF-8 text ({exc.reason} at byte {exc.start} of the line)", first + k) from None


def _rows_csv(src: LogSource) -> tuple[_Meta, _Rows]:
    meta = _Meta(src)
    lines = _text_lines(src)
    header_line = None
    for n, text in lines:
        if text.startswith("#") or not text.strip():
            meta.count(len(text), n)
            body = text.lstrip("#").strip()
            if ":" in body:
                key, value = body.split(":", 1)
                meta[key.strip()] = value.strip()
            continue
        header_line = n
        try:
            header = next(csv.reader([text]), [])
        except csv.Error as exc:
            raise _fail(src, f"malformed CSV header ({exc})", n) from None
        break
    if header_line is None:
        raise _fail(src, "no header row (expected 'frame,t,team,id,x,y,theta')")
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise _fail(src, f"header lacks column(s) {', '.join(missing)}", header_line)
    index = {c: header.index(c) for c in REQUIRED + OPTIONAL if c in header}
    rows = _Rows(src)
    reader = csv.reader(text for _, text in lines)
    try:
        for values in reader:
            if not values:
                continue
            line = header_line + reader.line_num  # line_num counts the lines the reader consumed
            rows.add(line, lambda key: values[index[key]] if key in index and index[key] < len(values) else None)
    except csv.Error as exc:  # a stray carriage return, an unclosed quote...
        raise _fail(src, f"malformed CSV ({exc})", header_line + reader.line_num) from None
    if "teams" in meta:
        meta["teams"] = [t.strip() for t in str(meta["teams"]).split(",")]
    return meta, rows


def _rows_jsonl(src: LogSource) -> tuple[_Meta, _Rows]:
    # A simulated or lab match is hundreds of thousands of rows: read them as columns (several
    # times faster), and only when a log strays from the plain shape our writer gives go row by
    # row, which is the reader of record: it accepts what it accepts and names the failing line.
    return _rows_jsonl_columns(src) or _rows_jsonl_by_row(src)


_FAST_TEAMS = {"left": 0, "right": 1, "ball": BALL}
_BATCH_ROWS = 4096  # row objects held at once (a few MB), then columns
_NUMBER = (int, float)


def _numbers(values: list, *, optional: bool) -> np.ndarray | None:
    """float64 of JSON numbers (None -> NaN where ``optional``), None for anything else: a
    string, a bool, a non-finite number."""
    if optional:
        values = [np.nan if v is None else v for v in values]
    if not all(type(v) in _NUMBER for v in values):
        return None
    a = np.array(values, dtype=np.float64)
    # the row reader lets NaN stand for "not given" in an optional column, never infinity
    bad = np.isinf(a) if optional else ~np.isfinite(a)
    return None if bad.any() else a


def _integers(values: list, lo: int = -MAX_INTEGER, hi: int = MAX_INTEGER, dtype=np.int64) -> np.ndarray | None:
    """``dtype`` of JSON integers from ``lo`` to ``hi``, None for anything else (a float, a bool...)."""
    if not all(type(v) is int and lo <= v <= hi for v in values):
        return None
    return np.array(values, dtype=dtype)


def _rows_jsonl_columns(src: LogSource) -> tuple[_Meta, _Rows] | None:
    """The rows of a plain JSON Lines log as columns, a batch of lines at a time; None as soon as
    a line is anything :func:`_rows_jsonl_by_row` would have to look at closely (a string where a
    number goes, a team spelled otherwise, a limit reached, bad JSON...), so that it decides.

    Every value it takes, it takes as the row-by-row reader would (equal results, tested)."""
    meta = _Meta(src)
    rows = _Rows(src)
    loads = json.loads
    required = frozenset(REQUIRED)
    try:
        for first, raw_lines in src.line_batches():
            objs = []
            for n, raw in enumerate(raw_lines, first):
                text = raw.decode("utf-8")
                if not text.strip():
                    continue
                obj = loads(text)
                if type(obj) is not dict:
                    return None
                if "matchlab_tracking" in obj:
                    given = obj.get("meta") or {}
                    if not isinstance(given, dict):
                        return None
                    meta.count(len(text), n)
                    meta.update(given)
                    continue
                if not required <= obj.keys():
                    return None
                objs.append(obj)
                if len(objs) >= _BATCH_ROWS:
                    if not _add_columns(rows, objs):
                        return None
                    objs = []
            if objs and not _add_columns(rows, objs):
                return None
    except (ValueError, TypeError, OverflowError, LogFormatError):  # bad UTF-8 or JSON, a limit...
        return None
    return meta, rows


def _add_columns(rows: _Rows, objs: list[dict]) -> bool:
    """Append a batch of row objects to ``rows`` with :meth:`_Rows.add`'s checks, vectorised;
    False (rows left half-filled: the caller drops them) where one needs the row reader."""
    frame = _integers([o["frame"] for o in objs])
    teams = [_FAST_TEAMS.get(o["team"]) if type(o["team"]) is str else None for o in objs]
    if frame is None or None in teams:
        return False
    team = np.array(teams, dtype=np.int8)
    if (np.diff(frame) < 0).any() or (rows._last is not None and frame[0] < rows._last):
        return False
    new = np.empty(len(frame), dtype=bool)
    new[0] = frame[0] != rows._last
    new[1:] = frame[1:] != frame[:-1]
    rows.frames += int(new.sum())
    if rows.frames > rows.max_frames or len(rows.frame) + len(objs) > rows.max_rows:
        return False
    starts = np.flatnonzero(new)
    t_start = _numbers([objs[i]["t"] for i in starts.tolist()], optional=False)  # a frame's time is its first row's
    x, y = _numbers([o["x"] for o in objs], optional=True), _numbers([o["y"] for o in objs], optional=True)
    if x is not None and y is not None and ((np.isnan(x) | np.isnan(y)) & (team != BALL)).any():
        return False  # only the ball may be unseen: the row reader names the field
    theta = _numbers([o["theta"] for o in objs], optional=True)
    vx = _numbers([o.get("vx") for o in objs], optional=True)
    vy = _numbers([o.get("vy") for o in objs], optional=True)
    if t_start is None or x is None or y is None or theta is None or vx is None or vy is None:
        return False
    if new[0]:
        t = t_start[np.cumsum(new) - 1]
    else:  # the batch opens inside the previous batch's last frame
        t = np.concatenate([[rows.t[-1]], t_start])[np.cumsum(new)]
    players = np.flatnonzero(team != BALL)
    rid = np.zeros(len(objs), dtype=np.int64)
    ids = _integers([objs[i]["id"] for i in players.tolist()])
    if ids is None:
        return False
    rid[players] = ids
    for side in (0, 1):
        seen = rows.ids[side]
        seen.update(np.unique(rid[team == side]).tolist())
        if len(seen) > rows.max_players:
            return False
    mode = np.full(len(objs), -1, dtype=np.int32)
    for i, m in enumerate(o.get("playmode") for o in objs):
        if m is None or m == "":
            continue
        if type(m) is not str or len(m) > MAX_PLAYMODE_CHARS:
            return False
        mode[i] = rows.modes.setdefault(m, len(rows.modes))
    if len(rows.modes) > MAX_PLAYMODES:
        return False
    # as the row reader: a row gives the score only with both sides given, else neither counts
    sl, sr = [o.get("score_left") for o in objs], [o.get("score_right") for o in objs]
    given = [a is not None and a != "" and b is not None and b != "" for a, b in zip(sl, sr)]
    score_l = np.full(len(objs), -1, dtype=np.int32)
    score_r = score_l.copy()
    if any(given):
        at = [i for i, g in enumerate(given) if g]
        left = _integers([sl[i] for i in at], 0, MAX_SCORE, np.int32)
        right = _integers([sr[i] for i in at], 0, MAX_SCORE, np.int32)
        if left is None or right is None:
            return False
        score_l[at], score_r[at] = left, right
    rows._last = int(frame[-1])
    rows.frame.frombytes(frame.tobytes())
    rows.team.frombytes(team.tobytes())
    rows.id.frombytes(rid.tobytes())
    for col, v in ((rows.t, t), (rows.x, x), (rows.y, y), (rows.theta, theta), (rows.vx, vx), (rows.vy, vy)):
        col.frombytes(v.tobytes())
    rows.mode.frombytes(mode.tobytes())
    rows.score_l.frombytes(score_l.tobytes())
    rows.score_r.frombytes(score_r.tobytes())
    return True


def _rows_jsonl_by_row(src: LogSource) -> tuple[_Meta, _Rows]:
    """Row by row through :meth:`_Rows.add`: every check, and the line of the first that fails."""
    meta = _Meta(src)
    rows = _Rows(src)
    for n, raw in _text_lines(src):
        if not raw.strip():
            continue
        try:
            obj = json.loads(raw)
        except ValueError as exc:
            raise _fail(src, f"invalid JSON ({getattr(exc, 'msg', exc)})", n) from None
        if not isinstance(obj, dict):
            raise _fail(src, "each line must be a JSON object", n)
        if "matchlab_tracking" in obj:
            given = obj.get("meta") or {}
            if not isinstance(given, dict):
                raise _fail(src, "'meta' must be a JSON object", n)
            meta.count(len(raw), n)
            meta.update(given)
            continue
        missing = [c for c in REQUIRED if c not in obj]
        if missing:
            raise _fail(src, f"row lacks key(s) {', '.join(missing)}", n)
        rows.add(n, obj.get)
    return meta, rows


def read_tracking(src: LogSource, fmt: str) -> Match:
    meta, rows = (_rows_jsonl if fmt == "tracking-jsonl" else _rows_csv)(src)
    if not len(rows):
        raise _fail(src, "the log has no frames (no data rows)")
    return _assemble(src, fmt, meta, rows)


def _last_per_key(key: np.ndarray) -> np.ndarray:
    """Indices of the last row of each distinct key (a later row of the same object wins)."""
    rev = key[::-1]
    _, first = np.unique(rev, return_index=True)
    return key.size - 1 - first


def _filled(codes: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """Per frame (last row ``ends``): the row index of the latest code >= 0 so far, or -1."""
    idx = np.where(codes >= 0, np.arange(codes.size), -1)
    np.maximum.accumulate(idx, out=idx)
    return idx[ends]


def _assemble(src: LogSource, fmt: str, meta: _Meta, rows: _Rows) -> Match:
    frame = np.frombuffer(rows.frame, dtype=np.int64)
    team = np.frombuffer(rows.team, dtype=np.int8)
    rid = np.frombuffer(rows.id, dtype=np.int64)
    new = np.ones(frame.size, dtype=bool)
    new[1:] = frame[1:] != frame[:-1]
    starts = np.flatnonzero(new)
    ends = np.append(starts[1:], frame.size) - 1
    fi = np.cumsum(new) - 1  # frame index of every row
    T = starts.size
    t = np.frombuffer(rows.t, dtype=np.float64)[starts].copy()
    cols = {k: np.frombuffer(getattr(rows, k), dtype=np.float64) for k in ("x", "y", "theta", "vx", "vy")}

    is_ball = team == BALL
    if not is_ball.any():
        raise _fail(src, "no ball rows (team 'ball')")
    slots = [sorted(s) for s in rows.ids]
    N = max(1, len(slots[0]), len(slots[1]))
    players = np.full((T, 2, N, 2), np.nan)
    vel = np.full((T, 2, N, 2), np.nan)
    body = np.full((T, 2, N), np.nan)
    ball = np.full((T, 2), np.nan)
    ball_vel = np.full((T, 2), np.nan)
    for side in (0, 1):
        sel = np.flatnonzero(team == side)
        if not sel.size:
            continue
        slot = np.searchsorted(np.asarray(slots[side], dtype=np.int64), rid[sel])
        last = _last_per_key(fi[sel] * N + slot)
        keep, f, k = sel[last], fi[sel[last]], slot[last]
        players[f, side, k] = np.stack([cols["x"][keep], cols["y"][keep]], axis=1)
        vel[f, side, k] = np.stack([cols["vx"][keep], cols["vy"][keep]], axis=1)
        body[f, side, k] = cols["theta"][keep]
    sel = np.flatnonzero(is_ball)
    keep = sel[_last_per_key(fi[sel])]
    ball[fi[keep]] = np.stack([cols["x"][keep], cols["y"][keep]], axis=1)
    ball_vel[fi[keep]] = np.stack([cols["vx"][keep], cols["vy"][keep]], axis=1)

    # Play mode and score hold from the row that last gave them (the metadata's mode before).
    mode_codes = np.frombuffer(rows.mode, dtype=np.int32)
    at = _filled(mode_codes, ends)
    given_names = list(rows.modes)
    initial = str(meta.get("playmode", "play_on"))
    labels = [given_names[mode_codes[i]] if i >= 0 else initial for i in at.tolist()]
    names: list[str] = []
    code: dict[str, int] = {}
    for label in labels:
        if label not in code:
            code[label] = len(names)
            names.append(label)
    playmode = np.fromiter((code[label] for label in labels), dtype=np.int16, count=T)
    sl = np.frombuffer(rows.score_l, dtype=np.int32)
    sr = np.frombuffer(rows.score_r, dtype=np.int32)
    at = _filled(sl, ends)
    score = np.where(at[:, None] >= 0, np.stack([sl[at], sr[at]], axis=1), 0).astype(np.int16)

    league = str(meta.get("league", "mirosot")).lower()
    pitch, rate = _pitch_and_rate(src, meta, league, t)
    teams = _teams(src, meta.get("teams"))
    final = tuple(int(x) for x in score[-1])
    if meta.get("final_score") not in (None, ""):
        final = _final_score(src, meta["final_score"])
    constants = _constants(src, meta.get("constants"), LEAGUE_CONSTANTS.get(league, MIROSOT_CONSTANTS))
    stopped = np.zeros(T, dtype=bool)
    stopped[1:] = t[1:] == t[:-1]
    played_at = meta.get("played_at")
    m = Match(
        meta=MatchMeta(
            league=league, format=fmt, format_version="1",
            teams=(TeamInfo(teams[0], tuple(slots[0])), TeamInfo(teams[1], tuple(slots[1]))),
            final_score=final, pitch=pitch, constants=constants, frame_rate_hz=rate,
            source_sha256=src.sha256, source_name=src.name, played_at=None if played_at is None else str(played_at),
            params={k: v for k, v in meta.items() if k not in ("teams", "constants")},
        ),
        frame=frame[starts].copy(), t=t, ball=ball, players=players, playmode=playmode, score=score,
        stopped=stopped, playmode_names=tuple(names),
        ball_vel=None if np.isnan(ball_vel).all() else ball_vel,
        player_vel=None if np.isnan(vel).all() else vel, body=None if np.isnan(body).all() else body,
    )
    m.validate()
    return m


# Lengths beyond these are not a pitch (m) or a camera (Hz); they would only break the geometry.
MAX_PITCH_M = 1000.0
MAX_RATE_HZ = 10_000.0


def _pitch_and_rate(src: LogSource, meta: dict, league: str, t: np.ndarray) -> tuple[Pitch, float]:
    def value(key: str, lo: float, hi: float) -> float:
        try:
            v = float(meta[key])
        except (TypeError, ValueError, OverflowError):
            raise _fail(src, f"bad metadata value {key}: {_shown(meta[key])} is not a number", 1) from None
        if not (math.isfinite(v) and lo < v <= hi):
            raise _fail(src, f"bad metadata value {key}: {_shown(meta[key])} is not in ({lo:g}, {hi:g}]", 1)
        return v

    base = LEAGUE_PITCHES.get(league, LEAGUE_PITCHES["mirosot"])
    dims = {k2: value(k1, 0.0, MAX_PITCH_M) for k1, k2 in (("pitch_length", "length"), ("pitch_width", "width"),
                                                          ("goal_width", "goal_width")) if k1 in meta}
    pitch = Pitch(**{**base.to_dict(), **dims})
    if meta.get("frame_rate_hz") not in (None, ""):
        return pitch, value("frame_rate_hz", 0.0, MAX_RATE_HZ)
    if t.size < 2:
        return pitch, 30.0
    step = float(np.median(np.diff(t)))
    if not (step > 0 and 1.0 / step <= MAX_RATE_HZ):
        raise _fail(src, "cannot tell the frame rate from 't' (it does not advance); give it as frame_rate_hz", 1)
    return pitch, 1.0 / step


def _teams(src: LogSource, given) -> tuple[str, str]:
    if given in (None, "", []):
        return ("left", "right")
    if not isinstance(given, (list, tuple)) or len(given) != 2:
        raise _fail(src, "metadata 'teams' must name two teams, left first", 1)
    return (str(given[0]), str(given[1]))


def _final_score(src: LogSource, given) -> tuple[int, int]:
    parts = given if isinstance(given, (list, tuple)) else str(given).replace(":", "-").split("-")
    try:
        score = tuple(int(str(x).strip()) for x in parts)
    except ValueError:
        score = ()
    if len(score) != 2 or not all(0 <= s <= MAX_SCORE for s in score):
        raise _fail(src, f"bad final_score {_shown(given)} (expected two scores like 2-1)", 1)
    return score  # type: ignore[return-value]


def _constants(src: LogSource, given, default: LeagueConstants) -> LeagueConstants:
    if not given:
        return default
    try:
        given = json.loads(given) if isinstance(given, str) else dict(given)
        if not isinstance(given, dict):
            raise TypeError("not an object")
        merged = {**default.to_dict(), **given}
        numbers = {k: float(merged[k]) for k in LeagueConstants.__dataclass_fields__ if k != "extra"}
        extra = merged.get("extra") or {}
        if not isinstance(extra, dict):
            raise TypeError("'extra' is not an object")
        json.dumps(extra, allow_nan=False)
    except (ValueError, TypeError, OverflowError) as exc:
        raise _fail(src, f"metadata 'constants' must be a JSON object of numbers ({exc})", 1) from None
    if not all(math.isfinite(v) and v >= 0 for v in numbers.values()):
        raise _fail(src, "metadata 'constants' must hold finite, non-negative numbers", 1)
    return LeagueConstants(**numbers, extra=extra)


def write_tracking_csv(match: Match, out: str | Path | io.TextIOBase) -> None:
    """Write ``match`` in the tracking CSV format (readable back by :func:`read_tracking`)."""
    own = isinstance(out, (str, Path))
    fh = open(out, "w", newline="") if own else out
    try:
        meta = match.meta
        fh.write("# matchlab-tracking: 1\n")
        fh.write(f"# league: {meta.league}\n# teams: {meta.teams[0].name}, {meta.teams[1].name}\n")
        fh.write(f"# frame_rate_hz: {meta.frame_rate_hz:g}\n# pitch_length: {meta.pitch.length:g}\n")
        fh.write(f"# pitch_width: {meta.pitch.width:g}\n# goal_width: {meta.pitch.goal_width:g}\n")
        fh.write(f"# final_score: {meta.final_score[0]}-{meta.final_score[1]}\n")
        fh.write(f"# constants: {json.dumps(meta.constants.to_dict(), sort_keys=True)}\n")
        if meta.played_at:
            fh.write(f"# played_at: {meta.played_at}\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(REQUIRED + OPTIONAL)
        _write_rows(match, w)
    finally:
        if own:
            fh.close()


def write_tracking_jsonl(match: Match, out: str | Path | io.TextIOBase, extra_meta: dict | None = None) -> None:
    """Write ``match`` as tracking JSON Lines (readable back by :func:`read_tracking`).

    The first line carries the metadata of the CSV header (plus ``extra_meta``, JSON-safe
    values, which the reader keeps in ``meta.params``); rows hold the same columns, numbers
    written as in the CSV, NaN as null, so equal matches give equal bytes.
    """
    own = isinstance(out, (str, Path))
    fh = open(out, "w", newline="") if own else out
    try:
        meta = match.meta
        head = {"league": meta.league, "teams": list(meta.team_names), "frame_rate_hz": meta.frame_rate_hz,
                "pitch_length": meta.pitch.length, "pitch_width": meta.pitch.width, "goal_width": meta.pitch.goal_width,
                "final_score": f"{meta.final_score[0]}-{meta.final_score[1]}", "constants": meta.constants.to_dict()}
        if meta.played_at:
            head["played_at"] = meta.played_at
        head.update(extra_meta or {})
        fh.write(json.dumps({"matchlab_tracking": 1, "meta": head}, sort_keys=True) + "\n")
        _write_jsonl_rows(match, fh)
    finally:
        if own:
            fh.close()


def _g(v: float) -> str:
    """A number as the CSV writes it (``%.6g``), or null for NaN / infinity."""
    return format(v, ".6g") if v == v and v not in (math.inf, -math.inf) else "null"


def _write_jsonl_rows(match: Match, fh) -> None:
    """The rows of :func:`_write_rows` as JSON objects, built from plain lists (one pass, no numpy scalars)."""
    T, N = match.n_frames, match.n_slots
    nan2 = np.full((T, 2), np.nan)
    ball, bvel = match.ball.tolist(), (match.ball_vel if match.ball_vel is not None else nan2).tolist()
    players = match.players.tolist()
    vel = (match.player_vel if match.player_vel is not None else np.full(match.players.shape, np.nan)).tolist()
    body = (match.body if match.body is not None else np.full(match.players.shape[:3], np.nan)).tolist()
    names = [json.dumps(n) for n in match.playmode_names] or ['"play_on"']
    modes, scores, ts = match.playmode.tolist(), match.score.tolist(), match.t.tolist()
    ids = [match.meta.teams[s].player_ids for s in (0, 1)]
    out = []
    for i in range(T):
        tail = f'"playmode":{names[modes[i]]},"score_left":{scores[i][0]},"score_right":{scores[i][1]}}}\n'
        head = f'{{"frame":{i},"t":{ts[i]:.6f},'
        (bx, by), (bvx, bvy) = ball[i], bvel[i]
        out.append(f'{head}"team":"ball","id":0,"x":{_g(bx)},"y":{_g(by)},"theta":null,"vx":{_g(bvx)},'
                   f'"vy":{_g(bvy)},{tail}')
        for side, team in ((0, "left"), (1, "right")):
            for k, rid in enumerate(ids[side][:N]):
                x, y = players[i][side][k]
                if not (x == x and x not in (math.inf, -math.inf)):
                    continue
                vx, vy = vel[i][side][k]
                out.append(f'{head}"team":"{team}","id":{rid},"x":{_g(x)},"y":{_g(y)},"theta":{_g(body[i][side][k])},'
                           f'"vx":{_g(vx)},"vy":{_g(vy)},{tail}')
        if len(out) > 4096:
            fh.write("".join(out))
            out.clear()
    fh.write("".join(out))


def write_tracking(match: Match, path: str | Path, extra_meta: dict | None = None) -> None:
    """Write ``match`` in the tracking format its suffix names: ``.jsonl`` JSON Lines, else CSV."""
    if str(path).lower().endswith((".jsonl", ".ndjson")):
        write_tracking_jsonl(match, path, extra_meta)
    else:
        write_tracking_csv(match, path)


def _fmt(v: float) -> str:
    return "" if not np.isfinite(v) else f"{v:.6g}"


def _write_rows(match: Match, w) -> None:
    vel = match.player_vel
    bvel = match.ball_vel
    # Frames are numbered by position: a RoboCup log repeats its cycle number while the clock is
    # stopped, and those repeated frames must stay distinct rows (they share ``t``).
    for i in range(match.n_frames):
        f, t = i, f"{match.t[i]:.6f}"
        pm = match.playmode_at(i)
        sl, sr = (int(x) for x in match.score[i])
        bv = bvel[i] if bvel is not None else (np.nan, np.nan)
        w.writerow((f, t, "ball", 0, _fmt(match.ball[i, 0]), _fmt(match.ball[i, 1]), "", _fmt(bv[0]), _fmt(bv[1]), pm, sl, sr))
        for side, team in ((0, "left"), (1, "right")):
            for k, rid in enumerate(match.meta.teams[side].player_ids):
                x, y = match.players[i, side, k]
                if not np.isfinite(x):
                    continue
                th = match.body[i, side, k] if match.body is not None else np.nan
                v = vel[i, side, k] if vel is not None else (np.nan, np.nan)
                w.writerow((f, t, team, rid, _fmt(x), _fmt(y), _fmt(th), _fmt(v[0]), _fmt(v[1]), pm, sl, sr))
