"""Each use case's parameters are one validated value, parsed once where they come in (the CLI's
options, an API body, a job's parameters) and handed on as that value."""

from __future__ import annotations

import pickle

import pytest
from pydantic import ValidationError

from matchlab.lab.config import LabConfig
from matchlab.services.control_match import MAX_CONTROL_MINUTES, ControlMatchParams
from matchlab.teams.spec import StrategySpec


def test_a_strategy_field_holds_the_parsed_spec_and_writes_its_text():
    p = ControlMatchParams(strategy=" Stored:12 ")
    assert p.strategy == StrategySpec("stored", id=12)
    assert p.model_dump(mode="json")["strategy"] == "stored:12"
    assert ControlMatchParams.model_validate(p.model_dump(mode="json")) == p
    assert ControlMatchParams().strategy == StrategySpec("builtin", number=1)


def test_control_match_refuses_by_field_name():
    for params, field, text in (({"strategy": "role"}, "strategy", "not the controller's"),
                                ({"strategy": "9"}, "strategy", "unknown strategy '9'"),
                                ({"minutes": MAX_CONTROL_MINUTES + 1}, "minutes", "less than or equal to 60"),
                                ({"method": "best"}, "method", "unknown method 'best'")):
        with pytest.raises(ValidationError) as refused:
            ControlMatchParams(**params)
        (err,) = refused.value.errors()
        assert err["loc"] == (field,) and text in err["msg"], (params, err)


def test_the_job_the_cli_and_the_api_share_the_control_match_model():
    from matchlab.jobs.kinds import get_kind, load_kinds

    load_kinds()
    assert get_kind("control-match").params is ControlMatchParams
    p = ControlMatchParams(strategy="2", method="thesis", switch_zone=0.25, minutes=0.5, seed=3)
    assert p.settings().switch_zone == 0.25 and p.match_config().minutes == 0.5


def test_lab_config_is_one_value_from_the_page_to_the_loop_process():
    cfg = LabConfig(vision="fira://127.0.0.1:10002", strategy="stored:7", colour="yellow")
    assert cfg.strategy == StrategySpec("stored", id=7) and cfg.strategy.kind == "stored"
    assert pickle.loads(pickle.dumps(cfg)) == cfg  # what the loop's process receives: no second parse
    assert cfg.to_dict()["strategy"] == "stored:7"
    assert LabConfig().strategy == StrategySpec("builtin", number=3)  # the page's and the CLI's default
    with pytest.raises(ValidationError) as refused:
        LabConfig(radio="carrier-pigeon://x")
    assert refused.value.errors()[0]["loc"] == ("radio",)
