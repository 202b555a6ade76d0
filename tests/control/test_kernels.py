"""The C kernels of the selection (``matchlab/control/_selection.c``) return what their numpy
oracles (``oracles.py``) return, state for state, on random cases -- capped levels included;
the point classification (``_segments.c``) returns the same bits. Their facades refuse a bad
argument by name."""

from __future__ import annotations

import numpy as np
import pytest
import oracles
from control_frames import random_frames

from matchlab.concepts.catalogue.shapes import ConvexPolygon, Disc
from matchlab.control import builtin, placement, segmentation, selection, selection_kernel
from matchlab.native import KernelArgumentError
from matchlab.control.actions import SegmentSettings, classify, classify_numpy, probe_points, segment_actions
from matchlab.control.segmentation import PitchModel, pitch_model
from matchlab.model.pitch import MIROSOT_PITCH



def _case(rng):
    S, R, n = int(rng.integers(1, 25)), int(rng.integers(1, 9)), int(rng.integers(1, 6))
    sig = (rng.random((S, R)) < rng.random()).astype(np.int16)
    lo = rng.integers(0, n + 1, R).astype(np.int16)
    hi = np.maximum(lo, rng.integers(0, n + 1, R)).astype(np.int16)
    return sig, n, lo, hi, rng.random(R) * n


@pytest.mark.parametrize("seed", range(4))
def test_branch_kernel_equals_numpy(seed):
    rng = np.random.default_rng(seed)
    capped = 0
    for _ in range(400):
        sig, n, lo, hi, values = _case(rng)
        cap = rng.integers(0, n + 1, len(sig)).astype(np.int64)
        best_met = int(rng.choice([len(lo), int(rng.integers(-1, len(lo) + 1))]))
        best_dist = float(rng.choice([np.inf, rng.random() * 2 * n]))
        max_states = int(rng.choice([200_000, int(rng.integers(1, 30))]))
        (c1, p1), done1 = oracles.branch(sig, cap, n, lo, hi, values, best_met, best_dist, max_states)
        (c2, p2), done2 = selection._branch(sig, cap, n, lo, hi, values, best_met, best_dist, max_states)
        assert done1 == done2
        capped += not done1
        assert c1.tolist() == c2.tolist()
        if len(c1):
            assert p1.tolist() == p2.tolist()
    assert capped > 20  # the cap was exercised


@pytest.mark.parametrize("seed", range(3))
def test_greedy_and_improve_kernels_equal_numpy(seed):
    rng = np.random.default_rng(100 + seed)
    moved = 0
    for _ in range(400):
        sig, n, lo, hi, values = _case(rng)
        full = bool(rng.integers(2))
        E = sig.astype(np.int64)
        m = int(rng.integers(0, 7))
        assert selection.greedy(E, lo, hi, m, full).tolist() == oracles.greedy(E, lo, hi, m, full).tolist()
        cap = rng.integers(1, n + 1, len(sig)).astype(np.int64)
        placed = np.sort(rng.integers(0, len(sig), n))
        a = selection.improve(sig, cap, placed, lo, hi, values)
        assert a.tolist() == oracles.improve(sig, cap, placed, lo, hi, values, 20).tolist()
        moved += a.tolist() != placed.tolist()
    assert moved > 50


def test_selection_facade_names_the_argument_it_refuses():
    sig = np.ones((4, 3), dtype=np.int16)
    lo, hi = np.zeros(3, dtype=np.int16), np.ones(3, dtype=np.int16)
    with pytest.raises(KernelArgumentError, match=r"_selection.branch: cap has S = 5 along axis 0, but sig has S = 4"):
        selection_kernel.branch(sig, np.ones(5, dtype=np.int64), 2, lo, hi, np.zeros(3), 3, np.inf, 100)
    with pytest.raises(KernelArgumentError, match=r"_selection.improve: placed must be int64 .*not float64"):
        selection_kernel.improve(sig, np.ones(4, dtype=np.int64), np.array([0.5, 1.0]), lo, hi, np.zeros(3), 5)
    with pytest.raises(KernelArgumentError, match=r"_selection.greedy: effect must have shape \(A, R\), not \(4,\)"):
        selection_kernel.greedy(np.ones(4, dtype=np.int64), lo, hi, 2, False)


