"""TD3 execution networks: actor and critic over the padded Content and Generated windows.

Each window, (B, 50, 3) in mm (divided by RT on entry unless ``inputs_in_mm``), goes through its own
stack of three Conv1d + ReLU (no padding; or, with ``conv_padding='same'`` as in the original code,
'same' padding and batch norm after each); the two are flattened and concatenated. The actor then has
fully connected layers with batch norm and ReLU, and a tanh output scaled to ±action_scale·RT mm per
step. The critic has the same trunk and a linear scalar output; the action enters either raw after the
first fully connected layer, with one more hidden layer after the last (``critic_action_path='concat'``),
or, as in the original code, through its own dense layer with batch norm, concatenated with the state's
first dense layer and followed by the extra layer, then actor_hidden[2:] (``'dense'``).

With ``input_features='kinematic'`` (the CPU preset) each window also carries its per-step velocity,
and the generated window its offset from the content, both in action units (``action_scale·RT``):
styles live in millimetre-scale differences that a small network cannot resolve from positions
divided by RT alone.
"""

from __future__ import annotations

import torch
from torch import nn

from policies.npst3.actions import action_size, offset_leak, scale_action
from policies.npst3.intent import intent_decay
from policies.npst3.presets import Preset, offset_limits

INPUT_FEATURES = ("positions", "kinematic")
# the Generated window's "kinematic" features are its position, velocity and offset from the content, in that order
VELOCITY_CHANNELS = slice(3, 6)


def _velocity(window: torch.Tensor) -> torch.Tensor:
    return torch.diff(window, dim=1, prepend=torch.zeros_like(window[:, :1]))


