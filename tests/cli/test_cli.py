"""The matchlab CLI as users run it: a real subprocess per command."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
from factories import rcg_bytes


def run(*args, env=None, check=True):
    e = dict(os.environ, **(env or {}))
    p = subprocess.run([sys.executable, "-m", "matchlab", *args], capture_output=True, text=True, env=e)
    if check and p.returncode != 0:
        raise AssertionError(f"matchlab {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    return p


def test_info_json_reports_every_shared_log(shared_rcg, rcg_facts):
    # one process for all files keeps this fast; the same command users type, one file at a time
    for path in shared_rcg:
        d = json.loads(run("info", str(path), "--json").stdout)
        fact = rcg_facts[path.name]
        assert d["teams"] == [fact["left"], fact["right"]]
        assert tuple(d["score"]) == fact["score"]
        assert d["frames"] == fact["show_lines"]
        assert d["league"] == "robocup2d" and d["format"] == "rcg"
        assert d["frame_rate_hz"] == 10.0
        assert d["pitch"] == {"length": 105.0, "width": 68.0, "goal_width": 14.02}


def test_export_npz_and_csv(tmp_path):
    log = tmp_path / "tiny.rcg"
    log.write_bytes(rcg_bytes())
    run("export", str(log), "--out", str(tmp_path / "t.npz"))
    z = np.load(tmp_path / "t.npz")
    assert z["t"].shape == (7,) and z["ball"].shape == (7, 2) and z["players"].shape == (7, 2, 2, 2)
    assert list(z["playmode"][:3]) == ["kick_off_l", "play_on", "goal_r"]
    run("export", str(log), "--out", str(tmp_path / "t.csv"))
    d = json.loads(run("info", str(tmp_path / "t.csv"), "--json").stdout)
    assert d["format"] == "tracking-csv" and d["score"] == [0, 1] and d["frames"] == 7
    bad = run("export", str(log), "--out", str(tmp_path / "t.txt"), check=False)
    assert bad.returncode == 2 and "must end in .npz, .csv, .mp4 or .gif" in bad.stderr


def test_export_clips(tmp_path):
    import cv2

    log = tmp_path / "tiny.rcg"
    log.write_bytes(rcg_bytes())
    d = json.loads(run("export", str(log), "--out", str(tmp_path / "c.mp4"), "--start", "1", "--width", "320",
                       "--json").stdout)
    assert (d["format"], d["start"], d["stop"], d["frames"]) == ("mp4", 1, 7, 6)
    cap = cv2.VideoCapture(str(tmp_path / "c.mp4"))
    assert int(cap.get(cv2.CAP_PROP_FRAME_WIDTH)) == 320 and int(cap.get(cv2.CAP_PROP_FRAME_COUNT)) == 6
    assert b"avc1" in (tmp_path / "c.mp4").read_bytes()
    run("export", str(log), "--out", str(tmp_path / "c.gif"), "--stop", "3", "--overlays", "none")
    assert (tmp_path / "c.gif").read_bytes()[:6] == b"GIF89a"
    bad = run("export", str(log), "--out", str(tmp_path / "x.gif"), "--overlays", "voronoi", check=False)
    assert bad.returncode == 2 and "unknown overlay voronoi" in bad.stderr and not (tmp_path / "x.gif").exists()


def test_migrate_json_reports_the_revision(tmp_path):
    env = {"MATCHLAB_DATA_DIR": str(tmp_path / "var"), "DATABASE_URL": ""}
    first = json.loads(run("migrate", "--json", env=env).stdout)
    assert first["from_revision"] is None and first["upgraded"] is True and first["revision"]
    assert first["database"].endswith("var/matchlab.sqlite")
    again = json.loads(run("migrate", "--json", env=env).stdout)
    assert again == {**first, "from_revision": first["revision"], "upgraded": False}


def test_import_and_bad_file(tmp_path):
    env = {"MATCHLAB_DATA_DIR": str(tmp_path / "var"), "DATABASE_URL": ""}
    good = tmp_path / "tiny.rcg"
    good.write_bytes(rcg_bytes())
    bad = tmp_path / "bad.rcg"
    bad.write_bytes(b"ULG6\ngarbage\n")
    out = json.loads(run("import", str(good), str(bad), "--json", env=env).stdout)
    assert [r["created"] for r in out["imported"]] == [True]
    assert "bad.rcg, line 2" in out["errors"][0]["error"]
    again = json.loads(run("import", str(good), "--json", env=env).stdout)
    assert again["imported"][0]["created"] is False
    p = run("info", str(bad), check=False)
    assert p.returncode == 2 and "bad.rcg, line 2: unrecognised line" in p.stderr
