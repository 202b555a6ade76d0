"""Drawing frames with OpenCV (same geometry as the browser viewer) and writing clips as MP4/GIF.

:class:`Renderer` turns a :class:`~matchlab.viewer.scene.FrameScene` into a BGR image: the pitch,
each team's space (``cv2.fillPoly``, blended), Delaunay edges, team trees, trails, players as
discs with their numbers, the ball, its owner and a line of text with the score, play mode and
clock. :func:`render_clip` draws a segment of a stored match; :func:`encode` writes the images
as an H.264 MP4 or an animated GIF (OpenCV's ``cv2.imencodeanimation``).

Why H.264 through imageio-ffmpeg: the MP4 codec OpenCV's pip wheels carry is MPEG-4 part 2
("mp4v"), which no browser plays, so an exported clip could not be watched in the dashboard;
their VP8/VP9 encoders play everywhere but take 30-160 ms a frame here. imageio-ffmpeg's wheel
ships a static ffmpeg with libx264: 5.6 ms a frame at 960 px (``-preset veryfast``), a quarter of
the mp4v file size, and browsers play it (tested in Chromium) as desktop players do. Without
that binary (a platform with no wheel) the clip falls back to mp4v.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, fields

import cv2
import numpy as np

from matchlab.errors import AnalysisError
from matchlab.model.frame import frame_at
from matchlab.model.match import Match
from matchlab.model.pitch import Pitch
from matchlab.viewer import scene as sc

FORMATS = {"mp4": "video/mp4", "gif": "image/gif"}
MAX_CLIP_FRAMES = 3000  # 5 minutes of a 10 Hz log per request


@dataclass(frozen=True)
class Overlays:
    """Which overlays are drawn (the viewer's toggles)."""

    cells: bool = True
    per_player: bool = False
    delaunay: bool = False
    trees: bool = True
    trails: bool = False
    owner: bool = True
    numbers: bool = True
    control: bool = True  # the controller's regions and targets, when a frame carries them (thesis §5.3)
    trail_seconds: float = 3.0

    @classmethod
    def parse(cls, text: str | None) -> "Overlays":
        """From a comma-separated list such as ``"cells,trees,trails"`` (``"none"`` for none)."""
        if text is None:
            return cls()
        names = {n.strip().replace("-", "_") for n in text.split(",") if n.strip()}
        toggles = [f.name for f in fields(cls) if f.type in (bool, "bool")]
        unknown = names - set(toggles) - {"none"}
        if unknown:
            raise AnalysisError(f"unknown overlay {', '.join(sorted(unknown))}; choose from {', '.join(toggles)}")
        return cls(**{name: name in names for name in toggles})

    def names(self) -> list[str]:
        return [f.name for f in fields(self) if f.type in (bool, "bool") and getattr(self, f.name)]


def _bgr(rgb) -> tuple[int, int, int]:
    return (int(rgb[2]), int(rgb[1]), int(rgb[0]))


class Renderer:
    """Draws frames of one pitch at ``width`` pixels (height follows the pitch's aspect)."""

    def __init__(self, pitch: Pitch, *, width: int = 960, player_ids=((), ()), player_radius: float = 0.0,
                 overlays: Overlays = Overlays()):
        self.pitch = pitch
        self.overlays = overlays
        self.player_ids = player_ids
        self.margin = max(pitch.margin, pitch.length / 25)
        self.scale = (width - 1) / (pitch.length + 2 * self.margin)
        self.hud_px = 28
        height = int(round((pitch.width + 2 * self.margin) * self.scale)) + self.hud_px
        self.size = (width + width % 2, height + height % 2)  # (w, h); even sizes keep codecs happy
        self.radius_px = max(4, int(round(max(player_radius, pitch.length / 110) * self.scale)))
        self._background = self._draw_pitch()

    def to_px(self, xy: np.ndarray) -> np.ndarray:
        """(..., 2) m -> (..., 2) int32 pixels (+y drawn upwards, like the viewer)."""
        L, W = self.pitch.half_length, self.pitch.half_width
        px = (xy[..., 0] + L + self.margin) * self.scale
        py = (W + self.margin - xy[..., 1]) * self.scale + self.hud_px
        return np.round(np.stack([px, py], axis=-1)).astype(np.int32)

    def _draw_pitch(self) -> np.ndarray:
        w, h = self.size
        img = np.empty((h, w, 3), dtype=np.uint8)
        img[:] = _bgr(sc.GRASS_RGB)
        img[: self.hud_px] = (24, 20, 15)
        lw = max(1, int(round(self.scale * self.pitch.length / 700)))
        for segs, colour, thick in ((sc.pitch_lines(self.pitch), sc.LINE_RGB, lw),
                                    (sc.goal_lines(self.pitch), (255, 255, 255), 2 * lw)):
            p = self.to_px(segs)
            cv2.polylines(img, list(p), False, _bgr(colour), thick, cv2.LINE_AA)
        return img

    def draw(self, fs: sc.FrameScene, *, history: np.ndarray | None = None, ball_history: np.ndarray | None = None,
             hud: str = "") -> np.ndarray:
        """The image (h, w, 3) uint8 BGR of one frame; ``history`` (K, 2, N, 2) feeds the trails."""
        o = self.overlays
        img = self._background.copy()
        if o.cells:
            self._draw_cells(img, fs)
        if o.delaunay:
            self._lines(img, sc.edge_segments(fs.frame, fs.delaunay), (225, 225, 225), 1)
        if o.trees:
            for s in (0, 1):
                colour = tuple(int(c * 0.75) for c in sc.TEAM_RGB[s])
                self._lines(img, sc.edge_segments(fs.frame, fs.trees[s]), colour, 2)
        if o.trails and history is not None:
            segs, side, _ = sc.trail_segments(history, self.pitch.length / 10)
            for s in (0, 1):
                self._lines(img, segs[side == s], sc.TEAM_RGB[s], 1)
            if ball_history is not None:
                bsegs, _, _ = sc.trail_segments(ball_history[:, None, None, :], self.pitch.length / 2)
                self._lines(img, bsegs, (250, 250, 250), 1)
        self._draw_players(img, fs)
        self._draw_ball(img, fs)
        if hud:
            cv2.putText(img, hud, (8, self.hud_px - 9), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (235, 235, 235), 1, cv2.LINE_AA)
        return img

    def _lines(self, img, segs: np.ndarray, rgb, thick: int) -> None:
        if len(segs):
            cv2.polylines(img, list(self.to_px(segs)), False, _bgr(rgb), thick, cv2.LINE_AA)

    def _draw_cells(self, img: np.ndarray, fs: sc.FrameScene) -> None:
        layer = img.copy()
        for side in (0, 1):
            for k, poly in enumerate(fs.cells[side]):
                if poly is None:
                    continue
                rgb = sc.TEAM_RGB[side]
                if self.overlays.per_player:
                    f = 0.55 * ((k * 7) % 11) / 10
                    rgb = tuple(int(c + (255 - c) * f) for c in rgb)
                cv2.fillPoly(layer, [self.to_px(poly)], _bgr(rgb), cv2.LINE_AA)
        cv2.addWeighted(layer, 0.45, img, 0.55, 0, dst=img)
        borders = sc.outline_segments(list(fs.cells[0]) + list(fs.cells[1]))
        self._lines(img, borders, (25, 35, 25), 1)

    def _draw_players(self, img: np.ndarray, fs: sc.FrameScene) -> None:
        r = self.radius_px
        for side in (0, 1):
            ids = tuple(self.player_ids[side]) if self.player_ids else ()
            for k, p in enumerate(fs.frame.players[side]):
                if np.isnan(p).any():
                    continue
                c = tuple(int(v) for v in self.to_px(p))
                cv2.circle(img, c, r + 1, (20, 20, 20), -1, cv2.LINE_AA)
                cv2.circle(img, c, r, _bgr(sc.TEAM_RGB[side]), -1, cv2.LINE_AA)
                if self.overlays.owner and fs.owner == (side, k):
                    cv2.circle(img, c, r + 4, (255, 255, 255), 2, cv2.LINE_AA)
                if self.overlays.numbers:
                    text = str(ids[k] if k < len(ids) and ids[k] else k + 1)
                    scale = max(0.3, r / 16)
                    (tw, th), _ = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)
                    cv2.putText(img, text, (c[0] - tw // 2, c[1] + th // 2), cv2.FONT_HERSHEY_SIMPLEX, scale,
                                (15, 15, 15), 1, cv2.LINE_AA)

    def _draw_ball(self, img: np.ndarray, fs: sc.FrameScene) -> None:
        if np.isnan(fs.frame.ball).any():
            return
        c = tuple(int(v) for v in self.to_px(fs.frame.ball))
        r = max(3, self.radius_px // 2)
        cv2.circle(img, c, r + 1, (10, 10, 10), -1, cv2.LINE_AA)
        cv2.circle(img, c, r, _bgr(sc.BALL_RGB), -1, cv2.LINE_AA)


def hud_text(team_names: tuple[str, str], frame) -> str:
    minutes, seconds = divmod(max(frame.t, 0.0), 60)
    return (f"{team_names[0]} {frame.score[0]} - {frame.score[1]} {team_names[1]}   "
            f"{frame.playmode}   cycle {frame.cycle}   {int(minutes):02d}:{seconds:04.1f}")


def render_clip(match: Match, start: int, stop: int, *, overlays: Overlays = Overlays(), width: int = 960,
                owner: tuple[np.ndarray, np.ndarray] | None = None,
                max_frames: int | None = MAX_CLIP_FRAMES, step: int = 1) -> Iterator[np.ndarray]:
    """Images of frames ``start:stop:step`` of ``match``. ``owner``: per-frame (team, slot) arrays
    from the events engine; without them the nearest player within kickable distance owns the ball.
    ``max_frames`` caps a clip rendered inside an HTTP request; the CLI passes None."""
    if not 0 <= start < stop <= match.n_frames:
        raise AnalysisError(f"need 0 <= start < stop <= {match.n_frames}, got start={start}, stop={stop}")
    if max_frames is not None and stop - start > max_frames:
        raise AnalysisError(f"at most {max_frames} frames per clip, asked for {stop - start}")
    meta = match.meta
    r = Renderer(meta.pitch, width=width, overlays=overlays, player_radius=meta.constants.player_radius,
                 player_ids=(meta.teams[0].player_ids, meta.teams[1].player_ids))
    k = max(2, int(round(overlays.trail_seconds * meta.frame_rate_hz)))
    for i in range(start, stop, max(1, step)):
        frame = frame_at(match, i)
        who = "nearest"
        if owner is not None:
            team = int(owner[0][i])
            who = None if team < 0 else (team, int(owner[1][i]))
        fs = sc.build_scene(frame, meta.pitch, cells=overlays.cells, edges=overlays.delaunay or overlays.trees,
                            kickable_distance=meta.constants.kickable_distance, owner=who)
        lo = max(0, i - k)
        yield r.draw(fs, history=match.players[lo:i + 1], ball_history=match.ball[lo:i + 1],
                     hud=hud_text(meta.team_names, frame))


def _ffmpeg_exe() -> str | None:
    try:
        import imageio_ffmpeg
        return imageio_ffmpeg.get_ffmpeg_exe()
    except (ImportError, RuntimeError):
        return None


def _encode_h264(images: Iterator[np.ndarray], first: np.ndarray, fps: float, path: str) -> None:
    import imageio_ffmpeg

    h, w = first.shape[:2]
    # yuv420p needs even sides: pad an odd side with one row/column of its edge pixels rather
    # than let ffmpeg rescale the drawing.
    ph, pw = h % 2, w % 2

    def even(img: np.ndarray) -> np.ndarray:
        if ph or pw:
            img = cv2.copyMakeBorder(img, 0, ph, 0, pw, cv2.BORDER_REPLICATE)
        return np.ascontiguousarray(img)

    writer = imageio_ffmpeg.write_frames(
        path, (w + pw, h + ph), fps=float(fps), codec="libx264", pix_fmt_in="bgr24", pix_fmt_out="yuv420p",
        macro_block_size=1, ffmpeg_log_level="error",
        output_params=["-preset", "veryfast", "-crf", "23", "-movflags", "+faststart"],
    )
    writer.send(None)
    try:
        writer.send(even(first))
        for img in images:
            writer.send(even(img))
    finally:
        writer.close()


def _encode_mp4v(images: Iterator[np.ndarray], first: np.ndarray, fps: float, path: str) -> None:
    h, w = first.shape[:2]
    writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"mp4v"), float(fps), (w, h))
    if not writer.isOpened():
        raise AnalysisError("OpenCV's VideoWriter cannot write MP4 (mp4v) here")
    try:
        writer.write(first)
        for img in images:
            writer.write(img)
    finally:
        writer.release()


