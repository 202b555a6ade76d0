"""The lab's loop: one owner of vision, strategy and radio, one state machine, once per camera frame.

States (every transition is an event, logged and shown on the Lab page)::

    idle --start--> running --stop--> stopped --start--> running ...
                    running <--vision back-- holding <--watchdog-- running
    any --estop--> estopped --reset--> stopped

- **idle**: listening and tracking; nothing sent (the robots have not been driven yet).
- **running**: every new camera frame goes through the brain and out as wheel commands.
- **holding**: the watchdog saw no vision for ``vision_timeout``: zeros go out at once and are
  repeated; the strategy resumes by itself on the next fresh frame (a camera glitch must not end a
  match, but a robot must never drive blind).
- **stopped** (by the operator, a controller error, or on closing) and **estopped** (latched until
  ``reset``): zeros at once, then every frame period for ``stop_repeat_s``, then once a second
  while the lab stays open (FIRASim and grSim keep a robot's last command: a stop is sent, not
  implied by silence; a lost datagram is repaired by the next).

Manual drive (for setting robots up): one robot follows the operator's wheel commands while the
operator's messages keep coming (the watchdog's operator timeout); with the strategy running it
overrides that robot, otherwise the others get zeros. With no vision, manual drive still works
outside a run (checking a radio before the cameras are up), never inside one.

Per camera frame, one value hands over to the next (STYLE.md's "each stage takes the previous
stage's immutable snapshot")::

    Observation (vision) -> Estimate (tracker) -> Snapshot (own view) -> brain -> Decision
        -> motion stage -> Command -> radio

The loop keeps the last of them in one immutable :class:`LoopView` for the page and the status
(no stage reads it back).

The loop never sleeps: :meth:`cycle` does one step's work with the clock's ``now``; whoever owns
the loop waits for the vision socket (:mod:`.process`, the CLI), and tests call it by hand.
"""

from __future__ import annotations

import logging
import math
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from matchlab.lab import LabError
from matchlab.lab.record import SessionRecorder
from matchlab.lab.timing import Timing
from matchlab.lab.tracking import Estimate, Tracker, TrackerSettings
from matchlab.lab.vision import Observation, VisionGate
from matchlab.lab.watchdog import Watchdog, WatchdogSettings
from matchlab.model.frame import Frame
from matchlab.robots.decision import Decision, decide
from matchlab.robots.league import League, league as league_named
from matchlab.robots.motion.stage import MotionStage
from matchlab.robots.state import WorldState, own_view
from matchlab.robots.team import Brain, TeamSetup

log = logging.getLogger(__name__)

IDLE, RUNNING, HOLDING, STOPPED, ESTOPPED = "idle", "running", "holding", "stopped", "estopped"
STATES = (IDLE, RUNNING, HOLDING, STOPPED, ESTOPPED)
ZEROING = (HOLDING, STOPPED, ESTOPPED)


@dataclass(frozen=True)
class LoopSettings:
    colour: str = "blue"  # our robots' colour on the vision PC
    side: str = "auto"  # left, right, or auto: the half our robots stand in at the first frame
    league: str = "mirosot"
    robots: int | None = None  # a side; the league's by default
    watchdog: WatchdogSettings = WatchdogSettings()
    tracker: TrackerSettings = TrackerSettings()
    stop_repeat_s: float = 0.5
    stop_period_s: float = 1 / 60  # zeros this often for stop_repeat_s, then once a second
    publish_hz: float = 30.0  # live frames to the page

    def checked(self) -> "LoopSettings":
        if self.colour not in ("blue", "yellow"):
            raise LabError(f"colour must be blue or yellow, not {self.colour!r}")
        if self.side not in ("left", "right", "auto"):
            raise LabError(f"side must be left, right or auto, not {self.side!r}")
        if not 0.01 <= self.watchdog.vision_timeout <= 2.0:
            raise LabError("the vision timeout must be 10-2000 ms")
        league_named(self.league, self.robots)
        return self


@dataclass(frozen=True, eq=False)
class LoopView:
    """The last frame's values as the page sees them: the tracker's ``estimate``, the brain's
    ``decision`` (None until the strategy ran) and the ``command`` (n, 2) pulses last sent."""

    estimate: Estimate | None
    decision: Decision | None
    command: np.ndarray


@dataclass
class Manual:
    robot: int
    left: int = 0
    right: int = 0


