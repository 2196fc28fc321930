import itertools

import numpy as np
import pytest

from policies.cgda.dtw import DtwRows, cost_matrix, dtw, frame_distances


def brute_force_dtw(a: np.ndarray, b: np.ndarray) -> float:
    """The textbook O(NM) recursion, one cell at a time."""
    a = a.reshape(len(a), -1)
    b = b.reshape(len(b), -1)
    n, m = len(a), len(b)
    cost = np.full((n + 1, m + 1), np.inf)
    cost[0, 0] = 0.0
    for i, j in itertools.product(range(1, n + 1), range(1, m + 1)):
        d = float(np.linalg.norm(a[i - 1] - b[j - 1]))
        cost[i, j] = d + min(cost[i - 1, j - 1], cost[i - 1, j], cost[i, j - 1])
    return float(cost[n, m])


@pytest.mark.parametrize("features", [1, 3])
def test_dtw_matches_brute_force_on_random_series(features):
    rng = np.random.default_rng(features)
    for _ in range(40):
        n, m = rng.integers(1, 25, size=2)
        a = rng.normal(size=(n, features)) * rng.uniform(0.1, 100)
        b = rng.normal(size=(m, features)) * rng.uniform(0.1, 100)
        assert dtw(a, b) == pytest.approx(brute_force_dtw(a, b), rel=1e-9, abs=1e-9)


def test_dtw_of_identical_and_time_warped_series_is_zero():
    a = np.array([0.0, 1.0, 2.0, 3.0])
    assert dtw(a, a) == 0.0
    assert dtw(a, np.array([0.0, 0.0, 1.0, 2.0, 2.0, 2.0, 3.0])) == 0.0


def test_dtw_is_symmetric_and_uses_euclidean_frames():
    a = np.array([[0.0, 0.0]])
    b = np.array([[3.0, 4.0]])
    assert dtw(a, b) == pytest.approx(5.0)
    rng = np.random.default_rng(0)
    x, y = rng.normal(size=(7, 2)), rng.normal(size=(11, 2))
    assert dtw(x, y) == pytest.approx(dtw(y, x))


def test_cost_matrix_last_entry_is_the_discrepancy():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=9), rng.normal(size=5)
    assert cost_matrix(frame_distances(a, b))[-1, -1] == pytest.approx(brute_force_dtw(a, b))


def test_incremental_rows_give_every_prefix_discrepancy():
    rng = np.random.default_rng(5)
    reference = rng.normal(size=(8, 2))
    observed = rng.normal(size=(6, 2))
    rows = DtwRows(reference)
    for i, frame in enumerate(observed):
        peeked = rows.peek(frame)
        row = rows.append(frame)
        assert np.array_equal(peeked, row)
        for k in range(len(reference)):
            assert row[k] == pytest.approx(brute_force_dtw(observed[: i + 1], reference[: k + 1]))
    assert rows.length == len(observed)


def test_empty_series_are_rejected():
    with pytest.raises(ValueError):
        dtw(np.zeros((0, 1)), np.zeros((3, 1)))
