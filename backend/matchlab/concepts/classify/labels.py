"""Primitive classification: desirable, undesirable or indifferent (thesis §4.3.2, Listings 4.3-4.4, §4.6).

Labels are an ``(n,) int8`` array, one per primitive: :data:`DESIRABLE` (1), :data:`UNDESIRABLE`
(-1) or :data:`INDIFFERENT` (0). Three ways to obtain them:

- by outcome: a team's goal difference > 0 is desirable, < 0 undesirable, 0 indifferent
  (Listing 4.3; Table 4.3 gives 8 / 8 / 4 of the 20 RoboCup strategies);
- by any user criterion on the primitive's columns (``"success == 1"`` for passes, §4.7);
- by comparison with the bipolar opposite concept (§4.6): the concept's own primitives are
  desirable and the opposite concept's undesirable (IN HOME versus IN AWAY, 20 + 20, none
  indifferent).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from matchlab.concepts.classify.criteria import evaluate_criterion
from matchlab.errors import AnalysisError

DESIRABLE = 1
UNDESIRABLE = -1
INDIFFERENT = 0


def classify_by_outcome(outcome: np.ndarray) -> np.ndarray:
    """Listing 4.3-4.4 with the thesis's criterion: outcome > 0 desirable, < 0 undesirable.

    ``outcome`` is (n,) float, e.g. the goal difference of the team a primitive was measured
    from; NaN (unknown outcome) is indifferent. Returns (n,) int8 labels.
    """
    v = np.asarray(outcome, dtype=float)
    labels = np.zeros(v.shape, dtype=np.int8)
    with np.errstate(invalid="ignore"):
        labels[v > 0] = DESIRABLE
        labels[v < 0] = UNDESIRABLE
    return labels


def classify_by_criteria(
    columns: Mapping[str, np.ndarray], desirable: str, undesirable: str | None = None
) -> np.ndarray:
    """Listing 4.4 with user criteria, each a small expression (see :mod:`matchlab.concepts.classify.criteria`).

    ``columns`` maps a name to (n,) values. A primitive matching ``desirable`` is desirable;
    otherwise one matching ``undesirable`` is undesirable; otherwise indifferent. When
    ``undesirable`` is None every primitive that does not match ``desirable`` is undesirable
    (a pass either reaches a team mate or it does not). Returns (n,) int8.
    """
    good = evaluate_criterion(desirable, columns)
    bad = ~good if undesirable is None else evaluate_criterion(undesirable, columns)
    labels = np.zeros(good.shape, dtype=np.int8)
    labels[bad] = UNDESIRABLE
    labels[good] = DESIRABLE  # the desirable test is applied first, as in Listing 4.4
    return labels


def classify_by_comparison(concept: np.ndarray, opposite: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """§4.6: compare a concept with its bipolar opposite.

    ``concept`` (n1, m) and ``opposite`` (n2, m) hold the same m variables. Returns the stacked
    primitives (n1 + n2, m) and their labels: the concept's rows desirable, the opposite's
    undesirable, none indifferent.
    """
    a = np.atleast_2d(np.asarray(concept, dtype=float))
    b = np.atleast_2d(np.asarray(opposite, dtype=float))
    if a.shape[1] != b.shape[1]:
        raise AnalysisError(f"the two concepts have {a.shape[1]} and {b.shape[1]} variables; expected the same")
    labels = np.concatenate([np.full(len(a), DESIRABLE, np.int8), np.full(len(b), UNDESIRABLE, np.int8)])
    return np.concatenate([a, b]), labels


def check_labels(labels: np.ndarray, n: int | None = None) -> np.ndarray:
    """Validate a label array (values in {-1, 0, 1}, length ``n`` if given); returns it as int8."""
    lab = np.asarray(labels)
    if lab.ndim != 1:
        raise AnalysisError(f"labels must be one-dimensional, got shape {lab.shape}")
    if n is not None and len(lab) != n:
        raise AnalysisError(f"expected {n} labels (one per primitive), got {len(lab)}")
    if not np.isin(lab, (DESIRABLE, UNDESIRABLE, INDIFFERENT)).all():
        raise AnalysisError("labels must be 1 (desirable), -1 (undesirable) or 0 (indifferent)")
    return lab.astype(np.int8)
