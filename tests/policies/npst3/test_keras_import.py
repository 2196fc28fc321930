"""The thesis' Keras loss network imported into torch, checked against a forward pass by hand in numpy."""

import argparse
from pathlib import Path

import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from clients.commands import import_ae
from policies.npst3.autoencoder import load_autoencoder
from policies.npst3.keras_import import ENCODER_BIAS, ENCODER_KERNEL, autoencoder_from_keras, read_keras_arrays
from tests.helpers import SHARED_DATA
from tests.npst3_reference import features as numpy_features

h5py = pytest.importorskip("h5py", reason="h5py (the [thesis] extra) is not installed: the Keras import is untested")
TRAINED = SHARED_DATA / "npst3-original" / "trained-models"


def _window(seed: int = 0) -> np.ndarray:
    window = np.cumsum(np.random.default_rng(seed).normal(scale=5.0, size=(50, 3)), axis=0)
    return window - window[0]


def _check_against_numpy(path: Path) -> None:
    arrays = read_keras_arrays(path)
    model = autoencoder_from_keras(path)
    window = _window()
    expected = numpy_features(window, arrays[ENCODER_KERNEL].astype(np.float64), arrays[ENCODER_BIAS], 300.0).T
    got = model.features(torch.as_tensor(window, dtype=torch.float32)[None])[0].detach().numpy()
    np.testing.assert_allclose(got, expected, rtol=1e-4, atol=1e-6)


def test_a_written_keras_file_imports_like_the_numpy_forward_pass(tmp_path):
    rng = np.random.default_rng(1)
    path = tmp_path / "encoder.h5"
    with h5py.File(path, "w") as f:  # the layout the thesis' Keras 2 code writes (data README)
        f[ENCODER_KERNEL] = rng.normal(scale=0.1, size=(5, 3, 16)).astype(np.float32)
        f[ENCODER_BIAS] = rng.normal(scale=0.1, size=16).astype(np.float32)
    _check_against_numpy(path)
    assert autoencoder_from_keras(path).encoder_conv.out_channels == 16


def test_bad_files_are_refused_with_their_name(tmp_path):
    with pytest.raises(FileNotFoundError, match="missing.h5"):
        read_keras_arrays(tmp_path / "missing.h5")
    (tmp_path / "text.h5").write_text("not hdf5")
    with pytest.raises(ValueError, match="not an HDF5 file"):
        read_keras_arrays(tmp_path / "text.h5")
    with h5py.File(tmp_path / "other.h5", "w") as f:
        f["model_weights/dense/dense/kernel:0"] = np.zeros((3, 3), np.float32)
    with pytest.raises(ValueError, match="no encoder weights"):
        read_keras_arrays(tmp_path / "other.h5")


@pytest.mark.skipif(not TRAINED.is_dir(), reason=f"{TRAINED} is absent: the thesis' trained loss network is untested")
def test_the_thesis_encoder_matches_the_numpy_forward_pass_and_the_command_writes_it(tmp_path, capsys, caplog):
    for name in ("encoder.h5", "autoencoder.h5"):
        _check_against_numpy(TRAINED / name)
    parser = argparse.ArgumentParser()
    import_ae.register(parser.add_subparsers())
    args = parser.parse_args(["import-ae", "--h5", str(TRAINED / "autoencoder.h5"), "--out", str(tmp_path / "ae.pt")])
    assert args.handler(args) == 0 and "decoder imported" in capsys.readouterr().out
    loaded = load_autoencoder(tmp_path / "ae.pt")
    x = torch.as_tensor(_window(2), dtype=torch.float32)[None]
    torch.testing.assert_close(loaded.features(x), autoencoder_from_keras(TRAINED / "autoencoder.h5").features(x))
    # the decoder came along: the thesis' network reconstructs a smooth window far better than chance
    with torch.no_grad():
        assert float(((loaded(x) - x) ** 2).mean()) < 0.1 * float((x ** 2).mean())
    args = parser.parse_args(["import-ae", "--h5", str(tmp_path / "none.h5"), "--out", str(tmp_path / "x.pt")])
    assert args.handler(args) == 2 and "none.h5" in caplog.text and not (tmp_path / "x.pt").exists()
