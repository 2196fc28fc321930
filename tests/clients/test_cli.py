"""The `npst` console script as a user runs it: a subprocess, its exit code, stdout and stderr."""

import signal
import subprocess
import sys
import time

import pytest
import yaml

from clients import cli
from clients.api import NpstClient, free_local_endpoint
from clients.commands import daemon as daemon_command
from clients.daemon_process import DaemonProcess
from service.config import build_config, load_config
from service.daemon import Daemon
from tests.helpers import REPO

NO_STYLES = ("--set", "policy.styles=[]")  # no policy worker to load: a quick start


def npst(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "clients.cli", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=REPO)


def test_version():
    result = npst("--version")
    assert result.returncode == 0 and result.stdout.strip() == f"npst {cli.package_version()}"
    assert cli.package_version()[0].isdigit()  # installed: the version pyproject.toml gives


def test_every_command_is_a_registered_module():
    parser = cli.build_parser()
    names = set(parser._subparsers._group_actions[0].choices)
    assert {"daemon", "teleop", "style", "paint", "iron", "review", "demo", "config", "router", "bench", "train",
            "train-ae", "train-discrete", "eval", "optimize", "import-ae"} == names
    assert all(callable(module.register) for module in cli.COMMANDS)


@pytest.mark.parametrize("name", ["default.yaml", "teo-paint.yaml", "teo-iron.yaml"])
def test_config_show_prints_the_effective_config_which_reads_back_the_same(name):
    result = npst("config", "show", "--config", f"config/{name}", "--set", "recording.rate_hz=25",
                  "--set", "zenoh.listen=[tcp/127.0.0.1:7500]")
    assert result.returncode == 0, result.stderr
    expected = load_config(REPO / "config" / name, ["recording.rate_hz=25", "zenoh.listen=[tcp/127.0.0.1:7500]"])
    assert build_config(yaml.safe_load(result.stdout)) == expected
    assert expected.recording.rate_hz == 25 and expected.zenoh.listen == ["tcp/127.0.0.1:7500"]


