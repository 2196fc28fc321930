"""The Zenoh protocol of the daemon, over real sessions on loopback (scouting off, free ports)."""

import json
import time

import msgpack
import pytest
import zenoh

from clients.api import NpstClient, free_local_endpoint
from service.config import DaemonConfig
from service.daemon import Daemon
from tests.helpers import wait_for


@pytest.fixture(scope="module")
def daemon():
    config = DaemonConfig()
    config.zenoh.listen = [free_local_endpoint()]
    config.recording.enabled = False
    config.policy.styles = []
    daemon = Daemon(config)
    daemon.start()
    yield daemon
    daemon.stop()


@pytest.fixture()
def client(daemon):
    with NpstClient(connect=daemon.config.zenoh.listen) as client:
        client.wait_for_daemon(15.0)
        client.watch()
        time.sleep(0.3)
        yield client


@pytest.mark.parametrize("payload, encoding", [
    (msgpack.packb({"pos": [0.5, 0.05, 0.4]}), zenoh.Encoding("application/msgpack")),
    (json.dumps({"pos": [0.5, 0.05, 0.4]}).encode(), zenoh.Encoding.APPLICATION_JSON),
    (json.dumps({"pos": [0.5, 0.05, 0.4]}).encode(), None),
    (msgpack.packb({"pos": [0.5, 0.05, 0.4]}), None),
])
def test_commands_round_trip_in_every_encoding(daemon, client, payload, encoding):
    before = daemon.mode.inbox.accepted
    client.put_raw("cmd", payload, encoding)
    assert wait_for(lambda: daemon.mode.inbox.accepted == before + 1)
    assert wait_for(lambda: client.state()["accepted"] == before + 1)


def test_client_api_sends_in_json_too(daemon):
    with NpstClient(connect=daemon.config.zenoh.listen, encoding="json") as client:
        time.sleep(0.3)
        before = daemon.mode.inbox.accepted
        client.send([0.5, 0.0, 0.4], velocity=[0.0, 0.1, 0.0])
        assert wait_for(lambda: daemon.mode.inbox.accepted == before + 1)


@pytest.mark.parametrize("payload, reason", [
    (b"\xc1\x00\xff", "undecodable"),
    (msgpack.packb({"seq": 3}), "missing_pos"),
    (msgpack.packb({"pos": ["a", 0, 0]}), "bad_pos"),
    (msgpack.packb({"pos": [0.5, 0.1]}), "bad_pos"),
    (json.dumps({"pos": [0.5, float("nan"), 0.4]}).encode(), "bad_pos"),
    (b"[" * 100_000, "oversize"),
])
def test_bad_commands_are_rejected_counted_and_reported(daemon, client, payload, reason):
    before = daemon.mode.inbox.rejected
    client.events()
    client.put_raw("cmd", payload)
    assert wait_for(lambda: daemon.mode.inbox.rejected == before + 1)
    assert wait_for(lambda: any(e["kind"] == "rejected" and e["data"]["reason"] == reason for e in client.events()))
    assert daemon.mode.status.name != "FAULT"


def test_state_is_published_at_least_50_hz(client):
    client.state(timeout=2.0)
    count = 0
    start = time.monotonic()
    while time.monotonic() - start < 1.0:
        client.state(timeout=0.5, fresh=True)
        count += 1
    assert count >= 50
    state = client.state()
    for key in ("sim_time", "joint_positions", "ee_position", "operator_target", "setpoint", "style", "strength",
                "mode", "status", "command_age", "accepted", "rejected"):
        assert key in state


def test_style_query_and_error_replies(client):
    reply = client.style()
    assert reply["ok"] and reply["style"] == "none" and reply["available"] == ["none"]
    reply = client.style("proud")
    assert not reply["ok"] and "unknown style" in reply["error"]
    reply = client.style(strength=1.5)
    assert not reply["ok"] and "strength" in reply["error"]
    reply = client.query("style", {"colour": "red"})
    assert not reply["ok"]
    reply = client.style(strength=0.25)
    assert reply["ok"] and reply["strength"] == 0.25
    assert client.style()["strength"] == 0.25


def test_liveliness_of_daemon_and_operator(daemon, client):
    assert client.daemon_alive()
    before = daemon.mode.inbox.operator_count
    with NpstClient(connect=daemon.config.zenoh.listen) as operator:
        operator.become_operator("tester")
        assert wait_for(lambda: daemon.mode.inbox.operator_count == before + 1)
    assert wait_for(lambda: daemon.mode.inbox.operator_count == before)


def test_messages_over_zenohs_limit_are_refused_and_the_link_survives(daemon, client):
    before = (daemon.mode.inbox.accepted, daemon.mode.inbox.rejected)
    client.put_raw("cmd", b"x" * (daemon.config.zenoh.max_message_bytes + 1))
    time.sleep(0.3)
    assert (daemon.mode.inbox.accepted, daemon.mode.inbox.rejected) == before
    client.send([0.5, 0.0, 0.4])
    assert wait_for(lambda: daemon.mode.inbox.accepted == before[0] + 1)


def test_the_style_queue_is_bounded():
    import threading

    from service.bus import Bus
    from service.config import ZenohConfig

    endpoint = free_local_endpoint()
    bus = Bus(ZenohConfig(listen=[endpoint], style_queue=4), "queue-test")
    release = threading.Event()
    bus.open()
    bus.serve("style", lambda payload, encoding: {"ok": release.wait(5.0)})
    try:
        with NpstClient(robot="queue-test", connect=[endpoint]) as client:
            time.sleep(0.3)
            pending = [client._session.get(f"{client.prefix}/style", timeout=1.0) for _ in range(30)]
            assert wait_for(lambda: bus.queries_dropped >= 30 - 4 - 1)
            release.set()
            answered = sum(any(r.ok is not None for r in replies) for replies in pending)
            assert 1 <= answered <= 5
    finally:
        release.set()
        bus.close()
