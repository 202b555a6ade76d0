"""Random Mirosot frames for the controller tests (fixed seeds)."""

from __future__ import annotations

import numpy as np

from matchlab.control.evaluate import FrameSet
from matchlab.model.pitch import MIROSOT_PITCH


def random_frames(n: int, seed: int, *, players: int = 5, pitch=MIROSOT_PITCH) -> FrameSet:
    """n frames with players and ball drawn uniformly over the field (5 cm off the lines)."""
    rng = np.random.default_rng(seed)
    hx, hy = pitch.half_length - 0.05 * pitch.length / 2.2, pitch.half_width - 0.05 * pitch.length / 2.2

    def pts(*shape):
        return np.stack([rng.uniform(-hx, hx, shape), rng.uniform(-hy, hy, shape)], axis=-1)

    return FrameSet(pts(n), pts(n, players), pts(n, players), pitch, f"random seed {seed}")
