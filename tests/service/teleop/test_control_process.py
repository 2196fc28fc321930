"""The loop in a control process of its own: its death faults the daemon, signals stop it cleanly, the
style stage answers through it (real processes, real Zenoh on loopback, real MuJoCo)."""

import os
import signal
import subprocess
import sys
import time

import pytest

from clients.api import NpstClient, free_local_endpoint
from service.config import DaemonConfig
from service.daemon import Daemon
from service.teleop.state import Status
from tests.helpers import send_for, serving, wait_for


def config_for(isolation: str = "process") -> DaemonConfig:
    config = DaemonConfig()
    config.zenoh.listen = [free_local_endpoint()]
    config.recording.enabled = False
    config.policy.styles = []
    config.control.isolation = isolation
    return config




def spawned_children(pid: int) -> list[int]:
    """The processes ``pid`` started with multiprocessing's spawn (not its resource tracker)."""
    with open(f"/proc/{pid}/task/{pid}/children") as handle:
        children = [int(p) for p in handle.read().split()]
    spawned = []
    for child in children:
        with open(f"/proc/{child}/cmdline", "rb") as handle:
            if b"spawn_main" in handle.read():
                spawned.append(child)
    return spawned


def gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as handle:
            return handle.read().split(")")[-1].split()[0] == "Z"  # a zombie has ended
    except FileNotFoundError:
        return True


def test_the_loop_tracks_commands_from_the_bus_and_styles_are_asked_of_its_stage():
    with serving(config_for()) as (daemon, client):
        client.watch()
        send_for(client, 1.5, (0.55, 0.1, 0.45))
        assert daemon.mode.status == Status.TRACKING
        # the last commands may still be on the bus, or accepted after this state was published
        assert wait_for(lambda: client.state(fresh=True)["accepted"] == daemon.mode.inbox.accepted)
        state = client.state(fresh=True)
        assert state["accepted"] > 100
        assert max(abs(a - b) for a, b in zip(state["ee_position"], (0.55, 0.1, 0.45))) < 0.01
        refused = client.style("proud")
        assert not refused["ok"] and "unknown style" in refused["error"]
        assert client.style(strength=0.25)["strength"] == 0.25 == daemon.mode.stage.state.strength
        assert wait_for(lambda: any(e["kind"] == "style" for e in client.events()))
        assert wait_for(lambda: client.state(fresh=True)["strength"] == 0.25)
    assert daemon.exit_code == 0 and daemon.mode.status == Status.STOPPED


def test_a_dead_control_process_faults_the_daemon_withdraws_alive_and_exits_non_zero(restore_signals):
    with serving(config_for()) as (daemon, client):
        client.watch()
        send_for(client, 0.3)
        os.kill(daemon.mode.control.pid, signal.SIGKILL)
        started = time.monotonic()
        daemon.wait(duration=10.0)  # returns by itself
        assert time.monotonic() - started < 5.0
        assert daemon.exit_code == 1 and "control process ended" in daemon.failure
        assert daemon.mode.status == Status.FAULT and daemon.mode.faulted
        # the withdrawal reaches the client's session asynchronously (a loaded machine took longer than one query)
        assert wait_for(lambda: not client.daemon_alive(timeout=0.5), timeout=3.0)
        daemon.stop()
        events = []
        assert wait_for(lambda: events.extend(client.events()) or any("daemon failed" in e["message"]
                                                                       for e in events))
        assert any(e["kind"] == "status" and e["data"]["status"] == "fault" for e in events)


def test_a_fault_from_the_daemon_brakes_the_arm_in_the_control_process():
    with serving(config_for()) as (daemon, client):
        send_for(client, 0.3, (0.7, 0.35, 0.3))
        daemon.mode.fault("test: another thread failed")
        assert daemon.mode.faulted and not daemon.mode.at_rest  # not before the control process has it
        assert wait_for(lambda: daemon.mode.snapshot.status == Status.FAULT and daemon.mode.at_rest)
        assert daemon.mode.fault_reason == "test: another thread failed"
        accepted = daemon.mode.inbox.accepted
        resting = daemon.mode.snapshot.ee_position
        send_for(client, 0.3, (0.4, -0.2, 0.5))
        assert daemon.mode.inbox.accepted > accepted  # taken in, never obeyed
        assert max(abs(a - b) for a, b in zip(daemon.mode.snapshot.ee_position, resting)) < 1e-3


def _daemon_subprocess(tmp_path) -> tuple[subprocess.Popen, str]:
    endpoint = free_local_endpoint()
    config = tmp_path / "no-styles.yaml"
    config.write_text("policy:\n  styles: []\n")
    log = open(tmp_path / "daemon.log", "w")
    process = subprocess.Popen([sys.executable, "-m", "clients.cli", "daemon", "--listen", endpoint, "--no-record",
                                "--config", str(config)], stdout=log, stderr=subprocess.STDOUT,
                               env=dict(os.environ, RERUN_ANALYTICS="0"), start_new_session=True)
    with NpstClient(connect=[endpoint]) as client:
        client.wait_for_daemon(60.0)
    return process, endpoint


