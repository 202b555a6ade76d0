"""The pass-level catalogue: 100 variables for the PASS concept (thesis §4.7, Table 4.14).

Every variable is computed the same way whatever the pass's outcome: a variable measured on
different players for the two classes separates them by construction, and a classifier built
on it learns the label, not the play (:mod:`matchlab.concepts.classify.leakage` screens for
that). The thesis's wording, and how each variable reads it:

- "A pass is defined as the sequence of a ball leaving one player and arriving at another. It is
  successful if the receiving player is on the same team as the passer" (§4.3.4): that is the
  label (the primitive's ``success``). No variable reads who got the ball.
- "the receiving player" (x73, x76, x89 of Table 4.14; x17-x22, x74-x79 here) is the **intended
  receiver**: the passer's team-mate the kick sent the ball to, read from the state at the kick
  (:mod:`matchlab.concepts.measure.intended`). Who got the ball is the outcome itself (for a
  failed pass an opponent), so a variable about him would count other sides' players for each
  class.
- x89 "players closer to the receiving player than the 10th closest opponent" (x80-x90: k =
  1..11): the home players but the intended receiver against every opponent on the pitch, the
  same sides for every pass. (With the player who got the ball taken out of his own side, a
  failed pass has ten opponents left and "the 11th" exists for successful passes only.)
- "Some variables are measured and averaged over the pass duration" ("mean", "percent",
  "ratio"): averaged over the ball's flight, from the kick to the frame before "it is received by
  another player" (§4.7), which is when the ball first comes within the kickable distance of a
  player other than the passer, whoever he is (or the arrival, when sooner). From then on the
  player at the ball is the one who received it, often for a few frames before the kick that
  the log's arrival marks (1.8 frames on the shared logs).
- "whilst others are measured purely at the moment the ball is kicked, or received" (§4.7):
  "start" variables at the kick; "end" variables at the arrival, kept because the concept
  names them, and marked ``outcome_side`` in the catalogue with x1, the duration, which ends at
  the arrival too. x99, home players closer to the ball than the closest opponent at the
  arrival, is the receiver himself (1 or more for a completed pass, 0 for an intercepted one):
  marked ``reveals_outcome`` and left out of classification.
- "Home" is the passer's team and the opponents all players of the other team on the pitch (an
  absent one is infinitely far, as in Table 4.4's counts), for both classes alike.

The eight variables of Table 4.14 keep their numbers: x1 duration, x27 players closer to the
ball than the closest opponent (x27-x37: k = 1..11), x40, x41, x47 players closer to the home
goal than the 3rd, 4th, 10th opponent (x38-x48: k = 1..11), x73 opponents in spaces neighbouring
the receiver, x76 area of the receiver's cell, x89 players closer to the receiver than the 10th
opponent (x80-x90: k = 1..11). The rest, numbered here, describe the pass itself (x2-x8), the
passer at the kick (x9-x16), the receiver at the arrival (x17-x22), the passing lane (x23-x25),
the ball's side of the space (x26), closeness to the away goal (x49-x59), the team's shape
during the pass (x60-x72), the receiver (x74-x79) and the passer (x91-x94) during the pass, the
ball's remaining path (x95-x97) and the contest for the ball (x98-x100).
"""

from __future__ import annotations

import numpy as np

from matchlab import spatial
from matchlab.concepts.catalogue import build, regions
from matchlab.concepts.catalogue.batch import Batch
from matchlab.concepts.catalogue.counts import ranks
from matchlab.concepts.catalogue.frames import MAX_RANK
from matchlab.concepts.catalogue.geometry import attack_sign, lane_radius, point_segment_distance
from matchlab.concepts.catalogue.spec import TeamSize, Variable
from matchlab.concepts.catalogue.strategy import ordinal

VERSION = "pass-3"

HOME = TeamSize(counts="home")
OPP = TeamSize(counts="opponent")