# A GIF for the web: at most GIF_MAX_FPS frames a second and GIF_MAX_WIDTH pixels wide, each
# frame with its own palette of GIF_COLOURS (the drawing has few colours: pitch, lines, two
# teams, cells), no dithering (flat colours compress). A 30 s clip of a 10 Hz log: see
# benchmarks/job_caps.py (README "Exports").
GIF_MAX_FPS = 10.0
GIF_MAX_WIDTH = 480
GIF_COLOURS = 32


def _encode_gif(images: Iterator[np.ndarray], first: np.ndarray, fps: float, path: str, exe: str) -> None:
    """Stream BGR images through ffmpeg into an animated GIF at ``path`` (no frame kept here)."""
    import subprocess

    h, w = first.shape[:2]
    graph = (f"split[a][b];[a]palettegen=max_colors={GIF_COLOURS}:stats_mode=single:reserve_transparent=0[p];"
             "[b][p]paletteuse=new=1:dither=none")
    cmd = [exe, "-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo", "-pix_fmt", "bgr24",
           "-s", f"{w}x{h}", "-r", f"{fps:.6f}", "-i", "-", "-lavfi", graph, "-loop", "0", "-f", "gif", path]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        proc.stdin.write(np.ascontiguousarray(first).tobytes())
        for img in images:
            proc.stdin.write(np.ascontiguousarray(img).tobytes())
        proc.stdin.close()
        err = proc.stderr.read()
        if proc.wait() != 0:
            raise AnalysisError(f"ffmpeg could not encode the GIF: {err.decode(errors='replace')[:200]}")
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def encode_to(images: Iterable[np.ndarray], fps: float, fmt: str, path: str, *, codec: str = "auto") -> None:
    """Write BGR images as an MP4 or an animated GIF to ``path``, one frame at a time (the
    frames are never all in memory: a 200-frame 1920 px clip held 3.5 GB when they were).

    ``codec`` (MP4 only): ``"h264"`` (libx264 from imageio-ffmpeg), ``"mp4v"`` (OpenCV), or
    ``"auto"``: H.264 when the ffmpeg binary is there, else mp4v. A GIF needs the ffmpeg binary.
    """
    if fmt not in FORMATS:
        raise AnalysisError(f"unknown video format {fmt!r}; choose from {', '.join(FORMATS)}")
    if not (np.isfinite(fps) and fps > 0):
        raise AnalysisError(f"the frame rate must be a positive number, got {fps}")
    if codec not in ("auto", "h264", "mp4v"):
        raise AnalysisError(f"unknown MP4 codec {codec!r}; choose from auto, h264, mp4v")
    exe = _ffmpeg_exe() if codec != "mp4v" or fmt == "gif" else None
    if exe is None and (codec == "h264" or fmt == "gif"):
        raise AnalysisError(f"{'a GIF' if fmt == 'gif' else 'H.264'} needs the ffmpeg binary of the imageio-ffmpeg package")
    images = iter(images)
    first = next(images, None)
    if first is None:
        raise AnalysisError("no frames to encode")
    if fmt == "gif":
        _encode_gif(images, first, fps, path, exe)
    elif exe is not None:
        _encode_h264(images, first, fps, path)
    else:
        _encode_mp4v(images, first, fps, path)


