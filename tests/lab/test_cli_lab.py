"""`matchlab sim serve` in one process and `matchlab lab run` in another, as the issue's "done when"
says: the lab plays the simulated robots over FIRASim's protocol and its session is stored as a
match the dashboard lists; `matchlab lab status --json` sees a running lab; Ctrl-C stops it."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

from matchlab.wire import fira

from lab_helpers import free_udp_port


def _env(tmp_path) -> dict:
    return dict(os.environ, MATCHLAB_DATA_DIR=str(tmp_path / "var"), DATABASE_URL=f"sqlite:///{tmp_path / 'db.sqlite'}")


def _matchlab(*args, env, **kw):
    return subprocess.Popen([sys.executable, "-m", "matchlab", *args], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def test_sim_serve_and_lab_run_play_and_store_a_match(tmp_path):
    env = _env(tmp_path)
    vport, cport = free_udp_port(), free_udp_port()
    sim = _matchlab("sim", "serve", "--vision", f"127.0.0.1:{vport}", "--commands", f"127.0.0.1:{cport}",
                    "--yellow", "role", "--seconds", "40", "--json", env=env)
    lab = _matchlab("lab", "run", "--vision", f"fira://127.0.0.1:{vport}", "--radio", f"fira://127.0.0.1:{cport}",
                    "--strategy", "3", "--seconds", "4", "--json", env=env)
    try:
        deadline, st = time.monotonic() + 60, {"state": "closed"}  # a generous cap: a shared machine
        while time.monotonic() < deadline and st["state"] != "running":
            time.sleep(0.3)
            st = json.loads(subprocess.run([sys.executable, "-m", "matchlab", "lab", "status", "--json"], env=env,
                                           capture_output=True, text=True, check=True).stdout)
        assert st["state"] == "running" and st["owner"] == "cli" and st["side"] == "right"
        out, err = lab.communicate(timeout=60)
        assert lab.returncode == 0, err
        result = json.loads(out)
        assert result["ended"] == "time up"
        assert result["status"]["radio"]["errors"] == 0 and result["status"]["vision"]["malformed"] == 0
        m = result["match"]
        # 4 s at the simulator's 62.5 Hz is ~250 frames; a loaded machine records fewer, a broken loop none
        assert m["created"] and m["frames"] >= 30
        sim_stats = json.loads(sim.communicate(timeout=60)[0])
        assert sim_stats["commands"] >= 5 * 30 and sim_stats["malformed"] == 0  # frames answered for 5 robots
    finally:
        for p in (sim, lab):
            if p.poll() is None:
                p.kill()
                p.wait()
    from matchlab.store import matches
    from matchlab.store.db import session_scope

    with session_scope(f"sqlite:///{tmp_path / 'db.sqlite'}") as session:  # what the matches list shows
        rows = matches.list_matches(session).items
        assert [(r.id, r.league, r.n_frames) for r in rows] == [(m["match_id"], "mirosot", m["frames"])]
    gone = json.loads(subprocess.run([sys.executable, "-m", "matchlab", "lab", "status", "--json"], env=env,
                                     capture_output=True, text=True, check=True).stdout)
    assert gone == {"state": "closed"}


def test_ctrl_c_stops_the_robots_with_zero_commands(tmp_path):
    import socket

    env = _env(tmp_path)
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    vport = free_udp_port()
    sim = _matchlab("sim", "serve", "--vision", f"127.0.0.1:{vport}", "--commands", f"127.0.0.1:{free_udp_port()}",
                    "--seconds", "20", "--json", env=env)
    lab = _matchlab("lab", "run", "--vision", f"fira://127.0.0.1:{vport}", "--radio",
                    f"fira://127.0.0.1:{rx.getsockname()[1]}", "--strategy", "formation", "--no-record", env=env)
    try:
        rx.settimeout(20)
        moving = False
        deadline = time.monotonic() + 20
        while not moving and time.monotonic() < deadline:
            cmds = fira.decode_packet(rx.recv(65535)).commands
            moving = any(c.wheel_left or c.wheel_right for c in cmds)
        assert moving
        lab.send_signal(signal.SIGINT)
        lab.communicate(timeout=30)
        assert lab.returncode == 0
        rx.settimeout(0.5)
        last = []
        try:
            while True:
                last.append(fira.decode_packet(rx.recv(65535)).commands)
        except socket.timeout:
            pass
        assert len(last) >= 3 and all(not (c.wheel_left or c.wheel_right) for cmds in last[-3:] for c in cmds)
        assert len(last[-1]) == 5
    finally:
        for p in (sim, lab):
            if p.poll() is None:
                p.kill()
                p.wait()
        rx.close()
