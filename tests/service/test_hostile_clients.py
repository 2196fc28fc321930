"""Careless and hostile clients against the real daemon over Zenoh on loopback (scouting off, free ports)."""

import time

import numpy as np
import pytest

from clients.api import NpstClient, free_local_endpoint
from service.config import DaemonConfig
from service.daemon import Daemon, DuplicateDaemon, run_daemon
from tests.helpers import wait_for

HELD = [0.5, 0.0, 0.45]


def daemon_config(**control) -> DaemonConfig:
    config = DaemonConfig()
    config.zenoh.listen = [free_local_endpoint()]
    config.recording.enabled = False
    config.policy.styles = []
    for key, value in control.items():
        section, name = key.split("__")
        setattr(getattr(config, section), name, value)
    return config


@pytest.fixture()
def start_daemon():
    started = []

    def start(config: DaemonConfig) -> Daemon:
        daemon = Daemon(config)
        daemon.start()
        started.append(daemon)
        return daemon

    yield start
    for daemon in reversed(started):
        daemon.stop()


def client_of(daemon: Daemon) -> NpstClient:
    client = NpstClient(connect=daemon.config.zenoh.listen)
    client.wait_for_daemon(15.0)
    return client


def hold(client, seconds, velocity=None, rate_hz=100.0):
    """Send the held position for ``seconds``; returns the largest end-effector distance from it seen."""
    worst = 0.0
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        client.send(HELD, velocity=velocity)
        time.sleep(1.0 / rate_hz)
        worst = max(worst, float(np.linalg.norm(np.subtract(client.state()["ee_position"], HELD))))
    return worst


def test_velocity_hints_cannot_move_a_held_position(start_daemon):
    daemon = start_daemon(daemon_config())
    with client_of(daemon) as client:
        client.become_operator()
        deadline = time.monotonic() + 15.0  # get there first (slower when the machine is busy)
        while np.linalg.norm(np.subtract(client.state(fresh=True)["ee_position"], HELD)) > 0.003:
            assert time.monotonic() < deadline, "never reached the held position"
            hold(client, 0.2)
        worst = max(hold(client, 0.6, velocity=hint) for hint in ([0.0, 0.3, 0.0], [0.0, 0.0, -0.3],
                                                                   [0.3, -0.3, 0.3], [1.5, 1.5, 1.5]))
    assert daemon.mode.inbox.accepted > 50
    assert worst < 0.010, f"the end effector strayed {worst * 1000:.1f} mm from the held position"


def test_seq_going_backwards_is_rejected_until_the_sender_was_silent(start_daemon):
    daemon = start_daemon(daemon_config(command__seq_reset_s=0.5))
    inbox = daemon.mode.inbox
    with client_of(daemon) as client:
        client.become_operator("a")
        client.wait_for_daemon(10.0)
        for sent in range(1, 6):  # one at a time: Zenoh's downsampling drops a put too close to the previous
            for _ in range(5):  # a put dropped on the way (downsampling, a busy machine) is sent again, seq higher
                client.send(HELD)
                if wait_for(lambda: inbox.accepted == sent, timeout=2.0):
                    break
            assert inbox.accepted == sent
        client._seq = 1  # a replayed or reordered command
        client.send(HELD)
        assert wait_for(lambda: inbox.rejected_by_reason.get("old_seq") == 1)
        time.sleep(0.6)  # silent past seq_reset_s: a restarted sender starts again from 1
        client._seq = 0
        client.send(HELD)
        assert wait_for(lambda: inbox.accepted == 6)


def test_late_commands_are_rejected_when_max_age_is_set(start_daemon):
    daemon = start_daemon(daemon_config(command__max_age_s=0.5))
    inbox = daemon.mode.inbox
    with client_of(daemon) as client:
        client.put("cmd", {"pos": HELD, "stamp": time.time() - 2.0})
        assert wait_for(lambda: inbox.rejected_by_reason.get("late") == 1)
        for _ in range(5):  # a put too close to the previous one is dropped by Zenoh's downsampling: send again
            client.put("cmd", {"pos": HELD, "stamp": time.time()})
            if wait_for(lambda: inbox.accepted == 1, timeout=2.0):
                break
        assert inbox.accepted == 1 and inbox.rejected_by_reason.get("late") == 1


def first_in_control(inbox, first, second) -> None:
    """Two live operators; ``first`` commands and so takes control."""
    first.become_operator("first")
    second.become_operator("second")
    assert wait_for(lambda: sorted(inbox.live_operators) == ["first", "second"])
    first.send(HELD)
    assert wait_for(lambda: inbox.active_operator == "first")


def test_exclusive_operator_hand_over_on_token_loss(start_daemon):
    daemon = start_daemon(daemon_config(control__operator_policy="exclusive", control__require_operator=True))
    inbox = daemon.mode.inbox
    with client_of(daemon) as first, client_of(daemon) as second, client_of(daemon) as anonymous:
        second.watch()
        first_in_control(inbox, first, second)
        second.send(HELD)
        time.sleep(0.005)
        anonymous.send(HELD)
        assert wait_for(lambda: inbox.rejected_by_reason.get("not_operator") == 2)
        assert inbox.operator_count == 1 and inbox.accepted == 1
        first.release_operator()  # explicit hand-over: the active operator lets go
        assert wait_for(lambda: inbox.active_operator is None)
        assert wait_for(lambda: second.state()["status_name"] == "no_operator")
        second.send(HELD)
        assert wait_for(lambda: inbox.active_operator == "second" and inbox.accepted == 2)
        reasons = [e["data"].get("reason") for e in second.events() if e["kind"] == "operator"]
        assert {"free", "token_lost"} <= set(reasons)


def test_takeover_operator_policy(start_daemon):
    daemon = start_daemon(daemon_config(control__operator_policy="takeover"))
    inbox = daemon.mode.inbox
    with client_of(daemon) as first, client_of(daemon) as second:
        first_in_control(inbox, first, second)
        second.send(HELD)
        assert wait_for(lambda: inbox.active_operator == "second")
        second.put("cmd", {"pos": HELD, "operator": "ghost"})  # an id without a live token
        assert wait_for(lambda: inbox.rejected_by_reason.get("not_operator") == 1)
        assert inbox.active_operator == "second"


def test_a_second_daemon_with_the_same_robot_name_refuses_to_start(start_daemon, caplog):
    first = start_daemon(daemon_config())
    second = daemon_config()
    second.zenoh.connect = list(first.config.zenoh.listen)
    with pytest.raises(DuplicateDaemon, match=first.instance):
        Daemon(second).start()
    second.zenoh.listen = [free_local_endpoint()]
    assert run_daemon(second, None, None, duration=1.0) == 1
    assert first.instance in caplog.text
    other = daemon_config()  # another robot name on the same network starts
    other.zenoh.connect = list(first.config.zenoh.listen)
    other.robot.name = "left"
    start_daemon(other)