def _flight_frames(b: Batch) -> np.ndarray:
    """(P,) frames of each pass's flight: from the kick to the frame before the ball first comes
    within the kickable distance of a player other than the passer (it is received then, whoever
    he is), at most all but the arrival, at least the kick (module docstring)."""
    rows, prim = b.rows()
    t = b.table
    d = np.linalg.norm(t.players[rows] - t.ball[rows][:, None, None, :], axis=-1)  # (R, 2, N)
    pt, ps = b.role("passer_team")[prim], b.role("passer")[prim]
    d[np.arange(rows.size), np.maximum(pt, 0), np.maximum(ps, 0)] = np.inf
    with np.errstate(invalid="ignore"):
        reach = np.nanmin(d.reshape(rows.size, -1), axis=1, initial=np.inf) <= t.match.meta.constants.kickable_distance
    start = np.r_[0, np.cumsum(b.n_frames.astype(np.int64))[:-1]]
    at = np.arange(rows.size) - start[prim]  # frame index within the pass
    keep = np.maximum(b.n_frames.astype(np.int64) - 1, 1)
    hit = reach & (at >= 1)  # the kick frame's own neighbours do not end the flight
    np.minimum.at(keep, prim[hit], at[hit])
    return keep


def _during(compute):
    """Measure over the ball's flight (:func:`_flight_frames`; module docstring)."""
    def flight(b: Batch) -> np.ndarray:
        return compute(b.memo("flight", lambda: b.head(_flight_frames(b))))

    return flight


def _v(alias, name, description, units, aggregate, controllable, compute, *, size=None, region=None,
       columns=(), table="pass table", reveals_outcome=False):
    if aggregate in ("mean", "percent", "ratio"):
        compute = _during(compute)
    return Variable(name=name, alias=alias, description=description, units=units, aggregate=aggregate,
                    controllable=controllable, compute=compute, team_size=size or TeamSize(), region=region,
                    source=f"{table} {alias}", columns=tuple(columns), reveals_outcome=reveals_outcome,
                    outcome_side=aggregate in ("end", "frames"))


# -- custom measurements ---------------------------------------------------------------------

def _duration(b: Batch) -> np.ndarray:
    return b.n_frames - 1.0


def _ball(b: Batch, where: str) -> np.ndarray:
    return b.table.ball[b.first_pos if where == "start" else b.last_pos]


def _length(b: Batch) -> np.ndarray:
    return np.linalg.norm(_ball(b, "end") - _ball(b, "start"), axis=1)


def _kick_speed(b: Batch) -> np.ndarray:
    """Ball speed in the first frame after the kick (m/s)."""
    v = b.table.get("ball_speed")[:, 0]
    return v[np.minimum(b.first_pos + 1, b.last_pos)]


def _progress(b: Batch) -> np.ndarray:
    return attack_sign(b.team) * (_ball(b, "end")[:, 0] - _ball(b, "start")[:, 0])


def _ball_x(where: str):
    def compute(b: Batch) -> np.ndarray:
        return attack_sign(b.team) * _ball(b, where)[:, 0]

    return compute


def _ball_abs_y(where: str):
    def compute(b: Batch) -> np.ndarray:
        return np.abs(_ball(b, where)[:, 1])

    return compute


# The players a variable is about, as (team key, slot key) of Batch: the receiver is the
# intended receiver, a team-mate of the passer (module docstring)
KEYS = {"passer": ("passer_team", "passer"), "receiver": ("passer_team", "intended")}


def _slots(b: Batch, role: str) -> tuple[np.ndarray, np.ndarray]:
    """(P,) team and (P,) slot of the passer or the (intended) receiver; -1 where unknown."""
    t, s = KEYS[role]
    return b.role(t), b.role(s)


def _player_at(b: Batch, pos: np.ndarray, role: str) -> np.ndarray:
    """(P, 2) position of the passer/receiver at table rows ``pos`` (NaN where unknown)."""
    t, s = _slots(b, role)
    out = b.table.players[pos, np.maximum(t, 0), np.maximum(s, 0)]
    return np.where(((t >= 0) & (s >= 0))[:, None], out, np.nan)


def _passer_receiver_distance(b: Batch) -> np.ndarray:
    return np.linalg.norm(_player_at(b, b.first_pos, "passer") - _player_at(b, b.first_pos, "receiver"), axis=1)


def _receiver_ball_distance(b: Batch) -> np.ndarray:
    return np.linalg.norm(_player_at(b, b.first_pos, "receiver") - _ball(b, "start"), axis=1)


