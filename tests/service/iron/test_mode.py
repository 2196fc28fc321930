"""The daemon's iron mode over real Zenoh: TEO irons with OET, presses the board, and recovers when
the board is moved."""

import argparse
import time

import msgpack
import numpy as np
import pytest

from clients.api import NpstClient, free_local_endpoint
from clients.commands import iron
from clients.review import format_summary, read_recording, summarise
from policies.cgda.config import IronConfig
from service.config import load_config
from service.daemon import Daemon
from service.oet.state import Status
from tests.helpers import verify


@pytest.fixture()
def iron_daemon(tmp_path):
    config = load_config("config/teo-iron.yaml")
    config.zenoh.listen = [free_local_endpoint()]
    config.iron.demonstrations = str(tmp_path / "absent")  # the built-in action: no thesis data needed
    config.cgda.iron.goals = 5  # down, down, press, up, up: a short run
    daemon = Daemon(config, record_path=tmp_path / "iron.rrd")
    daemon.start()
    yield daemon
    daemon.stop()


def _iron_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="npst")
    iron.register(parser.add_subparsers())
    return parser


def test_iron_client_arguments_and_payloads():
    args = _iron_parser().parse_args(["iron", "--push", "0,0,40", "--duration", "0.3"])
    assert msgpack.unpackb(iron.payload(args)) == {"push": [0.0, 0.0, 40.0], "duration": 0.3}
    assert msgpack.unpackb(iron.payload(_iron_parser().parse_args(["iron", "--restart"]))) == {"restart": True}
    for bad in (["iron"], ["iron", "--board", "1,2"], ["iron", "--board", "nan,0,0"], ["iron", "--restart", "--board",
                                                                                       "0,0,0"]):
        with pytest.raises(SystemExit):
            _iron_parser().parse_args(bad)


def _wait_done(client, seconds, after_waypoints=-1):
    deadline = time.monotonic() + seconds
    state = client.state()
    while time.monotonic() < deadline and not (state["status_name"] == "done" and state["waypoints"] > after_waypoints):
        time.sleep(0.1)
        state = client.state()
    return state


def test_oet_irons_presses_and_recovers_when_the_board_moves(iron_daemon, tmp_path):
    final = iron_daemon.mode.planner.goals[-1]
    assert iron_daemon.mode.planner.optimizer.config.mutation == IronConfig().sst_mutation  # the iron's own SST
    with NpstClient(robot="teo", connect=iron_daemon.config.zenoh.listen) as client:
        client.wait_for_daemon(15.0)
        client.watch()
        client.state(timeout=5.0)
        client.put("iron", {"board": [0.5, 0, 0]})  # beyond max_board_shift: rejected, nothing moves
        client.put_raw("iron", msgpack.packb({"push": [1, 2]}))
        client.put("iron", {"restart": True})  # not over yet: refused
        state = _wait_done(client, 45.0)
        assert state["status_name"] == "done", state
        assert state["peak_force"] > 15.0  # it pressed the board
        assert np.linalg.norm(np.array(state["features"]) - final) < 0.03
        first = state["waypoints"]
        move = _iron_parser().parse_args(["iron", "--board", "0.04,0,0", "--connect",
                                          iron_daemon.config.zenoh.listen[0]])
        assert move.handler(move) == 0  # npst iron --board 0.04,0,0, over real Zenoh
        moved = _wait_done(client, 20.0, after_waypoints=first)
        events = client.events()
    assert moved["board_top"][0] == pytest.approx(state["board_top"][0] + 0.04)
    assert moved["status_name"] == "done" and moved["status"] == int(Status.DONE) and moved["waypoints"] > first
    assert np.linalg.norm(np.array(moved["features"]) - final) < 0.03  # the action followed the board
    reasons = sorted(e["data"]["reason"] for e in events if e["kind"] == "rejected")
    assert reasons == ["bad_board", "bad_push", "busy"]
    assert any(e["kind"] == "disturbance" for e in events)

    iron_daemon.stop()
    verify(tmp_path / "iron.rrd")
    recording = read_recording(tmp_path / "iron.rrd")
    force = recording.values("metrics/features/force/wrist")
    assert max(force) > 15.0 and len(recording.values("metrics/features/force/generalized")) == len(force)
    assert len(recording.values("metrics/rit/planning_s")) == moved["waypoints"]
    summary = summarise(tmp_path / "iron.rrd")  # npst review: the iron summary, read from the data
    assert summary["mode"] == "iron" and summary["waypoints"] == moved["waypoints"]
    assert (summary["board_moves"], summary["pushes"]) == (1, 0)
    assert summary["peak_wrist_force_n"] == pytest.approx(max(force))
    assert len(summary["finished"]) == 2 and summary["faults"] == []
    assert summary["rejected_by_reason"] == {"bad_board": 1, "bad_push": 1, "busy": 1}
    assert "iron mode" in format_summary(summary)
