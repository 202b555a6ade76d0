"""Team space: bounded Voronoi player space, its Delaunay structure, relational counts and the
spatial match report (thesis chapter 3, §3.2-3.4; variables of Tables 4.4 and 4.14)."""

from matchlab.spatial.relations import (
    Marking,
    ahead_of_ball,
    behind_ball,
    closer_than_kth_opponent,
    closer_to_ball,
    closer_to_goal,
    closer_to_player,
    in_goal_triangle,
    marking,
)
from matchlab.spatial.report import SpatialReport, included_frames, lagged_correlation, spatial_report
from matchlab.spatial.structure import (
    TeamSpace,
    TeamTree,
    mst_length,
    neighbour_counts,
    team_mst_length,
    team_space,
    team_tree,
)
from matchlab.spatial.voronoi import Diagram, cell_areas, cell_polygons, diagram, team_cell_areas, team_share
from matchlab.spatial.weighted import WeightedSpace, projected_positions, weighted_space

__all__ = [
    "cell_areas", "cell_polygons", "diagram", "Diagram", "team_cell_areas", "team_share",
    "team_space", "TeamSpace", "neighbour_counts", "team_tree", "TeamTree", "mst_length",
    "team_mst_length",
    "closer_than_kth_opponent", "closer_to_ball", "closer_to_goal", "closer_to_player",
    "in_goal_triangle", "behind_ball", "ahead_of_ball", "marking", "Marking",
    "spatial_report", "SpatialReport", "included_frames", "lagged_correlation",
    "weighted_space", "WeightedSpace", "projected_positions",
]
