"""RoboCup Soccer Simulation 2D game logs (.rcg text versions 4, 5 and 6).

Format (rcssserver 19, see shared/data/rcg/README.md): a ``ULGn`` header line; ``server_param``,
``player_param`` and ``player_type`` lines; then ``playmode``, ``team``, ``show`` and ``msg``
lines. Every ``show`` line is one simulator step and becomes one frame. While the clock is
stopped (after goals and fouls) the server keeps stepping with the same cycle number: those
repeated frames are kept and flagged in :attr:`Match.stopped`.

Parsing is one pass of the token scanner (:mod:`matchlab.io.scan`) over all show lines and
then vectorised offset arithmetic on the token arrays, so every field of every player is read
(state, type, position, velocity, body and neck, arm, view, focus point, stamina, focus target,
command counters) without a Python loop over frames or players.

Players with state 0 are not on the pitch (never connected, or crashed; the server parks them
outside the field at x = -3*unum / +3*unum, y = -37): their positions, velocities and angles
are NaN. Coordinates already follow matchlab's convention; velocities are converted from
metres per cycle to m/s and angles from degrees to radians.
"""

from __future__ import annotations

import math
import re
from datetime import datetime
from itertools import compress

import numpy as np

from matchlab.errors import LogFormatError
from matchlab.io.limits import exceeded
from matchlab.io.scan import BAD, NEWLINE, scan
from matchlab.io.source import LogSource
from matchlab.model.match import Match, MatchMeta, TeamInfo
from matchlab.model.pitch import ROBOCUP_2D_PITCH, LeagueConstants, Pitch

SUPPORTED_VERSIONS = (4, 5, 6)
COUNTER_NAMES_V5 = (
    "kick", "dash", "turn", "catch", "move", "turn_neck", "change_view", "say", "tackle",
    "pointto", "attentionto",
)
COUNTER_NAMES_V6 = COUNTER_NAMES_V5 + ("change_focus",)
STAMINA_NAMES = ("stamina", "effort", "recovery", "capacity")

# Player STATE bits (rcssserver types.h)
STATE_ACTIVE = 0x1
STATE_KICK = 0x2
STATE_KICK_FAULT = 0x4
STATE_GOALIE = 0x8
STATE_CATCH = 0x10
STATE_CATCH_FAULT = 0x20
STATE_TACKLE = 0x1000
STATE_TACKLE_FAULT = 0x2000

_HEADER = re.compile(rb"ULG(\d+)\s*$")
_PARAM = re.compile(rb"\((\w+) ((?:\"[^\"]*\")|[^()]*)\)")
_PLAYMODE = re.compile(rb"\(playmode (\d+) (\w+)\)\s*$")
_TEAM = re.compile(rb"\(team (\d+) (\S+) (\S+) (-?\d+) (-?\d+)(?: (-?\d+) (-?\d+) (-?\d+) (-?\d+))?\)\s*$")
_MSG = re.compile(rb"\(msg (\d+) (\d+) \"(.*)\"\)\s*$", re.S)
_RESULT = re.compile(r"\(result (\d{12})")
_IGNORED = (b"(draw ",)  # monitor drawing commands carry nothing we model

_K_V, _K_S, _K_C, _K_F, _K_B = (ord(c) for c in "vscfb")
_K_L, _K_R, _K_H = ord("l"), ord("r"), ord("h")


def is_rcg(data: bytes) -> bool:
    return data.startswith(b"ULG")


def _fail(src: LogSource, message: str, line: int | None = None) -> LogFormatError:
    return LogFormatError(message, source=src.name, line=line)


def _parse_params(line: bytes) -> dict:
    out: dict = {}
    for key, raw in _PARAM.findall(line):
        text = raw.decode("utf-8", "replace").strip()
        if text.startswith('"'):
            out[key.decode()] = text.strip('"')
            continue
        try:
            out[key.decode()] = int(text)
        except ValueError:
            try:
                out[key.decode()] = float(text)
            except ValueError:
                out[key.decode()] = text
    return out


