"""`matchlab sim ...` as users run it: real subprocesses, a real SQLite store, real UDP sockets."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys

from matchlab.wire import fira


def run(*args, env=None, check=True):
    p = subprocess.run([sys.executable, "-m", "matchlab", *args], capture_output=True, text=True,
                       env=dict(os.environ, **(env or {})))
    if check and p.returncode != 0:
        raise AssertionError(f"matchlab {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    return p


def test_sim_match_writes_stores_once_and_feeds_info_and_events(tmp_path):
    env = {"MATCHLAB_DATA_DIR": str(tmp_path / "var"), "DATABASE_URL": f"sqlite:///{tmp_path / 'db.sqlite'}"}
    out = tmp_path / "m.jsonl"
    d = json.loads(run("sim", "match", "--seed", "1", "--minutes", "1", "--out", str(out), "--store", "--json",
                       env=env).stdout)
    assert d["created"] is True and d["match_id"] == 1 and d["frames"] == 1876
    again = json.loads(run("sim", "match", "--seed", "1", "--minutes", "1", "--store", "--json", env=env).stdout)
    assert again["created"] is False and again["sha256"] == d["sha256"]  # one seed, one log, stored once
    info = json.loads(run("info", str(out), "--json").stdout)
    assert info["league"] == "mirosot" and info["score"] == d["score"] and info["frames"] == 1876
    ev = json.loads(run("events", str(out), "--json").stdout)
    assert [t["goals"] for t in ev["teams"]] == d["score"]


def test_impossible_settings_exit_2_with_the_reason():
    for args, text in ((("--minutes", "-1"), "minutes"), (("--home", "nobody"), "unknown team"),
                       (("--robots", "6"), "1 to 5 robots"), (("--out", "x.txt"), ".jsonl or .csv")):
        p = run("sim", "match", *args, check=False)
        assert p.returncode == 2 and text in p.stderr, (args, p.stderr)


def test_sim_serve_answers_commands_for_a_few_frames():
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(10)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        cport = s.getsockname()[1]
    p = subprocess.Popen([sys.executable, "-m", "matchlab", "sim", "serve", "--vision", f"127.0.0.1:{rx.getsockname()[1]}",
                          "--commands", f"127.0.0.1:{cport}", "--seconds", "1.5", "--yellow", "role", "--json"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        env = fira.decode_environment(rx.recv(65535))
        assert len(env.robots_blue) == 5 and env.field.length == 2.2
        tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        tx.sendto(b"\xff\xff", ("127.0.0.1", cport))
        tx.sendto(fira.encode_commands([fira.WheelCommand(0, False, 5.0, 5.0)]), ("127.0.0.1", cport))
        tx.close()
        out, err = p.communicate(timeout=30)
    finally:
        if p.poll() is None:
            p.kill()
        rx.close()
    stats = json.loads(out)
    assert p.returncode == 0, err
    assert stats["malformed"] == 1 and stats["commands"] == 1 and stats["frames"] >= 90
