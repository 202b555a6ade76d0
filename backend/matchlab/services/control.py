"""Controlled matches: the representative controller drives one simulated team against another
(thesis §5.4's second experiment: "For each of our generated strategies, we run one match
against a traditional role-based team"), scored as Tables 5.6-5.8 score it, and stored.

This composes the two pure halves: :class:`matchlab.teams.controller.ControllerBrain` (the
controller of :mod:`matchlab.control`) decides targets from each camera frame the simulated
vision gives our team, the motion stage drives the robots there, :mod:`matchlab.services.simulation`
plays and records the match. What the controller decided in every frame (targets, play, whether its
targets met the representative, its latency) is kept beside the match as a ``control-track``
artifact, so a replay can show the controller's overlay and the evaluation can be recomputed.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace

import numpy as np

from matchlab.concepts.mining.hubs import thin_evidence
from matchlab.control import ControllerSettings, Strategy
from matchlab.control.ballplay import BallPlaySettings
from matchlab.control.evaluate import Reproduction, reproduction
from matchlab.errors import NotFoundError
from matchlab.model.frame import Frame
from matchlab.model.match import Match
from matchlab.services import simulation
from matchlab.sim.match import MatchConfig
from matchlab.teams import BrainTeam
from matchlab.teams.controller import ControllerBrain
from matchlab.teams.spec import StrategySpec

TRACK_KIND = "control-track"
# "thesis": Listing 5.4 as worded (a variable counts as overvalued once over its maximum);
# "thesis-full": counted as overvalued at its maximum, the reading the thesis's own Table 5.6 implies
METHODS = {"ours": ControllerSettings(), "thesis": ControllerSettings.thesis(),
           "thesis-full": ControllerSettings.thesis(greedy_full=True)}
# ball play (goalkeeper, ball carrier, defender) with our method; the thesis's methods place every
# robot by the representative, as the thesis's controller does (the reference Table 5.6 compares with)
BALL_PLAY = {"ours": BallPlaySettings(), "thesis": None, "thesis-full": None}


def ball_play_for(method: str, on: bool | None = None) -> BallPlaySettings | None:
    """Ball play's settings for a match of ``method``: its default (``on`` None), or on/off."""
    if on is None:
        return BALL_PLAY.get(method)
    return BallPlaySettings() if on else None


@dataclass(frozen=True, eq=False)
class ControlTrack:
    """The controller's decisions in every frame of a match (T frames, N robots): ``targets``
    (T, N, 2) m, NaN before the first decision; ``plays`` (T,) "IN HOME" / "IN AWAY" / "";
    ``decided`` (T,) bool, its targets met the whole representative; ``latency_s`` (T,)."""

    targets: np.ndarray
    plays: np.ndarray
    decided: np.ndarray
    latency_s: np.ndarray

    def to_npz_bytes(self) -> bytes:
        buf = io.BytesIO()
        np.savez_compressed(buf, targets=self.targets.astype(np.float32), plays=self.plays.astype(str),
                            decided=self.decided, latency_s=self.latency_s.astype(np.float32))
        return buf.getvalue()

    @classmethod
    def from_npz_bytes(cls, blob: bytes) -> "ControlTrack":
        with np.load(io.BytesIO(blob)) as z:
            return cls(z["targets"].astype(np.float64), z["plays"].astype(object), z["decided"].astype(bool),
                       z["latency_s"].astype(np.float64))


def latency_stats(latency_s: np.ndarray) -> dict:
    lat = np.asarray(latency_s, dtype=np.float64)
    lat = lat[np.isfinite(lat) & (lat > 0)]
    if not len(lat):
        return {"frames": 0}
    return {"frames": int(len(lat)), "p50_ms": round(float(np.percentile(lat, 50)) * 1e3, 3),
            "p99_ms": round(float(np.percentile(lat, 99)) * 1e3, 3), "max_ms": round(float(lat.max()) * 1e3, 3)}