class LabLoop:
    """Vision, brain and radio of one lab session (see the module docstring)."""

    def __init__(self, settings: LoopSettings, vision, radio, brain: Brain, *, clock,
                 on_event: Callable[[dict], None] | None = None, on_frame: Callable[[Frame], None] | None = None,
                 on_session: Callable[[SessionRecorder], None] | None = None, record: bool = True,
                 record_dir=None, record_meta: dict | None = None):
        self.settings = settings.checked()
        self.league: League = league_named(settings.league, settings.robots)
        self.n = self.league.robots_per_team
        self.vision, self.radio, self.brain, self.clock = vision, radio, brain, clock
        self.on_event, self.on_frame, self.on_session = on_event, on_frame, on_session
        self.record = record
        self.record_dir, self.record_meta = record_dir, record_meta  # where sessions are written (record.py)
        self.colour = 0 if settings.colour == "blue" else 1
        self.side: int | None = None if settings.side == "auto" else (0 if settings.side == "left" else 1)
        self.tracker = Tracker(self.n, replace(settings.tracker))
        self.watchdog = Watchdog(settings.watchdog)
        self.timing = Timing()
        self.motion = MotionStage.for_frame(self.league.robot, settings.tracker.frame_s)
        self.state = IDLE
        self.reason = ""
        self.view = LoopView(None, None, np.zeros((self.n, 2), dtype=np.int64))
        self.manual: Manual | None = None
        self.recorder: SessionRecorder | None = None
        self.events: deque[dict] = deque(maxlen=200)
        self.sent = 0  # command datagrams / frames sent
        self.radio_errors = 0
        self.controller_errors = 0
        self.frames = 0  # camera frames seen
        self._zero_since = -math.inf
        self._zero_last = -math.inf
        self._published = -math.inf
        self._field_checked = False
        self.brain.reset(TeamSetup(n=self.n, pitch=self.league.pitch, robot=self.league.robot,
                                   frame_s=settings.tracker.frame_s))
        if hasattr(vision, "guard"):  # only a plausible frame feeds the watchdog (vision.VisionGate)
            vision.guard(VisionGate(self.league.pitch.length, self.league.pitch.width, self.n, self.colour), self._event)
        self._event("open", f"lab open: {settings.colour} robots, side {settings.side}, {self.n} a side, "
                            f"strategy {brain.name}, radio {getattr(radio, 'name', radio)}")

    # -- events and transitions ---------------------------------------------------------------------
    def _event(self, kind: str, message: str, **extra) -> None:
        ev = {"t": time.time(), "kind": kind, "state": self.state, "message": message, **extra}
        self.events.append(ev)
        log.info("lab %s: %s", kind, message)
        if self.on_event is not None:
            self.on_event(ev)

    def _go(self, state: str, reason: str, now: float) -> None:
        if state == self.state and reason == self.reason:
            return
        old, self.state, self.reason = self.state, state, reason
        self._event("state", f"{old} -> {state}" + (f": {reason}" if reason else ""), old=old)
        if state in ZEROING:
            self._zero_since = now
            self._zero_last = -math.inf
            self._send_zeros(now)  # at once, not at the next frame
        if old in (RUNNING, HOLDING) and state in (STOPPED, ESTOPPED):
            self._end_session()

    # -- commands (from the page, the CLI, the process's pipe) --------------------------------------
    def start(self) -> None:
        now = self.clock.now()
        if self.state == ESTOPPED:
            raise LabError("the e-stop is latched: reset it first")
        if self.state in (RUNNING, HOLDING):
            return
        if self.record:
            self.recorder = SessionRecorder(self.league, self._team_names, started=time.time(),
                                            directory=self.record_dir, extra=self.record_meta)
        self.tracker.reset()  # no stale velocities from before the run
        self.brain.reset(TeamSetup(n=self.n, pitch=self.league.pitch, robot=self.league.robot,
                                   frame_s=self.settings.tracker.frame_s))
        self._go(RUNNING, "started", now)
        if self.watchdog.vision_lost(now):  # nothing to drive on yet: hold until vision comes
            self._go(HOLDING, f"watchdog: {self.watchdog.vision_lost(now)}", now)

    def stop(self, reason: str = "stopped by the operator") -> None:
        if self.state == ESTOPPED:
            return
        self.manual = None
        self._go(STOPPED, reason, self.clock.now())

    def estop(self, reason: str = "e-stop") -> None:
        self.manual = None
        self._go(ESTOPPED, reason, self.clock.now())

    def reset(self) -> None:
        if self.state == ESTOPPED:
            self._go(STOPPED, "e-stop reset", self.clock.now())

    def drive(self, robot: int, left: int, right: int) -> None:
        """Manual drive: robot ``robot`` at these pulses while the operator keeps sending."""
        if self.state == ESTOPPED:
            raise LabError("the e-stop is latched: reset it first")
        if not 0 <= int(robot) < self.n:
            raise LabError(f"robot must be 0-{self.n - 1}, not {robot}")
        cap = self.league.robot.max_pulses
        left, right = (int(max(-cap, min(cap, v))) for v in (left, right))
        if self.manual is None or self.manual.robot != int(robot):
            self._event("manual", f"manual drive of robot {int(robot)}")
        self.manual = Manual(int(robot), left, right)
        self.watchdog.operator(self.clock.now())

    def release(self, reason: str = "released by the operator") -> None:
        if self.manual is not None:
            self._event("manual", f"manual drive of robot {self.manual.robot} ended: {reason}")
            self.manual = None
            self._send_zeros(self.clock.now())

    def close(self, reason: str = "lab closed") -> None:
        """Stop (if driving), send the stop a few more times, release the sockets."""
        now = self.clock.now()
        if self.state not in (STOPPED, ESTOPPED):
            self._go(STOPPED, reason, now)
        for _ in range(3):
            self._send_zeros(now)
        self._event("close", reason)
        for part in (self.vision, self.radio):
            try:
                part.close()
            except Exception:  # closing a broken socket or port: nothing left to tell
                pass

    # -- one step -------------------------------------------------------------------------------------
    def cycle(self) -> None:
        """Read vision, check the watchdog, decide and send (see the module docstring)."""
        now = self.clock.now()
        obs = self.vision.poll()
        est = self._observe(obs, now) if obs is not None else None
        if self.manual is not None and self.watchdog.operator_lost(now):
            self.release(f"watchdog: {self.watchdog.operator_lost(now)}")
        lost = self.watchdog.vision_lost(now)
        if self.state == RUNNING and lost:
            self._go(HOLDING, f"watchdog: {lost}", now)
        elif self.state == HOLDING and obs is not None and not lost:
            self._go(RUNNING, "vision back", now)
        if self.state == RUNNING and est is not None:
            self._drive(obs, est, now)
        elif self.state in (IDLE, STOPPED) and self.manual is not None:
            if now - self._zero_last >= self.settings.stop_period_s * 0.999:  # at the camera's rate
                self._zero_last = now
                self._send(self._manual_only(), now)
        elif self.state in ZEROING:
            self._repeat_zeros(now)
        if obs is not None:
            self._publish(now)

    def _observe(self, obs: Observation, now: float) -> Estimate:
        self.frames += 1
        self.watchdog.vision(now)
        est = self.tracker.update(obs)
        self.view = replace(self.view, estimate=est)
        if self.side is None:
            self._resolve_side(est)
        if not self._field_checked and obs.field is not None:
            self._field_checked = True
            p = self.league.pitch
            if abs(obs.field[0] - p.length) > 0.05 or abs(obs.field[1] - p.width) > 0.05:
                self._event("warning", f"vision's field is {obs.field[0]:.2f} x {obs.field[1]:.2f} m, the "
                                       f"{self.league.name} pitch {p.length:.2f} x {p.width:.2f} m: check --league")
        return est

    def _resolve_side(self, est: Estimate) -> None:
        xs = est.robots[self.colour, :, 0]
        xs = xs[np.isfinite(xs)]
        if len(xs):
            self.side = 0 if float(np.mean(xs)) < 0 else 1
            name = "left" if self.side == 0 else "right"
            self._event("side", f"our robots stand in the {name} half: we defend the {name} goal", side=name)

    def world(self, est: Estimate) -> WorldState:
        """The estimate as the simulator's true-state record: team 0 = left."""
        ours, theirs = est.robots[self.colour], est.robots[1 - self.colour]
        ov, tv = est.vel[self.colour], est.vel[1 - self.colour]
        left_first = self.side != 1
        robots = np.stack([ours, theirs] if left_first else [theirs, ours])
        vel = np.stack([ov, tv] if left_first else [tv, ov])
        return WorldState(t=est.t, step=self.frames, ball=est.ball, ball_vel=est.ball_vel, robots=robots, robot_vel=vel)

    def _drive(self, obs: Observation, est: Estimate, now: float) -> None:
        if self.side is None:  # no robot of ours seen yet: nothing to decide on
            self._send(np.zeros((self.n, 2), dtype=np.int64), now)
            return
        score = (0, 0) if est.goals is None else self._score(est.goals)
        ours_first = [self.colour, 1 - self.colour]
        snap = own_view(self.side, est.robots[ours_first], est.vel[ours_first], est.ball, est.ball_vel, t=est.t,
                        frame=self.frames, mode="play_on", ours=None, score=score, pitch=self.league.pitch)
        t0 = time.perf_counter()
        decision = decide(self.brain, snap)
        command = self.motion(decision, snap)
        self.timing.controller(time.perf_counter() - t0)
        self.view = replace(self.view, decision=decision)
        if decision.error is not None:
            self.controller_errors += 1
            self._go(STOPPED, f"controller error: {decision.error}", now)
            return
        pulses = command.pulses
        # a robot not seen within the vision timeout (an id vision stopped sending) is never driven blind
        seen = est.age[self.colour] <= self.settings.watchdog.vision_timeout
        pulses = np.where(seen[:, None], pulses, 0)
        if self.manual is not None:
            pulses = pulses.copy()
            pulses[self.manual.robot] = (self.manual.left, self.manual.right)
        self._send(pulses, now)
        self.timing.end_to_end(obs.received_ns, time.time_ns())
        if self.recorder is not None:  # after the send: the record is not on the way to the robots
            left_right = score if self.side != 1 else score[::-1]  # the record's team 0 is the left team
            self.recorder.add(self.world(est), left_right, self.field_targets(decision))

    def _score(self, goals: tuple[int, int]) -> tuple[int, int]:
        """(ours, theirs) of vision's (blue, yellow) goals."""
        ours, theirs = (goals[0], goals[1]) if self.colour == 0 else (goals[1], goals[0])
        return (ours, theirs)

    def _manual_only(self) -> np.ndarray:
        p = np.zeros((self.n, 2), dtype=np.int64)
        p[self.manual.robot] = (self.manual.left, self.manual.right)
        return p

    # -- radio ----------------------------------------------------------------------------------------
    def _send(self, pulses: np.ndarray, now: float) -> None:
        self.view = replace(self.view, command=pulses)
        try:
            self.radio.send(pulses)
            self.sent += 1
        except LabError as exc:
            self.radio_errors += 1
            if self.radio_errors in (1, 10, 100) or self.radio_errors % 1000 == 0:
                self._event("radio", f"{exc} ({self.radio_errors} failures)")

    def _send_zeros(self, now: float) -> None:
        self._zero_last = now
        self._send(np.zeros((self.n, 2), dtype=np.int64), now)

    def _repeat_zeros(self, now: float) -> None:
        period = self.settings.stop_period_s if now - self._zero_since <= self.settings.stop_repeat_s else 1.0
        if now - self._zero_last >= period * 0.999:
            self._send_zeros(now)

    # -- what the page and the record see --------------------------------------------------------------
    def _team_names(self) -> tuple[str, str]:
        ours = f"{self.settings.colour} ({self.brain.name})"
        theirs = "yellow" if self.colour == 0 else "blue"
        return (theirs, ours) if self.side == 1 else (ours, theirs)

    def field_targets(self, decision: Decision | None) -> np.ndarray | None:
        """(2, N, 2) targets in the field frame (our side's rows), or None (no decision, or not
        one target in it)."""
        if decision is None or self.side is None or np.isnan(decision.targets[:, :2]).all():
            return None
        t = np.full((2, self.n, 2), np.nan)
        own = decision.targets[: self.n, :2]
        t[self.side, : len(own)] = own if self.side == 0 else -own
        return t

    def frame(self) -> Frame | None:
        view = self.view
        if view.estimate is None:
            return None
        w = self.world(view.estimate)
        from matchlab.lab.overlay import field_overlay

        running = self.state == RUNNING and view.decision is not None
        return Frame(t=w.t, ball=w.ball, players=w.robots[..., :2], cycle=self.frames, playmode=self.state,
                     targets=self.field_targets(view.decision) if running else None,
                     control=field_overlay(view.decision.overlay, self.side) if running else None,
                     body=w.robots[..., 2])

    def _publish(self, now: float) -> None:
        if self.on_frame is None or now - self._published < 1.0 / self.settings.publish_hz:
            return
        frame = self.frame()
        if frame is not None:
            self._published = now
            self.on_frame(frame)

    def _end_session(self) -> None:
        rec, self.recorder = self.recorder, None
        if rec is not None:
            rec.team_names = self._team_names()  # the side may have been found after the start
        if rec is not None and self.on_session is not None:
            self.on_session(rec)

    def status(self) -> dict:
        from matchlab.lab.status import loop_status

        return loop_status(self)
