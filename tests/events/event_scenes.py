"""Hand-made RoboCup logs for event tests: a few players, scripted ball and kicks.

A scene is a list of :class:`Step` (one show line each) written as a real ULG6 log and read by
:func:`matchlab.io.read_match`, so the events code sees the same counters and state bits as on
real logs. Cycle numbers start at 1; repeated cycles (``stopped``) model a stopped clock.
Heterogeneous types come from tests/factories.py: type 0 has kickable distance 0.3 + 0.085 +
0.7 = 1.085 m, type 1 1.185 m.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from factories import PLAYER_PARAM, PLAYER_TYPES, SERVER_PARAM

from matchlab.io import read_match

SIDES = ("l", "r")


@dataclass
class Step:
    """One frame. ``players``: {(side, unum): (x, y)}; ``actions``: {(side, unum): "kick" |
    "tackle" | "catch"} performed on the state of the *previous* frame (the counter rises here);
    ``playmode``: the mode announced at this cycle; ``score``: a new (left, right) score."""

    ball: tuple[float, float]
    vel: tuple[float, float] | None = None  # m per cycle; default: to the next step's ball
    players: dict = field(default_factory=dict)
    actions: dict = field(default_factory=dict)
    playmode: str | None = None
    score: tuple[int, int] | None = None
    repeat: int = 1  # extra show lines with the same cycle (stopped clock) = repeat - 1


def _block(side: str, unum: int, x: float, y: float, counts: dict, state: int, ptype: int) -> str:
    c = [counts.get("kick", 0), 0, 0, counts.get("catch", 0), 0, 0, 0, 0, counts.get("tackle", 0), 0, 0, 0]
    return (f"(({side} {unum}) {ptype} {hex(state)} {x} {y} 0 0 0 0 (v h 180) (fp 0 0) "
            f"(s 8000 1 1 130600) (c {' '.join(str(v) for v in c)}))")


_BITS = {"kick": 0x2, "tackle": 0x1000, "catch": 0x10}


def scene_text(steps: list[Step], *, teams=("Alpha", "Beta"), types: dict | None = None) -> str:
    """The rcg text of a scene; ``types`` {(side, unum): type id} (default 0)."""
    types = types or {}
    lines = ["ULG6", SERVER_PARAM.replace("(simulator_step 100)", "(simulator_step 100)(ball_decay 0.94)"),
             PLAYER_PARAM, *PLAYER_TYPES]
    roster = sorted({k for s in steps for k in s.players}, key=lambda k: (SIDES.index(k[0]), k[1]))
    counts: dict = {k: {} for k in roster}
    score = (0, 0)
    lines.append(f"(team 1 {teams[0]} {teams[1]} 0 0)")
    cycle = 1
    last = {k: (0.0, -37.0) for k in roster}
    for n, step in enumerate(steps):
        if step.playmode:
            lines.append(f"(playmode {cycle} {step.playmode})")
        if step.score is not None:
            score = step.score
            lines.append(f"(team {cycle} {teams[0]} {teams[1]} {score[0]} {score[1]})")
        for who, act in step.actions.items():
            counts[who][act] = counts[who].get(act, 0) + 1
        for r in range(step.repeat):
            blocks = []
            for who in roster:
                x, y = step.players.get(who, last[who])
                last[who] = (x, y)
                state = 0x1 | (_BITS[step.actions[who]] if (r == 0 and who in step.actions) else 0)
                blocks.append(_block(who[0], who[1], x, y, counts[who], state, types.get(who, 0)))
            bx, by = step.ball
            vx, vy = step.vel if step.vel is not None else _to_next(steps, n)
            lines.append(f"(show {cycle} ((b) {bx} {by} {vx} {vy}) " + " ".join(blocks) + ")")
        cycle += 1
    lines.append(f"(team {cycle - 1} {teams[0]} {teams[1]} {score[0]} {score[1]})")
    return "\n".join(lines) + "\n"


def _to_next(steps: list[Step], n: int) -> tuple[float, float]:
    """The log's ball velocity is what moves it to the next show line (m per cycle)."""
    if n + 1 >= len(steps):
        return (0.0, 0.0)
    (x0, y0), (x1, y1) = steps[n].ball, steps[n + 1].ball
    return (round(x1 - x0, 4), round(y1 - y0, 4))


def scene(steps: list[Step], **kw):
    """The scene read as a :class:`matchlab.model.Match`."""
    return read_match(scene_text(steps, **kw).encode(), name="scene.rcg")


def line(players: dict, balls: list[tuple[float, float]], actions: dict | None = None, **first) -> list[Step]:
    """Steps with fixed players and the ball at the given positions; ``actions`` {step index:
    {player: action}}; keyword arguments go to the first step (e.g. playmode)."""
    actions = actions or {}
    steps = []
    for i, b in enumerate(balls):
        kw = first if i == 0 else {}
        steps.append(Step(ball=b, players=dict(players) if i == 0 else {}, actions=actions.get(i, {}), **kw))
    return steps
