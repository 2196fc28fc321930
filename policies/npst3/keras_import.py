"""The thesis' own trained loss network, read from its Keras 2 HDF5 file into the project's Autoencoder.

The original ``autoencoders/conv_AE.py`` saved Conv1D(3 -> 256, kernel 5, 'same', ReLU), MaxPooling1D(2),
Dropout(0.2), then UpSampling1D(2) and Conv1D(256 -> 3, kernel 5, 'same', linear): the same layers as
:class:`policies.npst3.autoencoder.Autoencoder`. Keras stores a Conv1D kernel as (width, in, out) and
computes a cross-correlation, as torch does; torch's Conv1d weight is (out, in, width).

``h5py`` is an optional dependency (``pip install npst-teleop[thesis]``), needed only here.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import torch

from policies.npst3.autoencoder import Autoencoder

ENCODER_KERNEL = "model_weights/conv1d/conv1d/kernel:0"
ENCODER_BIAS = "model_weights/conv1d/conv1d/bias:0"
DECODER_KERNEL = "model_weights/conv1d_1/conv1d_1/kernel:0"
DECODER_BIAS = "model_weights/conv1d_1/conv1d_1/bias:0"
DEFAULT_IMPORT_PATH = Path.home() / ".cache" / "npst" / "thesis-autoencoder.pt"


def _h5py():
    try:
        import h5py  # noqa: PLC0415 - optional, only for this import
    except ImportError:
        raise RuntimeError("reading Keras HDF5 files needs h5py: pip install 'npst-teleop[thesis]' (or h5py)") from None
    return h5py


def read_keras_arrays(path: str | Path) -> dict[str, np.ndarray]:
    """The encoder's (and, where the file has it, the decoder's) kernel and bias, as Keras stored them."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such Keras HDF5 file")
    h5py = _h5py()
    try:
        with h5py.File(path, "r") as f:
            arrays = {name: np.asarray(f[name]) for name in (ENCODER_KERNEL, ENCODER_BIAS, DECODER_KERNEL, DECODER_BIAS)
                      if name in f}
    except OSError as error:
        raise ValueError(f"{path}: not an HDF5 file ({error})") from None
    if ENCODER_KERNEL not in arrays or ENCODER_BIAS not in arrays:
        raise ValueError(f"{path}: no encoder weights at {ENCODER_KERNEL} (expected the thesis' autoencoder.h5 "
                         "or encoder.h5)")
    kernel = arrays[ENCODER_KERNEL]
    if kernel.ndim != 3 or kernel.shape[1] != 3 or arrays[ENCODER_BIAS].shape != (kernel.shape[2],):
        raise ValueError(f"{path}: encoder kernel {kernel.shape} is not (width, 3, channels)")
    return arrays


def _torch_conv_weight(keras_kernel: np.ndarray) -> torch.Tensor:
    return torch.as_tensor(np.ascontiguousarray(keras_kernel.transpose(2, 1, 0)), dtype=torch.float32)


def autoencoder_from_keras(path: str | Path, robot_threshold_mm: float = 300.0) -> Autoencoder:
    """An Autoencoder holding the file's weights (a file without the decoder leaves it at its initialisation)."""
    arrays = read_keras_arrays(path)
    width, _, channels = arrays[ENCODER_KERNEL].shape
    model = Autoencoder(channels=channels, kernel=width, robot_threshold_mm=robot_threshold_mm)
    assert model.encoder_conv.bias is not None and model.decoder_conv.bias is not None  # Autoencoder's have biases
    with torch.no_grad():
        model.encoder_conv.weight.copy_(_torch_conv_weight(arrays[ENCODER_KERNEL]))
        model.encoder_conv.bias.copy_(torch.as_tensor(arrays[ENCODER_BIAS]))
        if DECODER_KERNEL in arrays:
            model.decoder_conv.weight.copy_(_torch_conv_weight(arrays[DECODER_KERNEL]))
            model.decoder_conv.bias.copy_(torch.as_tensor(arrays[DECODER_BIAS]))
    return model.eval()


def import_metadata(path: str | Path) -> dict:
    path = Path(path)
    return {"data": f"Keras HDF5 {path.name} (sha256 {hashlib.sha256(path.read_bytes()).hexdigest()[:16]})",
            "source": str(path.resolve()), "has_decoder": DECODER_KERNEL in read_keras_arrays(path)}
