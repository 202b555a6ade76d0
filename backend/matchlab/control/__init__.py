"""The representative controller of thesis chapter 5: strategies of play representatives,
regions and segments of the pitch, action generation and selection, robot assignment
(Listings 5.1-5.4), and its evaluation (Tables 5.6-5.8).

Pure: functions of one frame (ball, our robots, opponents) that return targets. It never
imports the simulator, the lab, the store or the web layers; memory between frames (hysteresis,
the ball filter) lives in an explicit :class:`ControlState` passed in and returned.
"""

from matchlab.control.controller import Controller, ControllerSettings, ControlState, Decision, decide
from matchlab.control.strategy import PlayRepresentative, Requirement, Strategy, builtin, builtin_strategies

__all__ = ["Controller", "ControllerSettings", "ControlState", "Decision", "PlayRepresentative", "Requirement",
           "Strategy", "builtin", "builtin_strategies", "decide"]
