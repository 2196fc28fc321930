"""Daemons and clients that reach each other only through a Zenoh router (``npst router``), on loopback."""

import subprocess
import sys
import time

import numpy as np
import pytest
import zenoh

from clients.api import NpstClient, free_local_endpoint
from clients.router import router_config
from service.config import DaemonConfig
from service.daemon import Daemon, DuplicateDaemon
from service.teleop.state import Status


def daemon_behind(router: str, robot: str) -> Daemon:
    """A daemon that listens nowhere, in client mode: it reaches everyone through the router only."""
    config = DaemonConfig()
    config.zenoh.mode = "client"
    config.robot.name = robot
    config.zenoh.listen = []
    config.zenoh.connect = [router]
    config.recording.enabled = False
    config.policy.styles = []
    daemon = Daemon(config)
    daemon.start()
    return daemon


def drive(client, target, seconds, until=None):
    """Stream ``target`` for ``seconds``, or with ``until`` until it holds (at most ``seconds``)."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline and not (until is not None and until()):
        client.send(target)
        time.sleep(0.01)


def reached(daemon, target):
    return lambda: np.linalg.norm(np.subtract(daemon.mode.snapshot.ee_position, target)) < 0.01


@pytest.fixture()
def router():
    endpoint = free_local_endpoint()
    session = zenoh.open(router_config([endpoint], [], None))
    yield endpoint
    session.close()


def test_two_robots_on_one_router_each_driven_by_its_own_client(router):
    left, right = daemon_behind(router, "left"), daemon_behind(router, "right")
    try:
        with NpstClient(robot="left", connect=[router], mode="client") as to_left, \
                NpstClient(robot="right", connect=[router], mode="client") as to_right:
            to_left.wait_for_daemon(15.0)
            to_right.wait_for_daemon(15.0)
            to_left.become_operator()
            to_right.become_operator()
            drive(to_left, [0.55, 0.15, 0.45], 5.0, until=reached(left, [0.55, 0.15, 0.45]))
            assert right.mode.inbox.accepted == 0 and left.mode.inbox.accepted > 10
            drive(to_right, [0.45, -0.15, 0.5], 5.0, until=reached(right, [0.45, -0.15, 0.5]))
            assert reached(left, [0.55, 0.15, 0.45])() and reached(right, [0.45, -0.15, 0.5])()
            assert to_left.state()["ee_position"] != to_right.state()["ee_position"]
        with pytest.raises(DuplicateDaemon):  # found through the router too
            daemon_behind(router, "left")
    finally:
        left.stop()
        right.stop()


def test_router_restart_stops_the_arm_and_everyone_reconnects(tmp_path):
    endpoint = free_local_endpoint()

    def start_router(via_cli: bool) -> subprocess.Popen:
        # the CLI once; the restart without the CLI's start-up time (it imports every subcommand)
        command = ["-m", "clients.cli", "router", "--listen", endpoint] if via_cli else \
            ["-c", f"from clients.router import run_router; run_router([{endpoint!r}], [], None, None)"]
        process = subprocess.Popen([sys.executable, *command], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                   text=True)
        assert "routing on" in process.stdout.readline()
        return process

    router = start_router(via_cli=True)
    daemon = daemon_behind(endpoint, "panda")
    try:
        with NpstClient(connect=[endpoint], mode="client") as client:
            client.wait_for_daemon(10.0)
            drive(client, [0.5, 0.1, 0.45], 0.5)
            assert daemon.mode.status == Status.TRACKING
            router.kill()
            router.wait()
            drive(client, [0.5, 0.1, 0.45], 0.5)  # into the void
            assert daemon.mode.status == Status.STALE
            router = start_router(via_cli=False)
            accepted = daemon.mode.inbox.accepted
            deadline = time.monotonic() + 20.0
            while daemon.mode.inbox.accepted == accepted and time.monotonic() < deadline:
                drive(client, [0.5, 0.1, 0.45], 0.1)
            assert daemon.mode.inbox.accepted > accepted, "no reconnection within 20 s"
            drive(client, [0.5, 0.1, 0.45], 0.2)
            assert daemon.mode.status == Status.TRACKING
    finally:
        daemon.stop()
        router.kill()
        router.wait()
