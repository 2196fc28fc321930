"""A fixed-size ring buffer of transitions, stored as float32 numpy arrays."""

from __future__ import annotations

import numpy as np
import torch


class ReplayBuffer:
    FIELDS = ("content", "generated", "action", "reward", "next_content", "next_generated", "done")

    def __init__(self, capacity: int, window_steps: int) -> None:
        self.capacity = capacity
        window = (capacity, window_steps, 3)
        self.content = np.zeros(window, np.float32)
        self.generated = np.zeros(window, np.float32)
        self.action = np.zeros((capacity, 3), np.float32)
        self.reward = np.zeros(capacity, np.float32)
        self.next_content = np.zeros(window, np.float32)
        self.next_generated = np.zeros(window, np.float32)
        self.done = np.zeros(capacity, np.float32)
        self.position = 0
        self.size = 0

    def add(self, obs, action, reward: float, next_obs, done: bool) -> None:
        i = self.position
        self.content[i], self.generated[i] = obs
        self.action[i], self.reward[i] = action, reward
        self.next_content[i], self.next_generated[i] = next_obs
        self.done[i] = float(done)
        self.position = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int, rng: np.random.Generator, device: torch.device | str = "cpu") -> dict[str, torch.Tensor]:
        index = rng.integers(0, self.size, size=batch_size)
        return {name: torch.as_tensor(getattr(self, name)[index], device=device) for name in self.FIELDS}

    def state_dict(self) -> dict:
        return {"position": self.position, "size": self.size,
                **{name: getattr(self, name)[:self.size].copy() for name in self.FIELDS}}

    def load_state_dict(self, state: dict) -> None:
        self.position, self.size = int(state["position"]), int(state["size"])
        for name in self.FIELDS:
            getattr(self, name)[:self.size] = state[name]
