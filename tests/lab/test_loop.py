"""The loop's state machine and watchdog with an injected clock, on real sockets: the simulator
sends vision over loopback UDP, a receiver catches the command datagrams the loop sends."""

from __future__ import annotations

import numpy as np
import pytest

from lab_helpers import FRAME, Rig
from matchlab.lab import LabError
from matchlab.robots.decision import decision, stop
from matchlab.lab.config import LabConfig
from matchlab.lab.process import emergency_stop

@pytest.fixture()
def rig(receiver):
    r = Rig(receiver)
    yield r
    r.close()


def _all_zero(cmds) -> bool:
    return bool(cmds) and all(c.shape == (5, 2) and not c.any() for c in cmds)


def test_no_vision_for_100_ms_sends_zeros_at_once_and_repeats_them(rig):
    rig.loop.start()
    for _ in range(20):
        rig.frame()
    assert rig.loop.state == "running"
    assert any(c.any() for c in rig.commands())  # the formation drives
    rig.clock.t += 0.099 - FRAME  # 99 ms since the last frame: not yet
    rig.frame(vision=False)
    assert rig.loop.state == "running" and rig.commands() == []
    rig.clock.t += 0.002
    rig.loop.cycle()  # 101 ms
    assert rig.loop.state == "holding" and "no vision for 101 ms" in rig.loop.reason
    assert _all_zero(rig.commands())  # sent at once
    for _ in range(10):
        rig.frame(vision=False)
    assert len(rig.commands()) == 10  # and repeated every frame period
    rig.clock.t += 1.0  # past stop_repeat_s: once a second
    rig.loop.cycle()
    rig.frame(vision=False)
    assert len(rig.commands()) == 1
    rig.frame()  # vision back: the strategy drives again
    assert rig.loop.state == "running"
    kinds = [e["message"] for e in rig.events if e["kind"] == "state"]
    assert kinds[-2:] == ["running -> holding: watchdog: no vision for 101 ms (limit 100 ms)", "holding -> running: vision back"]


def test_estop_stops_within_the_call_and_latches(rig):
    rig.loop.start()
    for _ in range(5):
        rig.frame()
    rig.commands()
    rig.loop.estop()
    assert rig.loop.state == "estopped" and _all_zero(rig.commands())  # no cycle needed
    with pytest.raises(LabError, match="latched"):
        rig.loop.start()
    with pytest.raises(LabError, match="latched"):
        rig.loop.drive(0, 100, 100)
    rig.frame()
    assert rig.loop.state == "estopped" and _all_zero(rig.commands())
    rig.loop.reset()
    assert rig.loop.state == "stopped"
    rig.loop.start()
    rig.frame()
    assert rig.loop.state == "running"
    assert len(rig.sessions) == 1 and len(rig.sessions[0]) == 5  # the first session ended at the e-stop


class Failing:
    name = "failing"

    def __init__(self):
        self.calls = 0

    def reset(self, setup):
        pass

    def decide(self, snap):
        self.calls += 1
        if self.calls == 3:
            raise ZeroDivisionError("boom")
        return decision(snap.own[:, :2] + [0.3, 0.0])  # somewhere to drive to


def test_a_controller_error_stops_the_robots(receiver):
    rig = Rig(receiver, brain=Failing())
    try:
        rig.loop.start()
        for _ in range(3):
            rig.frame()
        assert rig.loop.state == "stopped" and rig.loop.reason == "controller error: ZeroDivisionError: boom"
        cmds = rig.commands()
        assert cmds[-1].shape == (5, 2) and not cmds[-1].any() and any(c.any() for c in cmds)
        assert rig.loop.controller_errors == 1
    finally:
        rig.close()


def test_losing_the_operator_ends_manual_drive(rig):
    rig.frame()
    rig.loop.drive(3, 80, -80)
    rig.frame()
    cmd = rig.commands()[-1]
    assert (cmd[3] != 0).all() and not np.delete(cmd, 3, axis=0).any()  # idle: only that robot moves
    rig.clock.t += 0.45
    rig.frame()
    assert rig.loop.manual is not None
    rig.clock.t += 0.1  # 0.5 s without a message from the page
    rig.frame()
    assert rig.loop.manual is None and _all_zero(rig.commands()[-1:])
    assert "lost the operator" in rig.events[-1]["message"]


def test_manual_drive_without_vision_outside_a_run_and_never_inside_one(rig):
    rig.loop.drive(1, 50, 50)
    rig.clock.t += FRAME
    rig.loop.cycle()
    assert rig.commands()[-1][1].any()  # checking a radio before the cameras are up
    rig.loop.start()  # no vision: holding, zeros
    assert rig.loop.state == "holding" and _all_zero(rig.commands())


def test_closing_sends_the_stop_several_times(rig):
    rig.loop.start()
    for _ in range(3):
        rig.frame()
    rig.commands()
    rig.loop.close("shutting down")
    cmds = rig.commands()
    assert len(cmds) >= 4 and _all_zero(cmds)


def test_the_emergency_stop_from_another_process_reaches_the_radio(receiver):
    emergency_stop(LabConfig(vision="fira://127.0.0.1:0", radio=receiver.url))
    from matchlab.wire import fira

    cmds = [fira.decode_packet(d).commands for d in receiver.packets()]
    assert len(cmds) == 5 and all(len(c) == 5 and not any(x.wheel_left or x.wheel_right for x in c) for c in cmds)


def test_our_side_is_found_from_where_our_robots_stand(rig):
    rig.frame()
    assert rig.loop.side == 1  # blue starts on the right in sim serve (as on FIRASim)
    w = rig.loop.world(rig.loop.view.estimate)
    assert (w.robots[1, :, 0] > 0).all() and (w.robots[0, :, 0] < 0).all()


def test_the_loop_sleeps_no_longer_than_the_watchdogs_next_limit(rig):
    # run_loop's select waits min(5 ms tick, due): the stop leaves as the 100 ms pass, not up to a tick late
    wd = rig.loop.watchdog
    assert wd.due(rig.clock.t) == float("inf")  # no vision yet: nothing to wait for
    rig.loop.start()
    rig.frame()
    last = wd.last_vision
    assert wd.due(last + 0.097) == pytest.approx(0.0032, abs=1e-6)  # 3 ms to the limit, and just past it
    assert wd.vision_lost(last + 0.0997 + wd.due(last + 0.0997)) is not None
    assert wd.due(last + 0.2) == float("inf")  # past it already: the loop holds, the tick paces it


def test_the_score_is_ours_for_the_brain_and_left_right_in_the_record(receiver):
    # Blue (ours) plays on the right in sim serve: vision's (blue, yellow) goals are (ours,
    # theirs) for the brain, and (right, left) for the record, whose team 0 is the left team.
    seen = []

    class Brain:
        name = "scorer"

        def reset(self, setup):
            pass

        def decide(self, snap):
            seen.append((snap.score, snap.side, snap.own.copy()))
            return stop(snap.n)

    rig = Rig(receiver, Brain(), referee=True)
    try:
        rig.server.referee.score = [1, 2]  # left (yellow) 1, right (blue) 2
        rig.loop.start()
        for _ in range(12):
            rig.frame()
        rig.loop.stop("done")
        assert seen and all(score == (2, 1) and side == 1 for score, side, _ in seen)
        # our own frame: we attack +x, so our robots (on the right in the field) stand at -x
        assert (seen[-1][2][:, 0] < 0).all()
        match, _ = rig.sessions[-1].match(name="lab session")
        assert match.meta.final_score == (1, 2)
        assert "blue" in match.meta.teams[1].name and match.meta.teams[0].name == "yellow"
    finally:
        rig.close()
