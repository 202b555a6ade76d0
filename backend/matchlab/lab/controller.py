"""The representative controller (``control/``, thesis ch. 5) as a lab brain.

Waits for the controller branch to land: until then only the simulator's teams and the formation
play the lab.
"""

from __future__ import annotations

from matchlab.lab import LabError


def is_controller_spec(text: str) -> bool:
    return text.isdigit() or text.startswith("stored:")


def controller_brain(spec: str, *, session=None):
    raise LabError(f"strategy {spec!r}: the representative controller is not available in this build")


def strategy_choices(database_url: str) -> list[dict]:
    return []
