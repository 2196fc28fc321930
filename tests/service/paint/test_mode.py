"""The daemon's paint mode over real Zenoh: TEO paints the wall and skips the collaborator's cells."""

import threading
import time

import msgpack
import pytest

from clients.api import NpstClient, free_local_endpoint
from clients.review import format_summary, summarise
from service.config import load_config
from service.daemon import Daemon
from service.oet.state import Status
from tests.helpers import verify, wait_for


@pytest.fixture()
def paint_daemon(tmp_path):
    config = load_config("config/teo-paint.yaml")
    config.zenoh.listen = [free_local_endpoint()]
    daemon = Daemon(config, record_path=tmp_path / "paint.rrd")
    daemon.start()
    yield daemon
    daemon.stop()


def test_collaborator_cells_are_skipped_and_the_wall_is_finished(paint_daemon, tmp_path):
    collaborator_cells = [3, 7, 12]
    with NpstClient(robot="teo", connect=paint_daemon.config.zenoh.listen) as client:
        client.wait_for_daemon(15.0)
        client.watch()
        client.state(timeout=5.0)
        client.put("paint", {"cells": collaborator_cells})
        client.put_raw("paint", msgpack.packb({"cells": [99]}))  # out of range: rejected, nothing changes
        client.put_raw("paint", b"\xc1")
        deadline = time.monotonic() + 90.0
        state = client.state()
        while time.monotonic() < deadline and state["status_name"] != "done":
            time.sleep(0.2)
            state = client.state()
        # the state and the events arrive on separate keys: the final status event may come just after the state
        events = client.events()
        settle = time.monotonic() + 5.0
        while time.monotonic() < settle and not any(
                e["kind"] == "status" and e["data"].get("status") == "done" for e in events):
            time.sleep(0.1)
            events += client.events()
    assert state["status_name"] == "done", state
    assert state["status"] == int(Status.DONE)
    assert state["painted_percentage"] == 100.0
    owners = state["wall"]
    assert [owners[i] for i in collaborator_cells] == ["collaborator"] * 3
    assert owners.count("robot") == len(owners) - 3
    assert state["waypoints"] <= 3 * state["goals"]
    assert state["last_planning_s"] > 0 and state["evaluations"] > 0
    reasons = sorted(e["data"]["reason"] for e in events if e["kind"] == "rejected")
    assert reasons == ["bad_cells", "undecodable"]
    robot_cells = [e["data"]["cell"] for e in events if e["kind"] == "paint" and e["data"].get("painter") == "robot"]
    assert not set(robot_cells) & set(collaborator_cells)
    changes = [e["data"] for e in events if e["kind"] == "status"]
    assert {"previous": "planning", "status": "moving", "code": int(Status.MOVING)} in changes
    assert {"previous": "moving", "status": "planning", "code": int(Status.PLANNING)} in changes
    done = changes[-1]
    assert done["code"] == int(Status.DONE) and done["painted_percentage"] == 100.0 and done["reason"]

    paint_daemon.stop()
    verify(tmp_path / "paint.rrd")
    summary = summarise(tmp_path / "paint.rrd")
    assert summary["painted_pct"] == 100.0
    assert (summary["cells_by_robot"], summary["cells_by_collaborator"]) == (13, 3)
    assert summary["mode"] == "paint" and summary["faults"] == []
    assert summary["planning_ms"]["count"] == state["waypoints"] == summary["waypoints"]
    assert len(summary["finished"]) == 1 and "paint finished" in summary["finished"][0]
    assert summary["rejected_by_reason"] == {"bad_cells": 1, "undecodable": 1}
    assert "paint mode" in format_summary(summary) and "13 cells by the robot" in format_summary(summary)


def test_reset_starts_a_fresh_wall(paint_daemon):
    with NpstClient(robot="teo", connect=paint_daemon.config.zenoh.listen) as client:
        client.wait_for_daemon(15.0)
        client.watch()
        client.put("paint", {"cells": list(range(16))})
        assert _wait(lambda: client.state()["painted_percentage"] == 100.0)
        client.put("paint", {"reset": True})
        assert _wait(lambda: client.state()["painted_percentage"] < 100.0)
        assert _wait(lambda: "robot" in client.state()["wall"], timeout=30.0)


