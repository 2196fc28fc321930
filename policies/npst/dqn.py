"""DQN on the rendered game with an IRL reward (``npst train-discrete``): progress, checkpoints, resume.

A run is fully determined by (preset, task, policy, seed): the demonstrations, the IRL, the game's
starts, the exploration and the minibatches all draw from seeded generators whose states are in the
checkpoint, so a run stopped and resumed gives the same weights as one that never stopped.

Training: ``exploration_epochs`` episodes of random actions fill the replay, then ``training_epochs``
episodes with epsilon-greedy actions (epsilon linear from ``epsilon_start`` to ``epsilon_end``) and
``updates_per_step`` minibatch updates per step: Adam on the MSE to r + gamma max_a' Q'(s', a'), Q'
the target network (copied every ``target_sync`` updates; the network itself when 0). The reward of
a step is the IRL reward of the latent state it reaches. Episodes start from random positions (the
Content policy has to know what to do wherever Algorithm 8's Generated policy takes the game). A
grid episode cut at ``max_steps`` is not terminal for the bootstrap.
"""

from __future__ import annotations

import copy
import dataclasses
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from torch import nn
from tqdm import tqdm

from policies.npst.demonstrators import demonstrate
from policies.npst.games import make_game
from policies.npst.irl import maxent_irl
from policies.npst.latent import latent_mdp
from policies.npst.networks import QNetwork
from policies.npst.presets import Preset

DEFAULT_DIR = Path("checkpoints/npst")
POLICY_INDEX = {"content": 0, "nervous": 1, "fall": 2}


class Replay:
    def __init__(self, capacity: int, shape: tuple[int, ...]) -> None:
        self.capacity, self.size, self.cursor = capacity, 0, 0
        self.obs = np.zeros((capacity, *shape), np.uint8)
        self.next_obs = np.zeros((capacity, *shape), np.uint8)
        self.actions = np.zeros(capacity, np.int64)
        self.rewards = np.zeros(capacity, np.float32)
        self.terminal = np.zeros(capacity, np.float32)

    def add(self, obs, action, reward, next_obs, terminal) -> None:
        i = self.cursor
        self.obs[i], self.next_obs[i] = obs, next_obs
        self.actions[i], self.rewards[i], self.terminal[i] = action, reward, float(terminal)
        self.cursor = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch: int, rng: np.random.Generator):
        i = rng.integers(self.size, size=batch)
        return (torch.from_numpy(self.obs[i]).float(), torch.from_numpy(self.actions[i]),
                torch.from_numpy(self.rewards[i]), torch.from_numpy(self.next_obs[i]).float(),
                torch.from_numpy(self.terminal[i]))

    def state_dict(self) -> dict:
        n = self.size
        return {"size": n, "cursor": self.cursor, "obs": self.obs[:n].copy(), "next_obs": self.next_obs[:n].copy(),
                "actions": self.actions[:n].copy(), "rewards": self.rewards[:n].copy(),
                "terminal": self.terminal[:n].copy()}

    def load_state_dict(self, state: dict) -> None:
        n = state["size"]
        self.size, self.cursor = n, state["cursor"]
        for name in ("obs", "next_obs", "actions", "rewards", "terminal"):
            getattr(self, name)[:n] = state[name]


@dataclass
class TrainedPolicy:
    task: str
    policy: str
    preset: Preset
    seed: int
    net: QNetwork
    reward: np.ndarray  # the normalised IRL reward over the policy's latent states
    metadata: dict


def policy_path(directory: Path, preset: Preset, policy: str, seed: int) -> Path:
    return Path(directory) / f"{preset.task}-{policy}-{preset.name}-seed{seed}.pt"


def checkpoint_path(directory: Path, preset: Preset, policy: str, seed: int) -> Path:
    return policy_path(directory, preset, policy, seed).with_suffix(".ckpt")


