"""A lab session's settings in one validated value (the Lab page's body, the CLI's options)."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from matchlab.errors import MatchlabError
from matchlab.lab.brains import make_brain
from matchlab.lab.endpoints import radio_endpoint, vision_endpoint
from matchlab.lab.loop import LabLoop, LoopSettings
from matchlab.lab.radio import open_radio
from matchlab.lab.vision import FieldTransform, VisionInput
from matchlab.lab.watchdog import WatchdogSettings
from matchlab.robots.league import league as league_named
from matchlab.teams.spec import StrategySpec


class LabConfig(BaseModel):
    """One lab session's settings, validated once where they come in (the Lab page's body, the
    CLI's options) and handed on as this value: to the service, the loop's process, the record."""

    model_config = ConfigDict(frozen=True)

    vision: str = Field("fira://224.0.0.1:10002", max_length=300,
                        description="fira://GROUP_OR_HOST:PORT, ssl://..., grsim://...; ?interface=ADDR for multicast")
    radio: str = Field("fira://127.0.0.1:20011", max_length=300,
                       description="serial:///dev/ttyUSB0?baud=115200, fira://HOST:PORT or grsim://HOST:PORT")
    strategy: StrategySpec = Field("3", validate_default=True,
                                   description="1-5 (Table 5.1), stored:ID, role, formation, stationary")
    colour: Literal["blue", "yellow"] = "blue"
    side: Literal["left", "right", "auto"] = "auto"
    league: Literal["mirosot", "vss"] = "mirosot"
    robots: int | None = Field(None, ge=1, le=5, description="robots a side (default: the league's)")
    vision_timeout_ms: float = Field(100.0, ge=10, le=2000,
                                     description="the watchdog stops the robots after this long without vision")
    operator_timeout_ms: float = Field(500.0, ge=50, le=5000)
    # the field transform: vision units per metre ("auto": mm for SSL-Vision, m for FIRASim),
    # where vision's origin lies (m) and whether its +x points at the other goal
    scale: float | None = Field(None, gt=0, le=10, description="metres per vision unit; default mm for SSL, m for FIRASim")
    origin_x: float = Field(0.0, ge=-50, le=50)
    origin_y: float = Field(0.0, ge=-50, le=50)
    flip: bool = False
    record: bool = True
    realtime: bool = Field(False, description="SCHED_FIFO for the loop's process where the OS allows it")

    @field_validator("vision")
    @classmethod
    def _vision(cls, v: str) -> str:
        _refused(vision_endpoint, v)
        return v

    @field_validator("radio")
    @classmethod
    def _radio(cls, v: str) -> str:
        _refused(radio_endpoint, v)
        return v

    @model_validator(mode="after")
    def _loop(self) -> "LabConfig":
        _refused(self.loop_settings)
        return self

    def loop_settings(self) -> LoopSettings:
        return LoopSettings(colour=self.colour, side=self.side, league=self.league, robots=self.robots,
                            watchdog=WatchdogSettings(self.vision_timeout_ms / 1000.0,
                                                      self.operator_timeout_ms / 1000.0)).checked()

    def transform(self) -> FieldTransform:
        ep = vision_endpoint(self.vision)
        scale = self.scale if self.scale is not None else (1.0 if ep.scheme == "fira" else 0.001)
        return FieldTransform(scale=scale, origin=(self.origin_x, self.origin_y), flip=self.flip)

    def to_dict(self) -> dict:
        """As JSON has it (the strategy as its text): the status, the stored session's metadata."""
        return self.model_dump(mode="json")


def _refused(check, *args) -> None:
    """``check(*args)``; its refusal as the ValueError pydantic reports as the field's."""
    try:
        check(*args)
    except MatchlabError as exc:
        raise ValueError(str(exc)) from None


def open_loop(config: LabConfig, *, clock, strategy=None, **hooks) -> LabLoop:
    """Sockets, radio and brain for ``config``, and the loop that owns them (idle); ``strategy``
    the controller's strategy when ``config.strategy`` is ``stored:ID`` (loaded by the caller)."""
    cfg = config
    settings = cfg.loop_settings()
    lg = league_named(cfg.league, cfg.robots)
    brain = make_brain(cfg.strategy, strategy=strategy)
    vision = VisionInput(vision_endpoint(cfg.vision), cfg.transform())
    try:
        radio = open_radio(radio_endpoint(cfg.radio), yellow=cfg.colour == "yellow", spec=lg.robot)
    except Exception:
        vision.close()
        raise
    return LabLoop(settings, vision, radio, brain, clock=clock, record=cfg.record, **hooks)
