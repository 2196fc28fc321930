import json

import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.autoencoder import Autoencoder
from policies.npst3.networks import Actor
from policies.npst3.policy_file import PolicyFileError, load_policy, save_policy
from policies.npst3.presets import CPU, THESIS


def test_round_trip_with_info(tmp_path):
    actor = Actor(CPU).eval()
    path = save_policy(tmp_path / "calm.pt", actor, CPU, "calm", Autoencoder(channels=8), {"seed": 2})
    loaded = load_policy(path)
    x = torch.randn(2, 50, 3)
    torch.testing.assert_close(loaded(x, x), actor(x, x))
    assert loaded.info["style"] == "calm" and loaded.info["preset"] == CPU and not loaded.training
    meta = json.loads(path.with_suffix(".json").read_text())
    assert meta == {"style": "calm", "preset": "cpu", "storage": "float32", "seed": 2}


def test_thesis_actor_fits_15_mb_as_float16(tmp_path):
    path = save_policy(tmp_path / "angry.pt", Actor(THESIS), THESIS, "angry", Autoencoder(channels=8), {})
    assert path.stat().st_size <= 15 * 1024 * 1024
    assert json.loads(path.with_suffix(".json").read_text())["storage"] == "float16"
    assert load_policy(path).output.weight.dtype == torch.float32


def test_missing_and_malformed_files_are_named(tmp_path):
    with pytest.raises(PolicyFileError, match="sad.pt: policy weights file is missing"):
        load_policy(tmp_path / "sad.pt")
    (tmp_path / "happy.pt").write_bytes(b"garbage")
    with pytest.raises(PolicyFileError, match="happy.pt: policy weights file is malformed"):
        load_policy(tmp_path / "happy.pt")
    torch.save({"format": "something-else"}, tmp_path / "calm.pt")
    with pytest.raises(PolicyFileError, match="calm.pt"):
        load_policy(tmp_path / "calm.pt")
