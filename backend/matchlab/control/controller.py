"""The representative controller of thesis chapter 5 (Fig. 5.1, Listings 5.1-5.4), one camera
frame at a time.

:func:`decide` is a pure function: a strategy, the pitch, the settings, one frame (ball, our
robots, the opponents) and the state the previous frame left -> a :class:`Decision` (the valid
representative, a target per robot, which variables the targets meet, and what an overlay
draws) and the next :class:`ControlState`. :class:`Controller` holds only that state, for loops
that call it every frame.

Per frame: check the frame (:mod:`.inputs`); pick the valid representative (Listing 5.1); build
its regions (:mod:`.segmentation`); generate candidate targets (Listing 5.2 Delaunay, or our
segment targets, :mod:`.actions`); select (Listing 5.4 greedy, or the exact search,
:mod:`.selection`); assign robots to targets (:mod:`.assignment`). :mod:`.steps` strings the
last three together each way; :mod:`.settings` holds the settings and the state.

The thesis's method is ``ControllerSettings.thesis()``: greedy selection on Delaunay targets,
nothing kept between frames. Ours (the default) is exact selection on segment targets with
hysteresis: a plan (how many robots in which segment) is kept while it meets as many variables
as the best one and comes within ``keep_band`` robots of its closeness; a robot keeps its
previous target while it stays deep enough inside the segment it was chosen for; ties are
broken by movement; while last frame's targets still meet everything, deep enough in their
segments, the search is skipped (at least one every ``research`` frames). Optionally the regions
are built round the ball ``predict`` seconds ahead.

Bad frames never raise (see :mod:`.inputs`): a robot without a usable position holds; without
any ball position ever seen the whole team holds (``Decision.fallback``). Bad configuration
(unknown selection or target method) raises :class:`~matchlab.errors.AnalysisError` when the
settings are made.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from matchlab.control.actions import classify
from matchlab.control.inputs import Observation, observe, track
from matchlab.control.segmentation import PitchModel, pitch_model, unpack
from matchlab.control.settings import AIMS, SELECTIONS, TARGETS, ControllerSettings, ControlState
from matchlab.control.steps import aim, delaunay_step, segments_step, still_good
from matchlab.control.strategy import PlayRepresentative, Strategy
from matchlab.model.pitch import Pitch

__all__ = ["AIMS", "SELECTIONS", "TARGETS", "Controller", "ControllerSettings", "ControlState", "Decision", "aim",
           "decide"]

@dataclass(frozen=True, eq=False)
class Decision:
    """One frame's decision.

    ``targets`` (N, 2) m, one per robot slot (NaN for a robot without a position); ``placed``
    (N,) the robots the plan placed (the others hold); ``counts`` (R,) the variable values the
    targets give and ``met`` (R,) bool which requirements they meet; ``candidates`` (A, 2) the
    targets generated; ``model`` the regions (for overlays); ``fallback`` why the team holds,
    if it does; ``complete`` False when the exact search stopped at ``max_states``; ``kept``
    when last frame's targets stood without a search.
    """

    play: str | None
    representative: PlayRepresentative | None
    targets: np.ndarray
    placed: np.ndarray
    counts: np.ndarray
    met: np.ndarray
    candidates: np.ndarray
    vertices: np.ndarray
    model: PitchModel | None
    ball: np.ndarray | None
    method: str
    fallback: str | None = None
    problems: tuple[str, ...] = ()
    complete: bool = True
    kept: bool = False  # last frame's targets stood: no search ran (no candidates)
    pinned: np.ndarray | None = None  # (N,) bool: robots ball play placed (held here), None: none

    @property
    def labels(self) -> tuple[str, ...]:
        return () if self.representative is None else self.representative.labels

    @property
    def reproduced(self) -> bool:
        """Every requirement met."""
        return bool(self.met.size) and bool(self.met.all())

    def to_dict(self) -> dict:
        """The JSON line of ``matchlab control targets``."""
        return {
            "representative": self.play,
            "targets": [None if not np.isfinite(p).all() else [round(float(p[0]), 4), round(float(p[1]), 4)]
                        for p in self.targets],
            "met": {k: bool(m) for k, m in zip(self.labels, self.met)},
            "counts": {k: int(c) for k, c in zip(self.labels, self.counts)},
            "fallback": self.fallback,
            "problems": list(self.problems),
        }


def decide(strategy: Strategy, pitch: Pitch, ball, home, away, *, t: float | None = None,
           settings: ControllerSettings = ControllerSettings(),
           state: ControlState | None = None, pinned=None, pinned_at=None) -> tuple[Decision, ControlState]:
    """One frame (see the module docstring). ``ball`` (2,), ``home`` (N, 2) our robots in slot
    order, ``away`` (m, 2) the opponents, metres; ``t`` s (default: frames ``frame_period`` apart).
    ``pinned`` (N,) bool: robots another stage (ball play, :mod:`.ballplay`) places; they hold
    here, count where they stand, and the others rebuild what is left of the representative
    (:func:`remainder`). ``pinned_at`` (N, 2): where the pinned robots are going (NaN: holding);
    an "at most" requirement counts each of them where it stands or where it goes, whichever
    counts more (:func:`pinned_counts`). None or none pinned: the controller as without that stage."""
    state = state or ControlState()
    obs = observe(ball, home, away, pitch, n_home=strategy.team_size)
    pins = None
    if pinned is not None:
        pins = np.asarray(pinned, dtype=bool).reshape(-1)[: len(obs.usable)] & obs.usable
        if pins.any():
            obs = replace(obs, usable=obs.usable & ~pins)
        else:
            pins = None
    now = float(t) if t is not None else state.frame * settings.frame_period
    ball_track = track(state.ball, obs.ball, now)
    seen = obs.ball if obs.ball is not None else (None if ball_track is None else np.asarray(ball_track.position))
    used = seen
    if settings.predict > 0 and ball_track is not None:
        used = np.clip(ball_track.predict(settings.predict), [-pitch.half_length, -pitch.half_width],
                       [pitch.half_length, pitch.half_width])
    hold = obs.home.copy()
    if used is None or not obs.usable.any():
        why = "no ball position seen yet" if used is None else (
            "every robot plays the ball" if pins is not None else "no robot with a usable position")
        d = _hold(hold, obs, settings, why)
        return d, replace(state, frame=state.frame + 1, ball=ball_track, targets=hold, plan=())
    rep = strategy.select(float(used[0]), settings.team)
    robots = obs.home[obs.usable]
    model = pitch_model(rep, pitch, settings.team, used, robots, obs.opponents)
    fixed = None
    if pins is not None:  # the pinned robots count where they stand; the rest is to rebuild
        fixed = pinned_counts(model, rep, obs.home[pins], None if pinned_at is None else
                              np.asarray(pinned_at, dtype=np.float64).reshape(-1, 2)[: len(pins)][pins])
        model = replace(model, representative=remainder(rep, fixed, len(robots)))
    prev = state if (settings.hysteresis and state.play == rep.play) else None
    kept = still_good(model, robots, obs, settings, prev) if settings.targets == "segments" else None
    searched, best = state.searched, state.best
    if kept is not None:
        points, keys, kept_clear, kept_counts = kept
        candidates, vertices, complete = np.zeros((0, 2)), np.zeros((0, 2)), True
    elif settings.targets == "delaunay":
        points, keys, candidates, vertices, complete, best = delaunay_step(model, robots, obs, settings, prev)
    else:
        ahead = _ahead(strategy, pitch, settings, ball_track, used, robots, obs)
        points, keys, candidates, vertices, complete, best = segments_step(model, robots, obs, settings, prev, ahead)
        searched = state.frame
    targets = hold.copy()
    placed = np.zeros(len(hold), dtype=bool)
    slots = np.flatnonzero(obs.usable)[: len(points)]
    targets[slots] = points
    placed[slots] = True
    if kept is not None:  # still_good classified these very targets
        point_keys, clear, counts = keys, kept_clear, kept_counts
    else:
        point_keys, _, clear = classify(model, points, settings.segments.scaled(pitch.length))
        counts = unpack(point_keys, model.n_regions).sum(axis=0).astype(np.int64)
    if fixed is not None:
        counts = counts + fixed
        model = replace(model, representative=rep)
    met = rep.met(counts, len(points) + (0 if pins is None else int(pins.sum())))
    decision = Decision(rep.play, rep, targets, placed, counts, met, candidates, vertices, model, used,
                        settings.method, None, obs.problems, complete, kept is not None, pins)
    depth = np.full(len(hold), np.nan)
    if kept is not None and state.depth is not None:
        depth = state.depth  # a kept target keeps the depth it was chosen with
    elif settings.hysteresis:
        depth[slots] = clear
    return decision, ControlState(state.frame + 1, rep.play, targets, tuple(sorted(keys)), ball_track, searched, best,
                                  depth)


def pinned_counts(model: PitchModel, rep: PlayRepresentative, stand: np.ndarray,
                  going: np.ndarray | None) -> np.ndarray:
    """(R,) the pinned robots' counts: where they stand (``stand`` (P, 2)), and for an "at most"
    ('<') requirement the larger of that and the count where they go (``going`` (P, 2), NaN rows:
    holding). A carrier still on its way to the ball is not yet "near the ball"; counted where it
    stands, the free robots would fill the ball's "at most k" places it is about to take (x28-x32,
    Table 5.2) and the frame breaks as it arrives."""
    now = model.evaluate(stand)[0].sum(axis=0).astype(np.int64)
    if going is None:
        return now
    then = np.where(np.isfinite(going).all(axis=1)[:, None], going, stand)
    later = model.evaluate(then)[0].sum(axis=0).astype(np.int64)
    at_most = np.array([r.relation == "<" for r in rep.requirements])
    return np.where(at_most, np.maximum(now, later), now)


def remainder(rep: PlayRepresentative, fixed: np.ndarray, n: int) -> PlayRepresentative:
    """What ``n`` free robots must still rebuild of ``rep`` when others already give the counts
    ``fixed`` (R,): each requirement's robots less the fixed count, within 0..n (a '<' bound the
    fixed robots already break asks the free ones for none; a '>' or '=' they cannot reach asks
    for all), and its value likewise (the exact selection's aim)."""
    reqs = []
    for r, c in zip(rep.requirements, np.asarray(fixed).tolist()):
        reqs.append(replace(r, robots=min(max(r.robots - int(c), 0), n), value=min(max(r.value - c, 0.0), float(n))))
    return replace(rep, requirements=tuple(reqs))


def _ahead(strategy: Strategy, pitch: Pitch, settings: ControllerSettings, ball_track, used: np.ndarray,
           robots: np.ndarray, obs: Observation) -> PitchModel | None:
    """The regions of the representative the ball calls for a moment from now, a soft second
    aim for the placement (the thesis's "using prediction to estimate target points in
    advance", §5.4): the ball ``lookahead`` s ahead when that crosses the halfway line; else,
    while the ball is within ``switch_zone`` of the line, the ball just across it (so the
    robots wait where a switch of representative moves them least); else the ball ahead in its
    own half. None when there is nothing to look at (no look-ahead, the ball not moving)."""
    if settings.lookahead <= 0 and settings.switch_zone <= 0:
        return None
    scale = pitch.length / 2.2
    rep = strategy.select(float(used[0]), settings.team)
    later = None
    if settings.lookahead > 0 and ball_track is not None:
        later = np.clip(ball_track.predict(settings.lookahead), [-pitch.half_length, -pitch.half_width],
                        [pitch.half_length, pitch.half_width])
        if float(np.hypot(*(later - used))) < 0.01 * scale:
            later = None
    crosses = later is not None and strategy.select(float(later[0]), settings.team).play != rep.play
    if not crosses and abs(float(used[0])) < settings.switch_zone * scale:
        home_side = -1.0 if settings.team == 0 else 1.0  # the half this team defends
        side = -home_side if rep.play == "IN HOME" else home_side  # the other representative's half
        later = np.array([side * settings.switch_margin * scale, float(used[1])])
    if later is None:
        return None
    return pitch_model(strategy.select(float(later[0]), settings.team), pitch, settings.team, later, robots,
                       obs.opponents)


def _hold(hold: np.ndarray, obs: Observation, settings: ControllerSettings, why: str) -> Decision:
    empty = np.zeros((0, 2))
    return Decision(None, None, hold, np.zeros(len(hold), dtype=bool), np.zeros(0, dtype=np.int64),
                    np.zeros(0, dtype=bool), empty, empty, None, obs.ball, settings.method, why, obs.problems)


class Controller:
    """A strategy, a pitch and settings, with the state one frame leaves for the next: call it
    once per camera frame. It holds nothing else; ``reset()`` forgets the past frames."""

    def __init__(self, strategy: Strategy, pitch: Pitch, settings: ControllerSettings = ControllerSettings()):
        self.strategy = strategy
        self.pitch = pitch
        self.settings = settings
        self.state = ControlState()

    def __call__(self, ball, home, away, t: float | None = None, pinned=None, pinned_at=None) -> Decision:
        decision, self.state = decide(self.strategy, self.pitch, ball, home, away, t=t, settings=self.settings,
                                      state=self.state, pinned=pinned, pinned_at=pinned_at)
        return decision

    def reset(self) -> None:
        self.state = ControlState()
