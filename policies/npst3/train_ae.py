"""Train the loss network (``npst train-ae``) on the seeded human-motion corpus and optional recordings."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from tqdm import tqdm

from policies.npst3.autoencoder import Autoencoder, load_autoencoder, save_autoencoder
from policies.npst3.motion_generator import human_motion_corpus
from policies.npst3.presets import Preset

DEFAULT_AUTOENCODER_PATH = Path(__file__).resolve().parent.parent / "weights" / "autoencoder.pt"


@dataclass
class AutoencoderResult:
    model: Autoencoder
    train_loss: float  # reconstruction MSE in RT units, last epoch
    held_out_loss: float
    windows: int


def train_autoencoder(preset: Preset, seed: int = 0, extra_windows: np.ndarray | None = None,
                      epochs: int | None = None, progress: bool = True) -> AutoencoderResult:
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    corpus = human_motion_corpus(preset.ae_corpus_windows, seed, preset.window_steps, preset.robot_threshold_mm)
    if extra_windows is not None and len(extra_windows):
        corpus = np.concatenate([corpus, extra_windows])
    corpus = corpus[rng.permutation(len(corpus))]
    held_count = max(1, len(corpus) // 10)
    held, train = (torch.as_tensor(a, dtype=torch.float32) for a in (corpus[:held_count], corpus[held_count:]))
    model = Autoencoder(preset.ae_channels, preset.ae_kernel, preset.ae_dropout, preset.robot_threshold_mm)
    optimizer = torch.optim.Adam(model.parameters(), lr=preset.ae_lr)
    rt = preset.robot_threshold_mm

    def loss_of(batch: torch.Tensor) -> torch.Tensor:
        return (((model(batch) - batch) / rt) ** 2).mean()

    train_loss = float("nan")
    for _ in tqdm(range(epochs or preset.ae_epochs), desc="autoencoder", unit="epoch", disable=not progress):
        model.train()
        order = torch.randperm(len(train))
        total = 0.0
        for start in range(0, len(train), preset.ae_batch_size):
            batch = train[order[start:start + preset.ae_batch_size]]
            loss = loss_of(batch)
            optimizer.zero_grad()
            loss.backward()
            optimizer.step()
            total += loss.item() * len(batch)
        train_loss = total / len(train)
    model.eval()
    with torch.no_grad():
        held_out_loss = float(loss_of(held))
    return AutoencoderResult(model, train_loss, held_out_loss, len(corpus))


def default_loss_network_path(preset: Preset) -> Path:
    """Where a preset's loss network is by default: the shipped project one, or (``loss_network='thesis'``)
    the thesis' own as ``npst import-ae`` writes it, outside the repository."""
    from policies.npst3.keras_import import DEFAULT_IMPORT_PATH  # noqa: PLC0415

    return DEFAULT_IMPORT_PATH if preset.loss_network == "thesis" else DEFAULT_AUTOENCODER_PATH


def load_or_train_autoencoder(preset: Preset, path: str | Path | None = None, seed: int = 0,
                              progress: bool = True) -> Autoencoder:
    """The loss network from ``path`` (default: :func:`default_loss_network_path`); the project's is trained
    and saved there if missing, the thesis' must have been imported."""
    path = Path(path) if path is not None else default_loss_network_path(preset)
    if path.is_file():
        return load_autoencoder(path)
    if preset.loss_network == "thesis":
        raise FileNotFoundError(f"{path}: the thesis' loss network is not there; import it with `npst import-ae --h5 "
                                "../shared/data/npst3-original/trained-models/autoencoder.h5` (or give --autoencoder)")
    result = train_autoencoder(preset, seed, progress=progress)
    save_autoencoder(result.model, path, {"preset": preset.name, "seed": seed, "windows": result.windows,
                                          "data": "procedural human-motion corpus",
                                          "held_out_mse_rt": result.held_out_loss})
    return result.model
