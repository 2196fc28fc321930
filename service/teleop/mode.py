"""Teleoperation of the Panda: operator commands, style policies, the 1 kHz Cartesian pipeline.

The inbox lives here, on the bus's side: commands are decoded and validated on Zenoh's callback
threads. The loop that obeys them runs where ``control.isolation`` says (see ``control``).
"""

from __future__ import annotations

import threading
import time

from service.bus import Bus
from service.config import DaemonConfig
from service.events import EventQueue
from service.mode import DaemonMode
from service.recording import Recorder
from service.teleop.control import make_control
from service.teleop.inbox import CommandInbox
from service.teleop.recording import TeleopRecording, teleop_blueprint
from service.teleop.state import Snapshot, Status
from service.teleop.style_stage import StyleError
from service.wire import CommandRejected, decode_payload


class TeleopMode(DaemonMode):
    def __init__(self, config: DaemonConfig) -> None:
        self.config = config
        self.events = EventQueue()
        self.inbox = CommandInbox(config.robot.workspace, config.command, self.events, config.control.operator_policy)
        self.control = make_control(config, self.inbox, self.events)
        self.stage = self.control.stage
        self._recording = TeleopRecording(self.control.link_geometry, config.robot.workspace, config.recording.rate_hz)
        self._latencies_logged = 0
        self._policy_steps_logged = 0
        self._tick_stats: dict[str, float] = {}
        self._tick_stats_at = 0.0

    def declare(self, bus: Bus) -> None:
        limit = self.config.command.max_payload_bytes
        bus.subscribe("cmd", self._on_command, max_bytes=limit, on_oversize=self._on_oversize)
        bus.serve("style", self.on_style_query)
        bus.watch_tokens("operator/**", self._on_operator_joined, self._on_operator_left)

    # Zenoh callback threads: the inbox decides, the control loop is told.
    def _on_command(self, payload: bytes, encoding: str) -> None:
        self.inbox.offer(payload, encoding)
        self.control.inbox_changed()

    def _on_oversize(self, size: int) -> None:
        self.inbox.reject("oversize", f"payload of {size} bytes exceeds {self.config.command.max_payload_bytes}")
        self.control.inbox_changed()

    def _on_operator_joined(self, token: str) -> None:
        self.inbox.operator_joined(token)
        self.control.inbox_changed()

    def _on_operator_left(self, token: str) -> None:
        self.inbox.operator_left(token)
        self.control.inbox_changed()

    def start(self) -> None:
        self.control.start()
        self.events.put("info", f"teleop mode: styles {self.stage.state.available}")

    def run(self, stop: threading.Event) -> None:
        self.control.run(stop)

    def stop(self) -> None:
        self.control.stop()

    @property
    def snapshot(self) -> Snapshot:
        """The control loop's latest snapshot (taken at the state rate)."""
        return self.control.snapshot()

    @property
    def status(self) -> Status:
        return self.control.status

    @property
    def sim_time(self) -> float:
        return self.control.snapshot().sim_time

    def fault(self, reason: str) -> None:
        """Brake the arm to rest and obey no more commands (another thread of the daemon failed)."""
        self.control.fault(reason)

    @property
    def faulted(self) -> bool:
        return self.control.faulted

    @property
    def fault_reason(self) -> str | None:
        return self.control.fault_reason

    @property
    def at_rest(self) -> bool:
        return self.control.at_rest

    def state_message(self) -> dict:
        self.inbox.flush_reports()
        message = self.control.snapshot().to_message()
        now = time.monotonic()
        if now - self._tick_stats_at >= 1.0:  # percentiles are costly: refresh them once a second
            self._tick_stats, self._tick_stats_at = self.control.tick_times.summary_us(), now
        message["tick_us"] = self._tick_stats
        return message

    def blueprint(self):
        return teleop_blueprint(self.config.recording.trail_seconds)

    def log_static(self, recorder: Recorder) -> None:
        self._recording.log_static(recorder)

    def record(self, recorder: Recorder) -> None:
        new_latencies, self._latencies_logged = self.control.latencies.since(self._latencies_logged)
        self._recording.snapshot(recorder, self.control.snapshot(), new_latencies)
        step = self.stage.latest_step
        if step is not None and self.stage.steps != self._policy_steps_logged:
            self._policy_steps_logged = self.stage.steps
            self._recording.policy_step(recorder, step)

    def summary(self) -> str:
        snapshot = self.control.snapshot()
        stats = self.control.tick_times.summary_us()
        return (f"{snapshot.sim_time:.1f} s sim, real-time factor {snapshot.real_time_factor:.3f}, tick p50 "
                f"{stats['p50']:.0f} us p99 {stats['p99']:.0f} us max {stats['max']:.0f} us, overruns "
                f"{snapshot.overruns}, commands {self.inbox.accepted} accepted {self.inbox.rejected} rejected "
                f"({self.config.control.isolation})")

    def on_style_query(self, payload: bytes | None, encoding: str) -> dict:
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
