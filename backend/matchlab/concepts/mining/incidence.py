"""The incidence matrix of primitives x significant variables (thesis §4.3.3, Listing 4.7, Table 4.8).

Element (i, j) is 1 when primitive i's value of significant variable j lies on the desired side
of its threshold (strictly: a value equal to Ma is not on either side; NaN is never on it). The
thesis builds it for the desirable primitives; the same test on the undesirable primitives says
which of them 'contain' a hub, which specificity and broadness need (§4.3.4).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from matchlab.concepts.classify.labels import DESIRABLE, UNDESIRABLE, check_labels
from matchlab.concepts.classify.variables import SignificantVariable, VariableClasses
from matchlab.errors import AnalysisError


def incidence(X: np.ndarray, variables: Sequence[SignificantVariable] | VariableClasses) -> np.ndarray:
    """Listing 4.7 for any primitives: (n, m) float -> (n, k) bool, one column per significant variable."""
    if isinstance(variables, VariableClasses):
        variables = variables.significant
    X = np.asarray(X, dtype=float)
    if X.ndim != 2:
        raise AnalysisError(f"primitives must be a 2-D array, got shape {X.shape}")
    out = np.zeros((len(X), len(variables)), dtype=bool)
    for j, v in enumerate(variables):
        if not 0 <= v.index < X.shape[1]:
            raise AnalysisError(f"variable {v.name!r} has column {v.index}, but the primitives have {X.shape[1]}")
        out[:, j] = v.desired(X[:, v.index])
    return out


@dataclass(frozen=True)
class LabelledIncidence:
    """Incidence of the desirable and the undesirable primitives over the same significant variables.

    ``desirable`` is (n_d, k) bool (the thesis's matrix), ``undesirable`` (n_u, k) bool.
    Indifferent primitives are left out: broadness is over desirable + undesirable (Table 4.9:
    x17 is shared by 9 of the 16 won or lost strategies, the 4 draws not counted).
    """

    desirable: np.ndarray
    undesirable: np.ndarray
    variables: tuple[str, ...]
    relations: tuple[str, ...]

    def __post_init__(self):
        d, u = np.asarray(self.desirable), np.asarray(self.undesirable)
        if d.ndim != 2 or u.ndim != 2 or d.shape[1] != u.shape[1] or d.shape[1] != len(self.variables):
            raise AnalysisError(
                f"incidence shapes {d.shape} and {u.shape} do not match {len(self.variables)} variables"
            )
        if len(self.relations) != len(self.variables):
            raise AnalysisError("one relation per variable is needed")

    @property
    def n_labelled(self) -> int:
        return len(self.desirable) + len(self.undesirable)

    def restrict(self, columns: Sequence[int]) -> "LabelledIncidence":
        cols = list(columns)
        return LabelledIncidence(
            self.desirable[:, cols], self.undesirable[:, cols],
            tuple(self.variables[c] for c in cols), tuple(self.relations[c] for c in cols),
        )


def labelled_incidence(
    X: np.ndarray, labels: np.ndarray, variables: Sequence[SignificantVariable] | VariableClasses
) -> LabelledIncidence:
    """Listing 4.7 applied to the desirable and to the undesirable primitives of ``X`` (n, m)."""
    if isinstance(variables, VariableClasses):
        variables = variables.significant
    lab = check_labels(labels, len(X))
    inc = incidence(X, variables)
    return LabelledIncidence(
        inc[lab == DESIRABLE], inc[lab == UNDESIRABLE],
        tuple(v.name for v in variables), tuple(v.relation for v in variables),
    )