def test_config_show_validates_a_mode_scoped_section_only_for_its_mode(tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text("robot:\n  model: teo\n  joints:\n    max_velocity: [-1]\npolicy:\n  strength: 7\n")
    teo = npst("config", "show", "--config", str(config))
    assert teo.returncode == 0, teo.stderr
    assert "'robot.joints' is ignored" in teo.stderr and "'policy' is ignored" in teo.stderr
    shown = yaml.safe_load(teo.stdout)
    assert "joints" not in shown["robot"] and "policy" not in shown and "paint" in shown
    panda = npst("config", "show", "--config", str(config), "--set", "robot.model=panda", "--set", "policy.strength=1")
    assert panda.returncode == 2 and "robot.joints.max_velocity" in panda.stderr and not panda.stdout
    config.write_text("paint:\n  seed: -3\n")  # the Panda: TEO's paint section is not read
    assert npst("config", "show", "--config", str(config)).returncode == 0
    assert "'paint.seed'" in npst("config", "show", "--config", str(config), "--set", "robot.model=teo").stderr


@pytest.mark.parametrize("command", [["daemon", "--no-record", "--duration", "1"], ["config", "show"]])
def test_set_out_of_range_exits_2_naming_the_key(command):
    result = npst(*command, "--set", "control.watchdog_timeout_s=99")
    assert result.returncode == 2
    assert "'control.watchdog_timeout_s' = 99.0 is out of range [0.005, 10.0]" in result.stderr
    result = npst(*command, "--set", "control.watchdog_timeout_s")
    assert result.returncode == 2 and "KEY=VALUE" in result.stderr


def test_a_daemon_given_cpus_it_cannot_run_on_exits_2_saying_which_it_may():
    result = npst("daemon", "--no-record", "--duration", "1", *NO_STYLES, "--set", "control.cpus=[4095]")
    assert result.returncode == 2
    assert "'control.cpus' = [4095]: this process may run only on CPUs" in result.stderr


def test_daemon_flags_are_config_keys_applied_after_the_file_and_set():
    args = cli.build_parser().parse_args(["daemon", "--robot", "left", "--no-record", "--listen", "tcp/127.0.0.1:7501",
                                          "--set", "recording.enabled=true", "--set", "robot.name=right"])
    config = load_config(None, args.overrides, daemon_command.flag_values(args))
    assert config.robot.name == "left" and not config.recording.enabled
    assert config.zenoh.listen == ["tcp/127.0.0.1:7501"]


def test_log_level_quietens_the_messages(tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text("robot:\n  model: teo\npolicy:\n  strength: 7\n")
    assert "ignored" in npst("config", "show", "--config", str(config)).stderr
    assert npst("--log-level", "error", "config", "show", "--config", str(config)).stderr == ""


def test_a_second_signal_exits_at_once_with_128_plus_its_number(tmp_path):
    daemon = DaemonProcess(*NO_STYLES, log=tmp_path / "daemon.log").start()
    process = daemon.process
    # Stopped, the daemon takes both signals at once when it continues: SIGINT starts the clean stop,
    # SIGTERM comes second (Python runs the handlers in signal-number order) and ends it at once.
    process.send_signal(signal.SIGSTOP)
    process.send_signal(signal.SIGINT)
    process.send_signal(signal.SIGTERM)
    process.send_signal(signal.SIGCONT)
    code = process.wait(30)
    log = (tmp_path / "daemon.log").read_text()
    assert code == 128 + signal.SIGTERM == 143, log
    assert "second signal (SIGTERM), exiting without a clean stop" in log and "stopped after" not in log


def test_one_signal_stops_cleanly_with_0(tmp_path):
    daemon = DaemonProcess(*NO_STYLES, log=tmp_path / "daemon.log").start()
    assert daemon.stop() == 0
    log = (tmp_path / "daemon.log").read_text()
    assert "SIGTERM: stopping cleanly" in log and "stopped after" in log


@pytest.fixture()
def paint_daemon():
    config = load_config(REPO / "config" / "teo-paint.yaml", ["recording.enabled=false"])
    config.zenoh.listen = [free_local_endpoint()]
    daemon = Daemon(config)
    daemon.start()
    yield daemon
    daemon.stop()


def _wait(predicate, timeout=15.0):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def test_npst_client_paint_over_a_real_paint_daemon(paint_daemon):
    with NpstClient(robot="teo", connect=paint_daemon.config.zenoh.listen) as client:
        client.wait_for_daemon(15.0)
        client.watch()
        client.state(timeout=5.0)
        for bad in ({}, {"cells": []}, {"cells": [-1]}, {"cells": [True]}, {"cells": [1], "reset": True}):
            with pytest.raises(ValueError):
                client.paint(**bad)
        assert client.paint(cells=[3, 7, 3]) == {"cells": [3, 7]}
        assert _wait(lambda: [client.state()["wall"][i] for i in (3, 7)] == ["collaborator"] * 2)
        assert client.paint(cells=[99]) == {"cells": [99]}  # off the wall: the daemon rejects it
        assert _wait(lambda: any(e["kind"] == "rejected" for e in client.events()))
        assert client.paint(reset=True) == {"reset": True}
        assert _wait(lambda: "collaborator" not in client.state()["wall"])
    assert paint_daemon.mode.wall.cell_count == 16


def test_npst_paint_command_reaches_the_paint_daemon(paint_daemon):
    endpoint = paint_daemon.config.zenoh.listen[0]
    result = npst("paint", "--cells", "5", "--connect", endpoint)
    assert result.returncode == 0 and "put on npst/teo/paint" in result.stdout, result.stderr
    with NpstClient(robot="teo", connect=[endpoint]) as client:
        client.watch()
        assert _wait(lambda: client.state()["wall"][5] == "collaborator")
