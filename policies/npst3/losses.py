"""NPST3 losses and reward, batched over the first dimension; trajectories are (B, 50, 3) in mm.

At a step where the generated trajectory G has ``n`` samples, C and S are cut to ``n`` samples and
zero-padded (as G is) before they go through the loss network.

Besides the thesis' five losses there is a sixth, ``kinematic`` (weight 0 in the thesis preset): how far
the speed, acceleration and jerk of G's newest samples are, in log scale, from the demonstration's
typical ones (their mean and, over several samples, their spread). The Gram style loss barely tells
styles apart on these short windows (it varies by a few percent across actions); the kinematic term
is what a viewer, and the evaluation's classifier, sees first: how fast, how abrupt and how shaky the
motion is.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.presets import Preset, RewardWeights

LOSS_NAMES = ("content", "style", "p", "ep", "v", "kinematic")
KINEMATIC_ORDERS = 3  # speed, acceleration, jerk


def cut_and_pad(trajectories: torch.Tensor, length: int) -> torch.Tensor:
    """Keep the first ``length`` samples, zeros after."""
    out = torch.zeros_like(trajectories)
    out[:, :length] = trajectories[:, :length]
    return out


@dataclass(frozen=True)
class LossForm:
    """How the style and velocity losses are computed (preset fields ``gram_orientation``, ``velocity_loss``)."""

    gram: str = "channels"
    velocity: str = "speed"

    @classmethod
    def of(cls, preset: Preset) -> LossForm:
        return cls(preset.gram_orientation, preset.velocity_loss)


def gram(features: torch.Tensor, orientation: str = "channels") -> torch.Tensor:
    """The Gram matrix of (B, C, L) features: summed over time, (B, C, C) ("channels"), or, as the original
    code took F·Fᵀ of its (L, C) features, summed over channels, (B, L, L) ("time")."""
    if orientation == "channels":
        return features @ features.transpose(1, 2)
    if orientation == "time":
        return features.transpose(1, 2) @ features
    raise ValueError(f"gram orientation must be 'channels' or 'time', got {orientation!r}")


def content_loss(content_features: torch.Tensor, generated_features: torch.Tensor) -> torch.Tensor:
    return ((content_features - generated_features) ** 2).mean(dim=(1, 2))


def style_loss(style_features: torch.Tensor, generated_features: torch.Tensor,
               orientation: str = "channels") -> torch.Tensor:
    return style_loss_to_gram(gram(style_features, orientation), generated_features, orientation)


def style_loss_to_gram(style_gram: torch.Tensor, generated_features: torch.Tensor,
                       orientation: str = "channels") -> torch.Tensor:
    """:func:`style_loss` against a style's Gram matrix computed once."""
    return ((style_gram - gram(generated_features, orientation)) ** 2).mean(dim=(1, 2))


def position_loss(generated_point: torch.Tensor, content_point: torch.Tensor, rt: float) -> torch.Tensor:
    """L_p: mean squared difference, in RT units, of two (B, 3) points."""
    return (((generated_point - content_point) / rt) ** 2).mean(dim=1)


def velocity_loss(generated_step: torch.Tensor, style_step: torch.Tensor, rt: float, form: str = "speed") -> torch.Tensor:
    """L_v of two (B, 3) displacements, in RT units: the squared difference of their speeds ("speed"), or
    the mean over the axes of the squared differences of their absolute components ("axis")."""
    if form == "speed":
        return ((generated_step.norm(dim=1) - style_step.norm(dim=1)) / rt) ** 2
    if form == "axis":
        return ((generated_step.abs() - style_step.abs()) / rt).pow(2).mean(dim=1)
    raise ValueError(f"velocity loss must be 'speed' or 'axis', got {form!r}")


