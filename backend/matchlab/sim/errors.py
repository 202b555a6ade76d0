"""The simulator's error: impossible match settings (a 422 through the API, exit code 2 in the CLI)."""

from matchlab.robots.errors import RobotsError


class SimError(RobotsError):
    """Unknown team, impossible parameters (negative minutes, 0 robots, more than the league allows)."""
