import numpy as np
import pytest

from policies.npst3.evaluation.forced_choice import (
    assignment_shares,
    band_powers,
    build_spectrum_judge,
    forced_choice_confusion,
)
from policies.npst3.evaluation.parameters import ForcedChoiceParameters

PARAMETERS = ForcedChoiceParameters()


def test_each_style_is_given_once_by_the_cheapest_assignment():
    # output 0 is nearest to style 1 and to style 0, output 1 only to style 0: one assignment is cheapest
    costs = np.array([[1.0, 0.9, 5.0], [0.1, 5.0, 5.0], [5.0, 5.0, 0.2]])
    np.testing.assert_array_equal(assignment_shares(costs, 1e-9), [[0, 1, 0], [1, 0, 0], [0, 0, 1]])


def test_outputs_that_cannot_be_told_apart_score_chance():
    identical = np.tile(np.array([0.3, 0.1, 0.7, 0.2]), (4, 1))
    np.testing.assert_allclose(assignment_shares(identical, 1e-9), np.full((4, 4), 0.25))
    confusion = forced_choice_confusion(np.stack([identical, np.eye(4)[::-1] + 1.0]), 1e-9)
    np.testing.assert_allclose(confusion.sum(axis=1), 2.0)
    with pytest.raises(ValueError, match="square"):
        assignment_shares(np.zeros((2, 3)), 1e-9)
    with pytest.raises(ValueError, match="finite"):
        assignment_shares(np.array([[np.nan, 0.0], [0.0, 0.0]]), 1e-9)


def test_band_powers_place_a_shake_in_its_band():
    t = np.arange(50) / 10.0
    slow = np.stack([30 * np.sin(2 * np.pi * 0.3 * t), 0 * t, 0 * t], axis=1)
    shake = np.stack([3 * np.sin(2 * np.pi * 4.0 * t), 0 * t, 0 * t], axis=1)
    powers = band_powers(np.stack([slow, shake]), PARAMETERS, rate_hz=10.0)
    assert powers[0].argmax() == 0 and powers[1].argmax() == len(PARAMETERS.bands_hz) - 1
    turned = np.stack([slow[:, [2, 0, 1]], shake[:, [1, 2, 0]]])
    np.testing.assert_allclose(band_powers(turned, PARAMETERS, 10.0), powers)
    judge = build_spectrum_judge({"calm": slow[None], "angry": shake[None]}, PARAMETERS, 10.0)
    assert list(judge.costs(np.stack([slow, shake])).argmin(1)) == [0, 1]
