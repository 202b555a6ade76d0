"""Real RoboCup frames rescaled to the Mirosot pitch for the controller tests (5 of each side's
11 players, drawn per frame)."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.control.evaluate import FrameSet
from matchlab.model.pitch import MIROSOT_PITCH


@pytest.fixture(scope="session")
def robocup_frames(shared_rcg) -> FrameSet:
    """Frames of a real log, both teams' views, rescaled to Mirosot (thesis §4.10's 11 -> 5)."""
    from matchlab.control.evaluate import sample_frames
    from matchlab.io import read_match

    log = next((p for p in shared_rcg if p.name.startswith("m04_")), shared_rcg[0])
    m = read_match(log)
    sets = [sample_frames(m, 50, team=t, team_size=5, pitch=MIROSOT_PITCH, seed=t) for t in (0, 1)]
    return FrameSet(np.concatenate([s.ball for s in sets]), np.concatenate([s.home for s in sets]),
                    np.concatenate([s.away for s in sets]), MIROSOT_PITCH, "RoboCup logs rescaled")
