"""The 66 variables of thesis Table 4.4, used for WINNING STRATEGY and the eight plays
(§4.4-§4.6). Aliases x1..x66 follow the table; Table 4.5's averages fixed the readings below.

"Player turns" are (frame, player) pairs of the home team, so x7-x9 are percentages of the
home players' time. x22-x54 count home players closer to a point (the ball, the home goal
centre, the away goal centre) than the k-th closest opponent to that point, k = 1..11, averaged
over frames (Table 4.5: x22 = 0.69 ... x32 = 10.24; x43 ≈ 11 is "closer to the home goal than
the furthest opponent", §4.4). x55-x66 are percentages of opponent player-turns marked by
exactly j = 0..11 home players (§4.4 reads x59 as "4 home players team up to mark an opponent");
the thirteen add up to 100. Possession (x3, x5) is *ownership*: whose ball it is, including
while it travels between players (:mod:`matchlab.events.possession`), which is why x3 averages
exactly 50 % over the teams of a match.
"""

from __future__ import annotations

from matchlab.concepts.catalogue import build, regions
from matchlab.concepts.catalogue.frames import MAX_RANK
from matchlab.concepts.catalogue.spec import TeamSize, Variable

VERSION = "strategy-1"

_TARGETS = (
    ("ball", "closer_ball", "ball", 22),
    ("home_goal", "closer_home_goal", "home goal", 33),
    ("away_goal", "closer_away_goal", "opponent goal", 44),
)

_ORD = {1: "closest", 2: "2nd closest", 3: "3rd closest"}


def ordinal(k: int) -> str:
    return _ORD.get(k, f"{k}th closest")


def _v(alias, name, description, units, aggregate, controllable, compute, *, size=None, region=None, columns=()):
    return Variable(name=name, alias=alias, description=description, units=units, aggregate=aggregate,
                    controllable=controllable, compute=compute, team_size=size or TeamSize(),
                    region=region, source=f"Table 4.4 {alias}", columns=tuple(columns))


def relational(target: str, column: str, words: str, first_alias: int, *, alias_prefix="x", source="Table 4.4"):
    """The eleven "closer to <target> than the k-th opponent" variables of one target."""
    out = []
    for k in range(1, MAX_RANK + 1):
        alias = f"{alias_prefix}{first_alias + k - 1}"
        out.append(Variable(
            name=f"closer_to_{target}_than_opponent_{k}", alias=alias,
            description=f"Home players closer to the {words} than the {ordinal(k)} opponent (mean over frames)",
            units="players", aggregate="mean", controllable=True, compute=build.mean(column, "home", k - 1),
            team_size=TeamSize(counts="home", rank_of="opponent", rank=k),
            region=regions.closer_than_kth_opponent(target, k), source=f"{source} {alias}", columns=(column,)))
    return out


def _marking() -> list[Variable]:
    out = [_v("x55", "opponents_unmarked_pct", "Percentage of opponent player turns spent unmarked by home players",
              "%", "ratio", True, build.ratio("_marked_0", "n_opp_present", "home"),
              size=TeamSize(rank_of="home", rank=0), region=regions.marking_zone, columns=("marked_hist",))]
    for j in range(1, MAX_RANK + 1):
        alias = f"x{55 + j}"
        out.append(_v(alias, f"opponents_marked_{j}_on_1_pct",
                      f"Percentage of opponent player turns spent in a {j}-on-one marking configuration "
                      f"(marked by exactly {j} home player{'s' if j > 1 else ''})",
                      "%", "ratio", True, build.ratio(f"_marked_{j}", "n_opp_present", "home"),
                      size=TeamSize(rank_of="home", rank=j), region=regions.marking_zone, columns=("marked_hist",)))
    return out


