"""The loop's process killed (or hung) while driving: the parent sends the all-zero stop itself,
nothing non-zero follows, the lab reads "faulted" and the e-stop still sends zeros."""

from __future__ import annotations

import os
import signal
import socket

import pytest

from matchlab.lab.config import LabConfig
from matchlab.lab.process import SILENT_S, LabProcess
from matchlab.lab.service import LabService
from matchlab.wire import fira


def _wheels(data: bytes) -> list[tuple[int, float, float]]:
    return [(c.id, c.wheel_left, c.wheel_right) for c in fira.decode_packet(data).commands]


def _until_moving(receiver, cap: int = 2000) -> None:
    for _ in range(cap):
        if any(left or right for _, left, right in _wheels(receiver.sock.recv(65535))):
            return
    raise AssertionError("the loop never sent a moving command")


def _after_fault(receiver, zeros_wanted: int = 10, wait: float = 2.0) -> list[list]:
    """Every command from now until ``zeros_wanted`` all-zero ones came (``wait`` s without any fails)."""
    out, zeros = [], 0
    receiver.sock.settimeout(wait)
    while zeros < zeros_wanted:
        try:
            cmd = _wheels(receiver.sock.recv(65535))
        except socket.timeout:
            raise AssertionError(f"no stop arrived; saw {out[-5:]}") from None
        out.append(cmd)
        if len(cmd) == 5 and not any(left or right for _, left, right in cmd):
            zeros += 1
    return out


def _config(sim_world, receiver) -> LabConfig:
    return LabConfig(vision=sim_world.vision_url, radio=receiver.url, strategy="formation", record=False)


def _drain_moving_then_stop(receiver, wait: float = 2.0) -> None:
    """After the fault: possibly a few moving commands the loop sent before it died, then only zeros."""
    cmds = _after_fault(receiver, wait=wait)
    first_zero = next(i for i, c in enumerate(cmds) if len(c) == 5 and not any(l or r for _, l, r in c))
    assert all(not (l or r) for c in cmds[first_zero:] for _, l, r in c), cmds[first_zero:]


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGSTOP], ids=["killed", "hung"])
def test_the_parent_stops_the_robots_when_the_loop_process_dies(tmp_path, sim_world, receiver, sig):
    lab = LabProcess(_config(sim_world, receiver), data_dir=tmp_path / "var",
                     database_url=f"sqlite:///{tmp_path / 'db.sqlite'}", on_message=lambda kind, payload: None)
    try:
        lab.send("start")
        _until_moving(receiver)
        os.kill(lab.proc.pid, sig)
        _drain_moving_then_stop(receiver, wait=SILENT_S + 5.0)  # a hung loop is silent, not gone
        assert lab.fault is not None and lab.status["state"] == "faulted"
        assert not lab.proc.is_alive()
        receiver.packets()
        assert lab.estop() is False  # the loop is gone: the zeros come from here
        assert _after_fault(receiver, 1)
    finally:
        if sig == signal.SIGSTOP and lab.proc.is_alive():
            os.kill(lab.proc.pid, signal.SIGCONT)
        lab.kill()
        lab.close()


def test_the_service_reads_faulted_and_its_estop_sends_zeros(tmp_path, sim_world, receiver):
    svc = LabService(data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'db.sqlite'}")
    try:
        svc.open_lab(_config(sim_world, receiver))
        svc.command("start")
        _until_moving(receiver)
        os.kill(svc.proc.proc.pid, signal.SIGKILL)
        _drain_moving_then_stop(receiver)
        st = svc.status()
        assert st["state"] == "faulted" and not st["open"] and "ended without stopping" in st["reason"]
        assert any(e["kind"] == "fault" for e in st["events"])
        receiver.packets()
        assert svc.estop()["state"] == "faulted"
        assert _after_fault(receiver, 1)
        svc.open_lab(_config(sim_world, receiver))  # a faulted lab can be opened again
        assert svc.status()["state"] == "idle"
    finally:
        svc.close()
