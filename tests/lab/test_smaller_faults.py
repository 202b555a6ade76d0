"""The issue's smaller faults, each over real sockets: addresses that listen everywhere or command
everyone are refused; Ctrl-C on a real terminal lets no moving command out after it (the stop is
checked before each cycle and the radio sends only zeros once it is asked); `lab run --json`
carries the event log."""

from __future__ import annotations

import fcntl
import json
import os
import select
import signal
import socket
import subprocess
import sys
import termios
import time

import numpy as np
import pytest

from matchlab.lab import LabError
from matchlab.lab.endpoints import radio_endpoint, vision_endpoint
from matchlab.lab.failsafe import StopGate
from matchlab.wire import fira

from lab_helpers import Rig, free_udp_port


@pytest.mark.parametrize("url, says", [("fira://0.0.0.0:1", "not on every interface"),
                                       ("fira://0.0.0.0:10002", "not on every interface"),
                                       ("ssl://127.0.0.1:80", "system port")])
def test_vision_that_listens_everywhere_or_on_a_system_port_is_refused(url, says):
    with pytest.raises(LabError, match=says):
        vision_endpoint(url)


@pytest.mark.parametrize("url", ["fira://255.255.255.255:20011", "fira://192.168.1.255:20011",
                                 "grsim://0.0.0.0:20011", "fira://224.0.0.1:20011"])
def test_a_radio_that_would_command_everyone_is_refused(url):
    with pytest.raises(LabError, match="one unicast HOST:PORT"):
        radio_endpoint(url)


def test_once_stopping_the_radio_sends_only_zeros(receiver):
    rig = Rig(receiver, brain="formation")
    stopping = {"now": False}
    rig.loop.radio = StopGate(rig.loop.radio, lambda: stopping["now"])
    try:
        rig.loop.start()
        for _ in range(20):
            rig.frame()
        assert any(c.any() for c in rig.commands())
        stopping["now"] = True  # a Ctrl-C landing in the middle of a frame
        for _ in range(5):
            rig.frame()
        cmds = rig.commands()
        assert cmds and not any(c.any() for c in cmds) and rig.loop.state == "running"
    finally:
        rig.close()


def _moving(cmds) -> bool:
    return any(c.wheel_left or c.wheel_right for c in cmds)


def test_ctrl_c_on_a_terminal_stops_and_the_json_carries_the_events(tmp_path):
    env = dict(os.environ, MATCHLAB_DATA_DIR=str(tmp_path / "var"), DATABASE_URL=f"sqlite:///{tmp_path / 'db.sqlite'}")
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    vport = free_udp_port()
    sim = subprocess.Popen([sys.executable, "-m", "matchlab", "sim", "serve", "--vision", f"127.0.0.1:{vport}",
                            "--commands", f"127.0.0.1:{free_udp_port()}", "--seconds", "40"], env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    master, slave = os.openpty()

    def terminal():  # the child's own session, the pty its controlling terminal: ^C is a real SIGINT
        os.setsid()
        fcntl.ioctl(0, termios.TIOCSCTTY, 0)

    lab = subprocess.Popen([sys.executable, "-m", "matchlab", "lab", "run", "--vision", f"fira://127.0.0.1:{vport}",
                            "--radio", f"fira://127.0.0.1:{rx.getsockname()[1]}", "--strategy", "formation",
                            "--no-record", "--json"], env=env, stdin=slave, stdout=slave, stderr=slave,
                           preexec_fn=terminal)
    os.close(slave)
    out = b""
    try:
        rx.settimeout(30)
        while not _moving(fira.decode_packet(rx.recv(65535)).commands):
            pass
        os.write(master, b"\x03")
        assert lab.wait(timeout=30) == 0
        rx.settimeout(0.5)
        after = []
        try:
            while True:
                after.append(fira.decode_packet(rx.recv(65535)).commands)
        except socket.timeout:
            pass
        first_zero = next(i for i, c in enumerate(after) if not _moving(c))
        assert not any(_moving(c) for c in after[first_zero:]) and len(after) - first_zero >= 3
        while select.select([master], [], [], 0.5)[0]:
            try:
                chunk = os.read(master, 65536)
            except OSError:
                break
            if not chunk:
                break
            out += chunk
        result = json.loads(out[out.index(b"{"):].decode())
        assert result["ended"] == "interrupted"
        kinds = [e["kind"] for e in result["events"]]
        assert kinds[0] == "open" and "close" in kinds and "state" in kinds
    finally:
        for p in (sim, lab):
            if p.poll() is None:
                p.kill()
                p.wait()
        os.close(master)
        rx.close()
