import numpy as np
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.evaluation.classifier import (
    confusion_matrix,
    cross_fitted_classifier,
    format_confusion,
    window_features,
)
from policies.npst3.presets import CPU
from policies.npst3.style_data import style_set


def test_features_ignore_where_the_motion_goes():
    windows = np.cumsum(np.random.default_rng(0).normal(size=(40, 50, 3)), axis=1)
    features = window_features(windows)
    assert features.shape[0] == 40 and np.all(np.isfinite(features))
    turned_and_moved = windows[:, :, [2, 0, 1]] + np.array([100.0, -50.0, 7.0])
    np.testing.assert_allclose(window_features(turned_and_moved), features)
    faster = window_features(windows * 3.0)
    assert np.all(faster[:, 0] > features[:, 0])  # mean speed


def test_cross_fitted_classifier_separates_procedural_styles():
    data = style_set(None, CPU)
    ensemble = cross_fitted_classifier({s: d.windows for s, d in data.items()}, folds=3, seeds=(0, 1))
    assert len(ensemble.members) == 6
    assert ensemble.held_out_accuracy > 0.7
    true = np.concatenate([np.full(len(d.windows), i) for i, d in enumerate(data.values())])
    predicted = ensemble.predict(np.concatenate([d.windows for d in data.values()]))
    matrix = confusion_matrix(true, predicted, 4)
    assert matrix.sum() == len(true) and np.trace(matrix) > 0.7 * len(true)
    text = format_confusion(matrix, ensemble.styles, "title")
    assert "intended" in text and "diagonal" in text and all(s in text for s in ensemble.styles)
