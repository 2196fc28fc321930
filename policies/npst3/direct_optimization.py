"""What a preset's reward asks for, without RL: the Generated trajectory optimised directly.

One episode's return is the sum of the NPST3 reward over its steps (environment.py): after step t, G
holds n = t + 1 samples and each loss compares the first n samples of C, S and G (zero-padded), with
L_ep added at the last step. Here that return is a differentiable function of G, and G itself (all of
it but G[0]) is optimised with L-BFGS or Adam. No action limit, offset limit or network stands in the
way, so the result bounds what any policy can reach under that reward on that content and style:
:func:`reward_upper_bound` is the figure a trained policy's return is reported as a share of.

Training's ``overflow`` cost is 0 for a free G, and so are the offset limits: the bound is the reward's
own optimum, never below what a policy could reach.
"""

from __future__ import annotations

import copy
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.losses import (
    KINEMATIC_ORDERS,
    LOSS_NAMES,
    LossForm,
    content_loss,
    cut_and_pad,
    gram,
    kinematic_target,
    log_kinematics,
    position_loss,
    style_loss_to_gram,
    window_velocity_loss,
)
from policies.npst3.presets import Preset, RewardWeights

WEIGHT_OF = {"content": "content", "style": "style", "p": "position", "ep": "endpoint", "v": "velocity",
             "kinematic": "kinematic"}  # loss name -> RewardWeights field
METHODS = ("lbfgs", "adam")


def _scored_slices(steps: int, window_steps: int, sliding: bool) -> list[tuple[int, int]]:
    """(first, end) of the samples each step's losses see, G holding 2 ... ``steps`` samples; the losses
    see ``end - first`` samples, measured from the content's sample ``first``."""
    return [(n - window_steps, n) if sliding and n > window_steps else (0, n) for n in range(2, steps + 1)]


class EpisodeLosses:
    """Each loss at each step of one episode, (steps,) tensors, as a differentiable function of G.

    Content and style are fixed, so their features are computed once. ``content_mm`` is (T, 3), with
    T = window_steps for restart windows and episode_steps + 1 for sliding ones; ``style_mm`` is one
    (window_steps, 3) window. ``kinematic_reference``: the demonstration's kinematic target, as the
    environment computes it from all its windows (default: that of ``style_mm`` alone).
    """

    def __init__(self, loss_network: Autoencoder, content_mm: torch.Tensor, style_mm: torch.Tensor, preset: Preset,
                 kinematic_reference: torch.Tensor | None = None) -> None:
        self.network, self.form = loss_network, LossForm.of(preset)
        self.rt, self.window_steps = loss_network.robot_threshold_mm, preset.window_steps
        sliding = getattr(preset, "window_mode", "restart") == "sliding"
        self.slices = _scored_slices(len(content_mm), self.window_steps, sliding)
        self.origins = torch.stack([content_mm[first] for first, _ in self.slices])
        self.lengths = [end - first for first, end in self.slices]
        self.rows = torch.arange(len(self.slices))
        self.last = torch.as_tensor(self.lengths) - 1
        self.content = self.windows(content_mm)
        self.style = torch.stack([cut_and_pad(style_mm[None], n)[0] for n in self.lengths])
        with torch.no_grad():
            self.content_features = loss_network.features(self.content)
            self.style_gram = gram(loss_network.features(self.style), self.form.gram)
        reference = kinematic_target(style_mm[None]) if kinematic_reference is None else kinematic_reference
        self.kinematic_reference = reference.to(style_mm.dtype)

    def windows(self, trajectory_mm: torch.Tensor) -> torch.Tensor:
        """Each step's window of a (T, 3) trajectory, from the content's first sample in it, zero-padded."""
        out = []
        for (first, end), origin in zip(self.slices, self.origins):
            window = trajectory_mm[first:end] - origin
            out.append(torch.cat([window, window.new_zeros(self.window_steps - len(window), 3)]))
        return torch.stack(out)

    def __call__(self, generated_mm: torch.Tensor, kinematic: bool = True) -> dict[str, torch.Tensor]:
        """The losses of G; ``kinematic=False`` leaves the kinematic loss at 0 (a loop over the steps:
        skip it while optimising a reward that gives it no weight)."""
        generated, rows, last = self.windows(generated_mm), self.rows, self.last
        features = self.network.features(generated)
        p = position_loss(generated[rows, last], self.content[rows, last], self.rt)
        return {
            "content": content_loss(self.content_features, features),
            "style": style_loss_to_gram(self.style_gram, features, self.form.gram),
            "p": p,
            "ep": torch.where(rows == rows[-1], p, torch.zeros_like(p)),
            "v": window_velocity_loss(generated, self.style, last + 1, self.rt, self.form.velocity),
            "kinematic": self.kinematic(generated_mm) if kinematic else torch.zeros_like(p),
        }

    def kinematic(self, generated_mm: torch.Tensor) -> torch.Tensor:
        """:func:`~policies.npst3.losses.kinematic_loss` of every step at once. Differences do not depend on
        where a window is measured from, so each step's newest log speeds, accelerations and jerks are a
        run of those of the whole trajectory: the k-th difference ending at sample i + 1, within the step's
        window (i >= first + k - 1), among its newest ``span`` (i >= end - 1 - span), before its end."""
        logs = torch.nan_to_num(log_kinematics(generated_mm[None])[0])  # (orders, T - 1), 0 where none yet
        reference = self.kinematic_reference
        span = reference.shape[0]
        index = torch.arange(logs.shape[1])[None]
        firsts = torch.as_tensor([first for first, _ in self.slices])[:, None]
        ends = torch.as_tensor([end for _, end in self.slices])[:, None]
        loss = torch.zeros(len(self.slices), dtype=logs.dtype)
        for order in range(KINEMATIC_ORDERS):
            valid = (index >= firsts + order) & (index >= ends - 1 - span) & (index <= ends - 2)
            count = valid.sum(dim=1)
            values = torch.where(valid, logs[order][None], 0.0)
            mean = values.sum(dim=1) / count.clamp(min=1)
            variance = torch.where(valid, (logs[order][None] - mean[:, None]) ** 2, 0.0).sum(dim=1) / count.clamp(min=1)
            spread = torch.where(count > 1, variance.clamp(min=1e-12).sqrt(), torch.zeros_like(variance))
            target = reference[(count - 1).clamp(min=0), order]
            term = (mean - target[:, 0]) ** 2 + (spread - target[:, 1]) ** 2
            loss = loss + torch.where(count > 0, term, torch.zeros_like(term))
        return loss