class InputFeatures(nn.Module):
    """The two (B, 50, 3) mm windows as network inputs: (content features, generated features)."""

    def __init__(self, preset: Preset) -> None:
        super().__init__()
        if preset.input_features not in INPUT_FEATURES:
            raise ValueError(f"input_features must be one of {INPUT_FEATURES}, got {preset.input_features!r}")
        self.kinematic = preset.input_features == "kinematic"
        self.rt = 1.0 if preset.inputs_in_mm else preset.robot_threshold_mm
        self.action_unit = preset.action_scale * preset.robot_threshold_mm
        self.right_aligned = preset.input_alignment == "right"
        self.content_channels = 6 if self.kinematic else 3
        self.generated_channels = 9 if self.kinematic else 3

    def forward(self, content: torch.Tensor, generated: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        if not self.kinematic:
            return content / self.rt, generated / self.rt
        # content holds one sample more than generated (the operator is a step ahead): line them up
        aligned = torch.roll(content, 1, dims=1) if self.right_aligned else content
        if self.right_aligned:
            aligned[:, 0] = 0.0
        offset = torch.where(generated.abs().sum(dim=2, keepdim=True) > 0, generated - aligned, 0.0)
        return (torch.cat([content / self.rt, _velocity(content) / self.action_unit], dim=2),
                torch.cat([generated / self.rt, _velocity(generated) / self.action_unit, offset / self.action_unit], dim=2))


class WindowEncoder(nn.Module):
    """Conv1d + ReLU per width; with ``padding='same'`` each is followed by batch norm and keeps the length."""

    def __init__(self, channels: tuple[int, ...], kernel: int, length: int, inputs: int = 3,
                 padding: str = "valid", batch_norm_eps: float = 1e-5) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        previous = inputs
        for width in channels:
            layers += [nn.Conv1d(previous, width, kernel, padding=padding), nn.ReLU()]
            if padding == "same":
                layers.append(nn.BatchNorm1d(width, eps=batch_norm_eps))
            else:
                length -= kernel - 1
            previous = width
        self.net = nn.Sequential(*layers, nn.Flatten())
        self.out_features = previous * length

    def forward(self, window: torch.Tensor) -> torch.Tensor:
        return self.net(window.transpose(1, 2))


def _dense(inputs: int, outputs: int, eps: float = 1e-5) -> nn.Sequential:
    return nn.Sequential(nn.Linear(inputs, outputs), nn.BatchNorm1d(outputs, eps=eps), nn.ReLU())


def _small_uniform_(layer: nn.Linear, bound: float) -> nn.Linear:
    nn.init.uniform_(layer.weight, -bound, bound)
    nn.init.uniform_(layer.bias, -bound, bound)
    return layer


def keras_init_(network: nn.Module, keep: nn.Module) -> None:
    """Keras' default initialisation (Glorot-uniform weights, zero biases) for every dense and convolution
    layer of ``network`` but ``keep`` (the output layer, initialised small)."""
    for module in network.modules():
        if isinstance(module, (nn.Linear, nn.Conv1d)) and module is not keep:
            nn.init.xavier_uniform_(module.weight)
            assert module.bias is not None  # every dense and convolution layer of these networks has a bias
            nn.init.zeros_(module.bias)


class _WindowNetwork(nn.Module):
    """The shared front of actor and critic: input features, one encoder per window, concatenated."""

    def __init__(self, preset: Preset) -> None:
        super().__init__()
        self.inputs = InputFeatures(preset)
        self.content_encoder = WindowEncoder(preset.conv_channels, preset.conv_kernel, preset.window_steps,
                                             self.inputs.content_channels, preset.conv_padding, preset.batch_norm_eps)
        self.generated_encoder = WindowEncoder(preset.conv_channels, preset.conv_kernel, preset.window_steps,
                                               self.inputs.generated_channels, preset.conv_padding,
                                               preset.batch_norm_eps)
        self.trunk_features = self.content_encoder.out_features + self.generated_encoder.out_features

    def trunk(self, content: torch.Tensor, generated: torch.Tensor,
              generated_seen: torch.Tensor | None = None) -> torch.Tensor:
        """The encoded windows; ``generated_seen`` (1, 50, channels) multiplies the Generated window's features."""
        content_in, generated_in = self.inputs(content, generated)
        if generated_seen is not None:
            generated_in = generated_in * generated_seen
        return torch.cat([self.content_encoder(content_in), self.generated_encoder(generated_in)], dim=1)


class Actor(_WindowNetwork):
    def __init__(self, preset: Preset) -> None:
        super().__init__(preset)
        self.max_action_mm = preset.action_scale * preset.robot_threshold_mm
        self.alignment = preset.input_alignment
        self.action_mode = preset.action_mode
        self.offset_limits_mm = offset_limits(preset)
        self.offset_leak = offset_leak(preset)
        self.kinematic_span = preset.kinematic_span
        self.window_steps = preset.window_steps
        self.intent_channels = preset.intent_channels
        self.intent_decay = intent_decay(preset)
        # which samples of the Generated window's features the actor sees (1) or is shown as zeros (0); None: all
        # of them, with nothing to multiply. Not saved with the weights: it follows from the preset
        seen = None
        if not (preset.actor_reads_generated and preset.actor_reads_generated_velocity) or preset.actor_generated_recent:
            seen = torch.zeros(1, preset.window_steps, self.inputs.generated_channels)
            if preset.actor_reads_generated:
                seen[:, -preset.actor_generated_recent:] = 1.0  # the newest samples are the last (0: all of them)
            if not preset.actor_reads_generated_velocity:
                seen[:, :, VELOCITY_CHANNELS] = 0.0
        self.generated_seen: torch.Tensor | None
        self.register_buffer("generated_seen", seen, persistent=False)
        widths = (self.trunk_features + self.intent_channels, *preset.actor_hidden)
        self.hidden = nn.Sequential(*[_dense(a, b, preset.batch_norm_eps) for a, b in zip(widths[:-1], widths[1:])])
        self.output = _small_uniform_(nn.Linear(widths[-1], action_size(preset.action_mode)), preset.output_init)
        if preset.weight_init == "keras":
            keras_init_(self, self.output)
        self.info: dict = {}  # style name, preset, loss network: filled in by the loader, not saved as weights
        # intent_source "window": a learned code per training style window (intent.py), made last so that the
        # other layers start as they would without it
        self.window_codes: nn.Parameter | None = None
        self.intent_hold_steps = round(preset.intent_hold_s * preset.rate_hz)
        self.intent_blend_steps = round(preset.intent_blend_s * preset.rate_hz)
        if preset.intent_source == "window":
            if preset.intent_windows < 1:
                raise ValueError("an actor with window codes needs intent_windows, the number of training windows")
            self.window_codes = nn.Parameter(torch.randn(preset.intent_windows, preset.intent_channels))

    def pre_tanh(self, content: torch.Tensor, generated: torch.Tensor,
                 intent: torch.Tensor | None = None) -> torch.Tensor:
        features = self.trunk(content, generated, self.generated_seen)
        if self.intent_channels:
            # a traced copy (online.py) is traced on the right shape; the check would only be a constant there
            if intent is None or (not torch.jit.is_tracing()
                                  and intent.shape != (features.shape[0], self.intent_channels)):
                raise ValueError(f"this actor reads an intent of {self.intent_channels} channels per window "
                                 f"(intent.py), got {None if intent is None else tuple(intent.shape)}")
            features = torch.cat([features, intent], dim=1)
        return self.output(self.hidden(features))

    def forward(self, content: torch.Tensor, generated: torch.Tensor,
                intent: torch.Tensor | None = None) -> torch.Tensor:
        """(B, 50, 3) mm windows (and, if the actor has one, its (B, intent_channels) intent) -> (B, 3) action
        in mm per step, and the tempo in a tempo mode (actions.py)."""
        return scale_action(self.pre_tanh(content, generated, intent), self.max_action_mm, self.action_mode)


class Critic(_WindowNetwork):
    def __init__(self, preset: Preset) -> None:
        super().__init__(preset)
        self.max_action_mm = preset.action_scale * preset.robot_threshold_mm
        self.action_unit = 1.0 if preset.inputs_in_mm else self.max_action_mm
        eps = preset.batch_norm_eps
        first, *rest = preset.actor_hidden
        self.first = _dense(self.trunk_features, first, eps)
        self.action_path = preset.critic_action_path
        if self.action_path == "dense":
            self.action_dense = _dense(3, first, eps)
            widths = (2 * first, preset.critic_extra_hidden, *rest[1:])
            self.hidden = nn.Sequential(*[_dense(a, b, eps) for a, b in zip(widths[:-1], widths[1:])])
            self.extra: nn.Module = nn.Identity()
            last = widths[-1]
        else:
            widths = (first + 3, *rest)
            self.hidden = nn.Sequential(*[_dense(a, b, eps) for a, b in zip(widths[:-1], widths[1:])])
            self.extra = nn.Sequential(nn.Linear(widths[-1], preset.critic_extra_hidden), nn.ReLU())
            last = preset.critic_extra_hidden
        self.output = _small_uniform_(nn.Linear(last, 1), preset.output_init)
        if preset.weight_init == "keras":
            keras_init_(self, self.output)

    def forward(self, content: torch.Tensor, generated: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """(B, 50, 3), (B, 50, 3), (B, 3) mm -> (B,) Q value."""
        action_in = action / self.action_unit
        if self.action_path == "dense":
            action_in = self.action_dense(action_in)
        hidden = torch.cat([self.first(self.trunk(content, generated)), action_in], dim=1)
        return self.output(self.extra(self.hidden(hidden))).squeeze(1)