def speed_quantile_loss(generated: torch.Tensor, style: torch.Tensor, lengths: torch.Tensor | int,
                        rt: float) -> torch.Tensor:
    """L_v "quantiles": the mean squared difference, in RT units, of the sorted speeds of G's and S's first
    ``lengths`` samples, (B, T, 3) windows -> (B,).

    The per-step forms compare G's newest step with S's step at the same index. The policy never sees S, and S
    is a random demonstration window, so their optimum is the demonstration's mean speed at every step: a steady
    oscillation. Sorted, the speeds are compared as distributions (a Wasserstein-2 distance): the window must hold
    the demonstration's slow and fast steps, in whatever order."""
    count = generated.shape[1] - 1
    lengths = torch.as_tensor(lengths, device=generated.device).reshape(-1, 1)
    valid = torch.arange(count, device=generated.device)[None] < lengths - 1  # (B or 1, T - 1)
    valid = valid.expand(generated.shape[0], count)
    beyond = torch.finfo(generated.dtype).max / 4  # sorts after every real speed; masked out below
    sorted_speeds = [torch.where(valid, torch.diff(x, dim=1).norm(dim=2), beyond).sort(dim=1).values
                     for x in (generated, style)]
    squared = torch.where(valid, ((sorted_speeds[0] - sorted_speeds[1]) / rt) ** 2, 0.0)
    return squared.sum(dim=1) / valid.sum(dim=1).clamp(min=1)


def window_velocity_loss(generated: torch.Tensor, style: torch.Tensor, lengths: torch.Tensor | int, rt: float,
                         form: str = "speed") -> torch.Tensor:
    """L_v of (B, T, 3) windows holding ``lengths`` samples (one count, or one per window): the per-step forms
    ("speed", "axis") of their newest steps, or the quantile form over all their steps; (B,)."""
    if form == "quantiles":
        return speed_quantile_loss(generated, style, lengths, rt)
    rows = torch.arange(generated.shape[0], device=generated.device)
    now = (torch.as_tensor(lengths, device=generated.device).reshape(-1) - 1).expand(generated.shape[0])
    return velocity_loss(generated[rows, now] - generated[rows, now - 1], style[rows, now] - style[rows, now - 1],
                         rt, form)


def log_kinematics(trajectories: torch.Tensor, length: int | None = None) -> torch.Tensor:
    """log(1 + |Δᵏx|) for k = 1..3 of each sample of (B, T, 3) mm trajectories, cut to ``length``: (B, 3, T-1),
    with NaN where the k-th difference does not exist yet."""
    x = trajectories if length is None else trajectories[:, :length]
    out = torch.full((x.shape[0], KINEMATIC_ORDERS, max(x.shape[1] - 1, 0)), float("nan"), dtype=x.dtype,
                     device=x.device)
    difference = x
    for order in range(KINEMATIC_ORDERS):
        difference = difference[:, 1:] - difference[:, :-1]
        if difference.shape[1] == 0:
            break
        out[:, order, order:] = torch.log1p(difference.norm(dim=2))
    return out


def _statistics(runs: torch.Tensor) -> torch.Tensor:
    """Mean and spread of each row of (R, span) values: (R, 2)."""
    return torch.stack([runs.mean(dim=1), runs.std(dim=1, unbiased=False)], dim=1)


def _span_statistics(values: torch.Tensor, span: int) -> torch.Tensor:
    """:func:`_statistics` of every run of ``span`` consecutive non-NaN values of (N, T): (R, 2)."""
    runs = values.unfold(1, span, 1).reshape(-1, span)
    return _statistics(runs[~torch.isnan(runs).any(dim=1)])


def kinematic_target(style_windows: torch.Tensor, span: int = 1) -> torch.Tensor:
    """The demonstration's typical log speed, acceleration and jerk over the newest 1 ... ``span`` samples:
    (span, 3, 2), where [j - 1, k] = (mean, spread) of log(1 + |Δᵏx|) over j consecutive samples, averaged
    over the demonstration. With ``span`` 1 the spread is 0 and the mean is that of all samples."""
    logs = log_kinematics(style_windows)
    target = torch.zeros(span, KINEMATIC_ORDERS, 2, dtype=logs.dtype)
    for order in range(KINEMATIC_ORDERS):
        for length in range(1, span + 1):
            target[length - 1, order] = _span_statistics(logs[:, order], length).mean(dim=0)
    return target


