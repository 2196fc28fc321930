"""The loss network: a 1-D convolutional autoencoder over (50, 3) trajectories in millimetres.

Encoder: Conv1d(3 -> C, kernel k, same padding) + ReLU, max-pool 2, dropout.
Decoder: upsample 2, Conv1d(C -> 3, kernel k, same padding).
Its features (the pooled encoder output, 25 x C, divided by RT) define the content and style losses.
"""

from __future__ import annotations

from pathlib import Path

import torch
from torch import nn


class Autoencoder(nn.Module):
    def __init__(self, channels: int = 256, kernel: int = 5, dropout: float = 0.2,
                 robot_threshold_mm: float = 300.0) -> None:
        super().__init__()
        self.robot_threshold_mm = float(robot_threshold_mm)
        self.encoder_conv = nn.Conv1d(3, channels, kernel, padding="same")
        self.pool = nn.MaxPool1d(2)
        self.dropout = nn.Dropout(dropout)
        self.upsample = nn.Upsample(scale_factor=2)
        self.decoder_conv = nn.Conv1d(channels, 3, kernel, padding="same")

    def encode(self, trajectories_mm: torch.Tensor) -> torch.Tensor:
        """(B, T, 3) mm -> (B, C, T/2) pooled activations."""
        return self.pool(torch.relu(self.encoder_conv(trajectories_mm.transpose(1, 2))))

    def features(self, trajectories_mm: torch.Tensor) -> torch.Tensor:
        """The loss-network features: pooled encoder output divided by RT, (B, C, T/2)."""
        return self.encode(trajectories_mm) / self.robot_threshold_mm

    def forward(self, trajectories_mm: torch.Tensor) -> torch.Tensor:
        """Reconstruction, (B, T, 3) mm."""
        hidden = self.dropout(self.encode(trajectories_mm))
        return self.decoder_conv(self.upsample(hidden)).transpose(1, 2)

    def config(self) -> dict:
        return {"channels": self.encoder_conv.out_channels, "kernel": self.encoder_conv.kernel_size[0],
                "dropout": self.dropout.p, "robot_threshold_mm": self.robot_threshold_mm}


def save_autoencoder(model: Autoencoder, path: str | Path, metadata: dict | None = None) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save({"format": "npst3-autoencoder/1", "config": model.config(), "state": model.state_dict(),
                "metadata": metadata or {}}, path)


def autoencoder_from_bundle(bundle: dict, source: str = "<memory>") -> Autoencoder:
    if not isinstance(bundle, dict) or bundle.get("format") != "npst3-autoencoder/1":
        raise ValueError(f"{source}: not an NPST3 autoencoder file")
    model = Autoencoder(**bundle["config"])
    model.load_state_dict(bundle["state"])
    return model.eval()


def load_autoencoder(path: str | Path) -> Autoencoder:
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no autoencoder weights (train them with `npst train-ae`)")
    try:
        bundle = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as error:  # noqa: BLE001 - torch raises many kinds for corrupt files
        raise ValueError(f"{path}: unreadable autoencoder file ({error})") from None
    return autoencoder_from_bundle(bundle, str(path))
