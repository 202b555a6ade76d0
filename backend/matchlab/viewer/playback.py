"""Playback of a stored match: position, play/pause, speed, steps and jumps (no drawing here).

The position is a fractional frame index, advanced by ``speed`` × the log's frame rate in real
time, so 0.25× plays a 10 Hz log smoothly (the viewer interpolates between frames) and 8× skips.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from matchlab.events import timeline

SPEEDS = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)


def speed_label(speed: float) -> str:
    return f"{speed:g}×"


def parse_speed(label: str) -> float:
    value = float(label.rstrip("×x "))
    if value not in SPEEDS:
        raise ValueError(f"speed must be one of {', '.join(speed_label(s) for s in SPEEDS)}")
    return value


@dataclass
class Playback:
    n_frames: int
    frame_rate_hz: float
    stops: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))  # goals, kick-offs
    position: float = 0.0
    speed: float = 1.0
    playing: bool = False

    @property
    def frame(self) -> int:
        """The whole frame at or before the position (what the slider and the clock show)."""
        return int(self.position)

    @property
    def last(self) -> int:
        return max(self.n_frames - 1, 0)

    def seek(self, frame: float) -> None:
        self.position = float(min(max(frame, 0), self.last))

    def step(self, frames: int) -> None:
        """Whole frames forward (or back, when negative), pausing playback."""
        self.playing = False
        self.seek(self.frame + frames)

    def jump(self, direction: int) -> None:
        """To the previous (-1) or next (+1) goal or kick-off."""
        if direction < 0:
            self.seek(timeline.previous_stop(self.stops, self.frame))
        else:
            self.seek(timeline.next_stop(self.stops, self.frame, self.last))

    def toggle(self) -> bool:
        if not self.playing and self.frame >= self.last:
            self.position = 0.0  # play again from the start
        self.playing = not self.playing
        return self.playing

    def advance(self, dt: float) -> float:
        """Move on by ``dt`` s of real time while playing; stops (paused) at the last frame."""
        if self.playing and dt > 0:
            self.position += dt * self.speed * self.frame_rate_hz
            if self.position >= self.last:
                self.position = float(self.last)
                self.playing = False
        return self.position
