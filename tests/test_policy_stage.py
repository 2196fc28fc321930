"""The policy stage with the real style worker process and the shipped weights."""

import time
from pathlib import Path

import numpy as np
import pytest

from service.config import PolicyConfig
from service.policy_stage import NO_STYLE, PolicyStage, StyleError
from service.state import EventQueue, Status
from tests.helpers import build_loop, packed

WEIGHTS = Path(__file__).resolve().parents[1] / "policies" / "weights"


def test_pass_through_and_request_validation():
    stage = PolicyStage(PolicyConfig(styles=[]), EventQueue())
    operator, velocity = np.array([0.5, 0.0, 0.4]), np.zeros(3)
    assert stage.target(operator, velocity)[0] is operator
    with pytest.raises(StyleError):
        stage.request("angry")
    with pytest.raises(StyleError):
        stage.request(strength=-0.1)
    assert stage.state.style == NO_STYLE


@pytest.mark.skipif(not (WEIGHTS / "calm.pt").exists(), reason="no shipped style weights in policies/weights")
def test_styled_targets_come_from_the_worker_and_a_dead_worker_falls_back_to_none():
    loop = build_loop()
    events = EventQueue()
    stage = PolicyStage(PolicyConfig(styles=["calm"], weights_dir=str(WEIGHTS)), events)
    loop.stage = stage
    snapshot = {"value": None}
    stage.start(lambda: snapshot["value"])
    try:
        assert stage.state.available == [NO_STYLE, "calm"]
        stage.request("calm", 1.0)
        wall = 0.0
        for _ in range(800):  # 0.8 s of simulated tracking
            loop.inbox.offer(packed([0.5, 0.05, 0.45]), "", received=wall)
            loop.tick(wall)
            wall += loop.dt
        assert loop.status == Status.TRACKING
        snapshot["value"] = loop.latest_snapshot
        deadline = time.monotonic() + 10.0
        while stage.steps < 3 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert stage.steps >= 3
        styled = stage.target(np.array([0.5, 0.05, 0.45]), np.zeros(3))[0]
        assert np.all(np.isfinite(styled)) and np.linalg.norm(styled - [0.5, 0.05, 0.45]) < 0.1
        assert set(stage.latest_step.losses) >= {"content", "style"}

        stage._worker._process.kill()
        deadline = time.monotonic() + 10.0
        while stage.state.available != [NO_STYLE] and time.monotonic() < deadline:
            time.sleep(0.05)
        assert stage.state.available == [NO_STYLE] and stage.state.style == NO_STYLE
        assert any("worker died" in e.message for e in events.drain())
    finally:
        stage.stop()
