import numpy as np
import pytest

from policies.cgda.rbf import RbfInterpolator


@pytest.mark.parametrize("kernel", ["multiquadric", "gaussian", "linear", "cubic", "thin_plate"])
def test_rbf_passes_through_its_nodes(kernel):
    nodes = np.linspace(0.05, 0.95, 10)
    values = np.stack([np.sin(3 * nodes), nodes ** 2], axis=1)
    rbf = RbfInterpolator(nodes, values, kernel)
    assert np.allclose(rbf(nodes), values, atol=1e-8)


def test_multiquadric_reproduces_a_line_between_nodes():
    nodes = (np.arange(16) + 0.5) / 16
    rbf = RbfInterpolator(nodes, 100 * nodes)
    inner = np.linspace(nodes[1], nodes[-2], 50)
    assert np.allclose(rbf(inner)[:, 0], 100 * inner, atol=0.5)


def test_default_epsilon_is_the_mean_node_spacing():
    rbf = RbfInterpolator(np.array([0.0, 0.5, 1.0, 1.5]), np.zeros(4))
    assert rbf.epsilon == pytest.approx(1.5 / 4)


def test_repeated_nodes_and_unknown_kernels_are_rejected():
    with pytest.raises(ValueError):
        RbfInterpolator(np.array([0.0, 0.0]), np.zeros(2))
    with pytest.raises(ValueError):
        RbfInterpolator(np.array([0.0, 1.0]), np.zeros(2), kernel="sinc")
