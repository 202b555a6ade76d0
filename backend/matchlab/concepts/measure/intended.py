"""The intended receiver of a pass: who the kick sent the ball to, read from the state at the kick.

Thesis §4.7 measures variables of "the receiving player". The player who received the ball is
known only once the pass is over, and it is the outcome itself: for a failed pass he is an
opponent (§4.3.4: "unsuccessful if it is on the opposing team"). A variable about him is
therefore computed on a different side's players depending on the label (his "opponents" are
the passer's team-mates; taken out of his own side, he leaves 10 opponents instead of 11), so it
separates the classes by construction ("closer to the receiver than the 11th
opponent" took one value, 11, on most failed passes and never on a successful one).

matchlab's PASS variables describe instead the **intended receiver**, the same way for every
pass: the passer's team-mate who could first meet the ball on the path the kick gave it. From
the kick frame ``s`` only:

- the ball leaves from its position at ``s`` with the displacement of the next frame, and slows
  by the league's ball decay each frame (rcssserver's ``ball_decay`` when the log gives it, else
  half its speed a second); the path is followed until the ball has lost 99 % of its speed;
- a team-mate (not the passer) can be at the path's point of frame ``t`` when his distance to it,
  less the kickable distance, is covered at half the league's top speed in ``t`` frames (players
  turn and accelerate first; at full speed a far team-mate would beat a near one too often);
- he meets it at the first frame whose point he can reach by then (the ball waits at the end
  of its path); the intended receiver is the team-mate with the earliest meeting (ties: the
  nearer to his meeting point).

On the 12 shared logs it is the player who received a successful pass 89 % of the time
(``tests/concepts/test_intended_receiver.py``, which also checks an intercepted pass by hand).
"""

from __future__ import annotations

import numpy as np

from matchlab.model.match import Match

# the fraction of the league's top speed a player runs at to meet a pass (see module docstring)
RUN_SPEED_SHARE = 0.5
# the ball's speed kept after one second when the log carries no decay (RoboCup: 0.94^10 = 0.54)
DEFAULT_DECAY_PER_SECOND = 0.5


def ball_decay_per_frame(match: Match) -> float:
    """The ball's speed kept from one frame to the next (rcssserver ``ball_decay`` if logged)."""
    logged = (match.meta.params or {}).get("server_param", {}).get("ball_decay")
    if logged is not None and 0.0 < float(logged) < 1.0:
        return float(logged)
    return DEFAULT_DECAY_PER_SECOND ** (1.0 / max(match.meta.frame_rate_hz, 1e-9))


def intended_receivers(match: Match, kick: np.ndarray, passer_team: np.ndarray, passer: np.ndarray) -> np.ndarray:
    """(E,) int64 slot, in the passer's team, of each pass's intended receiver (-1: no team-mate on
    the pitch). ``kick`` (E,) frame indices of the kicks, ``passer_team`` / ``passer`` (E,) the passers."""
    kick = np.asarray(kick, dtype=np.int64)
    E = kick.size
    if E == 0:
        return np.zeros(0, dtype=np.int64)
    team = np.asarray(passer_team, dtype=np.int64)
    passer = np.asarray(passer, dtype=np.int64)
    q = ball_decay_per_frame(match)
    dt = 1.0 / max(match.meta.frame_rate_hz, 1e-9)
    c = match.meta.constants
    run = RUN_SPEED_SHARE * c.player_max_speed * dt  # m a frame
    horizon = int(np.ceil(np.log(0.01) / np.log(q))) if q > 0 else 1
    t = np.arange(horizon + 1, dtype=np.float64)
    b0 = match.ball[kick]
    step = match.ball[np.minimum(kick + 1, match.n_frames - 1)] - b0
    step = np.where(np.isfinite(step), step, 0.0)
    travelled = (1.0 - q ** t) / (1.0 - q) if q < 1 else t  # frames of the first step's length
    path = b0[:, None, :] + step[:, None, :] * travelled[None, :, None]  # (E, H, 2)
    mates = match.players[kick, team]  # (E, N, 2)
    gap = np.linalg.norm(mates[:, :, None, :] - path[:, None, :, :], axis=-1)  # (E, N, H)
    need = np.maximum(gap - c.kickable_distance, 0.0) / max(run, 1e-9)  # frames to get there
    # he meets the ball at frame t if he can be there by then; the ball waits at the path's end
    meet = np.where(need <= t, t, np.inf)
    meet[..., -1] = np.maximum(need[..., -1], t[-1])
    best = np.argmin(meet, axis=2)  # (E, N): the first frame he can meet it
    when = np.take_along_axis(meet, best[..., None], axis=2)[..., 0]
    where = np.take_along_axis(gap, best[..., None], axis=2)[..., 0]
    out_of_play = np.isnan(mates[..., 0])
    out_of_play[np.arange(E), passer] = True
    # the earliest meeting; among equal ones (several already at the path) the nearer
    key = np.where(out_of_play, np.inf, when + 1e-6 * np.minimum(where, 1e5))
    pick = np.argmin(key, axis=1)
    return np.where(np.isfinite(key[np.arange(E), pick]), pick, -1).astype(np.int64)
