import numpy as np

from policies.npst3.evaluation.motion_targets import MotionFigures
from policies.npst3.evaluation.report import format_motion, pooled


def _figures(frozen: float) -> MotionFigures:
    return MotionFigures(1.2, "boundary", 1.4, frozen, 0.0, 1.0, 4.0, 1.0, 4.0, 20.0, 10.0, -12.0, (-13.0, -11.0))


def test_motion_table_marks_each_target():
    text = format_motion({"calm": _figures(0.7), "happy": _figures(0.1)}, "title")
    calm, happy = (next(line for line in text.splitlines() if line.startswith(s)) for s in ("calm", "happy"))
    assert "70% FAIL" in calm and calm.endswith("FAILS")
    assert "FAIL" not in happy and happy.endswith("meets") and "0.25 ok" in happy
    assert pooled(np.array([[3.0, 1.0], [0.0, 4.0]])) == 7 / 8
