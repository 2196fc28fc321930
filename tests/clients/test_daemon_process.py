"""End to end: a daemon subprocess, driven by ``npst teleop``, stopped with SIGTERM, its recording reviewed."""

import subprocess
import sys

from clients.daemon_process import DaemonProcess
from clients.review import summarise
from tests.helpers import verify


def npst(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "clients.cli", *args], capture_output=True, text=True, timeout=timeout)


def test_daemon_teleop_sigterm_and_review(tmp_path):
    record = tmp_path / "e2e.rrd"
    daemon = DaemonProcess(record=record, log=tmp_path / "daemon.log").start()
    try:
        teleop = npst("teleop", "--connect", daemon.endpoint, "--shape", "circle", "--duration", "3", "--rate", "50")
        assert teleop.returncode == 0, teleop.stderr
        style = npst("style", "--connect", daemon.endpoint)
        assert style.returncode == 0 and '"style": "none"' in style.stdout
        refused = npst("style", "proud", "--connect", daemon.endpoint)
        assert refused.returncode == 1 and "unknown style" in refused.stdout
    finally:
        code = daemon.stop()
    log = (tmp_path / "daemon.log").read_text()
    assert code == 0, log
    assert "stopped after" in log
    verify(record)
    summary = summarise(record)
    assert summary["accepted"] >= 100
    assert summary["rejected"] == 0
    # one latency per command the loop used; the loop takes the newest at each tick, so on a loaded
    # machine a few commands that arrive together are superseded before any tick sees them
    assert summary["latency_ms"]["count"] >= 0.8 * summary["accepted"]
    assert summary["watchdog_trips"] >= 1  # the operator stopped before the daemon did
    assert summary["tracking_error_mm"]["p50"] < 30.0
    review = npst("review", str(record))
    assert review.returncode == 0 and "tracking error" in review.stdout


def test_bad_config_stops_the_daemon_with_a_clear_message(tmp_path):
    config = tmp_path / "bad.yaml"
    config.write_text("control:\n  watchdog_timeout_s: -1\n")
    result = npst("daemon", "--config", str(config), "--no-record", "--duration", "1")
    assert result.returncode == 2
    assert "control.watchdog_timeout_s" in result.stderr


def test_style_without_daemon_exits_non_zero():
    result = npst("style", "--connect", "tcp/127.0.0.1:9", "--timeout", "0.5")
    assert result.returncode == 1


def test_after_sigkill_review_reads_the_recording_up_to_its_last_second(tmp_path):
    import signal
    import time

    record = tmp_path / "killed.rrd"
    config = tmp_path / "no-styles.yaml"
    config.write_text("policy:\n  styles: []\n")
    daemon = DaemonProcess(record=record, config=str(config)).start()
    with daemon.client() as client:
        client.become_operator()
        started = time.monotonic()
        while time.monotonic() - started < 2.5:
            client.send([0.5, 0.1, 0.45])
            time.sleep(0.01)
        killed_at = client.state()["sim_time"]
    daemon.process.send_signal(signal.SIGKILL)
    daemon.process.wait()
    summary = summarise(record)
    assert summary["end_s"] > killed_at - 1.0
    assert summary["accepted"] > 20


def test_a_missing_zenoh_config_file_stops_the_daemon_with_a_clear_message(tmp_path):
    result = npst("daemon", "--zenoh-config", str(tmp_path / "absent.json5"), "--no-record", "--duration", "1")
    assert result.returncode == 2
    assert "zenoh.config_file" in result.stderr and "absent.json5" in result.stderr
