"""Deep Maximum-Entropy IRL (Wulfmeier, Ondruska and Posner, 2015) on a :class:`LatentMDP`.

The reward is a small network over the features, r(s) = f_theta(phi(s)). Each iteration:

1. soft value iteration under r with discount ``irl_gamma``: Q(s, a) = r(s) + gamma V(s'(s, a)),
   V(s) = log sum_a exp Q(s, a), giving the MaxEnt policy pi(a | s) = exp(Q(s, a) - V(s));
2. the expected state visitation frequencies E[mu] of pi over the demonstrations' horizon, from the
   demonstrations' start states;
3. the MaxEnt gradient with respect to r is mu_D - E[mu] (the demonstrations' visitation counts
   minus the expected ones); it is back-propagated into theta and one Adam step at ``irl_lr`` taken.

The last layer starts at zero, so the first iteration compares the demonstrations with the uniform
policy and every step moves the reward the right way (with a random last layer, the thesis' two to
five iterations at lr 0.01 can leave the reward's sign as the initialisation drew it).

:func:`reward_table` returns r over all latent states, min-max normalised to [0, 1] (ours: the DQN's
Q-value scale is then the same for every policy, whatever the few IRL iterations reached).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch import nn

from policies.npst.demonstrators import Demonstration
from policies.npst.latent import LatentMDP
from policies.npst.presets import Preset


class RewardNetwork(nn.Module):
    def __init__(self, features: int, hidden: tuple[int, ...]) -> None:
        super().__init__()
        layers: list[nn.Module] = []
        width = features
        for size in hidden:
            layers += [nn.Linear(width, size), nn.ReLU()]
            width = size
        last = nn.Linear(width, 1)
        nn.init.zeros_(last.weight)
        nn.init.zeros_(last.bias)
        self.body = nn.Sequential(*layers, last)

    def forward(self, phi: torch.Tensor) -> torch.Tensor:
        return self.body(phi).squeeze(-1)


def soft_policy(mdp: LatentMDP, reward: np.ndarray, gamma: float, sweeps: int) -> np.ndarray:
    """pi(a | s) of the MaxEnt (soft) value iteration, (n, actions)."""
    value = np.zeros(mdp.n_states)
    for _ in range(sweeps):
        q = reward[:, None] + gamma * value[mdp.next_state]
        top = q.max(axis=1, keepdims=True)
        value = (top + np.log(np.exp(q - top).sum(axis=1, keepdims=True)))[:, 0]
    q = reward[:, None] + gamma * value[mdp.next_state]
    q -= q.max(axis=1, keepdims=True)
    policy = np.exp(q)
    return policy / policy.sum(axis=1, keepdims=True)


def expected_visits(mdp: LatentMDP, policy: np.ndarray, starts: np.ndarray, horizon: int) -> np.ndarray:
    """Expected visitation counts over ``horizon`` states (the start included), per demonstration."""
    density: np.ndarray = np.bincount(starts, minlength=mdp.n_states).astype(float) / len(starts)
    total = density.copy()
    targets = mdp.next_state.ravel()
    for _ in range(horizon - 1):
        density = np.bincount(targets, weights=(density[:, None] * policy).ravel(), minlength=mdp.n_states)
        total += density
    return total


def demonstration_visits(mdp: LatentMDP, demos: list[Demonstration]) -> np.ndarray:
    """Visitation counts per demonstration; shorter ones padded with their last (terminal, self-looping) state."""
    horizon = max(len(d.states) for d in demos)
    counts = np.zeros(mdp.n_states)
    for demo in demos:
        states = list(demo.states) + [demo.states[-1]] * (horizon - len(demo.states))
        np.add.at(counts, np.asarray(states), 1.0)
    return counts / len(demos)


@dataclass
class IrlResult:
    reward: np.ndarray  # raw r(s) over the latent states
    normalised: np.ndarray  # min-max to [0, 1]
    history: list[float]  # |mu_D - E[mu]|_1 per iteration, before its step
    by_feature: dict[tuple[float, ...], float]  # normalised reward of each distinct feature vector


def maxent_irl(mdp: LatentMDP, demos: list[Demonstration], preset: Preset, iterations: int,
               seed: int = 0) -> IrlResult:
    torch.manual_seed(seed)
    net = RewardNetwork(mdp.features.shape[1], preset.irl_hidden)
    optimiser = torch.optim.Adam(net.parameters(), lr=preset.irl_lr)
    phi = torch.from_numpy(mdp.features)
    mu_demo = demonstration_visits(mdp, demos)
    starts = np.array([d.states[0] for d in demos])
    horizon = max(len(d.states) for d in demos)
    history = []
    for _ in range(iterations):
        reward = net(phi)
        policy = soft_policy(mdp, reward.detach().numpy().astype(float), preset.irl_gamma, preset.irl_value_iterations)
        gradient = mu_demo - expected_visits(mdp, policy, starts, horizon)
        history.append(float(np.abs(gradient).sum()))
        optimiser.zero_grad()
        # d(-log likelihood)/dr = -(mu_D - E[mu]); chain rule into theta
        (-(torch.from_numpy(gradient).float() * reward).sum()).backward()
        optimiser.step()
    with torch.no_grad():
        reward = net(phi).numpy().astype(float)
    span = reward.max() - reward.min()
    normalised = (reward - reward.min()) / span if span > 1e-12 else np.zeros_like(reward)
    by_feature: dict[tuple[float, ...], float] = {}
    for row, value in zip(map(tuple, mdp.features.tolist()), normalised):
        by_feature.setdefault(row, float(value))
    return IrlResult(reward, normalised, history, by_feature)