def episode_return(losses: dict[str, torch.Tensor], weights: RewardWeights) -> torch.Tensor:
    """The return of the episode: −Σ over steps and terms of weight · loss."""
    return -sum(getattr(weights, WEIGHT_OF[name]) * losses[name].sum() for name in LOSS_NAMES)


@dataclass
class DirectOptimum:
    generated: np.ndarray  # (T, 3) mm, the optimised G
    start: np.ndarray  # (T, 3) mm, where the optimisation began
    losses_before: dict[str, float]  # each loss summed over the episode's steps, unweighted
    losses_after: dict[str, float]
    return_before: float  # under the weights optimised for
    return_after: float
    evaluations: int
    seconds: float


def _summed(losses: dict[str, torch.Tensor]) -> dict[str, float]:
    return {name: float(value.sum()) for name, value in losses.items()}


def optimize_generated(loss_network: Autoencoder, content_mm: np.ndarray, style_mm: np.ndarray, preset: Preset,
                       weights: RewardWeights | None = None, start_mm: np.ndarray | None = None,
                       method: str = "lbfgs", iterations: int = 200, learning_rate: float = 1e-3,
                       kinematic_reference: torch.Tensor | None = None) -> DirectOptimum:
    """G maximising the return of ``weights`` (default: the preset's reward) on this content and style.

    ``start_mm`` is where G begins (default: the content, what an unstyled operator would give); its
    first sample stays fixed, as the episode's G[0] is given. ``iterations``: L-BFGS iterations or Adam
    steps; ``learning_rate``: Adam's, in RT units per step.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}, got {method!r}")
    if iterations < 1:
        raise ValueError(f"iterations must be positive, got {iterations}")
    weights = weights or preset.reward
    loss_network = copy.deepcopy(loss_network).eval().requires_grad_(False)  # the caller's network stays as it was
    rt = loss_network.robot_threshold_mm
    content = torch.as_tensor(content_mm, dtype=torch.float32)
    style = torch.as_tensor(style_mm, dtype=torch.float32)
    start = torch.as_tensor(content_mm if start_mm is None else start_mm, dtype=torch.float32)
    if content.shape != start.shape or content.ndim != 2 or content.shape[1] != 3:
        raise ValueError(f"content and start must be (T, 3) alike, got {tuple(content.shape)} and {tuple(start.shape)}")
    if style.shape != (preset.window_steps, 3):
        raise ValueError(f"the style window must be ({preset.window_steps}, 3), got {tuple(style.shape)}")
    if len(content) < 2:
        raise ValueError("the content needs at least 2 samples")
    losses_of = EpisodeLosses(loss_network, content, style, preset, kinematic_reference)
    kinematic = weights.kinematic != 0
    free = (start[1:] / rt).clone().requires_grad_(True)  # in RT units, so every term's gradient is O(1)

    def generated_of(rest: torch.Tensor) -> torch.Tensor:
        return torch.cat([start[:1], rest * rt])

    evaluations = 0
    optimizer: torch.optim.Optimizer  # bound below, before the first closure() call

    def closure() -> torch.Tensor:
        nonlocal evaluations
        evaluations += 1
        optimizer.zero_grad()
        loss = -episode_return(losses_of(generated_of(free), kinematic), weights)
        loss.backward()
        return loss

    began = time.perf_counter()
    with torch.no_grad():
        before = losses_of(generated_of(free))
    if method == "lbfgs":
        optimizer = torch.optim.LBFGS([free], lr=1.0, max_iter=iterations, line_search_fn="strong_wolfe",
                                      tolerance_grad=1e-9, tolerance_change=1e-12, history_size=50)
        optimizer.step(closure)
    else:
        optimizer = torch.optim.Adam([free], lr=learning_rate)
        for _ in range(iterations):
            closure()
            optimizer.step()
    with torch.no_grad():
        generated = generated_of(free)
        after = losses_of(generated)
    return DirectOptimum(generated.numpy().astype(np.float64), start.numpy().astype(np.float64), _summed(before),
                         _summed(after), float(episode_return(before, weights)), float(episode_return(after, weights)),
                         evaluations, time.perf_counter() - began)


def reward_upper_bound(loss_network: Autoencoder, content_mm: np.ndarray, style_mm: np.ndarray, preset: Preset,
                       start_mm: np.ndarray | None = None, iterations: int = 200,
                       kinematic_reference: torch.Tensor | None = None) -> float:
    """The best return the preset's reward allows on this content and style (one episode, the overflow
    cost left out): returns are negative, so a policy's share of the bound is bound / policy return, at
    most 1. ``kinematic_reference``: as the environment's (:func:`kinematic_target` of all the windows a
    run draws from, at the preset's span), where the reward weighs the kinematic term."""
    return optimize_generated(loss_network, content_mm, style_mm, preset, start_mm=start_mm, iterations=iterations,
                              kinematic_reference=kinematic_reference).return_after


