"""The Space-Time Possession Game engine (thesis §3.2.1-§3.2.2).

Two teams of ``players`` on a ``width`` x ``height`` grid of cells; team 0 (home) starts in the
left half, team 1 (away) in the right half. At every tick of the discrete clock all players
move once, in an order drawn at random for that tick ("players move in a randomly determined
order", §3.2.2), each to an adjacent unoccupied cell of its 8-neighbourhood or staying put, as
its team's strategy decides at its turn. Ownership and the winning conditions are in
:mod:`.grid` and :mod:`.conditions`; the strategies in :mod:`.stpg_strategies`.

Choices where the thesis is silent (all configurable):

- Grid 31 x 21 cells: about the 105 x 68 aspect of a football pitch, odd so that there is a
  centre row and a neutral centre column (column 15) between the two halves, and small, as
  the thesis's cellular automaton was ("processing time ... increased dramatically with pitch
  size", §3.3).
- Game length N = 100 ticks: more than three times the 30 ticks a player needs to cross the
  pitch, so every strategy can reach the configuration it is heading for.
- Openings: "the same symmetrical opening positions" for every match; each team sits on the
  five points of a die face spread over its own half — (4, 5), (4, 15), (7, 10), (10, 5),
  (10, 15) for the left team on the default grid, mirrored (x -> width - 1 - x) for the right.
  The layout is symmetric about both centre lines, so neither team nor wing is favoured.
  A straight line of five facing another was tried and rejected: once the gap between the
  lines is odd no single one-cell move changes a team's exclusive area, so Cooperative,
  Team Grow and Reinforce freeze at about 52 % against Stationary, where Table 3.4 has them
  taking 65-70 % from it (from the die they reach 57-62 %).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from matchlab.errors import AnalysisError
from matchlab.games.board import Board
from matchlab.games.conditions import Referee, WinCondition
from matchlab.games.grid import distributed_areas, ownership
from matchlab.games.stpg_strategies import get_strategy, strategy_name


@dataclass(frozen=True)
class StpgConfig:
    """Rules of one Space-Time Possession Game; openings (2, n, 2) int (x, y) or None."""

    width: int = 31
    height: int = 21
    players: int = 5
    ticks: int = 100
    condition: WinCondition = field(default_factory=WinCondition)
    openings: tuple | None = None  # nested tuples so the config stays hashable and JSON-safe

    def opening_positions(self) -> np.ndarray:
        """(2, n, 2) int (x, y) of both teams at tick 0."""
        if self.openings is not None:
            pos = np.asarray(self.openings, dtype=np.int64)
        else:
            pos = symmetric_openings(self.width, self.height, self.players)
        _check_openings(pos, self)
        return pos


def symmetric_openings(width: int, height: int, players: int = 5) -> np.ndarray:
    """(2, n, 2) int: each team on die-face points of its own half, mirrored across the pitch.

    Five players take the five-point face; other team sizes fill the rows of a grid of points
    spread evenly over the half (still symmetric about the centre row).
    """
    half = width // 2  # columns 0 .. half-1 are the left half (an odd width leaves a neutral
    if players == 5:   # centre column)
        fx, fy = np.array([0.25, 0.25, 0.5, 0.75, 0.75]), np.array([0.25, 0.75, 0.5, 0.25, 0.75])
    else:
        cols = int(np.ceil(np.sqrt(players)))
        rows = int(np.ceil(players / cols))
        gx, gy = np.meshgrid((np.arange(cols) + 0.5) / cols, (np.arange(rows) + 0.5) / rows)
        fx, fy = gx.ravel()[:players], gy.ravel()[:players]
    x = np.round(fx * (half - 1)).astype(np.int64)
    y = np.round(fy * (height - 1)).astype(np.int64)
    left = np.stack([x, y], axis=1)
    right = np.stack([width - 1 - x, y], axis=1)
    return np.stack([left, right])


def _check_openings(pos: np.ndarray, cfg: StpgConfig) -> None:
    if pos.shape != (2, cfg.players, 2):
        raise AnalysisError(f"openings: expected shape (2, {cfg.players}, 2), got {pos.shape}")
    flat = pos.reshape(-1, 2)
    if (flat < 0).any() or (flat[:, 0] >= cfg.width).any() or (flat[:, 1] >= cfg.height).any():
        raise AnalysisError("openings: a player starts outside the grid")
    if len({tuple(p) for p in flat.tolist()}) != len(flat):
        raise AnalysisError("openings: two players start on the same cell (or too many players "
                            "for the grid)")


@dataclass(frozen=True, eq=False)
class StpgGame:
    """A played game. positions (T, 2, n, 2) int16 (x, y) after each tick, T = end_tick + 1
    (index 0 is the opening); areas (T, 2) int exclusively owned cells; winner 0, 1 or None."""

    config: StpgConfig
    home: str
    away: str
    seed: int
    positions: np.ndarray
    areas: np.ndarray
    winner: int | None
    end_tick: int

    @property
    def cells(self) -> int:
        return self.config.width * self.config.height

    @property
    def final_area_pct(self) -> tuple[float, float]:
        """Exclusively owned area of each team at the end, % of the grid (Table 3.4's unit)."""
        a = self.areas[-1] * 100.0 / self.cells
        return (float(a[0]), float(a[1]))

    def ownership(self) -> np.ndarray:
        """(T, H, W) int8 owner of every cell after every tick (see :func:`.grid.ownership`)."""
        return ownership(self.positions, self.config.width, self.config.height)


def run_game(config: StpgConfig, home: str, away: str, seed: int) -> StpgGame:
    """Play one game, home (team 0, left) against away (team 1, right), from ``seed``.

    The seed fixes the move order of every tick and every random choice of the strategies.
    """
    names = (strategy_name(home), strategy_name(away))
    play = (get_strategy(names[0]), get_strategy(names[1]))
    rng = np.random.default_rng(seed)
    board = Board(config.opening_positions(), config.width, config.height)
    referee = Referee(config.condition, config.ticks)
    history = [board.positions]
    winner, tick = None, 0
    for tick in range(1, config.ticks + 1):
        for p in rng.permutation(len(board.cells)):
            cands = board.candidates(p)
            choice = play[board.team[p]](board, int(p), rng)
            board.move(int(p), int(cands[choice]))
        history.append(board.positions)
        own = ownership(board.positions, config.width, config.height)
        finished, winner = referee.judge(tick, own)
        if finished:
            break
    positions = np.stack(history).astype(np.int16)
    areas = distributed_areas(ownership(positions, config.width, config.height))
    return StpgGame(config, names[0], names[1], int(seed), positions, areas, winner, tick)
