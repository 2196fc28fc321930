"""Train one style policy with TD3 (``npst train``), top to bottom in the manner of CleanRL.

Every hyperparameter comes from the preset; :func:`train_style` is the whole algorithm in one loop:
seed, build the environment, agent and buffer, (resume), then per step act (random for the first
``learning_starts`` steps, then the actor plus clipped, decaying Gaussian noise), store, update, and per
episode log, snapshot and checkpoint.

A run is fully determined by (preset, style data, loss network, seed): the environment, the
exploration noise, the minibatches and torch all draw from seeded generators whose states are in
the checkpoint, so a run stopped and resumed gives the same weights as one that never stopped.
"""

from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.environment import ENVIRONMENT_LOSSES, StyleEpisode
from policies.npst3.policy_file import save_policy
from policies.npst3.presets import Preset, file_name_of
from policies.npst3.replay_buffer import ReplayBuffer
from policies.npst3.style_data import StyleData, training_windows
from policies.npst3.td3 import TD3

os.environ.setdefault("RERUN_ANALYTICS", "0")
import rerun as rr


@dataclass
class TrainConfig:
    style: str
    preset: Preset
    seed: int = 1
    total_steps: int | None = None  # environment steps; default: preset.episodes * preset.episode_steps
    checkpoint_dir: Path = Path("checkpoints")
    weights_dir: Path | None = Path("policies/weights")  # None: do not write the shipped files
    run_dir: Path | None = Path("runs")  # Rerun recordings; None: no recording
    resume: bool = False
    snapshot_dir: Path | None = None  # also write the actor every snapshot_every episodes once updates began
    snapshot_every: int = 25
    device: str | None = None
    progress: bool = True
    extra_metadata: dict = field(default_factory=dict)

    @property
    def episodes(self) -> int:
        steps = self.total_steps if self.total_steps is not None else self.preset.episodes * self.preset.episode_steps
        return max(1, math.ceil(steps / self.preset.episode_steps))

    @property
    def run_name(self) -> str:
        return f"{self.style}-{file_name_of(self.preset)}-seed{self.seed}"

    @property
    def checkpoint_path(self) -> Path:
        return Path(self.checkpoint_dir) / f"{self.run_name}.pt"

    def snapshot_path(self, episode: int) -> Path:
        assert self.snapshot_dir is not None  # asked for only when snapshots are on
        return Path(self.snapshot_dir) / self.run_name / f"{self.style}-episode{episode:05d}.pt"


@dataclass
class TrainResult:
    agent: TD3
    episodes: int
    steps: int
    episode_rewards: list[float]
    seconds: float
    weights_path: Path | None


def exploration_std_mm(preset: Preset, episode: int, episodes: int) -> float:
    """The exploration noise std of an episode: action_noise·RT, falling linearly to action_noise_final of
    that over the episodes after the random ones."""
    random_episodes = math.ceil(preset.learning_starts / preset.episode_steps)
    progress = min(max((episode - random_episodes) / max(episodes - random_episodes, 1), 0.0), 1.0)
    return preset.action_noise * preset.robot_threshold_mm * (1.0 - (1.0 - preset.action_noise_final) * progress)


