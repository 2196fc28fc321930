import numpy as np
import pytest
import torch

from policies.npst3.evaluation.controls import CONTROL_NAMES, make_control, offset_box_mm
from policies.npst3.networks import Actor
from policies.npst3.presets import CPU


def _offsets(name: str, box_mm: float, steps: int = 200) -> np.ndarray:
    control = make_control(name, box_mm, seed=3)
    operator = np.cumsum(np.full((steps, 3), 0.004), axis=0)
    control.reset(operator[0], operator[0])
    return np.array([control.step(op, op) - op for op in operator[1:]]) * 1000.0


def test_controls_stay_in_the_box_and_differ_in_how_they_move():
    assert np.abs(_offsets("operator", 17.0)).max() == 0.0
    oscillator, jitter = _offsets("oscillator", 17.0), _offsets("jitter", 17.0)
    assert 17.0 * 0.5 <= np.abs(oscillator).max() <= 17.0 + 1e-9
    assert np.abs(jitter).max() <= 17.0 + 1e-9
    step = lambda x: np.linalg.norm(np.diff(x, axis=0), axis=1).mean()
    assert step(jitter) > step(oscillator) > 0.0
    np.testing.assert_allclose(_offsets("jitter", 17.0), jitter)  # seeded: the same every time
    with pytest.raises(ValueError, match="unknown control"):
        make_control("noise", 17.0)
    assert set(CONTROL_NAMES) == {"operator", "oscillator", "jitter"}


def test_the_box_comes_from_the_policy():
    torch.manual_seed(0)
    actor = Actor(CPU)
    actor.offset_limits_mm = (30.0, 30.0, 17.0)
    assert offset_box_mm(actor) == 30.0
    actor.offset_limits_mm = (float("inf"),)
    assert offset_box_mm(actor, fallback_mm=12.0) == 12.0
    assert offset_box_mm(object(), fallback_mm=9.0) == 9.0