@dataclass(frozen=True, eq=False)
class ControlledMatch:
    sim: simulation.SimulatedMatch
    strategy: Strategy
    settings: ControllerSettings
    track: ControlTrack
    reproduction: tuple[Reproduction, ...]
    errors: int = 0
    ball: BallPlaySettings | None = None

    @property
    def match(self) -> Match:
        return self.sim.match

    def summary(self) -> dict:
        s = simulation.summary(self.sim)
        live = play_on(self.match)
        s.update({
            "strategy": self.strategy.name, "method": self.settings.method, "settings": self.settings.to_dict(),
            "ball_play": None if self.ball is None else asdict(self.ball),
            "frames_evaluated": int(live.sum()), "reproduction": [r.to_dict() for r in self.reproduction],
            "targets_met_pct": round(100.0 * float(self.track.decided[live].mean()), 2) if live.any() else None,
            "latency": latency_stats(self.track.latency_s), "controller_errors": self.errors,
        })
        return s


def play_on(match: Match) -> np.ndarray:
    """(T,) bool: the frames in play (kick-off placements and goal pauses are the referee's, not
    the controller's, formations)."""
    names = np.array([n == "play_on" for n in match.playmode_names], dtype=bool)
    return names[match.playmode] if len(names) else np.zeros(match.n_frames, dtype=bool)


def evaluate(strategy: Strategy, match: Match, team: int = 0) -> tuple[Reproduction, ...]:
    """Tables 5.6-5.8 on the frames in play of a controlled match (our team on side ``team``)."""
    live = play_on(match)
    return tuple(reproduction(strategy, match.players[live], match.ball[live], match.pitch, team))


def team_name(strategy: Strategy) -> str:
    return strategy.name.replace(" ", "-")


def live_meta(strategy: Strategy, cfg: MatchConfig):
    """The live channel's description of a controlled match (our team named by its strategy)."""
    meta = simulation.channel_meta(cfg)
    return replace(meta, team_names=(team_name(strategy), cfg.away))


def controlled_team(strategy: Strategy, settings: ControllerSettings, cfg: MatchConfig,
                    ball: BallPlaySettings | None = None) -> BrainTeam:
    """A team of :class:`~matchlab.teams.controller.ControllerBrain` for a match of ``cfg`` (either
    end: the brain sees its own frame), with ball play when ``ball`` is given."""
    settings = replace(settings, team=0, frame_period=cfg.frame_s)  # the snapshot is in our own frame
    return BrainTeam(ControllerBrain(strategy, settings, ball=ball), name=team_name(strategy))


def play(strategy: Strategy, settings: ControllerSettings, cfg: MatchConfig, *,
         progress: Callable[[float], None] | None = None, live: Callable[[Frame], None] | None = None,
         ball: BallPlaySettings | None = None, away=None) -> ControlledMatch:
    """Our team (left, defending x < 0) played by :class:`~matchlab.teams.controller.ControllerBrain`
    with ``strategy`` against ``cfg.away``, or against the team object ``away`` (:func:`opponent_team`)
    when given; every frame's decision kept in the track. With ``ball`` settings, ball play
    (:mod:`matchlab.control.ballplay`) pins a goalkeeper, a ball carrier and a defender each frame
    and the representative is rebuilt by the others."""
    cfg = cfg.checked()
    lg = cfg.make_league()
    settings = replace(settings, team=0, frame_period=cfg.frame_s)  # the snapshot is in our own frame
    team = controlled_team(strategy, settings, cfg, ball)
    frames = int(round(cfg.minutes * 60.0 / cfg.frame_s)) + 1
    n = lg.robots_per_team
    targets = np.full((frames, n, 2), np.nan)
    plays = np.full(frames, "", dtype=object)
    decided = np.zeros(frames, dtype=bool)
    latency = np.zeros(frames)
    errors = 0

    def on_frame(i, st, mode, score, turns) -> None:
        nonlocal errors
        frame = simulation.live_frame(i, st, mode, score) if live is not None else None
        turn = turns.get(0)
        if turn is not None:
            d = turn.decision
            errors += d.error is not None
            if d.detail is not None:
                c = d.detail  # the controller's own account: play, requirements met
                targets[i], plays[i], decided[i], latency[i] = d.targets[:, :2], c.play or "", c.reproduced, turn.think_s
                if frame is not None:
                    t = np.full(frame.players.shape, np.nan)
                    t[0, : d.n] = d.targets[:, :2]
                    frame = replace(frame, targets=t, control=d.overlay)
        if frame is not None:
            live(frame)

    other = cfg.away if away is None else away.name
    name = f"control-{cfg.league}-{team.name}-{settings.method}-v-{other}-seed{cfg.seed}-{cfg.minutes:g}min.jsonl"
    extra = {"strategy": strategy.to_dict(), "settings": settings.to_dict()}
    if ball is not None:  # a thesis-method match stays byte for byte what it was
        extra["ball_play"] = asdict(ball)
    sim = simulation.simulate(cfg, progress=progress, on_frame=on_frame, home=team, away=away, name=name,
                              extra_meta={"control": extra})
    T = sim.match.n_frames
    track = ControlTrack(targets[:T], plays[:T], decided[:T], latency[:T])
    return ControlledMatch(sim, strategy, settings, track, evaluate(strategy, sim.match), errors, ball)


