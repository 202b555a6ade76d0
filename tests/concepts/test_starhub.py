"""Star-hub analysis on Table 4.8 (thesis §4.4: 91 maximal hubs, Table 4.9) and fast vs reference."""

import numpy as np
import pytest

from matchlab.concepts.mining.closed import iter_closed, mine_hubs, resolve_support
from matchlab.concepts.mining.starhub import star_hubs_reference

# Table 4.9 / reference README: support -> (size of the largest hub, its variables)
TABLE_4_9 = {
    6: "x25 x26 x27 x28 x29 x30",
    5: "x10 x13 x15 x21 x25 x26 x27 x28 x29 x30 x31 x32",
    4: "x6 x7 x10 x13 x15 x21 x23 x24 x25 x26 x27 x28 x29 x30 x31 x32",
    3: "x5 x6 x7 x8 x9 x10 x13 x15 x17 x21 x22 x23 x24 x25 x26 x27 x28 x29 x30 x31 x32",
    2: "x3 x5 x6 x7 x8 x9 x10 x11 x13 x15 x17 x18 x21 x22 x23 x24 x25 x26 x27 x28 x29 x30 x31 x32",
    1: "x3 x5 x6 x7 x8 x9 x10 x11 x13 x15 x16 x17 x18 x20 x21 x22 x23 x24 x25 x26 x27 x28 x29 x30 x31 x32 x41 x44",
}


def closed_sets(matrix, min_support=1, engine="bitset"):
    return sorted((tuple(np.flatnonzero(m).tolist()), int(s))
                  for masks, sup in iter_closed(matrix, min_support, engine) for m, s in zip(masks, sup))


def test_reference_finds_91_hubs(table_4_8):
    _, _, matrix = table_4_8
    assert matrix.shape == (8, 34)
    assert len(star_hubs_reference(matrix)) == 91


@pytest.mark.parametrize("engine", ["bitset", "pyfim"])
def test_fast_miner_matches_reference_on_table_4_8(table_4_8, engine):
    _, _, matrix = table_4_8
    assert closed_sets(matrix, 1, engine) == sorted(star_hubs_reference(matrix))


@pytest.mark.parametrize("engine", ["bitset", "pyfim"])
def test_table_4_9_largest_hub_per_support(table_4_8, engine):
    _, variables, matrix = table_4_8
    hubs = mine_hubs(matrix, engine=engine, variables=variables)
    largest = hubs.largest_per_support()
    assert 8 not in largest  # "no hub which occurs across all 8 desirable primitives"
    for support, names in TABLE_4_9.items():
        assert " ".join(largest[support].variables) == names
    # support 7: the largest hubs have one variable; x17 (Table 4.9) and x6 (§4.4) tie
    sevens = {h.variables for h in hubs if h.support == 7}
    assert sevens == {("x6",), ("x17",)}
    # §4.4: x6 is the most common variable in the hubs
    freq = hubs.variable_frequency()
    assert max(freq, key=freq.get) == "x6"


def test_minimum_support_filters(table_4_8):
    _, _, matrix = table_4_8
    all_hubs = star_hubs_reference(matrix)
    for s in (2, 3, 5):
        assert closed_sets(matrix, s) == sorted(h for h in all_hubs if h[1] >= s)
    assert closed_sets(matrix, 0.5) == sorted(h for h in all_hubs if h[1] >= 4)


@pytest.mark.parametrize("seed", range(4))
def test_fast_miners_agree_with_reference_on_random_matrices(seed):
    rng = np.random.default_rng(seed)
    for _ in range(40):
        n, k = int(rng.integers(1, 13)), int(rng.integers(1, 16))
        matrix = rng.random((n, k)) < rng.uniform(0.2, 0.9)
        reference = sorted(star_hubs_reference(matrix))
        for s in (1, 2, 4):
            expected = [h for h in reference if h[1] >= s]
            assert closed_sets(matrix, s, "bitset") == expected
            assert closed_sets(matrix, s, "pyfim") == expected


def test_bitset_miner_on_more_than_64_rows_against_pyfim():
    rng = np.random.default_rng(7)
    latent = rng.random((150, 3))
    matrix = (latent[:, [0, 0, 1, 1, 2, 2, 0, 1, 2, 0, 1, 2]] + 0.3 * rng.random((150, 12))) > 0.7
    assert closed_sets(matrix, 5, "bitset") == closed_sets(matrix, 5, "pyfim")
    assert len(closed_sets(matrix, 5)) > 50


def test_edge_cases():
    assert closed_sets(np.zeros((0, 3), bool)) == []
    assert closed_sets(np.zeros((3, 0), bool)) == []
    assert closed_sets(np.ones((3, 2), bool)) == [((0, 1), 3)]
    assert closed_sets(np.ones((3, 2), bool), 4) == []
    assert resolve_support(0.1, 1000) == 100 and resolve_support(0, 10) == 1


def test_wide_matrix_uses_both_expansion_paths_and_agrees_with_pyfim():
    # 40 frequent variables: the first nodes are expanded with numpy bitsets, deep ones with ints
    rng = np.random.default_rng(8)
    latent = rng.random((200, 5))
    matrix = (latent[:, rng.integers(0, 5, 40)] + 0.5 * rng.random((200, 40))) > 0.75
    assert (matrix.sum(axis=0) >= 60).sum() > 24
    found = closed_sets(matrix, 60, "bitset")
    assert found == closed_sets(matrix, 60, "pyfim")
    assert len(found) > 200
