"""The controller's overlay (``control/overlay.py``: regions, candidates, targets in the team's own
frame) turned into the field frame for a team that defends the right goal: every point half a
turn round the centre spot. Discs keep their radius, polygons their corners' order."""

from __future__ import annotations

_POINT_LISTS = ("candidates", "targets", "vertices")


def _turn(value):
    if isinstance(value, list):
        if len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
            return [-value[0], -value[1]]
        return [_turn(v) for v in value]
    if isinstance(value, dict):
        return {k: (_turn(v) if k in _POINT_LISTS or k == "centre" else
                    [_turn(r) for r in v] if k == "regions" and isinstance(v, list) else v)
                for k, v in value.items()}
    return value


def field_overlay(overlay: dict | None, side: int | None) -> dict | None:
    """``overlay`` for a team on ``side`` (0 = left: unchanged)."""
    if overlay is None or side != 1:
        return overlay
    return _turn(overlay)
