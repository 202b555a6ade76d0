"""What a viewer draws of one controller decision: the active representative, each variable's
region with its count and whether it is met, the candidate targets and the chosen ones, as a
small JSON-safe dict (the ``control`` field of a live frame, :class:`matchlab.model.frame.Frame`).

Regions are sent as the shapes they are (a disc's centre and radius, a polygon's corners), not
as polylines: a viewer draws a circle from three numbers. For a replay, :func:`replayed`
rebuilds the same picture from a recorded frame (regions are functions of the ball and the
opponents, so only the strategy and the targets need storing) and counts what the robots'
actual positions meet, which is what Table 5.6 scores.
"""

from __future__ import annotations

import numpy as np

from matchlab.concepts.catalogue.shapes import ConvexPolygon, Disc
from matchlab.control.actions import segment_actions
from matchlab.control.controller import Decision
from matchlab.control.evaluate import frame_plays
from matchlab.control.segmentation import PitchModel, pitch_model
from matchlab.control.strategy import Strategy
from matchlab.model.pitch import Pitch

MAX_CANDIDATES = 400  # candidate targets sent per frame (the rest are not drawn)


def _r(x: float) -> float:
    return round(float(x), 4)


def _shape(shape) -> dict:
    if isinstance(shape, Disc):
        return {"kind": "disc", "centre": [_r(shape.centre[0]), _r(shape.centre[1])],
                "radius": _r(shape.radius) if shape.bounded else None, "outside": bool(shape.outside)}
    if isinstance(shape, ConvexPolygon):
        return {"kind": "polygon", "vertices": [[_r(x), _r(y)] for x, y in shape.vertices]}
    return {"kind": "unknown"}


def _regions(model: PitchModel, counts: np.ndarray, met: np.ndarray) -> list[dict]:
    out = []
    for req, shape, c, ok in zip(model.representative.requirements, model.shapes, counts, met):
        out.append({"label": req.label, "relation": req.relation, "robots": int(req.robots), "count": int(c),
                    "met": bool(ok), **_shape(shape)})
    return out


def _points(p: np.ndarray) -> list[list[float]]:
    p = np.asarray(p, dtype=np.float64).reshape(-1, 2)[:MAX_CANDIDATES]
    return [[_r(x), _r(y)] for x, y in p if np.isfinite(x) and np.isfinite(y)]


def describe(decision: Decision, strategy: str = "") -> dict | None:
    """The overlay of a live decision (None when the team holds without a representative)."""
    if decision.model is None:
        return {"play": None, "strategy": strategy, "method": decision.method, "fallback": decision.fallback,
                "regions": [], "candidates": [], "targets": []}
    return {"play": decision.play, "strategy": strategy, "method": decision.method, "fallback": decision.fallback,
            "kept": decision.kept, "reproduced": decision.reproduced,
            "regions": _regions(decision.model, decision.counts, decision.met),
            "candidates": _points(decision.candidates), "targets": _points(decision.targets[decision.placed])}


def replayed(strategy: Strategy, pitch: Pitch, ball: np.ndarray, home: np.ndarray, away: np.ndarray,
             targets: np.ndarray | None, team: int = 0, candidates: bool = True) -> dict | None:
    """The overlay of a recorded frame: our ``home`` (N, 2) robots, ``away`` (M, 2), ``targets``
    (N, 2) what the controller asked for then; counts and met on the robots' positions;
    ``candidates``: the deepest point of every segment of the frame, as the segment generator
    finds them (what the controller chose from)."""
    ball = np.asarray(ball, dtype=np.float64)
    if not np.isfinite(ball).all():
        return None
    play = frame_plays(strategy, ball[None], team)[0]
    rep = strategy.play(play)
    home = np.asarray(home, dtype=np.float64)
    away = np.asarray(away, dtype=np.float64)
    on = home[np.isfinite(home).all(axis=1)]
    model = pitch_model(rep, pitch, team, ball, on, away[np.isfinite(away).all(axis=1)])
    sig = model.signatures(on)
    counts = sig.sum(axis=0).astype(np.int64)
    met = rep.met(counts, len(on))
    found = segment_actions(model).best if candidates else np.zeros((0, 2))
    return {"play": play, "strategy": strategy.name, "method": "recorded", "fallback": None,
            "reproduced": bool(met.all()), "regions": _regions(model, counts, met), "candidates": _points(found),
            "targets": [] if targets is None else _points(targets)}