TEST_TRAJECTORIES = ("line", "sine", "square")


def load_test_trajectories(folder: str | Path, robot_threshold_mm: float = 300.0) -> dict[str, np.ndarray]:
    """The thesis' test contents (``<name>-test.txt``: rows of unit-free x y z), each relative to its first
    point, all scaled by one shared factor so that the largest coordinate of all of them is RT, as the
    style takes are. The files do not say what scale the original applied; this one is the project's."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such test-trajectory folder")
    shapes = {}
    for name in TEST_TRAJECTORIES:
        path = folder / f"{name}-test.txt"
        if not path.is_file():
            raise FileNotFoundError(f"{path}: missing (expected {', '.join(TEST_TRAJECTORIES)} in {folder})")
        try:
            points = np.loadtxt(path, dtype=np.float64, ndmin=2)
        except ValueError as error:
            raise ValueError(f"{path}: not rows of x y z ({error})") from None
        if points.shape[1] != 3 or len(points) < 2:
            raise ValueError(f"{path}: expected rows of x y z, got shape {points.shape}")
        shapes[name] = points - points[0]
    largest = max(float(np.abs(shape).max()) for shape in shapes.values())
    return {name: shape * (robot_threshold_mm / largest) for name, shape in shapes.items()}


def speed_distance(a_mm: np.ndarray, b_mm: np.ndarray) -> float:
    """Wasserstein-1 distance between the per-step speeds (mm per step) of two (…, T, 3) trajectory sets."""
    speeds = [np.sort(np.linalg.norm(np.diff(x, axis=-2), axis=-1).ravel()) for x in (a_mm, b_mm)]
    quantiles = np.linspace(0.0, 1.0, 201)
    return float(np.mean(np.abs(np.quantile(speeds[0], quantiles) - np.quantile(speeds[1], quantiles))))


def extent_mm(trajectory_mm: np.ndarray) -> float:
    """RMS distance of a trajectory's samples from its first: how large the motion is, not how it moves."""
    relative = trajectory_mm - trajectory_mm[..., :1, :]
    return float(np.sqrt(np.mean(np.sum(relative ** 2, axis=-1))))
