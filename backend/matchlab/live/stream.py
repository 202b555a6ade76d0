"""What ``/ws/live/{channel}`` sends: the channel's description, then each frame with its
players' Voronoi cells (thesis §3.4: each player's space, bounded by the pitch).

The cells of a frame are computed once however many clients listen (``Channel.derived``), and
so is the JSON text; :mod:`matchlab.live.fanout` hands that one text to every WebSocket.
"""

from __future__ import annotations

import json

import numpy as np

from matchlab.live.hub import Channel
from matchlab.model.frame import Frame
from matchlab.spatial import snapshot


def meta_message(channel: Channel) -> str:
    return json.dumps({"type": "meta", "channel": channel.name, **channel.meta.to_dict()})


def frame_cells(frame: Frame, bounds: tuple[float, float, float, float]) -> list[list[list[list[float]] | None]]:
    """Per team, per slot: the cell's counter-clockwise vertices [[x, y], ...] in m, or None."""
    return [[None if p is None else np.round(p, 3).tolist() for p in team]
            for team in snapshot.frame_cells(frame.players, bounds)]


def _key(cells: bool) -> str:
    return "json+cells" if cells else "json"


def frame_message(channel: Channel, frame: Frame, *, cells: bool = True) -> str:
    """The JSON text of one frame (``{"type": "frame", ...}``), shared by all listeners."""
    if not cells:
        return channel.derived(_key(False), frame, lambda f: json.dumps({"type": "frame", **f.to_dict()}))

    def encode(f: Frame) -> str:
        return json.dumps({"type": "frame", **f.to_dict(), "cells": frame_cells(f, channel.meta.pitch.bounds)})

    return channel.derived(_key(True), frame, encode)
