"""The league-neutral domain model: pitch, constants, matches and frames."""

from matchlab.model.frame import Frame, FrameFormatError, frame_at
from matchlab.model.match import LEFT, RIGHT, SIDES, Match, MatchMeta, TeamInfo
from matchlab.model.pitch import (
    FIRA_VSS_PITCH,
    MIROSOT_CONSTANTS,
    MIROSOT_PITCH,
    ROBOCUP_2D_PITCH,
    LeagueConstants,
    Pitch,
    pitch_for,
)

__all__ = [
    "LEFT", "RIGHT", "SIDES", "Match", "MatchMeta", "TeamInfo", "Pitch", "LeagueConstants",
    "ROBOCUP_2D_PITCH", "MIROSOT_PITCH", "MIROSOT_CONSTANTS", "FIRA_VSS_PITCH", "pitch_for",
    "Frame", "FrameFormatError", "frame_at",
]
