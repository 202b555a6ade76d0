"""The OpenCV renderer and clip encoding."""

from __future__ import annotations

import numpy as np
import pytest

from factories import rcg_bytes
from matchlab.errors import AnalysisError
from matchlab.io import read_match
from matchlab.model.frame import Frame
from matchlab.model.pitch import Pitch
from matchlab.viewer import render
from matchlab.viewer import scene as sc

SMALL = Pitch(length=10.0, width=6.0, goal_width=2.0)


def test_cells_are_filled_in_their_team_colour():
    f = Frame(t=0.0, ball=np.array([0.0, 2.5]), players=np.array([[[-2.0, 0.0]], [[2.0, 0.0]]]))
    r = render.Renderer(SMALL, width=400, overlays=render.Overlays(numbers=False, trees=False))
    img = r.draw(sc.build_scene(f, SMALL))
    assert img.shape == (r.size[1], r.size[0], 3)
    # a point inside each half, away from players, lines and the ball
    left = img[tuple(r.to_px(np.array([-4.0, -2.0]))[::-1])].astype(int)  # BGR
    right = img[tuple(r.to_px(np.array([4.0, -2.0]))[::-1])].astype(int)
    grass = np.array(sc.GRASS_RGB[::-1])
    for px, rgb in ((left, sc.TEAM_RGB[0]), (right, sc.TEAM_RGB[1])):
        blend = 0.45 * np.array(rgb[::-1]) + 0.55 * grass
        assert np.abs(px - blend).max() <= 2
    # cells off: the same points are grass
    bare = render.Renderer(SMALL, width=400, overlays=render.Overlays.parse("none")).draw(sc.build_scene(f, SMALL))
    assert np.abs(bare[tuple(r.to_px(np.array([-4.0, -2.0]))[::-1])].astype(int) - grass).max() <= 1


def test_overlay_names():
    o = render.Overlays.parse("cells, trails,delaunay")
    assert (o.cells, o.trails, o.delaunay, o.trees, o.numbers) == (True, True, True, False, False)
    assert render.Overlays.parse("none").names() == []
    with pytest.raises(AnalysisError, match="unknown overlay voronoi"):
        render.Overlays.parse("voronoi")


def _frames_in(video: bytes) -> int:
    """Frames OpenCV decodes from an MP4 (written to a file: VideoCapture reads paths)."""
    import tempfile

    import cv2

    with tempfile.NamedTemporaryFile(suffix=".mp4") as fh:
        fh.write(video)
        fh.flush()
        cap = cv2.VideoCapture(fh.name)
        n = 0
        while cap.read()[0]:
            n += 1
        cap.release()
    return n


def test_clips_encode_as_mp4_and_gif():
    m = read_match(rcg_bytes(), name="tiny.rcg")
    mp4 = render.export_clip(m, 0, m.n_frames, fmt="mp4", width=321)  # odd sides are padded to even
    assert mp4[4:8] == b"ftyp"  # an ISO media file
    assert b"avc1" in mp4[:4096] or b"avc1" in mp4[-8192:]  # H.264 sample entry: browsers play it
    assert _frames_in(mp4) == m.n_frames
    legacy = render.encode(render.render_clip(m, 0, 4, width=320), 10, "mp4", codec="mp4v")
    assert b"mp4v" in legacy and _frames_in(legacy) == 4
    with pytest.raises(AnalysisError, match="MP4 codec"):
        render.encode([], 10, "mp4", codec="hevc")
    gif = render.export_clip(m, 0, 3, fmt="gif", width=320)
    assert gif[:6] == b"GIF89a"
    with pytest.raises(AnalysisError, match="start < stop"):
        render.export_clip(m, 3, 3)
    with pytest.raises(AnalysisError, match="video format"):
        render.encode([], 10, "avi")


def test_the_encoders_stream_frames_instead_of_holding_them(tmp_path):
    # issue 27: encode() held every frame (3.5 GB for 200 frames at 1920 px); now each frame goes
    # to the encoder as it is drawn. 120 frames of 1920 x 1088 are 750 MB; the peak stays a few.
    import tracemalloc

    one = 1920 * 1088 * 3

    def frames():
        for k in range(120):
            img = np.zeros((1088, 1920, 3), np.uint8)
            img[:, : 16 * (k + 1) % 1920] = (40, 160, 40)
            yield img

    for fmt in ("mp4", "gif"):
        tracemalloc.start()
        render.encode_to(frames(), 10.0, fmt, str(tmp_path / f"c.{fmt}"))
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        assert peak < 8 * one, (fmt, peak)
        assert (tmp_path / f"c.{fmt}").stat().st_size > 0
    with pytest.raises(AnalysisError, match="frame rate"):
        render.encode_to(frames(), 1e-300 * 0, "mp4", str(tmp_path / "z.mp4"))


def test_a_30_s_gif_of_a_real_match_is_sized_for_the_web(shared_rcg, tmp_path):
    # issue 27: a 30 s GIF from the match page was 69 MB; now at most 10 fps, 480 px wide, a
    # palette of its own per frame: at most 10 MB.
    m = read_match(shared_rcg[0].read_bytes(), name=shared_rcg[0].name)
    frames = int(30 * m.meta.frame_rate_hz)
    path = tmp_path / "clip.gif"
    render.export_clip(m, 1000, 1000 + frames, fmt="gif", width=960, path=str(path))
    size = path.stat().st_size
    assert path.read_bytes()[:6] == b"GIF89a" and size <= 10 << 20, size
    plan, fps, width = render.clip_plan(m.meta.frame_rate_hz, 1000, 1000 + frames, "gif", 960, 1.0)
    assert fps <= render.GIF_MAX_FPS and width == render.GIF_MAX_WIDTH and len(plan) == frames // plan.step