def read_rcg(src: LogSource) -> Match:
    """Parse a text rcg (v4-v6) into a :class:`Match`. Raises :class:`LogFormatError`.

    The text is streamed: each decompressed chunk's show lines are scanned while the next
    chunk is being inflated (see :meth:`LogSource.chunks`).
    """
    body = _Body(src)
    for first_lineno, lines in src.line_batches():
        body.feed(first_lineno, lines)
    if body.version is None:
        raise _fail(src, "empty file")
    if not body.show_lineno:
        raise _fail(src, "the log has no frames (no show lines)")
    values = np.concatenate(body.values) if len(body.values) > 1 else body.values[0]
    kinds = np.concatenate(body.kinds) if len(body.kinds) > 1 else body.kinds[0]
    frames = _parse_shows(src, values, kinds, body.show_lineno)
    return _build_match(src, body.version, body.header, frames, body.events, body.show_lineno)


class _Body:
    """Incremental line classification: header first, then playmode/team/msg/show lines."""

    def __init__(self, src: LogSource):
        self.src = src
        self.version: int | None = None
        self.header: dict = {"server_param": {}, "player_param": {}, "player_types": {}}
        self.in_header = True
        self.show_lineno: list[int] = []
        self.events: list[tuple[int, str, tuple]] = []  # (show index it precedes, kind, payload)
        self.values: list[np.ndarray] = []
        self.kinds: list[np.ndarray] = []
        self.meta_bytes = 0  # header lines and msg texts, kept as the match's metadata

    def feed(self, first_lineno: int, lines: list[bytes]) -> None:
        i = 0
        if self.version is None:
            if not lines or (len(lines) == 1 and not lines[0].strip()):
                return
            self.version = _header_version(self.src, lines[0])
            i = 1
        if self.in_header:
            i = self._header(first_lineno, lines, i)
        shows = self._classify(first_lineno, lines, i)
        if shows:
            shows.append(b"")  # so the join ends with a newline
            v, k = scan(b"\n".join(shows))
            self.values.append(v)
            self.kinds.append(k)

    def _header(self, first_lineno: int, lines: list[bytes], i: int) -> int:
        h = self.header
        while i < len(lines):
            line = lines[i]
            if line.startswith((b"(server_param ", b"(player_param ", b"(player_type ")):
                self._count_meta(len(line), first_lineno + i)
            if line.startswith(b"(server_param "):
                h["server_param"] = _parse_params(line[len(b"(server_param "):])
            elif line.startswith(b"(player_param "):
                h["player_param"] = _parse_params(line[len(b"(player_param "):])
            elif line.startswith(b"(player_type "):
                params = _parse_params(line[len(b"(player_type "):])
                if not isinstance(params.get("id"), int):
                    raise _fail(self.src, "player_type line without an integer id", first_lineno + i)
                bad = next((k for k, v in params.items() if not isinstance(v, (int, float)) or not math.isfinite(v)), None)
                if bad is not None:  # rcssserver writes only numbers here, and the events use them
                    raise _fail(self.src, f"player_type parameter {bad} is not a finite number", first_lineno + i)
                h["player_types"][params["id"]] = params
            else:
                self.in_header = False
                break
            i += 1
        return i

    def _classify(self, first_lineno: int, lines: list[bytes], start: int) -> list[bytes]:
        src, events, show_lineno = self.src, self.events, self.show_lineno
        shows: list[bytes] = []
        # compress() skips the empty lines in C: a file of blank lines costs no Python loop
        for i in compress(range(start, len(lines)), lines[start:]):
            line = lines[i]
            if line.startswith(b"(show "):
                shows.append(line)
                show_lineno.append(first_lineno + i)
                if len(show_lineno) > self.src.limits.max_frames:
                    raise exceeded("more show lines (frames) than the limit", "max_frames",
                                   self.src.limits.max_frames, source=src.name, line=first_lineno + i)
                continue
            if not line.strip():
                continue
            n = len(show_lineno)
            lineno = first_lineno + i
            if line.startswith(b"(playmode "):
                m = _PLAYMODE.match(line)
                if m is None:
                    raise _fail(src, "malformed playmode line", lineno)
                events.append((n, "playmode", (int(m.group(1)), m.group(2).decode())))
            elif line.startswith(b"(team "):
                m = _TEAM.match(line)
                if m is None:
                    raise _fail(src, "malformed team line", lineno)
                g = m.groups()
                events.append((n, "team", (int(g[0]), g[1].decode(), g[2].decode(), int(g[3]), int(g[4]),
                                           tuple(int(x) for x in g[5:] if x is not None))))
            elif line.startswith(b"(msg "):
                m = _MSG.match(line)
                if m is None:
                    raise _fail(src, "malformed msg line", lineno)
                self._count_meta(len(m.group(3)), lineno)
                events.append((n, "msg", (int(m.group(1)), int(m.group(2)), m.group(3).decode("utf-8", "replace"))))
            elif line.startswith(_IGNORED):
                continue
            elif line.startswith((b"(server_param", b"(player_param", b"(player_type")):
                raise _fail(src, "parameter line after the match started", lineno)
            else:
                preview = line[:40].decode("latin-1").encode("unicode_escape").decode()
                raise _fail(src, f"unrecognised line '{preview}'", lineno)
        return shows

    def _count_meta(self, size: int, lineno: int) -> None:
        self.meta_bytes += size
        limit = self.src.limits.max_meta_bytes
        if self.meta_bytes > limit:
            raise exceeded("header and message lines hold more metadata than the limit", "max_meta_bytes", limit,
                           source=self.src.name, line=lineno)


