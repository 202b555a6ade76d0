"""The variable catalogue (thesis Listing 4.2, Tables 4.2, 4.4, 4.14) and its measurement functions.

- :func:`strategy_catalogue`: x1-x66 of Table 4.4, for WINNING STRATEGY and the eight plays.
- :func:`pass_catalogue`: 100 pass variables including those of Table 4.14.
- :func:`catalogue` by name; :data:`CATALOGUE_VERSION` changes whenever a definition does (the
  measurement's input hash includes it).

Split by idea: per-frame columns in :mod:`.counts` (relational counts), :mod:`.space` (Voronoi
space, neighbours, team trees), :mod:`.marking`, :mod:`.play` (events); aggregation in
:mod:`.batch`; controller regions in :mod:`.regions`; team-size scaling in :mod:`.scaling`.

(The package is named ``catalogue`` rather than ``variables`` because
``matchlab.concepts.classify.variables`` is already the variable-classification module of Listings
4.5-4.6.)
"""

from __future__ import annotations

from functools import lru_cache

from matchlab.concepts.catalogue import counts, marking, play, space  # noqa: F401  (register columns)
from matchlab.concepts.catalogue.passes import VERSION as _PASS_VERSION
from matchlab.concepts.catalogue.passes import pass_variables
from matchlab.concepts.catalogue.spec import Catalogue, TeamSize, Variable
from matchlab.concepts.catalogue.strategy import VERSION as _STRATEGY_VERSION
from matchlab.concepts.catalogue.strategy import strategy_variables

CATALOGUE_VERSION = f"{_STRATEGY_VERSION}+{_PASS_VERSION}"


@lru_cache(maxsize=None)
def strategy_catalogue() -> Catalogue:
    return Catalogue("strategy", _STRATEGY_VERSION, strategy_variables())


@lru_cache(maxsize=None)
def pass_catalogue() -> Catalogue:
    return Catalogue("pass", _PASS_VERSION, pass_variables())


def catalogue(name: str) -> Catalogue:
    if name == "strategy":
        return strategy_catalogue()
    if name == "pass":
        return pass_catalogue()
    from matchlab.errors import AnalysisError

    raise AnalysisError(f"unknown catalogue {name!r} (strategy, pass)")


__all__ = ["CATALOGUE_VERSION", "Catalogue", "TeamSize", "Variable", "catalogue", "pass_catalogue",
           "strategy_catalogue"]
