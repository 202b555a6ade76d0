"""The built-in strategies are Tables 5.1-5.3 of the thesis; the representative valid in a frame
is chosen by the ball's half (Listing 5.1); variables that cannot be rebuilt are refused."""

from __future__ import annotations

import pytest

from matchlab.control import builtin, builtin_strategies
from matchlab.control.variables import CHAPTER5, play_variable, rebuildable
from matchlab.errors import AnalysisError

# Table 5.3, (relation, robots) per chapter-5 label; x28 in IN HOME is 0 for representatives 1
# and 5, 1 for representative 4.
TABLE_5_3 = {
    "IN HOME": {"x8": (">", 3), "x9": ("<", 2), "x10": (">", 1), "x30": ("<", 4), "x32": ("=", 5),
                "x37": ("=", 5), "x38": ("=", 0), "x41": ("<", 2)},
    "IN AWAY": {"x8": (">", 3), "x9": ("<", 2), "x28": ("<", 1), "x29": ("<", 1), "x30": ("<", 2),
                "x31": ("<", 3), "x32": ("<", 4), "x37": ("=", 5), "x41": (">", 2)},
}

# Table 5.1, the variables of each representative.
TABLE_5_1 = {
    1: ("x8 x9 x28 x32 x37 x38", "x28 x29 x30 x31 x37"),
    2: ("x8 x9 x10 x32 x37 x38", "x28 x29 x30 x31 x32 x37"),
    3: ("x8 x9 x10 x32 x37 x38 x41", "x8 x9 x28 x29 x30 x31 x37"),
    4: ("x8 x9 x28 x30 x32 x37 x38", "x8 x9 x28 x29 x30 x31 x32 x37"),
    5: ("x8 x9 x10 x28 x32 x37 x38", "x28 x29 x30 x31 x32 x37 x41"),
}


@pytest.mark.parametrize("number", [1, 2, 3, 4, 5])
def test_builtin_strategy_is_table_5_1_with_table_5_3_integers(number):
    s = builtin(number)
    home, away = TABLE_5_1[number]
    assert s.play("IN HOME").labels == tuple(home.split())
    assert s.play("IN AWAY").labels == tuple(away.split())
    for play in ("IN HOME", "IN AWAY"):
        for r in s.play(play).requirements:
            expected = TABLE_5_3[play].get(r.label)
            if play == "IN HOME" and r.label == "x28":
                expected = ("<", 1 if number == 4 else 0)
            assert (r.relation, r.robots) == expected, (number, play, r.label)


def test_table_5_2_percentages_become_robots_of_the_team():
    rep = builtin(3).play("IN HOME")
    by = {r.label: r for r in rep.requirements}
    # x8 > 63.33 % of player turns of 5 robots = 3.17 robots (Table 5.2 -> 5.3)
    assert by["x8"].value == pytest.approx(3.1665) and by["x8"].variable.kind == "percent"
    assert by["x32"].value == pytest.approx(4.99) and by["x32"].variable.kind == "count"
    assert rep.rectangle_number == 28 and builtin(3).play("IN AWAY").rectangle_number == 35


def test_chapter5_labels_map_onto_the_catalogue():
    assert CHAPTER5["x8"] == "goal_side_of_ball_pct"  # Table 4.4 x7
    assert CHAPTER5["x10"] == "goal_triangle_pct"  # Table 4.4 x9
    assert CHAPTER5["x28"] == "closer_to_ball_than_opponent_1"
    assert CHAPTER5["x37"] == "closer_to_home_goal_than_opponent_5"
    assert CHAPTER5["x41"] == "closer_to_away_goal_than_opponent_4"
    assert play_variable("x22").name == "closer_to_ball_than_opponent_1"  # aliases work too


def test_listing_5_1_picks_the_representative_of_the_balls_half():
    s = builtin(2)
    assert s.select(-0.3, 0).play == "IN HOME"
    assert s.select(0.0, 0).play == "IN HOME"  # the halfway line is home (as in the measurement)
    assert s.select(0.01, 0).play == "IN AWAY"
    assert s.select(0.3, 1).play == "IN HOME"  # team 1 defends the right goal
    assert len(builtin_strategies()) == 5


def test_unknown_strategy_and_unrebuildable_variables_are_refused():
    with pytest.raises(AnalysisError, match="built-in strategies are 1-5"):
        builtin(6)
    with pytest.raises(AnalysisError, match="purely observable"):
        play_variable("x17")  # shots becoming goals
    with pytest.raises(AnalysisError, match="not a count of robots inside one region"):
        play_variable("x10")  # team area: controllable, but not by placing robots in a region
    with pytest.raises(AnalysisError, match="unknown variable"):
        play_variable("x999")
    assert rebuildable("x7") and not rebuildable("x4")