def _save_checkpoint(path: Path, agent: TD3, buffer: ReplayBuffer, env: StyleEpisode, rng: np.random.Generator,
                     episode: int, step: int, rewards: list[float], seconds: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {"agent": agent.state_dict(), "buffer": buffer.state_dict(), "env_rng": env.rng.bit_generator.state,
             "rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state(), "episode": episode, "step": step,
             "rewards": rewards, "seconds": seconds}
    if torch.cuda.is_available():
        state["cuda_rng"] = torch.cuda.get_rng_state_all()
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    tmp.replace(path)


def _load_checkpoint(path: Path, agent: TD3, buffer: ReplayBuffer, env: StyleEpisode,
                     rng: np.random.Generator) -> tuple[int, int, list[float], float]:
    """Restore what :func:`_save_checkpoint` wrote; returns (episode, step, rewards, seconds)."""
    state = torch.load(path, map_location=agent.device, weights_only=False)
    agent.load_state_dict(state["agent"])
    buffer.load_state_dict(state["buffer"])
    env.rng.bit_generator.state = state["env_rng"]
    rng.bit_generator.state = state["rng"]
    torch.set_rng_state(state["torch_rng"])
    if "cuda_rng" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda_rng"])
    return state["episode"], state["step"], list(state["rewards"]), state["seconds"]


def _metadata(config: TrainConfig, style_data: StyleData, agent: TD3, episode: int, step: int,
              rewards: list[float], seconds: float) -> dict:
    return {"seed": config.seed, "episodes": episode, "steps": step, "updates": agent.updates,
            "train_seconds": round(seconds, 1), "data": style_data.source, "style_windows": int(len(style_data.windows)),
            "final_episode_reward_mean10": float(np.mean(rewards[-10:])), **config.extra_metadata}


def _recording(config: TrainConfig, first_episode: int) -> rr.RecordingStream | None:
    if config.run_dir is None:
        return None
    Path(config.run_dir).mkdir(parents=True, exist_ok=True)
    stream = rr.RecordingStream(f"npst-train-{config.style}")
    stream.save(str(Path(config.run_dir) / f"train-{config.style}-{file_name_of(config.preset)}-from{first_episode:05d}.rrd"))
    return stream


def train_style(config: TrainConfig, style_data: StyleData, loss_network: Autoencoder) -> TrainResult:
    preset = config.preset

    # --- seeding: torch (network init, target smoothing), rng (exploration, minibatches), the environment's own
    torch.manual_seed(config.seed)
    rng = np.random.default_rng([config.seed, 1])

    # --- environment, agent, replay buffer
    env = StyleEpisode(preset, loss_network, training_windows(style_data, preset), seed=config.seed)
    agent = TD3(preset, config.device)
    buffer = ReplayBuffer(preset.buffer_size, preset.window_steps)
    rewards: list[float]
    episode, step, rewards, seconds = 0, 0, [], 0.0
    if config.resume and config.checkpoint_path.is_file():
        episode, step, rewards, seconds = _load_checkpoint(config.checkpoint_path, agent, buffer, env, rng)

    recording = _recording(config, episode)
    started = time.perf_counter() - seconds
    bar = tqdm(total=config.episodes, initial=episode, desc=f"train {config.style}", unit="ep", disable=not config.progress)
    while episode < config.episodes:
        noise_std_mm = exploration_std_mm(preset, episode, config.episodes)
        obs = env.reset()
        episode_reward, loss_sums, update_stats = 0.0, dict.fromkeys(ENVIRONMENT_LOSSES, 0.0), {}
        done = False
        while not done:
            # --- act: uniform random actions first, then the actor with exploration noise
            if step < preset.learning_starts:
                action = rng.uniform(-agent.max_action, agent.max_action, size=3)
            else:
                action = agent.act(*obs, noise_rng=rng, noise_std_mm=noise_std_mm)
            next_obs, reward, done, losses = env.step(action)
            buffer.add(obs, action, reward, next_obs, done)
            obs = next_obs
            step += 1
            episode_reward += reward
            for name in ENVIRONMENT_LOSSES:
                loss_sums[name] += losses[name]
            # --- learn: one TD3 update per environment step once the random steps are done
            if step >= preset.learning_starts:
                update_stats.update(agent.update(buffer.sample(preset.batch_size, rng, agent.device)))
        episode += 1
        rewards.append(episode_reward)
        bar.update(1)
        bar.set_postfix(reward=f"{episode_reward:.2f}")

        # --- log, snapshot, checkpoint
        if recording is not None:
            recording.set_time("episode", sequence=episode)
            recording.log("train/reward", rr.Scalars(episode_reward))
            recording.log("train/exploration_std_mm", rr.Scalars(noise_std_mm))
            for name, total in loss_sums.items():
                recording.log(f"train/loss/{name}", rr.Scalars(total / preset.episode_steps))
            for name, value in update_stats.items():
                recording.log(f"train/td3/{name}", rr.Scalars(value))
        learning = step >= preset.learning_starts  # before, the actor is its random initialisation
        if config.snapshot_dir is not None and learning and episode % config.snapshot_every == 0:
            save_policy(config.snapshot_path(episode), agent.actor, preset, config.style, loss_network,
                        _metadata(config, style_data, agent, episode, step, rewards, time.perf_counter() - started))
        if episode % preset.checkpoint_every_episodes == 0 or episode == config.episodes:
            _save_checkpoint(config.checkpoint_path, agent, buffer, env, rng, episode, step, rewards,
                             time.perf_counter() - started)
    bar.close()
    if recording is not None:
        recording.flush()
    seconds = time.perf_counter() - started

    # --- the trained actor, as the shipped policy file
    weights_path = None
    if config.weights_dir is not None:
        weights_path = Path(config.weights_dir) / f"{config.style}.pt"
        save_policy(weights_path, agent.actor, preset, config.style, loss_network,
                    _metadata(config, style_data, agent, episode, step, rewards, seconds))
    return TrainResult(agent, episode, step, rewards, seconds, weights_path)
