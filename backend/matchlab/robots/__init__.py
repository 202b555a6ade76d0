"""The robots layer: what the simulator and the real-robot lab share (thesis §2.3, Appendix A).

League and robot constants (:mod:`~matchlab.robots.league`), the world's state and one team's
view of it (:mod:`~matchlab.robots.state`), the team interface (:mod:`~matchlab.robots.team`),
the shared motion control (:mod:`~matchlab.robots.motion`) and the injected clock
(:mod:`~matchlab.robots.clock`). ``sim/`` (a simulated world) and ``lab/`` (vision in, radio out)
both stand on it; it imports neither.
"""
