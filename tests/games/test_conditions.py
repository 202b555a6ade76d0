"""The seven winning conditions of §3.2.1 judged on constructed ownership maps."""

import numpy as np
import pytest

from matchlab.errors import AnalysisError
from matchlab.games.conditions import Referee, WinCondition
from matchlab.games.grid import SHARED


def _own(rows):
    code = {"a": 0, "b": 1, "c": SHARED}
    return np.array([[code[ch] for ch in row] for row in rows], dtype=np.int8)


# Team a holds 6 cells in two blocks of 3; team b holds 5 cells in one block.
SPLIT = _own(["aaacb",
              "cccbb",
              "aaacb",
              "ccccb"])
# Team a's cells form one row across the pitch.
LINE = _own(["ccccc",
             "aaaaa",
             "bbccc",
             "bbccc"])
EVEN = _own(["aabbc"])


def _judge(cond, maps, ticks=10):
    ref = Referee(cond, ticks)
    for tick, own in enumerate(maps, start=1):
        finished, winner = ref.judge(tick, own)
        if finished:
            return tick, winner
    return None, None


def test_i_largest_distributed_area_after_n_ticks():
    cond = WinCondition("i")
    assert _judge(cond, [SPLIT] * 3, ticks=3) == (3, 0)  # 6 cells v 5
    assert _judge(cond, [SPLIT] * 2, ticks=3) == (None, None)  # not over yet
    assert _judge(cond, [EVEN], ticks=1) == (1, None)  # 2 v 2 is a draw


def test_ii_largest_contiguous_area_after_n_ticks():
    # a holds more cells (6 v 5) but b holds the larger block (5 v 3).
    assert _judge(WinCondition("ii"), [SPLIT] * 3, ticks=3) == (3, 1)


def test_iii_first_to_m_distributed_cells():
    cond = WinCondition("iii", cells=6)
    assert _judge(cond, [EVEN, SPLIT, SPLIT]) == (2, 0)


def test_iv_first_to_m_contiguous_cells():
    cond = WinCondition("iv", cells=4)
    assert _judge(cond, [EVEN, SPLIT]) == (2, 1)  # only b has a block of 4 or more


def test_v_hold_m_cells_for_n_ticks_resets_when_lost():
    cond = WinCondition("v", cells=6, hold=2)
    assert _judge(cond, [SPLIT, EVEN, SPLIT, EVEN]) == (None, None)
    assert _judge(cond, [SPLIT, EVEN, SPLIT, SPLIT]) == (4, 0)


def test_vi_hold_m_contiguous_cells_for_n_ticks():
    cond = WinCondition("hold-contiguous", cells=5, hold=3)
    assert _judge(cond, [SPLIT, SPLIT, SPLIT]) == (3, 1)


def test_vii_link_both_ends_of_the_pitch():
    assert _judge(WinCondition("vii"), [SPLIT, LINE]) == (2, 0)
    assert _judge(WinCondition("vii"), [SPLIT] * 3, ticks=3) == (3, None)  # drawn at the limit


def test_conditions_need_their_parameters():
    with pytest.raises(AnalysisError):
        WinCondition("iii")
    with pytest.raises(AnalysisError):
        WinCondition("v", cells=3)
    with pytest.raises(AnalysisError):
        WinCondition("viii")
