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
:mod:`.selection`); assign robots to targets (:mod:`.assignment`).

The thesis's method is ``ControllerSettings.thesis()``: greedy selection on Delaunay targets,
nothing kept between frames. Ours (the default) is exact selection on segment targets with
hysteresis: a plan (how many robots in which segment) is kept while it meets as many variables
as the best one and comes within ``keep_band`` robots of its closeness; a robot keeps its
previous target while it stays deep enough inside the segment it was chosen for; ties are
broken by movement. Optionally the regions are built round the ball ``predict`` seconds ahead.

Bad frames never raise (see :mod:`.inputs`): a robot without a usable position holds; without
any ball position ever seen the whole team holds (``Decision.fallback``). Bad configuration
(unknown selection or target method) raises :class:`~matchlab.errors.AnalysisError` when the
settings are made.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from matchlab.control.actions import (
    Actions, Segments, SegmentSettings, clearance, delaunay_actions, segment_actions,
)
from matchlab.control.assignment import assign, assign_grouped, distances, movement
from matchlab.control.inputs import BallTrack, Observation, observe, track
from matchlab.control.segmentation import PitchModel, pack, pitch_model
from matchlab.control.selection import Plan, exact, greedy
from matchlab.control.strategy import PlayRepresentative, Strategy
from matchlab.errors import AnalysisError
from matchlab.model.pitch import Pitch

SELECTIONS = ("greedy", "exact")
TARGETS = ("delaunay", "segments")
AIMS = ("values", "slack")


def aim(rep: PlayRepresentative, n: int, how: str) -> np.ndarray:
    """(R,) the counts the exact selection comes as close to as it can among placements meeting
    as many requirements: the representative's own values ("values", §5.3: "recreate values
    close to those stated in the representative"), or one robot inside each bound that can be
    crossed ("slack": at most hi - 1 for '<', at least lo + 1 for '>'), so that one robot out of
    place -- late, pushed, or a region moving past it -- does not break the requirement."""
    if how == "values":
        return rep.values
    lo, hi = rep.bounds(n)
    rel = np.array([r.relation for r in rep.requirements])
    out = np.where(rel == "<", np.maximum(hi - 1, lo), np.where(rel == ">", np.minimum(lo + 1, hi), lo))
    return out.astype(np.float64)


@dataclass(frozen=True)
class ControllerSettings:
    """How the controller works (see the module docstring). Lengths are for the 2.2 m Mirosot
    pitch and scale with the pitch length."""

    selection: str = "exact"
    targets: str = "segments"
    hysteresis: bool = True
    predict: float = 0.0  # s of ball prediction; 0: the ball where it is seen
    team: int = 0  # 0 defends the goal at x = -length/2
    segments: SegmentSettings = SegmentSettings()
    keep_band: float = 0.5  # robots of closeness a new plan must gain to replace the kept one
    keep_margin: float = 0.03  # m a kept target must lie inside its segment (half as deep as its deepest point if less)
    keep_bonus: float = 0.15  # m a robot travels further to keep its previous target
    research: int = 10  # frames at most between two full searches while the kept targets meet everything
    aim: str = "slack"  # what the exact selection stays close to: "values" or "slack" (see aim())
    greedy_full: bool = False  # Listing 5.4 with "at its maximum" counted as overvalued (see selection.greedy)
    top: int = 8  # plans compared by movement
    max_states: int = 200_000
    frame_period: float = 1 / 30  # s between frames that carry no time

    def __post_init__(self):
        if self.selection not in SELECTIONS:
            raise AnalysisError(f"unknown selection {self.selection!r} (expected one of {', '.join(SELECTIONS)})")
        if self.aim not in AIMS:
            raise AnalysisError(f"unknown aim {self.aim!r} (expected one of {', '.join(AIMS)})")
        if self.targets not in TARGETS:
            raise AnalysisError(f"unknown target generator {self.targets!r} (expected one of {', '.join(TARGETS)})")
        if self.team not in (0, 1):
            raise AnalysisError(f"team must be 0 or 1, got {self.team!r}")
        if not (self.predict >= 0 and self.frame_period > 0 and self.top >= 1):
            raise AnalysisError("predict must be >= 0, frame_period > 0 and top >= 1")

    @classmethod
    def thesis(cls, **kw) -> "ControllerSettings":
        """The thesis's controller as written: greedy on Delaunay targets, no memory."""
        return cls(selection="greedy", targets="delaunay", hysteresis=False, predict=0.0, **kw)

    @property
    def method(self) -> str:
        return f"{self.selection}+{self.targets}" + ("+hysteresis" if self.hysteresis else "")

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass(frozen=True, eq=False)
class ControlState:
    """What one frame leaves for the next: the frame count, the play, each robot's target
    (N, 2), the plan's segment signatures (one per placed robot), the ball filter, and when the
    segments were last searched and the best closeness found then."""

    frame: int = 0
    play: str | None = None
    targets: np.ndarray | None = None
    plan: tuple[int, ...] = ()
    ball: BallTrack | None = None
    searched: int = -1  # the frame of the last full search
    best: float = np.inf  # the closeness of the best plan that search found
    depth: np.ndarray | None = None  # (N,) m how deep each target lay when it was chosen


