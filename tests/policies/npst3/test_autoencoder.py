import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder, load_autoencoder, save_autoencoder


def test_shapes_and_features_are_divided_by_rt():
    model = Autoencoder(channels=256, kernel=5, robot_threshold_mm=300.0).eval()
    x = torch.randn(4, 50, 3) * 100
    assert model(x).shape == (4, 50, 3)
    features = model.features(x)
    assert features.shape == (4, 256, 25)
    torch.testing.assert_close(features * 300.0, model.encode(x))
    assert model.encoder_conv.kernel_size == (5,) and model.decoder_conv.in_channels == 256


def test_save_and_load(tmp_path):
    model = Autoencoder(channels=8)
    save_autoencoder(model, tmp_path / "ae.pt", {"seed": 1})
    loaded = load_autoencoder(tmp_path / "ae.pt")
    x = torch.randn(2, 50, 3)
    torch.testing.assert_close(loaded.features(x), model.eval().features(x))
    with pytest.raises(FileNotFoundError, match="npst train-ae"):
        load_autoencoder(tmp_path / "missing.pt")
    (tmp_path / "bad.pt").write_bytes(b"not torch")
    with pytest.raises(ValueError, match="bad.pt"):
        load_autoencoder(tmp_path / "bad.pt")
