"""No per-match endpoint answers 500 on odd stored data (issue 27): matches stored before the
upload bounds (or by other means) with huge or infinite coordinates, NaN everywhere, a single
frame, nobody on the pitch, a frozen or tiny clock. Hypothesis draws such matches, stores them
directly (past the readers' checks, as old rows would be) and asks every per-match endpoint;
each answer is a success or a 4xx that says why, never a 5xx."""

from __future__ import annotations

import hashlib
from dataclasses import replace

import numpy as np
from hypothesis import HealthCheck, given, settings as hsettings, strategies as st

from matchlab.io import read_match
from matchlab.store import matches as match_store
from matchlab.store.db import session_scope
from test_upload_bounds import _log

ODD = st.sampled_from([0.0, 1e308, -1e308, np.inf, -np.inf, np.nan, 1e-308, 5.0, -0.0, 1e6])


@st.composite
def odd_matches(draw):
    base = read_match(_log(), name="base.jsonl")
    T = draw(st.integers(1, 4))
    players = base.players[:T].copy()
    ball = base.ball[:T].copy()
    for arr in (players, ball):
        flat = arr.reshape(-1)
        for i in draw(st.lists(st.integers(0, flat.size - 1), max_size=flat.size)):
            flat[i] = draw(ODD)
    if draw(st.booleans()):
        players[:] = np.nan  # nobody on the pitch
    t = base.t[:T].copy()
    clock = draw(st.sampled_from(["ok", "frozen", "huge", "nan"]))
    if clock == "frozen":
        t[:] = 0.0
    elif clock == "huge":
        t[:] = np.arange(T) * 1e308
    elif clock == "nan":
        t[:] = np.nan
    rate = draw(st.sampled_from([30.0, 1e-308, 1e-3, 9999.0]))
    score = base.score[:T].copy()
    if draw(st.booleans()):
        score[:] = np.iinfo(score.dtype).max
    sha = hashlib.sha256(repr((players.tobytes(), ball.tobytes(), t.tobytes(), rate, score.tobytes())).encode())
    meta = replace(base.meta, frame_rate_hz=rate, source_sha256=sha.hexdigest())
    m = replace(base, meta=meta, frame=base.frame[:T], t=t, ball=ball, players=players, playmode=base.playmode[:T],
                score=score, stopped=base.stopped[:T], body=None if base.body is None else base.body[:T])
    return m


ENDPOINTS = ["", "/frames", "/frames?start=0&stop=4&step=1", "/space", "/timeline", "/events", "/pitch-maps", "/cells?frame=0",
             "/cells?frame=3", "/export.mp4?start=0&stop=2", "/export.gif"]


@hsettings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                  HealthCheck.too_slow])
@given(match=odd_matches())
def test_no_per_match_endpoint_answers_500_on_odd_stored_data(client, settings, match):
    with session_scope(settings.resolved_database_url) as s:
        row, _ = match_store.add_match(s, match, name="odd")
        mid = row.id
    for path in ENDPOINTS:
        r = client.get(f"/api/matches/{mid}{path}")
        assert r.status_code < 500, (path, r.status_code, r.text[:300])
    r = client.post(f"/api/matches/{mid}/export.mp4?start=0&stop=1")
    assert r.status_code < 500, ("POST export", r.status_code, r.text[:300])
    r = client.post("/api/jobs", json={"kind": "analyse-match", "params": {"match_id": mid}},
                    headers={"Authorization": "Bearer test-token"})
    assert r.status_code < 500, ("analyse-match", r.status_code, r.text[:300])
