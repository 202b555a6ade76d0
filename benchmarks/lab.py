"""The lab's loop end to end: a vision datagram sent -> the command datagram received, 5 v 5 at 60 Hz.

    python benchmarks/lab.py [--strategy 3] [--seconds 20] [--opponent role|stationary]

The loop runs as the service runs it: in its own process (``LabProcess``), vision and commands
on loopback UDP. This process plays the world (the simulator's 5 v 5 Mirosot world, closed loop:
the lab's commands drive our robots; the simulator's role-based team plays the other side, or
it stands still with ``--opponent stationary``) and sends one FIRASim ``Environment`` every
1/60 s; each command datagram is matched to the newest vision datagram sent before it. Printed:

- end-to-end latency p50 / p99 (goal p99 < 5 ms), on the wire: from just before the vision
  datagram is sent to the kernel's arrival stamp of the command datagram (``SO_TIMESTAMPNS``),
  so that it counts the lab and both loopback hops but not this process's own wake-up (which
  waits for the interpreter lock behind the thread reading the lab's status pipe);
  ``end_to_end_read_by_the_world_ms`` is the same to when this process read the command;
- the lab's own figure: kernel arrival of the vision datagram -> its command sent (the issue's
  definition of the latency, measured inside the loop);
- the anchor, measured in the same run the same way: a child process that sends a datagram back
  the moment it reads one (the floor of two processes and two loopback hops); ``ratio_vs_anchor``;
- the same with the loop's process under SCHED_FIFO (``--realtime`` / ``realtime``), when allowed;
- the watchdog's stop delay: vision stops, time from the last frame to the first all-zero
  command, over 10 stops (the watchdog waits ``vision_timeout`` = 100 ms by definition, so what
  it adds is the overshoot past that, goal: within one frame period), and the same from the
  frame that did not come (1/60 s after the last: when vision was lost; goal <= 100 ms);
- the e-stop's delay: the command written to the loop's pipe -> the first all-zero command;
- the serial frame's capacity at 115200 baud for 5 robots (goal >= 60 frames/s).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import socket
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from matchlab.lab.vision import kernel_stamps, recv_stamped
from matchlab.wire import fira

RATE_HZ = 60.0


def _relay(port_q) -> None:
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port_q.put(s.getsockname()[1])
    while True:
        data, addr = s.recvfrom(65535)
        if data == b"quit":
            return
        s.sendto(data[:22], addr)


def anchor(frames: int, payload: bytes) -> np.ndarray:
    """Round trips through a child that only reads and answers (ms), at the same 60 Hz, stamped
    as the lab's latency is: just before the datagram is sent, and the kernel's arrival stamp of
    the answer."""
    q = mp.get_context("spawn").Queue()
    p = mp.get_context("spawn").Process(target=_relay, args=(q,), daemon=True)
    p.start()
    port = q.get(timeout=20)
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.settimeout(1.0)
    stamped = kernel_stamps(s)
    out = []
    next_t = time.perf_counter()
    for _ in range(frames):
        next_t += 1 / RATE_HZ
        while time.perf_counter() < next_t:
            time.sleep(0.0005)
        t0 = time.time_ns()
        s.sendto(payload, ("127.0.0.1", port))
        _data, t1 = recv_stamped(s, stamped)
        out.append((t1 - t0) / 1e6)
    s.sendto(b"quit", ("127.0.0.1", port))
    p.join(5)
    return np.array(out[30:])


class World:
    """The simulator's world played from here: vision out to the lab, the lab's commands applied."""

    def __init__(self, vision_port: int, opponent: str = "role"):
        from matchlab.robots.clock import ManualClock
        from matchlab.sim.serve import EXTERNAL, FiraServer, ServeConfig

        yellow = EXTERNAL if opponent == "stationary" else opponent  # nobody drives "external" robots
        self.server = FiraServer(ServeConfig(vision_address="127.0.0.1", vision_port=vision_port, command_port=0,
                                             referee=True, yellow=yellow), clock=ManualClock())
        self.cmd = self.server.cmd_sock
        self.stamped = kernel_stamps(self.cmd)
        self.sent: list[int] = []  # time.time_ns() just before each vision datagram is sent
        self.sent_wall: list[float] = []  # time.time() of each vision send, to compare with the lab's events
        self.got: list[tuple[float, bool]] = []  # (perf_counter when read here, all zero)
        self.got_ns: list[int] = []  # kernel arrival of each command datagram (CLOCK_REALTIME ns)
        self.got_read_ns: list[int] = []  # when this process read it (after its own wake-up)

    def _drain(self) -> None:
        while True:
            try:
                data, arrived = recv_stamped(self.cmd, self.stamped)
            except BlockingIOError:
                return
            t, read_ns = time.perf_counter(), time.time_ns()
            cmds = fira.decode_packet(data).commands
            self.got.append((t, not any(c.wheel_left or c.wheel_right for c in cmds)))
            self.got_ns.append(arrived)
            self.got_read_ns.append(read_ns)
            self.server.handle(data)

    def run(self, seconds: float, *, vision: bool = True) -> None:
        import select

        end = time.perf_counter() + seconds
        next_t = time.perf_counter()
        srv = self.server
        while time.perf_counter() < end:
            next_t += 1 / RATE_HZ
            while True:
                left = next_t - time.perf_counter()
                if left <= 0:
                    break
                ready, _, _ = select.select([self.cmd], [], [], left)
                if ready:
                    self._drain()
            if vision:
                data = fira.encode_environment(srv.environment(srv.advance()))
                self.sent_wall.append(time.time())
                self.sent.append(time.time_ns())  # the encoding is the world's time, not the lab's
                srv.vision_sock.sendto(data, (srv.config.vision_address, srv.config.vision_port))
        self._drain()


def latencies(sent: list[int], got: list[int], since_ns: int) -> np.ndarray:
    """(ms) each command datagram's time (ns) after the newest vision datagram sent before it,
    when that was less than a frame before (a command answers one frame)."""
    s = np.asarray(sent, dtype=np.int64)
    out = []
    for t in got:
        if t < since_ns:
            continue
        k = np.searchsorted(s, t) - 1
        if k >= 0 and t - s[k] < 1e9 / RATE_HZ:
            out.append((t - s[k]) / 1e6)
    return np.asarray(out)


def session(strategy: str, seconds: float, *, realtime: bool, safety: bool, opponent: str = "role") -> dict:
    from matchlab.lab.config import LabConfig
    from matchlab.lab.process import LabProcess

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        vport = s.getsockname()[1]
    world = World(vport, opponent)
    cfg = LabConfig(vision=f"fira://127.0.0.1:{vport}", radio=f"fira://127.0.0.1:{world.server.command_address[1]}",
                    strategy=strategy, record=False, realtime=realtime)
    tmp = Path(tempfile.mkdtemp(prefix="bench-lab-"))
    statuses, events = [], []
    lab = LabProcess(cfg, data_dir=tmp, database_url=f"sqlite:///{tmp / 'db.sqlite'}",
                     on_message=lambda k, v: statuses.append(v) if k == "status" else events.append(v) if k == "event" else None)
    out = {}
    try:
        world.run(0.5)
        lab.send("start")
        world.run(2.0)  # kick-off: warm up
        t_measure = time.time_ns()
        world.run(seconds)
        out["e2e"] = latencies(world.sent, world.got_ns, t_measure)
        out["e2e_read"] = latencies(world.sent, world.got_read_ns, t_measure)
        out["own"] = statuses[-1]["timing"] if statuses else {}
        out["priority"] = next((e["message"] for e in events if e.get("kind") == "priority"), "normal priority")
        if safety:
            delays = []  # the watchdog: vision stops for 0.4 s, ten times; its stop is the zeros sent
            for _ in range(10):  # with the holding event (the strategy may command zeros itself)
                world.run(1.0)
                t_last, n_ev, n = world.sent_wall[-1], len(events), len(world.got)
                world.run(0.4, vision=False)
                held = [e["t"] for e in events[n_ev:] if e.get("kind") == "state" and "-> holding" in e["message"]]
                zeros = [t for t, z in world.got[n:] if z]
                delays.append((held[0] - t_last) * 1e3 if held and zeros else float("nan"))
            estops = []  # the e-stop: pipe -> first all-zero command
            for _ in range(5):
                world.run(0.6)
                n = len(world.got)
                t0 = time.perf_counter()
                lab.send("estop")
                world.run(0.1)
                zeros = [t for t, z in world.got[n:] if z and t >= t0]
                estops.append((zeros[0] - t0) * 1e3 if zeros else float("nan"))
                lab.send("reset")
                lab.send("start")
            out["watchdog"], out["estop"] = np.asarray(delays), np.asarray(estops)
        out["payload"] = fira.encode_environment(world.server.environment(world.server.world.state()))
    finally:
        lab.close()
        world.server.close()
    return out


def _pct(a) -> dict:
    p50, p99 = np.percentile(a, [50, 99])
    return {"p50": round(float(p50), 3), "p99": round(float(p99), 3), "max": round(float(np.max(a)), 3)}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strategy", default="3", help="1-5 (the controller, Table 5.1), role, formation")
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--opponent", default="role", help="the other team: role (the simulator's role-based team, "
                                                       "a match) or stationary (standing at kick-off)")
    args = ap.parse_args(argv)
    from matchlab.lab.radio import frames_per_second

    strategy = args.strategy
    normal = session(strategy, args.seconds, realtime=False, safety=True, opponent=args.opponent)
    rt = session(strategy, args.seconds, realtime=True, safety=False, opponent=args.opponent)
    e2e, e2e_rt = normal["e2e"], rt["e2e"]
    base = anchor(len(e2e), normal["payload"])
    a = _pct(base)
    d = normal["watchdog"]
    out = {
        "strategy": strategy, "opponent": args.opponent, "frames": len(e2e), "rate_hz": RATE_HZ, "robots": "5 v 5",
        "end_to_end_ms": {**_pct(e2e), "goal_p99": 5.0},
        "end_to_end_read_by_the_world_ms": _pct(normal["e2e_read"]),
        "lab_own_end_to_end_ms": normal["own"].get("end_to_end_ms"), "controller_ms": normal["own"].get("controller_ms"),
        "end_to_end_ms_realtime": {**_pct(e2e_rt), "priority": rt["priority"]},
        "anchor_round_trip_ms": a,
        "ratio_vs_anchor": {"p50": round(_pct(e2e)["p50"] / a["p50"], 2), "p99": round(_pct(e2e)["p99"] / a["p99"], 2),
                            "realtime_p99": round(_pct(e2e_rt)["p99"] / a["p99"], 2)},
        "watchdog_stop_delay_ms": {"p50": round(float(np.nanmedian(d)), 1), "max": round(float(np.nanmax(d)), 1),
                                   "overshoot_past_100ms_p50": round(float(np.nanmedian(d)) - 100.0, 1),
                                   "overshoot_past_100ms_max": round(float(np.nanmax(d)) - 100.0, 1),
                                   "after_the_first_missing_frame_p50": round(float(np.nanmedian(d)) - 1e3 / RATE_HZ, 1),
                                   "after_the_first_missing_frame_max": round(float(np.nanmax(d)) - 1e3 / RATE_HZ, 1),
                                   "stops": len(d)},
        "estop_delay_ms": {"p50": round(float(np.nanmedian(normal["estop"])), 2),
                           "max": round(float(np.nanmax(normal["estop"])), 2)},
        "serial_frames_per_s_115200_baud_5_robots": round(frames_per_second(115200, 5), 1),
    }
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    sys.exit(main())
