import dataclasses

import numpy as np
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.presets import CPU
from policies.npst3.train_ae import load_or_train_autoencoder, train_autoencoder

TINY = dataclasses.replace(CPU, ae_channels=16, ae_corpus_windows=200, ae_epochs=3)


def test_training_reduces_reconstruction_error_and_is_seeded():
    torch.set_num_threads(1)
    short = train_autoencoder(TINY, seed=0, epochs=1, progress=False)
    longer = train_autoencoder(TINY, seed=0, epochs=6, progress=False)
    assert longer.held_out_loss < short.held_out_loss
    again = train_autoencoder(TINY, seed=0, epochs=1, progress=False)
    assert again.held_out_loss == short.held_out_loss


def test_extra_windows_are_used_and_missing_file_is_trained(tmp_path):
    extra = np.zeros((10, 50, 3))
    assert train_autoencoder(TINY, 0, extra, epochs=1, progress=False).windows == 210
    path = tmp_path / "ae.pt"
    model = load_or_train_autoencoder(TINY, path, progress=False)
    assert path.is_file() and model.encoder_conv.out_channels == 16


def test_the_thesis_preset_asks_for_the_imported_network(tmp_path):
    import pytest

    from policies.npst3.keras_import import DEFAULT_IMPORT_PATH
    from policies.npst3.presets import THESIS
    from policies.npst3.train_ae import DEFAULT_AUTOENCODER_PATH, default_loss_network_path

    assert default_loss_network_path(THESIS) == DEFAULT_IMPORT_PATH
    assert default_loss_network_path(TINY) == DEFAULT_AUTOENCODER_PATH
    with pytest.raises(FileNotFoundError, match="npst import-ae"):
        load_or_train_autoencoder(THESIS, tmp_path / "absent.pt", progress=False)
    assert not (tmp_path / "absent.pt").exists()  # nothing trained in its place
