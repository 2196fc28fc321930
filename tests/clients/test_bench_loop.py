"""`npst bench loop`'s baselines: the real core (Ruckig, IK, MuJoCo) in a process of its own."""

from clients.bench import core_baseline
from service.config import DaemonConfig


def test_the_core_runs_back_to_back_unpaced_and_at_the_loop_rate_paced():
    config = DaemonConfig()
    seconds, rate = 0.5, config.control.physics_rate_hz
    unpaced = core_baseline(config, seconds)
    paced = core_baseline(config, seconds, paced=True)
    assert len(paced) <= seconds * rate + 2  # the clock never lets it run ahead of the deadlines
    assert len(paced) >= 0.5 * seconds * rate
    assert len(unpaced) > len(paced)  # a core iteration takes well under a period
    assert (paced > 0).all() and paced.sum() < 0.8 * seconds  # the wait is not counted