def _lane_counts(b: Batch, who: str, reduce: str) -> np.ndarray:
    """At the kick: players of ``who`` within the lane radius of the passer-receiver segment
    (passer and receiver themselves left out), or the closest opponent's distance to it."""
    pos = b.first_pos
    a, c = _player_at(b, pos, "passer"), _player_at(b, pos, "receiver")
    team = b.team if who == "home" else 1 - b.team
    pl = b.table.players[pos, team]  # (P, N, 2)
    d = point_segment_distance(pl, a[:, None, :], c[:, None, :])
    ends = (np.linalg.norm(pl - a[:, None, :], axis=-1) == 0) | (np.linalg.norm(pl - c[:, None, :], axis=-1) == 0)
    d = np.where(ends | np.isnan(d), np.inf, d)
    if reduce == "min":
        m = d.min(axis=1)
        return np.where(np.isfinite(m), m, np.nan)
    return (d <= lane_radius(b.table.pitch)).sum(axis=1).astype(np.float64)


def _lane(who: str, reduce: str = "count"):
    def compute(b: Batch) -> np.ndarray:
        return _lane_counts(b, who, reduce)

    return compute


def _path(who: str):
    """Mean over the pass of players of ``who`` within the lane radius of the ball-receiver
    segment (the receiver left out)."""

    def compute(b: Batch) -> np.ndarray:
        rows, prim = b.rows()
        t = b.table
        rt, rs = (k[prim] for k in _slots(b, "receiver"))
        rec = t.players[rows, np.maximum(rt, 0), np.maximum(rs, 0)]
        rec[rs < 0] = np.nan
        ball = t.ball[rows]
        team = b.team[prim] if who == "home" else 1 - b.team[prim]
        pl = t.players[rows, team]  # (R, N, 2)
        d = point_segment_distance(pl, ball[:, None, :], rec[:, None, :])
        is_rec = np.linalg.norm(pl - rec[:, None, :], axis=-1) == 0
        n = ((d <= lane_radius(t.pitch)) & ~is_rec).sum(axis=1).astype(np.float64)
        return b.reduce_mean(n, prim)

    return compute


def _receiver_counts(b: Batch) -> np.ndarray:
    """(P, K) mean over each pass of the home players (the receiver left out) closer to the
    receiver than the k-th closest opponent, k = 1..11.

    The receiver is the intended one, a home player, so every pass counts the same sides: the
    other home players against every opponent on the pitch (with the player who got the ball,
    a failed pass's receiver would be an opponent taken out of his side, leaving no 11th opponent).

    Computed on the pass's own frames only, in one call of
    :func:`matchlab.spatial.closer_than_kth_opponent` over every (pass, frame) row.
    """
    rows, prim = b.rows()
    t = b.table
    rt, rs = (k[prim] for k in _slots(b, "receiver"))
    known = rs >= 0
    rt, rs = np.maximum(rt, 0), np.maximum(rs, 0)
    R = rows.size
    players = t.players[rows].copy()
    target = players[np.arange(R), rt, rs].copy()
    target[~known] = np.nan
    players[np.arange(R), rt, rs] = np.nan  # the receiver is neither a home player nor an opponent
    present = ~np.isnan(players[..., 0])
    counts = ranks(spatial.closer_than_kth_opponent(players, target), present)  # (R, 2, K)
    home = counts[np.arange(R), b.team[prim]].astype(np.float64)  # (R, K)
    home[np.isnan(target[:, 0])] = np.nan
    return np.stack([b.reduce_mean(home[:, k], prim) for k in range(MAX_RANK)], axis=1)


def _closer_to_receiver(k: int):
    def compute(b: Batch) -> np.ndarray:
        return b.memo("receiver_counts", lambda: _receiver_counts(b))[:, k - 1]

    return compute


def _opponents_nearer_receiver_than_ball(b: Batch) -> np.ndarray:
    """Mean over the pass of opponents closer to the receiver than the ball is."""
    rows, prim = b.rows()
    t = b.table
    rt, rs = (k[prim] for k in _slots(b, "receiver"))
    rec = t.players[rows, np.maximum(rt, 0), np.maximum(rs, 0)]
    rec[rs < 0] = np.nan
    opp = t.players[rows, 1 - b.team[prim]]
    d_ball = np.linalg.norm(t.ball[rows] - rec, axis=1)
    d = np.linalg.norm(opp - rec[:, None, :], axis=-1)
    n = ((d < d_ball[:, None]) & (d > 0)).sum(axis=1).astype(np.float64)
    return b.reduce_mean(n, prim)


