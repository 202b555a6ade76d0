"""The robots layer's error: impossible robot or league settings (a 422 through the API, exit code 2 in the CLI)."""

from matchlab.errors import AnalysisError


class RobotsError(AnalysisError):
    """Unknown league or GoTo method, impossible robot counts or parameters."""