def save_policy(path: Path, trained: TrainedPolicy) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    torch.save({"task": trained.task, "policy": trained.policy, "preset": dataclasses.asdict(trained.preset),
                "seed": trained.seed, "state_dict": trained.net.state_dict(), "reward": trained.reward,
                "metadata": trained.metadata}, tmp)
    tmp.replace(path)


def _preset_from_dict(values: dict) -> Preset:
    fields = {f.name for f in dataclasses.fields(Preset)}
    values = {k: v for k, v in values.items() if k in fields}
    for name in ("conv", "irl_iterations"):
        values[name] = tuple(tuple(x) for x in values[name])
    for name in ("irl_hidden", "grid_start", "grid_target", "cell_px"):
        values[name] = tuple(values[name])
    return Preset(**values)


def load_policy(path: Path) -> TrainedPolicy:
    state = torch.load(path, map_location="cpu", weights_only=False)
    preset = _preset_from_dict(state["preset"])
    net = QNetwork(preset, make_game(preset).n_actions)
    net.load_state_dict(state["state_dict"])
    net.eval()
    return TrainedPolicy(state["task"], state["policy"], preset, state["seed"], net, state["reward"], state["metadata"])


def epsilon(preset: Preset, epoch: int) -> float:
    if epoch < preset.exploration_epochs:
        return 1.0
    fraction = (epoch - preset.exploration_epochs) / max(1, preset.training_epochs - 1)
    return preset.epsilon_start + (preset.epsilon_end - preset.epsilon_start) * min(fraction, 1.0)


def greedy(net: nn.Module, obs: np.ndarray) -> tuple[int, np.ndarray]:
    with torch.no_grad():
        q = net(torch.from_numpy(obs)[None])[0].numpy()
    return int(q.argmax()), q


