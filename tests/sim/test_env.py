"""The gymnasium environment passes gymnasium's own checker and ends at goals."""

from __future__ import annotations

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium", reason="the optional gym extra is not installed")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from matchlab.sim.env import MirosotEnv  # noqa: E402


def test_gymnasium_checker_accepts_it():
    check_env(MirosotEnv(episode_seconds=2.0), skip_render_check=True)


def test_an_episode_runs_and_a_goal_ends_it():
    env = MirosotEnv(opponent="stationary", episode_seconds=5.0)
    obs, info = env.reset(seed=3)
    assert obs.shape == (4 + 11 * 5,) and info["score"] == (0, 0)
    obs2, r, term, trunc, _ = env.step(np.ones((5, 2)))
    assert not (term or trunc) and not np.array_equal(obs, obs2)
    env.world.place_ball(1.0, 0.12, 2.0, 0.0)  # rolling into the right goal past its keeper: ours
    total = 0.0
    for _ in range(30):
        _, r, term, trunc, info = env.step(np.zeros((5, 2)))
        total += r
        if term:
            break
    assert term and info["score"] == (1, 0) and total > 10.0
    steps = 0
    env.reset(seed=3)
    while True:
        steps += 1
        *_, term, trunc, _ = env.step(np.zeros((5, 2)))
        if term or trunc:
            break
    assert trunc and steps == int(5.0 / 0.032) + 1


def test_the_agent_and_its_opponent_see_through_the_camera_s_noise():
    # as every team of run_match does (A.1: sigma 3 mm); noise=False gives the true state
    exact, noisy = MirosotEnv(noise=False), MirosotEnv()
    obs_exact, _ = exact.reset(seed=5)
    obs_noisy, _ = noisy.reset(seed=5)
    L = exact.league.pitch.half_length
    st = exact.world.state()
    np.testing.assert_allclose(obs_exact[:2], st.ball / L, rtol=0, atol=1e-6)
    err = np.abs(obs_noisy[:2] - obs_exact[:2]) * L
    assert 0 < err.max() < 0.02  # metres: a few sigma of 3 mm
    assert noisy.stepper.sides.visions[1].spec.sigma_pos == 0.003
