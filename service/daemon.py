"""The teleoperation daemon: wires the bus, the control loop, the policy stage and the recorder.

Threads: ``control`` ticks the physics in real time; ``io`` publishes state and events and feeds
the recorder; Zenoh's own threads only hand commands to the inbox. Style inference runs in a child
process owned by the policy stage.
"""

from __future__ import annotations

import signal
import sys
import threading
import time
from datetime import datetime, timezone
from pathlib import Path

from service.bus import Bus
from service.commands import CommandRejected, decode_payload
from service.config import DaemonConfig
from service.control_loop import build_panda_loop
from service.policy_stage import StyleError
from service.recording import Recorder
from service.state import EventQueue

# The control thread must get the interpreter back quickly when it wakes for its next tick.
GIL_SWITCH_INTERVAL_S = 0.0002


def default_recording_path(directory: str, robot: str) -> Path:
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    return Path(directory) / f"{stamp}-{robot}.rrd"


class Daemon:
    def __init__(self, config: DaemonConfig, record_path: Path | None = None, viewer_url: str | None = None) -> None:
        self.config = config
        self.robot_name = config.robot.name
        self.events = EventQueue()
        self.loop = build_panda_loop(config, self.events)
        self.inbox, self.stage, self.robot = self.loop.inbox, self.loop.stage, self.loop.robot
        self.bus = Bus(config.zenoh, self.robot_name)
        if record_path is None and config.recording.enabled:
            record_path = default_recording_path(config.recording.directory, self.robot_name)
        self.recorder = None
        if record_path is not None or viewer_url:
            self.recorder = Recorder(config.recording, record_path, viewer_url, self.robot_name,
                                     self.robot.link_geometry(), config.robot.workspace)
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []
        self._latencies_logged = 0
        self._policy_steps_logged = 0

    # --- lifecycle ------------------------------------------------------------------------
    def start(self) -> None:
        sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
        if self.recorder is not None:
            self.recorder.start()
        self.stage.start(lambda: self.loop.latest_snapshot)
        self.bus.open()
        self.bus.subscribe("cmd", self.inbox.offer)
        self.bus.serve("style", self._on_style_query)
        self.bus.watch_tokens("operator/**", self.inbox.operator_joined, self.inbox.operator_left)
        self.bus.hold_token("alive")
        for name, target in (("control", self.loop.run), ("io", self._io)):
            thread = threading.Thread(target=target, args=(self._stop,), name=name, daemon=True)
            thread.start()
            self._threads.append(thread)
        self.events.put("info", f"daemon started: robot {self.robot_name}, styles {self.stage.state.available}")

    def stop(self) -> None:
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=5.0)
        self.stage.stop()
        self.events.put("status", "daemon stopped", status="stopped")
        self._publish_and_record(final=True)
        if self.recorder is not None:
            self.recorder.close()
        self.bus.close()

    def wait(self, duration: float | None = None) -> None:
        """Block until SIGINT/SIGTERM (or ``duration`` seconds)."""
        stop = threading.Event()
        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, lambda *_: stop.set())
        stop.wait(duration)

    # --- I/O thread -----------------------------------------------------------------------
    def _io(self, stop: threading.Event) -> None:
        period = 1.0 / self.config.control.state_rate_hz
        while not stop.wait(period):
            self._publish_and_record()

    def _publish_and_record(self, final: bool = False) -> None:
        snapshot = self.loop.latest_snapshot
        try:
            self.bus.publish("state", snapshot.to_message())
            for event in self.events.drain():
                self.bus.publish("events", event.to_message())
                if self.recorder is not None:
                    self.recorder.log_event(event, snapshot.sim_time)
        except Exception as error:  # noqa: BLE001 - a failed publish must not end the daemon
            print(f"npst daemon: publish failed: {error}", file=sys.stderr)
        if self.recorder is None:
            return
        latencies = self.loop.latencies
        new_latencies = latencies[self._latencies_logged:]
        self._latencies_logged += len(new_latencies)
        self.recorder.log_snapshot(snapshot, new_latencies)
        step = self.stage.latest_step
        if step is not None and self.stage.steps != self._policy_steps_logged:
            self._policy_steps_logged = self.stage.steps
            self.recorder.log_policy_step(step.sim_time, step.losses, step.content_window, step.generated_window,
                                          step.compute_ms)

    # --- queries --------------------------------------------------------------------------
    def _on_style_query(self, payload: bytes | None, encoding: str) -> dict:
        if payload is None:
            return {"ok": True, **self.stage.state.to_message()}
        try:
            request = decode_payload(payload, encoding, self.config.command.max_payload_bytes)
            if not isinstance(request, dict) or set(request) - {"style", "strength"}:
                raise StyleError("request must be a map with optional keys 'style' and 'strength'")
            state = self.stage.request(request.get("style"), request.get("strength"))
        except (CommandRejected, StyleError) as error:
            return {"ok": False, "error": str(error), **self.stage.state.to_message()}
        return {"ok": True, **state.to_message()}


def run_daemon(config: DaemonConfig, record_path: Path | None, viewer_url: str | None,
               duration: float | None = None) -> int:
    daemon = Daemon(config, record_path, viewer_url)
    daemon.start()
    where = ", ".join(config.zenoh.listen) or "default endpoints"
    print(f"npst daemon: robot '{daemon.robot_name}' ready on {where}; keys {daemon.bus.prefix}/*", flush=True)
    if daemon.recorder is not None and daemon.recorder.path is not None:
        print(f"npst daemon: recording to {daemon.recorder.path}", flush=True)
    try:
        daemon.wait(duration)
    finally:
        daemon.stop()
        stats = daemon.loop.statistics.summary_us()
        print(f"npst daemon: stopped after {daemon.loop.sim_time:.1f} s sim, real-time factor "
              f"{daemon.loop.real_time_factor:.3f}, tick p50 {stats['p50']:.0f} us p99 {stats['p99']:.0f} us "
              f"max {stats['max']:.0f} us, overruns {daemon.loop.overruns}", flush=True)
    return 0