def opponent_team(strategy: Strategy, settings: ControllerSettings, cfg: MatchConfig,
                  ball: BallPlaySettings | None = None) -> BrainTeam:
    """A controlled team to play against (the right side): :func:`controlled_team` named
    ``opp-<strategy>`` (so a strategy can meet itself)."""
    team = controlled_team(strategy, settings, cfg, ball)
    team.name = f"opp-{team.name}"
    return team


def stored_forms(cm: ControlledMatch) -> tuple[bytes, bytes]:
    """The compressed match and control track, made before the write transaction :func:`store` runs in."""
    return cm.match.to_npz_bytes(), cm.track.to_npz_bytes()


def store(session, cm: ControlledMatch, forms: tuple[bytes, bytes] | None = None) -> tuple[int, bool]:
    """(match id, created): the match and its control track (kept by the match's sha256);
    ``forms`` from :func:`stored_forms` (made here when not given)."""
    from matchlab.store.artifacts import put_artifact

    match_blob, track_blob = stored_forms(cm) if forms is None else forms
    match_id, created = simulation.store(session, cm.sim, match_blob)
    payload = {"strategy": cm.strategy.to_dict(), "settings": cm.settings.to_dict(), "summary": cm.summary()}
    put_artifact(session, TRACK_KIND, cm.match.meta.source_sha256, payload=payload, blob=track_blob,
                 match_id=match_id)
    return match_id, created


def load_track(session, match_id: int) -> tuple[Strategy, ControlTrack, dict] | None:
    """The strategy, the control track and the stored summary of a controlled match (None for
    a match no controller played)."""
    import json

    from matchlab.store import matches as match_store
    from matchlab.store.artifacts import get_artifact

    try:
        row = match_store.get_match_row(session, match_id)
    except NotFoundError:
        return None
    art = get_artifact(session, TRACK_KIND, row.sha256)
    if art is None or art.blob is None:
        return None
    payload = json.loads(art.payload or "{}")
    return Strategy.from_dict(payload["strategy"]), ControlTrack.from_npz_bytes(art.blob), payload.get("summary", {})


# -- strategies: built-in (Table 5.1) and made from stored hubs ---------------------------------

STRATEGY_KIND = "strategy"


def _sizes(session, run) -> tuple[int, int]:
    """(measured, controlled) team sizes of an analysis run: RoboCup runs are 11 a side."""
    import json

    from matchlab.store import matches as match_store

    leagues = set()
    for mid in json.loads(run.match_ids_json or "[]"):
        try:
            leagues.add(match_store.get_match_row(session, int(mid)).league)
        except NotFoundError:
            continue
    return (11 if (not leagues or "robocup2d" in leagues) else 5, 5)


def hub_representative(session, run_id: int, hub_id: int):
    """The play representative of stored hub ``hub_id`` of analysis ``run_id`` (§5.2: its
    rebuildable variables plus the concept's common ones, rescaled to 5 a side)."""
    import json

    from matchlab.control.hubs import HubVariable, representative_from_hub
    from matchlab.store import analyses
    from matchlab.store.models import HubRow
    from matchlab.store.rows import get_row

    run = analyses.get_run(session, run_id)
    hub = get_row(session, HubRow, hub_id)
    if hub is None or hub.run_id != run.id:
        raise NotFoundError(f"hub {hub_id} of analysis run {run_id} not found")
    names, rels = json.loads(hub.variables_json), json.loads(hub.relations_json)
    thresholds = json.loads(hub.thresholds_json or "[]") or [None] * len(names)
    hub_vars = [HubVariable(n, r, float(t)) for n, r, t in zip(names, rels, thresholds) if t is not None]
    summary = json.loads(run.summary_json or "{}")
    common = [HubVariable(c["name"], "=", float(c["value"])) for c in summary.get("common", [])
              if c.get("value") is not None]
    rep = representative_from_hub(run.concept, hub_vars, common, sizes=_sizes(session, run),
                                  source=f"analysis {run.id} hub {hub.id}")
    warning = thin_evidence(hub.support)
    return rep if warning is None else replace(rep, notes=(f"warning: {warning}", *rep.notes))


