"""One controlled simulated match (thesis §5.4), its parameters in one validated value shared by
``matchlab control match``, the ``control-match`` job and ``POST /api/jobs``."""

from __future__ import annotations

from dataclasses import replace
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from matchlab.control import ControllerSettings
from matchlab.errors import MatchlabError
from matchlab.sim.match import MatchConfig
from matchlab.teams.spec import StrategySpec

# A controlled match is at most an hour of play on every surface: the job runs it within its
# kind's time ceiling (a match watched live plays in real time), and the thesis's own
# evaluations are 10-minute matches (§5.4).
MAX_CONTROL_MINUTES = 60.0


class ControlMatchParams(BaseModel):
    """The representative controller (``strategy``, ``method`` and its overrides) on the left
    against ``opponent`` for ``minutes`` (two halves), one ``seed``; ``live`` a channel to show it on."""

    model_config = ConfigDict(frozen=True)

    strategy: StrategySpec = Field("1", validate_default=True,
                                   description="1-5 (thesis Table 5.1) or stored:ID (made from stored hubs)",
                                   # the Jobs page offers GET /api/control/strategies
                                   json_schema_extra={"x-picker": "strategy"})
    method: str = Field("ours", description="ours (exact + segments + hysteresis), thesis (greedy + Delaunay, "
                                            "Listing 5.4 as worded) or thesis-full (overvalued at the maximum)")
    selection: str | None = Field(None, description="greedy (Listing 5.4) or exact (overrides the method's)")
    targets: str | None = Field(None, description="delaunay (Listing 5.2) or segments (overrides the method's)")
    hysteresis: bool | None = Field(None, description="keep plans and targets (overrides the method's)")
    predict: float | None = Field(None, ge=0, le=1, description="s of ball prediction (0: off)")
    aim: str | None = Field(None, description="exact selection stays close to: slack or values")
    place: str | None = Field(None, description="where in its segment a robot goes: near "
                                                                   "(least movement) or deep")
    switch_zone: float | None = Field(None, ge=0, description="m: with the ball this near the halfway line, the "
                                                              "other representative is a soft second aim (0: off)")
    ball_play: bool | None = Field(None, description="goalkeeper, ball carrier and defender before the rebuild "
                                                     "(default: on with ours, off with the thesis's methods)")
    opponent: str = Field("role", description="the other team: role, random or stationary")
    seed: int = Field(0, ge=0, le=2**32 - 1, description="one seed, one match")
    minutes: float = Field(10.0, gt=0, le=MAX_CONTROL_MINUTES, description="the whole match, two halves")
    live: str | None = Field(None, max_length=100,
                             description="live channel name: the viewer shows the match and the overlay")

    @field_validator("strategy")
    @classmethod
    def _controller(cls, v: StrategySpec) -> StrategySpec:
        if not v.controller:
            raise ValueError(f"strategy {v} is not the controller's: 1-5 (thesis Table 5.1) or stored:ID")
        if v.kind == "stored" and v.id >= 10**18:  # a row id the database can hold
            raise ValueError(f"strategy {v}: no stored strategy has so large an id")
        return v

    @field_validator("method")
    @classmethod
    def _method(cls, v: str) -> str:
        from matchlab.services.control import METHODS

        if v not in METHODS:
            raise ValueError(f"unknown method {v!r}; expected one of {sorted(METHODS)}")
        return v

    @field_validator("opponent")
    @classmethod
    def _opponent(cls, v: str) -> str:
        from matchlab.teams import TEAMS

        if v.lower() not in TEAMS:
            raise ValueError(f"unknown team {v!r}; expected one of {sorted(TEAMS)}")
        return v.lower()

    @model_validator(mode="after")
    def _settings(self) -> "ControlMatchParams":
        self.settings()  # an impossible override (an unknown selection, say) is refused here, not mid-match
        return self

    def settings(self) -> ControllerSettings:
        """The method's controller settings with the overrides given."""
        from matchlab.services.control import METHODS

        changes = {k: getattr(self, k) for k in ("selection", "targets", "hysteresis", "predict", "aim", "place",
                                                 "switch_zone") if getattr(self, k) is not None}
        try:
            return replace(METHODS[self.method], **changes)
        except MatchlabError as exc:
            raise ValueError(str(exc)) from None

    def ball_settings(self):
        """Ball play's settings (None: off), the method's default unless ``ball_play`` says."""
        from matchlab.services.control import ball_play_for

        return ball_play_for(self.method, self.ball_play)

    def match_config(self) -> MatchConfig:
        """The simulated match: the role-based team's place on the left is the controller's."""
        return MatchConfig(home="role", away=self.opponent, minutes=self.minutes, seed=self.seed).checked()