def _header_version(src: LogSource, first: bytes) -> int:
    if not first.startswith(b"ULG"):
        preview = first[:20].decode("latin-1").encode("unicode_escape").decode()
        raise _fail(src, f"not a RoboCup game log: expected a 'ULG4'..'ULG6' header, found '{preview}'", 1)
    m = _HEADER.match(first)
    if m is None:
        version_byte = first[3] if len(first) > 3 else None
        if version_byte is not None and version_byte < 32:
            raise _fail(src, f"binary rcg (version {version_byte}) is not supported; "
                             "convert it to text with rcssserver's rcgconvert", 1)
        raise _fail(src, f"malformed rcg header '{first[:20].decode('latin-1')}'", 1)
    version = int(m.group(1))
    if version not in SUPPORTED_VERSIONS:
        raise _fail(src, f"unsupported rcg version {version} (supported: 4, 5, 6)", 1)
    return version


def _next_word_finder(words: np.ndarray, size: int):
    """A function giving, for token indices i, the index of the first non-number token after i."""
    words = np.append(words, size)

    def next_word(idx: np.ndarray) -> np.ndarray:
        return words[np.searchsorted(words, idx, side="right")]

    return next_word


def _parse_shows(src: LogSource, values: np.ndarray, kinds: np.ndarray, show_lineno: list[int]) -> dict:
    n_lines = len(show_lineno)
    # One pass finds every non-number token; the rest works on that much shorter list.
    words = np.flatnonzero(kinds)
    word_kind = kinds[words]
    newline = words[word_kind == NEWLINE]
    if newline.size != n_lines:
        raise _fail(src, "show lines could not be split (embedded newline?)", show_lineno[0])
    line_start = np.concatenate([[0], newline[:-1] + 1])

    def line_of(tokens: np.ndarray) -> np.ndarray:
        return np.searchsorted(newline, tokens)

    def bad_tokens(tokens: np.ndarray, what: str) -> LogFormatError:
        return _fail(src, what, show_lineno[int(line_of(np.min(tokens)))])

    if (word_kind == BAD).any():
        raise bad_tokens(words[word_kind == BAD], "show line holds a malformed number")
    # numbers beyond what a float or the int32 fields hold (1e309, 99999999999) are not a log's
    huge = (kinds == 0) & ~(np.abs(values) < 2.0**31)
    if huge.any():
        raise bad_tokens(np.flatnonzero(huge), "show line holds a number out of range")

    # (show CYCLE ((b) X Y VX VY) ...)
    ok = (kinds[line_start] == ord("s")) & (kinds[np.minimum(line_start + 1, kinds.size - 1)] == 0)
    ball_tok = np.minimum(line_start + 2, kinds.size - 1)
    ok &= kinds[ball_tok] == _K_B
    for k in range(1, 5):
        ok &= kinds[np.minimum(ball_tok + k, kinds.size - 1)] == 0
    if not ok.all():
        i = int(np.flatnonzero(~ok)[0])
        raise _fail(src, "show line does not start with '(show CYCLE ((b) X Y VX VY)'", show_lineno[i])
    cycle = values[line_start + 1]
    ball = values[ball_tok[:, None] + np.arange(1, 5)]

    # Player blocks start at a side word ('l'/'r') that follows a number.
    sides = words[(word_kind == _K_L) | (word_kind == _K_R)]
    starts = sides[kinds[np.maximum(sides - 1, 0)] == 0]
    per_line = np.bincount(line_of(starts), minlength=n_lines)
    P = int(per_line[0])
    if P == 0 or (per_line != P).any():
        i = int(np.flatnonzero(per_line != P)[0]) if P else 0
        raise _fail(src, f"show line has {per_line[i]} players, the first show line has {P}", show_lineno[i])
    per_team = max(int((kinds[starts[:P]] == _K_L).sum()), int((kinds[starts[:P]] == _K_R).sum()))
    if per_team > src.limits.max_players_per_team:
        raise exceeded(f"a team of {per_team} players", "max_players_per_team", src.limits.max_players_per_team,
                       source=src.name, line=show_lineno[0])
    nxt = _next_word_finder(words, kinds.size)
    size = kinds.size
    def at(idx: np.ndarray) -> np.ndarray:
        return np.minimum(idx, size - 1)

    fixed = starts[:, None] + np.arange(1, 10)  # unum type state x y vx vy body neck
    if (kinds[at(fixed)] != 0).any():
        raise bad_tokens(starts[(kinds[at(fixed)] != 0).any(axis=1)],
                         "player block does not start with '(SIDE UNUM) TYPE STATE X Y VX VY BODY NECK'")
    f = values[at(fixed)]
    p = starts + 10
    has_arm = kinds[at(p)] == 0
    arm = np.where(has_arm[:, None], values[at(p[:, None] + np.arange(2))], np.nan)
    p = p + 2 * has_arm
    if (kinds[at(p)] != _K_V).any():
        raise bad_tokens(starts[kinds[at(p)] != _K_V], "player block lacks its (v QUALITY WIDTH) view")
    view_q = (kinds[at(p + 1)] == _K_H).astype(np.float64)
    view_w = values[at(p + 2)]
    p = p + 3
    has_fp = (kinds[at(p)] == _K_F) & (kinds[at(p + 1)] == 0)
    fp = np.where(has_fp[:, None], values[at(p[:, None] + np.array([1, 2]))], np.nan)
    p = p + 3 * has_fp
    if (kinds[at(p)] != _K_S).any():
        raise bad_tokens(starts[kinds[at(p)] != _K_S], "player block lacks its (s ...) stamina")
    ns = nxt(p) - p - 1
    S = int(ns[0])
    if (ns != S).any() or S not in (3, 4):
        raise bad_tokens(starts[ns != S], "stamina block has an unexpected number of values")
    stamina = values[at(p[:, None] + 1 + np.arange(S))]
    p = p + 1 + S
    has_focus = kinds[at(p)] == _K_F
    focus_side = np.where(has_focus, np.where(kinds[at(p + 1)] == _K_L, 0, 1), -1)
    focus_unum = np.where(has_focus, values[at(p + 2)], -1)
    p = p + 3 * has_focus
    if (kinds[at(p)] != _K_C).any():
        raise bad_tokens(starts[kinds[at(p)] != _K_C], "player block lacks its (c ...) counters")
    nc = nxt(p) - p - 1
    K = int(nc[0])
    if (nc != K).any() or K not in (11, 12):
        raise bad_tokens(starts[nc != K], "counter block has an unexpected number of values")
    counters = values[at(p[:, None] + 1 + np.arange(K))]
    end = p + 1 + K
    next_start = np.append(starts[1:], size)
    ends_ok = (kinds[at(end)] == NEWLINE) | (end == next_start)
    if not ends_ok.all():
        raise bad_tokens(starts[~ends_ok], "unexpected tokens after a player's counters")

    side = (kinds[starts] == _K_R).astype(np.int8).reshape(n_lines, P)
    unum = f[:, 0].astype(np.int64).reshape(n_lines, P)
    if (side != side[0]).any() or (unum != unum[0]).any():
        i = int(np.flatnonzero(((side != side[0]) | (unum != unum[0])).any(axis=1))[0])
        raise _fail(src, "players are listed in a different order than in the first show line", show_lineno[i])
    return {
        "cycle": cycle, "ball": ball, "P": P, "side": side[0], "unum": unum[0],
        "type": f[:, 1], "state": f[:, 2], "pos": f[:, 3:5], "vel": f[:, 5:7], "body": f[:, 7], "neck": f[:, 8],
        "arm": arm, "view": np.stack([view_q, view_w], axis=1), "fp": fp, "has_fp": bool(has_fp.any()),
        "stamina": stamina, "focus": np.stack([focus_side, focus_unum], axis=1), "counters": counters,
    }


