"""`matchlab game ...` as users run it (one subprocess per command, small settings)."""

import json
import subprocess
import sys


def run(*args):
    p = subprocess.run([sys.executable, "-m", "matchlab", "game", *args], capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_stpg_single_game_and_tournament_json():
    d = json.loads(run("stpg", "--home", "cooperative", "--away", "stationary", "--seed", "1",
                       "--json"))
    assert d["home"] == "Cooperative" and d["winner"] == 0 and d["end_tick"] == 100
    t = json.loads(run("stpg", "--tournament", "--games", "1", "--strategies",
                       "Stationary,Mark,Cooperative", "--ticks", "20", "--json"))
    assert t["strategies"] == ["Stationary", "Mark", "Cooperative"]
    assert len(t["wins"]) == 3 and t["areas_pct"][0][0] is None
    assert sum(t["totals"]) + sum(map(sum, t["draws"])) // 2 == 3


def test_voronoi_series_json():
    d = json.loads(run("voronoi", "--strategy", "one-on-one", "--games", "5", "--seed", "0",
                       "--json"))
    assert d["strategy"] == "One-on-one" and d["wins"] == 5
    assert sum(d["histogram"]["counts"]) == 5 and 50 < d["median_pct"] < 100


def test_voronoi_rounds_json_and_bad_name():
    d = json.loads(run("voronoi-rounds", "--home", "Mix", "--away", "Radius", "--rounds", "3",
                       "--games", "1", "--json"))
    assert d["strategies"] == ["Mix"] and len(d["mean_pct_by_round"][0]) == 4
    p = subprocess.run([sys.executable, "-m", "matchlab", "game", "voronoi", "--strategy",
                        "nonsense", "--json"], capture_output=True, text=True)
    assert p.returncode == 2 and "unknown Voronoi-game strategy" in p.stderr
