"""Per-match results computed once and kept as artifacts: the spatial report (thesis §3.4,
Table 3.6, Figs. 3.17-3.18), the events (passes, shots, goals, possession; §4.2-§4.3.1) and the
timeline of moments the match page and the viewer jump between.

Each result has an artifact kind and a key derived from the match's sha256 and the version of
the code that computes it, so a change of code invalidates old results and the API, the
``analyse-match`` job and the viewer all share one stored copy.
"""

from __future__ import annotations

import json
import math
import threading
from collections.abc import Callable
from dataclasses import dataclass

from sqlalchemy.orm import Session

from matchlab import __version__
from matchlab.model.match import Match
from matchlab.store import artifacts as artifact_store
from matchlab.store import matches as match_store
from matchlab.store.db import end_read, url_of, write_scope

SPATIAL_REPORT = "spatial-report"
EVENTS = "events"
TIMELINE = "timeline"
PITCH_MAPS = "pitch-maps"
# Bump a version when its computation changes: old artifacts are then ignored.
CODE_VERSIONS = {
    SPATIAL_REPORT: f"{__version__}+space-1",
    EVENTS: f"{__version__}+events-1",
    TIMELINE: f"{__version__}+timeline-1",
    PITCH_MAPS: f"{__version__}+pitch-maps-1",
}

# Striped locks: a fixed number, so the table never grows with the matches served; two keys
# that share a stripe only compute one after the other.
_LOCKS = tuple(threading.Lock() for _ in range(64))


def json_safe(value):
    """NaN and infinities become null (JSON has no NaN); numpy scalars become Python numbers."""
    if hasattr(value, "item") and not isinstance(value, (list, dict)):
        try:
            value = value.item()
        except (TypeError, ValueError):
            pass
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def compute_spatial_report(match: Match) -> dict:
    from matchlab.spatial import spatial_report

    return spatial_report(match).to_dict()


def compute_events(match: Match) -> dict:
    from matchlab.events import detect_events

    return detect_events(match).to_dict(match)


def compute_timeline(match: Match) -> dict:
    from matchlab.events.timeline import moments

    return {"moments": [m.to_dict() for m in moments(match)]}


def compute_pitch_maps(match: Match) -> dict:
    from matchlab.events import detect_events
    from matchlab.events.pitch_maps import pitch_maps

    return pitch_maps(match, detect_events(match)).to_dict()


COMPUTE: dict[str, Callable[[Match], dict]] = {
    SPATIAL_REPORT: compute_spatial_report,
    EVENTS: compute_events,
    TIMELINE: compute_timeline,
    PITCH_MAPS: compute_pitch_maps,
}


def artifact_key_for(kind: str, match_sha256: str) -> str:
    return artifact_store.artifact_key(match_sha256, CODE_VERSIONS[kind])


def _lock_for(key: str) -> threading.Lock:
    return _LOCKS[hash(key) % len(_LOCKS)]


def computed_once(session: Session, kind: str, match_id: int, load: Callable[[], Match]) -> tuple[dict, bool]:
    """The stored ``kind`` result of match ``match_id``, or computed (from ``load()``) and stored
    now. Returns (payload, cached). Concurrent requests in one process compute it once; the
    stored row is committed at once so waiting requests see it."""
    row = match_store.get_match_row(session, match_id)
    key = artifact_key_for(kind, row.sha256)
    found = artifact_store.get_artifact(session, kind, key)
    if found is not None:
        return json.loads(found.payload), True
    with _lock_for(f"{kind}:{key}"):
        end_read(session)  # a fresh snapshot sees what a concurrent request stored
        found = artifact_store.get_artifact(session, kind, key)
        if found is not None:
            return json.loads(found.payload), True
        match = load()
        end_read(session)  # no snapshot held while computing
        payload = json_safe(COMPUTE[kind](match))
        with write_scope(url_of(session)) as w:  # one insert: the write lock for milliseconds
            artifact_store.put_artifact(w, kind, key, payload=payload, match_id=match_id)
    return payload, False


@dataclass(frozen=True)
class MatchAnalysis:
    """What the ``analyse-match`` job computed, ready to store in the job's final transaction."""

    match_id: int
    payloads: dict[str, dict]
    keys: dict[str, str]

    def summary(self) -> dict:
        out: dict = {"match_id": self.match_id}
        report = self.payloads.get(SPATIAL_REPORT)
        if report:
            out["spatial_report"] = {k: report.get(k) for k in (
                "frames", "team_area_mean_pct", "team_area_max_pct", "possession_margin_pct",
                "ball_area_corr", "ball_area_lag_frames")}
        events = self.payloads.get(EVENTS)
        if events:
            out["teams"] = events.get("teams")
        return out

    def store(self, session: Session) -> dict:
        ids = {}
        for kind, payload in self.payloads.items():
            row = artifact_store.put_artifact(session, kind, self.keys[kind], payload=payload, match_id=self.match_id)
            ids[kind] = row.id
        return {"artifacts": ids}


def analyse_match(session: Session, match_id: int, match: Match, *,
                  progress: Callable[[float, str], None] = lambda f, m: None) -> MatchAnalysis:
    """Compute every per-match result not stored yet (nothing is written here)."""
    row = match_store.get_match_row(session, match_id)
    payloads, keys = {}, {}
    kinds = list(COMPUTE)
    for i, kind in enumerate(kinds):
        key = artifact_key_for(kind, row.sha256)
        keys[kind] = key
        found = artifact_store.get_artifact(session, kind, key)
        progress(i / len(kinds), f"{kind}")
        payloads[kind] = json.loads(found.payload) if found is not None else json_safe(COMPUTE[kind](match))
    progress(1.0, "done")
    return MatchAnalysis(match_id, payloads, keys)