# -- the catalogue ------------------------------------------------------------------------------

def _relational(target: str, column: str, words: str, first: int, keys: tuple, *, table: str):
    out = []
    for k in range(1, MAX_RANK + 1):
        alias = f"x{first + k - 1}"
        out.append(_v(alias, f"closer_to_{target}_than_opponent_{k}",
                      f"Home players closer to the {words} than the {ordinal(k)} opponent (mean over the pass)",
                      "players", "mean", True, build.mean(column, *keys, k - 1),
                      size=TeamSize(counts="home", rank_of="opponent", rank=k),
                      region=regions.closer_than_kth_opponent(target, k), columns=(column,), table=table))
    return out


def _role_vars(role: str, first: int, where: str) -> list[Variable]:
    """Six structure variables of the passer (at the kick) or receiver (at the arrival)."""
    keys = KEYS[role]
    when = "at the kick" if where == "start" else "at the arrival"
    return [
        _v(f"x{first}", f"{role}_area_{where}", f"Area controlled by the {role} {when}", "m²", where, True,
           build.at("area", where, *keys), columns=("area",)),
        _v(f"x{first + 1}", f"{role}_neighbours_{where}", f"Players in spaces neighbouring the {role} {when}",
           "players", where, True, build.at("nbr_all", where, *keys), columns=("nbr_all",)),
        _v(f"x{first + 2}", f"{role}_opponent_neighbours_{where}",
           f"Opponents of the {role} in spaces neighbouring his {when}", "players", where, True,
           build.at("nbr_opp", where, *keys), size=OPP, columns=("nbr_opp",)),
        _v(f"x{first + 3}", f"{role}_nearest_opponent_{where}",
           f"Distance from the {role} to his nearest opponent {when}",
           "m", where, True, build.at("nearest_opp", where, *keys), columns=("nearest_opp",)),
        _v(f"x{first + 4}", f"{role}_team_tree_{where}", f"Players on the {role}'s segment of his team tree {when}",
           "players", where, True, build.at("tree_size", where, *keys), size=HOME, columns=("tree_size",)),
        _v(f"x{first + 5}", f"{role}_opponents_near_{where}",
           f"Opponents of the {role} within the marking radius of him {when}", "players", where, True,
           build.at("opps_near", where, *keys), size=OPP, region=regions.near_player(role), columns=("opps_near",)),
    ]


