"""How far one corpus's figure goes: the nested best single (§4.3.4) of the same abstraction on
every k-match sub-corpus of a measurement, highest first (``matchlab abstract --sweep K``).

A variable that encodes the outcome reaches 95-100 % on small corpora whatever the matches; a
variable of play spreads with them. Each sub-corpus reuses the one measurement (no match is
measured twice) and runs validation only (no ranked search of the whole corpus, which the
figure does not use).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace

import numpy as np

from matchlab.concepts.measure import Measurement
from matchlab.errors import AnalysisError
from matchlab.services.abstraction import AbstractionSettings, Progress, abstract

@dataclass(frozen=True)
class CorpusFigure:
    """The nested best single of one sub-corpus (None where its test half was too small)."""

    matches: tuple[str, ...]  # match names
    accuracy: float | None
    interval: tuple[float, float] | None
    variables: tuple[str, ...]
    flagged: tuple[str, ...]

    def to_dict(self) -> dict:
        return {"matches": list(self.matches), "accuracy": self.accuracy,
                "interval": None if self.interval is None else list(self.interval),
                "variables": list(self.variables), "flagged": list(self.flagged)}


@dataclass(frozen=True)
class Sweep:
    """:func:`sweep`'s answer: one figure per sub-corpus run, the highest first."""

    k: int
    combinations: int  # how many k-match corpora there are
    figures: tuple[CorpusFigure, ...]

    @property
    def highest(self) -> CorpusFigure | None:
        return self.figures[0] if self.figures and self.figures[0].accuracy is not None else None

    def to_dict(self) -> dict:
        got = np.array([f.accuracy for f in self.figures if f.accuracy is not None], dtype=float)
        return {"k": self.k, "combinations": self.combinations, "corpora": len(self.figures),
                "with_figure": int(got.size), "highest": None if self.highest is None else self.highest.to_dict(),
                "median": float(np.median(got)) if got.size else None,
                "lowest": float(got.min()) if got.size else None,
                "at_least_95": int((got >= 0.95).sum()),
                "flagged": sorted({n for f in self.figures for n in f.flagged}),
                "figures": [f.to_dict() for f in self.figures]}


def sweep(measurement: Measurement, k: int, settings: AbstractionSettings | None = None, *,
          limit: int | None = None, seed: int = 0, progress: Progress = lambda f, m: None) -> Sweep:
    """The nested best single of the run on every ``k``-match sub-corpus of ``measurement`` (or on
    ``limit`` of them drawn at random with ``seed``), validation only (no ranked search of the
    whole corpus, which the figure does not use)."""
    shas = measurement.match_sha256s
    if not 1 <= k <= len(shas):
        raise AnalysisError(f"a sweep of {k}-match corpora needs 1 <= k <= {len(shas)} matches")
    names = {p.match_sha256: p.match_name for p in measurement.primitives}
    combos = list(itertools.combinations(range(len(shas)), k))
    if limit is not None and limit < len(combos):
        pick = np.random.default_rng(seed).choice(len(combos), size=limit, replace=False)
        combos = [combos[i] for i in sorted(pick)]
    s = replace(settings or AbstractionSettings(concept=measurement.concept), ranked=False, validation_samples=1,
                representatives=0)
    figures = []
    for i, combo in enumerate(combos):
        progress(i / len(combos), f"corpus {i + 1} of {len(combos)}")
        sub = measurement.of_matches([shas[j] for j in combo])
        label = tuple(names.get(shas[j], shas[j][:12]) for j in combo)
        try:
            r = abstract((), s, measurement=sub)
        except AnalysisError:
            figures.append(CorpusFigure(label, None, None, (), ()))
            continue
        n = r.validation.nested if r.validation is not None else None
        got = n.best.get(1) if n is not None else None
        flagged = r.leakage.names if r.leakage is not None else ()
        if got is None or not n.meaningful:
            figures.append(CorpusFigure(label, None, None, () if got is None else got.hub.variables, flagged))
        else:
            figures.append(CorpusFigure(label, got.accuracy, got.interval, got.hub.variables, flagged))
    progress(1.0, "done")
    figures.sort(key=lambda f: (f.accuracy is None, -(f.accuracy or 0.0)))
    return Sweep(k, math.comb(len(shas), k), tuple(figures))
