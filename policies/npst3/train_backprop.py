"""Train one style policy by backpropagation through the rollout (``npst train --preset backprop``), top to bottom.

Every NPST3 loss is a differentiable function of the Generated trajectory G (direct_optimization.EpisodeLosses),
G of the actions (actions.next_generated_point: the squash is a tanh), and the actions of the actor's weights.
So the return of an episode can be differentiated exactly with respect to the weights, through every step of
the rollout, and the actor trained by gradient ascent on it. TD3 (train.py) learns a critic to estimate that
gradient from sampled transitions; here it is computed, so there is no critic, no replay buffer and no
exploration noise: the content walks, the style windows and the start offsets vary from episode to episode.

The episodes, the reward and the actor are the environment's (environment.py): a test checks that this
rollout's return is StyleEpisode's for the same actor and episode. Every hyperparameter is a preset field
(``backprop_*``, ``intent_*``, ``distribution_*``; presets.py). Per iteration: draw a batch of episodes (and,
for an actor with an intent input, each episode's intent, intent.py), roll the actor out on all of them at
once, sum their rewards, step Adam on minus the mean return plus the batch's weighted distribution terms if the preset
has them (window_distribution.py), the global gradient norm clipped, then log, snapshot and checkpoint. On one
machine a run is fully determined by (preset, style data, loss network, seed), and a run stopped and resumed
gives the same weights as one that never stopped. On another machine the float kernels round differently and
600 iterations through the rollout amplify it: expect other weights (README).
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from policies.npst3.actions import check_modes, next_generated_point, offset_leak, scale_action, unlimited_offset
from policies.npst3.autoencoder import Autoencoder
from policies.npst3.content import thesis_content
from policies.npst3.direct_optimization import WEIGHT_OF, EpisodeLosses
from policies.npst3.environment import content_walk
from policies.npst3.intent import intent_sequences
from policies.npst3.losses import LOSS_NAMES, episode_kinematic_reference, kinematic_target
from policies.npst3.networks import Actor
from policies.npst3.policy_file import save_policy
from policies.npst3.presets import Preset, file_name_of, offset_limits
from policies.npst3.style_data import StyleData, training_windows
from policies.npst3.train import TrainConfig
from policies.npst3.window_distribution import (
    energy_distance,
    pause_share,
    relative_speeds,
    sorted_short_profiles,
    sorted_speed_profiles,
    trailing_windows,
    velocity_autocorrelation,
)

os.environ.setdefault("RERUN_ANALYTICS", "0")
import rerun as rr


@dataclass
class EpisodeBatch:
    """B training episodes: content (B, T, 3), style windows (B, window_steps, 3), G's first point (B, 3), in mm;
    the actor's intent at each of its T - 1 steps (B, T - 1, intent_channels), or None if it reads none or reads
    window codes; and which training window each style is (B,), whose code such an actor reads."""

    content: torch.Tensor
    style: torch.Tensor
    start: torch.Tensor
    intent: torch.Tensor | None = None
    window: torch.Tensor | None = None


@dataclass
class BackpropResult:
    actor: Actor
    iterations: int
    episodes: int
    steps: int  # environment steps rolled out, for comparison with TD3's
    returns: list[float]  # mean episode return per iteration
    seconds: float
    weights_path: Path | None


def sample_episodes(rng: np.random.Generator, preset: Preset, style_windows: np.ndarray, count: int) -> EpisodeBatch:
    """Episodes as StyleEpisode.reset draws them: a content process, a random style window, a random start;
    with ``preset.intent_repeats`` > 1, each drawn ``intent_repeats`` times in a row (``count`` must be a
    multiple), every copy under its own intent."""
    samples = preset.episode_steps + 1 if preset.window_mode == "sliding" else preset.window_steps
    process = thesis_content if preset.content_process == "thesis" else content_walk
    if count % preset.intent_repeats:
        raise ValueError(f"{count} episodes cannot hold each content {preset.intent_repeats} times")
    distinct = count // preset.intent_repeats
    content = np.stack([process(rng, preset, samples) for _ in range(distinct)])
    window = rng.integers(len(style_windows), size=distinct)
    style = style_windows[window]
    bound = preset.initial_offset_mm
    start = rng.uniform(-bound, bound, (distinct, 3)) if bound > 0 else np.zeros((distinct, 3))
    content, style, start, window = (np.repeat(x, preset.intent_repeats, axis=0) for x in (content, style, start, window))
    as_tensor = lambda x: torch.as_tensor(x, dtype=torch.float32)  # noqa: E731
    # drawn last, so that a preset without an intent draws exactly the episodes it drew before there was one
    reads_process = bool(preset.intent_channels) and preset.intent_source == "process"
    intent = as_tensor(intent_sequences(rng, preset, count, samples - 1)) if reads_process else None
    return EpisodeBatch(as_tensor(content), as_tensor(style), as_tensor(start), intent, torch.as_tensor(window))


def _pad_right(samples: torch.Tensor, length: int) -> torch.Tensor:
    """(B, t, 3) -> (B, length, 3), zeros first and the newest sample last."""
    return torch.cat([samples.new_zeros(samples.shape[0], length - samples.shape[1], 3), samples], dim=1)


def sliding_observation(content: torch.Tensor, generated: list[torch.Tensor],
                        steps: int) -> tuple[torch.Tensor, torch.Tensor]:
    """StyleEpisode.observation for a batch, G holding ``len(generated)`` samples: the newest ``steps`` content
    samples (one ahead of G) and G's newest ``steps - 1``, from the oldest content sample among them."""
    n = len(generated)
    first = max(0, n + 1 - steps)
    origin = content[:, first, None]
    recent = torch.stack(generated[max(0, n - (steps - 1)):], dim=1)
    return _pad_right(content[:, first:n + 1] - origin, steps), _pad_right(recent - origin, steps)


