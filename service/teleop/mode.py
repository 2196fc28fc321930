"""Teleoperation of the Panda: operator commands, style policies, the 1 kHz Cartesian pipeline."""

from __future__ import annotations

import threading
import time

from service.bus import Bus
from service.config import DaemonConfig
from service.events import EventQueue
from service.mode import DaemonMode
from service.recording import Recorder
from service.teleop.loop import build_panda_loop
from service.teleop.recording import TeleopRecording, teleop_blueprint
from service.teleop.state import Status
from service.teleop.style_stage import StyleError
from service.wire import CommandRejected, decode_payload


class TeleopMode(DaemonMode):
    def __init__(self, config: DaemonConfig) -> None:
        self.config = config
        self.events = EventQueue()
        self.loop = build_panda_loop(config, self.events)
        self.inbox, self.stage, self.robot = self.loop.inbox, self.loop.stage, self.loop.robot
        self._recording = TeleopRecording(self.robot.link_geometry(), config.robot.workspace, config.recording.rate_hz)
        self._latencies_logged = 0
        self._policy_steps_logged = 0
        self._tick_stats: dict[str, float] = {}
        self._tick_stats_at = 0.0

    def declare(self, bus: Bus) -> None:
        limit = self.config.command.max_payload_bytes
        bus.subscribe("cmd", self.inbox.offer, max_bytes=limit,
                      on_oversize=lambda size: self.inbox.reject("oversize", f"payload of {size} bytes exceeds {limit}"))
        bus.serve("style", self.on_style_query)
        bus.watch_tokens("operator/**", self.inbox.operator_joined, self.inbox.operator_left)

    def start(self) -> None:
        self.stage.start(lambda: self.loop.latest_snapshot)
        self.events.put("info", f"teleop mode: styles {self.stage.state.available}")

    def run(self, stop: threading.Event) -> None:
        self.loop.run(stop)

    def stop(self) -> None:
        self.stage.stop()

    @property
    def sim_time(self) -> float:
        return self.loop.sim_time

    def fault(self, reason: str) -> None:
        """Brake the arm to rest and obey no more commands (another thread of the daemon failed)."""
        self.loop.fault(reason)

    @property
    def faulted(self) -> bool:
        return self.loop.status == Status.FAULT

    @property
    def at_rest(self) -> bool:
        return self.loop.at_rest

    def state_message(self) -> dict:
        self.inbox.flush_reports()
        message = self.loop.latest_snapshot.to_message()
        now = time.monotonic()
        if now - self._tick_stats_at >= 1.0:  # percentiles are costly: refresh them once a second
            self._tick_stats, self._tick_stats_at = self.loop.statistics.summary_us(), now
        message["tick_us"] = self._tick_stats
        return message

    def blueprint(self):
        return teleop_blueprint(self.config.recording.trail_seconds)

    def log_static(self, recorder: Recorder) -> None:
        self._recording.log_static(recorder)

    def record(self, recorder: Recorder) -> None:
        new_latencies, self._latencies_logged = self.loop.latencies.since(self._latencies_logged)
        self._recording.snapshot(recorder, self.loop.latest_snapshot, new_latencies)
        step = self.stage.latest_step
        if step is not None and self.stage.steps != self._policy_steps_logged:
            self._policy_steps_logged = self.stage.steps
            self._recording.policy_step(recorder, step)

    def summary(self) -> str:
        loop = self.loop
        stats = loop.statistics.summary_us()
        return (f"{loop.sim_time:.1f} s sim, real-time factor {loop.real_time_factor:.3f}, tick p50 {stats['p50']:.0f} us "
                f"p99 {stats['p99']:.0f} us max {stats['max']:.0f} us, overruns {loop.overruns}, "
                f"commands {self.inbox.accepted} accepted {self.inbox.rejected} rejected")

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
