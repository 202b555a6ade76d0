"""The C closed-set kernel (concepts/mining/_lcm.c, engine "c") against Listing 4.8 and the other miners."""

import numpy as np
import pytest

from matchlab.concepts.mining import closed
from matchlab.concepts.mining.closed import iter_closed, mine_hubs
from matchlab.concepts.mining.starhub import star_hubs_reference
from matchlab.errors import AnalysisError

try:
    from matchlab.concepts.mining import _lcm
except ImportError:  # pragma: no cover - depends on the build
    _lcm = None

pytestmark = pytest.mark.skipif(
    _lcm is None, reason="C kernel matchlab.concepts.mining._lcm not built (no C compiler at install); engine 'bitset' is used"
)


def as_sorted(batches):
    return sorted((tuple(np.flatnonzero(m).tolist()), int(s)) for masks, sup in batches for m, s in zip(masks, sup))


def closed_sets(matrix, min_support=1, engine="c"):
    return as_sorted(iter_closed(matrix, min_support, engine))


def kernel_sets(matrix, min_support, chunk=65536, compress=True):
    """Through the kernel directly, with a chosen chunk size and code path."""
    return as_sorted(closed._c(np.asarray(matrix, bool), min_support, chunk, compress))


def correlated(rng, n, k, factors, threshold, noise=0.5):
    """Columns driven by a few latent factors, so that many rows share long variable sets."""
    latent = rng.random((n, factors))
    return (latent[:, rng.integers(0, factors, k)] + noise * rng.random((n, k))) > threshold


def test_c_is_the_default_engine_when_built():
    assert closed.DEFAULT_ENGINE == "c"


def test_table_4_8_gives_the_91_hubs_of_listing_4_8(table_4_8):
    _, variables, matrix = table_4_8
    found = closed_sets(matrix)
    assert len(found) == 91
    assert found == sorted(star_hubs_reference(matrix))
    # Table 4.9: the largest hub seen by all but two of the 8 desirable primitives
    largest = mine_hubs(matrix, engine="c", variables=variables).largest_per_support()
    assert " ".join(largest[6].variables) == "x25 x26 x27 x28 x29 x30"


@pytest.mark.parametrize("seed", range(3))
def test_agrees_with_listing_4_8_on_small_random_matrices(seed):
    # up to 130 variables: item masks of one, two and three words
    rng = np.random.default_rng(100 + seed)
    for _ in range(40):
        n, k = int(rng.integers(1, 11)), int(rng.integers(1, 131))
        matrix = rng.random((n, k)) < rng.uniform(0.2, 0.9)
        reference = sorted(star_hubs_reference(matrix))
        for s in (1, 2, 4):
            expected = [h for h in reference if h[1] >= s]
            assert closed_sets(matrix, s) == expected
            assert kernel_sets(matrix, s, compress=False) == expected


@pytest.mark.parametrize("seed", range(3))
def test_agrees_with_bitset_and_pyfim_on_random_matrices(seed):
    rng = np.random.default_rng(200 + seed)
    checked = 0
    for _ in range(12):
        n, k = int(rng.integers(40, 400)), int(rng.integers(60, 131))
        matrix = rng.random((n, k)) < rng.uniform(0.05, 0.25)
        for fraction in (0.05, 0.1, 0.2):
            s = max(1, int(fraction * n))
            expected = closed_sets(matrix, s, "pyfim")
            assert closed_sets(matrix, s) == expected
            assert closed_sets(matrix, s, "bitset") == expected
            assert kernel_sets(matrix, s, compress=False) == expected
            checked += len(expected)
    assert checked > 1000


@pytest.mark.parametrize("n, k, factors, noise, threshold, support",
                         [(150, 40, 5, 0.5, 0.95, 15), (700, 130, 8, 0.3, 1.0, 50), (3000, 20, 5, 0.5, 0.8, 300)])
def test_agrees_with_bitset_and_pyfim_on_correlated_matrices(n, k, factors, noise, threshold, support):
    # long closed sets over rows of several words (compressed children of 1 to 47 words)
    matrix = correlated(np.random.default_rng(n), n, k, factors, threshold, noise)
    expected = closed_sets(matrix, support, "pyfim")
    assert len(expected) > 300
    assert max(len(items) for items, _ in expected) >= 5
    if k > 64:  # some masks span two words
        assert any(items[0] < 64 <= items[-1] for items, _ in expected)
    assert closed_sets(matrix, support) == expected
    assert closed_sets(matrix, support, "bitset") == expected
    assert kernel_sets(matrix, support, compress=False) == expected


def test_chunking_does_not_change_the_result():
    matrix = correlated(np.random.default_rng(5), 200, 70, 4, 1.1)
    whole = kernel_sets(matrix, 8)
    assert len(whole) > 2000
    for chunk in (1, 7, 1000):
        batches = list(closed._c(matrix, 8, chunk))
        assert all(len(sup) <= chunk for _, sup in batches)
        assert sum(len(sup) for _, sup in batches[:-1]) == chunk * (len(batches) - 1)  # only the last is short
        assert as_sorted(batches) == whole


def test_each_closed_set_once_and_closed():
    matrix = correlated(np.random.default_rng(150), 150, 40, 5, 0.95)
    masks = np.concatenate([m for m, _ in iter_closed(matrix, 15)])
    supports = np.concatenate([s for _, s in iter_closed(matrix, 15)])
    assert len(np.unique(masks, axis=0)) == len(masks) > 1000
    rows = matrix[:, None, :] | ~masks[None, :, :]  # (n, h, k): row contains the set
    containing = rows.all(axis=2)
    np.testing.assert_array_equal(containing.sum(axis=0), supports)
    # closed: the variables common to the rows containing a set are the set itself
    common = np.array([matrix[containing[:, h]].all(axis=0) for h in range(len(masks))])
    np.testing.assert_array_equal(common, masks)


def test_set_shared_by_every_row_and_edge_cases():
    everywhere = np.array([[1, 1, 0], [1, 0, 1], [1, 1, 1]], bool)  # column 0 in every row
    for matrix in (everywhere, everywhere[:, 1:], np.ones((3, 2), bool), np.zeros((4, 3), bool)):
        for s in (1, 2, 3, 4):
            assert closed_sets(matrix, s) == closed_sets(matrix, s, "bitset")
    assert closed_sets(everywhere) == [((0,), 3), ((0, 1), 2), ((0, 1, 2), 1), ((0, 2), 2)]
    assert closed_sets(everywhere[:, 1:]) == [((0,), 2), ((0, 1), 1), ((1,), 2)]  # no empty set
    assert closed_sets(np.ones((3, 2), bool)) == [((0, 1), 3)]
    assert closed_sets(np.ones((3, 2), bool), 4) == []
    assert closed_sets(np.zeros((4, 3), bool)) == []
    assert closed_sets(np.zeros((0, 3), bool)) == []
    assert closed_sets(np.zeros((3, 0), bool)) == []


def test_kernel_rejects_bad_input():
    with pytest.raises(ValueError):
        _lcm.ClosedSets(b"\x01" * 5, 2, 3, 1)
    with pytest.raises(ValueError):
        _lcm.ClosedSets(b"\x01" * 6, 2, 3, 0)
    with pytest.raises(AnalysisError):
        list(iter_closed(np.ones((2, 2)), 1, "lcm"))
