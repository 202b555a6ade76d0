"""`matchlab events` and `matchlab primitives` as users run them (a real subprocess each)."""

from __future__ import annotations

import csv
import json
import subprocess
import sys

import pytest

from event_scenes import line, scene_text

BALL = [(0.5, 0.0), (0.5, 0.0), (2.0, 0.0), (3.5, 0.0), (5.0, 0.0), (6.5, 0.0), (8.0, 0.0), (9.5, 0.0),
        (9.6, 0.0), (9.6, 1.5), (9.6, 3.0)]


def run(*args, check=True):
    p = subprocess.run([sys.executable, "-m", "matchlab", *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        raise AssertionError(f"matchlab {' '.join(args)} failed ({p.returncode}): {p.stderr}")
    return p


@pytest.fixture()
def pass_log(tmp_path):
    where = {("l", 1): (0.0, 0.0), ("l", 2): (10.0, 0.0), ("r", 1): (0.0, 20.0)}
    text = scene_text(line(where, BALL, {2: {("l", 1): "kick"}, 9: {("l", 2): "kick"}}, playmode="play_on"))
    path = tmp_path / "pass.rcg"
    path.write_text(text)
    return path


def test_events_json(pass_log):
    d = json.loads(run("events", str(pass_log), "--json").stdout)
    assert [t["name"] for t in d["teams"]] == ["Alpha", "Beta"]
    assert d["teams"][0] == {"name": "Alpha", "goals": 0, "passes": 1, "successful_passes": 1, "shots": 0,
                             "possession_pct": 100.0}
    [p] = d["passes"]
    assert (p["start"], p["end"], p["duration"], p["success"], p["teams"]) == (1, 7, 6, True, [0, 0])
    assert p["passer"]["unum"] == 1 and p["receiver"]["unum"] == 2


def test_primitives_csv_and_summary(pass_log, tmp_path):
    out = tmp_path / "p.csv"
    d = json.loads(run("primitives", str(pass_log), "--concept", "pass", "--out", str(out), "--json").stdout)
    assert d["primitives"] == 1 and d["variables"] == 100 and d["successful"] == 1 and len(d["input_hash"]) == 64
    [row] = list(csv.DictReader(out.open()))
    assert row["team_name"] == "Alpha" and row["success"] == "1" and row["pass_duration"] == "6"
    d = json.loads(run("primitives", str(pass_log), "--concept", "IN AWAY", "--each", "--json").stdout)
    assert d["concept"] == "IN AWAY" and d["variables"] == 66


def test_unknown_concept_is_a_clean_error(pass_log):
    p = run("primitives", str(pass_log), "--concept", "ATTACK", check=False)
    assert p.returncode == 2 and "unknown concept 'ATTACK'" in p.stderr
