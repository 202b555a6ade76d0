"""One browser tab of the viewer: its own source (a stored match or a live channel), playback
position, overlays and GUI handles (viser client handles, so two tabs watch two matches).

GUI callbacks run on viser's thread pool; they only change state and wake the session's driver
thread, which is the one place that draws (inside ``client.atomic()``). So a slider dragged
quickly produces one redraw per drawing cycle for the newest position, never a pile-up.
"""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from dataclasses import replace

from matchlab.errors import MatchlabError
from matchlab.live.hub import ChannelClosed, Hub
from matchlab.model.colours import team_colours, team_rgb
from matchlab.model.frame import Frame
from matchlab.model.pitch import Pitch
from matchlab.viewer import gui, render
from matchlab.viewer import layers as ly
from matchlab.viewer import scene as sc
from matchlab.viewer.feeds import LiveFeed, ReplayFeed, Selection
from matchlab.viewer.library import MatchLibrary

log = logging.getLogger(__name__)

REPLAY_DRAW_HZ = 30.0  # redraws per second while a replay plays (positions are interpolated)
MAX_LIVE_DRAW_HZ = 120.0


class ViewerSession:
    """The viewer for one client; call :meth:`close` when the client disconnects."""

    def __init__(self, client, library: MatchLibrary, hub: Hub | None, *, initial: Selection | None = None):
        self.client = client
        self.library = library
        self.hub = hub
        self.feed: ReplayFeed | LiveFeed | None = None
        self.overlays = render.Overlays()
        self._lock = threading.RLock()
        self._wake = threading.Event()
        self._dirty = True
        self._closed = False
        self._layers: dict[str, ly.Layer] = {}
        self._layout: tuple | None = None
        self._choices: dict[str, Selection] = {}
        self.frames_drawn = 0
        self.live_frames = 0  # frames of live channels drawn (each a new frame of its channel)
        self.live_last_seq = 0  # the newest of them: its channel's count of frames published then
        self._pending: Selection | None = None  # a live channel asked for before its source started
        self._ended = False  # the live channel shown has ended: keep its last frame on screen
        self._drawn_at: deque[float] = deque(maxlen=240)
        self._last_hud = ""
        self.gui = gui.build(self)
        self.refresh_sources(select=initial)
        self._thread = threading.Thread(target=self._run, name=f"viewer-client-{client.client_id}", daemon=True)
        self._thread.start()

    # -- sources ---------------------------------------------------------------------------------
    def refresh_sources(self, select: Selection | None = None) -> None:
        """Re-read stored matches and live channels into the source dropdown."""
        choices: dict[str, Selection] = {}
        try:
            for c in self.library.choices():
                choices[c.label] = Selection("match", str(c.id))
        except Exception:  # the store may be unreachable; the viewer still shows live channels
            log.exception("viewer: could not list matches")
        for ch in self.hub.channels() if self.hub else []:
            choices[f"live: {ch.name}"] = Selection("live", ch.name)
        self._choices = choices
        current = select or self.selection
        labels = list(choices) or ["(no matches stored yet)"]
        self.gui.set_sources(labels, self.label_of(current))
        if select is None and self._pending is not None and self._pending in choices.values():
            select, self._pending = self._pending, None  # the channel this tab waited for has started
        if not choices and not (select is not None and select.kind == "live"):
            self.gui.set_hud("**No matches stored yet.** Upload a log on the dashboard (or run "
                             "`matchlab import FILES`), then press *Refresh list*.")
        if select is not None and select.kind == "live" and select not in choices.values():
            # a simulation launched with "watch it live" opens its viewer before its job starts:
            # wait for the channel instead of showing some other match
            self._pending = select
            self.gui.set_hud(f"**Waiting for live channel `{select.key}`** to start (a queued simulation "
                             "starts when a worker is free; the match kicks off once this tab watches).")
        elif select is not None and select not in choices.values():
            self.gui.notify("Not found", f"There is no {select.kind} {select.key!r}; pick one from the list.")
        elif current is None and choices and self._pending is None and not self._ended:
            self.select(next(iter(choices.values())))
        elif select is not None:
            self.select(select)

    @property
    def selection(self) -> Selection | None:
        feed = self.feed
        if isinstance(feed, ReplayFeed):
            return Selection("match", str(feed.data.match_id))
        if isinstance(feed, LiveFeed):
            return Selection("live", feed.channel.name)
        return None

    def label_of(self, sel: Selection | None) -> str | None:
        """The source dropdown's label for ``sel`` (None when it is not listed)."""
        return next((k for k, v in self._choices.items() if v == sel), None)

    def select_label(self, label: str) -> None:
        sel = self._choices.get(label)
        if sel is not None and sel != self.selection:
            self.select(sel)

    def select(self, sel: Selection) -> None:
        try:
            if sel.kind == "match":
                feed: ReplayFeed | LiveFeed = ReplayFeed(self.library.load(int(sel.key)))
            else:
                if self.hub is None:
                    raise MatchlabError("live channels are not available")
                feed = LiveFeed(self.hub.get(sel.key))
        except (MatchlabError, ValueError) as exc:
            self.gui.notify("Cannot open", str(exc))
            return
        if isinstance(feed, ReplayFeed) and sel.frame is not None:
            feed.playback.seek(sel.frame)
        with self._lock:
            old, self.feed = self.feed, feed
            self._dirty = True
            self._pending = None
            self._ended = False
        if isinstance(old, LiveFeed):
            old.close()
        self.gui.on_feed(feed, self.label_of(self.selection))
        self._wake.set()

    # -- state changes from the GUI (any thread) --------------------------------------------------
    def replay(self) -> ReplayFeed | None:
        """The stored match this tab plays, or None while it shows a live channel."""
        return self.feed if isinstance(self.feed, ReplayFeed) else None

    def change(self, fn) -> None:
        """Apply ``fn(playback)`` to the replay's playback under the lock and redraw."""
        feed = self.replay()
        if feed is None:
            return
        with self._lock:
            fn(feed.playback)
            self._dirty = True
        self._wake.set()

    def set_overlays(self, **changes) -> None:
        with self._lock:
            self.overlays = replace(self.overlays, **changes)
            self._dirty = True
        self._wake.set()

    # -- the driver thread --------------------------------------------------------------------------
    def _run(self) -> None:
        last = time.perf_counter()
        while not self._closed:
            feed = self.feed
            try:
                if isinstance(feed, LiveFeed):
                    self._live_step(feed)
                    continue
                playing = isinstance(feed, ReplayFeed) and feed.playback.playing
                self._wake.wait(1.0 / REPLAY_DRAW_HZ if playing else 0.5)
                self._wake.clear()
                now = time.perf_counter()
                dt, last = now - last, now
                if not isinstance(feed, ReplayFeed) or feed is not self.feed:
                    continue
                with self._lock:
                    feed.playback.advance(dt)
                    draw = playing or self._dirty
                    self._dirty = False
                if draw:
                    self._draw_replay(feed)
            except ChannelClosed:
                name = feed.channel.name  # type: ignore[union-attr]
                with self._lock:
                    if self.feed is feed:
                        self.feed = None
                        self._ended = True
                # the last frame stays drawn (a finished simulation's final positions and score)
                self._last_hud = f"{self._last_hud}  \n**ended** (channel `{name}` closed)"
                self.gui.set_hud(self._last_hud)
                self.refresh_sources()
            except Exception:  # never let one bad frame kill the tab's viewer
                if self._closed:
                    return
                log.exception("viewer: drawing failed")
                time.sleep(0.5)

    def _live_step(self, feed: LiveFeed) -> None:
        frame = feed.next(timeout=0.25)
        with self._lock:
            dirty, self._dirty = self._dirty, False
        if frame is None and not (dirty and feed.last is not None):
            return
        self._draw_live(feed, frame or feed.last)  # type: ignore[arg-type]
        if frame is not None:
            self.live_frames += 1
            self.live_last_seq = frame.seq
        time.sleep(max(0.0, 1.0 / MAX_LIVE_DRAW_HZ - 0.001))

    # -- drawing ------------------------------------------------------------------------------------
    def _ensure_layers(self, pitch: Pitch, ids, n_slots: int, player_radius: float, key,
                       colours: tuple[str, str] = ("yellow", "red")) -> None:
        layout = (key, n_slots, colours)
        if layout == self._layout:
            return
        for layer in self._layers.values():
            layer.remove()
        s = self.client.scene
        lw = pitch.length / 700
        radius = max(player_radius, pitch.length / 80)
        rgb = team_rgb(colours)
        self._layers = {
            "pitch": ly.PitchLayer(s, "/pitch", pitch),
            "cells": ly.VoronoiLayer(s, "/overlays/voronoi", n_slots, thickness=0.55 * lw,
                                     per_player=self.overlays.per_player, team_rgb=rgb),
            "delaunay": ly.DelaunayLayer(s, "/overlays/delaunay", lw),
            "trees": ly.TeamTreeLayer(s, "/overlays/trees", 2.2 * lw, team_rgb=rgb),
            "trails": ly.TrailLayer(s, "/overlays/trails", 1.2 * lw, pitch.length / 10, team_rgb=rgb),
            "targets": ly.TargetLayer(s, "/overlays/targets", lw, team_rgb=rgb),
            "control": ly.ControlLayer(s, "/overlays/control", pitch, 1.2 * lw),
            "owner": ly.OwnerLayer(s, "/overlays/owner", radius * 1.6, 1.8 * lw, team_rgb=rgb),
            "left": ly.TeamLayer(s, "/players/left", 0, ids[0], n_slots, radius, rgb[0]),
            "right": ly.TeamLayer(s, "/players/right", 1, ids[1], n_slots, radius, rgb[1]),
            "ball": ly.BallLayer(s, "/ball", max(pitch.length / 220, 0.02)),
        }
        self._layout = layout
        self.gui.fit_camera(pitch)

    def _apply_visibility(self, o: render.Overlays) -> None:
        L = self._layers
        L["cells"].visible = o.cells
        L["cells"].set_per_player(o.per_player)
        L["delaunay"].visible = o.delaunay
        L["trees"].visible = o.trees
        L["trails"].visible = o.trails
        L["owner"].visible = o.owner
        L["control"].visible = o.control
        L["left"].numbers_visible = o.numbers
        L["right"].numbers_visible = o.numbers

    def _draw(self, frame: Frame, pitch: Pitch, owner, history, hud: str, kickable: float) -> None:
        o = self.overlays
        fs = sc.build_scene(frame, pitch, cells=o.cells, edges=o.delaunay or o.trees, owner=owner,
                            kickable_distance=kickable)
        with self.client.atomic():
            self._apply_visibility(o)
            L = self._layers
            for name in ("cells", "delaunay", "trees", "owner"):
                L[name].update(fs)
            L["trails"].update(*history)
            L["targets"].update(frame)
            L["control"].update(frame)
            L["left"].update(frame)
            L["right"].update(frame)
            L["ball"].update(frame)
            if o.control and frame.control:
                hud = hud + "  \n" + ly.control_hud(frame.control)
            if hud != self._last_hud:
                self.gui.set_hud(hud)
                self._last_hud = hud
        self.frames_drawn += 1
        self._drawn_at.append(time.perf_counter())

    def _draw_replay(self, feed: ReplayFeed) -> None:
        m = feed.data.match
        meta = m.meta
        self._ensure_layers(meta.pitch, (meta.teams[0].player_ids, meta.teams[1].player_ids), m.n_slots,
                            meta.constants.player_radius, ("match", feed.data.match_id),
                            team_colours(meta.league, meta.params, meta.team_names))
        frame = feed.frame()
        i = feed.playback.frame
        self.gui.show_position(feed.playback)
        self._draw(frame, meta.pitch, feed.data.owner(i), feed.history(self.overlays.trail_seconds),
                   hud_markdown(meta.team_names, frame, f"frame {i} / {m.n_frames - 1}"),
                   meta.constants.kickable_distance)

    def _draw_live(self, feed: LiveFeed, frame: Frame) -> None:
        meta = feed.channel.meta
        n = frame.n_slots
        self._ensure_layers(meta.pitch, meta.player_ids, n, 0.0, ("live", feed.channel.name, id(feed)),
                            meta.colours or team_colours(meta.league, None, meta.team_names))
        rate = feed.channel.stats().rate_hz
        self._draw(frame, meta.pitch, "nearest", feed.history(self.overlays.trail_seconds),
                   hud_markdown(meta.team_names, frame, f"live **{feed.channel.name}** · {rate:.0f} Hz"),
                   meta.kickable_distance)

    def draw_rate_hz(self, window_s: float = 2.0) -> float:
        """Frames drawn per second over the last ``window_s`` (0 while nothing changes)."""
        now = time.perf_counter()
        recent = [t for t in self._drawn_at if now - t <= window_s]
        if len(recent) < 3 or now - recent[-1] > 0.5:
            return 0.0
        return (len(recent) - 1) / (recent[-1] - recent[0])

    # -- export ---------------------------------------------------------------------------------------
    def export_clip(self, start: int, stop: int, fmt: str) -> tuple[str, bytes]:
        feed = self.replay()
        if feed is None:
            raise MatchlabError("export works on stored matches (pick one under Source)")
        data = feed.data
        blob = render.export_clip(data.match, start, stop + 1, overlays=self.overlays, fmt=fmt,
                                  owner=(data.owner_team, data.owner_slot))
        return f"match-{data.match_id}-{start}-{stop}.{fmt}", blob

    def close(self) -> None:
        self._closed = True
        self._wake.set()
        feed = self.feed
        if isinstance(feed, LiveFeed):
            feed.close()
        if self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)


def hud_markdown(team_names: tuple[str, str], frame: Frame, where: str) -> str:
    minutes, seconds = divmod(max(frame.t, 0.0), 60)
    return (f"**{team_names[0]}** {frame.score[0]} – {frame.score[1]} **{team_names[1]}**  \n"
            f"`{frame.playmode or '—'}` · cycle {frame.cycle} · {int(minutes):02d}:{seconds:04.1f}  \n{where}")
