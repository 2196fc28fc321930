"""The daemon: one Zenoh bus, one mode (teleop or paint), a control thread, an I/O thread, a recorder.

Threads: ``control`` ticks the mode's physics in real time; ``io`` publishes state and events and
feeds the recorder; Zenoh's own threads only hand data over. Style inference and planning run in the
mode's own worker process or thread.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from datetime import datetime, timezone
from pathlib import Path

from service.bus import Bus
from service.config import DaemonConfig
from service.mode import DaemonMode
from service.recording import Recorder

# The control thread must get the interpreter back quickly when it wakes for its next tick.
GIL_SWITCH_INTERVAL_S = 0.0002


def default_recording_path(directory: str, robot: str) -> Path:
    stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%SZ")
    return Path(directory) / f"{stamp}-{robot}.rrd"


def make_mode(config: DaemonConfig) -> DaemonMode:
    if config.robot.model == "teo":
        from service.paint_mode import PaintMode

        return PaintMode(config)
    from service.teleop_mode import TeleopMode

    return TeleopMode(config)


class Daemon:
    def __init__(self, config: DaemonConfig, record_path: Path | None = None, viewer_url: str | None = None) -> None:
        self.config = config
        self.robot_name = config.robot.name
        self.mode = make_mode(config)
        self.events = self.mode.events
        self.bus = Bus(config.zenoh, self.robot_name)
        if record_path is None and config.recording.enabled:
            record_path = default_recording_path(config.recording.directory, self.robot_name)
        self.recorder = None
        if record_path is not None or viewer_url:
            self.recorder = Recorder(config.recording, record_path, viewer_url, self.mode.blueprint(),
                                     self.mode.log_static)
        self._stop = threading.Event()
        self._threads: list[threading.Thread] = []

    def start(self) -> None:
        sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
        if self.recorder is not None:
            self.recorder.start()
        self.mode.start()
        self.bus.open()
        self.mode.declare(self.bus)
        self.bus.hold_token("alive")
        for name, target in (("control", self.mode.run), ("io", self._io)):
            thread = threading.Thread(target=target, args=(self._stop,), name=name, daemon=True)
            thread.start()
            self._threads.append(thread)
        self.events.put("info", f"daemon started: robot {self.robot_name}")

    def stop(self) -> None:
        if self._stop.is_set():
            return
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=5.0)
        self.mode.stop()
        self.events.put("status", "daemon stopped", status="stopped")
        self._publish_and_record()
        if self.recorder is not None:
            self.recorder.close()
        self.bus.close()

    def wait(self, duration: float | None = None) -> None:
        """Block until SIGINT/SIGTERM (or ``duration`` seconds); a second signal exits at once."""
        stop = threading.Event()

        def on_signal(*_) -> None:
            if stop.is_set():
                print("npst daemon: second signal, exiting without a clean stop", file=sys.stderr, flush=True)
                os._exit(130)
            stop.set()

        for signum in (signal.SIGINT, signal.SIGTERM):
            signal.signal(signum, on_signal)
        stop.wait(duration)
        stop.set()

    def _io(self, stop: threading.Event) -> None:
        period = 1.0 / self.config.control.state_rate_hz
        while not stop.wait(period):
            self._publish_and_record()

    def _publish_and_record(self) -> None:
        events = self.events.drain()
        try:
            self.bus.publish("state", self.mode.state_message())
            for event in events:
                self.bus.publish("events", event.to_message())
        except Exception as error:  # noqa: BLE001 - a failed publish must not end the daemon
            print(f"npst daemon: publish failed: {error}", file=sys.stderr)
        if self.recorder is not None:
            self.recorder.at(max(self.mode.sim_time, self.recorder.time))
            for event in events:
                self.recorder.event(event)
            self.mode.record(self.recorder)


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
        print(f"npst daemon: stopped after {daemon.mode.summary()}", flush=True)
    return 0
