"""Simulated matches: deterministic logs that the existing analysis reads like any tracking log."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.events import detect_events
from matchlab.io import read_match
from matchlab.io.tracking import write_tracking
from matchlab.robots.errors import RobotsError
from matchlab.sim.match import MatchConfig, run_match
from matchlab.teams import TargetTeam


@pytest.fixture(scope="module")
def three_minutes(tmp_path_factory):
    """A 3-minute role v role match written as tracking JSON Lines and read back."""
    path = tmp_path_factory.mktemp("sim") / "m.jsonl"
    m = run_match(MatchConfig(minutes=3, seed=1))
    write_tracking(m, path, {"sim": m.meta.params["sim"]})
    return m, path


def test_same_seed_same_bytes_other_seed_other_bytes(tmp_path):
    paths = []
    for i, seed in enumerate((5, 5, 6)):
        m = run_match(MatchConfig(minutes=0.4, seed=seed))
        paths.append(tmp_path / f"{i}.jsonl")
        write_tracking(m, paths[-1])
    a, b, c = (p.read_bytes() for p in paths)
    assert a == b and a != c and len(a) > 100_000


def test_the_log_reads_back_as_the_match_it_was(three_minutes):
    m, path = three_minutes
    r = read_match(path)
    assert r.meta.format == "tracking-jsonl" and r.meta.league == "mirosot"
    assert r.n_frames == m.n_frames == round(3 * 60 / 0.032) + 1
    assert r.meta.frame_rate_hz == pytest.approx(31.25)
    assert np.nanmax(np.abs(r.players - m.players)) < 1e-5
    assert r.meta.final_score == m.meta.final_score
    assert r.meta.params["sim"]["seed"] == 1
    assert r.meta.constants.extra["ball_decay"] == pytest.approx(np.exp(-0.45 * 0.032), abs=1e-6)


def test_events_find_the_referees_goals_and_passes(three_minutes):
    _, path = three_minutes
    m = read_match(path)
    ev = detect_events(m)
    assert ev.touches.source == "inferred"
    goals = [ev.team_summary(t)["goals"] for t in (0, 1)]
    assert goals == list(m.meta.final_score) and sum(goals) >= 1
    assert len(ev.passes) >= 10 and int(ev.passes.success.sum()) >= 3
    assert len(ev.set_plays) >= 1 + sum(goals)  # the first kick-off, one after each goal, half time
    kinds = {m.playmode_names[i] for i in np.unique(m.playmode)}
    assert {"kick_off_l", "play_on", "time_over"} <= kinds


def test_target_team_drives_robots_to_a_function_of_the_snapshot():
    spots = np.array([[-0.9, -0.6], [-0.9, -0.2], [-0.9, 0.2], [-0.9, 0.6], [-0.5, 0.0]])
    seen = []

    def targets(snap):
        seen.append(snap)
        return spots

    m = run_match(MatchConfig(minutes=0.2, seed=0, away="stationary"), home=TargetTeam(targets, name="spots"))
    assert m.meta.team_names == ("spots", "stationary")
    assert np.abs(m.players[-1, 0] - spots).max() < 0.03
    s = seen[0]
    assert s.own.shape == (5, 3) and s.side == 0 and s.mode == "kick_off" and s.ours is True


def test_a_broken_target_function_stops_its_robots_and_is_counted():
    team = TargetTeam(lambda snap: 1 / 0)
    m = run_match(MatchConfig(minutes=0.1, seed=0, away="stationary"), home=team)
    assert team.errors == m.n_frames - 1 and "ZeroDivisionError" in team.last_error
    assert np.abs(m.player_vel[:, 0]).max() < 1e-9  # never moved (the referee placed them at half time)


def test_the_right_team_sees_itself_attacking_plus_x():
    got = []
    m = run_match(MatchConfig(minutes=0.05, seed=0, home="stationary"),
                  away=TargetTeam(lambda s: got.append(s) or s.own[:, :2], name="mirror"))
    s = got[0]
    assert s.side == 1 and s.ours is False
    # the right team's keeper stands at its goal, x = +1.05 on the field, -1.05 in its own frame
    assert s.own[0, 0] == pytest.approx(-1.05, abs=0.02) and m.players[0, 1, 0, 0] == pytest.approx(1.05)


@pytest.mark.parametrize("cfg, message", [
    (MatchConfig(minutes=-1), "minutes"),
    (MatchConfig(minutes=0), "minutes"),
    (MatchConfig(robots=0), "1 to 5 robots"),
    (MatchConfig(robots=6), "1 to 5 robots"),
    (MatchConfig(home="dream-team"), "unknown team"),
    (MatchConfig(league="rugby"), "unknown league"),
    (MatchConfig(drop_rate=1.0), "drop_rate"),
])
def test_impossible_settings_are_refused(cfg, message):
    with pytest.raises(RobotsError, match=message):
        run_match(cfg)


def test_a_paced_match_sleeps_one_frame_at_a_time():
    from matchlab.robots.clock import ManualClock

    clock = ManualClock(100.0)
    m = run_match(MatchConfig(minutes=0.05, seed=0, home="stationary", away="stationary"), clock=clock)
    assert clock.now() == pytest.approx(100.0 + (m.n_frames - 1) * 0.032)
