"""The simulator's error: impossible settings (a 422 through the API, exit code 2 in the CLI)."""

from matchlab.errors import AnalysisError


class SimError(AnalysisError):
    """Unknown team, impossible parameters (negative minutes, 0 robots, more than the league allows)."""
