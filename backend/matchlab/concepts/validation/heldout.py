"""Validation of the classification on held-out primitives (thesis §4.3.4, §4.7, Table 4.13).

The thesis trains on 25 successful + 25 unsuccessful passes (85 significant variables, 9240
hubs) and measures on 1018 + 1018 passes:

- each significant variable 'occurs more' in the desirable or the undesirable held-out
  primitives (73 / 11 / 1 equal); the one-sided sign test gives the chance of so few occurring
  more in the undesirable ones if the classification were meaningless (11 of 84: 1.12e-12);
- the best single variable classifies 80 % of the passes containing it, the best pair ('A') 90.7 %
  (437/482) and the best triple 93.9 %.

Here a hub's *accuracy* is its specificity on a held-out set balanced between desirable and
undesirable primitives, counted only for hubs whose held-out broadness is at least
``min_broadness`` (20 %; hub 'A' has 482/2036 = 24 %). Two protocols:

- **the thesis's** (§4.3.4, Table 4.13): the best hub of each size is searched exactly over every
  combination of significant variables (:func:`matchlab.concepts.mining.ranked.top_hubs`) *on the
  held-out set itself*, so the set that measures the hub also chose it. On a small held-out set
  many hubs reach 100 % by chance alone (one shared log: 26 + 26 passes, every size at 100 %).
  The training hubs (star-hub analysis of the training desirable primitives) are measured on the
  held-out set as in Table 4.13.
- **nested** (the headline figure): the held-out primitives are split again, balanced, into a
  *selection* half and a *test* half. The best hub of each size is chosen on the selection half
  (same exact search and broadness floor) and measured once on the test half, which took no part
  in any choice; its accuracy comes with a Wilson confidence interval over the test primitives
  containing it. A test half with fewer than ``min_test`` primitives of either class is too small
  to mean anything: the report says so and gives no figure.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.stats import binom, binomtest

from matchlab.concepts.classify.labels import DESIRABLE, UNDESIRABLE, check_labels
from matchlab.concepts.classify.variables import classify_variables
from matchlab.concepts.mining.bitsets import column_bitsets
from matchlab.concepts.mining.bitsets import count_containing
from matchlab.concepts.mining.closed import iter_closed
from matchlab.concepts.mining.hubs import Hub, evaluate_hubs, make_hub, rank_key
from matchlab.concepts.mining.incidence import LabelledIncidence, labelled_incidence
from matchlab.concepts.mining.ranked import top_hubs
from matchlab.errors import AnalysisError


def sign_test(n_more_undesirable: int, n_total: int) -> float:
    """One-sided sign test: P(at most ``n_more_undesirable`` of ``n_total`` by a fair coin) (§4.3.4)."""
    if not 0 <= n_more_undesirable <= n_total:
        raise AnalysisError(f"need 0 <= {n_more_undesirable} <= {n_total}")
    return float(binom.cdf(n_more_undesirable, n_total, 0.5))


def combination_counts(incidence: LabelledIncidence, size: int) -> tuple[int, int, int]:
    """For all combinations of ``size`` (1-3) variables: how many occur more in desirable, more in
    undesirable, equally (Figs. 4.10, 4.13, 4.14: 3344 / 211 pairs, 94794 / 3596 triples)."""
    if size not in (1, 2, 3):
        raise AnalysisError(f"combination counts are for 1-3 variables, got {size}")
    d, u = column_bitsets(incidence.desirable), column_bitsets(incidence.undesirable)
    k = d.shape[0]
    more_d = more_u = equal = 0

    def tally(gd, gu):
        nonlocal more_d, more_u, equal
        more_d += int((gd > gu).sum())
        more_u += int((gd < gu).sum())
        equal += int((gd == gu).sum())

    count = lambda w: np.bitwise_count(w).sum(-1, dtype=np.int64)  # noqa: E731
    if size == 1:
        tally(count(d), count(u))
    for i in range(k if size > 1 else 0):
        di, ui = d[i] & d[i + 1:], u[i] & u[i + 1:]  # pairs (i, j > i)
        if size == 2:
            tally(count(di), count(ui))
            continue
        for a in range(len(di) - 1):  # triples (i, j, l > j)
            j = i + 1 + a
            tally(count(di[a] & d[j + 1:]), count(ui[a] & u[j + 1:]))
    return more_d, more_u, equal


@dataclass(frozen=True)
class NestedAccuracy:
    """The hub of one size chosen on the selection half, measured on the unseen test half.

    ``hub`` is counted on the test half (``hub.specificity`` is the accuracy), ``chosen`` on the
    selection half; ``interval`` is the Wilson interval of the accuracy at ``confidence`` over the
    ``hub.contained`` test primitives that contain it.
    """

    size: int
    hub: Hub
    chosen: Hub
    interval: tuple[float, float] | None

    @property
    def accuracy(self) -> float | None:
        return self.hub.specificity

    def to_dict(self) -> dict:
        return {"size": self.size, "hub": self.hub.to_dict(), "chosen": self.chosen.to_dict(),
                "interval": None if self.interval is None else list(self.interval)}

    @classmethod
    def from_dict(cls, d: dict) -> "NestedAccuracy":
        return cls(int(d["size"]), Hub.from_dict(d["hub"]), Hub.from_dict(d["chosen"]),
                   None if d["interval"] is None else (float(d["interval"][0]), float(d["interval"][1])))


@dataclass(frozen=True)
class NestedValidation:
    """Nested held-out accuracy (module docstring): best hubs chosen on a selection half, measured on a test half.

    ``meaningful`` is False when the test half has fewer than ``min_test`` primitives of a class;
    ``reason`` then says so and ``accuracy`` gives None for every size.
    """

    n_selection: tuple[int, int]
    n_test: tuple[int, int]
    min_test: int
    confidence: float
    best: dict[int, NestedAccuracy | None]
    exact: bool = True  # the selection search finished within its time budget

    @property
    def meaningful(self) -> bool:
        return min(self.n_test) >= self.min_test

    @property
    def reason(self) -> str | None:
        if self.meaningful:
            return None
        return (f"test split of {self.n_test[0]} + {self.n_test[1]} primitives is too small for a meaningful "
                f"held-out accuracy (needs {self.min_test} + {self.min_test}); use more matches")

    def accuracy(self, size: int) -> float | None:
        got = self.best.get(size)
        return None if got is None or not self.meaningful else got.accuracy

    def to_dict(self) -> dict:
        return {"n_selection": list(self.n_selection), "n_test": list(self.n_test), "min_test": self.min_test,
                "confidence": self.confidence, "exact": self.exact,
                "best": {str(k): (None if v is None else v.to_dict()) for k, v in self.best.items()}}

    @classmethod
    def from_dict(cls, d: dict) -> "NestedValidation":
        return cls((int(d["n_selection"][0]), int(d["n_selection"][1])), (int(d["n_test"][0]), int(d["n_test"][1])),
                   int(d["min_test"]), float(d["confidence"]),
                   {int(k): (None if v is None else NestedAccuracy.from_dict(v)) for k, v in d["best"].items()},
                   bool(d.get("exact", True)))


def wilson_interval(correct: int, n: int, confidence: float = 0.95) -> tuple[float, float] | None:
    """Wilson score interval of the proportion correct / n (None when n == 0)."""
    if n <= 0:
        return None
    ci = binomtest(int(correct), int(n)).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


@dataclass(frozen=True)
class ValidationReport:
    """Held-out measures of one train / test split (see the module docstring).

    ``best`` and ``accuracy`` are the thesis's protocol (hubs chosen on the held-out set that
    measures them); ``nested`` the nested one (None when the held-out set cannot be split).
    """

    n_train_desirable: int
    n_train_undesirable: int
    n_test_desirable: int
    n_test_undesirable: int
    n_significant: int
    more_desirable: int
    more_undesirable: int
    equal: int
    sign_test_p: float
    min_broadness: float
    best: dict[int, Hub | None]
    combinations: dict[int, tuple[int, int, int]]
    hubs: tuple[Hub, ...]  # training hubs measured on the held-out set, best specificity first
    n_training_hubs: int
    nested: NestedValidation | None = None

    def accuracy(self, size: int) -> float | None:
        """Thesis protocol: held-out specificity of the best hub of ``size`` variables, chosen on
        the held-out set itself (broadness >= min_broadness)."""
        hub = self.best.get(size)
        return None if hub is None else hub.specificity

    def to_dict(self) -> dict:
        return {
            "n_train": [self.n_train_desirable, self.n_train_undesirable],
            "n_test": [self.n_test_desirable, self.n_test_undesirable],
            "n_significant": self.n_significant,
            "more_desirable": self.more_desirable,
            "more_undesirable": self.more_undesirable,
            "equal": self.equal,
            "sign_test_p": self.sign_test_p,
            "min_broadness": self.min_broadness,
            "best": {str(k): (None if h is None else h.to_dict()) for k, h in self.best.items()},
            "combinations": {str(k): list(v) for k, v in self.combinations.items()},
            "hubs": [h.to_dict() for h in self.hubs],
            "n_training_hubs": self.n_training_hubs,
            "nested": None if self.nested is None else self.nested.to_dict(),
        }

    @classmethod
    def from_dict(cls, d: dict) -> "ValidationReport":
        return cls(
            int(d["n_train"][0]), int(d["n_train"][1]), int(d["n_test"][0]), int(d["n_test"][1]),
            int(d["n_significant"]), int(d["more_desirable"]), int(d["more_undesirable"]), int(d["equal"]),
            float(d["sign_test_p"]), float(d["min_broadness"]),
            {int(k): (None if h is None else Hub.from_dict(h)) for k, h in d["best"].items()},
            {int(k): tuple(int(x) for x in v) for k, v in d["combinations"].items()},
            tuple(Hub.from_dict(h) for h in d["hubs"]), int(d["n_training_hubs"]),
            None if d.get("nested") is None else NestedValidation.from_dict(d["nested"]),
        )


def split_balanced(labels: np.ndarray, n_train: int = 25, seed: int | None = 0) -> tuple[np.ndarray, np.ndarray]:
    """Random ``n_train`` desirable + ``n_train`` undesirable primitives for training, and a held-out
    set of the rest with as many desirable as undesirable ones (the larger class subsampled).

    Returns (train indices, test indices), each sorted. Indifferent primitives are in neither.
    """
    lab = check_labels(labels)
    rng = np.random.default_rng(seed)
    good, bad = rng.permutation(np.flatnonzero(lab == DESIRABLE)), rng.permutation(np.flatnonzero(lab == UNDESIRABLE))
    if len(good) <= n_train or len(bad) <= n_train:
        raise AnalysisError(
            f"need more than {n_train} desirable and undesirable primitives, got {len(good)} and {len(bad)}"
        )
    n_test = min(len(good), len(bad)) - n_train
    train = np.concatenate([good[:n_train], bad[:n_train]])
    test = np.concatenate([good[n_train:n_train + n_test], bad[n_train:n_train + n_test]])
    return np.sort(train), np.sort(test)


def split_halves(labels: np.ndarray, indices: np.ndarray, seed: int | None = 0) -> tuple[np.ndarray, np.ndarray]:
    """A balanced held-out set (``indices`` into ``labels``) cut into two balanced halves at random:
    (selection, test), each sorted. With an odd count per class the test half gets the extra one."""
    lab = check_labels(labels)[indices]
    rng = np.random.default_rng(None if seed is None else [seed, 1])
    selection, test = [], []
    for cls in (DESIRABLE, UNDESIRABLE):
        mine = rng.permutation(indices[lab == cls])
        half = len(mine) // 2
        selection.append(mine[:half])
        test.append(mine[half:])
    return np.sort(np.concatenate(selection)), np.sort(np.concatenate(test))


def nested_accuracy(
    selection: LabelledIncidence,
    test: LabelledIncidence,
    sizes: Sequence[int] = (1, 2, 3),
    min_broadness: float = 0.2,
    min_test: int = 30,
    confidence: float = 0.95,
    time_budget_s: float | None = None,
) -> NestedValidation:
    """Choose the best hub of each size on ``selection`` (exact ranked search, broadness floor),
    measure it on ``test`` (the same variables and thresholds)."""
    chosen = top_hubs(selection, sizes, top=1, min_broadness=min_broadness, time_budget_s=time_budget_s)
    best: dict[int, NestedAccuracy | None] = {}
    for size in sizes:
        hub = chosen.best(size)
        if hub is None:
            best[size] = None
            continue
        measured = evaluate_hubs([hub], test)[0]
        best[size] = NestedAccuracy(size, measured, hub, wilson_interval(measured.support, measured.contained or 0,
                                                                          confidence))
    return NestedValidation(
        (len(selection.desirable), len(selection.undesirable)), (len(test.desirable), len(test.undesirable)),
        int(min_test), float(confidence), best, chosen.proven_exact,
    )


def training_hubs_held_out(
    training: LabelledIncidence, held_out: LabelledIncidence, min_broadness: float, max_hubs: int
) -> tuple[int, tuple[Hub, ...]]:
    """Table 4.13: every maximal hub of the training desirable primitives counted on the held-out
    ones; returns (how many hubs, the best ``max_hubs`` by held-out specificity with held-out
    broadness >= ``min_broadness``, ranked as :func:`~matchlab.concepts.mining.hubs.rank_key`).

    The tens of thousands of training hubs are counted as masks; only the kept ones become Hubs.
    """
    n_hubs, kept = 0, []
    nd, nu = len(held_out.desirable), len(held_out.undesirable)
    for masks, _ in iter_closed(training.desirable, 1):
        n_hubs += len(masks)
        if max_hubs <= 0:
            continue
        g, b = count_containing(held_out.desirable, masks), count_containing(held_out.undesirable, masks)
        keep = (g + b) / max(nd + nu, 1) >= min_broadness - 1e-12
        kept.append((masks[keep], g[keep], b[keep]))
    if not kept:
        return n_hubs, ()
    masks, g, b = (np.concatenate(x) for x in zip(*kept))
    size = masks.sum(axis=1)
    spec = g / np.maximum(g + b, 1)
    order = np.lexsort((-size, -g, -size * g, -spec))  # rank_key("specificity") but for the indices
    cut = order[:max_hubs]
    if len(order) > max_hubs:  # the indices decide ties at the cut: take every hub tied with the last kept
        last = order[max_hubs - 1]
        tied = (spec == spec[last]) & (size * g == size[last] * g[last]) & (g == g[last]) & (size == size[last])
        cut = np.union1d(cut, np.flatnonzero(tied))
    hubs = [make_hub(np.flatnonzero(masks[r]), held_out.variables, held_out.relations, g[r], b[r], nd, nu)
            for r in cut]
    hubs.sort(key=rank_key("specificity"))
    return n_hubs, tuple(hubs[:max_hubs])


def validate(
    X: np.ndarray,
    labels: np.ndarray,
    names: Sequence[str] | None = None,
    *,
    n_train: int = 25,
    seed: int | None = 0,
    min_broadness: float = 0.2,
    sizes: Sequence[int] = (1, 2, 3),
    max_hubs: int = 100,
    common_tolerance: float = 0.05,
    min_test: int = 30,
    time_budget_s: float | None = None,
) -> ValidationReport:
    """Train on a balanced sample, measure on the balanced held-out rest (§4.3.4), both protocols.

    ``X`` (n, m) float primitives, ``labels`` (n,) int8. Thresholds (Ma) come from the training
    primitives only. ``max_hubs`` limits how many measured training hubs the report keeps;
    ``min_test`` is the smallest test half (per class) the nested accuracy is reported for;
    ``time_budget_s`` bounds each ranked search.
    """
    X = np.asarray(X, dtype=float)
    lab = check_labels(labels, len(X))
    train, test = split_balanced(lab, n_train, seed)
    classes = classify_variables(X[train], lab[train], names, common_tolerance)
    if not classes.significant:
        raise AnalysisError("no significant variable in the training primitives")
    held_out = labelled_incidence(X[test], lab[test], classes)
    nd, nu = len(held_out.desirable), len(held_out.undesirable)
    gd, gu = held_out.desirable.sum(axis=0), held_out.undesirable.sum(axis=0)
    more_d, more_u, equal = int((gd > gu).sum()), int((gd < gu).sum()), int((gd == gu).sum())
    ranked = top_hubs(held_out, sizes, top=1, min_broadness=min_broadness, time_budget_s=time_budget_s)
    selection, final = split_halves(lab, test, seed)
    nested = nested_accuracy(labelled_incidence(X[selection], lab[selection], classes),
                             labelled_incidence(X[final], lab[final], classes), sizes, min_broadness, min_test,
                             time_budget_s=time_budget_s)
    n_training, measured = training_hubs_held_out(labelled_incidence(X[train], lab[train], classes), held_out,
                                                  min_broadness, max_hubs)
    return ValidationReport(
        n_train_desirable=n_train, n_train_undesirable=n_train, n_test_desirable=nd, n_test_undesirable=nu,
        n_significant=len(classes.significant), more_desirable=more_d, more_undesirable=more_u, equal=equal,
        sign_test_p=sign_test(more_u, more_d + more_u), min_broadness=min_broadness,
        best={s: ranked.best(s) for s in sizes},
        combinations={s: combination_counts(held_out, s) for s in sizes if s <= 3},
        hubs=measured, n_training_hubs=n_training, nested=nested,
    )


@dataclass(frozen=True)
class ValidationSpread:
    """The held-out accuracies over several training samples (seeds).

    §4.3.4 draws one sample of 25 + 25 passes; on the shared logs the best single variable's
    held-out accuracy then ranges from 78 % to 92 % with the seed alone, so one sample is a noisy
    reading of the method. ``accuracies[size]`` (thesis protocol) and ``nested[size]`` have one
    value per seed (None where no hub of that size reached the broadness floor, or, nested, where
    the test half was too small).
    """

    seeds: tuple[int, ...]
    accuracies: dict[int, tuple[float | None, ...]]
    sign_test_p: tuple[float, ...]
    nested: dict[int, tuple[float | None, ...]] = field(default_factory=dict)

    def to_dict(self) -> dict:
        out: dict = {"samples": len(self.seeds), "seeds": list(self.seeds)}
        out.update(_spread(self.accuracies))
        out["nested"] = _spread(self.nested)
        out["sign_test_p_max"] = max(self.sign_test_p)
        return out


SIZE_NAMES = {1: "best_single", 2: "best_pair", 3: "best_triple"}


def _spread(accuracies: dict[int, tuple[float | None, ...]]) -> dict:
    out = {}
    for size, values in accuracies.items():
        got = np.array([v for v in values if v is not None], dtype=float)
        out[SIZE_NAMES.get(size, f"best_{size}")] = {
            "mean": float(got.mean()) if got.size else None,
            "min": float(got.min()) if got.size else None,
            "max": float(got.max()) if got.size else None,
            "values": list(values),
        }
    return out


def validation_spread(
    X: np.ndarray,
    labels: np.ndarray,
    names: Sequence[str] | None = None,
    *,
    seeds: Sequence[int],
    first: ValidationReport | None = None,
    sizes: Sequence[int] = (1, 2, 3),
    **kwargs,
) -> ValidationSpread:
    """:func:`validate` once per seed (``first``, if given, is the report of ``seeds[0]``)."""
    reports = []
    for i, seed in enumerate(seeds):
        if i == 0 and first is not None:
            reports.append(first)
        else:
            reports.append(validate(X, labels, names, seed=seed, sizes=sizes, max_hubs=0, **kwargs))
    return ValidationSpread(
        seeds=tuple(int(s) for s in seeds),
        accuracies={s: tuple(r.accuracy(s) for r in reports) for s in sizes},
        sign_test_p=tuple(r.sign_test_p for r in reports),
        nested={s: tuple(None if r.nested is None else r.nested.accuracy(s) for r in reports) for s in sizes},
    )