@dataclass(frozen=True, eq=False)
class Decision:
    """One frame's decision.

    ``targets`` (N, 2) m, one per robot slot (NaN for a robot without a position); ``placed``
    (N,) the robots the plan placed (the others hold); ``counts`` (R,) the variable values the
    targets give and ``met`` (R,) bool which requirements they meet; ``candidates`` (A, 2) the
    targets generated; ``model`` the regions (for overlays); ``fallback`` why the team holds,
    if it does; ``complete`` False when the exact search stopped at ``max_states``.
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
           state: ControlState | None = None) -> tuple[Decision, ControlState]:
    """One frame (see the module docstring). ``ball`` (2,), ``home`` (N, 2) our robots in slot
    order, ``away`` (m, 2) the opponents, metres; ``t`` s (default: frames ``frame_period`` apart)."""
    state = state or ControlState()
    obs = observe(ball, home, away, pitch, n_home=strategy.team_size)
    now = float(t) if t is not None else state.frame * settings.frame_period
    ball_track = track(state.ball, obs.ball, now)
    seen = obs.ball if obs.ball is not None else (None if ball_track is None else np.asarray(ball_track.position))
    used = seen
    if settings.predict > 0 and ball_track is not None:
        used = np.clip(ball_track.predict(settings.predict), [-pitch.half_length, -pitch.half_width],
                       [pitch.half_length, pitch.half_width])
    hold = obs.home.copy()
    if used is None or not obs.usable.any():
        why = "no ball position seen yet" if used is None else "no robot with a usable position"
        d = _hold(hold, obs, settings, why)
        return d, replace(state, frame=state.frame + 1, ball=ball_track, targets=hold, plan=())
    rep = strategy.select(float(used[0]), settings.team)
    robots = obs.home[obs.usable]
    model = pitch_model(rep, pitch, settings.team, used, robots, obs.opponents)
    prev = state if (settings.hysteresis and state.play == rep.play) else None
    step = _delaunay if settings.targets == "delaunay" else _segments
    kept = _still_good(model, robots, obs, settings, prev) if settings.targets == "segments" else None
    searched, best = state.searched, state.best
    if kept is not None:
        points, keys = kept
        candidates, vertices, complete = points, np.zeros((0, 2)), True
    else:
        points, keys, candidates, vertices, complete, best = step(model, robots, obs, settings, prev)
        searched = state.frame
    targets = hold.copy()
    placed = np.zeros(len(hold), dtype=bool)
    slots = np.flatnonzero(obs.usable)[: len(points)]
    targets[slots] = points
    placed[slots] = True
    sig, rm = model.evaluate(points)
    counts = sig.sum(axis=0).astype(np.int64)
    met = rep.met(counts, len(points))
    decision = Decision(rep.play, rep, targets, placed, counts, met, candidates, vertices, model, used,
                        settings.method, None, obs.problems, complete)
    depth = np.full(len(hold), np.nan)
    if kept is not None and state.depth is not None:
        depth = state.depth  # a kept target keeps the depth it was chosen with
    elif settings.hysteresis:
        depth[slots] = clearance(model, points, rm, settings.segments.scaled(pitch.length))
    return decision, ControlState(state.frame + 1, rep.play, targets, tuple(sorted(keys)), ball_track, searched, best,
                                  depth)


def _hold(hold: np.ndarray, obs: Observation, settings: ControllerSettings, why: str) -> Decision:
    empty = np.zeros((0, 2))
    return Decision(None, None, hold, np.zeros(len(hold), dtype=bool), np.zeros(0, dtype=np.int64),
                    np.zeros(0, dtype=bool), empty, empty, None, obs.ball, settings.method, why, obs.problems)


# Each step returns (targets (k, 2) in the order of the usable robots, their segment keys (k,),
# candidates (A, 2), vertices (K, 2), search complete).


def _delaunay(model: PitchModel, robots: np.ndarray, obs: Observation, s: ControllerSettings, prev):
    acts = delaunay_actions(model)
    lo, hi = model.representative.bounds(len(robots))
    chosen = greedy(acts.effect, lo, hi, len(robots), s.greedy_full)
    complete = True
    if s.selection == "exact" and len(acts):
        keys, first, inverse, cap = np.unique(acts.keys, return_index=True, return_inverse=True, return_counts=True)
        plans, complete = exact(acts.effect[first], cap, len(robots), lo, hi, aim(model.representative, len(robots), s.aim),
                                top=s.top, incumbent=inverse[chosen] if len(chosen) == len(robots) else None,
                                max_states=s.max_states)
        if plans:
            plan = _by_movement(plans, lambda used: _reach_cost(robots, acts.points, inverse, used))
            take = np.flatnonzero(plan.per_segment[inverse] > 0)
            cols = assign_grouped(robots, acts.points[take], inverse[take], plan.per_segment)
            return acts.points[take][cols], acts.keys[take][cols], acts.points, acts.vertices, complete, plan.distance
    return _plain(robots, acts, chosen) + (acts.points, acts.vertices, complete, np.inf)


def _plain(robots: np.ndarray, acts: Actions, chosen: np.ndarray):
    """The thesis's last step: robots matched to the chosen targets by least total movement
    (when the generator offered fewer targets than robots, the robots left over hold)."""
    pts, keys = acts.points[chosen], acts.keys[chosen]
    if len(pts) < len(robots):
        rows, cols = linear_sum_assignment(distances(robots, pts))
        out = robots.copy()
        out_keys = np.full(len(robots), -1, dtype=np.int64)
        out[rows], out_keys[rows] = pts[cols], keys[cols]
        return out, out_keys
    order = assign(robots, pts)
    return pts[order], keys[order]


def _reach_cost(robots: np.ndarray, points: np.ndarray, group: np.ndarray, groups: np.ndarray) -> np.ndarray:
    """(n, k) m from each robot to the nearest point of each of the given groups."""
    d = distances(robots, points)
    return np.stack([d[:, group == g].min(axis=1) for g in groups], axis=1)


def _by_movement(plans: list[Plan], cost, keep: Plan | None = None) -> Plan:
    """The plan to follow: the kept one if given, else the least movement among the plans that
    tie with the best on variables met and closeness. ``cost(segments) -> (n, k)`` gives each
    robot's cost of reaching each of the k segments (asked only when plans tie)."""
    if keep is not None:
        return keep
    best = plans[0]
    tied = [p for p in plans if p.met == best.met and p.distance <= best.distance + 1e-9]
    if len(tied) == 1:
        return tied[0]
    used = np.flatnonzero(np.any([p.per_segment for p in tied], axis=0))
    c = cost(used)
    return min(tied, key=lambda p: movement(c, p.per_segment[used]))


