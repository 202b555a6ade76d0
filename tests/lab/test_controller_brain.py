"""The representative controller (thesis ch. 5) drives the lab: Table 5.1's strategy 3 on the
simulator's frames, its targets reached by the shared motion control, its overlay in the live
frame in the field's frame."""

from __future__ import annotations

import numpy as np
import pytest

from matchlab.lab import LabError
from matchlab.lab.brains import make_brain
from matchlab.teams.spec import StrategySpec
from lab_helpers import Rig


def test_strategy_3_decides_targets_and_sends_its_overlay(receiver):
    frames = []
    rig = Rig(receiver, brain="3")
    rig.loop.on_frame = frames.append
    try:
        rig.loop.start()
        for _ in range(40):
            rig.frame()
        assert rig.loop.state == "running" and rig.loop.controller_errors == 0
        d = rig.loop.view.decision
        assert d.overlay["strategy"] and d.overlay["play"] in ("IN HOME", "IN AWAY")
        assert np.isfinite(d.targets[:, :2]).all() and d.targets.shape == (5, 3)
        assert d.detail.play == d.overlay["play"]
        # ball play first (the same brain as control match): a keeper and a carrier, the rest rebuild
        assert d.roles.count("goalkeeper") == 1 and d.roles.count("ball") == 1
        assert set(d.roles) <= {"goalkeeper", "ball", "defender", "shape", "hold"}
        assert d.overlay["ball_play"]["carrier"] == d.roles.index("ball")
        f = frames[-1]
        assert f.control is not None and f.control["play"] == d.overlay["play"]
        # we defend the right goal: the field-frame targets are the controller's turned half a turn
        assert rig.loop.side == 1
        np.testing.assert_allclose(f.targets[1], -d.targets[:, :2])
        assert np.isnan(f.targets[0]).all()
        assert any(c.any() for c in rig.commands())
    finally:
        rig.close()


def test_unknown_controller_strategies_are_refused_at_the_edge():
    from pydantic import ValidationError

    from matchlab.lab.config import LabConfig

    with pytest.raises(ValidationError, match="strategy\n.*unknown strategy '9'"):
        LabConfig(strategy="9")
    with pytest.raises(LabError, match="stored"):
        make_brain(StrategySpec.parse("stored:4"))  # a stored strategy needs the database


def test_a_strategy_stored_from_hubs_plays_the_lab(tmp_path, sqlite_url):
    from matchlab.control import builtin
    from matchlab.services.control import load_strategy, save_strategy, strategy_choices
    from matchlab.store.db import session_scope, upgrade

    upgrade(sqlite_url)
    with session_scope(sqlite_url) as session:
        sid = save_strategy(session, builtin(2))
    specs = [c["spec"] for c in strategy_choices(sqlite_url)]
    assert specs[:5] == ["1", "2", "3", "4", "5"] and f"stored:{sid}" in specs  # what the Lab page offers
    # the application layer loads it; the lab gets the value
    spec = StrategySpec.parse(f"stored:{sid}")
    brain = make_brain(spec, strategy=load_strategy(sqlite_url, spec))
    assert brain.strategy.to_dict() == builtin(2).to_dict()
