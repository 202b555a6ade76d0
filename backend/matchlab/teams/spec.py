"""Which strategy a team plays, parsed once at the edge (a CLI option, an API body, a job's
parameters) into a :class:`StrategySpec`.

Four kinds: ``builtin`` (Table 5.1's strategies ``1``..``5``, played by the representative
controller), ``stored`` (``stored:ID``, a strategy made from stored hubs; the application layer
loads it: ``services.control.load_strategy``), ``team`` (the simulator's brains ``role`` and
``stationary``) and ``formation`` (a fixed formation, for setting robots out).
"""

from __future__ import annotations

from dataclasses import dataclass

from matchlab.robots.errors import RobotsError

BUILTIN_NUMBERS = (1, 2, 3, 4, 5)
TEAM_BRAINS = ("role", "stationary")
KINDS = ("builtin", "stored", "team", "formation")


class StrategyError(RobotsError, ValueError):
    """A strategy that does not parse (a ValueError too, so pydantic reports it as the field's)."""


@dataclass(frozen=True)
class StrategySpec:
    """``kind`` one of :data:`KINDS`; ``number`` the built-in strategy, ``id`` the stored one's,
    ``name`` the team brain's."""

    kind: str
    number: int | None = None
    id: int | None = None
    name: str | None = None

    @classmethod
    def parse(cls, text) -> "StrategySpec":
        """``"3"``, ``"stored:12"``, ``"role"``, ``"stationary"`` or ``"formation"`` (case and
        spaces ignored); anything else is a :class:`StrategyError` saying what is expected."""
        if isinstance(text, StrategySpec):
            return text
        if len(str(text)) > 40:
            raise StrategyError("a strategy is at most 40 characters")
        t = str(text).strip().lower()
        if t.isdigit() and int(t) in BUILTIN_NUMBERS:
            return cls("builtin", number=int(t))
        if t.startswith("stored:") and t[7:].isdigit():
            return cls("stored", id=int(t[7:]))
        if t in TEAM_BRAINS:
            return cls("team", name=t)
        if t == "formation":
            return cls("formation")
        raise StrategyError(f"unknown strategy {str(text).strip()!r}: a built-in controller strategy 1-5 (thesis "
                            f"Table 5.1), stored:ID, or one of formation, role, stationary")

    @property
    def controller(self) -> bool:
        """Played by the representative controller (thesis ch. 5)."""
        return self.kind in ("builtin", "stored")

    @property
    def label(self) -> str:
        """How a team playing it is named (the match record, the live channel)."""
        return f"strategy {self.number}" if self.kind == "builtin" else str(self)

    def __str__(self) -> str:
        if self.kind == "builtin":
            return str(self.number)
        if self.kind == "stored":
            return f"stored:{self.id}"
        return self.name or self.kind

    @classmethod
    def __get_pydantic_core_schema__(cls, _source, _handler):
        """A pydantic field of this type takes the text (or a spec) and parses it once; it is
        written back as its text. A bad one is the field's validation error."""
        from pydantic_core import core_schema as cs

        return cs.no_info_plain_validator_function(
            cls.parse, json_schema_input_schema=cs.str_schema(max_length=40),
            serialization=cs.plain_serializer_function_ser_schema(str, return_schema=cs.str_schema()))
