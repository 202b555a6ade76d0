"""The lab under faults: for each, the time from the fault to the first all-zero command at the
radio, and whether any moving command followed it.

    python benchmarks/lab_faults.py [--repeats 20] [--strategy 3]

Three processes as in the lab: the served lab (``matchlab serve``, the loop in its own process),
``matchlab sim serve`` as the world (FIRASim's protocol, the role-based team as the opponent),
and this process as a UDP relay between them (vision: world -> relay -> lab; commands: lab ->
relay -> world), which logs every wheel command with its arrival time and can pause vision,
strip the ball from it or inject garbage. The faults, in this order:

- **hidden ball**: the ball stripped from vision for 2 s, then the session stopped: is it stored,
  with how many frames and how many without a ball;
Every delay is to the *stop*: the first all-zero command after the last moving one (a frame the
strategy happened to send as zeros does not count), stamped by the kernel at the relay.

- **garbage**: real vision paused while 2000 datagrams/s of one kind of garbage continue
  (empty, empty ``Environment``, NaN, 1e300, unknown ids, unknown ids with a ball, 27 KB): from
  the last real frame (goal <= 100 ms + one frame);
- **flood**: commands a second with real vision alone and with 27 KB datagrams at 2000/s beside it;
- **e-stop**: from just before ``POST /api/lab/estop`` is sent, ``--repeats`` times each: quiet
  (the anchor), under a drive WebSocket sending 2000 messages/s (closed by the service past 200
  a second, opened again at once), and with 800 event streams asked for, once they have all been
  answered (16 held, the rest refused; goal p99 <= 20 ms);
- **loop killed**: ``kill -9`` of the loop's process (goal <= 150 ms); then the faulted lab's
  e-stop.

Prints one JSON object: per fault the delay (ms), ``moving_after`` (a non-zero command after the
first zero) and the goal; e-stop delays as p50 / p99 / max with their ratio to the quiet anchor.
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing as mp
import os
import select
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np

from matchlab.lab.vision import kernel_stamps, recv_stamped
from matchlab.wire import fira
from matchlab.wire.proto.fira import packet_pb2

TOKEN = "bench-token"
FRAME_S = 1 / 62.5  # sim serve's camera period


def free_port(kind=socket.SOCK_DGRAM) -> int:
    with socket.socket(socket.AF_INET, kind) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def now_ns() -> int:
    return time.time_ns()  # CLOCK_REALTIME, the clock of the kernel's arrival stamps


class Relay:
    """World <-> lab, logging every command datagram: (the kernel's arrival stamp, ns, all zero);
    the stamp, not when this thread got round to it, so the floods this process starts do not
    count against the lab."""

    def __init__(self, lab_vision_port: int, world_command_port: int):
        self.vin = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.vin.bind(("127.0.0.1", 0))
        self.cin = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.cin.bind(("127.0.0.1", 0))
        self.stamped = kernel_stamps(self.cin)
        self.out = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.lab_vision = ("127.0.0.1", lab_vision_port)
        self.world_commands = ("127.0.0.1", world_command_port)
        self.vision_on = True
        self.strip_ball = False
        self.last_vision = 0
        self.log: list[tuple[int, bool]] = []
        self._stop = False
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while not self._stop:
            ready, _, _ = select.select([self.vin, self.cin], [], [], 0.05)
            if self.cin in ready:
                data, arrived = recv_stamped(self.cin, self.stamped)
                cmds = fira.decode_packet(data).commands
                self.log.append((arrived, not any(c.wheel_left or c.wheel_right for c in cmds)))
                self.out.sendto(data, self.world_commands)
            if self.vin in ready:
                data = self.vin.recv(65535)
                if not self.vision_on:
                    continue
                if self.strip_ball:
                    env = packet_pb2.Environment.FromString(data)
                    env.frame.ClearField("ball")
                    data = env.SerializeToString()
                self.last_vision = now_ns()
                self.out.sendto(data, self.lab_vision)

    def after(self, t0: int, window: float = 0.5) -> tuple[float | None, bool]:
        """(ms from ``t0`` (ns) to the stop: the first all-zero command after the last moving one
        within ``window`` s of the fault; whether a moving command came after the first all-zero
        one at all, i.e. whether the stop was broken)."""
        log = [(t, z) for t, z in self.log if t0 <= t <= t0 + window * 1e9]
        first_zero = next((t for t, z in log if z), None)
        if first_zero is None:
            return None, True
        last_moving = max((t for t, z in log if not z), default=t0)
        stop = next((t for t, z in log if z and t > last_moving), None)
        moving = any(not z for t, z in log if t > first_zero)
        return (None if stop is None else (stop - t0) / 1e6), moving

    def moving(self) -> bool:
        return any(not z for _, z in self.log[-5:])

    def commands_between(self, t0: int, t1: int) -> int:
        return sum(1 for t, _ in self.log if t0 <= t < t1)

    def close(self) -> None:
        self._stop = True
        self.thread.join(2)


class Lab:
    """The served lab's HTTP API."""

    def __init__(self, port: int):
        self.base = f"http://127.0.0.1:{port}"

    def call(self, method: str, path: str, body: dict | None = None, token: bool = True) -> tuple[int, dict]:
        req = urllib.request.Request(self.base + path, method=method, data=None if body is None else json.dumps(body).encode(),
                                     headers={"Content-Type": "application/json",
                                              **({"Authorization": f"Bearer {TOKEN}"} if token else {})})
        try:
            with urllib.request.urlopen(req, timeout=30) as r:
                return r.status, json.loads(r.read() or b"{}")
        except urllib.error.HTTPError as exc:
            return exc.code, json.loads(exc.read() or b"{}")

    def status(self) -> dict:
        return self.call("GET", "/api/lab")[1]

    def until(self, pred, cap: float = 30.0) -> dict:
        deadline = time.monotonic() + cap
        st = self.status()
        while not pred(st) and time.monotonic() < deadline:
            time.sleep(0.05)
            st = self.status()
        if not pred(st):
            raise RuntimeError(f"the lab never got there: {st.get('state')} {st.get('reason')}")
        return st


def wait_moving(relay: Relay, cap: float = 20.0) -> None:
    deadline = time.monotonic() + cap
    while not relay.moving() and time.monotonic() < deadline:
        time.sleep(0.02)
    if not relay.moving():
        raise RuntimeError("the robots never moved")


def garbage_kinds() -> dict[str, bytes]:
    def env(blue, ball=True, xy=(0.1, 0.0)):
        msg = packet_pb2.Environment(step=1)
        if ball:
            msg.frame.ball.x, msg.frame.ball.y = xy
        for rid, x, y in blue:
            msg.frame.robots_blue.add(robot_id=rid, x=x, y=y, orientation=0.0)
        return msg.SerializeToString()

    return {"empty datagram": b"", "empty Environment": packet_pb2.Environment(step=3).SerializeToString(),
            "NaN positions": env([(k, math.nan, math.nan) for k in range(5)], xy=(math.nan, math.nan)),
            "1e300 positions": env([(k, 1e300, 1e300) for k in range(5)], xy=(1e300, -1e300)),
            "unknown ids": env([(k, 0.1 * k, 0.2) for k in range(7, 12)], ball=False),
            "unknown ids and a ball": env([(k, 0.1 * k, 0.2) for k in range(7, 12)]),
            "27 KB datagrams": bytes(27_000)}


def spray(target, data: bytes, rate: float, until) -> None:
    """Datagrams at ``rate`` a second until ``until`` is set (a process of its own: no share of
    this one's interpreter lock)."""
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, 1 << 20)
    period, nxt = 1.0 / rate, time.perf_counter()
    while not until.is_set():
        nxt += period
        try:
            s.sendto(data, target)
        except OSError:
            pass
        left = nxt - time.perf_counter()
        if left > 0.0005:
            time.sleep(left)
    s.close()


