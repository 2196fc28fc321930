import numpy as np
import pytest

from policies.npst3.evaluation.folds import time_folds


def test_time_folds_hold_out_each_block_once_with_a_gap():
    folds = time_folds(67, 4, gap=10)
    held = np.concatenate([h for _, h in folds])
    np.testing.assert_array_equal(np.sort(held), np.arange(67))
    for train, held_out in folds:
        assert len(train) > 0
        nearest = np.min(np.abs(train[:, None] - held_out[None, :]))
        assert nearest > 10
    with pytest.raises(ValueError, match="folds"):
        time_folds(3, 4, gap=1)
    with pytest.raises(ValueError, match="at least 2"):
        time_folds(10, 1, gap=0)