def rollout(actor: Actor, preset: Preset, episodes: EpisodeBatch) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Run the actor on every episode at once: G (B, T, 3), the overflow of each step (B, T - 1; environment.py)
    and the mean squared pre-tanh output (the actor's saturation), all differentiable in the actor's weights."""
    if preset.window_mode != "sliding":
        raise ValueError("the backprop trainer rolls out sliding windows only (window_mode 'sliding')")
    content, limit, leak = episodes.content, offset_limits(preset)[-1], offset_leak(preset)
    generated = [episodes.start]
    overflow, saturation = [], []
    # an actor with window codes reads its episode's window's code at every step, learnt with the actor
    codes = None if actor.window_codes is None else actor.window_codes[episodes.window]
    for n in range(1, content.shape[1]):
        intent = codes if episodes.intent is None else episodes.intent[:, n - 1]
        pre_tanh = actor.pre_tanh(*sliding_observation(content, generated, preset.window_steps), intent)
        action = scale_action(pre_tanh, actor.max_action_mm, preset.action_mode)
        point = next_generated_point(preset.action_mode, generated[-1], content[:, n], action, content[:, n - 1], limit,
                                     leak)
        unlimited = content[:, n] + unlimited_offset(generated[-1], content[:, n], action, content[:, n - 1], leak)
        overflow.append((((unlimited - point) / preset.robot_threshold_mm) ** 2).mean(dim=1))
        saturation.append((pre_tanh ** 2).mean())
        generated.append(point)
    return torch.stack(generated, dim=1), torch.stack(overflow, dim=1), torch.stack(saturation).mean()


def episode_returns(loss_network: Autoencoder, preset: Preset, episodes: EpisodeBatch, generated: torch.Tensor,
                    overflow: torch.Tensor, kinematic_reference: torch.Tensor) -> tuple[torch.Tensor, dict[str, float]]:
    """Each episode's return (B,), as StyleEpisode sums it, and the mean weighted total of each loss."""
    returns, totals = [], dict.fromkeys((*LOSS_NAMES, "overflow"), 0.0)
    for b in range(generated.shape[0]):
        reference = episode_kinematic_reference(preset.kinematic_reference, kinematic_reference, episodes.style[b],
                                                preset.kinematic_span)
        losses = EpisodeLosses(loss_network, episodes.content[b], episodes.style[b], preset, reference)(
            generated[b], kinematic=preset.reward.kinematic > 0)
        weighted = {name: getattr(preset.reward, WEIGHT_OF[name]) * value.sum() for name, value in losses.items()}
        weighted["overflow"] = preset.reward.overflow * overflow[b].sum()
        returns.append(-sum(weighted.values()))
        for name, value in weighted.items():
            totals[name] += float(value.detach()) / generated.shape[0]
    return torch.stack(returns), totals


@dataclass
class DemonstrationProfiles:
    """What the distribution term compares the Generated windows with: the demonstration windows' sorted
    speeds, those of the short windows cut end to end from them (None without ``distribution_short_steps``),
    their velocity autocorrelations, pause share and slowest steps' quantiles (each None without its weight)."""

    speeds: torch.Tensor
    short_speeds: torch.Tensor | None
    autocorrelation: torch.Tensor | None
    pause_share: float | None = None  # of the take's steps (None without ``distribution_pause_weight``)
    slow_tail: torch.Tensor | None = None  # the take's slow quantiles (None without ``distribution_slow_tail_weight``)


def demonstration_profiles_of(style_windows: np.ndarray, preset: Preset) -> DemonstrationProfiles:
    windows = torch.as_tensor(style_windows, dtype=torch.float32)
    own_pace = relative_speeds(windows, windows, preset.distribution_relative_floor_mm)  # a take styles itself
    return DemonstrationProfiles(
        _window_profiles(windows, own_pace, preset),
        _short_profiles(windows, own_pace, preset) if preset.distribution_short_steps else None,
        velocity_autocorrelation(windows, preset.distribution_autocorrelation_lags)
        if preset.distribution_autocorrelation_weight else None,
        float(pause_share(own_pace, preset.distribution_pause_below, preset.distribution_pause_softness))
        if preset.distribution_pause_weight else None,
        _slow_quantiles(own_pace.flatten(), preset) if preset.distribution_slow_tail_weight else None)


def _slow_quantiles(speeds: torch.Tensor, preset: Preset) -> torch.Tensor:
    """The quantiles of a pooled sample of relative speeds at the levels spread evenly over its slowest share."""
    count, share = preset.distribution_slow_tail_levels, preset.distribution_slow_tail_share
    levels = (torch.arange(count, dtype=speeds.dtype) + 0.5) / count * share
    return torch.quantile(speeds, levels)


def _paced_by_content(windows: torch.Tensor, content_windows: torch.Tensor,
                      preset: Preset) -> tuple[torch.Tensor, torch.Tensor]:
    """G's steps against the content's same step, and where the content moves at least the relative floor:
    hesitating while the operator moves, not stopping with the operator."""
    content_steps = torch.diff(content_windows, dim=1).norm(dim=2)
    floor = preset.distribution_relative_floor_mm
    return torch.diff(windows, dim=1).norm(dim=2) / content_steps.clamp(min=floor), content_steps >= floor


def _window_profiles(windows: torch.Tensor, relative: torch.Tensor | None, preset: Preset) -> torch.Tensor:
    """The 5 s windows' sorted speeds as the preset describes them: ``relative``, their speeds over the pace of
    the motion they style (``distribution_relative: both``), else in millimetres or their logarithm."""
    if preset.distribution_relative == "both":
        assert relative is not None  # both callers compute it whenever distribution_relative is not "none"
        return relative.sort(dim=1).values
    return sorted_speed_profiles(windows, preset.distribution_log_speed_floor_mm)


def _short_profiles(samples: torch.Tensor, relative: torch.Tensor | None, preset: Preset) -> torch.Tensor:
    """The half-second runs' sorted speeds, the same description for the take and for G: cut end to end from
    ``samples`` in millimetres or their logarithm, or (``distribution_relative`` short or both) from
    ``relative``, the 5 s windows' speeds over the pace of the motion they style."""
    short = preset.distribution_short_steps
    if preset.distribution_relative == "none":
        return sorted_speed_profiles(trailing_windows(samples, short, short), preset.distribution_log_speed_floor_mm)
    assert relative is not None  # both callers compute it whenever distribution_relative is not "none"
    return sorted_short_profiles(relative, short)


def _reads_content(preset: Preset) -> bool:
    """True when the distribution term compares G with the content it styles, not with the take alone."""
    return (preset.distribution_relative != "none" or bool(preset.distribution_pause_weight)
            or bool(preset.distribution_slow_tail_weight)
            or bool(preset.distribution_autocorrelation_weight and preset.distribution_autocorrelation_of == "offset"))


def distribution_term(generated: torch.Tensor, profiles: DemonstrationProfiles, preset: Preset,
                      content: torch.Tensor | None = None) -> torch.Tensor:
    """The weighted energy distances of the batch's Generated windows (B, T, 3) to the demonstration's
    (window_distribution.py): of their sorted speeds, of their short windows' when the preset has them (in
    millimetres, their logarithm, or relative to the pace of the content (B, T, 3)), and of their
    autocorrelations (of G's windows, or of G minus the content with ``distribution_autocorrelation_of:
    offset``) when it has that weight, the squared difference of their pause shares and of their slowest steps'
    quantiles when it has those."""
    if content is None and _reads_content(preset):
        raise ValueError("this preset's distribution term (distribution_relative, distribution_pause_weight, "
                         "distribution_slow_tail_weight or distribution_autocorrelation_of 'offset') needs the "
                         "episodes' content")
    windows = trailing_windows(generated, preset.window_steps, preset.distribution_every)
    # without the content nothing below reads content_windows (checked above)
    content_windows = windows if content is None else trailing_windows(content, preset.window_steps,
                                                                       preset.distribution_every)
    relative = None if preset.distribution_relative == "none" else relative_speeds(
        windows, content_windows, preset.distribution_relative_floor_mm)
    term = generated.new_zeros(())
    if preset.distribution_weight:
        term = term + preset.distribution_weight * energy_distance(
            _window_profiles(windows, relative, preset), profiles.speeds)
    if profiles.short_speeds is not None:
        weight = preset.distribution_short_weight or preset.distribution_weight
        term = term + weight * energy_distance(_short_profiles(generated, relative, preset), profiles.short_speeds)
    if profiles.pause_share is not None or profiles.slow_tail is not None:
        paced, moving = _paced_by_content(windows, content_windows, preset)
        if profiles.pause_share is not None:
            share = pause_share(paced, preset.distribution_pause_below, preset.distribution_pause_softness, moving)
            term = term + preset.distribution_pause_weight * (share - profiles.pause_share) ** 2
        if profiles.slow_tail is not None:
            term = term + preset.distribution_slow_tail_weight * (
                (_slow_quantiles(paced[moving], preset) - profiles.slow_tail) ** 2).mean()
    if profiles.autocorrelation is not None:
        described = windows
        if preset.distribution_autocorrelation_of == "offset":
            described = windows - content_windows
        term = term + preset.distribution_autocorrelation_weight * energy_distance(
            velocity_autocorrelation(described, preset.distribution_autocorrelation_lags), profiles.autocorrelation)
    return term


def _save_checkpoint(path: Path, actor: Actor, optimizer: torch.optim.Optimizer, rng: np.random.Generator,
                     iteration: int, returns: list[float], seconds: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {"actor": actor.state_dict(), "optimizer": optimizer.state_dict(), "rng": rng.bit_generator.state,
             "torch_rng": torch.get_rng_state(), "iteration": iteration, "returns": returns, "seconds": seconds}
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    tmp.replace(path)


def _load_checkpoint(path: Path, actor: Actor, optimizer: torch.optim.Optimizer,
                     rng: np.random.Generator) -> tuple[int, list[float], float]:
    state = torch.load(path, map_location="cpu", weights_only=False)
    actor.load_state_dict(state["actor"])
    optimizer.load_state_dict(state["optimizer"])
    rng.bit_generator.state = state["rng"]
    torch.set_rng_state(state["torch_rng"])
    return state["iteration"], list(state["returns"]), state["seconds"]


def iterations_of(config: TrainConfig) -> int:
    """The preset's iterations, or as many as ``total_steps`` environment steps take."""
    preset = config.preset
    if config.total_steps is None:
        return preset.backprop_iterations
    return max(1, math.ceil(config.total_steps / (preset.backprop_batch_episodes * preset.episode_steps)))


def train_backprop(config: TrainConfig, style_data: StyleData, loss_network: Autoencoder) -> BackpropResult:
    preset = config.preset
    check_modes(preset)
    iterations, batch = iterations_of(config), preset.backprop_batch_episodes

    # --- seeding: torch (network init), rng (episodes)
    torch.manual_seed(config.seed)
    rng = np.random.default_rng([config.seed, 2])

    # --- what the reward compares with, the actor, the optimiser
    loss_network = loss_network.eval().requires_grad_(False)
    style_windows = training_windows(style_data, preset)
    if preset.intent_source == "window":  # one code per window, saved with the actor's preset
        preset = dataclasses.replace(preset, intent_windows=len(style_windows))
    kinematic_reference = kinematic_target(torch.as_tensor(style_windows, dtype=torch.float32), preset.kinematic_span)
    demonstration_profiles = demonstration_profiles_of(style_windows, preset)
    actor = Actor(preset)
    actor.train(preset.batch_norm_mode == "batch")  # "inference": batch norm is its initial affine map, as online
    optimizer = torch.optim.Adam(actor.parameters(), lr=preset.backprop_lr, eps=preset.adam_eps)
    returns: list[float]
    iteration, returns, seconds = 0, [], 0.0
    if config.resume and config.checkpoint_path.is_file():
        iteration, returns, seconds = _load_checkpoint(config.checkpoint_path, actor, optimizer, rng)

    recording = None
    if config.run_dir is not None:
        Path(config.run_dir).mkdir(parents=True, exist_ok=True)
        recording = rr.RecordingStream(f"npst-train-{config.style}")
        recording.save(str(Path(config.run_dir) / f"train-{config.style}-{file_name_of(preset)}-from{iteration:05d}.rrd"))
    started = time.perf_counter() - seconds

    def metadata() -> dict:
        return {"seed": config.seed, "trainer": "backprop", "iterations": iteration, "episodes": iteration * batch,
                "steps": iteration * batch * preset.episode_steps, "train_seconds": round(time.perf_counter() - started, 1),
                "data": style_data.source, "style_windows": int(len(style_windows)),
                "final_return_mean10": float(np.mean(returns[-10:])), **config.extra_metadata}

    bar = tqdm(total=iterations, initial=iteration, desc=f"train {config.style}", unit="it", disable=not config.progress)
    while iteration < iterations:
        # --- roll out a batch of episodes and differentiate their mean return
        episodes = sample_episodes(rng, preset, style_windows, batch)
        generated, overflow, saturation = rollout(actor, preset, episodes)
        episode_return, totals = episode_returns(loss_network, preset, episodes, generated, overflow,
                                                 kinematic_reference)
        loss = -episode_return.mean() + preset.actor_saturation_penalty * saturation
        if preset.scores_batches:
            distribution = distribution_term(generated, demonstration_profiles, preset, episodes.content)
            totals["distribution"] = float(distribution.detach())
            loss = loss + distribution
        optimizer.zero_grad()
        loss.backward()
        gradient_norm = torch.nn.utils.clip_grad_norm_(actor.parameters(), preset.backprop_grad_clip)
        optimizer.step()
        iteration += 1
        returns.append(float(episode_return.detach().mean()))
        bar.update(1)
        bar.set_postfix(reward=f"{returns[-1]:.1f}")

        # --- log, snapshot, checkpoint
        if recording is not None:
            recording.set_time("iteration", sequence=iteration)
            recording.log("train/return", rr.Scalars(returns[-1]))
            recording.log("train/gradient_norm", rr.Scalars(float(gradient_norm)))
            for name, total in totals.items():
                recording.log(f"train/loss/{name}", rr.Scalars(total))
        if config.snapshot_dir is not None and iteration % config.snapshot_every == 0:
            save_policy(Path(config.snapshot_dir) / config.run_name / f"{config.style}-iteration{iteration:05d}.pt",
                        actor, preset, config.style, loss_network, metadata())
        if iteration % preset.checkpoint_every_episodes == 0 or iteration == iterations:
            _save_checkpoint(config.checkpoint_path, actor, optimizer, rng, iteration, returns,
                             time.perf_counter() - started)
    bar.close()
    if recording is not None:
        recording.flush()
    seconds = time.perf_counter() - started

    # --- the trained actor, as the shipped policy file
    actor.eval()
    weights_path = None
    if config.weights_dir is not None:
        weights_path = save_policy(Path(config.weights_dir) / f"{config.style}.pt", actor, preset, config.style,
                                   loss_network, metadata())
    return BackpropResult(actor, iteration, iteration * batch, iteration * batch * preset.episode_steps, returns,
                          seconds, weights_path)
