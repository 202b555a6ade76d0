"""Vision in over real loopback UDP: the captured FIRASim and grSim datagrams replayed into the
lab's socket (unicast and multicast), decoded, merged across cameras and filtered."""

from __future__ import annotations

import math
import socket
import time

import numpy as np
import pytest

from matchlab.lab import LabError
from matchlab.lab.endpoints import vision_endpoint
from matchlab.lab.tracking import Tracker
from matchlab.lab.vision import FieldTransform, VisionInput
from matchlab.wire.capture import read_capture

from lab_helpers import free_udp_port


def _replay(records, address, *, pace: float = 0.0):
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    tx.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_IF, socket.inet_aton("127.0.0.1"))
    try:
        for r in records:
            tx.sendto(r.payload, address)
            if pace:
                time.sleep(pace)
    finally:
        tx.close()


def _collect(vin: VisionInput, want: int, timeout: float = 5.0):
    out, deadline = [], time.monotonic() + timeout
    while len(out) < want and time.monotonic() < deadline:
        obs = vin.socket.read_all()
        for data, stamp in obs:
            o = vin.decoder.feed(data, stamp)
            if o is not None:
                out.append(o)
        time.sleep(0.001)
    return out


def test_firasim_capture_over_unicast_is_tracked_as_the_readme_says(vision_dir):
    records = read_capture(vision_dir / "firasim_vision_600.bin")
    vin = VisionInput(vision_endpoint(f"fira://127.0.0.1:{free_udp_port()}"))
    try:
        tracker = Tracker(3)
        ests = []
        for chunk in range(0, 600, 50):  # in bursts the socket buffer holds
            _replay(records[chunk:chunk + 50], vin.socket.address)
            for obs in _collect(vin, 50):
                ests.append(tracker.update(obs))
        assert len(ests) == 600
        assert vin.socket.kernel_stamps  # arrival times from the kernel
        e = ests[150]
        # blue 0 drove at 5 rad/s x 0.02 m = 0.100 m/s (records 91-178): the filter's speed
        assert e.vel[0, 0, 0] == pytest.approx(0.100, abs=0.002) and abs(e.vel[0, 0, 1]) < 1e-3
        assert ests[185].robots[0, 0, 0] == pytest.approx(0.3985, abs=2e-3)
        # and spun at +2.353 rad/s (records 237-295)
        assert ests[270].vel[0, 0, 2] == pytest.approx(2.353, abs=0.02)
        assert ests[0].field == (1.5, 1.3)
        assert e.seen[:, :3].all() and tracker.unknown_ids == 0
    finally:
        vin.close()


def test_grsim_capture_over_multicast_merges_four_cameras(vision_dir):
    records = read_capture(vision_dir / "grsim_vision_1500.bin")[:400]
    port = free_udp_port()
    try:
        vin = VisionInput(vision_endpoint(f"ssl://224.5.23.2:{port}?interface=127.0.0.1"))
    except LabError as exc:
        pytest.skip(f"this host cannot join 224.5.23.2 on lo: {exc}")
    try:
        frames = []
        for chunk in range(0, 400, 40):
            _replay(records[chunk:chunk + 40], ("224.5.23.2", port))
            frames += _collect(vin, 10, timeout=2.0)
        assert len(frames) >= 95  # one per camera frame (4 datagrams), the first may be partial
        full = [f for f in frames if len(f.blue) == 11]
        assert len(full) >= 90 and all(len(f.yellow) == 11 for f in full)
        f = full[0]
        assert f.blue[0][:2] == pytest.approx((-1.499, 1.120), abs=2e-3)  # millimetres became metres
        assert f.ball == (0.0, 0.0) and f.field is None and full[-1].field == (12.0, 9.0)  # geometry from record 72
        assert np.diff([x.t for x in full]).min() == pytest.approx(1 / 60, abs=1e-6)
    finally:
        vin.close()


def test_malformed_datagrams_are_counted_not_fatal():
    vin = VisionInput(vision_endpoint(f"fira://127.0.0.1:{free_udp_port()}"))
    try:
        tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        tx.sendto(b"\xff\xff\xff", vin.socket.address)
        tx.close()
        time.sleep(0.05)
        assert vin.poll() is None and vin.malformed == 1 and "FIRASim" in vin.last_error
    finally:
        vin.close()


def test_field_transform_scales_moves_and_turns():
    tf = FieldTransform(scale=0.001, origin=(0.5, -0.25), flip=True)
    assert tf.point(1500.0, 0.0) == pytest.approx((-1.0, -0.25))
    x, y, th = tf.pose(500.0, -250.0, 0.25)
    assert (x, y) == pytest.approx((0.0, 0.0)) and th == pytest.approx(0.25 - math.pi)