def _segments(model: PitchModel, robots: np.ndarray, obs: Observation, s: ControllerSettings, prev):
    n = len(robots)
    mine = None  # each robot's previous target (n, 2), NaN where it had none
    if prev is not None and prev.targets is not None and len(prev.targets) == len(obs.usable):
        mine = prev.targets[obs.usable]
    segs = segment_actions(model, s.segments, extra=mine)
    rep = model.representative
    lo, hi = rep.bounds(n)

    def by_greedy():
        acts, seg = segs.as_actions(n)
        return seg[greedy(acts.effect, lo, hi, n, s.greedy_full)]

    complete, best = True, np.inf
    if s.selection == "greedy":
        per = np.bincount(by_greedy(), minlength=len(segs))
    else:
        goal = aim(rep, n, s.aim)
        plans, complete = exact(segs.effect, np.full(len(segs), n), n, lo, hi, goal, top=s.top,
                                incumbent=by_greedy, max_states=s.max_states)
        kept = _kept_plan(segs, prev, plans, n, lo, hi, goal, s.keep_band) if prev is not None else None
        per = _by_movement(plans, lambda used: _segment_cost(segs, model, robots, used, s), kept).per_segment
        best = plans[0].distance if plans else np.inf
    return _segment_targets(segs, model, robots, per, mine, s) + (segs.best, segs.vertices, complete, best)