def test_segments_facade_names_the_argument_it_refuses():
    from matchlab.control import segments_kernel

    pts, margin, starts = np.zeros((4, 2)), np.zeros(4), np.array([0, 1, 4])
    with pytest.raises(KernelArgumentError, match=r"_segments.reach: need must have 2 along axis 0, not 3"):
        segments_kernel.reach(pts, margin, starts, np.zeros(3), np.zeros((1, 2)))
    with pytest.raises(KernelArgumentError, match=r"_segments.place: margin has P = 5 along axis 0, but points has P = 4"):
        segments_kernel.place(pts, np.zeros(5), starts, 0.1, [0], np.zeros((1, 2)), [0.0], np.zeros((0, 2)))
    with pytest.raises(ValueError, match="segments must index the 2 segments"):
        segments_kernel.place(pts, margin, starts, 0.1, [2], np.zeros((1, 2)), [0.0], np.zeros((0, 2)))
    with pytest.raises(KernelArgumentError, match=r"_segments.probes: radii has C = 1 along axis 0, but centres has C = 2"):
        segments_kernel.probes(np.zeros((2, 2)), np.ones(1), 0.01, np.zeros((8, 2)), np.zeros((16, 2)), np.zeros((0, 2)),
                               np.zeros(0, dtype=np.int64), np.zeros(5), 1.1, 0.9)


def test_placement_kernel_equals_numpy(monkeypatch):
    rng = np.random.default_rng(7)
    seen = 0
    for _ in range(600):
        sig, n, lo, hi, aim = _case(rng)
        cost = rng.random((n, len(sig))) * 2
        cost[rng.random(cost.shape) < 0.1] = np.inf
        max_states = int(rng.choice([50_000, int(rng.integers(1, 8))]))
        soft = None
        if rng.random() < 0.5 and sig.shape[1] > 1:  # the last columns as soft requirements
            k = int(rng.integers(1, sig.shape[1]))
            soft, lo, hi, aim = (lo[-k:], hi[-k:]), lo[:-k], hi[:-k], aim[:-k]
        a = placement.cheapest(sig, cost, lo, hi, aim, 0.3, soft=soft, soft_weight=0.5, max_states=max_states)
        with monkeypatch.context() as m:
            m.setattr(selection_kernel, "cheapest", oracles.cheapest)
            b = placement.cheapest(sig, cost, lo, hi, aim, 0.3, soft=soft, soft_weight=0.5, max_states=max_states)
        assert (a is None) == (b is None)
        if a is not None:
            seen += 1
            assert a.segment.tolist() == b.segment.tolist() and a.cost == b.cost and a.distance == b.distance
            assert a.counts.tolist() == b.counts.tolist()
    assert seen > 100


_segments = pytest.mark.skipif(segmentation._kernel is None,
                               reason="the C kernel matchlab.control._segments is not built")


