"""The simulator behind gymnasium's ``reset``/``step`` API, for people who train policies (as rSoccer users do).

Optional: ``pip install 'matchlab[gym]'``. ``MirosotEnv`` controls the left team (all its
robots) against a built-in opponent (``role`` by default, thesis Listing 2.1) on the Mirosot
field (or ``league="vss"``), one step per camera frame (32 ms).

- **Action** ``Box(-1, 1, (n, 2))``: per robot the left and right wheel as a share of the
  top-speed command, turned into radio pulses (A.3's speed law saturates at 128 pulses).
- **Observation** ``Box(-5, 5, (4 + 7n + 4n,))`` in the team's own frame (it attacks
  +x), lengths divided by the half-length, speeds by the top speed: ball x, y, vx, vy; each own
  robot x, y, sin θ, cos θ, vx, vy, ω / 10; each opponent x, y, vx, vy. Seen as every team of a
  simulated match sees the field: through the camera's noise (A.1, ``noise=False``: the true
  state); the opponent sees through its own.
- **Reward** +10 for a goal, -10 against, plus the ball's progress towards the opponents' goal
  (Δx / half-length) each step. **Terminated** at a goal; **truncated** after
  ``episode_seconds``.
"""

from __future__ import annotations

import math

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
except ImportError as exc:  # pragma: no cover - depends on the optional extra
    raise ImportError("matchlab.sim.env needs gymnasium: pip install 'matchlab[gym]'") from exc

from dataclasses import replace

from matchlab.robots.league import league as league_named
from matchlab.robots.team import TeamSetup
from matchlab.sim.referee import Referee
from matchlab.sim.step import Sides, Stepper
from matchlab.sim.vision import Vision
from matchlab.sim.world import World
from matchlab.teams import make_team

FRAME_STEPS = 2
TOP_PULSES = 128  # the speed law reaches the top speed here (A.3)
OBS_LIMIT = 5.0  # observations are clipped here (a ball can outrun a robot, about 2x its top speed)


class MirosotEnv(gym.Env):
    metadata = {"render_modes": []}

    def __init__(self, *, league: str = "mirosot", robots: int | None = None, opponent: str = "role",
                 episode_seconds: float = 60.0, noise: bool = True):
        super().__init__()
        self.league = league_named(league, robots)
        if not noise:
            self.league = replace(self.league, vision=replace(self.league.vision, sigma_pos=0.0, sigma_theta=0.0))
        self.opponent_name = opponent
        make_team(opponent)  # fail now on an unknown name
        self.n = self.league.robots_per_team
        self.episode_seconds = float(episode_seconds)
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self.n, 2), dtype=np.float32)
        self.observation_space = spaces.Box(-OBS_LIMIT, OBS_LIMIT, shape=(4 + 11 * self.n,), dtype=np.float32)
        self.world: World | None = None

    def _obs(self) -> np.ndarray:
        s = self.stepper.snapshot(0, self.world.state())
        L, v = self.league.pitch.half_length, self.league.robot.max_speed
        own = np.column_stack([s.own[:, :2] / L, np.sin(s.own[:, 2]), np.cos(s.own[:, 2]), s.own_vel[:, :2] / v,
                               s.own_vel[:, 2] / 10.0])
        opp = np.column_stack([s.opp[:, :2] / L, s.opp_vel[:, :2] / v])
        obs = np.concatenate([s.ball / L, s.ball_vel / v, own.ravel(), opp.ravel()])
        return np.clip(obs, -OBS_LIMIT, OBS_LIMIT).astype(np.float32)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self.world = World(self.league)
        self.referee = Referee(self.world, half_s=math.inf)
        self.referee.first_kicker = int(self.np_random.integers(0, 2))
        self.referee.start()
        self.opponent = make_team(self.opponent_name)
        frame_s = self.world.step_s * FRAME_STEPS
        self.opponent.reset(TeamSetup(n=self.n, pitch=self.league.pitch, robot=self.league.robot, frame_s=frame_s,
                                      seed=int(self.np_random.integers(0, 2**31))))
        visions = {side: Vision(self.league.vision, np.random.default_rng(int(self.np_random.integers(0, 2**31))),
                                frame_s) for side in (0, 1)}
        self.stepper = Stepper(self.world, Sides({1: self.opponent}, visions), referee=self.referee,
                               frame_steps=FRAME_STEPS)
        return self._obs(), {"score": tuple(self.referee.score)}

    def step(self, action):
        a = np.clip(np.asarray(action, dtype=float).reshape(self.n, 2), -1.0, 1.0)
        st = self.world.state()
        ball_x = float(st.ball[0])
        before = list(self.referee.score)
        self.world.command(0, np.rint(a * TOP_PULSES).astype(np.int64))
        self.stepper.step(st)
        ours, theirs = self.referee.score[0] - before[0], self.referee.score[1] - before[1]
        L = self.league.pitch.half_length
        reward = 10.0 * (ours - theirs) + (float(self.world.state().ball[0]) - ball_x) / L
        terminated = bool(ours or theirs)
        truncated = self.stepper.frame * self.world.step_s * FRAME_STEPS >= self.episode_seconds
        return self._obs(), float(reward), terminated, truncated, {"score": tuple(self.referee.score)}