def strategy_warnings(strategy: Strategy) -> list[str]:
    """The warnings its plays carry (a hub with thin evidence), each with the play it concerns."""
    return [f"{p.play} ({p.source}): {n.removeprefix('warning: ')}" for p in strategy.plays for n in p.notes
            if n.startswith("warning: ")]


def strategy_from_hubs(session, picks, *, base: int = 1, name: str | None = None) -> Strategy:
    """A strategy whose plays come from stored hubs ``picks`` [(run id, hub id), ...], at most
    one per play; a play no hub gives comes from built-in strategy ``base``."""
    from matchlab.control import builtin
    from matchlab.errors import AnalysisError

    plays = {}
    for run_id, hub_id in picks:
        rep = hub_representative(session, int(run_id), int(hub_id))
        if rep.play in plays:
            raise AnalysisError(f"two hubs for {rep.play}: {plays[rep.play].source} and {rep.source}")
        plays[rep.play] = rep
    if not plays:
        raise AnalysisError("no hub given")
    fallback = builtin(base)
    both = tuple(plays.get(p, fallback.play(p)) for p in ("IN HOME", "IN AWAY"))
    sources = ", ".join(p.source for p in both)
    return Strategy(name or f"hubs ({sources})", both, f"from stored hubs: {sources}")


def save_strategy(session, strategy: Strategy) -> int:
    """Store a strategy (once per definition); its id names it as ``stored:ID``."""
    from matchlab.store.artifacts import artifact_key, put_artifact

    d = strategy.to_dict()
    return put_artifact(session, STRATEGY_KIND, artifact_key("strategy", d), payload=d).id


def list_strategies(session) -> list[dict]:
    """The built-in strategies (Table 5.1) and the stored ones, each with its spec and plays."""
    import json

    from matchlab.control import builtin_strategies
    from matchlab.store.artifacts import list_artifacts

    out = [{"spec": str(i + 1), "builtin": True, **s.to_dict()} for i, s in enumerate(builtin_strategies())]
    for row in list_artifacts(session, STRATEGY_KIND, limit=500):
        out.append({"spec": f"stored:{row.id}", "builtin": False, "id": row.id, **json.loads(row.payload or "{}")})
    return out


def resolve_strategy(spec: StrategySpec, session=None) -> Strategy:
    """A controller's strategy: ``spec`` a built-in one (Table 5.1) or ``stored:ID`` (needs a
    session). The edges hand the parsed value; text (the learning job's parameters, tests) is
    parsed here."""
    import json

    from matchlab.control import builtin
    from matchlab.errors import AnalysisError
    from matchlab.store.artifacts import get_artifact_by_id

    spec = StrategySpec.parse(spec)  # a no-op on a StrategySpec
    if not spec.controller:
        raise AnalysisError(f"strategy {spec} is not the controller's: a built-in number 1-5 (thesis Table 5.1) or "
                            f"stored:ID")
    if spec.kind == "builtin":
        return builtin(spec.number)
    if session is None:
        raise AnalysisError("a stored strategy needs the database")
    row = get_artifact_by_id(session, STRATEGY_KIND, spec.id)
    if row is None:
        raise NotFoundError(f"strategy {spec} not found")
    return Strategy.from_dict(json.loads(row.payload))


def load_strategy(database_url: str, spec: StrategySpec) -> Strategy:
    """:func:`resolve_strategy` in a read transaction of its own, opened only for a stored one
    (the lab's owners load a strategy before the loop starts: the loop never opens the store)."""
    if spec.kind != "stored":
        return resolve_strategy(spec)
    from matchlab.store.db import read_scope

    with read_scope(database_url) as session:  # a read: no write lock while a lab opens
        return resolve_strategy(spec, session)


def strategy_choices(database_url: str) -> list[dict]:
    """The controller's strategies for the Lab page: Table 5.1's and those made from stored hubs."""
    from matchlab.store.db import read_scope

    with read_scope(database_url) as session:  # a read: no write lock for a page's options
        rows = list_strategies(session)
    return [{"spec": r["spec"], "name": f"{r['spec']}: {r['name']}" if r.get("builtin") else f"{r['spec']} ({r['name']})",
             "description": r.get("description", "")} for r in rows]


