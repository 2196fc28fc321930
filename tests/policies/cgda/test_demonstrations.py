from pathlib import Path

import numpy as np
import pytest

from policies.cgda.demonstrations import DemonstrationsMissing, load_demonstrations, read_stream
from policies.cgda.generalization import generalize
from tests.helpers import SHARED_DATA

DATA = SHARED_DATA / "cgda-icra2018"


def _write(folder: Path, name: str, rows: list[list[float]]) -> None:
    folder.mkdir(parents=True, exist_ok=True)
    (folder / name).write_text("\n".join(" ".join(f"{v:.6f}" for v in row) for row in rows) + "\n")


def test_loader_reads_the_format_sorted_and_relative_in_time(tmp_path):
    stream = tmp_path / "paint" / "paintSquaresOnScreen"
    _write(stream, "reduced-data-2.csv", [[-1, 1000.0, 0.0], [-1, 1010.0, 50.0], [-1, 1020.0, 100.0]])
    _write(stream, "reduced-data-10.csv", [[-1, 5.5, 0.0], [-1, 5.0, 0.0], [-1, 5.5, 1.0], [-1, 25.0, 100.0]])
    demos = load_demonstrations(tmp_path, "paint")
    assert [d.name.split("/")[-1] for d in demos] == ["reduced-data-2.csv", "reduced-data-10.csv"]
    assert np.allclose(demos[0].times, [0.0, 10.0, 20.0])
    assert np.allclose(demos[1].times, [0.0, 0.5, 20.0])  # sorted, a repeated timestamp dropped
    times, values = read_stream(stream / "reduced-data-2.csv")
    assert values.shape == (3, 1) and times[0] == 1000.0
    arm = tmp_path / "paint" / "teo" / "rightArm"
    _write(arm, "reduced-data-1.csv", [[-1, 0.0, 0.1, 0.2, 0.3, 0, 0, 1, 10], [-1, 1.0, 0.1, 0.2, 0.4, 0, 0, 1, 10]])
    assert load_demonstrations(tmp_path, "paint", "teo/rightArm", columns=[0, 1, 2])[0].values.shape == (2, 3)


def test_missing_folders_raise_a_clear_error(tmp_path):
    with pytest.raises(DemonstrationsMissing, match="no demonstrations"):
        load_demonstrations(tmp_path, "paint")


@pytest.mark.skipif(not DATA.is_dir(), reason=f"the cgda-icra2018 demonstrations are not at {DATA}")
def test_generalization_of_the_real_paint_demonstrations_gives_the_thesis_goal_count():
    demos = load_demonstrations(DATA, "paint")
    assert len(demos) == 4
    action = generalize(demos)
    assert action.n == 13  # the thesis: D_time = 130.2 s, T_min = 10 s, n = 13
    assert abs(action.d_time - 130.2) < 5.0
    assert np.all(np.diff(action.goals[:, 0]) >= -1e-9)  # the painted percentage only grows