def _slot_layout(side: np.ndarray, unum: np.ndarray) -> tuple[np.ndarray, np.ndarray, int, list[list[int]]]:
    """Team and slot of each of the P listed players; slots ordered by uniform number."""
    teams = side.astype(np.int64)
    slot = np.zeros_like(teams)
    ids: list[list[int]] = [[], []]
    for t in (0, 1):
        members = np.flatnonzero(teams == t)
        order = members[np.argsort(unum[members], kind="stable")]
        slot[order] = np.arange(order.size)
        ids[t] = [int(u) for u in unum[order]]
    N = max(len(ids[0]), len(ids[1]))
    return teams, slot, N, ids


def _build_match(src: LogSource, version: int, header: dict, fr: dict, events, show_lineno) -> Match:
    T, P = fr["cycle"].size, fr["P"]
    teams, slot, N, ids = _slot_layout(fr["side"], fr["unum"])
    sp = header["server_param"]
    step = sp.get("simulator_step", 100) or 100
    if isinstance(step, bool) or not isinstance(step, (int, float)) or not (math.isfinite(step) and step > 0):
        raise _fail(src, f"server_param parameter simulator_step is not a positive number: {str(step)[:40]!r}")
    rate = 1000.0 / float(step)

    # rcssserver lists l1..lN then r1..rN: then the team layout is a plain reshape.
    plain = P == 2 * N and (teams == np.repeat([0, 1], N)).all() and (slot == np.tile(np.arange(N), 2)).all()

    def grid(flat: np.ndarray, fill, dtype, field: str = "", top: int = 0) -> np.ndarray:
        """(T*P, ...) per listed player -> (T, 2, N, ...) per team slot. An integer ``field``
        (read as a float by the scanner) must be a finite number within +-``top``, the column it
        is stored in: a cast of NaN or of 1e30 gives garbage, not an error."""
        if field:
            bad = ~(np.abs(flat) <= top)
            if bad.any():
                row = int(np.flatnonzero(bad.reshape(len(flat), -1).any(axis=1))[0])
                raise _fail(src, f"a player's {field} is not an integer from -{top} to {top}",
                            show_lineno[row // P])
        tail = flat.shape[1:]
        if plain:
            return flat.reshape((T, 2, N) + tail).astype(dtype, copy=False)
        out = np.full((T, 2, N) + tail, fill, dtype=dtype)
        out[:, teams, slot] = flat.reshape((T, P) + tail)
        return out

    state = grid(fr["state"], 0, np.int64, "state", 2**31 - 1).astype(np.int32)
    absent = state == 0
    # Slots whose player never connected (handicapped teams) carry uniform number 0.
    used = (~absent).any(axis=0)
    ids = [[u if used[t, k] else 0 for k, u in enumerate(ids[t])] for t in (0, 1)]
    pos = grid(fr["pos"], np.nan, np.float64)
    vel = grid(fr["vel"], np.nan, np.float64) * rate
    body = np.deg2rad(grid(fr["body"], np.nan, np.float64))
    neck = np.deg2rad(grid(fr["neck"], np.nan, np.float64))
    for arr in (pos, vel, body, neck):
        arr[absent] = np.nan

    playmode_names, playmode, score, team_names, final, played_at, messages, penalties = \
        _timeline(src, events, T, show_lineno)
    cycle = fr["cycle"].astype(np.int64)
    stopped = np.zeros(T, dtype=bool)
    stopped[1:] = cycle[1:] == cycle[:-1]
    ball = fr["ball"]

    types = header["player_types"]
    default_type = types.get(0, {})

    def num(key: str, default: float, *, first: dict | None = None) -> float:
        # a parameter line's value, as a finite number (the log's own, else rcssserver's default)
        where, v = ("player_type 0", first[key]) if first is not None and key in first else ("server_param", sp.get(key, default))
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise _fail(src, f"{where} parameter {key} is not a finite number: {str(v)[:40]!r}")
        return float(v)

    player_size = num("player_size", 0.3, first=default_type)
    ball_size = num("ball_size", 0.085)
    margin = num("kickable_margin", 0.7, first=default_type)
    speed_max = num("player_speed_max", 1.05, first=default_type)
    # here the server's own dash_power_rate comes first, the default type's after it
    rate_of_dash = num("dash_power_rate", 0.0) if "dash_power_rate" in sp else \
        num("dash_power_rate", 0.006, first=default_type)
    accel = rate_of_dash * num("maxpower", 100)
    constants = LeagueConstants(
        player_radius=player_size,
        ball_radius=ball_size,
        kickable_distance=player_size + ball_size + margin,
        player_max_speed=speed_max * rate,
        player_max_accel=accel * rate * rate,
        ball_max_speed=num("ball_speed_max", 3.0) * rate,
        extra={k: num(k, 0.0) if k in sp else None
               for k in ("catchable_area_l", "catchable_area_w", "tackle_dist", "control_radius")},
    )
    goal_width = num("goal_width", ROBOCUP_2D_PITCH.goal_width)
    pitch = Pitch(**{**ROBOCUP_2D_PITCH.to_dict(), "goal_width": goal_width})
    meta = MatchMeta(
        league="robocup2d",
        format="rcg",
        format_version=str(version),
        teams=(TeamInfo(team_names[0], tuple(ids[0])), TeamInfo(team_names[1], tuple(ids[1]))),
        final_score=final,
        pitch=pitch,
        constants=constants,
        frame_rate_hz=rate,
        source_sha256=src.sha256,
        source_name=src.name,
        played_at=played_at,
        params={
            "server_param": sp,
            "player_param": header["player_param"],
            "player_types": [types[k] for k in sorted(types)],
            "messages": messages,
            "penalty_score": penalties,
        },
    )
    counter_names = COUNTER_NAMES_V6 if fr["counters"].shape[1] == 12 else COUNTER_NAMES_V5
    match = Match(
        meta=meta,
        frame=cycle,
        t=cycle / rate,
        ball=ball[:, :2].copy(),
        players=pos,
        playmode=playmode,
        score=score,
        stopped=stopped,
        playmode_names=playmode_names,
        counter_names=counter_names,
        ball_vel=ball[:, 2:4] * rate,
        player_vel=vel,
        body=body,
        neck=neck,
        player_state=state,
        player_type=grid(fr["type"], -1, np.int64, "type", 2**15 - 1).astype(np.int16),
        stamina=grid(fr["stamina"], np.nan, np.float64),
        counters=grid(fr["counters"], 0, np.int64, "counters", 2**31 - 1).astype(np.int32),
        focus=grid(fr["focus"], -1, np.int64, "focus", 2**15 - 1).astype(np.int16),
        view=grid(fr["view"], np.nan, np.float64),
        focus_point=grid(fr["fp"], np.nan, np.float64) if fr["has_fp"] else None,
        arm=np.deg2rad(grid(fr["arm"], np.nan, np.float64)) if np.isfinite(fr["arm"]).any() else None,
    )
    match.validate()
    return match


def _timeline(src: LogSource, events, T: int, show_lineno):
    """Play mode and score of every frame from the playmode/team lines that precede it."""
    names: list[str] = ["before_kick_off"]
    index = {"before_kick_off": 0}
    pm_at = np.zeros(T + 1, dtype=np.int64)  # change points: code set at frame i
    pm_set = np.zeros(T + 1, dtype=bool)
    score_at = np.zeros((T + 1, 2), dtype=np.int64)
    score_set = np.zeros(T + 1, dtype=bool)
    team_names: tuple[str, str] | None = None
    final = (0, 0)
    penalties: list[int] = []
    played_at = None
    messages = []
    for n, kind, payload in events:
        if kind == "playmode":
            name = payload[1]
            if name not in index:
                index[name] = len(names)
                names.append(name)
            pm_at[n] = index[name]
            pm_set[n] = True
        elif kind == "team":
            _, left, right, ls, rs, pen = payload
            team_names = team_names or (left, right)
            score_at[n] = (ls, rs)
            score_set[n] = True
            final = (ls, rs)
            penalties = list(pen)
        else:
            cycle, board, text = payload
            messages.append({"cycle": cycle, "board": board, "text": text})
            m = _RESULT.search(text)
            if m:
                try:
                    played_at = datetime.strptime(m.group(1), "%Y%m%d%H%M").isoformat()
                except ValueError:
                    played_at = None
    if team_names is None:
        raise _fail(src, "the log has no team line, so the teams are unknown")
    # forward-fill the last change at or before each frame
    idx = np.where(pm_set, np.arange(T + 1), 0)
    np.maximum.accumulate(idx, out=idx)
    playmode = np.where(pm_set[idx], pm_at[idx], 0)[:T].astype(np.int16)
    sidx = np.where(score_set, np.arange(T + 1), 0)
    np.maximum.accumulate(sidx, out=sidx)
    score = np.where(score_set[sidx][:, None], score_at[sidx], 0)[:T].astype(np.int16)
    return tuple(names), playmode, score, team_names, final, played_at, messages, penalties
