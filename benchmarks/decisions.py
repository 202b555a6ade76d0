"""Decisions frame for frame on two recorded closed loops, saved or compared with a saved run.

1. ``control match``: the representative controller (strategy 3, method ours) drives the left
   team against the role-based team for ``--minutes``; kept: the controller's track (targets,
   play, targets met per frame) and the match itself (every robot and the ball per frame: the
   wheel commands' outcome).
2. The lab against ``sim serve``: the lab's loop (real loopback UDP, manual clocks) plays each
   of ``3``, ``formation``, ``role`` and ``stationary`` against the served world for
   ``--frames`` camera frames, its radio pointed at the world's command port; kept: every
   command the loop sent and the targets it recorded, per frame.

    python benchmarks/decisions.py --save /tmp/decisions-before.npz
    python benchmarks/decisions.py --compare /tmp/decisions-before.npz

Prints, per array, its shape and whether it is identical (NaN equal to NaN) to the saved one.
"""

from __future__ import annotations

import argparse
import select
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "lab"))


def control_match(minutes: float) -> dict[str, np.ndarray]:
    from matchlab.control import builtin
    from matchlab.services import control
    from matchlab.sim.match import MatchConfig

    cm = control.play(builtin(3), control.METHODS["ours"], MatchConfig(away="role", minutes=minutes, seed=0))
    m = cm.match
    return {"cm_targets": cm.track.targets, "cm_plays": cm.track.plays.astype(str), "cm_decided": cm.track.decided,
            "cm_players": m.players, "cm_ball": m.ball, "cm_body": m.body, "cm_score": m.score}


class Capture:
    """The loop's radio, keeping what it sends (and sending it on)."""

    def __init__(self, radio):
        self.radio, self.sent = radio, []
        self.name = getattr(radio, "name", "radio")

    def send(self, pulses):
        self.sent.append(np.array(pulses, dtype=np.int64))
        self.radio.send(pulses)

    def close(self):
        self.radio.close()


def lab_loop(spec: str, frames: int, trace_at: int | None = None) -> dict[str, np.ndarray]:
    from matchlab.lab.endpoints import radio_endpoint, vision_endpoint
    from matchlab.lab.loop import LabLoop, LoopSettings
    from matchlab.lab.radio import open_radio
    from matchlab.lab.vision import VisionInput
    from matchlab.robots.clock import ManualClock
    from matchlab.robots.league import MIROSOT
    from matchlab.sim.serve import FiraServer, ServeConfig

    from matchlab.lab.brains import make_brain
    from matchlab.teams.spec import StrategySpec

    vision = VisionInput(vision_endpoint("fira://127.0.0.1:0"))
    server = FiraServer(ServeConfig(vision_address="127.0.0.1", vision_port=vision.socket.address[1], command_port=0,
                                    yellow="role", referee=True), clock=ManualClock())
    host, port = server.command_address
    radio = Capture(open_radio(radio_endpoint(f"fira://{host}:{port}"), yellow=False, spec=MIROSOT.robot))
    clock = ManualClock(100.0)
    loop = LabLoop(LoopSettings(), vision, radio, make_brain(StrategySpec.parse(spec)), clock=clock)
    loop.start()
    targets, sent, states = [], [], []
    try:
        for _ in range(frames):
            clock.t += 1 / 60
            st = server.tick()
            select.select([vision], [], [], 1.0)
            before = len(radio.sent)
            if trace_at is not None and len(sent) == trace_at:
                files = traced(loop.cycle)
                print(f"one camera frame to its wheel command (strategy {spec}, frame {trace_at}): "
                      f"{len(files)} Python files of matchlab")
                for f in files:
                    print(f"  {f}")
            else:
                loop.cycle()
            time.sleep(0.0005)  # the command datagram reaches the world before its next tick
            sent.append(radio.sent[-1] if len(radio.sent) > before else np.full((5, 2), -999, dtype=np.int64))
            f = loop.frame()
            t = None if f is None else f.targets
            targets.append(np.full((2, 5, 2), np.nan) if t is None else np.asarray(t, dtype=float))
            states.append(np.concatenate([st.robots.ravel(), st.ball]))
    finally:
        loop.close()
        server.close()
    key = spec.replace(":", "_")
    return {f"lab_{key}_sent": np.stack(sent), f"lab_{key}_targets": np.stack(targets),
            f"lab_{key}_world": np.stack(states)}


def traced(fn) -> list[str]:
    """The matchlab source files whose code runs during ``fn()``."""
    import matchlab

    root = str(Path(matchlab.__file__).parent)
    seen: set[str] = set()

    def tracer(frame, event, arg):
        name = frame.f_code.co_filename
        if name.startswith(root):
            seen.add(name[len(root) + 1:])
        return None

    sys.setprofile(lambda frame, event, arg: tracer(frame, event, arg) if event == "call" else None)
    try:
        fn()
    finally:
        sys.setprofile(None)
    return sorted(seen)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--minutes", type=float, default=0.5)
    ap.add_argument("--frames", type=int, default=400)
    ap.add_argument("--save", type=Path)
    ap.add_argument("--compare", type=Path)
    ap.add_argument("--files", action="store_true", help="only list the files one lab frame crosses (strategy 3)")
    a = ap.parse_args()
    if a.files:
        lab_loop("3", 60, trace_at=50)
        return
    out = control_match(a.minutes)
    for spec in ("3", "formation", "role", "stationary"):
        out.update(lab_loop(spec, a.frames))
    if a.save:
        np.savez_compressed(a.save, **out)
        print(f"saved {len(out)} arrays to {a.save}")
    if a.compare:
        with np.load(a.compare) as z:
            same = 0
            for k in sorted(set(z.files) | set(out)):
                if k not in z.files or k not in out:
                    print(f"{k:<28} only in {'the saved run' if k in z.files else 'this run'}")
                    continue
                old, new = z[k], out[k]
                eq = old.shape == new.shape and (np.array_equal(old, new, equal_nan=old.dtype.kind == "f"))
                same += eq
                rows = ""
                if not eq and old.shape == new.shape and old.ndim:
                    diff = ~np.all((old == new) | (np.isnan(old) & np.isnan(new)) if old.dtype.kind == "f"
                                   else old == new, axis=tuple(range(1, old.ndim)))
                    rows = f", {int(diff.sum())} of {len(diff)} frames differ, first {int(np.argmax(diff))}"
                print(f"{k:<28} {str(new.shape):<18} {'identical' if eq else 'DIFFERENT' + rows}")
            print(f"{same} of {len(set(z.files) | set(out))} arrays identical")


if __name__ == "__main__":
    main()
