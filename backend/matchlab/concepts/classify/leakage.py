"""The leakage guard: variables that know the answer they are asked to predict.

A variable should describe play, not the label. When its definition depends on the outcome
(a failed pass's receiver is an opponent, so the players counted change side; a value read at
the moment the outcome is decided), its values differ between desirable and undesirable
primitives in a way no play explains, and any classifier built on it reaches 100 % by
construction. The thesis's own best classifiers are nowhere near that: the best
single variable classifies 80 % of held-out passes, the best triple 93.9 % (§4.3.4).

Before classification (§4.3.2) every variable is screened for two shapes of evidence:

- **confined**: most primitives of one class (``confined_share``, 50 %) take one of a few values
  (at most ``few_values``, 3; "undefined", NaN, counts as a value) that the other class takes in
  at most ``rare_share`` (1 %) of its primitives. A count that cannot reach 11 for one class, or
  a value that is defined only for one, looks like this; a variable that merely shifts with the
  outcome spreads both classes over the same values (the thesis's best, players closer to the
  ball than the closest opponent, has 14 % of failed passes at 0 on the shared logs);
- **separates**: the labelled primitives are cut into two balanced halves at random; the single
  threshold that best separates one half (balanced accuracy, either direction) also separates
  the other half with a balanced accuracy of at least ``separation`` (90 %), both ways round.

The lines are far from both sides on the shared logs (``tests/services/test_pass_outcome_leak.py``):
the PASS variables reach at most 17 % confined and 73 % balanced accuracy on the 12 logs (24 %
and 74 % on m01+m04+m14+m17), while a variable counted around the player who got the ball
("closer to the receiver than the 11th opponent", with a failed pass's receiver taken out of
the opponents) is 84 % confined and separates at 92 % on the 12 logs, 100 % and 100 % on those four.

The guard needs evidence: each test is applied only when both classes have at least
``min_class`` primitives (the 20 strategies of §4.4 are too few to tell a leak from a strong
variable). Flagged variables are reported with their evidence; the abstraction leaves them out
unless asked to keep them (:mod:`matchlab.services.abstraction`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from matchlab.concepts.classify.labels import DESIRABLE, UNDESIRABLE, check_labels

CLASS_NAMES = {DESIRABLE: "desirable", UNDESIRABLE: "undesirable"}


@dataclass(frozen=True)
class GuardSettings:
    """The thresholds of the two tests (module docstring)."""

    confined_share: float = 0.5
    few_values: int = 3
    rare_share: float = 0.01
    separation: float = 0.9
    min_class: int = 30
    seed: int = 0

    def to_dict(self) -> dict:
        return dict(self.__dict__)


@dataclass(frozen=True)
class LeakFlag:
    """One flagged variable: which test, a sentence saying why, and the numbers behind it."""

    name: str
    test: str  # "confined" or "separates"
    reason: str
    evidence: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"name": self.name, "test": self.test, "reason": self.reason, "evidence": self.evidence}

    @classmethod
    def from_dict(cls, d: dict) -> "LeakFlag":
        return cls(d["name"], d["test"], d["reason"], dict(d.get("evidence", {})))


@dataclass(frozen=True)
class LeakageReport:
    """What the guard found. ``applied`` is False (with ``reason``) when the classes were too small."""

    checked: tuple[str, ...]
    flagged: tuple[LeakFlag, ...]
    applied: bool
    reason: str | None
    settings: GuardSettings

    @property
    def names(self) -> tuple[str, ...]:
        """Flagged variables, each once, in the order they were checked."""
        hit = {f.name for f in self.flagged}
        return tuple(n for n in self.checked if n in hit)

    def to_dict(self) -> dict:
        return {"applied": self.applied, "reason": self.reason, "checked": len(self.checked),
                "flagged": [f.to_dict() for f in self.flagged], "settings": self.settings.to_dict()}


def _value_keys(x: np.ndarray) -> np.ndarray:
    """Values as sortable keys with NaN as one value of its own ("undefined")."""
    return np.where(np.isnan(x), np.inf, x)


def _fmt(v: float) -> str:
    if not np.isfinite(v):
        return "undefined"
    return f"{v:g}" if abs(v) >= 1e-3 or v == 0 else f"{v:.3g}"


def confinement(x: np.ndarray, labels: np.ndarray, s: GuardSettings) -> dict | None:
    """Evidence that one class is confined to a few values the other (almost) never takes, or None."""
    for cls, other in ((UNDESIRABLE, DESIRABLE), (DESIRABLE, UNDESIRABLE)):
        mine, theirs = _value_keys(x[labels == cls]), _value_keys(x[labels == other])
        if not mine.size or not theirs.size:
            continue
        values, counts = np.unique(mine, return_counts=True)
        theirs = np.sort(theirs)
        elsewhere = np.searchsorted(theirs, values, side="right") - np.searchsorted(theirs, values)
        rare = elsewhere <= s.rare_share * theirs.size
        order = np.argsort(-counts[rare], kind="stable")[: s.few_values]
        top_v, top_n, top_o = values[rare][order], counts[rare][order], elsewhere[rare][order]
        share = float(top_n.sum() / mine.size)
        if share >= s.confined_share:
            vals = ", ".join(_fmt(v) for v in top_v)
            return {"class": CLASS_NAMES[cls], "share": share, "n_class": int(mine.size), "n_other": int(theirs.size),
                    "values": [[None if not np.isfinite(v) else float(v), int(n), int(o)]
                               for v, n, o in zip(top_v, top_n, top_o)],
                    "sentence": (f"{100 * share:.0f} % of the {CLASS_NAMES[cls]} primitives take "
                                 f"{'one value' if len(top_v) == 1 else f'{len(top_v)} values'} ({vals}) that "
                                 f"{int(top_o.sum())} of {theirs.size} {CLASS_NAMES[other]} ones take")}
    return None


def _best_threshold(x: np.ndarray, good: np.ndarray) -> tuple[float, str, float]:
    """(threshold, relation, balanced accuracy) of the single cut that best separates ``good``
    (desirable) from the rest on these primitives: relation ">" puts the desirable above."""
    order = np.argsort(x, kind="stable")
    xs, gs = x[order], good[order]
    ng, nb = int(gs.sum()), int((~gs).sum())
    # cut after position i (values <= xs[i] below): only where the value changes
    below_g = np.cumsum(gs)
    below_b = np.cumsum(~gs)
    ends = np.flatnonzero(np.r_[xs[1:] != xs[:-1], True])
    bg, bb = below_g[ends], below_b[ends]
    # ">" : desirable above the cut; "<" : desirable below (or at) the cut
    above = 0.5 * ((ng - bg) / ng + bb / nb)
    under = 0.5 * (bg / ng + (nb - bb) / nb)
    i, j = int(np.argmax(above)), int(np.argmax(under))
    if above[i] >= under[j]:
        return float(xs[ends[i]]), ">", float(above[i])
    return float(xs[ends[j]]), "<", float(under[j])


def _accuracy(x: np.ndarray, good: np.ndarray, threshold: float, relation: str) -> float:
    side = x > threshold if relation == ">" else x <= threshold
    return 0.5 * (float(side[good].mean()) + float((~side[~good]).mean()))


def separation(x: np.ndarray, labels: np.ndarray, halves: tuple[np.ndarray, np.ndarray],
               s: GuardSettings) -> dict | None:
    """Evidence that one threshold chosen on either half separates the other half, or None."""
    found = []
    for chose, other in (halves, halves[::-1]):
        a, b = chose[np.isfinite(x[chose])], other[np.isfinite(x[other])]
        ga, gb = labels[a] == DESIRABLE, labels[b] == DESIRABLE
        if min(ga.sum(), (~ga).sum(), gb.sum(), (~gb).sum()) == 0:
            return None
        t, rel, _ = _best_threshold(x[a], ga)
        acc = _accuracy(x[b], gb, t, rel)
        if acc < s.separation:
            return None
        found.append((t, rel, acc))
    (t, rel, acc), (t2, rel2, acc2) = found
    return {"thresholds": [[rel, t, acc], [rel2, t2, acc2]],
            "sentence": (f"one threshold chosen on either half of the primitives separates the other half: "
                         f"x {'>' if rel == '>' else '<='} {_fmt(t)} gives a balanced accuracy of {100 * acc:.0f} %, "
                         f"x {'>' if rel2 == '>' else '<='} {_fmt(t2)} {100 * acc2:.0f} % the other way round")}


def balanced_halves(labels: np.ndarray, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Desirable and undesirable primitives each cut in two at random: (half A, half B) indices."""
    rng = np.random.default_rng([seed, 29])
    a, b = [], []
    for cls in (DESIRABLE, UNDESIRABLE):
        idx = rng.permutation(np.flatnonzero(labels == cls))
        a.append(idx[: idx.size // 2])
        b.append(idx[idx.size // 2:])
    return np.sort(np.concatenate(a)), np.sort(np.concatenate(b))


def screen(X: np.ndarray, labels: np.ndarray, names: Sequence[str],
           settings: GuardSettings | None = None) -> LeakageReport:
    """Screen every column of ``X`` (P, V) for label leakage (module docstring).

    ``labels`` (P,) int8 (indifferent primitives take no part). Returns the flags, at most one
    per test and variable, in column order.
    """
    s = settings or GuardSettings()
    X = np.asarray(X, dtype=np.float64)
    lab = check_labels(labels, len(X))
    names = tuple(names)
    nd, nu = int((lab == DESIRABLE).sum()), int((lab == UNDESIRABLE).sum())
    if min(nd, nu) < s.min_class:
        return LeakageReport(names, (), False,
                             f"{nd} desirable and {nu} undesirable primitives: the guard needs {s.min_class} of each "
                             "to tell a leak from a strong variable", s)
    used = lab != 0
    Xu, lu = X[used], lab[used]
    halves = balanced_halves(lu, s.seed)
    flags = []
    for j, name in enumerate(names):
        x = Xu[:, j]
        c = confinement(x, lu, s)
        if c is not None:
            flags.append(LeakFlag(name, "confined", c.pop("sentence"), c))
        if np.isfinite(x).any():
            sep = separation(x, lu, halves, s)
            if sep is not None:
                flags.append(LeakFlag(name, "separates", sep.pop("sentence"), sep))
    return LeakageReport(names, tuple(flags), True, None, s)
