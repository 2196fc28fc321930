"""TD3 (Fujimoto et al. 2018) for NPST3, top to bottom: twin critics, delayed actor, target smoothing.

Batch norm needs care. With ``batch_norm_mode='batch'`` the online networks train in train mode on
minibatches and act in eval mode (one sample at a time). With ``'inference'`` (the original code, whose
Keras models were called without ``training=True``) every network stays in eval mode throughout, so
batch norm is the affine map of its initial running statistics. The target networks always stay in
eval mode, and their batch-norm running statistics are copied from the online networks at every soft
update (they are buffers, not parameters, so Polyak averaging alone would never move them).

The actor maximises the first critic (``actor_critics='q1'``, Fujimoto et al.) or the mean of both
(``'mean'``); the targets follow the actor's delayed updates or every critic update
(``target_update_every_step``).
"""

from __future__ import annotations

import copy
from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import torch
import torch.nn.functional as F

from policies.npst3.networks import Actor, Critic
from policies.npst3.presets import Preset


def default_device() -> torch.device:
    return torch.device("cuda" if torch.cuda.is_available() else "cpu")


@torch.no_grad()
def soft_update(target: torch.nn.Module, source: torch.nn.Module, tau: float) -> None:
    """Polyak-average the parameters; copy the buffers (batch-norm running statistics)."""
    for t, s in zip(target.parameters(), source.parameters()):
        t.mul_(1.0 - tau).add_(s, alpha=tau)
    for target_buffer, source_buffer in zip(target.buffers(), source.buffers()):
        target_buffer.copy_(source_buffer)


@contextmanager
def gradients_off(*networks: torch.nn.Module) -> Iterator[None]:
    """No weight gradients for ``networks`` inside the block. The actor's loss goes through both critics,
    whose weight gradients it has no use for (the critic step clears them): without them autograd
    also skips the critics' state branches, which hold most of their convolutions (half the actor
    step's time with the thesis' networks). The actor's gradient is the same."""
    parameters = [p for network in networks for p in network.parameters() if p.requires_grad]
    for parameter in parameters:
        parameter.requires_grad_(False)
    try:
        yield
    finally:
        for parameter in parameters:
            parameter.requires_grad_(True)


def frozen_copy(network: torch.nn.Module) -> torch.nn.Module:
    target = copy.deepcopy(network).eval()
    for p in target.parameters():
        p.requires_grad_(False)
    return target


