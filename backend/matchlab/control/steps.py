"""The two ways from a frame's regions to targets (Fig. 5.1's action generation, selection and
assignment): the thesis's (Listing 5.2 Delaunay targets, then Listing 5.4's greedy or the exact
search) and ours (segment targets, the exact search, hysteresis). Each step returns (targets
(k, 2) in the order of the usable robots, their segment keys (k,), candidates (A, 2), point
features (K, 2), whether the search was complete, the best plan's closeness).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
from scipy.optimize import linear_sum_assignment

from matchlab.control.actions import Actions, Segments, classify, delaunay_actions, segment_actions
from matchlab.control.assignment import assign, assign_grouped, distances, movement
from matchlab.control.inputs import Observation
from matchlab.control.placement import cheapest
from matchlab.control.segmentation import PitchModel, unpack
from matchlab.control.selection import Plan, exact, greedy
from matchlab.control.settings import ControllerSettings, ControlState
from matchlab.control.strategy import PlayRepresentative

try:  # pragma: no cover - which branch runs depends on the build
    from matchlab.control import _segments
except ImportError:  # pragma: no cover
    _segments = None


def aim(rep: PlayRepresentative, n: int, how: str) -> np.ndarray:
    """(R,) the counts the exact selection comes as close to as it can among placements meeting
    as many requirements: the representative's own values ("values", §5.3: "recreate values
    close to those stated in the representative"), or one robot inside each bound that can be
    crossed ("slack": at most hi - 1 for '<', at least lo + 1 for '>'), so that one robot out of
    place -- late, pushed, or a region moving past it -- does not break the requirement."""
    return rep.values if how == "values" else rep.slack(n)


def delaunay_step(model: PitchModel, robots: np.ndarray, obs: Observation, s: ControllerSettings, prev):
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


def segments_step(model: PitchModel, robots: np.ndarray, obs: Observation, s: ControllerSettings, prev,
                  ahead: PitchModel | None = None):
    """Ours. ``ahead``: the regions of the representative the ball will call for ``lookahead``
    s later; with the "near" placement and the exact selection they are a soft second aim (a
    placement still right then is preferred, :func:`~matchlab.control.placement.cheapest`)."""
    n = len(robots)
    mine = None  # each robot's previous target (n, 2), NaN where it had none
    if prev is not None and prev.targets is not None and len(prev.targets) == len(obs.usable):
        mine = prev.targets[obs.usable]
    near = s.place == "near"
    extra = mine
    if near:  # the robots' own positions join the search: where each stands, and how deep
        extra = robots if mine is None else np.concatenate([mine, robots])
    soft = None
    if ahead is not None and near and s.selection == "exact":
        segs = segment_actions(model.joined(ahead), s.segments, extra=extra)
        soft = ahead.representative.bounds(n)
    else:
        segs = segment_actions(model, s.segments, extra=extra)
    rep = model.representative
    lo, hi = rep.bounds(n)

    def by_greedy():
        acts, seg = segs.as_actions(n)
        return seg[greedy(acts.effect, lo, hi, n, s.greedy_full)]

    complete, best = True, np.inf
    full = _near_cost(segs, model, robots, None, mine, s) if near else None  # every segment's, sliced per plan
    if near and s.selection == "exact":
        # the cheapest placement of the robots themselves that meets everything, if there is one
        cost, how = full
        goal = aim(rep, n, s.aim)
        pl = cheapest(segs.effect, _runs(cost, s.long_run * model.pitch.length / 2.2), lo, hi, goal,
                      s.aim_weight * model.pitch.length / 2.2, soft=soft,
                      soft_weight=s.lookahead_weight * model.pitch.length / 2.2, max_states=s.place_states)
        if pl is not None:
            r = np.arange(n)
            return _place(segs, model, robots, pl.segment, cost[r, pl.segment], how[r, pl.segment], mine, s) + (
                segs.best, segs.vertices, True, pl.distance)
        if soft is not None:  # nothing meets this frame's representative: the look-ahead is dropped
            segs = replace(segs, effect=segs.effect[:, : model.n_regions])
    if s.selection == "greedy":
        per = np.bincount(by_greedy(), minlength=len(segs))
    else:
        goal = aim(rep, n, s.aim)
        plans, complete = exact(segs.effect, np.full(len(segs), n), n, lo, hi, goal, top=s.top,
                                incumbent=by_greedy, max_states=s.max_states)
        kept = _kept_plan(segs, prev, plans, n, lo, hi, goal, s.keep_band) if prev is not None else None
        cost = (lambda used: full[0][:, used]) if near else (lambda used: _segment_cost(segs, model, robots, used, s))
        per = _by_movement(plans, cost, kept).per_segment
        best = plans[0].distance if plans else np.inf
    if near:
        return _near_targets(segs, model, robots, per, mine, s, full) + (segs.best, segs.vertices, complete, best)
    return _segment_targets(segs, model, robots, per, mine, s) + (segs.best, segs.vertices, complete, best)


def still_good(model: PitchModel, robots: np.ndarray, obs: Observation, s: ControllerSettings, prev):
    """(targets, keys, clearances, counts) when last frame's targets can stand without a
    search: hysteresis on, the same play, a full search less than ``research`` frames ago,
    every robot keeping a target that still lies ``keep_margin`` inside its segment, and
    together they still meet every requirement within ``keep_band`` of the best closeness
    found. Else None (search). Runs every frame, on a handful of targets: the tests are on
    floats, not arrays (the same comparisons)."""
    if prev is None or prev.targets is None or s.selection != "exact" or len(prev.targets) != len(obs.usable):
        return None
    if prev.frame - prev.searched >= s.research:
        return None
    mine = prev.targets[obs.usable]
    if len(mine) != len(robots) or not np.isfinite(mine).all():
        return None
    s_seg = s.segments.scaled(model.pitch.length)
    keys, _, clear = classify(model, mine, s_seg)
    # deep enough: keep_margin, or half as deep as when it was chosen if that was less
    margin = s.keep_margin * (model.pitch.length / 2.2)  # as keep_margin * scale everywhere
    chosen = prev.depth[obs.usable].tolist() if prev.depth is not None else [math.inf] * len(mine)
    for c, d in zip(clear.tolist(), chosen):
        if c < min(margin, 0.5 * (math.inf if math.isnan(d) else d)):
            return None
    n, rep = len(robots), model.representative
    counts = unpack(keys, model.n_regions).sum(axis=0).astype(np.int64)
    lo, hi = rep.bounds(n)
    if not all(a <= c <= b for a, c, b in zip(lo.tolist(), counts.tolist(), hi.tolist())):
        return None
    if float(np.abs(counts - aim(rep, n, s.aim)).sum()) > prev.best + s.keep_band:
        return None
    return mine, keys, clear, counts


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


def _runs(cost: np.ndarray, long_run: float) -> np.ndarray:
    """The placement's price of each run of ``cost`` m: c * exp(c / ``long_run``) (c itself when
    ``long_run`` is 0; a kept target's negative cost, the hysteresis bonus, and a standing robot's
    0 stay as they are). The team rebuilds a representative when its last robot arrives, so a
    placement sending one robot across the pitch is worse than one sending several a little way:
    with the plain sum, robots that IN HOME 2 keeps round the ball were sent on one long run back
    when the ball crossed the line and IN AWAY 2 waited for it (the README's Table 5.6 notes).
    c + c^2 / L was not steep enough (IN AWAY 2 90.8, IN HOME 4 37.5); the exponent is capped at
    20 (3 m at 0.15 m, beyond the Mirosot pitch's 2.84 m diagonal) so that exp cannot overflow."""
    if long_run <= 0:
        return cost
    with np.errstate(over="ignore", invalid="ignore"):
        priced = cost * np.exp(np.minimum(np.maximum(cost, 0), 20 * long_run) / long_run)
    return np.where(np.isfinite(cost) & (cost > 0), priced, cost)


def _near_need(segs: Segments, model: PitchModel, s: ControllerSettings) -> np.ndarray:
    """(S,) m how deep a new target must lie in each segment: ``place_depth``, or half as deep
    as the segment's deepest point when that is less."""
    return np.minimum(s.place_depth * model.pitch.length / 2.2, 0.5 * segs.depth)


def _near_cost(segs: Segments, model: PitchModel, robots: np.ndarray, used: np.ndarray | None,
               mine: np.ndarray | None, s: ControllerSettings):
    """(n, k) m each robot travels if sent to each of the segments ``used`` (all when None)
    under the "near" placement, and (n, k) how it would be placed there: 1 its kept previous
    target (cost its distance less ``keep_bonus``), 2 where it stands (cost 0), 3 the nearest
    point of the segment ``place_depth`` deep (cost its distance)."""
    n = len(robots)
    scale = model.pitch.length / 2.2
    need = _near_need(segs, model, s)
    cost = segs.reach(robots, need)
    if used is None and _segments is not None:  # every segment, in one pass of _segments.c (the same bits)
        got = _segments.near(cost, n, len(segs), need, np.ascontiguousarray(segs.depth, dtype=np.float64),
                             np.ascontiguousarray(segs.extra_segment, dtype=np.int64),
                             np.ascontiguousarray(segs.extra_margin, dtype=np.float64), len(segs.extra_segment),
                             np.ascontiguousarray(robots, dtype=np.float64),
                             b"" if mine is None else np.ascontiguousarray(mine, dtype=np.float64), mine is not None,
                             float(s.keep_margin * scale), float(s.keep_bonus * scale))
        return (np.frombuffer(got[0], dtype=np.float64).reshape(n, len(segs)),
                np.frombuffer(got[1], dtype=np.int8).reshape(n, len(segs)))
    return _near_cost_numpy(segs, model, robots, used, mine, s, need, cost)


def _near_cost_numpy(segs: Segments, model: PitchModel, robots: np.ndarray, used: np.ndarray | None,
                     mine: np.ndarray | None, s: ControllerSettings, need: np.ndarray, cost: np.ndarray):
    """:func:`_near_cost` in numpy (the reference of ``_segments.c``'s ``near``)."""
    n = len(robots)
    scale = model.pitch.length / 2.2
    used = np.arange(len(segs)) if used is None else np.asarray(used, dtype=np.int64)
    cost = cost[:, used]
    how = np.full(cost.shape, 3, dtype=np.int8)
    col = np.full(len(segs) + 1, -1, dtype=np.int64)  # segment -> column (index -1: not found)
    col[used] = np.arange(len(used))
    k = 0 if mine is None else n
    here, depth = segs.extra_segment[k:], segs.extra_margin[k:]
    j = col[here]
    stand = (j >= 0) & (depth >= need[np.maximum(here, 0)])
    cost[stand, j[stand]], how[stand, j[stand]] = 0.0, 2
    if mine is not None:
        seg = segs.extra_segment[:n]
        floor = np.minimum(s.keep_margin * scale, 0.5 * segs.depth[np.maximum(seg, 0)])
        j = col[seg]
        keep = (seg >= 0) & (segs.extra_margin[:n] >= floor) & (j >= 0)
        d = np.sqrt(((robots - mine) ** 2).sum(axis=1)) - s.keep_bonus * scale
        cost[keep, j[keep]], how[keep, j[keep]] = d[keep], 1
    return cost, how


def _near_targets(segs: Segments, model: PitchModel, robots: np.ndarray, per: np.ndarray, mine: np.ndarray | None,
                  s: ControllerSettings, full=None):
    """Targets for a plan (robots per segment) that move the robots least: robots matched to
    the plan's segments by the cost of :func:`_near_cost` (``full``: already computed for every
    segment), then placed by :func:`_place`."""
    used = np.flatnonzero(per)
    if full is None:
        cost, how = _near_cost(segs, model, robots, used, mine, s)
    else:
        cost, how = full[0][:, used], full[1][:, used]
    slots = np.repeat(np.arange(len(used)), per[used])
    rows, cols = linear_sum_assignment(cost[:, slots])
    col_of = np.empty(len(robots), dtype=np.int64)
    col_of[rows] = slots[cols]
    return _place(segs, model, robots, used[col_of], cost[np.arange(len(robots)), col_of],
                  how[np.arange(len(robots)), col_of], mine, s)


def _place(segs: Segments, model: PitchModel, robots: np.ndarray, segment: np.ndarray, cost: np.ndarray,
           how: np.ndarray, mine: np.ndarray | None, s: ControllerSettings):
    """(n, 2) targets and (n,) segment keys for robots given their segments (n,), the cost (n,)
    and way (n,) of :func:`_near_cost`: each keeps its previous target, stays where it stands,
    or goes to the nearest point ``place_depth`` deep in its segment at least ``spacing`` from
    the targets already given (the cheapest first)."""
    need = _near_need(segs, model, s)
    out = np.empty((len(robots), 2))
    if (how == 1).any():
        out[how == 1] = mine[how == 1]
    out[how == 2] = robots[how == 2]
    rest = np.flatnonzero(how == 3)
    if len(rest):
        order = rest[np.argsort(cost[rest], kind="stable")]
        out[order] = segs.place(segment[order], robots[order], need[segment[order]], out[how < 3])
    return out, segs.keys[segment]
