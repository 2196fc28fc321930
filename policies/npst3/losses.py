"""NPST3 losses and reward, batched over the first dimension; trajectories are (B, 50, 3) in mm.

At a step where the generated trajectory G has ``n`` samples, C and S are cut to ``n`` samples and
zero-padded (as G is) before they go through the loss network.

Besides the thesis' five losses there is a sixth, ``kinematic`` (weight 0 in the thesis preset): how far
the speed, acceleration and jerk of G's newest sample are, in log scale, from the demonstration's
typical ones. The Gram style loss barely tells styles apart on these short windows (it varies by a
few percent across actions); the kinematic term is what a viewer, and the evaluation's classifier,
sees first: how fast, how abrupt and how shaky the motion is.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.presets import RewardWeights

LOSS_NAMES = ("content", "style", "p", "ep", "v", "kinematic")
KINEMATIC_ORDERS = 3  # speed, acceleration, jerk


def cut_and_pad(trajectories: torch.Tensor, length: int) -> torch.Tensor:
    """Keep the first ``length`` samples, zeros after."""
    out = torch.zeros_like(trajectories)
    out[:, :length] = trajectories[:, :length]
    return out


def gram(features: torch.Tensor) -> torch.Tensor:
    """F·Fᵀ over time, (B, C, L) -> (B, C, C)."""
    return features @ features.transpose(1, 2)


def content_loss(content_features: torch.Tensor, generated_features: torch.Tensor) -> torch.Tensor:
    return ((content_features - generated_features) ** 2).mean(dim=(1, 2))


def style_loss(style_features: torch.Tensor, generated_features: torch.Tensor) -> torch.Tensor:
    return ((gram(style_features) - gram(generated_features)) ** 2).mean(dim=(1, 2))


def position_loss(generated_point: torch.Tensor, content_point: torch.Tensor, rt: float) -> torch.Tensor:
    """L_p: mean squared difference, in RT units, of two (B, 3) points."""
    return (((generated_point - content_point) / rt) ** 2).mean(dim=1)


def velocity_loss(generated_step: torch.Tensor, style_step: torch.Tensor, rt: float) -> torch.Tensor:
    """L_v: squared difference of the speeds of two (B, 3) displacements, in RT units."""
    return ((generated_step.norm(dim=1) - style_step.norm(dim=1)) / rt) ** 2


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


def kinematic_target(style_windows: torch.Tensor) -> torch.Tensor:
    """The demonstration's mean log speed, acceleration and jerk, (3,), over all its samples."""
    return torch.nanmean(log_kinematics(style_windows).transpose(0, 1).reshape(KINEMATIC_ORDERS, -1), dim=1)


def kinematic_loss(generated: torch.Tensor, length: int, target: torch.Tensor) -> torch.Tensor:
    """Squared log-scale distance of G's newest speed, acceleration and jerk from ``target`` (3,) or (B, 3),
    summed over the orders that exist at ``length`` samples; (B,)."""
    newest = log_kinematics(generated, length)[:, :, -1]
    return torch.nan_to_num((newest - target) ** 2).sum(dim=1)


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


@torch.no_grad()
def step_losses(loss_network: Autoencoder, content: torch.Tensor, style: torch.Tensor,
                generated: torch.Tensor, length: int, final: bool,
                kinematic_reference: torch.Tensor | None = None) -> StepLosses:
    """The losses once G holds ``length`` >= 2 samples; ``final`` adds L_ep (the last step).

    ``kinematic_reference`` (3,): the demonstration's :func:`kinematic_target`; by default that of ``style``.
    """
    rt = loss_network.robot_threshold_mm
    batch = content.shape[0]
    stacked = torch.cat([cut_and_pad(content, length), cut_and_pad(style, length), cut_and_pad(generated, length)])
    features = loss_network.features(stacked)
    fc, fs, fg = features[:batch], features[batch:2 * batch], features[2 * batch:]
    now, before = length - 1, length - 2
    p = position_loss(generated[:, now], content[:, now], rt)
    return StepLosses(
        content=content_loss(fc, fg),
        style=style_loss(fs, fg),
        p=p,
        ep=p if final else torch.zeros_like(p),
        v=velocity_loss(generated[:, now] - generated[:, before], style[:, now] - style[:, before], rt),
        kinematic=kinematic_loss(generated, length,
                                 kinematic_target(style) if kinematic_reference is None else kinematic_reference),
    )


def reward(losses: StepLosses, weights: RewardWeights) -> torch.Tensor:
    """−(w_c·L_content + w_s·L_style + w_p·L_p + w_ep·L_ep + w_v·L_v + w_k·L_kinematic), (B,)."""
    return -(weights.content * losses.content + weights.style * losses.style + weights.position * losses.p
             + weights.endpoint * losses.ep + weights.velocity * losses.v + weights.kinematic * losses.kinematic)