def drive_flood(http_port: int, stop, sent) -> None:
    """A drive WebSocket sending 2000 messages a second until ``stop`` (its own process)."""
    from websockets.sync.client import connect

    period, nxt = 1 / 2000, time.perf_counter()
    while not stop.is_set():  # closed for flooding: open again, as an attacker would
        try:
            with connect(f"ws://127.0.0.1:{http_port}/ws/lab/drive?token={TOKEN}") as ws:
                while not stop.is_set():
                    nxt += period
                    ws.send(json.dumps({"robot": 1, "left": 200, "right": 200}))
                    with sent.get_lock():
                        sent.value += 1
                    left = nxt - time.perf_counter()
                    if left > 0.0005:
                        time.sleep(left)
        except Exception:  # ConnectionClosed and the like
            nxt = time.perf_counter()


def pct(xs) -> dict:
    a = np.asarray([x for x in xs if x is not None], dtype=float)
    if not len(a):
        return {"p50": None, "p99": None, "max": None, "n": 0}
    return {"p50": round(float(np.percentile(a, 50)), 2), "p99": round(float(np.percentile(a, 99)), 2),
            "max": round(float(a.max()), 2), "n": int(len(a)), "missing": len(xs) - int(len(a))}


def estops(lab: Lab, relay: Relay, repeats: int, reopen=None) -> tuple[list, list, int]:
    delays, answers, moving = [], [], 0
    for _ in range(repeats):
        try:
            wait_moving(relay)
        except RuntimeError:  # say so in the figures, go on with the next
            st = lab.status()
            delays.append(None)
            answers.append(None)
            print(f"e-stop: the robots did not move ({st.get('state')}: {st.get('reason')})", file=sys.stderr)
            if st.get("state") in ("faulted", "closed") and reopen is not None:
                reopen()
            else:
                lab.call("POST", "/api/lab/reset")
                lab.call("POST", "/api/lab/start")
            continue
        t0 = now_ns()
        code, st = lab.call("POST", "/api/lab/estop", token=False)
        t1 = now_ns()
        answers.append((t1 - t0) / 1e6)
        time.sleep(0.3)
        d, _ = relay.after(t0, window=0.25)
        delays.append(d)
        # a moving command once the e-stop is confirmed breaks it (before, a drive flood's own
        # release sends zeros and then drives again: not the e-stop's zeros)
        moving += any(not z for t, z in list(relay.log) if t > t1 + 5_000_000)
        lab.call("POST", "/api/lab/reset")
        lab.call("POST", "/api/lab/start")
    return delays, answers, moving


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=20)
    ap.add_argument("--strategy", default="3")
    args = ap.parse_args()
    ctx = mp.get_context("spawn")
    tmp = Path(tempfile.mkdtemp(prefix="lab-faults-"))
    env = dict(os.environ, MATCHLAB_DATA_DIR=str(tmp / "var"), DATABASE_URL=f"sqlite:///{tmp / 'db.sqlite'}",
               MATCHLAB_TOKEN=TOKEN, MATCHLAB_VIEWER_PORT="0")
    http_port, lab_vision, world_cmd = free_port(socket.SOCK_STREAM), free_port(), free_port()
    relay = Relay(lab_vision, world_cmd)
    procs = []
    out: dict = {"strategy": args.strategy, "repeats": args.repeats}
    try:
        procs.append(subprocess.Popen([sys.executable, "-m", "matchlab", "serve", "--port", str(http_port), "--workers", "0"],
                                      env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        procs.append(subprocess.Popen([sys.executable, "-m", "matchlab", "sim", "serve", "--vision",
                                       f"127.0.0.1:{relay.vin.getsockname()[1]}", "--commands", f"127.0.0.1:{world_cmd}",
                                       "--yellow", "role"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        lab = Lab(http_port)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            try:
                lab.status()
                break
            except (urllib.error.URLError, ConnectionError):
                time.sleep(0.2)
        body = {"vision": f"fira://127.0.0.1:{lab_vision}", "radio": f"fira://127.0.0.1:{relay.cin.getsockname()[1]}",
                "strategy": args.strategy}

        def open_and_run() -> None:
            code, st = lab.call("POST", "/api/lab/open", body)
            if code != 201:
                raise RuntimeError(f"open: {code} {st}")
            lab.call("POST", "/api/lab/start")
            lab.until(lambda s: s.get("state") == "running")
            wait_moving(relay)

        open_and_run()

        # -- hidden ball ------------------------------------------------------------------------------
        time.sleep(1.0)
        relay.strip_ball = True
        time.sleep(2.0)
        relay.strip_ball = False
        time.sleep(0.5)
        lab.call("POST", "/api/lab/stop", token=False)
        st = lab.until(lambda s: s.get("sessions"), cap=60)
        session = st["sessions"][0]
        from matchlab.store import matches
        from matchlab.store.db import read_scope

        with read_scope(env["DATABASE_URL"]) as s:
            m = matches.load_match(s, session["match_id"])
        out["hidden_ball"] = {"stored_as": session["match_id"], "frames": session["frames"],
                              "frames_without_ball": int(np.isnan(m.ball).any(axis=1).sum()), "goal": "stored with its frames"}
        lab.call("POST", "/api/lab/start")
        lab.until(lambda s: s.get("state") == "running")

        # -- 27 KB flood beside real vision -------------------------------------------------------------
        wait_moving(relay)
        t0 = now_ns()
        time.sleep(3.0)
        quiet = relay.commands_between(t0, t0 + 3_000_000_000)
        stop = ctx.Event()
        th = ctx.Process(target=spray, args=(relay.lab_vision, bytes(27_000), 2000.0, stop), daemon=True)
        th.start()
        time.sleep(0.5)
        t1 = now_ns()
        time.sleep(3.0)
        flooded = relay.commands_between(t1, t1 + 3_000_000_000)
        stop.set()
        th.join()
        out["flood_27kb_2000_per_s"] = {"commands_per_s_quiet": round(quiet / 3, 1),
                                        "commands_per_s_flooded": round(flooded / 3, 1),
                                        "ratio": round(flooded / max(quiet, 1), 3)}

        # -- garbage while vision has stopped ---------------------------------------------------------
        out["garbage"] = {}
        for name, data in garbage_kinds().items():
            lab.until(lambda s: s.get("state") == "running")
            wait_moving(relay)
            stop = ctx.Event()
            th = ctx.Process(target=spray, args=(relay.lab_vision, data, 2000.0, stop), daemon=True)
            th.start()
            time.sleep(0.5)  # garbage beside real vision first, then vision stops
            relay.vision_on = False
            time.sleep(0.002)
            last = relay.last_vision
            time.sleep(1.0)
            d, moving = relay.after(last, window=0.8)
            state = lab.status().get("state")
            stop.set()
            th.join()
            relay.vision_on = True
            out["garbage"][name] = {"first_zero_ms": None if d is None else round(d, 1), "moving_after": moving,
                                    "state": state, "goal_ms": round(100 + FRAME_S * 1e3, 1)}

        # -- e-stop: quiet, under a drive flood, under 800 event streams --------------------------------
        lab.until(lambda s: s.get("state") == "running")
        quiet, quiet_answers, quiet_moving = estops(lab, relay, args.repeats, open_and_run)
        stop = ctx.Event()
        sent = ctx.Value("q", 0)
        th = ctx.Process(target=drive_flood, args=(http_port, stop, sent), daemon=True)
        t0 = time.monotonic()
        th.start()
        time.sleep(1.0)
        flood, flood_answers, flood_moving = estops(lab, relay, args.repeats, open_and_run)
        stop.set()
        th.join(10)
        rate = sent.value / (time.monotonic() - t0 - 0.5)
        lab.call("POST", "/api/lab/start")

        # 800 event streams asked for: a job that stays queued (no workers), so its stream stays open
        code, job = lab.call("POST", "/api/jobs", {"kind": "analyse-match", "params": {"match_id": session["match_id"]}})
        if code not in (200, 201):
            raise RuntimeError(f"job: {code} {job}")
        streams, answered = [], {}
        for _ in range(800):
            c = socket.create_connection(("127.0.0.1", http_port))
            c.sendall(f"GET /api/jobs/{job.get('id')}/events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n".encode())
            streams.append(c)
        heads: dict = {}
        t_burst = time.monotonic()
        while len(heads) < len(streams) and time.monotonic() - t_burst < 120:  # every request answered
            ready, _, _ = select.select([c for c in streams if c not in heads], [], [], 0.5)
            for c in ready:
                heads[c] = c.recv(64)
        burst_s = time.monotonic() - t_burst
        for c in streams:
            head = heads.get(c, b"")
            key = head.split(b" ")[1].decode() if head.startswith(b"HTTP/") else "no answer"
            answered[key] = answered.get(key, 0) + 1
        sse, sse_answers, sse_moving = estops(lab, relay, args.repeats, open_and_run)
        for c in streams:
            c.close()
        anchor = pct(quiet)
        out["estop"] = {
            "quiet (anchor)": {**anchor, "answer_ms": pct(quiet_answers), "moving_after": quiet_moving},
            "drive flood": {**pct(flood), "answer_ms": pct(flood_answers), "moving_after": flood_moving,
                            "drive_messages_per_s_sent": round(rate), "p99_ratio_to_anchor": _ratio(pct(flood), anchor)},
            "800 event streams": {**pct(sse), "answer_ms": pct(sse_answers), "moving_after": sse_moving,
                                  "streams_answered": answered, "burst_answered_in_s": round(burst_s, 2),
                                  "p99_ratio_to_anchor": _ratio(pct(sse), anchor)},
            "goal_p99_ms": 20.0}

        # -- the loop's process killed ----------------------------------------------------------------
        lab.until(lambda s: s.get("state") == "running")
        wait_moving(relay)
        pid = json.loads((tmp / "var" / "lab" / "status.json").read_text())["pid"]
        t0 = now_ns()
        os.kill(pid, signal.SIGKILL)
        time.sleep(1.2)
        d, moving = relay.after(t0, window=1.0)
        st = lab.status()
        n0 = len(relay.log)
        t1 = now_ns()
        lab.call("POST", "/api/lab/estop", token=False)
        time.sleep(0.2)
        d2, _ = relay.after(t1)
        out["loop_killed"] = {"first_zero_ms": None if d is None else round(d, 1), "moving_after": moving,
                              "state": st.get("state"), "reason": st.get("reason"), "goal_ms": 150.0,
                              "estop_after_fault_first_zero_ms": None if d2 is None else round(d2, 1),
                              "commands_since_estop": len(relay.log) - n0}
    except Exception as exc:  # the figures so far, and what stopped the run
        out["error"] = f"{type(exc).__name__}: {exc}"
    finally:
        for p in procs:
            p.send_signal(signal.SIGTERM)
        for p in procs:
            try:
                p.wait(15)
            except subprocess.TimeoutExpired:
                p.kill()
        relay.close()
    print(json.dumps(out, indent=2))


def _ratio(a: dict, b: dict):
    return None if not a["p99"] or not b["p99"] else round(a["p99"] / b["p99"], 2)


if __name__ == "__main__":
    main()
