"""Learning from our own matches: the loop of thesis Fig. 5.4 (§5.5) closed on the simulator.

"The data logger accumulates state data over time, and stores it in a log file. The log is then
used as training data from which the abstraction architecture can generate hypotheses and
representatives [...] The representatives are then passed to the controller for implementation."
The thesis ran that loop by hand, off line, on RoboCup logs. Here one call runs it on the
matches our controlled team plays:

1. generation k plays ``matches`` simulated matches of strategy S_k against the opponent
   (:func:`matchlab.services.control.play`, seeds ``seed + k * matches ...``);
2. the play concepts of chapter 4 (IN HOME, IN AWAY and their possession sub-plays) and WINNING
   STRATEGY are abstracted (:func:`matchlab.services.abstraction.abstract`) from every match
   played so far (:func:`criteria`). ``desirable="own"`` (the default) learns from *our team's*
   primitives only. Listing 4.3 calls a primitive desirable when its team's goal difference is
   positive; a team that loses every match has none, so the threshold is our own median:
   desirable = our primitives of matches with a goal difference above the median of our matches
   so far, undesirable = below it, the median itself indifferent (as a draw is in Listing 4.3;
   when every other match lies on one side, the median joins the other side).
   ``desirable="winners"`` is Listing 4.3 as written over both teams' primitives: whichever team
   won a match, ours or the opponent, its primitives are desirable;
3. S_{k+1} takes, per play, the largest rebuildable hub of that play's concepts (§5.2: "Ignoring
   variables which are purely observable, we select [...] the most significant hubs"; Table 5.1
   orders them by rectangle number, here counted over the rebuildable variables only) with the
   concept's common variables; a play whose abstraction gave no rebuildable hub keeps S_k's.

After G generations the learnt strategy (:func:`choose_learnt`: by default the best of those the
run built and played, judged on its own learning matches; ``keep="last"``: S_G) and the starting
one S_0 play the held-out seeds (never used while learning) and are reported side by side, with
95 % intervals.

Everything is computed in memory; :func:`store` then writes the matches (with the controller's
track), the analysis runs with their hubs, the strategies (``stored:ID``, playable by ``control
match`` and the lab) and the learn run that links them to each other, in one transaction (the
job kind's ``write``).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from matchlab.concepts.measure import Measurement
from matchlab.concepts.measure.measurement import measure_concepts
from matchlab.control import Strategy
from matchlab.control.learnt import PLAY_CONCEPTS, Pick, best_pick
from matchlab.errors import AnalysisError
from matchlab.services import abstraction, control
from matchlab.sim.match import MatchConfig

Progress = Callable[[float, str], None]

STRATEGY_CONCEPT = "WINNING STRATEGY"
OUR_TEAM = 0  # control.play drives the left team


@dataclass(frozen=True)
class LearnSettings:
    """One learn run. ``opponent``: role, random, stationary (the simulator's teams) or a
    strategy of ours, 1-5 or stored:ID (played by :func:`control.opponent_team`)."""

    opponent: str = "role"
    start: str = "3"  # 1-5 (Table 5.1) or stored:ID
    generations: int = 3
    matches: int = 4  # per generation
    minutes: float = 2.0
    seed: int = 0
    held_out_seeds: tuple[int, ...] = (9101, 9102)
    method: str = "ours"
    sub_plays: bool = True  # also abstract IHIP / IHOP / IAIP / IAOP as candidates for their half
    max_variables: int = 7  # of a representative's own (Table 5.1's hold 5 to 7)
    desirable: str = "own"  # own: our primitives above our median; winners: Listing 4.3 over both teams
    keep: str = "best"  # the learnt strategy: best (on the matches it played while learning) or last built
    ball_play: bool | None = None  # goalkeeper, carrier and defender before the rebuild; None: the method's default

    def checked(self) -> "LearnSettings":
        """Itself, or :class:`AnalysisError` naming the first impossible setting."""
        if self.method not in control.METHODS:
            raise AnalysisError(f"method: unknown {self.method!r} ({', '.join(control.METHODS)})")
        for name, lo, hi in (("generations", 1, 50), ("matches", 2, 50), ("max_variables", 1, 20)):
            v = getattr(self, name)
            if not isinstance(v, int) or not lo <= v <= hi:
                raise AnalysisError(f"{name} must be an integer in [{lo}, {hi}], not {v!r}")
        if self.desirable not in ("own", "winners"):
            raise AnalysisError(f"desirable must be own or winners, not {self.desirable!r}")
        if self.keep not in ("best", "last"):
            raise AnalysisError(f"keep must be best or last, not {self.keep!r}")
        if not self.held_out_seeds:
            raise AnalysisError("held_out_seeds: give at least one seed")
        used = set(self.learning_seeds())
        clash = sorted(s for s in self.held_out_seeds if s in used)
        if clash:
            raise AnalysisError(f"held_out_seeds: {', '.join(map(str, clash))} also seed learning matches "
                                f"({self.seed}-{self.seed + self.generations * self.matches - 1})")
        self.config(self.seed)  # minutes, opponent
        return self

    def learning_seeds(self, generation: int | None = None) -> list[int]:
        gens = range(self.generations) if generation is None else [generation]
        return [self.seed + g * self.matches + k for g in gens for k in range(self.matches)]

    @property
    def opponent_is_strategy(self) -> bool:
        text = str(self.opponent).strip()
        return text.isdigit() or text.startswith("stored:")

    def config(self, seed: int) -> MatchConfig:
        # a strategy opponent is a team object; the named team only stands in for the checks
        away = "role" if self.opponent_is_strategy else self.opponent
        return MatchConfig(home="role", away=away, minutes=self.minutes, seed=seed).checked()

    def concepts(self) -> tuple[str, ...]:
        plays = [c for cs in PLAY_CONCEPTS.values() for c in (cs if self.sub_plays else cs[:1])]
        return (*plays, STRATEGY_CONCEPT)

    def to_dict(self) -> dict:
        d = dict(self.__dict__)
        d["held_out_seeds"] = list(self.held_out_seeds)
        return d


# -- figures ------------------------------------------------------------------------------------


def goal_figures(goal_differences: Sequence[float], confidence: float = 0.95) -> dict:
    """Mean goal difference with its Student-t interval, and wins / draws / losses."""
    from scipy.stats import t as student

    gd = np.asarray(goal_differences, dtype=np.float64)
    n = int(gd.size)
    out = {"n": n, "goal_difference": float(gd.mean()) if n else None, "interval": None,
           "wins": int((gd > 0).sum()), "draws": int((gd == 0).sum()), "losses": int((gd < 0).sum())}
    if n >= 2:
        half = float(student.ppf(0.5 + confidence / 2, n - 1) * gd.std(ddof=1) / math.sqrt(n))
        out["interval"] = [round(out["goal_difference"] - half, 3), round(out["goal_difference"] + half, 3)]
    if out["goal_difference"] is not None:
        out["goal_difference"] = round(out["goal_difference"], 3)
    return out


# -- one generation's results -------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class PlayedMatch:
    seed: int
    played: control.ControlledMatch
    forms: tuple[bytes, bytes]  # compressed match and track (made before the write transaction)

    @property
    def score(self) -> tuple[int, int]:
        s = self.played.match.meta.final_score
        return int(s[0]), int(s[1])

    @property
    def goal_difference(self) -> int:
        a, b = self.score
        return a - b

    def brief(self) -> dict:
        return {"seed": self.seed, "score": list(self.score), "goal_difference": self.goal_difference,
                "name": self.played.sim.name}


@dataclass(frozen=True, eq=False)
class Generation:
    index: int
    strategy: Strategy  # what it played
    matches: tuple[PlayedMatch, ...]
    corpus: tuple[int, ...]  # indices (in play order over the run) of the matches its abstraction saw
    criteria: tuple[str, str] | None  # (desirable, undesirable) over the outcome columns; None: no contrast
    abstractions: dict = field(default_factory=dict)  # concept -> AbstractionResult
    failures: dict = field(default_factory=dict)  # concept -> why it gave nothing
    picks: dict = field(default_factory=dict)  # play -> Pick (the next strategy's plays)
    next_strategy: Strategy | None = None

    def figures(self) -> dict:
        return goal_figures([m.goal_difference for m in self.matches])


@dataclass(frozen=True, eq=False)
class HeldOut:
    seeds: tuple[int, ...]
    start: tuple[PlayedMatch, ...]
    learnt: tuple[PlayedMatch, ...]

    def report(self) -> dict:
        a = [m.goal_difference for m in self.start]
        b = [m.goal_difference for m in self.learnt]
        return {"seeds": list(self.seeds),
                "start": {**goal_figures(a), "matches": [m.brief() for m in self.start]},
                "learnt": {**goal_figures(b), "matches": [m.brief() for m in self.learnt]},
                # the same seeds for both: the paired difference is the sharper comparison
                "learnt_minus_start": goal_figures(np.subtract(b, a))}


@dataclass(frozen=True, eq=False)
class LearnResult:
    settings: LearnSettings
    start: Strategy
    generations: tuple[Generation, ...]
    learnt: Strategy
    held_out: HeldOut
    timings_s: dict = field(default_factory=dict)


# -- the loop -----------------------------------------------------------------------------------


def _own_rows(m: Measurement, team: int = OUR_TEAM) -> Measurement:
    """The rows of one team's primitives (the other team's matches are not ours to learn from)."""
    keep = [i for i, p in enumerate(m.primitives) if p.team == team]
    return replace(m, primitives=tuple(m.primitives[i] for i in keep), matrix=m.matrix[keep].copy(),
                   input_hash=f"{m.input_hash}:team{team}")


def _joined(parts: Sequence[Measurement]) -> Measurement:
    import hashlib

    first = parts[0]
    shas = tuple(s for p in parts for s in p.match_sha256s)
    key = hashlib.sha256("|".join([first.concept, *(p.input_hash for p in parts)]).encode()).hexdigest()
    return replace(first, primitives=tuple(q for p in parts for q in p.primitives),
                   matrix=np.vstack([p.matrix for p in parts]), input_hash=key, match_sha256s=shas)


def measurements(played: Sequence[PlayedMatch], concepts: Sequence[str], own: bool) -> list[dict[str, Measurement]]:
    """Per match, {concept: its measured primitives}, our team's only when ``own`` (each match is
    measured once per run)."""
    out = []
    for p in played:
        got = measure_concepts([p.played.match], concepts)
        out.append({c: _own_rows(m) if own else m for c, m in got.items()})
    return out


def criteria(goal_differences: Sequence[float], mode: str) -> tuple[tuple[str, str] | None, str]:
    """(desirable, undesirable) expressions over a primitive's outcome columns, or None with the
    reason there is nothing to contrast (module docstring, step 2)."""
    gd = np.asarray(goal_differences, dtype=np.float64)
    if mode == "winners":
        if not (gd != 0).any():
            return None, "every match so far was a draw: no winner to learn from"
        return ("goal_difference > 0", "goal_difference < 0"), ""
    t = float(np.median(gd))
    above, below = bool((gd > t).any()), bool((gd < t).any())
    if not above and not below:
        return None, f"every match so far has goal difference {t:g}: none did better or worse"
    if not below:  # the median is the worst: it is what did not do well
        return (f"goal_difference > {t:g}", f"goal_difference <= {t:g}"), ""
    if not above:
        return (f"goal_difference >= {t:g}", f"goal_difference < {t:g}"), ""
    return (f"goal_difference > {t:g}", f"goal_difference < {t:g}"), ""


def _pool(result: abstraction.AbstractionResult) -> list[tuple[str, object]]:
    """(source, hub) of every hub the run stores (closed, then ranked: as store_run keeps them)."""
    closed = result.closed.hubs if result.closed is not None else ()
    ranked = [h for hs in result.ranked.by_size.values() for h in hs]
    return [("closed", h) for h in closed] + [("ranked", h) for h in ranked]


def _abstract_all(measured: list[dict[str, Measurement]], played: Sequence[PlayedMatch], concepts, seed: int,
                  mode: str):
    """(criteria, {concept: result}, {concept: why not}) over every match played so far."""
    crit, why = criteria([p.goal_difference for p in played], mode)
    results, failures = {}, {}
    if crit is None:
        return None, results, {c: why for c in concepts}
    for c in concepts:
        m = _joined([per[c] for per in measured])
        settings = abstraction.AbstractionSettings(concept=c, desirable=crit[0], undesirable=crit[1], seed=seed)
        try:
            results[c] = abstraction.abstract([], settings, measurement=m)
        except AnalysisError as exc:
            failures[c] = str(exc)
    return crit, results, failures


def _play(strategy: Strategy, settings: LearnSettings, seed: int, say: Callable[[float], None],
          opponent: Strategy | None) -> PlayedMatch:
    cfg, method = settings.config(seed), control.METHODS[settings.method]
    ball = control.ball_play_for(settings.method, settings.ball_play)
    away = None if opponent is None else control.opponent_team(opponent, method, cfg, ball)
    cm = control.play(strategy, method, cfg, progress=say, away=away, ball=ball)
    return PlayedMatch(seed, cm, control.stored_forms(cm))


def learn(settings: LearnSettings, start: Strategy, *, opponent: Strategy | None = None,
          progress: Progress = lambda f, m: None) -> LearnResult:
    """Run the loop of the module docstring (``start`` and, for a strategy opponent,
    ``opponent`` resolved from ``settings.start`` / ``settings.opponent``)."""
    import time

    s = settings.checked()
    if s.opponent_is_strategy != (opponent is not None):
        raise AnalysisError(f"opponent: {s.opponent!r} " + ("is a strategy: resolve it and pass it" if opponent is None
                                                            else "is a team of the simulator, not a strategy"))
    t0 = time.perf_counter()
    n = s.config(s.seed).make_league().robots_per_team
    concepts = s.concepts()
    steps = s.generations * (s.matches + 1) + 2 * len(s.held_out_seeds)
    done = [0]

    def step(message: str) -> Callable[[float], None]:
        k = done[0]
        done[0] += 1
        return lambda f: progress((k + min(max(f, 0.0), 1.0)) / steps, message)

    played: list[PlayedMatch] = []
    measured: list[dict[str, Measurement]] = []
    generations: list[Generation] = []
    current = start
    timings = {"play": 0.0, "measure": 0.0, "abstract": 0.0}
    for g in range(s.generations):
        t = time.perf_counter()
        mine = []
        for k, seed in enumerate(s.learning_seeds(g)):
            mine.append(_play(current, s, seed, step(f"generation {g + 1}/{s.generations}: match {k + 1}/{s.matches}"),
                              opponent))
        timings["play"] += time.perf_counter() - t
        t = time.perf_counter()
        measured += measurements(mine, concepts, own=s.desirable == "own")
        played += mine
        timings["measure"] += time.perf_counter() - t
        say = step(f"generation {g + 1}/{s.generations}: abstracting {len(played)} matches")
        say(0.0)
        t = time.perf_counter()
        crit, results, failures = _abstract_all(measured, played, concepts, s.seed + g, s.desirable)
        picks, plays = {}, []
        for play in PLAY_CONCEPTS:
            got = best_pick(play, {c: (_pool(r), r.classes) for c, r in results.items()}, n, f"generation {g + 1}",
                            s.max_variables)
            if got is None:
                failures.setdefault(play, "no hub with a variable the controller can rebuild")
                plays.append(current.play(play))
                continue
            picks[play], rep = got
            plays.append(rep)
        timings["abstract"] += time.perf_counter() - t
        nxt = current if not picks else Strategy(f"learnt vs {s.opponent} g{g + 1}", tuple(plays),
                                                 f"learnt from our matches vs {s.opponent}, generation {g + 1}")
        generations.append(Generation(g, current, tuple(mine), tuple(range(len(played))), crit, results,
                                      failures, picks, nxt))
        say(1.0)
        current = nxt
    learnt = choose_learnt(generations, start, s.keep)
    t = time.perf_counter()
    start_held = [_play(start, s, seed, step(f"held out: start, seed {seed}"), opponent) for seed in s.held_out_seeds]
    learnt_held = [_play(learnt, s, seed, step(f"held out: learnt, seed {seed}"), opponent)
                   for seed in s.held_out_seeds]
    timings["held_out"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    progress(1.0, "done")
    return LearnResult(s, start, tuple(generations), learnt,
                       HeldOut(tuple(s.held_out_seeds), tuple(start_held), tuple(learnt_held)),
                       {k: round(v, 2) for k, v in timings.items()})


def choose_learnt(generations: Sequence[Generation], start: Strategy, keep: str = "best") -> Strategy:
    """The strategy the run hands on. ``last``: the one built from every match (never played while
    learning). ``best``: of the strategies the run built *and played*, the one with the best mean
    goal difference on its own learning matches (a later one on a tie); chosen on learning seeds
    only, so the held-out seeds still judge it fairly. With nothing built and played (one
    generation), the last one built; with nothing built, ``start``."""
    last = generations[-1].next_strategy if generations else start
    played = [g for g in generations if g.strategy is not start]
    if keep == "last" or not played:
        return last or start
    return max(reversed(played), key=lambda g: g.figures()["goal_difference"]).strategy


# -- the report ---------------------------------------------------------------------------------


def _abstraction_brief(concept: str, result: abstraction.AbstractionResult) -> dict:
    c = result.counts
    return {"concept": concept, "primitives": c["primitives"], "desirable": c["desirable"],
            "undesirable": c["undesirable"],
            "significant": [f"{v.name} {v.relation} {v.threshold:.3g}" for v in result.classes.significant],
            "common": len(result.classes.common), "hubs": len(_pool(result))}


def report(result: LearnResult, refs: dict | None = None) -> dict:
    """The JSON of ``matchlab learn --json``; ``refs`` from :func:`store` adds the stored ids."""
    refs = refs or {}
    gens = []
    for g in result.generations:
        gref = refs.get("generations", [{}] * len(result.generations))[g.index]
        matches = [{**m.brief(), "match_id": mid} for m, mid in
                   zip(g.matches, gref.get("match_ids", [None] * len(g.matches)))]
        hubs = [{**p.brief(), **gref.get("hubs", {}).get(play, {})} for play, p in g.picks.items()]
        gens.append({"generation": g.index + 1, "strategy": gref.get("strategy", g.strategy.name),
                     "strategy_name": g.strategy.name, **g.figures(), "matches": matches,
                     "criteria": None if g.criteria is None else {"desirable": g.criteria[0],
                                                                  "undesirable": g.criteria[1]},
                     "corpus_matches": len(g.corpus), "hubs": hubs,
                     "abstractions": [{**_abstraction_brief(c, r), "analysis": gref.get("analyses", {}).get(c)}
                                      for c, r in g.abstractions.items()],
                     "not_abstracted": g.failures,
                     "next_strategy": gref.get("next_strategy")})
    held = result.held_out.report()
    for side in ("start", "learnt"):
        for m, mid in zip(held[side]["matches"], refs.get("held_out", {}).get(side, [])):
            m["match_id"] = mid
    return {"run_id": refs.get("run_id"), "settings": result.settings.to_dict(),
            "start": {"spec": result.settings.start, **result.start.to_dict()},
            "learnt": {"spec": refs.get("learnt"), "keep": result.settings.keep,
                       "played_in": [g.index + 1 for g in result.generations if g.strategy is result.learnt],
                       **result.learnt.to_dict()},
            "generations": gens, "held_out": held, "timings_s": result.timings_s}


# -- storing ------------------------------------------------------------------------------------


def _hub_id(session, run_id: int, pick: Pick) -> int:
    from sqlalchemy import select

    from matchlab.store.models import HubRow

    q = select(HubRow.id).where(HubRow.run_id == run_id, HubRow.source == pick.source,
                                HubRow.variables_json == json.dumps(list(pick.hub.variables)),
                                HubRow.relations_json == json.dumps(list(pick.hub.relations))).order_by(HubRow.id)
    hub_id = session.scalar(q)
    if hub_id is None:  # store_run keeps every hub of the pool: cannot happen
        raise AnalysisError(f"hub {pick.hub.variables} of analysis run {run_id} not stored")
    return int(hub_id)


def store(session, result: LearnResult, *, job_id: int | None = None) -> dict:
    """Write the run (module docstring); returns the ids :func:`report` links to."""
    from matchlab.store import learning as learn_store

    links: list[dict] = []

    def match_ids(ms: Sequence[PlayedMatch], generation: int | None, kind: str) -> list[int]:
        out = []
        for m in ms:
            mid, _ = control.store(session, m.played, m.forms)
            out.append(mid)
            links.append({"kind": kind, "generation": generation, "match_id": mid, "seed": m.seed})
        return out

    refs: dict = {"generations": []}
    stored = [mid for g in result.generations for mid in match_ids(g.matches, g.index, "match")]
    spec = result.settings.start
    for g in result.generations:
        gref = {"strategy": spec, "match_ids": stored[g.index * result.settings.matches:
                                                     (g.index + 1) * result.settings.matches],
                "analyses": {}, "hubs": {}}
        corpus = [stored[i] for i in g.corpus]
        for concept, res in g.abstractions.items():
            aid = abstraction.store_run(session, res, corpus, job_id=job_id)
            gref["analyses"][concept] = aid
            links.append({"kind": "analysis", "generation": g.index, "analysis_id": aid})
        for play, pick in g.picks.items():
            aid = gref["analyses"][pick.concept]
            hid = _hub_id(session, aid, pick)
            gref["hubs"][play] = {"analysis": aid, "hub": hid}
            links.append({"kind": "hub", "generation": g.index, "analysis_id": aid, "hub_id": hid})
        if g.picks:
            sid = control.save_strategy(session, g.next_strategy)
            spec = f"stored:{sid}"
            links.append({"kind": "strategy", "generation": g.index, "strategy_id": sid})
        gref["next_strategy"] = spec
        refs["generations"].append(gref)
    specs = {id(result.start): result.settings.start}
    for g, gref in zip(result.generations, refs["generations"]):
        specs.setdefault(id(g.next_strategy), gref["next_strategy"])
    spec = refs["learnt"] = specs[id(result.learnt)]
    refs["held_out"] = {"start": match_ids(result.held_out.start, None, "held-out-start"),
                        "learnt": match_ids(result.held_out.learnt, None, "held-out-learnt")}
    learnt_id = int(spec[7:]) if spec.startswith("stored:") else None
    run = learn_store.add_run(session, params=result.settings.to_dict(), opponent=result.settings.opponent,
                              start=result.settings.start, learnt_strategy_id=learnt_id, job_id=job_id,
                              links=links)
    refs["run_id"] = run.id
    learn_store.set_report(session, run.id, report(result, refs))
    return refs


def load(session, run_id: int) -> dict:
    """A stored run's report with its links."""
    from matchlab.store import learning as learn_store

    run = learn_store.get_run(session, run_id)
    return {**json.loads(run.report_json or "{}"), "run_id": run.id,
            "created_at": run.created_at.isoformat(), "links": learn_store.links(session, run_id)}
