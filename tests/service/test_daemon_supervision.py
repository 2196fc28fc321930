"""The daemon's threads are supervised; a failing recorder never takes control down (real Zenoh, real files)."""

import time

import pytest

from clients.api import NpstClient, free_local_endpoint
from service.config import DaemonConfig
from service.daemon import Daemon
from service.teleop.state import Status
from tests.helpers import send_for, wait_for


def config_for(tmp_path=None, isolation="process", **recording) -> DaemonConfig:
    config = DaemonConfig()
    config.control.isolation = isolation
    config.zenoh.listen = [free_local_endpoint()]
    config.policy.styles = []
    config.recording.enabled = tmp_path is not None
    if tmp_path is not None:
        config.recording.directory = str(tmp_path / "recordings")
    for key, value in recording.items():
        setattr(config.recording, key, value)
    return config




@pytest.mark.parametrize("isolation", ["process", "thread"])
def test_a_failing_io_thread_faults_the_arm_withdraws_alive_and_exits_non_zero(restore_signals, isolation):
    daemon = Daemon(config_for(isolation=isolation))
    daemon.start()
    try:
        with NpstClient(connect=daemon.config.zenoh.listen) as client:
            client.wait_for_daemon(15.0)
            send_for(client, 0.3)
            assert daemon.mode.status == Status.TRACKING

            def broken():
                raise OSError("simulated publish bug")

            daemon.mode.state_message = broken
            started = time.monotonic()
            daemon.wait(duration=10.0)  # returns by itself once the arm is at rest
            assert time.monotonic() - started < 5.0
            assert daemon.exit_code == 1 and "thread 'io' failed" in daemon.failure
            assert daemon.mode.status == Status.FAULT and daemon.mode.at_rest
            # the withdrawal reaches the client's session asynchronously (a loaded machine took longer than one query)
            assert wait_for(lambda: not client.daemon_alive(timeout=0.5), timeout=3.0)
            client.watch()
            send_for(client, 0.1)
            assert daemon.mode.status == Status.FAULT  # commands are no longer obeyed
            daemon.stop()
            assert wait_for(lambda: any("daemon failed" in e["message"] for e in client.events()))
    finally:
        daemon.stop()


def test_disk_full_stops_the_recording_and_control_goes_on(tmp_path):
    daemon = Daemon(config_for(tmp_path, min_free_mb=1e8))  # more than any disk here has free
    daemon.start()
    try:
        assert wait_for(lambda: daemon.recorder is None)
        with NpstClient(connect=daemon.config.zenoh.listen) as client:
            client.wait_for_daemon(15.0)
            client.watch()
            send_for(client, 0.5)
            assert client.state(fresh=True)["status_name"] == "tracking"
            assert client.daemon_alive()
    finally:
        daemon.stop()
    assert daemon.exit_code == 0


def test_a_recording_write_error_stops_the_recording_only(tmp_path):
    daemon = Daemon(config_for(tmp_path, rotate_after_s=1.0))
    daemon.start()
    try:
        directory = tmp_path / "recordings"
        assert wait_for(lambda: any(directory.iterdir()))
        for path in directory.iterdir():
            path.unlink()
        directory.rmdir()
        directory.write_text("a file where the next segment's folder should be")
        with NpstClient(connect=daemon.config.zenoh.listen) as client:
            client.wait_for_daemon(15.0)
            client.watch()
            send_for(client, 0.2)
            errors = []
            assert wait_for(lambda: errors.extend(e for e in client.events() if e["kind"] == "error") or errors,
                            timeout=5.0)
            assert "recording failed" in errors[0]["message"] and daemon.recorder is None
            send_for(client, 0.2)
            assert client.state(fresh=True)["status_name"] == "tracking"
    finally:
        daemon.stop()
    assert daemon.exit_code == 0
