"""Primitives × variables of a concept over stored matches, measured once and kept (thesis
Listings 4.1-4.2). The artifact's key is the measurement's own input hash (the matches'
sha256s, the concept, the cut and the catalogue version), so any change to those measures
afresh and an identical request reads the stored matrix."""

from __future__ import annotations

import gzip
import json
from collections.abc import Callable, Sequence

from sqlalchemy.orm import Session

from matchlab.concepts.catalogue import catalogue as get_catalogue
from matchlab.concepts.measure import Measurement, input_hash, measure
from matchlab.concepts.measure.primitives import Concept, get_concept
from matchlab.model.match import Match
from matchlab.store import artifacts as artifact_store
from matchlab.store import matches as match_store
from matchlab.store.db import end_read, url_of, write_scope

KIND = "measurement"


def measurement_key(session: Session, match_ids: Sequence[int], concept: str | Concept, each: bool | None) -> str:
    c = get_concept(concept)
    return input_hash(match_store.sha256s(session, match_ids), c.name, each=each,
                      catalogue=get_catalogue(c.catalogue).name)


def stored_measurement(session: Session, match_ids: Sequence[int], concept: str | Concept, *,
                       each: bool | None = None) -> Measurement | None:
    """The stored measurement with these inputs, or None (nothing is computed)."""
    row = artifact_store.get_artifact(session, KIND, measurement_key(session, match_ids, get_concept(concept), each))
    return None if row is None else Measurement.from_dict(json.loads(gzip.decompress(row.blob)))


def stored_measurement_id(session: Session, match_ids: Sequence[int], concept: str | Concept, *,
                          each: bool | None = None) -> int | None:
    row = artifact_store.get_artifact(session, KIND, measurement_key(session, match_ids, get_concept(concept), each))
    return None if row is None else row.id


def measurement_for(session: Session, match_ids: Sequence[int], concept: str | Concept, *, each: bool | None = None,
                    load: Callable[[int], Match] | None = None) -> tuple[Measurement, bool]:
    """(measurement, cached): the stored one, or measured now and stored (committed at once)."""
    concept = get_concept(concept)
    key = measurement_key(session, match_ids, concept, each)
    row = artifact_store.get_artifact(session, KIND, key)
    if row is not None:
        return Measurement.from_dict(json.loads(gzip.decompress(row.blob))), True
    load = load or (lambda i: match_store.load_match(session, i))
    matches = [load(i) for i in match_ids]
    end_read(session)  # no snapshot held while measuring
    m = measure(matches, concept, each=each)
    blob = gzip.compress(json.dumps(m.to_dict()).encode())
    with write_scope(url_of(session)) as w:  # stored in one short write transaction
        artifact_store.put_artifact(w, KIND, key, blob=blob, match_id=match_ids[0] if len(match_ids) == 1 else None)
    return m, False
