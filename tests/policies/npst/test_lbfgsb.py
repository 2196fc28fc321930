"""Our L-BFGS-B (torch, projected), and what the unsquared style norm does under it."""

import torch

from policies.npst.lbfgsb import lbfgsb
from tests.npst_helpers import one_torch_thread  # noqa: F401 - autouse fixture


def test_bounded_quadratic_reaches_the_projected_minimum():
    target = torch.tensor([3.0, -2.0, 0.5, 10.0])
    scale = torch.tensor([1.0, 4.0, 0.5, 2.0])

    def objective(x):
        d = x - target
        return float((scale * d * d).sum()), 2 * scale * d

    lower, upper = torch.full((4,), -1.0), torch.full((4,), 2.0)
    result = lbfgsb(objective, torch.zeros(4), iterations=50, lower=lower, upper=upper)
    assert torch.allclose(result.x, torch.tensor([2.0, -1.0, 0.5, 2.0]), atol=1e-5)


def _norm(anchor, squared=False):
    def objective(x):
        d = x - anchor
        n = torch.linalg.vector_norm(d)
        return (float(n) ** 2, 2 * d) if squared else (float(n), d / n)
    return objective


def test_unsquared_norm_pulls_a_fixed_distance_per_iteration():
    anchor = torch.zeros(1000)
    start = torch.randn(1000, generator=torch.Generator().manual_seed(0))
    distance = float(torch.linalg.vector_norm(start))
    for iterations in (1, 3, 10):
        result = lbfgsb(_norm(anchor), start, iterations=iterations, first_step=0.5)
        assert abs(float(torch.linalg.vector_norm(result.x)) - (distance - 0.5 * iterations)) < 1e-3
    # and the direction is straight back towards the anchor
    result = lbfgsb(_norm(anchor), start, iterations=1, first_step=0.5)
    assert torch.allclose(result.x, start * (1 - 0.5 / distance), atol=1e-5)


def test_squared_norm_snaps_back_to_the_anchor_on_the_second_iteration():
    anchor = torch.ones(1000)
    start = anchor + 3 * torch.randn(1000, generator=torch.Generator().manual_seed(1))
    one = lbfgsb(_norm(anchor, squared=True), start, iterations=1)
    two = lbfgsb(_norm(anchor, squared=True), start, iterations=2)
    assert float(torch.linalg.vector_norm(start - anchor)) - float(torch.linalg.vector_norm(one.x - anchor)) \
        == __import__("pytest").approx(1.0, abs=1e-4)
    assert float(torch.linalg.vector_norm(two.x - anchor)) < 1e-4