@_segments
def test_point_classification_kernel_equals_numpy():
    """Keys, region margins and clearances of the segment search's own points (grid, probes)
    and of points right on the boundaries, every built-in representative, bit for bit."""
    f = random_frames(40, seed=11)
    s = SegmentSettings().scaled(f.pitch.length)
    rng = np.random.default_rng(3)
    checked = set()
    for t in range(len(f)):
        for rep in builtin(1 + t % 5).plays:
            model = pitch_model(rep, f.pitch, t % 2, f.ball[t], f.home[t], f.away[t][: 1 + t % 5])
            probes, crossings = probe_points(model, s.probe)
            near = f.ball[t] + rng.normal(0, 0.3, (200, 2))
            xy = np.concatenate([probes, crossings, near, f.home[t]])
            xy = xy[model.on_field(xy)]
            assert model.kernel_shapes is not None
            for got, want in zip(classify(model, xy, s), classify_numpy(model, xy, s)):
                assert got.dtype == want.dtype and got.tobytes() == want.tobytes()
            few = xy[:: max(1, len(xy) // 7)]  # a few points: the robots, their targets
            for got, want in zip(model.evaluate(few), model.evaluate_numpy(few)):
                assert got.dtype == want.dtype and got.tobytes() == want.tobytes()
            checked.add(len(model.shapes))
    assert len(checked) > 3  # representatives of several sizes


@_segments
def test_probe_kernel_equals_numpy():
    """The probe points (circle crossings, rings, polygon lines) of every built-in
    representative on random frames -- balls at the goal line and on the field's edge, no
    opponents or a few -- the same points in the same order, bit for bit."""
    f = random_frames(60, seed=5)
    s = SegmentSettings().scaled(f.pitch.length)
    sizes = set()
    for t in range(len(f)):
        for rep in builtin(1 + t % 5).plays:
            ball = f.ball[t] if t % 7 else np.array([-f.pitch.half_length, 0.05 * (t % 3)])  # on the goal line
            model = pitch_model(rep, f.pitch, t % 2, ball, f.home[t], f.away[t][: t % 6])
            probes, crossings = probe_points(model, s.probe * (1 + t % 3))
            want, want_crossings = oracles.probe_points(model, s.probe * (1 + t % 3))
            want = want[model.on_field(want)]
            assert probes.tobytes() == want.tobytes() and crossings.tobytes() == want_crossings.tobytes()
            sizes.add((len(crossings) > 0, len(probes)))
    assert any(c for c, _ in sizes) and len(sizes) > 20  # crossings found, many different frames


@_segments
def test_grouping_kernel_equals_numpy(monkeypatch):
    """segment_actions with _segments.c's probes and grouping and with neither: every array of
    the segments the same, bit for bit -- extra points on and off the field included."""
    from matchlab.control import actions

    f = random_frames(60, seed=9)
    seen = set()
    for t in range(len(f)):
        for rep in builtin(1 + t % 5).plays:
            model = pitch_model(rep, f.pitch, t % 2, f.ball[t], f.home[t], f.away[t][: t % 6])
            extra = np.concatenate([f.home[t], f.home[t] + 0.01, [[5.0, 5.0]]])  # the last is off the field
            got = segment_actions(model, SegmentSettings(), extra)
            with monkeypatch.context() as m:
                m.setattr(actions, "_kernel", None)
                want = segment_actions(model, SegmentSettings(), extra)
            for name in ("keys", "effect", "best", "depth", "points", "margin", "starts", "extra_segment",
                         "extra_margin", "vertices"):
                a, b = getattr(got, name), getattr(want, name)
                assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), (t, name)
            assert got.extra_segment[-1] == -1 and got.extra_margin[-1] == -np.inf
            seen.add(len(got))
    assert len(seen) > 10  # frames of many different segment counts


@_segments
def test_near_cost_kernel_equals_numpy():
    """The near placement's cost and way for every segment, with and without previous targets
    (some kept deep in their segments, some not, one off the field), bit for bit."""
    from matchlab.control import ControllerSettings, steps

    f = random_frames(60, seed=13)
    s = ControllerSettings()
    ways = set()
    for t in range(len(f)):
        for rep in builtin(1 + t % 5).plays:
            model = pitch_model(rep, f.pitch, t % 2, f.ball[t], f.home[t], f.away[t][: t % 6])
            robots = f.home[t]
            mine = None if t % 3 == 0 else robots + np.random.default_rng(t).normal(0, 0.05 * (t % 4), robots.shape)
            if mine is not None and t % 5 == 0:
                mine[0] = (9.0, 9.0)  # off the field: no segment
            extra = robots if mine is None else np.concatenate([mine, robots])
            segs = segment_actions(model, s.segments, extra)
            need = steps._near_need(segs, model, s)
            got = steps._near_cost(segs, model, robots, None, mine, s)
            want = steps._near_cost_numpy(segs, model, robots, None, mine, s, need, segs.reach(robots, need))
            for a, b in zip(got, want):
                assert a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes(), t
            ways |= set(np.unique(got[1]).tolist())
    assert ways == {1, 2, 3}


@_segments
def test_point_classification_handles_complements_and_the_whole_plane():
    rep = builtin(1).play("IN AWAY")
    shapes = (Disc((0.0, 0.0), 0.5, outside=True), Disc((0.3, 0.1), np.inf), Disc((0.0, 0.0), np.inf, outside=True),
              ConvexPolygon(((-1.0, -0.5), (0.0, 0.5), (-1.0, 0.5))))
    model = PitchModel(MIROSOT_PITCH, 0, rep, np.array([np.nan, np.nan]), np.zeros((0, 2)), shapes)
    xy = np.array([[0.0, 0.0], [0.7, 0.0], [-0.8, 0.4], [0.5, 0.0]])
    s = SegmentSettings()
    keys, margin, clear = classify(model, xy, s)
    assert keys.tolist() == [0b0010, 0b0011, 0b1011, 0b0010]  # 0.5 from the centre: not strictly outside
    # nearest boundaries: the triangle's long side, the circle, the triangle's top, the circle
    assert margin.tolist() == pytest.approx([0.5 / 2**0.5, 0.2, 0.1, 0.0])
    assert clear.tolist() == pytest.approx([0.5 / 2**0.5, 0.2, 0.1, 0.0])  # no ball, no opponents, lines further
    for got, want in zip((keys, margin, clear), classify_numpy(model, xy, s)):
        assert got.tobytes() == want.tobytes()


@_segments
def test_reach_and_place_kernels_equal_numpy():
    """Segments.reach and Segments.place (the "near" placement's distances and targets) in C
    against their numpy twins on the segments of random frames, spacing fallbacks included."""
    f = random_frames(30, seed=21)
    rng = np.random.default_rng(5)
    fallbacks = 0
    for t in range(len(f)):
        rep = builtin(1 + t % 5).plays[t % 2]
        model = pitch_model(rep, f.pitch, 0, f.ball[t], f.home[t], f.away[t])
        segs = segment_actions(model, extra=f.home[t])
        need = rng.uniform(0, 0.12, len(segs))
        xy = np.concatenate([f.home[t], rng.uniform(-1, 1, (3, 2))])
        assert segs.reach(xy, need).tobytes() == oracles.reach(segs, xy, need).tobytes()
        k = int(rng.integers(1, 6))
        chosen = rng.integers(0, len(segs), k)
        chosen[: k // 2] = int(np.argmin(np.diff(segs.starts)))  # robots crowding a small segment
        taken = f.home[t][: int(rng.integers(0, 3))]
        a = segs.place(chosen, xy[:k], need[chosen], taken)
        b = oracles.place(segs, chosen, xy[:k], need[chosen], taken)
        assert a.tobytes() == b.tobytes()
        given = np.concatenate([taken, a])
        d = np.hypot(*(given[:, None, :] - given[None, :, :]).transpose(2, 0, 1))[np.triu_indices(len(given), 1)]
        fallbacks += bool((d < segs.settings.spacing).any())
    assert fallbacks > 3  # the too-small-to-space-out branch ran


@_segments
def test_controller_decides_the_same_without_its_c_kernels(monkeypatch):
    """Whole decisions, frame after frame (the memory between frames included), with every C
    kernel and with none: the same targets to the bit, for ours, the deep placement and the
    thesis's method."""
    from matchlab.control import ControllerSettings, ControlState, decide
    from matchlab.control import actions

    rng = np.random.default_rng(8)
    f = random_frames(1, seed=9)
    ball, home, away = f.ball[0], f.home[0], f.away[0]
    frames = []
    for _ in range(80):  # a drifting frame: the kept targets and plans get used
        ball = np.clip(ball + rng.normal(0, 0.03, 2), -1.0, 1.0)
        home = np.clip(home + rng.normal(0, 0.01, home.shape), -1.0, 0.8)
        away = np.clip(away + rng.normal(0, 0.01, away.shape), -1.0, 0.8)
        frames.append((ball, home, away))

    def run():
        out = []
        for settings in (ControllerSettings(), ControllerSettings(place="deep"), ControllerSettings.thesis()):
            for k in (1, 4):
                state = ControlState()
                for b, h, a in frames:
                    d, state = decide(builtin(k), f.pitch, b, h, a, settings=settings, state=state)
                    out.append(d.targets.tobytes())
        return out

    with_c = run()
    for mod in (segmentation, actions):
        monkeypatch.setattr(mod, "_kernel", None)
    monkeypatch.setattr(actions.Segments, "reach", oracles.reach)
    monkeypatch.setattr(actions.Segments, "place", oracles.place)

    def probes_on_field(model, distance):
        p, c = oracles.probe_points(model, distance)
        return p[model.on_field(p)], c

    monkeypatch.setattr(actions, "probe_points", probes_on_field)
    for name in ("greedy", "branch", "improve", "cheapest"):
        monkeypatch.setattr(selection_kernel, name, getattr(oracles, name))
    assert run() == with_c