def encode(images: Iterable[np.ndarray], fps: float, fmt: str = "mp4", *, codec: str = "auto") -> bytes:
    """:func:`encode_to` a temporary file and return its bytes (the CLI, the viewer's download)."""
    fd, path = tempfile.mkstemp(suffix=f".{fmt}", prefix="matchlab-clip-")
    os.close(fd)
    try:
        encode_to(images, fps, fmt, path, codec=codec)
        with open(path, "rb") as fh:
            return fh.read()
    finally:
        os.unlink(path)


def clip_plan(frame_rate_hz: float, start: int, stop: int, fmt: str, width: int, speed: float
              ) -> tuple[range, float, int]:
    """(frames drawn, fps, width) of a clip: a GIF skips frames down to GIF_MAX_FPS and is drawn
    at most GIF_MAX_WIDTH wide; an MP4 keeps every frame at ``width``."""
    fps = frame_rate_hz * speed
    if fmt != "gif":
        return range(start, stop), fps, width
    step = max(1, int(np.ceil(fps / GIF_MAX_FPS)))
    return range(start, stop, step), fps / step, min(width, GIF_MAX_WIDTH)


def export_clip(match: Match, start: int, stop: int, *, overlays: Overlays = Overlays(), fmt: str = "mp4",
                width: int = 960, speed: float = 1.0, owner=None, max_frames: int | None = MAX_CLIP_FRAMES,
                progress: Callable[[Iterator[np.ndarray]], Iterable[np.ndarray]] | None = None,
                path: str | None = None) -> bytes | None:
    """A clip of frames ``start:stop`` as MP4 or GIF, played at ``speed`` × real time: written
    to ``path`` (returns None), else returned as bytes. ``progress`` wraps the stream of
    rendered images (e.g. a progress bar)."""
    if not 1 / 16 <= speed <= 16:
        raise AnalysisError(f"speed must be in [1/16, 16], got {speed}")
    if not 160 <= width <= 1920:
        raise AnalysisError(f"width must be between 160 and 1920 pixels, got {width}")
    frames, fps, width = clip_plan(match.meta.frame_rate_hz, start, stop, fmt, width, speed)
    images = render_clip(match, start, stop, overlays=overlays, width=width, owner=owner, max_frames=max_frames,
                         step=frames.step)
    images = images if progress is None else progress(images)
    if path is None:
        return encode(images, fps, fmt)
    encode_to(images, fps, fmt, path)
    return None
