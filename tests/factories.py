"""Tiny hand-checkable inputs for tests (no shared data needed)."""

from __future__ import annotations

import gzip

SERVER_PARAM = ("(server_param (ball_size 0.085)(goal_width 14.02)(kickable_margin 0.7)(player_size 0.3)"
                "(simulator_step 100)(ball_speed_max 3)(player_speed_max 1.05)(dash_power_rate 0.006)(maxpower 100))")
PLAYER_PARAM = "(player_param (player_types 2)(subs_max 3))"
PLAYER_TYPES = [
    "(player_type (id 0)(player_speed_max 1.05)(player_size 0.3)(kickable_margin 0.7)(dash_power_rate 0.006))",
    "(player_type (id 1)(player_speed_max 1.05)(player_size 0.3)(kickable_margin 0.8)(dash_power_rate 0.005))",
]


def player_block(side: str, unum: int, x: float, y: float, *, version: int = 6, state: str = "0x1",
                 kicks: int = 0, focus: tuple[str, int] | None = None, ptype: int = 0) -> str:
    fp = " (fp 0 0)" if version == 6 else ""
    stamina = "(s 8000 1 1 130600)" if version >= 5 else "(s 8000 1 1)"
    counters = f"{kicks} 0 0 0 0 0 0 0 0 0 0" + (" 0" if version == 6 else "")
    f = f" (f {focus[0]} {focus[1]})" if focus else ""
    return (f"(({side} {unum}) {ptype} {state} {x} {y} 0.1 -0.2 45 0 (v h 180){fp} {stamina}{f} (c {counters}))")


def rcg_text(*, version: int = 6, frames: int = 5, score_at: int | None = 3, stop_repeats: int = 2,
             absent_right: int | None = 2) -> str:
    """A 2 v 2 match; the right team scores at cycle ``score_at`` and the clock then stops.

    Right player ``absent_right`` (if given) never connects (state 0, parked at x = 3*unum, y = -37).
    """
    lines = [f"ULG{version}", SERVER_PARAM, PLAYER_PARAM, *PLAYER_TYPES,
             "(playmode 1 kick_off_l)", "(team 1 Alpha Beta 0 0)"]
    cycle = 1
    for i in range(frames):
        if i == 1:
            lines.append(f"(playmode {cycle} play_on)")
        repeats = 1
        if score_at is not None and cycle == score_at:
            lines.append(f"(playmode {cycle} goal_r)")
            lines.append(f"(team {cycle} Alpha Beta 0 1)")
            repeats = 1 + stop_repeats
        for _ in range(repeats):
            players = [player_block("l", 1, -10.0 + i, 0.0, version=version, kicks=i, focus=("l", 2)),
                       player_block("l", 2, -5.0, 5.0 + i, version=version, ptype=1),
                       player_block("r", 1, 10.0 - i, 0.0, version=version, state="0x9"),
                       player_block("r", 2, 6.0, -37.0, version=version, state="0") if absent_right == 2 else
                       player_block("r", 2, 5.0, -5.0, version=version)]
            lines.append(f"(show {cycle} ((b) {i * 0.5} 0.25 0.5 0) " + " ".join(players) + ")")
        if score_at is not None and cycle == score_at:
            lines.append(f"(playmode {cycle + 1} kick_off_l)")
        cycle += 1
    lines.append(f'(msg {cycle - 1} 1 "(result 202612131823 Alpha_0-vs-Beta_1)")')
    lines.append(f"(team {cycle - 1} Alpha Beta 0 {1 if score_at else 0})")
    return "\n".join(lines) + "\n"


def rcg_bytes(**kw) -> bytes:
    return rcg_text(**kw).encode()


def rcg_gz(**kw) -> bytes:
    return gzip.compress(rcg_bytes(**kw), mtime=0)  # same bytes every call: uploads dedupe by sha256
