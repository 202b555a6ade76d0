"""Events of a match: possession, touches (kicks, tackles, catches), passes, shots, goals, set
plays (thesis §4.2-§4.3, §4.7). Start with :func:`detect_events`; see README.md here."""

from matchlab.events.detect import MatchEvents, detect_events
from matchlab.events.passes import Passes, find_passes
from matchlab.events.playmodes import live_mask, segments
from matchlab.events.possession import Possession, kickable_distance, possession
from matchlab.events.shots import Goals, Shots
from matchlab.events.touches import Touches, counter_check, infer_touches, touches_from_counters

__all__ = [
    "MatchEvents", "detect_events", "Passes", "find_passes", "live_mask", "segments", "Possession",
    "kickable_distance", "possession", "Goals", "Shots", "Touches", "counter_check", "infer_touches",
    "touches_from_counters",
]