def _still_good(model: PitchModel, robots: np.ndarray, obs: Observation, s: ControllerSettings, prev):
    """(targets, keys) when last frame's targets can stand without a search: hysteresis on, the
    same play, a full search less than ``research`` frames ago, every robot keeping a target that
    still lies ``keep_margin`` inside its segment, and together they still meet every requirement
    within ``keep_band`` of the best closeness found. Else None (search)."""
    if prev is None or prev.targets is None or s.selection != "exact" or len(prev.targets) != len(obs.usable):
        return None
    if prev.frame - prev.searched >= s.research:
        return None
    mine = prev.targets[obs.usable]
    if len(mine) != len(robots) or not np.isfinite(mine).all():
        return None
    sig, rm = model.evaluate(mine)
    scale = model.pitch.length / 2.2
    # deep enough: keep_margin, or half as deep as when it was chosen if that was less
    chosen = prev.depth[obs.usable] if prev.depth is not None else np.full(len(mine), np.inf)
    floor = np.minimum(s.keep_margin * scale, 0.5 * np.nan_to_num(chosen, nan=np.inf))
    if (clearance(model, mine, rm, s.segments.scaled(model.pitch.length)) < floor).any():
        return None
    counts = sig.sum(axis=0)
    n = len(robots)
    if not model.representative.met(counts, n).all():
        return None
    if float(np.abs(counts - aim(model.representative, n, s.aim)).sum()) > prev.best + s.keep_band:
        return None
    return mine, pack(sig)


def _segment_cost(segs: Segments, model: PitchModel, robots: np.ndarray, used: np.ndarray,
                  s: ControllerSettings) -> np.ndarray:
    """(n, k) m each robot travels to reach each of the segments ``used``: none when it already
    stands deep enough inside one."""
    cost = segs.distances(robots, used)
    where, depth = segs.locate(robots, model)
    inside = (where >= 0) & (depth >= s.keep_margin * model.pitch.length / 2.2)
    col = {int(g): j for j, g in enumerate(used)}
    for r in np.flatnonzero(inside):
        if int(where[r]) in col:
            cost[r, col[int(where[r])]] = 0.0
    return cost


def _kept_plan(segs: Segments, prev: ControlState, plans: list[Plan], n: int, lo, hi, values,
               band: float) -> Plan | None:
    """The previous frame's plan, if all its segments still exist and it is still as good."""
    if len(prev.plan) != n or not plans:
        return None
    where = {int(k): i for i, k in enumerate(segs.keys)}
    idx = [where.get(int(k)) for k in prev.plan]
    if any(i is None for i in idx):
        return None
    per = np.bincount(np.asarray(idx), minlength=len(segs))
    counts = segs.effect[np.asarray(idx)].sum(axis=0)
    met = int(((counts >= lo) & (counts <= hi)).sum())
    dist = float(np.abs(counts - values).sum())
    best = plans[0]
    if met < best.met or dist > best.distance + band:
        return None
    return Plan(per, counts.astype(np.int64), met, dist)


def _segment_targets(segs: Segments, model: PitchModel, robots: np.ndarray, per: np.ndarray,
                     mine: np.ndarray | None, s: ControllerSettings):
    """Targets for a plan: in each segment its share of robots, previous targets still deep
    inside it first (hysteresis), then spread deep points; robots matched by least movement,
    a robot keeping its own previous target when no other match saves ``keep_bonus``."""
    scale = model.pitch.length / 2.2
    keep = None
    if mine is not None:
        # deep enough: keep_margin, or half as deep as the segment's deepest point if it is small
        seg = segs.extra_segment
        floor = np.minimum(s.keep_margin * scale, 0.5 * segs.depth[np.maximum(seg, 0)])
        keep = (seg >= 0) & (segs.extra_margin >= floor)
    cols, group = [], []
    for g in np.flatnonzero(per):
        seeds = mine[keep & (segs.extra_segment == g)] if keep is not None else None
        pts = segs.targets(int(g), int(per[g]), seeds)
        cols.append(pts)
        group.append(np.full(len(pts), g))
    cols = np.concatenate(cols)
    group = np.concatenate(group)
    bonus = None
    if keep is not None and keep.any():
        own = np.zeros((len(robots), len(cols)), dtype=bool)
        for r in np.flatnonzero(keep):
            own[r] = (cols[:, 0] == mine[r, 0]) & (cols[:, 1] == mine[r, 1])
        bonus = np.where(own, s.keep_bonus * scale, 0.0)
    idx = assign_grouped(robots, cols, group, per, bonus)
    return cols[idx], segs.keys[group[idx]]


class Controller:
    """A strategy, a pitch and settings, with the state one frame leaves for the next: call it
    once per camera frame. It holds nothing else; ``reset()`` forgets the past frames."""

    def __init__(self, strategy: Strategy, pitch: Pitch, settings: ControllerSettings = ControllerSettings()):
        self.strategy = strategy
        self.pitch = pitch
        self.settings = settings
        self.state = ControlState()

    def __call__(self, ball, home, away, t: float | None = None) -> Decision:
        decision, self.state = decide(self.strategy, self.pitch, ball, home, away, t=t, settings=self.settings,
                                      state=self.state)
        return decision

    def reset(self) -> None:
        self.state = ControlState()
