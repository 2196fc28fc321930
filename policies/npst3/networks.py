"""TD3 execution networks: actor and critic over the padded Content and Generated windows.

Each window, (B, 50, 3) in mm (divided by RT on entry), goes through its own stack of three Conv1d
(+ ReLU, no padding); the two are flattened and concatenated. The actor then has fully connected
layers with batch norm and ReLU, and a tanh output scaled to ±action_scale·RT mm per step. The
critic has the same trunk, with the action entering after the first fully connected layer, one more
hidden layer and a linear scalar output.
"""

from __future__ import annotations

import torch
from torch import nn

from policies.npst3.presets import Preset


class WindowEncoder(nn.Module):
    def __init__(self, channels: tuple[int, ...], kernel: int, length: int) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        previous = 3
        for width in channels:
            layers += [nn.Conv1d(previous, width, kernel), nn.ReLU()]
            previous = width
            length -= kernel - 1
        self.net = nn.Sequential(*layers, nn.Flatten())
        self.out_features = previous * length

    def forward(self, window: torch.Tensor) -> torch.Tensor:
        return self.net(window.transpose(1, 2))


def _dense(inputs: int, outputs: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(inputs, outputs), nn.BatchNorm1d(outputs), nn.ReLU())


def _small_uniform_(layer: nn.Linear, bound: float) -> nn.Linear:
    nn.init.uniform_(layer.weight, -bound, bound)
    nn.init.uniform_(layer.bias, -bound, bound)
    return layer


class Actor(nn.Module):
    def __init__(self, preset: Preset) -> None:
        super().__init__()
        self.rt = preset.robot_threshold_mm
        self.max_action_mm = preset.action_scale * preset.robot_threshold_mm
        self.alignment = preset.input_alignment
        self.action_mode = preset.action_mode
        self.window_steps = preset.window_steps
        self.content_encoder = WindowEncoder(preset.conv_channels, preset.conv_kernel, preset.window_steps)
        self.generated_encoder = WindowEncoder(preset.conv_channels, preset.conv_kernel, preset.window_steps)
        widths = (2 * self.content_encoder.out_features, *preset.actor_hidden)
        self.hidden = nn.Sequential(*[_dense(a, b) for a, b in zip(widths[:-1], widths[1:])])
        self.output = _small_uniform_(nn.Linear(widths[-1], 3), preset.output_init)
        self.info: dict = {}  # style name, preset, loss network: filled in by the loader, not saved as weights

    def forward(self, content: torch.Tensor, generated: torch.Tensor) -> torch.Tensor:
        """(B, 50, 3) mm windows -> (B, 3) velocity in mm per step."""
        trunk = torch.cat([self.content_encoder(content / self.rt), self.generated_encoder(generated / self.rt)], dim=1)
        return torch.tanh(self.output(self.hidden(trunk))) * self.max_action_mm


class Critic(nn.Module):
    def __init__(self, preset: Preset) -> None:
        super().__init__()
        self.rt = preset.robot_threshold_mm
        self.max_action_mm = preset.action_scale * preset.robot_threshold_mm
        self.content_encoder = WindowEncoder(preset.conv_channels, preset.conv_kernel, preset.window_steps)
        self.generated_encoder = WindowEncoder(preset.conv_channels, preset.conv_kernel, preset.window_steps)
        first, *rest = preset.actor_hidden
        self.first = _dense(2 * self.content_encoder.out_features, first)
        widths = (first + 3, *rest)
        self.hidden = nn.Sequential(*[_dense(a, b) for a, b in zip(widths[:-1], widths[1:])])
        self.extra = nn.Sequential(nn.Linear(widths[-1], preset.critic_extra_hidden), nn.ReLU())
        self.output = _small_uniform_(nn.Linear(preset.critic_extra_hidden, 1), preset.output_init)

    def forward(self, content: torch.Tensor, generated: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """(B, 50, 3), (B, 50, 3), (B, 3) mm -> (B,) Q value."""
        trunk = torch.cat([self.content_encoder(content / self.rt), self.generated_encoder(generated / self.rt)], dim=1)
        hidden = torch.cat([self.first(trunk), action / self.max_action_mm], dim=1)
        return self.output(self.extra(self.hidden(hidden))).squeeze(1)
