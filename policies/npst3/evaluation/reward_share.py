"""Each policy's return under its own preset's reward, as a share of what the reward allows at best.

The bound is :func:`policies.npst3.direct_optimization.reward_upper_bound` (the Generated trajectory
optimised directly, no policy in the way). A share near 1 says the training found what the reward
asks for, and any shortfall in style is the reward's; a low share says the training fell short. Where
that module or function is not there, the share is skipped with the reason.

Each episode is one training episode's length of an evaluation shape (its first samples) with one
take window as the style (the middle one), the policy online with ideal tracking as in training,
and the kinematic term's reference taken from all the take's windows, as the environment takes it.
"""

from __future__ import annotations

import importlib
import inspect
from dataclasses import dataclass

import numpy as np
import torch

from policies.npst3.evaluation.rollout import roll_out
from policies.npst3.losses import kinematic_target
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.presets import Preset
from policies.npst3.style_data import StyleData

CONTENTS = ("line", "sine", "square")  # the thesis' three test shapes, among the evaluation shapes


@dataclass
class RewardShare:
    style: str
    policy_return: float  # mean over the contents
    bound_return: float
    share: float  # mean over the contents of bound / policy (returns are negative: 1 = the policy reaches the bound)
    contents: tuple[str, ...] = CONTENTS


BOUND_MODULE = "policies.npst3.direct_optimization"


def _bound_functions(module_name: str):
    """(reward_upper_bound, EpisodeLosses, episode_return), or a reason they are not available."""
    try:
        module = importlib.import_module(module_name)
    except ImportError as error:
        return f"{module_name} cannot be imported ({error})"
    missing = [n for n in ("reward_upper_bound", "EpisodeLosses", "episode_return") if not hasattr(module, n)]
    if missing:
        return f"{module_name} has no {', '.join(missing)}"
    return module.reward_upper_bound, module.EpisodeLosses, module.episode_return


def episode_samples(preset: Preset) -> int:
    """Samples of one training episode's content: a window, or a sliding episode's steps plus one."""
    if getattr(preset, "window_mode", "restart") == "sliding":
        return int(preset.episode_steps) + 1
    return int(preset.window_steps)


def reward_shares(policies: dict[str, Actor], style_data: dict[str, StyleData], shapes: dict[str, np.ndarray],
                  contents: tuple[str, ...] = CONTENTS, iterations: int = 200,
                  module_name: str = BOUND_MODULE) -> dict[str, RewardShare] | str:
    """Per style, the mean over ``contents`` (names of ``shapes``) of the bound's return over the policy's;
    ``iterations``: of the direct optimisation. A string: why the shares were skipped."""
    missing = [name for name in contents if name not in shapes]
    if missing:
        raise ValueError(f"no shape(s) {', '.join(missing)} for the reward share")
    functions = _bound_functions(module_name)
    if isinstance(functions, str):
        return functions
    upper_bound, episode_losses, episode_return = functions
    # the environment's kinematic reference (all the take's windows), where the bound can take it
    takes_reference = "kinematic_reference" in inspect.signature(upper_bound).parameters
    as_tensor = lambda x: torch.as_tensor(x, dtype=torch.float32)  # noqa: E731
    out = {}
    for style, policy in policies.items():
        preset, network = policy.info["preset"], policy.info["loss_network"]
        windows = style_data[style].windows
        style_window = windows[len(windows) // 2]
        reference = kinematic_target(as_tensor(windows), getattr(preset, "kinematic_span", 1)) if takes_reference else None
        policy_returns, bounds = [], []
        for name in contents:
            content = shapes[name][:episode_samples(preset)] - shapes[name][0]
            generated = roll_out(OnlineStyleTransfer(policy), content, "ideal").targets_mm
            with torch.no_grad():
                losses = episode_losses(network, as_tensor(content), as_tensor(style_window), preset,
                                        reference)(as_tensor(generated))
                policy_returns.append(float(episode_return(losses, preset.reward)))
            bound_options = {"kinematic_reference": reference} if takes_reference else {}
            bounds.append(float(upper_bound(network, content, style_window, preset, iterations=iterations,
                                            **bound_options)))
        shares = [b / p if p < 0 else float("nan") for b, p in zip(bounds, policy_returns)]
        out[style] = RewardShare(style, float(np.mean(policy_returns)), float(np.mean(bounds)), float(np.mean(shares)),
                                 tuple(contents))
    return out


def format_reward_shares(shares: dict[str, RewardShare] | str) -> str:
    contents = CONTENTS if isinstance(shares, str) or not shares else next(iter(shares.values())).contents
    title = (f"Reward share: each policy's return under its preset's reward against the direct optimum "
             f"({', '.join(contents)}, one training episode each)")
    if isinstance(shares, str):
        return f"{title}: skipped, {shares}"
    lines = [title, f"{'style':8}{'policy return':>15}{'bound':>12}{'bound / policy':>16}"]
    for style, s in shares.items():
        lines.append(f"{style:8}{s.policy_return:15.2f}{s.bound_return:12.2f}{s.share:16.2f}")
    return "\n".join(lines)
