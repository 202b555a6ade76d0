"""Primitive generation (thesis §4.1.1, §4.3.1, Listings 4.1-4.2): concepts cut into primitives
(:mod:`.primitives`) and each primitive measured by every variable of its catalogue
(:mod:`.measurement`, variables in :mod:`matchlab.concepts.catalogue`)."""

from matchlab.concepts.measure.measurement import (
    Measurement,
    frames_of,
    input_hash,
    measure,
    measure_concepts,
    measure_match,
)

__all__ = ["Measurement", "frames_of", "input_hash", "measure", "measure_concepts", "measure_match"]