def test_ctrl_c_to_the_process_group_stops_the_daemon_and_its_control_process_cleanly(tmp_path):
    daemon, endpoint = _daemon_subprocess(tmp_path)
    try:
        (control,) = spawned_children(daemon.pid)  # the policy worker would be its child, not the daemon's
        os.killpg(daemon.pid, signal.SIGINT)  # what a terminal's Ctrl-C does: every process of the group
        assert daemon.wait(30.0) == 0, (tmp_path / "daemon.log").read_text()
        assert wait_for(lambda: gone(control), timeout=10.0)
        assert "stopped after" in (tmp_path / "daemon.log").read_text()
    finally:
        if daemon.poll() is None:
            os.killpg(daemon.pid, signal.SIGKILL)


def test_a_control_process_whose_daemon_was_killed_ends_by_itself(tmp_path):
    daemon, endpoint = _daemon_subprocess(tmp_path)
    try:
        control = spawned_children(daemon.pid)
        assert len(control) == 1
        daemon.kill()
        daemon.wait()
        assert wait_for(lambda: all(gone(pid) for pid in control), timeout=10.0)
    finally:
        if daemon.poll() is None:
            daemon.kill()


def scheduling_policies(pid: int) -> set[int]:
    """The scheduling policy of every thread of ``pid`` (0 ordinary, 1 SCHED_FIFO), from /proc."""
    policies = set()
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/stat") as handle:
            policies.add(int(handle.read().rsplit(")", 1)[1].split()[38]))
    return policies


@pytest.mark.parametrize("priority", [0, 10])
def test_the_control_process_runs_at_the_configured_real_time_priority_or_says_why_not(priority):
    watcher_endpoint = free_local_endpoint()
    config = config_for()
    config.zenoh.connect = [watcher_endpoint]  # the daemon reaches a client already watching: no event is missed
    config.control.realtime_priority = priority
    with NpstClient(connect=[], listen=[watcher_endpoint]) as client:
        client.watch()
        daemon = Daemon(config)
        daemon.start()
        try:
            events = []
            assert wait_for(lambda: events.extend(client.events()) or any("daemon started" in e["message"]
                                                                          for e in events))
            time.sleep(0.2)  # the control process's own events come through its link
            events.extend(client.events())
            said = [e["message"] for e in events if "real-time priority" in e["message"]]
            policies = scheduling_policies(daemon.mode.control.pid)
            if priority == 0:
                assert policies == {os.SCHED_OTHER} and not said
            elif policies == {os.SCHED_FIFO}:
                assert said == [f"control loop at real-time priority {priority} (SCHED_FIFO)"]
            else:  # not allowed here: ordinary scheduling, and the reason told
                assert policies == {os.SCHED_OTHER} and "without real-time priority" in said[0]
            assert scheduling_policies(os.getpid()) == {os.SCHED_OTHER}  # the daemon's own threads stay ordinary
        finally:
            daemon.stop()


def affinities(pid: int) -> set[frozenset[int]]:
    """The CPUs each thread of ``pid`` may run on."""
    return {frozenset(os.sched_getaffinity(int(task))) for task in os.listdir(f"/proc/{pid}/task")}


def test_with_cpus_of_its_own_the_loop_runs_there_and_the_daemon_and_policy_worker_on_the_others():
    from service.teleop.placement import place_process

    usable = set(os.sched_getaffinity(0))
    if len(usable) < 2:
        pytest.skip("one CPU: none to give the loop alone")
    loop_cpu = max(usable)
    config = config_for()
    config.policy.styles = ["calm"]  # a policy worker, started from the control process
    config.control.cpus = [loop_cpu]
    config.control.wait = "spin"
    try:
        with serving(config) as (daemon, client):
            control = daemon.mode.control.pid
            assert affinities(control) == {frozenset({loop_cpu})}
            (worker,) = spawned_children(control)
            assert affinities(worker) == {frozenset(usable - {loop_cpu})}
            assert affinities(os.getpid()) == {frozenset(usable - {loop_cpu})}  # Zenoh's threads too
            send_for(client, 1.0, (0.55, 0.1, 0.45))
            state = client.state(fresh=True)
            assert state["overruns"] <= 0.01 * state["sim_time"] * config.control.physics_rate_hz
            assert max(abs(a - b) for a, b in zip(state["ee_position"], (0.55, 0.1, 0.45))) < 0.01
    finally:
        place_process(usable)  # this test process is the daemon's: give the other tests every CPU back


def test_events_of_the_control_process_keep_the_time_they_happened_at(tmp_path):
    import threading

    from service.events import EventQueue
    from service.teleop.control_process import ControlProcess
    from service.teleop.inbox import CommandInbox

    config = config_for()
    config.policy.styles = ["angry"]
    config.policy.weights_dir = str(tmp_path)  # no weights there: the control process says so as it starts
    events = EventQueue()
    inbox = CommandInbox(config.robot.workspace, config.command, events, config.control.operator_policy)
    control = ControlProcess(config, inbox, events)
    control.start()
    started = time.time()  # the event was made before the control process said it was ready
    stop = threading.Event()
    runner = threading.Thread(target=control.run, args=(stop,))
    runner.start()
    try:
        received = []
        assert wait_for(lambda: received.extend(events.drain()) or any("not loaded" in e.message for e in received))
        (missing,) = [e for e in received if "not loaded" in e.message]
        assert missing.kind == "error" and missing.wall_time < started
    finally:
        stop.set()
        runner.join(10.0)
        control.stop()