def _wait(predicate, timeout=10.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            if predicate():
                return True
        except TimeoutError:
            pass
        time.sleep(0.05)
    return False


def test_a_failing_planner_faults_the_mode_the_arm_comes_to_rest_and_the_daemon_exits_non_zero(tmp_path):
    config = load_config("config/teo-paint.yaml")
    config.zenoh.listen = [free_local_endpoint()]
    daemon = Daemon(config, record_path=tmp_path / "paint.rrd")
    calls = {"n": 0}
    perceive = daemon.mode.perceive

    def failing_perceive():
        calls["n"] += 1
        if calls["n"] > 2:  # after two waypoints: a planner bug
            raise RuntimeError("perception broke")
        return perceive()

    daemon.mode.perceive = failing_perceive
    daemon.start()
    try:
        with NpstClient(robot="teo", connect=config.zenoh.listen) as client:
            client.wait_for_daemon(15.0)
            client.watch()
            deadline = time.monotonic() + 60.0
            while time.monotonic() < deadline and not daemon.mode.faulted:
                time.sleep(0.1)
            assert daemon.mode.faulted and "perception broke" in daemon.mode.fault_reason
            deadline = time.monotonic() + 30.0
            while time.monotonic() < deadline and not daemon.mode.at_rest:
                time.sleep(0.1)
            assert daemon.mode.at_rest
            resting = daemon.mode.robot.joint_positions().copy()
            time.sleep(0.5)
            assert abs(daemon.mode.robot.joint_positions() - resting).max() < 1e-2  # it holds, takes no waypoint
            time.sleep(0.5)
            errors = [e for e in client.events() if e["kind"] == "error"]
        assert any("perception broke" in e["message"] for e in errors)
    finally:
        daemon.stop()
    assert daemon.exit_code == 1


def test_a_failing_control_tick_faults_the_mode_and_the_paced_loop_holds_the_arm(tmp_path):
    config = load_config("config/teo-paint.yaml")
    config.zenoh.listen = [free_local_endpoint()]
    daemon = Daemon(config, record_path=tmp_path / "paint.rrd")
    mode = daemon.mode
    after_step = mode.after_step
    moving_at_fault = {}
    armed = threading.Event()  # set once the client has seen the daemon: a fault withdraws `alive`

    def failing_after_step(ticks, finished):
        after_step(ticks, finished)
        if armed.is_set() and mode.motion.moving and mode.sim_time - mode._motion_started > 0.1:  # mid-move: a bug
            moving_at_fault.setdefault("moving", mode.motion.moving)
            raise RuntimeError("tick broke")

    mode.after_step = failing_after_step
    daemon.start()
    try:
        with NpstClient(robot="teo", connect=config.zenoh.listen) as client:
            client.wait_for_daemon(15.0)
            client.watch()
            armed.set()
            assert wait_for(lambda: mode.faulted, timeout=60.0)
            assert "control tick failed" in mode.fault_reason and "tick broke" in mode.fault_reason
            assert moving_at_fault == {"moving": True}
            assert wait_for(lambda: mode.at_rest, timeout=30.0)  # the move under way ended at rest
            resting, sim_time = mode.robot.joint_positions().copy(), mode.sim_time
            time.sleep(0.5)
            assert mode.sim_time > sim_time + 0.2  # the loop goes on ticking: the arm is held, not frozen
            assert abs(mode.robot.joint_positions() - resting).max() < 1e-2
            assert wait_for(lambda: client.state()["status"] == int(Status.FAULT), timeout=5.0)
            assert client.state()["status_name"] == "fault"
            errors = [e for e in client.events() if e["kind"] == "error"]
        assert any("tick broke" in e["data"].get("detail", "") and "Traceback" in e["data"]["detail"] for e in errors)
    finally:
        daemon.stop()
    assert daemon.exit_code == 1
    summary = summarise(tmp_path / "paint.rrd")
    assert len(summary["faults"]) == 1 and "tick broke" in summary["faults"][0]