class TD3:
    def __init__(self, preset: Preset, device: torch.device | str | None = None) -> None:
        self.preset = preset
        self.device = torch.device(device) if device is not None else default_device()
        self.max_action = preset.action_scale * preset.robot_threshold_mm
        self.actor = Actor(preset).to(self.device)
        self.qf1 = Critic(preset).to(self.device)
        self.qf2 = Critic(preset).to(self.device)
        self.actor_target = frozen_copy(self.actor)
        self.qf1_target = frozen_copy(self.qf1)
        self.qf2_target = frozen_copy(self.qf2)
        self.actor_optimizer = torch.optim.Adam(self.actor.parameters(), lr=preset.actor_lr, eps=preset.adam_eps,
                                                foreach=True)
        self.q_optimizer = torch.optim.Adam([*self.qf1.parameters(), *self.qf2.parameters()], lr=preset.critic_lr,
                                            eps=preset.adam_eps, foreach=True)
        self.updates = 0

    @torch.no_grad()
    def act(self, content: np.ndarray, generated: np.ndarray, noise_rng: np.random.Generator | None = None,
            noise_std_mm: float | None = None) -> np.ndarray:
        """The policy's action (mm per step) for one observation, plus exploration noise if a rng is given:
        normal with ``noise_std_mm`` (default action_noise·RT), clipped to ±action_noise_clip·RT."""
        self.actor.eval()
        as_tensor = lambda x: torch.as_tensor(x, dtype=torch.float32, device=self.device)[None]  # noqa: E731
        action = self.actor(as_tensor(content), as_tensor(generated))[0].cpu().numpy().astype(np.float64)
        if noise_rng is not None:
            rt = self.preset.robot_threshold_mm
            std = self.preset.action_noise * rt if noise_std_mm is None else noise_std_mm
            clip = self.preset.action_noise_clip * rt
            action += np.clip(noise_rng.normal(scale=std, size=3), -clip, clip)
        return np.clip(action, -self.max_action, self.max_action)

    def _training_mode(self, *networks: torch.nn.Module) -> None:
        for network in networks:
            network.train(self.preset.batch_norm_mode == "batch")

    def _soft_update_targets(self) -> None:
        soft_update(self.actor_target, self.actor, self.preset.tau)
        soft_update(self.qf1_target, self.qf1, self.preset.tau)
        soft_update(self.qf2_target, self.qf2, self.preset.tau)

    def update(self, batch: dict[str, torch.Tensor]) -> dict[str, float]:
        p = self.preset
        # --- critics: regress on the clipped double-Q target with target policy smoothing
        with torch.no_grad():
            noise = (torch.randn_like(batch["action"]) * p.policy_noise * p.robot_threshold_mm).clamp(
                -p.noise_clip * p.robot_threshold_mm, p.noise_clip * p.robot_threshold_mm)
            next_action = (self.actor_target(batch["next_content"], batch["next_generated"]) + noise).clamp(
                -self.max_action, self.max_action)
            next_q = torch.min(self.qf1_target(batch["next_content"], batch["next_generated"], next_action),
                               self.qf2_target(batch["next_content"], batch["next_generated"], next_action))
            target_q = batch["reward"] + (1.0 - batch["done"]) * p.gamma * next_q
        self._training_mode(self.qf1, self.qf2)
        q1 = self.qf1(batch["content"], batch["generated"], batch["action"])
        q2 = self.qf2(batch["content"], batch["generated"], batch["action"])
        q_loss = F.mse_loss(q1, target_q) + F.mse_loss(q2, target_q)
        self.q_optimizer.zero_grad()
        q_loss.backward()
        self.q_optimizer.step()
        stats = {"qf_loss": q_loss.item(), "q1": q1.mean().item()}

        # --- actor (and targets, unless they move every step): every policy_delay critic updates
        self.updates += 1
        if self.updates % p.policy_delay == 0:
            self._training_mode(self.actor)
            self.qf1.eval()  # score the actor's actions with the critics' running statistics
            self.qf2.eval()
            with gradients_off(self.qf1, self.qf2):
                pre_tanh = self.actor.pre_tanh(batch["content"], batch["generated"])
                action = torch.tanh(pre_tanh) * self.max_action
                q = self.qf1(batch["content"], batch["generated"], action)
                if p.actor_critics == "mean":
                    q = 0.5 * (q + self.qf2(batch["content"], batch["generated"], action))
                actor_loss = -q.mean()
                if p.actor_saturation_penalty > 0:
                    actor_loss = actor_loss + p.actor_saturation_penalty * (pre_tanh ** 2).mean()
                self.actor_optimizer.zero_grad()
                actor_loss.backward()
            self.actor_optimizer.step()
            self.actor.eval()
            stats["actor_loss"] = actor_loss.item()
            if not p.target_update_every_step:
                self._soft_update_targets()
        if p.target_update_every_step:
            self._soft_update_targets()
        return stats

    def state_dict(self) -> dict:
        return {name: getattr(self, name).state_dict() for name in (
            "actor", "qf1", "qf2", "actor_target", "qf1_target", "qf2_target", "actor_optimizer", "q_optimizer")
        } | {"updates": self.updates}

    def load_state_dict(self, state: dict) -> None:
        for name, value in state.items():
            if name == "updates":
                self.updates = int(value)
            else:
                getattr(self, name).load_state_dict(value)
