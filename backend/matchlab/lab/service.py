"""The service's lab: at most one :class:`~matchlab.lab.process.LabProcess`, its latest status, its
events, its live channel (``lab``: the pitch with the controller's overlay for the viewer and the
Lab page) and the matches its sessions were stored as. What the API's lab routes call."""

from __future__ import annotations

import logging
import threading
import time
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from matchlab.errors import ConflictError, MatchlabError
from matchlab.lab import LabError
from matchlab.lab.config import LabConfig
from matchlab.lab.process import LabProcess
from matchlab.live import ChannelClosed, ChannelMeta, Hub
from matchlab.model.frame import Frame
from matchlab.robots.league import league as league_named

CHANNEL = "lab"
log = logging.getLogger(__name__)


class LabService:
    def __init__(self, *, data_dir: Path, database_url: str, hub: Hub | None = None, recordings=None):
        """``recordings``: what stores a session's files as matches (the application layer's
        :mod:`matchlab.services.lab_sessions`, given by the API); None keeps them on disk."""
        self.data_dir = Path(data_dir)
        self.recordings = recordings
        self.database_url = database_url
        self.hub = hub
        self.proc: LabProcess | None = None
        self.config: LabConfig | None = None
        self.events: deque[dict] = deque(maxlen=500)
        self.sessions: deque[dict] = deque(maxlen=50)
        self._seq = 0
        self._lock = threading.RLock()  # open / close
        self._events_lock = threading.Lock()  # the pipe's reader adds events while open_lab waits
        self._channel = None
        self._side: str | None = None  # the goal the open lab defends, once it knows
        self._frame_error = ""
        # Stops and e-stops run here, never in a pool the web layer shares with event streams or
        # database reads: nothing can queue in front of them (api/routes/lab.py)
        self.stop_pool = ThreadPoolExecutor(max_workers=2, thread_name_prefix="lab-estop")

    # -- messages from the child --------------------------------------------------------------------
    def _on_message(self, kind: str, payload) -> None:
        if kind == "event":
            self._add_event(payload)
            if isinstance(payload, dict) and payload.get("side"):
                self._side = payload["side"]
            if isinstance(payload, dict) and payload.get("paths"):
                self._store_later([Path(p) for p in payload["paths"]])
        elif kind == "frame":
            if self._channel is None and self.config is not None and self.open:
                # opened at the first frame: by then the loop knows which goal we defend
                side = self._side or self.config.side
                self._open_channel(self.config, side)
            if self._channel is None:  # the first frames before the process handle is ours
                return
            try:
                self._channel.publish(Frame.from_dict(payload))
            except ChannelClosed:  # the lab is shutting down
                pass
            except MatchlabError as exc:  # a frame the live protocol refuses: the loop goes on, say why once
                if not self._frame_error:
                    self._frame_error = str(exc)
                    log.warning("lab frame not published: %s", exc)
        elif kind == "closed":
            self._add_event({"t": time.time(), "kind": "close", "state": "closed", "message": f"lab closed: {payload}"})
            self._close_channel()

    def _store_later(self, paths: list[Path] | None) -> None:
        """Store recorded files (None: whatever an earlier session left) off the pipe's thread."""
        if self.recordings is None:
            return

        def store() -> None:
            if paths is None:
                results = self.recordings.store_left_behind(self.data_dir, self.database_url)
            else:
                results = []
                for p in paths:
                    try:
                        results.append(self.recordings.store_recording(p, self.database_url))
                    except Exception as exc:  # the file stays for the next start; say so
                        results.append({"name": p.name, "error": str(exc)})
            for out in results:
                if out is None:
                    msg = "session too short to store"
                elif "error" in out:
                    msg = f"{out['name']} not stored (kept for the next start): {out['error']}"
                else:
                    self.sessions.appendleft(out)
                    msg = f"session stored as match #{out['match_id']} ({out['frames']} frames)"
                self._add_event({"t": time.time(), "kind": "recording", "state": "", "message": msg, "result": out})

        threading.Thread(target=store, name="lab-store", daemon=True).start()

    def _add_event(self, ev: dict) -> None:
        with self._events_lock:
            self._seq += 1
            self.events.append({**ev, "seq": self._seq})

    # -- commands -----------------------------------------------------------------------------------
    @property
    def open(self) -> bool:
        return self.proc is not None and self.proc.alive

    def open_lab(self, config: LabConfig) -> dict:
        with self._lock:
            if self.open:
                raise ConflictError("a lab is already open: close it first")
            cfg = config
            strategy = self._stored_strategy(cfg)  # before the child starts: a bad one is refused here
            if self.proc is not None:  # a faulted lab: its stop repeats until now, and its radio is freed
                self.proc.close()
            self.config = cfg
            self._side = None
            self._close_channel()
            self._store_later(None)  # what a crash or a killed service left behind
            self.proc = LabProcess(cfg, data_dir=self.data_dir, database_url=self.database_url,
                                   on_message=self._on_message, strategy=strategy)
            return self.status()

    def _stored_strategy(self, cfg: LabConfig):
        """The strategy a ``stored:ID`` spec names, from the database (None for any other spec)."""
        from matchlab.services.control import load_strategy

        if cfg.strategy.kind != "stored":
            return None
        try:
            return load_strategy(self.database_url, cfg.strategy)
        except MatchlabError as exc:
            raise LabError(f"strategy {str(cfg.strategy)!r}: {exc}") from None

    def _open_channel(self, cfg: LabConfig, side: str) -> None:
        if self.hub is None:
            return
        lg = league_named(cfg.league, cfg.robots)
        ids = tuple(range(lg.robots_per_team))
        ours = f"{cfg.colour} ({cfg.strategy.label})"
        theirs = "yellow" if cfg.colour == "blue" else "blue"
        try:
            self.hub.close(CHANNEL)  # a channel of that name left by someone else
        except MatchlabError:  # none
            pass
        names = (theirs, ours) if side == "right" else (ours, theirs)
        self._channel = self.hub.open(CHANNEL, ChannelMeta(pitch=lg.pitch, team_names=names, player_ids=(ids, ids),
                                                           league=lg.name, frame_rate_hz=30.0, source="lab"))

    def _close_channel(self) -> None:
        ch, self._channel = self._channel, None
        if ch is not None:
            ch.close()

    def command(self, cmd: str, **args) -> dict:
        if not self.open:
            raise ConflictError("no lab is open")
        self.proc.send(cmd, **args)
        return self.status()

    def estop(self, reason: str = "e-stop from the Lab page") -> dict:
        """Always answers: with no lab open there is nothing to stop; with a faulted one the zeros
        go out from here again."""
        proc = self.proc
        if proc is not None and (self.open or proc.fault is not None):
            confirmed = proc.estop(reason)
            if not confirmed:
                self._add_event({"t": time.time(), "kind": "estop", "state": "faulted",
                                 "message": f"e-stop: zeros sent from the service ({proc.fault or 'the lab process is gone'})"})
        return self.status()

    def close(self) -> dict:
        with self._lock:
            if self.proc is not None:
                self.proc.close()
                self.proc = None
            self._close_channel()
            return self.status()

    def shutdown(self) -> None:
        self.close()
        self.stop_pool.shutdown(wait=False)

    # -- what the page reads ------------------------------------------------------------------------
    def status(self, since: int = 0) -> dict:
        st = dict(self.proc.status or {}) if self.proc is not None else {}
        if self.proc is not None and self.proc.fault is not None:
            st = {**st, "state": "faulted", "reason": self.proc.fault}
        elif not self.open:
            st = {**st, "state": "closed", "reason": (self.proc.closed_reason if self.proc else "") or ""}
        with self._events_lock:
            events = [e for e in self.events if e["seq"] > since]
        return {**st, "open": self.open, "config": None if self.config is None else self.config.to_dict(),
                "channel": CHANNEL if self._channel is not None else None, "events": events[-200:],
                "sessions": list(self.sessions)}
