"""One exception hierarchy for the core; only the API layer turns it into HTTP status codes."""

from __future__ import annotations


class MatchlabError(Exception):
    """Base class of every error matchlab raises on purpose."""


class LogFormatError(MatchlabError):
    """A log file could not be read. Names the file and, where known, the line."""

    def __init__(self, message: str, *, source: str | None = None, line: int | None = None):
        self.reason = message
        self.source = source
        self.line = line
        where = ""
        if source is not None:
            where = f"{source}"
            if line is not None:
                where += f", line {line}"
            where += ": "
        super().__init__(where + message)


class ModelError(MatchlabError):
    """A match's arrays disagree with each other (shapes, play mode codes, counter names)."""


class AnalysisError(MatchlabError):
    """An analysis was asked for something its inputs cannot give."""


class NotFoundError(MatchlabError):
    """A stored object does not exist."""


class ConflictError(MatchlabError):
    """The request conflicts with the stored state."""


class LimitExceeded(LogFormatError):
    """An input is over one of the configured limits (frames, players, inflated size, ...).

    ``setting`` is the environment variable that raises the limit, and the message names it, so
    the person who sees the refusal knows what to change. ``too_large`` marks limits on size
    (HTTP 413); the others are limits on content (422).
    """

    def __init__(self, message: str, *, setting: str, limit: float, source: str | None = None,
                 line: int | None = None, too_large: bool = False):
        self.detail = message
        self.setting = setting
        self.limit = limit
        self.too_large = too_large
        super().__init__(f"{message} (limit {limit:g}, {setting})", source=source, line=line)
