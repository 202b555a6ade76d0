"""The lab: vision PC in, radio out, one real-time loop with a watchdog (thesis §5.4, Fig. 5.1).

Per camera frame, one direction of flow: vision datagrams (:mod:`.vision`, on the codecs of
:mod:`matchlab.wire`) -> filtered world state (:mod:`.tracking`) -> the strategy (:mod:`.brains`:
the representative controller, the simulator's role-based team, a fixed formation) -> motion
control (:func:`matchlab.robots.motion.drive_to`) -> wheel commands -> radio (:mod:`.radio`: serial,
FIRASim, grSim). :mod:`.loop` owns all of it: a single-owner object with an explicit state
machine and a watchdog (:mod:`.watchdog`) beside it; :mod:`.process` runs it in a process of its
own for the service, so no API request can stall it; :mod:`.record` stores each session as a
match. Everything about the lab is in ``lab/README.md``.
"""

from matchlab.errors import AnalysisError


class LabError(AnalysisError):
    """A lab setting that cannot work: an unknown vision or radio address, a bad strategy, a port."""


__all__ = ["LabError"]
