"""Team colours: what a log says, else the league's custom (robot leagues play blue against
yellow, the colour of the marker on each robot's top, thesis §2.3; RoboCup 2D monitors draw
yellow against red).

A log names its colours in its metadata (``colours: [left, right]``), or by calling its teams
after them (FIRASim's and SSL-Vision's "Blue"/"Yellow"); a robot league's match without either is
drawn yellow on the left and blue on the right (FIRASim starts blue on +x).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

# Names to RGB: the dashboard's yellow and red (style.css --left / --right), a readable blue.
RGB: dict[str, tuple[int, int, int]] = {
    "yellow": (242, 194, 48), "blue": (52, 132, 240), "red": (224, 71, 76), "orange": (245, 140, 40),
    "green": (60, 190, 110), "white": (235, 235, 235), "black": (40, 40, 40), "pink": (240, 120, 190),
    "purple": (150, 100, 220), "cyan": (60, 200, 220),
}
ROBOT_LEAGUES = frozenset({"mirosot", "simurosot", "vss", "ssl", "fira", "lab"})
_DEFAULT = {True: ("yellow", "blue"), False: ("yellow", "red")}


def _named(v: Any) -> str | None:
    name = str(v or "").strip().lower()
    return name if name in RGB else None


def team_colours(league: str, params: Mapping[str, Any] | None = None,
                 team_names: Sequence[str] = ()) -> tuple[str, str]:
    """(left, right) colour names of a match or a live channel."""
    given = (params or {}).get("colours") or (params or {}).get("team_colours")
    if isinstance(given, (list, tuple)) and len(given) == 2:
        named = (_named(given[0]), _named(given[1]))
        if named[0] and named[1] and named[0] != named[1]:
            return named  # type: ignore[return-value]
    by_name = tuple(_named(str(n).split()[0]) if str(n).split() else None for n in team_names)
    if len(by_name) == 2 and by_name[0] and by_name[1] and by_name[0] != by_name[1]:
        return by_name  # type: ignore[return-value]
    return _DEFAULT[(league or "").lower() in ROBOT_LEAGUES]


def team_rgb(colours: tuple[str, str]) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
    return RGB[colours[0]], RGB[colours[1]]
