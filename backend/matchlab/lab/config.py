"""A lab's settings in one validated object (the page's form, the CLI's options, the API's body)."""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

from matchlab.lab import LabError
from matchlab.lab.brains import make_brain
from matchlab.lab.endpoints import radio_endpoint, vision_endpoint
from matchlab.lab.loop import LabLoop, LoopSettings
from matchlab.lab.radio import open_radio
from matchlab.lab.vision import FieldTransform, VisionInput
from matchlab.lab.watchdog import WatchdogSettings
from matchlab.robots.league import league as league_named
from matchlab.teams.spec import StrategyError, StrategySpec


@dataclass(frozen=True)
class LabConfig:
    vision: str = "fira://224.0.0.1:10002"
    radio: str = "fira://127.0.0.1:20011"
    strategy: str = "formation"
    colour: str = "blue"
    side: str = "auto"
    league: str = "mirosot"
    robots: int | None = None
    vision_timeout_ms: float = 100.0
    operator_timeout_ms: float = 500.0
    # the field transform: vision units per metre ("auto": mm for SSL-Vision, m for FIRASim),
    # where vision's origin lies (m) and whether its +x points at the other goal
    scale: float | None = None
    origin_x: float = 0.0
    origin_y: float = 0.0
    flip: bool = False
    record: bool = True
    realtime: bool = False  # run the loop's process under SCHED_FIFO where the OS allows it

    def checked(self) -> "LabConfig":
        vision_endpoint(self.vision)
        radio_endpoint(self.radio)
        league_named(self.league, self.robots)
        try:
            StrategySpec.parse(self.strategy)
        except StrategyError as exc:
            raise LabError(str(exc)) from None
        self.loop_settings()
        if self.scale is not None and not 0 < self.scale <= 10:
            raise LabError("scale (metres per vision unit) must be in (0, 10]")
        if not 50 <= self.operator_timeout_ms <= 5000:
            raise LabError("the operator timeout must be 50-5000 ms")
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
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> "LabConfig":
        known = set(cls.__dataclass_fields__)
        return replace(cls(), **{k: v for k, v in d.items() if k in known})


def open_loop(config: LabConfig, *, clock, strategy=None, **hooks) -> LabLoop:
    """Sockets, radio and brain for ``config``, and the loop that owns them (idle); ``strategy``
    the controller's strategy when ``config.strategy`` is ``stored:ID`` (loaded by the caller)."""
    cfg = config.checked()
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
