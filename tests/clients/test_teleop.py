import numpy as np
import pytest

from clients.teleop import SHAPES, ShapeSpec, file_trajectory, shape_trajectory


@pytest.mark.parametrize("shape", SHAPES)
def test_shapes_are_closed_loops_at_about_the_requested_speed(shape):
    spec = ShapeSpec(center=(0.5, 0.0, 0.45), size=0.1, speed=0.2)
    trajectory = shape_trajectory(shape, spec)
    times = np.arange(0.0, 10.0, 0.01)
    points = np.array([trajectory(t) for t in times])
    assert np.all(np.abs(points - spec.center) <= spec.size + 1e-9)
    speed = np.linalg.norm(np.diff(points, axis=0), axis=1) / 0.01
    assert 0.1 < np.median(speed) < 0.3


def test_unknown_shape():
    with pytest.raises(ValueError, match="unknown shape"):
        shape_trajectory("spiral", ShapeSpec())


def test_csv_trajectory_with_and_without_time(tmp_path):
    timed = tmp_path / "timed.csv"
    timed.write_text("t,x,y,z\n0,0.5,0,0.4\n1,0.6,0,0.4\n2,0.6,0.1,0.4\n")
    trajectory = file_trajectory(timed, 50.0)
    assert np.allclose(trajectory(0.5), [0.55, 0.0, 0.4])
    plain = tmp_path / "plain.csv"
    plain.write_text("0.5,0,0.4\n0.6,0,0.4\n")
    assert np.allclose(file_trajectory(plain, 10.0)(0.05), [0.55, 0.0, 0.4])
    bad = tmp_path / "bad.csv"
    bad.write_text("0.5,0\n")
    with pytest.raises(ValueError):
        file_trajectory(bad, 10.0)
