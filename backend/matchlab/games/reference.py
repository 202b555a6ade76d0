"""The thesis's published results for the spatial games, to compare ours against (not used to
compute anything). Tables 3.3 and 3.4 (Space-Time Possession Game) and Table 3.5 (one-round
Voronoi game) of J. A. Law (2007)."""

from __future__ import annotations

# Table 3.3 "Total" column: games won by each home strategy over its 90 games.
TABLE_3_3_TOTAL_WINS = {
    "Stationary": 2, "Random": 28, "Avoid": 43, "Mark": 53, "Advanced Mark": 42, "Reinforce": 21,
    "Grow": 56, "Greedy": 54, "Team Grow": 72, "Cooperative": 80,
}

# Table 3.4 "Average" column: average area held by each home strategy, % of the grid.
TABLE_3_4_AVERAGE_AREA = {
    "Stationary": 34.57, "Random": 36.36, "Avoid": 42.54, "Mark": 46.60, "Advanced Mark": 44.98,
    "Reinforce": 36.29, "Grow": 46.24, "Greedy": 47.21, "Team Grow": 60.48, "Cooperative": 62.70,
}

# Table 3.5: wins / mean % / median % over 100 seeded games, home placing second.
TABLE_3_5 = {
    "Random": (57, 51.9, 51.1),
    "Optimal": (100, 78.1, 77.9),
    "One-on-one": (100, 77.4, 77.7),
    "Two-on-one": (100, 73.9, 73.6),
    "Radius": (88, 60.3, 59.5),
    "Overlap": (81, 58.6, 59.7),
    "Exclusive Radius": (78, 56.3, 54.9),
    "Exclusive Overlap": (72, 55.2, 54.2),
    "Vertices": (5, 36.6, 35.9),
    "Grid": (73, 53.9, 53.2),
}