def strategy_variables() -> tuple[Variable, ...]:
    v = [
        _v("x1", "match_frames", "Match duration in frames (every frame of the log)", "frames", "match", False,
           build.at("match_frames", "start", "home"), columns=("match_frames",)),
        _v("x2", "primitive_frames", "Duration of primitive in frames", "frames", "frames", False, build.frames),
        _v("x3", "possession_pct", "Percentage of primitive spent in possession of the ball (ownership, of the "
           "frames someone owns it)", "%", "ratio", False, build.ratio("owned_home", "owned", "home"),
           columns=("owned_home", "owned")),
        _v("x4", "passes", "Number of passes made in the duration of the primitive (both teams)", "passes",
           "count", False, build.count("pass_any", "home"), columns=("pass_any",)),
        _v("x5", "passing_pct_of_ownership", "Percentage of home ball ownership time spent passing", "%", "ratio",
           False, build.ratio("owned_home_passing", "owned_home", "home"), columns=("owned_home_passing",)),
        _v("x6", "ball_home_half_pct", "Percentage of the primitive played with the ball in the home half", "%",
           "percent", False, build.percent("ball_home_half", "home"), region=regions.home_half,
           columns=("ball_home_half",)),
        _v("x7", "goal_side_of_ball_pct", "Percentage of player turns spent closer to the home goal than the ball",
           "%", "ratio", True, build.ratio("n_goal_side", "n_present", "home"), region=regions.goal_side_of_ball,
           columns=("n_goal_side", "n_present")),
        _v("x8", "behind_ball_pct", "Percentage of player turns spent further from the away goal than the ball",
           "%", "ratio", True, build.ratio("n_behind_ball", "n_present", "home"), region=regions.behind_ball,
           columns=("n_behind_ball", "n_present")),
        _v("x9", "goal_triangle_pct", "Percentage of player turns spent inside the triangle formed by the ball and "
           "home goal posts", "%", "ratio", True, build.ratio("n_goal_triangle", "n_present", "home"),
           region=regions.goal_triangle, columns=("n_goal_triangle", "n_present")),
        _v("x10", "team_area_pct", "Average area owned by the home team (% of the pitch)", "%", "mean", True,
           build.mean("team_area_pct", "home"), columns=("team_area_pct",)),
        _v("x11", "player_area_std_pct", "Standard deviation of player areas as a percentage of total area", "%",
           "mean", True, build.mean("area_std_pct", "home"), columns=("area_std_pct",)),
        _v("x12", "neighbours_std", "Standard deviation in number of neighbours", "players", "mean", True,
           build.mean("nbr_std", "home"), columns=("nbr_std",)),
        _v("x13", "pass_success_pct", "Percentage of passes which were successful", "%", "ratio", False,
           build.ratio("pass_home_success", "pass_home", "home"), columns=("pass_home_success", "pass_home")),
        _v("x14", "opponent_pass_failure_pct", "Percentage of opponent passes which were unsuccessful", "%",
           "ratio", False, build.ratio("pass_opp_failed", "pass_opp", "home"), columns=("pass_opp_failed", "pass_opp")),
        _v("x15", "home_passes", "Number of home passes", "passes", "count", False, build.count("pass_home", "home"),
           columns=("pass_home",)),
        _v("x16", "shots", "Number of shots at the opponent's goal", "shots", "count", False,
           build.count("shot_home", "home"), columns=("shot_home",)),
        _v("x17", "shot_conversion_pct", "Percentage of shots becoming goals", "%", "ratio", False,
           build.ratio("shot_home_scored", "shot_home", "home"), columns=("shot_home_scored", "shot_home")),
        _v("x18", "opponent_neighbours_std", "Standard deviation of number of neighbours on the opposing team",
           "players", "mean", True, build.mean("nbr_opp_std", "home"), columns=("nbr_opp_std",)),
        _v("x19", "neighbours_mean", "Average number of neighbours", "players", "mean", True,
           build.mean("nbr_mean", "home"), columns=("nbr_mean",)),
        _v("x20", "opponent_neighbours_mean", "Average number of opponent neighbours", "players", "mean", True,
           build.mean("nbr_opp_mean", "home"), columns=("nbr_opp_mean",)),
        _v("x21", "largest_team_tree", "Number of players on the largest segment of the team tree", "players",
           "mean", True, build.mean("largest_tree", "home"), size=TeamSize(counts="home"), columns=("largest_tree",)),
    ]
    for target, col, words, first in _TARGETS:
        v += relational(target, col, words, first)
    v += _marking()
    return tuple(v)
