"""The policy stage with the real style worker process and the shipped weights."""

import dataclasses
import time

import numpy as np
import pytest

from service.config import PolicyConfig
from service.events import EventQueue
from service.teleop.state import Status
from service.teleop.style_messages import StepFailed, StepLosses, StepReply
from service.teleop.style_stage import NO_STYLE, PolicyStage, StyleError
from tests.helpers import REPO, build_loop, packed

WEIGHTS = REPO / "policies" / "weights"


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


def test_policy_targets_that_are_not_finite_or_far_off_are_refused():
    from service.teleop.style_stage import check_policy_target

    operator = [0.5, 0.0, 0.4]
    assert check_policy_target(np.array([0.51, 0.0, 0.4]), operator, 0.1) is None
    assert "finite" in check_policy_target(np.array([np.nan, 0.0, 0.4]), operator, 0.1)
    assert "mm from the operator" in check_policy_target(np.array([0.7, 0.0, 0.4]), operator, 0.1)


def _tracking_loop_with(stage):
    loop = build_loop()
    loop.stage = stage
    wall = 0.0
    for _ in range(300):
        loop.inbox.offer(packed([0.5, 0.05, 0.45]), "", received=wall)
        loop.tick(wall)
        wall += loop.dt
    return loop


@pytest.mark.skipif(not (WEIGHTS / "calm.pt").exists(), reason="no shipped style weights in policies/weights")
def test_late_worker_replies_are_dropped_and_far_targets_fall_back_to_the_operator():
    events = EventQueue()
    # a policy may offset up to ~30 mm; with 0.5 mm allowed every styled target is refused
    stage = PolicyStage(PolicyConfig(styles=["calm"], weights_dir=str(WEIGHTS), max_offset_m=0.001), events)
    snapshot = {"value": None}
    stage.start(lambda: snapshot["value"])
    try:
        worker = stage._worker
        operator, robot = [0.5, 0.05, 0.45], [0.5, 0.06, 0.45]
        assert worker.step("calm", operator, robot, True, timeout=1e-6) is None  # answered too late
        reply = worker.step("calm", operator, robot, False, timeout=5.0)
        # the late answer and its losses were dropped, not taken for this request's
        assert isinstance(reply, StepReply) and worker.late_replies == 2
        losses = worker.await_reply(reply.request_id, StepLosses, timeout=5.0)
        assert isinstance(losses, StepLosses) and losses.request_id == reply.request_id
        assert set(losses.losses) >= {"content", "style"}

        loop = _tracking_loop_with(stage)
        stage.request("calm", 1.0)
        snapshot["value"] = loop.latest_snapshot
        deadline = time.monotonic() + 10.0
        while stage.fallbacks < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert stage.fallbacks >= 2 and stage.steps == 0
        operator_target = np.array([0.5, 0.05, 0.45])
        assert stage.target(operator_target, np.zeros(3))[0] is operator_target
        assert any(e.kind == "policy_fallback" for e in events.drain())
    finally:
        stage.stop()


@pytest.mark.skipif(not (WEIGHTS / "calm.pt").exists(), reason="no shipped style weights in policies/weights")
def test_a_failing_policy_step_reports_the_workers_traceback_and_the_worker_goes_on():
    events = EventQueue()
    stage = PolicyStage(PolicyConfig(styles=["calm"], weights_dir=str(WEIGHTS)), events)
    snapshot = {"value": None}
    stage.start(lambda: snapshot["value"])
    try:
        worker = stage._worker
        failed = worker.step("not-loaded", [0.5, 0.05, 0.45], [0.5, 0.06, 0.45], True, timeout=5.0)
        assert isinstance(failed, StepFailed) and failed.request_id == worker._request_id
        assert "KeyError" in failed.error and "Traceback" in failed.traceback and "style_worker.py" in failed.traceback

        loop = _tracking_loop_with(stage)
        stage.request("calm", 1.0)
        # two coordinates instead of three: the policy raises in the worker, whose traceback must reach the event
        snapshot["value"] = dataclasses.replace(loop.latest_snapshot, operator_target=[0.5, 0.05])
        deadline = time.monotonic() + 10.0
        errors = []
        while not errors and time.monotonic() < deadline:
            time.sleep(0.05)
            errors = [e for e in events.drain() if e.kind == "error" and "step failed" in e.message]
        assert errors and errors[0].data["style"] == "calm" and "Traceback" in errors[0].data["detail"]
        assert stage.steps == 0 and stage.state.available == [NO_STYLE, "calm"]  # styles stay on

        snapshot["value"] = loop.latest_snapshot  # a good request again: the same worker answers it
        deadline = time.monotonic() + 10.0
        while stage.steps < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert stage.steps >= 1
    finally:
        stage.stop()


def _worker_targets(weights_dir, intent_seed):
    stage = PolicyStage(PolicyConfig(styles=["calm"], weights_dir=str(weights_dir), intent_seed=intent_seed),
                        EventQueue())
    stage.start(lambda: None)
    try:
        replies = [stage._worker.step("calm", [0.5, 0.05 + 0.002 * i, 0.45], [0.5, 0.05, 0.45], i == 0, timeout=10.0)
                   for i in range(5)]
    finally:
        stage.stop()
    assert all(isinstance(r, StepReply) for r in replies)
    return np.array([r.target for r in replies])


def test_the_worker_runs_an_intent_policy_on_the_configured_seed(tmp_path):
    import torch

    from policies.npst3.autoencoder import Autoencoder
    from policies.npst3.networks import Actor
    from policies.npst3.policy_file import save_policy
    from policies.npst3.presets import BACKPROP

    preset = dataclasses.replace(BACKPROP, intent_channels=2)
    torch.manual_seed(0)
    actor = Actor(preset)
    with torch.no_grad():
        actor.output.weight.mul_(100.0)  # a visible answer to the intent
    save_policy(tmp_path / "calm.pt", actor, preset, "calm", Autoencoder(channels=8), {})
    first, again, other = (_worker_targets(tmp_path, seed) for seed in (3, 3, 4))
    np.testing.assert_allclose(first, again)
    assert np.abs(first - other).max() > 1e-5


@pytest.mark.skipif(not (WEIGHTS / "happy.pt").exists(), reason="no shipped style weights in policies/weights")
@pytest.mark.parametrize("enabled", [True, False])
def test_the_worker_fades_the_style_out_on_a_still_operator_as_configured(enabled):
    from policies.npst3.rest_fade import RestFadeConfig

    config = PolicyConfig(styles=["happy"], weights_dir=str(WEIGHTS), rest=RestFadeConfig(enabled=enabled))
    stage = PolicyStage(config, EventQueue())
    stage.start(lambda: None)
    operator = [0.5, 0.05, 0.45]
    try:
        replies = [stage._worker.step("happy", operator, operator, i == 0, timeout=10.0) for i in range(25)]
    finally:
        stage.stop()
    assert all(isinstance(r, StepReply) for r in replies)
    offsets = [np.linalg.norm(np.asarray(r.target) - operator) for r in replies]
    if enabled:  # 1 s of fade, the operator still from the start
        assert max(offsets[12:]) < 1e-9 and replies[-1].rest_factor == 0.0
    else:  # the shipped happy keeps moving around a still operator
        assert min(offsets[12:]) > 1e-3 and {r.rest_factor for r in replies} == {1.0}
