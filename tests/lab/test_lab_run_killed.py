"""`matchlab lab run` killed with SIGKILL while driving: its guardian process sends the stop, and
nothing non-zero follows (the loop ran in the killed process, so nothing else could)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys

from matchlab.wire import fira

from lab_helpers import free_udp_port


def _moving(cmds) -> bool:
    return any(c.wheel_left or c.wheel_right for c in cmds)


def test_a_killed_lab_run_is_stopped_by_its_guardian(tmp_path):
    env = dict(os.environ, MATCHLAB_DATA_DIR=str(tmp_path / "var"), DATABASE_URL=f"sqlite:///{tmp_path / 'db.sqlite'}")
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    vport = free_udp_port()
    run = lambda *a: subprocess.Popen([sys.executable, "-m", "matchlab", *a], env=env,  # noqa: E731
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    sim = run("sim", "serve", "--vision", f"127.0.0.1:{vport}", "--commands", f"127.0.0.1:{free_udp_port()}",
              "--seconds", "30")
    lab = run("lab", "run", "--vision", f"fira://127.0.0.1:{vport}", "--radio", f"fira://127.0.0.1:{rx.getsockname()[1]}",
              "--strategy", "formation", "--no-record")
    try:
        rx.settimeout(20)
        while not _moving(fira.decode_packet(rx.recv(65535)).commands):
            pass
        lab.send_signal(signal.SIGKILL)
        lab.wait(timeout=10)
        after = []
        rx.settimeout(5.0)
        while sum(1 for c in after if len(c) == 5 and not _moving(c)) < 10:
            after.append(fira.decode_packet(rx.recv(65535)).commands)  # 5 s without a stop fails
        first_zero = next(i for i, c in enumerate(after) if not _moving(c))
        assert not any(_moving(c) for c in after[first_zero:])
    finally:
        for p in (sim, lab):
            if p.poll() is None:
                p.kill()
                p.wait()
        rx.close()