def pass_variables() -> tuple[Variable, ...]:
    rec, pas = KEYS["receiver"], KEYS["passer"]
    v = [
        _v("x1", "pass_duration", "Duration (in frames) of the pass", "frames", "frames", False, _duration,
           table="Table 4.14"),
        _v("x2", "pass_length", "Distance the ball travelled from the kick to the arrival", "m", "end", True, _length),
        _v("x3", "kick_speed", "Ball speed just after the kick", "m/s", "start", True, _kick_speed,
           columns=("ball_speed",)),
        _v("x4", "forward_progress", "Ball's progress towards the opponent goal over the pass", "m", "end", True,
           _progress),
        _v("x5", "ball_start_x", "Ball's position along the pitch at the kick (towards the opponent goal)", "m",
           "start", False, _ball_x("start")),
        _v("x6", "ball_start_abs_y", "Ball's distance from the pitch's long axis at the kick", "m", "start", False,
           _ball_abs_y("start")),
        _v("x7", "ball_end_x", "Ball's position along the pitch at the arrival", "m", "end", True, _ball_x("end")),
        _v("x8", "ball_end_abs_y", "Ball's distance from the long axis at the arrival", "m", "end", True,
           _ball_abs_y("end")),
        _v("x9", "passer_receiver_distance", "Distance between passer and receiver at the kick", "m", "start", True,
           _passer_receiver_distance),
        _v("x10", "receiver_ball_distance", "Distance from the receiver to the ball at the kick", "m", "start", True,
           _receiver_ball_distance),
    ]
    v += _role_vars("passer", 11, "start")
    v += _role_vars("receiver", 17, "end")
    v += [
        _v("x23", "opponents_in_lane", "Opponents within the lane radius of the passer-receiver line at the kick",
           "players", "start", True, _lane("opponents"), size=OPP, region=regions.pass_lane),
        _v("x24", "home_in_lane", "Home players (not passer or receiver) in the passing lane at the kick",
           "players", "start", True, _lane("home"), size=HOME, region=regions.pass_lane),
        _v("x25", "lane_clearance", "Distance from the passing line to the closest opponent at the kick", "m",
           "start", True, _lane("opponents", "min")),
        _v("x26", "ball_in_home_space_pct", "Percentage of the pass with the ball inside a home player's space",
           "%", "percent", True, build.percent("ball_home_space", "home"), columns=("ball_home_space",)),
    ]
    v += _relational("ball", "closer_ball", "ball", 27, ("home",), table="Table 4.14")
    v += _relational("home_goal", "closer_home_goal", "home goal", 38, ("home",), table="Table 4.14")
    v += _relational("away_goal", "closer_away_goal", "opponent goal", 49, ("home",), table="pass table")
    v += [
        _v("x60", "team_area_pct", "Average area owned by the home team (% of the pitch)", "%", "mean", True,
           build.mean("team_area_pct", "home"), columns=("team_area_pct",)),
        _v("x61", "player_area_std_pct", "Standard deviation of home player areas (% of the pitch)", "%", "mean",
           True, build.mean("area_std_pct", "home"), columns=("area_std_pct",)),
        _v("x62", "neighbours_mean", "Average number of neighbours of a home player", "players", "mean", True,
           build.mean("nbr_mean", "home"), columns=("nbr_mean",)),
        _v("x63", "opponent_neighbours_mean", "Average number of opponent neighbours of a home player", "players",
           "mean", True, build.mean("nbr_opp_mean", "home"), columns=("nbr_opp_mean",)),
        _v("x64", "largest_team_tree", "Players on the largest segment of the home team tree", "players", "mean",
           True, build.mean("largest_tree", "home"), size=HOME, columns=("largest_tree",)),
        _v("x65", "goal_side_of_ball_pct", "Percentage of home player turns closer to the home goal than the ball",
           "%", "ratio", True, build.ratio("n_goal_side", "n_present", "home"), region=regions.goal_side_of_ball,
           columns=("n_goal_side",)),
        _v("x66", "behind_ball_pct", "Percentage of home player turns further from the away goal than the ball",
           "%", "ratio", True, build.ratio("n_behind_ball", "n_present", "home"), region=regions.behind_ball,
           columns=("n_behind_ball",)),
        _v("x67", "goal_triangle_pct", "Percentage of home player turns inside the triangle ball-home posts", "%",
           "ratio", True, build.ratio("n_goal_triangle", "n_present", "home"), region=regions.goal_triangle,
           columns=("n_goal_triangle",)),
        _v("x68", "opponents_unmarked_pct", "Percentage of opponent player turns not marked by a home player", "%",
           "ratio", True, build.ratio("_marked_0", "n_opp_present", "home"), region=regions.marking_zone,
           columns=("marked_hist",)),
        _v("x69", "home_marked_pct", "Percentage of home player turns marked by an opponent", "%", "ratio", True,
           build.ratio("n_marked", "n_present", "home"), columns=("n_marked",)),
        _v("x70", "opponents_goal_side_of_ball_pct",
           "Percentage of opponent player turns closer to their own goal than the ball", "%", "ratio", False,
           build.ratio("n_opp_goal_side", "n_opp_present", "home"), columns=("n_opp_goal_side",)),
        _v("x71", "ball_home_half_pct", "Percentage of the pass with the ball in the home half", "%", "percent",
           False, build.percent("ball_home_half", "home"), region=regions.home_half, columns=("ball_home_half",)),
        _v("x72", "ball_speed_mean", "Average ball speed during the pass", "m/s", "mean", False,
           build.mean("ball_speed", "home"), columns=("ball_speed",)),
        _v("x73", "receiver_opponent_neighbours", "Number of opponent players in spaces neighbouring the receiving "
           "player", "players", "mean", True, build.mean("nbr_opp", *rec), size=OPP, columns=("nbr_opp",),
           table="Table 4.14"),
        _v("x74", "receiver_team_neighbours", "Team mates of the receiver in spaces neighbouring his", "players",
           "mean", True, build.mean("nbr_team", *rec), size=HOME, columns=("nbr_team",)),
        _v("x75", "receiver_neighbours", "Players in spaces neighbouring the receiver", "players", "mean", True,
           build.mean("nbr_all", *rec), columns=("nbr_all",)),
        _v("x76", "receiver_area", "Area controlled by the receiving player", "m²", "mean", True,
           build.mean("area", *rec), columns=("area",), table="Table 4.14"),
        _v("x77", "receiver_nearest_opponent", "Distance from the receiver to his nearest opponent", "m", "mean",
           True, build.mean("nearest_opp", *rec), columns=("nearest_opp",)),
        _v("x78", "receiver_team_tree", "Players on the receiver's segment of his team tree", "players", "mean",
           True, build.mean("tree_size", *rec), size=HOME, columns=("tree_size",)),
        _v("x79", "receiver_opponents_near", "Opponents of the receiver within the marking radius of him",
           "players", "mean", True, build.mean("opps_near", *rec), size=OPP, region=regions.near_player("receiver"),
           columns=("opps_near",)),
    ]
    v += [_v(f"x{79 + k}", f"closer_to_receiver_than_opponent_{k}",
             f"Home players closer to the receiving player than the {ordinal(k)} opponent (mean over the pass)",
             "players", "mean", True, _closer_to_receiver(k), size=TeamSize(counts="home", rank_of="opponent", rank=k),
             region=regions.closer_than_kth_opponent("receiver", k), table="Table 4.14")
          for k in range(1, MAX_RANK + 1)]
    v += [
        _v("x91", "passer_opponent_neighbours", "Opponents in spaces neighbouring the passer", "players", "mean",
           True, build.mean("nbr_opp", *pas), size=OPP, columns=("nbr_opp",)),
        _v("x92", "passer_team_neighbours", "Team mates in spaces neighbouring the passer", "players", "mean", True,
           build.mean("nbr_team", *pas), size=HOME, columns=("nbr_team",)),
        _v("x93", "passer_area", "Area controlled by the passer", "m²", "mean", True, build.mean("area", *pas),
           columns=("area",)),
        _v("x94", "passer_nearest_opponent", "Distance from the passer to his nearest opponent", "m", "mean", True,
           build.mean("nearest_opp", *pas), columns=("nearest_opp",)),
        _v("x95", "opponents_in_ball_path", "Opponents within the lane radius of the ball-receiver line", "players",
           "mean", True, _path("opponents"), size=OPP, region=regions.ball_path),
        _v("x96", "home_in_ball_path", "Home players (not the receiver) within the lane radius of the "
           "ball-receiver line", "players", "mean", True, _path("home"), size=HOME, region=regions.ball_path),
        _v("x97", "opponents_nearer_receiver_than_ball", "Opponents closer to the receiver than the ball is",
           "players", "mean", True, _opponents_nearer_receiver_than_ball, size=OPP),
        _v("x98", "closer_to_ball_than_opponent_1_start", "Home players closer to the ball than the closest "
           "opponent, at the kick", "players", "start", True, build.at("closer_ball", "start", "home", 0),
           size=HOME, region=regions.closer_than_kth_opponent("ball", 1), columns=("closer_ball",)),
        _v("x99", "closer_to_ball_than_opponent_1_end", "Home players closer to the ball than the closest "
           "opponent, at the arrival", "players", "end", True, build.at("closer_ball", "end", "home", 0),
           size=HOME, region=regions.closer_than_kth_opponent("ball", 1), columns=("closer_ball",),
           # at the arrival the receiver is at the ball: a home player there means a completed pass
           reveals_outcome=True),
        _v("x100", "opponents_closer_to_ball_than_home_1", "Opponents closer to the ball than the closest home "
           "player", "players", "mean", False, build.mean("opp_closer_ball", "home"), size=OPP,
           columns=("opp_closer_ball",)),
    ]
    return tuple(v)
