"""The shipped policy file: ``<style>.pt`` (actor weights, preset, loss network) and ``<style>.json``."""

from __future__ import annotations

import json
from pathlib import Path

import torch

from policies.npst3.autoencoder import Autoencoder, autoencoder_from_bundle
from policies.npst3.networks import Actor
from policies.npst3.presets import Preset, preset_from_dict, preset_to_dict

FORMAT = "npst3-policy/1"
MAX_FILE_BYTES = 15 * 1024 * 1024


class PolicyFileError(ValueError):
    """A policy weights file is missing or malformed; the message names the file."""


def save_policy(path: str | Path, actor: Actor, preset: Preset, style: str, loss_network: Autoencoder,
                metadata: dict) -> Path:
    """Write ``path`` (.pt) and its ``.json`` metadata. Float16 storage if float32 would exceed 15 MB."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu().clone() for k, v in actor.state_dict().items()}
    bytes_needed = sum(v.numel() * v.element_size() for v in state.values())
    storage = "float32"
    if bytes_needed > MAX_FILE_BYTES * 0.95:
        state = {k: v.half() if v.is_floating_point() else v for k, v in state.items()}
        storage = "float16"
    bundle = {"format": FORMAT, "style": style, "preset": preset_to_dict(preset), "actor": state,
              "storage": storage, "loss_network": {"format": "npst3-autoencoder/1", "config": loss_network.config(),
                                                   "state": loss_network.state_dict()}}
    tmp = path.with_suffix(".pt.tmp")
    torch.save(bundle, tmp)
    tmp.replace(path)
    meta = {"style": style, "preset": preset.name, "storage": storage, **metadata}
    path.with_suffix(".json").write_text(json.dumps(meta, indent=2, sort_keys=True) + "\n")
    return path


def load_policy(path: str | Path, device: str | torch.device = "cpu") -> Actor:
    """An actor in eval mode; ``actor.info`` holds its style, preset and loss network."""
    path = Path(path)
    if not path.is_file():
        raise PolicyFileError(f"{path}: policy weights file is missing (train it with `npst train --style {path.stem}`)")
    try:
        bundle = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as error:  # noqa: BLE001 - corrupt files raise many kinds
        raise PolicyFileError(f"{path}: policy weights file is malformed ({type(error).__name__}: {error})") from None
    if not isinstance(bundle, dict) or bundle.get("format") != FORMAT:
        raise PolicyFileError(f"{path}: policy weights file is malformed (not an {FORMAT} file)")
    try:
        preset = preset_from_dict(bundle["preset"])
        actor = Actor(preset)
        actor.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in bundle["actor"].items()})
        loss_network = autoencoder_from_bundle(bundle["loss_network"], str(path))
    except (KeyError, TypeError, RuntimeError, ValueError) as error:
        raise PolicyFileError(f"{path}: policy weights file is malformed ({type(error).__name__}: {error})") from None
    actor = actor.to(device).eval()
    actor.info = {"style": bundle["style"], "preset": preset, "loss_network": loss_network, "path": str(path)}
    return actor
