import numpy as np
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.classifier import (confusion_matrix, format_confusion, temporal_split, train_classifier,
                                       window_features)
from policies.npst3.presets import CPU
from policies.npst3.style_data import style_set


def test_features_and_split():
    windows = np.cumsum(np.random.default_rng(0).normal(size=(40, 50, 3)), axis=1)
    assert window_features(windows).shape[0] == 40
    train, held = temporal_split(windows, 0.25, gap=10)
    assert len(held) == 10 and len(train) == 20


def test_classifier_separates_procedural_styles_on_held_out_windows():
    data = style_set(None, CPU)
    splits = {s: temporal_split(d.windows) for s, d in data.items()}
    classifier = train_classifier({s: tr for s, (tr, _) in splits.items()}, seed=0)
    true = np.concatenate([np.full(len(h), i) for i, (_, h) in enumerate(splits.values())])
    predicted = classifier.predict(np.concatenate([h for _, h in splits.values()]))
    assert np.mean(true == predicted) > 0.7
    matrix = confusion_matrix(true, predicted, 4)
    assert matrix.sum() == len(true)
    text = format_confusion(matrix, classifier.styles, "title")
    assert "intended" in text and "diagonal" in text and all(s in text for s in classifier.styles)
