
import numpy as np
import pytest
import torch

torch.set_num_threads(1)  # shared CI cores: no thread oversubscription

from policies.npst3.motion_generator import STYLES
from policies.npst3.presets import CPU
from policies.npst3.style_data import find_take, load_style_file, load_style_set, style_set
from tests.helpers import SHARED_DATA

TAKES = SHARED_DATA / "npst3-styles"


def test_procedural_set_without_data():
    data = style_set(None, CPU)
    assert set(data) == set(STYLES)
    for style in data.values():
        assert style.windows.shape[1:] == (50, 3) and np.abs(style.windows).max() <= 300 + 1e-9
        np.testing.assert_allclose(style.windows[:, 0], 0.0)
        assert "procedural" in style.source


def test_user_file_scaled_on_its_own(tmp_path):
    t = np.arange(0, 12, 0.02)
    path = tmp_path / "demo.csv"
    rows = ["t,x,y,z"] + [f"{ti},{np.sin(ti)},{0.5 * np.cos(ti)},0" for ti in t]
    path.write_text("\n".join(rows))
    data = load_style_file(path, CPU, "proud")
    assert data.style == "proud" and len(data.windows) > 5
    assert np.abs(data.windows).max() == pytest.approx(300.0)  # 1 m amplitude scaled down to RT
    with pytest.raises(FileNotFoundError, match="no take for style"):
        find_take(tmp_path, "angry")


@pytest.mark.skipif(not TAKES.is_dir(), reason=f"thesis style takes not present at {TAKES}")
def test_thesis_takes_share_one_scale():
    data = load_style_set(TAKES, CPU)
    largest = max(np.abs(d.windows).max() for d in data.values())
    assert largest == pytest.approx(300.0)
    assert all(len(d.windows) > 20 for d in data.values())
    assert "3-angry.log" in data["angry"].source


def test_every_tenth_sample_and_one_fixed_cut(tmp_path):
    import dataclasses

    from policies.npst3.presets import THESIS
    from policies.npst3.style_data import training_windows

    t = np.concatenate([np.arange(0, 8, 0.01), 12 + np.arange(0, 8, 0.01)])  # a 4 s gap the original ignored
    path = tmp_path / "demo.csv"
    path.write_text("t,x,y,z\n" + "\n".join(f"{ti},{0.1 * ti},0,0" for ti in t))
    tenth = load_style_file(path, dataclasses.replace(THESIS, style_window_stride=50), "proud")
    resampled = load_style_file(path, dataclasses.replace(CPU, style_window_stride=50), "proud")
    assert len(tenth.windows) == len(t) // 10 // 50 == 3  # every 10th row, across the gap
    assert len(resampled.windows) == 2  # 10 Hz on the timestamps, split at the gap
    np.testing.assert_allclose(np.diff(tenth.windows[0, :, 0]), tenth.windows[0, 1, 0])  # evenly spaced rows
    assert training_windows(tenth, THESIS).shape == (1, 50, 3)
    np.testing.assert_array_equal(training_windows(tenth, THESIS)[0], tenth.windows[0])
    assert training_windows(tenth, CPU) is tenth.windows
    with pytest.raises(ValueError, match="style_cut 9"):
        training_windows(tenth, dataclasses.replace(THESIS, style_cut=9))