def train_policy(preset: Preset, policy: str, seed: int = 0, directory: Path = DEFAULT_DIR, resume: bool = True,
                 progress: bool = True, epochs: int | None = None) -> TrainedPolicy:
    """IRL on the scripted demonstrations, then the DQN; writes the policy file and returns it.

    ``epochs`` stops after that many epochs in all (a partial run, checkpointed; for tests and resume).
    """
    mdp = latent_mdp(preset, policy)
    demos = demonstrate(preset, policy, mdp, seed)
    irl = maxent_irl(mdp, demos, preset, preset.iterations_for(policy), seed)
    reward = irl.normalised * (1.0 if policy == "content" else preset.style_reward_scale)
    game = make_game(preset)
    torch.manual_seed(seed * 10 + POLICY_INDEX[policy])  # each policy its own initial weights
    net = QNetwork(preset, game.n_actions)
    target = copy.deepcopy(net) if preset.target_sync else net
    optimiser = torch.optim.Adam(net.parameters(), lr=preset.lr, foreach=True)  # the same steps as the default, faster
    rng = np.random.default_rng([seed, 3])
    obs_shape = preset.observation_shape
    replay = Replay(preset.replay, obs_shape)
    log: dict[str, list[float]]
    epoch, updates, seconds, log = 0, 0, 0.0, {"return": [], "won": [], "loss": []}
    ckpt = checkpoint_path(directory, preset, policy, seed)
    if resume and ckpt.is_file():
        state = torch.load(ckpt, map_location="cpu", weights_only=False)
        net.load_state_dict(state["net"])
        if preset.target_sync:
            target.load_state_dict(state["target"])
        optimiser.load_state_dict(state["optimiser"])
        replay.load_state_dict(state["replay"])
        rng.bit_generator.state = state["rng"]
        torch.set_rng_state(state["torch_rng"])
        epoch, updates, seconds, log = state["epoch"], state["updates"], state["seconds"], state["log"]
    total = preset.exploration_epochs + preset.training_epochs
    stop = total if epochs is None else min(total, epochs)
    started = time.perf_counter() - seconds
    bar = tqdm(total=total, initial=epoch, desc=f"{preset.task}/{policy} ({preset.name}, seed {seed})", unit="ep",
               disable=not progress, leave=False)
    while epoch < stop:
        eps = epsilon(preset, epoch)
        obs = game.reset_random(rng)
        episode_return, losses = 0.0, []
        while not game.done:
            if rng.random() < eps:
                action = int(rng.integers(game.n_actions))
            else:
                action, _ = greedy(net, obs)
            next_obs = game.step(action)
            r = float(reward[mdp.index(game)])
            terminal = game.done and (preset.task == "catch" or game.won)
            replay.add(obs, action, r, next_obs, terminal)
            obs = next_obs
            episode_return += r
            if epoch >= preset.exploration_epochs:
                for _ in range(preset.updates_per_step):
                    s, a, rr_, s2, term = replay.sample(preset.batch_size, rng)
                    with torch.no_grad():
                        if preset.double:
                            best = net(s2).argmax(dim=1, keepdim=True)
                            following = target(s2).gather(1, best)[:, 0]
                        else:
                            following = target(s2).max(dim=1).values
                        y = rr_ + preset.gamma * (1.0 - term) * following
                    q = net(s).gather(1, a[:, None])[:, 0]
                    loss = nn.functional.mse_loss(q, y)
                    optimiser.zero_grad()
                    loss.backward()
                    optimiser.step()
                    losses.append(float(loss.detach()))
                    updates += 1
                    if preset.target_sync and updates % preset.target_sync == 0:
                        target.load_state_dict(net.state_dict())
        epoch += 1
        log["return"].append(episode_return)
        log["won"].append(bool(game.won))
        log["loss"].append(float(np.mean(losses)) if losses else float("nan"))
        bar.update(1)
        bar.set_postfix(ret=f"{np.mean(log['return'][-50:]):.2f}", won=f"{np.mean(log['won'][-50:]):.0%}",
                        eps=f"{eps:.3f}")
        if epoch % preset.checkpoint_every == 0 or epoch == stop:
            ckpt.parent.mkdir(parents=True, exist_ok=True)
            tmp = ckpt.with_suffix(".tmp")
            torch.save({"net": net.state_dict(), "target": target.state_dict() if preset.target_sync else None,
                        "optimiser": optimiser.state_dict(), "replay": replay.state_dict(),
                        "rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state(), "epoch": epoch,
                        "updates": updates, "seconds": time.perf_counter() - started, "log": log}, tmp)
            tmp.replace(ckpt)
    bar.close()
    metadata = {"epochs": epoch, "updates": updates, "train_seconds": round(time.perf_counter() - started, 1),
                "irl_history": irl.history, "irl_reward_by_feature": {str(k): v for k, v in irl.by_feature.items()},
                "feature_names": list(mdp.feature_names), "demonstrations_won": [d.won for d in demos],
                "final_return_mean50": float(np.mean(log["return"][-50:])),
                "final_won_mean50": float(np.mean(log["won"][-50:])), "complete": epoch >= total}
    net.eval()
    trained = TrainedPolicy(preset.task, policy, preset, seed, net, reward, metadata)
    if epoch >= total:
        save_policy(policy_path(directory, preset, policy, seed), trained)
    return trained


def training_fields(preset: Preset) -> dict:
    """The preset's fields that training depends on (all but Algorithm 8's)."""
    return {k: v for k, v in dataclasses.asdict(preset).items()
            if not k.startswith(("npst_", "lbfgs_")) and k != "name"}


def load_or_train(preset: Preset, policy: str, seed: int = 0, directory: Path = DEFAULT_DIR,
                  progress: bool = True) -> TrainedPolicy:
    """The policy file if it was trained with these training fields, else train it (resuming a checkpoint)."""
    path = policy_path(directory, preset, policy, seed)
    if path.is_file():
        trained = load_policy(path)
        if training_fields(trained.preset) == training_fields(preset):
            trained.preset = preset  # Algorithm 8's fields are the current ones
            return trained
        print(f"{path}: trained with other settings of preset {preset.name!r}; training again")
        checkpoint_path(directory, preset, policy, seed).unlink(missing_ok=True)
    return train_policy(preset, policy, seed, directory, resume=True, progress=progress)
