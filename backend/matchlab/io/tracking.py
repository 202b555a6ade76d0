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
from pathlib import Path

import numpy as np

from matchlab.errors import LogFormatError
from matchlab.io.source import LogSource
from matchlab.model.match import Match, MatchMeta, TeamInfo
from matchlab.model.pitch import LEAGUE_CONSTANTS, LEAGUE_PITCHES, MIROSOT_CONSTANTS, LeagueConstants, Pitch

REQUIRED = ("frame", "t", "team", "id", "x", "y", "theta")
OPTIONAL = ("vx", "vy", "playmode", "score_left", "score_right")
_TEAMS = {"left": 0, "right": 1, "l": 0, "r": 1, "0": 0, "1": 1}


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


def _rows_csv(src: LogSource) -> tuple[dict, list[tuple[int, dict]]]:
    try:
        text = src.data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise _fail(src, f"not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    lines = text.splitlines()
    meta: dict = {}
    i = 0
    while i < len(lines) and (lines[i].startswith("#") or not lines[i].strip()):
        body = lines[i].lstrip("#").strip()
        if ":" in body:
            key, value = body.split(":", 1)
            meta[key.strip()] = value.strip()
        i += 1
    if i >= len(lines):
        raise _fail(src, "no header row (expected 'frame,t,team,id,x,y,theta')")
    reader = csv.DictReader(lines[i:])
    header = reader.fieldnames or []
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise _fail(src, f"header lacks column(s) {', '.join(missing)}", i + 1)
    rows = [(i + reader.line_num, row) for row in reader]  # line_num counts the header too
    if "teams" in meta:
        meta["teams"] = [t.strip() for t in str(meta["teams"]).split(",")]
    return meta, rows


def _rows_jsonl(src: LogSource) -> tuple[dict, list[tuple[int, dict]]]:
    rows = []
    meta: dict = {}
    for n, raw in enumerate(src.data.split(b"\n"), start=1):
        if not raw.strip():
            continue
        try:
            obj = json.loads(raw)
        except ValueError as exc:
            raise _fail(src, f"invalid JSON ({exc.msg})", n) from None
        if not isinstance(obj, dict):
            raise _fail(src, "each line must be a JSON object", n)
        if "matchlab_tracking" in obj:
            meta = dict(obj.get("meta") or {})
            continue
        missing = [c for c in REQUIRED if c not in obj]
        if missing:
            raise _fail(src, f"row lacks key(s) {', '.join(missing)}", n)
        rows.append((n, obj))
    return meta, rows


def _float(src: LogSource, row: dict, key: str, line: int, *, allow_empty: bool = False) -> float:
    value = row.get(key)
    if value is None or value == "":
        if allow_empty:
            return math.nan
        raise _fail(src, f"field '{key}' is empty", line)
    try:
        return float(value)
    except (TypeError, ValueError):
        raise _fail(src, f"field '{key}' is not a number: {value!r}", line) from None


def read_tracking(src: LogSource, fmt: str) -> Match:
    meta, rows = (_rows_jsonl if fmt == "tracking-jsonl" else _rows_csv)(src)
    if not rows:
        raise _fail(src, "the log has no frames (no data rows)")
    frames: dict[int, dict] = {}
    ids: list[set[int]] = [set(), set()]
    order: list[int] = []
    for line, row in rows:
        try:
            frame = int(float(row["frame"]))
        except (TypeError, ValueError):
            raise _fail(src, f"field 'frame' is not an integer: {row['frame']!r}", line) from None
        team = str(row["team"]).strip().lower()
        if frame not in frames:
            if order and frame < order[-1]:
                raise _fail(src, f"frame {frame} comes after frame {order[-1]} (frames must ascend)", line)
            order.append(frame)
            frames[frame] = {"t": _float(src, row, "t", line), "objects": {}, "line": line}
        entry = frames[frame]
        values = (_float(src, row, "x", line), _float(src, row, "y", line),
                  _float(src, row, "theta", line, allow_empty=True),
                  _float(src, row, "vx", line, allow_empty=True), _float(src, row, "vy", line, allow_empty=True))
        if team == "ball":
            entry["ball"] = values
        elif team in _TEAMS:
            try:
                rid = int(float(row["id"]))
            except (TypeError, ValueError):
                raise _fail(src, f"field 'id' is not an integer: {row['id']!r}", line) from None
            side = _TEAMS[team]
            ids[side].add(rid)
            entry["objects"][(side, rid)] = values
        else:
            raise _fail(src, f"field 'team' must be left, right or ball, not {row['team']!r}", line)
        if row.get("playmode"):
            entry["playmode"] = str(row["playmode"])
        if row.get("score_left") not in (None, "") and row.get("score_right") not in (None, ""):
            entry["score"] = (int(_float(src, row, "score_left", line)), int(_float(src, row, "score_right", line)))
    return _assemble(src, fmt, meta, frames, order, ids)


def _assemble(src, fmt, meta, frames, order, ids) -> Match:
    T = len(order)
    slots = [sorted(s) for s in ids]
    N = max(1, len(slots[0]), len(slots[1]))
    index = {(side, rid): k for side in (0, 1) for k, rid in enumerate(slots[side])}
    players = np.full((T, 2, N, 2), np.nan)
    vel = np.full((T, 2, N, 2), np.nan)
    body = np.full((T, 2, N), np.nan)
    ball = np.full((T, 2), np.nan)
    ball_vel = np.full((T, 2), np.nan)
    t = np.zeros(T)
    names: list[str] = []
    code: dict[str, int] = {}
    playmode = np.zeros(T, dtype=np.int16)
    score = np.zeros((T, 2), dtype=np.int16)
    mode = meta.get("playmode", "play_on")
    current = (0, 0)
    for i, f in enumerate(order):
        entry = frames[f]
        t[i] = entry["t"]
        if "ball" in entry:
            bx, by, _, bvx, bvy = entry["ball"]
            ball[i] = (bx, by)
            ball_vel[i] = (bvx, bvy)
        for (side, rid), (x, y, th, vx, vy) in entry["objects"].items():
            k = index[(side, rid)]
            players[i, side, k] = (x, y)
            body[i, side, k] = th
            vel[i, side, k] = (vx, vy)
        mode = entry.get("playmode", mode)
        if mode not in code:
            code[mode] = len(names)
            names.append(mode)
        playmode[i] = code[mode]
        current = entry.get("score", current)
        score[i] = current
    if np.isnan(ball).all():
        raise _fail(src, "no ball rows (team 'ball')")
    league = str(meta.get("league", "mirosot")).lower()
    base = LEAGUE_PITCHES.get(league, LEAGUE_PITCHES["mirosot"])
    try:
        pitch = Pitch(**{**base.to_dict(),
                         **{k2: float(meta[k1]) for k1, k2 in (("pitch_length", "length"), ("pitch_width", "width"),
                                                               ("goal_width", "goal_width")) if k1 in meta}})
        rate = float(meta.get("frame_rate_hz") or (1.0 / np.median(np.diff(t)) if T > 1 else 30.0))
    except (TypeError, ValueError) as exc:
        raise _fail(src, f"bad metadata value ({exc})", 1) from None
    teams = meta.get("teams") or ["left", "right"]
    if len(teams) != 2:
        raise _fail(src, "metadata 'teams' must name two teams, left first", 1)
    final = tuple(score[-1].tolist())
    if meta.get("final_score"):
        try:
            final = tuple(int(x) for x in str(meta["final_score"]).replace(":", "-").split("-"))
        except ValueError:
            raise _fail(src, f"bad final_score {meta['final_score']!r}", 1) from None
    constants = LEAGUE_CONSTANTS.get(league, MIROSOT_CONSTANTS)
    if meta.get("constants"):
        given = meta["constants"]
        try:
            given = json.loads(given) if isinstance(given, str) else dict(given)
            constants = LeagueConstants.from_dict({**constants.to_dict(), **given})
        except (ValueError, TypeError) as exc:
            raise _fail(src, f"metadata 'constants' must be a JSON object ({exc})", 1) from None
    frame = np.asarray(order, dtype=np.int64)
    stopped = np.zeros(T, dtype=bool)
    stopped[1:] = t[1:] == t[:-1]
    m = Match(
        meta=MatchMeta(
            league=league, format=fmt, format_version="1",
            teams=(TeamInfo(str(teams[0]), tuple(slots[0])), TeamInfo(str(teams[1]), tuple(slots[1]))),
            final_score=final, pitch=pitch, constants=constants, frame_rate_hz=rate,
            source_sha256=src.sha256, source_name=src.name, played_at=meta.get("played_at"),
            params={k: v for k, v in meta.items() if k not in ("teams", "constants")},
        ),
        frame=frame, t=t, ball=ball, players=players, playmode=playmode, score=score, stopped=stopped,
        playmode_names=tuple(names), ball_vel=None if np.isnan(ball_vel).all() else ball_vel,
        player_vel=None if np.isnan(vel).all() else vel, body=None if np.isnan(body).all() else body,
    )
    m.validate()
    return m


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
