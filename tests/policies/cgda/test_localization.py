import numpy as np

from policies.cgda.localization import localize, next_target

GOALS = np.array([[0.0], [25.0], [50.0], [75.0], [100.0]])  # X_0 (start) .. X_4


def test_nearest_goal():
    assert localize([0.0], GOALS) == 0
    assert localize([27.0], GOALS) == 1
    assert localize([70.0], GOALS) == 3
    assert localize([100.0], GOALS) == 4


def test_never_goes_back_before_the_last_goal_reached():
    assert localize([10.0], GOALS, last=2) == 2
    assert localize([80.0], GOALS, last=2) == 3


def test_jumps_ahead_when_the_features_jump():
    assert localize([76.0], GOALS, last=1) == 3  # e.g. a collaborator painted several cells


def test_ties_go_to_the_later_goal_and_window_limits_the_search():
    assert localize([12.5], GOALS) == 1
    assert localize([0.0], np.array([[0.0], [0.0], [5.0]])) == 1
    assert localize([100.0], GOALS, last=0, window=2) == 2


def test_multi_feature_localization_is_euclidean():
    goals = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    assert localize([0.9, 0.8], goals) == 2


def test_next_target_skips_goals_already_met():
    goals = np.array([[0.0], [0.0], [1.3], [9.4], [17.1]])
    assert next_target([0.0], goals, localized=1, tolerance=3.125) == 3
    assert next_target([0.0], goals, localized=1, tolerance=0.0) == 2
    assert next_target([17.0], goals, localized=4, tolerance=1.0) == 4
