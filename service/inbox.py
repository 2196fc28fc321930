"""Where operator commands land: decoded and validated on arrival, only the latest one kept."""

from __future__ import annotations

import threading
import time

from service.commands import Command, CommandRejected, decode_payload, parse_command
from service.config import CommandConfig, Workspace
from service.state import EventQueue


class CommandInbox:
    """Latest-value slot for commands, plus counters and operator presence.

    ``offer`` runs on the transport's callback thread: it does no I/O and never blocks beyond a
    short lock, so it is safe to call from a Zenoh callback.
    """

    def __init__(self, workspace: Workspace, config: CommandConfig, events: EventQueue) -> None:
        self._workspace = workspace
        self._config = config
        self._events = events
        self._lock = threading.Lock()
        self._latest: Command | None = None
        self._operators: set[str] = set()
        self.accepted = 0
        self.rejected = 0
        self.clamped = 0

    def offer(self, payload: bytes, encoding: str, received: float | None = None) -> Command | None:
        received = time.time() if received is None else received
        try:
            message = decode_payload(payload, encoding, self._config.max_payload_bytes)
            command = parse_command(message, received, self._workspace, self._config)
        except CommandRejected as rejection:
            with self._lock:
                self.rejected += 1
            self._events.put("rejected", rejection.detail, reason=rejection.reason)
            return None
        with self._lock:
            self.accepted += 1
            self.clamped += command.clamped
            self._latest = command
        if command.clamped:
            self._events.put("clamped", "target moved into the workspace", seq=command.seq)
        return command

    @property
    def latest(self) -> Command | None:
        return self._latest

    def operator_joined(self, token: str) -> None:
        with self._lock:
            self._operators.add(token)
        self._events.put("operator", f"operator {token} is live", token=token, live=True)

    def operator_left(self, token: str) -> None:
        with self._lock:
            self._operators.discard(token)
        self._events.put("operator", f"operator {token} left", token=token, live=False)

    @property
    def operator_count(self) -> int:
        return len(self._operators)