def test_frame_drops_and_vanished_robots():
    from matchlab.lab.vision import Observation

    tr = Tracker(2)
    for k in range(30):  # robot 0 moves at 0.5 m/s, robot 1 stands
        est = tr.update(Observation(t=k / 60, ball=(0.0, 0.0), blue={0: (0.5 * k / 60, 0.0, 0.0), 1: (0.3, 0.3, 0.0)},
                                    yellow={}))
    assert est.vel[0, 0, 0] == pytest.approx(0.5, abs=0.01)
    # five frames lost: the next one is 6 frames later; the speed stays right
    est = tr.update(Observation(t=35 / 60, ball=(0.0, 0.0), blue={0: (0.5 * 35 / 60, 0.0, 0.0)}, yellow={}))
    assert est.vel[0, 0, 0] == pytest.approx(0.5, abs=0.01)
    assert not est.seen[0, 1] and est.tracked()[0, 1]  # robot 1 coasts
    assert est.age[0, 1] == pytest.approx(6 / 60)
    for k in range(36, 36 + 40):  # robot 1 gone for longer than lost_after (0.5 s)
        est = tr.update(Observation(t=k / 60, ball=None, blue={0: (0.5 * k / 60, 0.0, 0.0)}, yellow={}))
    assert not est.tracked()[0, 1] and np.isnan(est.robots[0, 1]).all()
    assert not np.isfinite(est.ball).any()  # the ball too
    # a robot put down elsewhere starts a new track, no wild speed
    est = tr.update(Observation(t=77 / 60, ball=None, blue={0: (-0.8, 0.5, 1.0)}, yellow={}))
    assert est.robots[0, 0, :2] == pytest.approx((-0.8, 0.5)) and est.vel[0, 0, 0] == 0.0


def test_the_kernel_filter_is_the_array_oracle_bit_for_bit():
    # Tracker.update runs the robots' filters in C (_tracking.c); tracking_oracle.update is the
    # same filter on arrays. Random frames with drops, gaps past max_dt, jumps, unseen balls,
    # unknown ids and non-finite sightings.
    import tracking_oracle

    from matchlab.lab.vision import Observation

    rng = np.random.default_rng(7)
    scalar, array = Tracker(5), Tracker(5)
    pos, t = rng.uniform(-0.7, 0.7, (2, 6, 3)), 0.0
    for k in range(1500):
        t += (1 / 60) * (int(rng.integers(1, 4)) if rng.random() < 0.1 else 1) + (0.6 if rng.random() < 0.01 else 0.0)
        pos += rng.normal(0, 0.01, pos.shape)
        pos[..., 2] = (pos[..., 2] + 0.3) % 7 - 3.5  # headings past +-pi too
        if rng.random() < 0.02:
            pos[rng.integers(2), rng.integers(6), :2] += 0.5  # picked up and put down
        teams = [{r: tuple(pos[c, r]) for r in range(6) if rng.random() < 0.85} for c in range(2)]
        if rng.random() < 0.02:
            teams[0][int(rng.integers(5))] = (float("nan"), 0.1, 0.2)  # a sighting vision botched
        obs = Observation(t=t, ball=None if rng.random() < 0.1 else tuple(pos[0, 0, :2]), blue=teams[0], yellow=teams[1])
        a, b = scalar.update(obs), tracking_oracle.update(array, obs)
        for name in ("robots", "vel", "age", "seen", "ball", "ball_vel"):
            x, y = getattr(a, name), getattr(b, name)
            assert x.dtype == y.dtype and np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), (k, name)
        assert (a.t, a.ball_age) == (b.t, b.ball_age)
    assert scalar.unknown_ids == array.unknown_ids > 0


def test_the_tracking_facade_names_the_argument_it_refuses():
    from matchlab.lab import tracking_kernel
    from matchlab.native import KernelArgumentError

    pose, vel, last = np.zeros((2, 3, 3)), np.zeros((2, 3, 3)), np.zeros((2, 3))
    gains = (0.5, 10.0, 0.5, 10.0)
    with pytest.raises(KernelArgumentError, match="_tracking.robots: last_seen has N = 4 along axis 1, but pose has N = 3"):
        tracking_kernel.robots(pose, vel, np.zeros((2, 4)), {}, {}, 0.0, 1 / 60, gains, 0.09, 0.5)
    with pytest.raises(KernelArgumentError, match="_tracking.robots: vel is written in place: .* not a float32 array"):
        tracking_kernel.robots(pose, vel.astype(np.float32), last, {}, {}, 0.0, 1 / 60, gains, 0.09, 0.5)
    with pytest.raises(KernelArgumentError, match="pose is written in place"):
        tracking_kernel.robots(pose[:, ::-1], vel, last, {}, {}, 0.0, 1 / 60, gains, 0.09, 0.5)
    seen, age, unknown = tracking_kernel.robots(pose, vel, last, {0: (0.1, 0.2, 0.3), 7: (0, 0, 0)}, {}, 1.0, 1 / 60,
                                                gains, 0.09, 0.5)
    assert seen[0].tolist() == [True, False, False] and unknown == 1 and last[0, 0] == 1.0


def test_a_malformed_sighting_raises_before_any_track_changes():
    from matchlab.lab.vision import Observation

    tr = Tracker(3)
    tr.update(Observation(t=0.0, ball=(0.0, 0.0), blue={0: (0.1, 0.2, 0.3), 1: (0.4, 0.5, 0.6)}, yellow={}))
    before = (tr.pose.copy(), tr.vel.copy(), tr.last_seen.copy())
    with pytest.raises((TypeError, ValueError)):
        tr.update(Observation(t=1 / 60, ball=None, blue={0: (0.2, 0.2, 0.3), 1: (0.4, 0.5)}, yellow={}))
    for x, y in zip(before, (tr.pose, tr.vel, tr.last_seen)):
        assert np.array_equal(x, y, equal_nan=True)
