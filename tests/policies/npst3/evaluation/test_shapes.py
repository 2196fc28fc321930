import itertools

import numpy as np
import pytest

from policies.npst3.evaluation.shapes import (
    FOLD_HALF_WIDTH_MM,
    at_speed,
    evaluation_shapes,
    fold_into_box,
    validation_shapes,
)


def _speeds(shape: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.diff(shape, axis=0), axis=1)


def test_shapes_start_at_the_origin_and_fit_the_box():
    for shapes in (evaluation_shapes(120), validation_shapes(120)):
        for name, shape in shapes.items():
            assert shape.shape == (120, 3), name
            np.testing.assert_allclose(shape[0], 0.0, atol=1e-9)
            assert np.abs(shape).max() <= FOLD_HALF_WIDTH_MM + 1e-9, name
    assert {"line", "sine", "square"} <= set(evaluation_shapes(60))


def test_validation_shapes_span_operator_speeds_and_are_no_turned_evaluation_shape():
    evaluation, validation = evaluation_shapes(), validation_shapes()
    mean_speeds = [float(np.mean(_speeds(s))) for s in validation.values()]
    assert min(mean_speeds) <= 2.0 and max(mean_speeds) >= 12.0
    assert max(float(_speeds(s).max()) for s in validation.values()) <= 15.0 + 1e-9
    signs = [np.diag(d) for d in itertools.product((1.0, -1.0), repeat=3)]
    for v, e in itertools.product(validation.values(), evaluation.values()):
        for order in itertools.permutations(range(3)):
            for sign in signs:
                assert not np.allclose(v, (e[:, order] @ sign)[: len(v)], atol=1.0)
    assert not set(validation) & set(evaluation)


def test_folding_keeps_the_speed_and_reflects_at_the_walls():
    t = np.arange(400, dtype=np.float64)
    folded = fold_into_box(np.outer(t, [3.0, 0.0, 0.0]), 100.0)
    assert folded[:, 0].max() == pytest.approx(100.0, abs=3) and folded[:, 0].min() == pytest.approx(-100.0, abs=3)
    assert np.median(_speeds(folded)) == pytest.approx(3.0)
    circle = at_speed(lambda u: np.stack([50 * np.cos(u), 50 * np.sin(u), 0 * u], axis=1), np.full(200, 4.0))
    np.testing.assert_allclose(_speeds(circle), 4.0, rtol=1e-3)
