"""What one viewer tab shows: a :class:`Selection` (a stored match, optionally at a frame, or a
live channel, parsed from the tab's address) and the feed that supplies its frames, a
:class:`ReplayFeed` (a stored match under playback control) or a :class:`LiveFeed` (the newest
frames of a live channel)."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field, replace
from urllib.parse import parse_qs, unquote, urlsplit

import numpy as np

from matchlab.live.hub import Channel, Subscription
from matchlab.model.frame import Frame, frame_at
from matchlab.viewer import playback as pb
from matchlab.viewer.library import ReplayData


@dataclass(frozen=True)
class Selection:
    kind: str  # "match" or "live"
    key: str  # match id or channel name
    frame: int | None = field(default=None, compare=False)  # where a replay starts


def parse_selection(path: str | None) -> Selection | None:
    """``/match/12``, ``/match/12/340`` (at frame 340), ``/live/lab``, ``/?match=12&frame=340``
    or ``/?live=lab`` -> Selection (else None)."""
    if not path:
        return None
    parts = urlsplit(path)
    segs = [unquote(s) for s in parts.path.split("/") if s]
    q = parse_qs(parts.query)
    frame = segs[2] if len(segs) >= 3 else (q.get("frame") or [None])[0]
    at = int(frame) if frame is not None and frame.isdigit() else None
    if len(segs) >= 2 and segs[0] in ("match", "live"):
        return Selection(segs[0], segs[1], at)
    for kind in ("match", "live"):
        if q.get(kind):
            return Selection(kind, q[kind][0], at)
    return None


class ReplayFeed:
    def __init__(self, data: ReplayData):
        self.data = data
        m = data.match
        self.playback = pb.Playback(m.n_frames, m.meta.frame_rate_hz, stops=data.stops)

    def frame(self) -> Frame:
        frame = frame_at(self.data.match, self.playback.position)
        if self.data.control is None:
            return frame
        from matchlab.control.overlay import replayed

        strategy, track = self.data.control
        i = min(self.playback.frame, len(track.targets) - 1)
        targets = np.full(frame.players.shape, np.nan)
        targets[0, : track.targets.shape[1]] = track.targets[i]
        overlay = replayed(strategy, self.data.match.pitch, frame.ball, frame.players[0], frame.players[1],
                           track.targets[i])
        return replace(frame, targets=targets, control=overlay)

    def history(self, seconds: float) -> tuple[np.ndarray, np.ndarray]:
        m = self.data.match
        i = self.playback.frame
        lo = max(0, i - int(round(seconds * m.meta.frame_rate_hz)))
        return m.players[lo:i + 1], m.ball[lo:i + 1]


class LiveFeed:
    HISTORY = 600  # frames kept for trails
    # Frames queued for drawing: every frame is drawn while the tab keeps up; a tab that falls
    # this far behind (a third of a second at 30 Hz) skips its oldest, so it never lags further.
    QUEUE = 10

    def __init__(self, channel: Channel):
        self.channel = channel
        self.sub: Subscription = channel.subscribe(maxlen=self.QUEUE)
        self.last: Frame | None = channel.latest
        self._hist: deque[Frame] = deque(maxlen=self.HISTORY)

    def next(self, timeout: float) -> Frame | None:
        frame = self.sub.get(timeout)
        if frame is not None:
            self.last = frame
            self._hist.append(frame)
        return frame

    def history(self, seconds: float) -> tuple[np.ndarray, np.ndarray]:
        if not self._hist:
            return np.zeros((0, 2, 0, 2)), np.zeros((0, 2))
        t_last = self._hist[-1].t
        recent = [f for f in self._hist if t_last - f.t <= seconds and f.players.shape == self._hist[-1].players.shape]
        return np.stack([f.players for f in recent]), np.stack([f.ball for f in recent])

    def close(self) -> None:
        self.sub.close()
