
import numpy as np
import pytest
import torch

from policies.npst3.evaluation.controls import OperatorControl, make_control
from policies.npst3.evaluation.rollout import roll_out
from policies.npst3.networks import Actor
from policies.npst3.online import OnlineStyleTransfer
from policies.npst3.policy_file import load_policy
from policies.npst3.presets import CPU
from tests.helpers import REPO

WEIGHTS = REPO / "policies" / "weights"


def _line(steps: int, speed_mm: float = 4.0) -> np.ndarray:
    return np.outer(np.arange(steps, dtype=np.float64), np.array([0.6, 0.0, 0.8]) * speed_mm)


def test_ideal_tracking_executes_the_targets():
    rollout = roll_out(OperatorControl(), _line(30), "ideal")
    np.testing.assert_allclose(rollout.executed_mm, rollout.operator_mm, atol=1e-9)
    assert not rollout.window_starts.any() and rollout.step_seconds.shape == (29,)
    half = roll_out(make_control("oscillator", 20.0, seed=1), _line(30), "ideal", strength=0.5)
    full = roll_out(make_control("oscillator", 20.0, seed=1), _line(30), "ideal")
    np.testing.assert_allclose(half.executed_mm - half.operator_mm, 0.5 * (full.executed_mm - full.operator_mm),
                               atol=1e-9)
    with pytest.raises(ValueError, match="rollout mode"):
        roll_out(OperatorControl(), _line(30), "teleport")
    with pytest.raises(ValueError, match="T >= 2"):
        roll_out(OperatorControl(), _line(1), "ideal")


def test_the_smoother_and_the_simulated_panda_follow_the_operator_with_a_lag():
    smoothed = roll_out(OperatorControl(), _line(30), "smoother")
    lag = np.linalg.norm(smoothed.executed_mm - smoothed.operator_mm, axis=1)
    assert lag[-1] < 2.0 and 0.0 < lag[1:].max() < 10.0  # jerk-limited start, then on the line
    executed = roll_out(OperatorControl(), _line(20), "daemon")
    error = np.linalg.norm(executed.executed_mm - executed.operator_mm, axis=1)
    assert error[-1] < 5.0 and error.max() < 15.0
    assert not np.allclose(executed.executed_mm, smoothed.executed_mm[:20])  # the arm is not the set-point


def _assert_runs_online_within_its_offset_limit(policy: Actor) -> np.ndarray:
    """Roll a policy out on a line; return the steps where its windows started."""
    rollout = roll_out(OnlineStyleTransfer(policy), _line(110), "ideal")
    assert rollout.window_steps_in.max() >= 40
    offset = np.abs(rollout.executed_mm - rollout.operator_mm)
    assert offset.max() <= max(policy.offset_limits_mm) + 1e-6
    return np.flatnonzero(rollout.window_starts)


def test_a_shipped_policy_runs_online_and_records_its_window_starts():
    torch.set_num_threads(1)
    policy = load_policy(WEIGHTS / "calm.pt")
    starts = _assert_runs_online_within_its_offset_limit(policy)
    if OnlineStyleTransfer(policy).sliding:
        assert starts.tolist() == [1]  # a sliding window opens once and never restarts
    else:
        assert len(starts) >= 2


def test_a_restarting_policy_records_a_window_start_every_window():
    torch.manual_seed(0)
    actor = Actor(CPU).eval()  # an untrained real actor: only the window bookkeeping is under test
    actor.info = {"style": "calm", "preset": CPU}
    starts = _assert_runs_online_within_its_offset_limit(actor)
    assert starts[0] == 1 and len(starts) >= 2 and np.all(np.diff(starts) == starts[1] - starts[0])
