"""The viewer's panel for one client: source, score and clock, playback, overlays, export, and
keyboard shortcuts (viser's command-palette hotkeys: space, arrows, J/K/L, Page Up/Down, Home/End).

Every handle here belongs to the client (``client.gui``), so each tab has its own controls.
Callbacks only change the session's state; the session's driver thread draws.
"""

from __future__ import annotations

import math
import threading

from matchlab.errors import MatchlabError
from matchlab.model.pitch import Pitch
from matchlab.viewer import playback as pb
from matchlab.viewer.feeds import ReplayFeed

SPEED_OPTIONS = tuple(pb.speed_label(s) for s in pb.SPEEDS)
TRANSPORT = ("◀◀ goal/KO", "◀ step", "step ▶", "goal/KO ▶▶")


class ViewerGui:
    def __init__(self, session):
        self.session = session
        self.client = session.client
        g = self.client.gui
        g.configure_theme(control_layout="fixed", control_width="medium", dark_mode=True, show_share_button=False)
        self.gui_source = g.add_dropdown("Source", ("(loading)",), hint="a stored match or a live channel")
        self.gui_refresh = g.add_button("Refresh list", hint="re-read stored matches and live channels")
        self.gui_hud = g.add_markdown("")
        with g.add_folder("Playback", visible=False) as self.gui_playback:  # shown for stored matches
            self.gui_timeline = g.add_slider("Frame", 0, 1, 1, 0, hint="drag to scrub")
            self.gui_play = g.add_button("Play", hint="space")
            self.gui_transport = g.add_button_group("", TRANSPORT)
            self.gui_speed = g.add_dropdown("Speed", SPEED_OPTIONS, initial_value=pb.speed_label(1.0))
            g.add_markdown("<small>keys: space play/pause · ←/→ or J/L step · PgUp/PgDn goal or kick-off · "
                           "Home/End. (←/→ also orbit the camera in viser; J/L do not.)</small>")
        o = session.overlays
        with g.add_folder("Overlays"):
            self.gui_cells = g.add_checkbox("Voronoi cells", o.cells, hint="each player's space (thesis §3.4)")
            self.gui_per_player = g.add_checkbox("  colour per player", o.per_player)
            self.gui_delaunay = g.add_checkbox("Delaunay edges", o.delaunay)
            self.gui_trees = g.add_checkbox("Team trees", o.trees, hint="Delaunay edges between team-mates")
            self.gui_trails = g.add_checkbox("Trails", o.trails)
            self.gui_trail_s = g.add_slider("  trail seconds", 0.5, 10.0, 0.5, o.trail_seconds)
            self.gui_owner = g.add_checkbox("Ball owner", o.owner)
            self.gui_numbers = g.add_checkbox("Numbers", o.numbers)
            self.gui_control = g.add_checkbox("Controller", o.control,
                                              hint="regions, candidate and chosen targets of a controlled match (thesis §5.3)")
        with g.add_folder("Export clip", expand_by_default=False, visible=False) as self.gui_export:
            self.gui_clip = g.add_multi_slider("Frames", 0, 1, 1, (0, 1), hint="the segment to export")
            self.gui_clip_here = g.add_button("Clip around current frame")
            self.gui_export_mp4 = g.add_button("Export MP4")
            self.gui_export_gif = g.add_button("Export GIF")
        self._fit_hooked = False
        self._fit_aspect: float | None = None
        self._fit_pitch: Pitch | None = None
        self._connect()
        self._hotkeys()

    # -- wiring -----------------------------------------------------------------------------------
    def _connect(self) -> None:
        s = self.session

        @self.gui_source.on_update
        def _(event) -> None:
            if event.client is not None:
                s.select_label(self.gui_source.value)

        self.gui_refresh.on_click(lambda _: s.refresh_sources())

        @self.gui_timeline.on_update
        def _(event) -> None:
            if event.client is not None:  # the user moved it (the driver's own updates have no client)
                s.change(lambda p: p.seek(self.gui_timeline.value))

        self.gui_play.on_click(lambda _: s.change(lambda p: p.toggle()))

        @self.gui_transport.on_click
        def _(event) -> None:
            action = {TRANSPORT[0]: lambda p: p.jump(-1), TRANSPORT[1]: lambda p: p.step(-1),
                      TRANSPORT[2]: lambda p: p.step(1), TRANSPORT[3]: lambda p: p.jump(1)}[event.target.value]
            s.change(action)

        @self.gui_speed.on_update
        def _(_event) -> None:
            speed = pb.parse_speed(self.gui_speed.value)
            s.change(lambda p: setattr(p, "speed", speed))

        toggles = ((self.gui_cells, "cells"), (self.gui_per_player, "per_player"), (self.gui_delaunay, "delaunay"),
                   (self.gui_trees, "trees"), (self.gui_trails, "trails"), (self.gui_owner, "owner"),
                   (self.gui_numbers, "numbers"), (self.gui_control, "control"))
        for handle, name in toggles:
            handle.on_update(lambda event, name=name: s.set_overlays(**{name: bool(event.target.value)}))
        self.gui_trail_s.on_update(lambda e: s.set_overlays(trail_seconds=float(e.target.value)))
        self.gui_clip_here.on_click(lambda _: self._clip_around_current())
        self.gui_export_mp4.on_click(lambda _: self._export("mp4"))
        self.gui_export_gif.on_click(lambda _: self._export("gif"))

    def _hotkeys(self) -> None:
        s = self.session
        g = self.client.gui
        keys = [
            ("Play / pause", "space", lambda p: p.toggle()),
            ("Step back", "arrowleft", lambda p: p.step(-1)),
            ("Step forward", "arrowright", lambda p: p.step(1)),
            ("Step back (J)", "J", lambda p: p.step(-1)),
            ("Play / pause (K)", "K", lambda p: p.toggle()),
            ("Step forward (L)", "L", lambda p: p.step(1)),
            ("Previous goal or kick-off", "pageup", lambda p: p.jump(-1)),
            ("Next goal or kick-off", "pagedown", lambda p: p.jump(1)),
            ("Go to start", "home", lambda p: p.seek(0)),
            ("Go to end", "end", lambda p: p.seek(p.last)),
        ]
        self.commands = []
        for label, key, fn in keys:
            cmd = g.add_command(label, hotkey=key)
            cmd.on_trigger(lambda _event, fn=fn: s.change(fn))
            self.commands.append(cmd)

    # -- called by the session --------------------------------------------------------------------
    def set_sources(self, labels: list[str], current: str | None) -> None:
        self.gui_source.options = tuple(labels)
        if current is not None:
            self.gui_source.value = current

    def on_feed(self, feed, label: str | None) -> None:
        """A new source (listed as ``label``): size the timeline and clip to it; playback controls
        only for replays."""
        replay = isinstance(feed, ReplayFeed)
        self.gui_playback.visible = replay
        self.gui_export.visible = replay
        if replay:
            last = max(feed.playback.last, 1)
            self.gui_timeline.max = last
            self.gui_timeline.value = feed.playback.frame
            self.gui_clip.max = last
            start = feed.playback.frame
            self.gui_clip.value = (min(start, last - 1), min(last, start + int(20 * feed.playback.frame_rate_hz)))
            self.gui_speed.value = pb.speed_label(feed.playback.speed)
        if label is not None and self.gui_source.value != label:
            self.gui_source.value = label

    def show_position(self, playback: pb.Playback) -> None:
        if self.gui_timeline.value != playback.frame:
            self.gui_timeline.value = playback.frame
        label = "Pause" if playback.playing else "Play"
        if self.gui_play.label != label:
            self.gui_play.label = label

    def set_hud(self, text: str) -> None:
        self.gui_hud.content = text

    def notify(self, title: str, body: str) -> None:
        self.client.add_notification(title, body, auto_close_seconds=6.0, color="red")

    def fit_camera(self, pitch: Pitch) -> None:
        """Look straight down on the whole pitch (screen up = +y, so the left team is on the left).

        The canvas takes its final size only once the docked panel is laid out (seconds after
        the page opens on software WebGL), and again whenever the window is resized: the fit is
        redone whenever the client reports a new aspect ratio, so both goals stay in view.
        """
        self._fit_pitch = pitch
        self._fit(pitch)
        if not self._fit_hooked:
            self._fit_hooked = True
            self.client.camera.on_update(self._refit)

    def _refit(self, cam) -> None:
        if self._fit_pitch is not None and self._fit_aspect is not None and cam.aspect \
                and abs(cam.aspect - self._fit_aspect) > 0.01:
            self._fit(self._fit_pitch)

    def _fit(self, pitch: Pitch) -> None:
        cam = self.client.camera
        fov = cam.fov if cam.fov and cam.fov > 0 else math.radians(50)
        aspect = cam.aspect if cam.aspect and cam.aspect > 0 else 4 / 3
        self._fit_aspect = aspect
        margin = max(pitch.margin, pitch.length / 25)
        half_h = pitch.width / 2 + margin
        half_w = pitch.length / 2 + margin
        height = 1.02 * max(half_h, half_w / aspect) / math.tan(fov / 2)
        cam.up_direction = (0.0, 0.0, 1.0)
        cam.position = (0.0, -1e-3 * height, height)  # position first: it drags look_at along
        cam.look_at = (0.0, 0.0, 0.0)

    # -- clip export ------------------------------------------------------------------------------
    def _clip_around_current(self) -> None:
        feed = self.session.replay()
        if feed is None:
            return
        rate = feed.playback.frame_rate_hz
        i = feed.playback.frame
        self.gui_clip.value = (max(0, i - int(5 * rate)), min(feed.playback.last, i + int(10 * rate)))

    def _export(self, fmt: str) -> None:
        start, stop = (int(v) for v in self.gui_clip.value)
        note = self.client.add_notification("Exporting", f"Rendering frames {start}–{stop} as {fmt.upper()}…",
                                            loading=True, with_close_button=False)

        def work() -> None:
            try:
                name, blob = self.session.export_clip(start, stop, fmt)
            except MatchlabError as exc:
                note.remove()
                self.notify("Export failed", str(exc))
                return
            note.remove()
            self.client.send_file_download(name, blob, save_immediately=True)

        threading.Thread(target=work, name="viewer-export", daemon=True).start()


def build(session) -> ViewerGui:
    return ViewerGui(session)