def episode_kinematic_reference(kinematic_reference: str, pooled: torch.Tensor, style_window: torch.Tensor,
                                span: int) -> torch.Tensor:
    """The kinematic target of one episode: ``pooled`` (:func:`kinematic_target` of every training window),
    or with ``kinematic_reference`` "window" that of the episode's own (window_steps, 3) style window."""
    return pooled if kinematic_reference == "pooled" else kinematic_target(style_window[None], span)


def kinematic_loss(generated: torch.Tensor, length: int, target: torch.Tensor) -> torch.Tensor:
    """Squared log-scale distance of the mean and spread of G's speed, acceleration and jerk over its newest
    samples (up to ``target``'s span, (span, 3, 2) from :func:`kinematic_target`) from the demonstration's,
    summed over the orders that exist at ``length`` samples; (B,).

    A span of one sample asks every step for the demonstration's average speed; a longer span also asks
    for its variation (a happy hand speeds up and slows down; a calm one does not)."""
    logs = log_kinematics(generated, length)
    span = target.shape[0]
    loss = torch.zeros(generated.shape[0], dtype=generated.dtype, device=generated.device)
    for order in range(KINEMATIC_ORDERS):
        newest = logs[:, order, -span:]
        newest = newest[:, ~torch.isnan(newest[0])]
        if newest.shape[1] == 0:
            continue
        loss += ((_statistics(newest) - target[newest.shape[1] - 1, order].to(generated.device)) ** 2).sum(dim=1)
    return loss


@dataclass
class StepLosses:
    content: torch.Tensor  # (B,)
    style: torch.Tensor
    p: torch.Tensor
    ep: torch.Tensor
    v: torch.Tensor
    kinematic: torch.Tensor

    def as_floats(self, index: int = 0) -> dict[str, float]:
        return {name: float(getattr(self, name)[index]) for name in LOSS_NAMES}


def differentiable_step_losses(loss_network: Autoencoder, content: torch.Tensor, style: torch.Tensor,
                               generated: torch.Tensor, length: int, final: bool,
                               kinematic_reference: torch.Tensor | None = None,
                               form: LossForm | None = None) -> StepLosses:
    """:func:`step_losses` with gradients (for optimising G directly)."""
    form = form or LossForm()
    rt = loss_network.robot_threshold_mm
    batch = content.shape[0]
    stacked = torch.cat([cut_and_pad(content, length), cut_and_pad(style, length), cut_and_pad(generated, length)])
    features = loss_network.features(stacked)
    fc, fs, fg = features[:batch], features[batch:2 * batch], features[2 * batch:]
    now = length - 1
    p = position_loss(generated[:, now], content[:, now], rt)
    return StepLosses(
        content=content_loss(fc, fg),
        style=style_loss(fs, fg, form.gram),
        p=p,
        ep=p if final else torch.zeros_like(p),
        v=window_velocity_loss(generated, style, length, rt, form.velocity),
        kinematic=kinematic_loss(generated, length,
                                 kinematic_target(style) if kinematic_reference is None else kinematic_reference),
    )


@torch.no_grad()
def step_losses(loss_network: Autoencoder, content: torch.Tensor, style: torch.Tensor,
                generated: torch.Tensor, length: int, final: bool,
                kinematic_reference: torch.Tensor | None = None, form: LossForm | None = None) -> StepLosses:
    """The losses once G holds ``length`` >= 2 samples; ``final`` adds L_ep (the last step).

    ``kinematic_reference``: the demonstration's :func:`kinematic_target`; by default that of ``style``.
    ``form``: the Gram orientation and L_v form (:meth:`LossForm.of` a preset); by default the cpu preset's.
    """
    return differentiable_step_losses(loss_network, content, style, generated, length, final,
                                      kinematic_reference, form)


def reward(losses: StepLosses, weights: RewardWeights) -> torch.Tensor:
    """−(w_c·L_content + w_s·L_style + w_p·L_p + w_ep·L_ep + w_v·L_v + w_k·L_kinematic), (B,)."""
    return -(weights.content * losses.content + weights.style * losses.style + weights.position * losses.p
             + weights.endpoint * losses.ep + weights.velocity * losses.v + weights.kinematic * losses.kinematic)
