"""The one Q-network architecture that Content, Style and Generated share ("similar to Mnih et al.").

Convolutions ``preset.conv`` as (channels, kernel, stride) with ReLU, a max-pool of ``preset.pool``
after the first one, a ReLU layer of ``preset.hidden`` units and one linear Q-value per action. The
thesis preset on catch-ball: 80 x 80 x 4 frames, 32@8x8/4, max-pool 2, 64@4x4/2, 64@3x3/1, FC 512,
3 outputs; on the 16 x 16 grid, where Mnih's kernels would leave nothing after the
pooling, 32@4x4/2, 64@3x3/1, 64@3x3/1, FC 512, 4 outputs. The fast preset: 16@3x3/1, 32@3x3/2,
FC 128 over 2 frames at one pixel per cell, convolutions padded by 1.

Every input pixel has to reach the Q-values (:func:`blind_rows`): an unpadded stride-2 convolution
over 8 rows, or a floor-mode pooling over 19, silently drops the board's bottom row, where the paddle
is, and the Content policy then plays from the ball's column alone.
"""

from __future__ import annotations

import torch
from torch import nn

from policies.npst.presets import Preset

ACTIVATIONS = {"relu": nn.ReLU, "leaky_relu": nn.LeakyReLU}


class QNetwork(nn.Module):
    def __init__(self, preset: Preset, n_actions: int) -> None:
        super().__init__()
        if preset.activation not in ACTIVATIONS:
            raise ValueError(f"activation must be one of {', '.join(ACTIVATIONS)}, got {preset.activation!r}")
        unit = ACTIVATIONS[preset.activation]
        layers: list[nn.Module] = []
        channels = preset.frames
        for i, (out, kernel, stride) in enumerate(preset.conv):
            layers += [nn.Conv2d(channels, out, kernel, stride, preset.conv_padding), unit()]
            if i == 0 and preset.pool > 1:
                layers.append(nn.MaxPool2d(preset.pool, ceil_mode=True))
            channels = out
        self.features = nn.Sequential(*layers, nn.Flatten())
        shape = (1, *preset.observation_shape)
        with torch.no_grad():
            flat = self.features(torch.zeros(shape)).shape[1]
        self.head = nn.Sequential(nn.Linear(flat, preset.hidden), unit(), nn.Linear(preset.hidden, n_actions))

    def forward(self, frames: torch.Tensor) -> torch.Tensor:
        return self.head(self.features(frames))


def flat_weights(net: nn.Module) -> torch.Tensor:
    return torch.cat([p.detach().reshape(-1) for p in net.parameters()])


def weight_distance(a: nn.Module, b: nn.Module) -> float:
    """||w_a - w_b||_2 over all weights and biases (L_style between two policies)."""
    return float(torch.linalg.vector_norm(flat_weights(a) - flat_weights(b)))


def blind_rows(net: QNetwork, preset: Preset) -> list[int]:
    """Input rows that no Q-value depends on (should be none), found by the gradient at a random input."""
    shape = (1, *preset.observation_shape)
    x = torch.rand(shape, requires_grad=True, generator=torch.Generator().manual_seed(0))
    net(x).abs().sum().backward()
    assert x.grad is not None  # x requires grad and the Q-values depend on it
    reached = x.grad.abs().sum(dim=(0, 1, 3))
    return [int(i) for i in torch.nonzero(reached == 0).flatten()]
