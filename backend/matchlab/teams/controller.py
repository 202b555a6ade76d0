"""The representative controller (``control/``, thesis ch. 5) as a brain: the one used by
``control match``, the ``control-match`` job, the lab and the Lab page.

Each camera frame the controller reads the ball, our robots and the opponents in our own frame
(we defend -x, so ``team=0`` whichever goal we really defend), picks the valid play
representative (Listing 5.1) and a target per robot (:func:`matchlab.control.decide`); the
motion stage drives the robots there. The decision keeps the controller's own account
(``detail``: play, requirements met) for a controlled match's track, and describes its overlay
(regions met or not, candidate and chosen targets) only when the page or the viewer asks. A
strategy written for another team size is rewritten for ours (``control.hubs.rescaled``).

With ``ball`` settings the brain plays ball first (:mod:`matchlab.control.ballplay`): a
goalkeeper, a ball carrier and, with the ball in our half, a defender are pinned with their
targets and final speeds (the carrier drives through the ball), and the representative is
rebuilt by the others (``decide(..., pinned=...)``). Without, every robot rebuilds the
representative, as the thesis's controller does.
"""

from __future__ import annotations

from dataclasses import replace

from matchlab.control import ControllerSettings, ControlState, Strategy, decide
from matchlab.control.ballplay import BallPlaySettings, BallPlayState, ball_play, team_targets
from matchlab.control.hubs import rescaled
from matchlab.control.overlay import describe
from matchlab.robots.decision import Decision, checked
from matchlab.robots.state import Snapshot
from matchlab.robots.team import TeamSetup


class ControllerBrain:
    """``strategy`` (Table 5.1's or one made from hubs) played with ``settings``; the
    controller's memory between frames is its :class:`~matchlab.control.ControlState`."""

    def __init__(self, strategy: Strategy, settings: ControllerSettings = ControllerSettings(), *,
                 name: str | None = None, ball: BallPlaySettings | None = None):
        self.strategy = strategy
        self.settings = settings
        self.ball = ball
        self.name = name or strategy.name

    def reset(self, setup: TeamSetup) -> None:
        self.played = self.strategy if self.strategy.team_size == setup.n else rescaled(self.strategy, setup.n)
        self.frame_settings = replace(self.settings, team=0, frame_period=setup.frame_s)  # the snapshot is ours
        self.pitch = setup.pitch
        self.state = ControlState()
        self.ball_state = BallPlayState()

    def decide(self, snap: Snapshot) -> Decision:
        if self.ball is None:
            d, self.state = decide(self.played, self.pitch, snap.ball, snap.own[:, :2], snap.opp[:, :2], t=snap.t,
                                   settings=self.frame_settings, state=self.state)
            name = self.strategy.name
            return checked(d.targets, snap.own, roles=tuple("shape" if p else "hold" for p in d.placed.tolist()),
                           overlay=lambda: describe(d, name), detail=d)
        bp, self.ball_state = ball_play(snap.ball, snap.ball_vel, snap.own, snap.opp, self.pitch, mode=snap.mode,
                                        ours=snap.ours, settings=self.ball, state=self.ball_state)
        d, self.state = decide(self.played, self.pitch, snap.ball, snap.own[:, :2], snap.opp[:, :2], t=snap.t,
                               settings=self.frame_settings, state=self.state, pinned=bp.pinned,
                               pinned_at=bp.targets[:, :2])
        out = team_targets(bp, d.targets, self.pitch, self.ball.keep_out)
        roles = tuple(r or ("shape" if p else "hold") for r, p in zip(bp.roles, d.placed.tolist()))
        name = self.strategy.name
        got = checked(out[:, :3], snap.own, roles=roles, overlay=lambda: _overlay(d, bp, name), detail=d)
        return got if got.error is not None else replace(got, final_speed=out[:, 3].copy())


def _overlay(d, bp, name: str) -> dict | None:
    """The controller's overlay and, beside it, ball play's roles, carrier, keeper and aim."""
    out = describe(d, name)
    if out is not None:
        out["ball_play"] = {"roles": list(bp.roles), "carrier": bp.carrier, "keeper": bp.keeper,
                            "aim": None if bp.aim is None else [round(float(a), 4) for a in bp.aim]}
    return out
