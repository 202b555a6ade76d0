"""The thesis's star-hub analysis, as written (§4.3.3, Listing 4.8): the reference for small matrices.

Each row of the incidence matrix is a star (the simplex of a desirable primitive). The recursive
function intersects every row with every remaining row, reduces the result (drops duplicate and
empty rows) and recurses on the intersections until none are left; the hubs are every level's
rows. They are exactly the distinct non-empty intersections of any set of rows, i.e. the closed
item sets of the matrix; on Table 4.8 there are 91.

One change from the listing: the reduction is applied to the whole intersection matrix of a
level, not only to each row's share of it. Reduced per row only, the same hub found from two rows
stays twice in the matrix, intersects with itself at the next level, and the recursion never
ends.

This is quadratic in the number of hubs per level and meant for tens of primitives; use
:func:`matchlab.concepts.mining.closed.mine_hubs` for real corpora.
"""

from __future__ import annotations

import numpy as np

from matchlab.errors import AnalysisError


def _reduce(rows: list[frozenset[int]]) -> list[frozenset[int]]:
    """Listing 4.8 lines 23-30: remove duplicate and empty rows (keeping first occurrences)."""
    seen: set[frozenset[int]] = set()
    out = []
    for r in rows:
        if r and r not in seen:
            seen.add(r)
            out.append(r)
    return out


def _recursive(rows: list[frozenset[int]]) -> list[frozenset[int]]:
    """Listing 4.8 lines 5-22."""
    if len(rows) <= 1:
        return list(rows)
    intersections: list[frozenset[int]] = []
    for i, row in enumerate(rows):
        intersections.extend(row & other for other in rows[i + 1:])
    intersections = _reduce(intersections)
    if not intersections:
        return list(rows)
    return list(rows) + _recursive(intersections)


def star_hubs_reference(incidence: np.ndarray) -> list[tuple[tuple[int, ...], int]]:
    """All unique maximal hubs of an (n, k) 0/1 incidence matrix, by Listing 4.8.

    Returns ``[(variable column indices, support), ...]`` sorted by support descending, then size
    descending, then indices; support is the number of rows containing the hub.
    """
    m = np.asarray(incidence)
    if m.ndim != 2:
        raise AnalysisError(f"incidence matrix must be 2-D, got shape {m.shape}")
    rows = [frozenset(np.flatnonzero(r).tolist()) for r in m.astype(bool)]
    hubs = _reduce(_recursive(_reduce(rows)))
    out = [(tuple(sorted(h)), sum(1 for r in rows if h <= r)) for h in hubs]
    out.sort(key=lambda hs: (-hs[1], -len(hs[0]), hs[0]))
    return out
