"""Limits on what a log may hold, checked while it is read (before memory is spent on it).

Every limit is a setting (``MATCHLAB_<NAME>``, README "Settings") and a refusal names it; the
defaults, and why they are what they are, live with the settings (:mod:`matchlab.settings`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

from matchlab.errors import LimitExceeded
from matchlab.settings import Settings

# A gzip that inflates to less than this is never refused for its ratio (tiny files compress
# oddly well); above it the ratio limit applies.
INFLATE_RATIO_FLOOR = 8 << 20


def _default(name: str):
    return field(default=Settings.model_fields[name].default)


@dataclass(frozen=True)
class ReadLimits:
    max_inflate_ratio: float = _default("max_inflate_ratio")  # inflated size / gzip size
    max_inflated_bytes: int = _default("max_inflated_bytes")  # inflated size, whatever the ratio
    max_frames: int = _default("max_frames")
    max_players_per_team: int = _default("max_players_per_team")
    max_line_bytes: int = _default("max_line_bytes")  # longest line, header lines included
    max_meta_bytes: int = _default("max_meta_bytes")  # metadata kept with the match

    @classmethod
    def from_settings(cls, settings) -> "ReadLimits":
        return cls(**{f.name: getattr(settings, f.name) for f in fields(cls)})

    def inflated_allowance(self, compressed_bytes: int) -> int:
        return int(min(self.max_inflated_bytes, max(self.max_inflate_ratio * compressed_bytes, INFLATE_RATIO_FLOOR)))


def setting_name(field_name: str) -> str:
    return f"MATCHLAB_{field_name.upper()}"


def exceeded(message: str, field_name: str, limit: float, *, source: str | None = None,
             line: int | None = None, too_large: bool = False) -> LimitExceeded:
    return LimitExceeded(message, setting=setting_name(field_name), limit=limit, source=source, line=line,
                         too_large=too_large)


# Column widths of the matches table (store/models.py): longer values cannot be stored on
# PostgreSQL, so every reader's metadata is checked against them.
TEXT_FIELDS = {"league": 32, "team name": 128, "played_at": 32}


def check_meta(meta, limits: ReadLimits, source: str) -> None:
    """Refuse metadata over ``max_meta_bytes``, too long for the store's columns, or with
    numbers the analyses and JSON cannot use (a NaN pitch, an infinite frame rate)."""
    import json
    import math

    from matchlab.errors import LogFormatError

    if not (math.isfinite(meta.frame_rate_hz) and meta.frame_rate_hz > 0):
        raise LogFormatError(f"frame rate {meta.frame_rate_hz!r} Hz is not a positive number", source=source)
    pitch = meta.pitch.to_dict()
    if not all(math.isfinite(v) and v >= 0 for v in pitch.values()) or not (pitch["length"] > 0 and pitch["width"] > 0):
        raise LogFormatError("pitch dimensions must be positive numbers", source=source)
    try:
        json.dumps(meta.constants.to_dict(), allow_nan=False)
    except ValueError:
        raise LogFormatError("league constants must be finite numbers (a parameter line holds nan or inf)",
                             source=source) from None
    values = {"league": [meta.league], "team name": list(meta.team_names), "played_at": [meta.played_at or ""]}
    for what, items in values.items():
        for v in items:
            if len(v) > TEXT_FIELDS[what]:
                raise LogFormatError(f"{what} is {len(v)} characters long; at most {TEXT_FIELDS[what]} are stored",
                                     source=source)
    size = len(meta.to_json())
    if size > limits.max_meta_bytes:
        raise exceeded(f"metadata of {size} bytes", "max_meta_bytes", limits.max_meta_bytes, source=source)


# Physical bounds on what a log says (issue 27: 1e308 coordinates and t = 1e308 were stored, and
# then made 500s and a team space of 0 %). Generous, so that no real log is refused: positions
# within POSITION_PITCHES pitch lengths (widths) of the centre spot, the pitch counted at least
# as large as the largest league's (RoboCup 2D, 105 x 68 m: a log's pitch may be the default of
# a league it does not name), times within MAX_TIME_S of
# zero (a week), frame rates of MIN_RATE_HZ to MAX_RATE_HZ, velocities under MAX_SPEED_M_S
# (the ball of the RoboCup 2D server moves at most 3 m a cycle, 30 m/s).
POSITION_PITCHES = 5.0
LARGEST_PITCH_M = (105.0, 68.0)
MAX_TIME_S = 7 * 24 * 3600.0
MIN_RATE_HZ = 0.1
MAX_RATE_HZ = 10_000.0
MAX_SPEED_M_S = 1000.0
MAX_SCORE = 32767


def _worst(a, bound: float):
    """The value of ``a`` furthest outside [-bound, bound] (NaN = absent is fine), or None."""
    import numpy as np

    a = np.asarray(a, dtype=float)
    bad = np.isinf(a) | (np.abs(np.nan_to_num(a)) > bound)
    if not bad.any():
        return None
    return float(a[bad].flat[np.argmax(np.abs(np.nan_to_num(a[bad], posinf=np.inf, neginf=-np.inf)))])


def check_values(match, source: str) -> None:
    """Refuse (LogFormatError, a 422) a match whose values no pitch could hold: positions far off
    the pitch, times or frame rates out of any real range, velocities beyond any robot or ball,
    scores beyond the store's column."""
    from matchlab.errors import LogFormatError

    meta = match.meta
    if not MIN_RATE_HZ <= meta.frame_rate_hz <= MAX_RATE_HZ:
        raise LogFormatError(f"frame rate {meta.frame_rate_hz:g} Hz is outside {MIN_RATE_HZ:g}-{MAX_RATE_HZ:g} Hz",
                             source=source)
    half = (POSITION_PITCHES * max(meta.pitch.length, LARGEST_PITCH_M[0]) / 2,
            POSITION_PITCHES * max(meta.pitch.width, LARGEST_PITCH_M[1]) / 2)
    for name, arr in (("ball", match.ball), ("players", match.players)):
        for axis, what in ((0, "x"), (1, "y")):
            v = _worst(arr[..., axis], half[axis])
            if v is not None:
                raise LogFormatError(f"{name} {what} = {v:g} m is more than {half[axis]:g} m ({POSITION_PITCHES:g} "
                                     f"pitch {'lengths' if axis == 0 else 'widths'}) from the centre", source=source)
    import numpy as np

    if np.isnan(match.t).any():
        raise LogFormatError("time t is not a number in some frame", source=source)
    v = _worst(match.t, MAX_TIME_S)
    if v is not None:
        raise LogFormatError(f"time t = {v:g} s is not within {MAX_TIME_S:g} s of zero", source=source)
    for name in ("ball_vel", "player_vel"):
        arr = getattr(match, name)
        if arr is not None and (v := _worst(arr, MAX_SPEED_M_S)) is not None:
            raise LogFormatError(f"{name} = {v:g} m/s is beyond {MAX_SPEED_M_S:g} m/s", source=source)
    if match.score.size and not (0 <= float(np.min(match.score)) and float(np.max(match.score)) <= MAX_SCORE):
        raise LogFormatError(f"scores must be 0-{MAX_SCORE}", source=source)
