"""Limits on what a log may hold, checked while it is read (before memory is spent on it).

Every limit is a setting (``MATCHLAB_<NAME>``, README "Settings") and a refusal names it. The
defaults leave room for every real log we know: a full RoboCup game is ~7 500 frames, 25 MB of
text, 4-5x its gzip, with a 4 KB ``server_param`` line and ~22 KB of metadata; a 60 Hz robot
tracking log of a 13-minute match is 47 000 frames.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

from matchlab.errors import LimitExceeded

# A gzip that inflates to less than this is never refused for its ratio (tiny files compress
# oddly well); above it the ratio limit applies.
INFLATE_RATIO_FLOOR = 8 << 20


@dataclass(frozen=True)
class ReadLimits:
    max_inflate_ratio: float = 20.0  # inflated size / gzip size
    max_inflated_bytes: int = 256 << 20  # inflated size, whatever the ratio
    max_frames: int = 50_000
    max_players_per_team: int = 11  # the largest team of the leagues we read (11 a side)
    max_line_bytes: int = 64 << 10  # longest line, header and metadata lines included
    max_meta_bytes: int = 256 << 10  # metadata kept with the match (header, messages, # lines)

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
