import numpy as np

from clients.review import read_recording
from policies.npst3.evaluation.controls import make_control
from policies.npst3.evaluation.evaluate import run_shapes
from policies.npst3.evaluation.recording import record_evaluation, take_trajectory
from policies.npst3.evaluation.shapes import evaluation_shapes


def test_take_trajectory_joins_windows_that_share_no_sample():
    take = np.cumsum(np.random.default_rng(0).normal(size=(200, 3)), axis=0)
    windows = np.stack([take[s:s + 50] - take[s] for s in range(0, 151, 5)])
    joined = take_trajectory(windows, window_stride=5, samples=120)
    assert joined.shape == (120, 3)
    np.testing.assert_allclose(joined[:50], take[:50] - take[0])
    np.testing.assert_allclose(np.diff(joined[50:100], axis=0), np.diff(take[50:100], axis=0))


def test_recording_puts_content_generated_and_take_side_by_side(tmp_path):
    shapes = dict(list(evaluation_shapes(50).items())[:2])
    runs = {"calm": run_shapes(lambda i: make_control("oscillator", 17.0, i), shapes, "ideal"),
            "angry": run_shapes(lambda i: make_control("jitter", 17.0, i), shapes, "ideal")}
    takes = {s: np.cumsum(np.ones((12, 50, 3)), axis=1) for s in runs}
    path = record_evaluation(tmp_path / "eval.rrd", list(shapes), runs, takes, window_stride=5)
    recording = read_recording(path)
    for shape in shapes:
        for style in runs:
            for part in ("content", "generated", "take"):
                assert len(recording.values(f"eval/{shape}/{style}/{part}/speed_mm")) == 49
    content = recording.values("eval/line/calm/content/speed_mm")
    np.testing.assert_allclose(content, np.linalg.norm(np.diff(shapes["line"], axis=0), axis=1), rtol=1e-5)
    generated = recording.values("eval/line/angry/generated/speed_mm")
    assert not np.allclose(generated, content)
    np.testing.assert_allclose(recording.values("eval/sine/calm/take/speed_mm"), np.sqrt(3), rtol=1e-5)
