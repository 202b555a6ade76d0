"""The loop in its own process: an e-stop the child cannot confirm (it hangs) kills it and the
service sends the stop itself; a service that goes away (the pipe breaks) makes the child stop
the robots and exit."""

from __future__ import annotations

import os
import signal
import time

from matchlab.lab.config import LabConfig
from matchlab.lab.process import LabProcess
from matchlab.wire import fira

from lab_helpers import free_udp_port


def _zero_packets(receiver) -> list:
    out = []
    for data in receiver.packets():
        cmds = fira.decode_packet(data).commands
        if len(cmds) == 5 and not any(c.wheel_left or c.wheel_right for c in cmds):
            out.append(cmds)
    return out


def _open(tmp_path, receiver) -> LabProcess:
    cfg = LabConfig(vision=f"fira://127.0.0.1:{free_udp_port()}", radio=receiver.url, strategy="stationary", record=False)
    return LabProcess(cfg, data_dir=tmp_path / "var", database_url=f"sqlite:///{tmp_path / 'db.sqlite'}",
                      on_message=lambda kind, payload: None)


def test_an_unconfirmed_estop_kills_the_loop_and_stops_from_the_service(tmp_path, receiver):
    lab = _open(tmp_path, receiver)
    try:
        lab.send("start")  # no vision: holding, zeros
        time.sleep(0.3)
        receiver.packets()
        os.kill(lab.proc.pid, signal.SIGSTOP)  # a loop that hangs
        assert lab.estop() is False
        assert not lab.proc.is_alive()
        time.sleep(0.1)
        assert len(_zero_packets(receiver)) >= 5  # sent by this process (and repeated), not the dead loop
        assert lab.status["state"] == "faulted"
    finally:
        lab.kill()


def test_the_loop_stops_the_robots_when_the_service_goes_away(tmp_path, receiver):
    lab = _open(tmp_path, receiver)
    try:
        lab.send("start")
        time.sleep(0.3)
        receiver.packets()
        lab.conn.close()  # what the child sees when the service dies
        lab.proc.join(timeout=30)  # a generous cap: this machine is shared
        assert lab.proc.exitcode == 0
        assert len(_zero_packets(receiver)) >= 3
        assert not (tmp_path / "var" / "lab" / "status.json").exists()  # the claim released
    finally:
        lab.kill()


def test_a_second_lab_on_the_same_data_directory_is_refused(tmp_path, receiver):
    import pytest

    from matchlab.lab import LabError

    lab = _open(tmp_path, receiver)
    try:
        deadline = time.monotonic() + 5
        while not (tmp_path / "var" / "lab" / "status.json").exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        with pytest.raises(LabError, match="already open"):
            _open(tmp_path, receiver)
    finally:
        lab.close()