# -- Table 5.6: the controller alone and in simulation, beside the thesis ------------------------


def simulated_frames(n: int, *, seed: int = 0, matches: int = 2, minutes: float = 3.0,
                     progress: Callable[[float], None] | None = None):
    """``n`` frames in play drawn from ``matches`` simulated matches of two role-based teams
    (seeds ``seed``...), both teams' views (§5.4: "1000 randomly selected frames of recorded
    Mirosot data"; we have no recorded Mirosot data, so the simulator records it)."""
    from matchlab.control.evaluate import join_frames, sample_frames
    from matchlab.sim.match import run_match

    sets = []
    per = -(-n // (2 * matches))
    for k in range(matches):
        m = run_match(MatchConfig(home="role", away="role", minutes=minutes, seed=seed + k),
                      progress=None if progress is None else (lambda f, k=k: progress((k + f) / matches)))
        pool = np.flatnonzero(play_on(m))
        for team in (0, 1):
            sets.append(sample_frames(m, per, team=team, seed=seed + 2 * k + team, frames=pool))
    joined = join_frames(sets, f"{matches} simulated role-based matches, seeds {seed}-{seed + matches - 1}")
    keep = np.random.default_rng(seed).permutation(len(joined))[:n]
    from matchlab.control.evaluate import FrameSet

    return FrameSet(joined.ball[keep], joined.home[keep], joined.away[keep], joined.pitch, joined.source)


def table_5_6(numbers, methods: dict[str, ControllerSettings], *, frames: int = 1000, seed: int = 0,
              simulate: bool = False, minutes: float = 10.0, progress: Callable[[float, str], None] | None = None
              ) -> dict:
    """Table 5.6 for the built-in strategies ``numbers`` and each method: the controller alone on
    ``frames`` simulated frames and, with ``simulate``, one ``minutes`` match per strategy and
    method against the role-based team; the thesis's figures beside them."""
    from matchlab.control import builtin
    from matchlab.control.evaluate import THESIS_TABLE_5_6, controller_alone

    say = progress or (lambda f, m: None)
    say(0.0, "simulating the frames")
    fs = simulated_frames(frames, seed=seed, progress=lambda f: say(0.2 * f, "simulating the frames"))
    rows, steps, done = [], len(numbers) * len(methods) * (2 if simulate else 1), 0
    for number in numbers:
        strategy = builtin(number)
        alone, sim = {}, {}
        for name, settings in methods.items():
            alone[name] = {r.play: r for r in controller_alone(strategy, fs, settings)[0]}
            done += 1
            say(0.2 + 0.8 * done / steps, f"strategy {number}, {name}: controller alone")
            if simulate:
                cm = play(strategy, settings, MatchConfig(away="role", minutes=minutes, seed=seed),
                          ball=BALL_PLAY.get(name))
                sim[name] = {r.play: r for r in cm.reproduction}
                done += 1
                say(0.2 + 0.8 * done / steps, f"strategy {number}, {name}: simulated match")
        for p in ("IN HOME", "IN AWAY"):
            (tf, tv) = THESIS_TABLE_5_6[(p, number)]
            row = {"play": p, "strategy": number, "published": {"controller": [tf[0], tv[0]],
                                                                "simurosot": [tf[1], tv[1]], "mirosot": [tf[2], tv[2]]}}
            rep = strategy.play(p)
            row["variables"] = [f"{q.label}{q.relation}{q.robots}" for q in rep.requirements]
            for name in methods:
                r = alone[name][p]
                # Tables 5.7 / 5.8: each variable's mean over the frames, beside the representative
                row[name] = {"controller": [round(r.frames_reproduced, 1), round(r.variables_met, 1)],
                             "frames": r.frames, "controller_means": [round(x, 2) for x in r.means]}
                if simulate:
                    s = sim[name][p]
                    row[name]["simulation"] = [round(s.frames_reproduced, 1), round(s.variables_met, 1)]
                    row[name]["simulation_frames"] = s.frames
                    row[name]["simulation_means"] = [round(x, 2) for x in s.means]
            rows.append(row)
    return {"frames": len(fs), "source": fs.source, "seed": seed, "minutes": minutes if simulate else None,
            "methods": {k: v.method for k, v in methods.items()}, "rows": rows}
