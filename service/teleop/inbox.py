"""Where operator commands land: rate-limited, decoded and validated on arrival, only the latest kept.

Also who may command: the live operators (liveliness tokens ``operator/<id>``), and under
``control.operator_policy`` ``exclusive`` or ``takeover`` the one active operator.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Callable

from service.config import CommandConfig, Workspace
from service.events import EventQueue
from service.teleop.command import Command, parse_command
from service.wire import CommandRejected, decode_payload

REPORT_PERIOD_S = 1.0  # rejections (and clamps) are reported at most once per reason per period, with a count
MAX_SENDERS = 256  # per-sender seq memory is bounded: hostile ids cannot grow it
RATE_BURST = 20  # commands let through back to back before the rate limit applies (a token bucket)


def operator_id(token: str) -> str:
    """``npst/panda/operator/abc`` -> ``abc``."""
    return token.rsplit("/", 1)[-1]


class _Coalescer:
    """Counts occurrences per reason; the first of a period is reported at once, the rest as one count."""

    def __init__(self, events: EventQueue, kind: str) -> None:
        self._events = events
        self._kind = kind
        self._pending: dict[str, tuple[int, str]] = {}
        self._reported_at: dict[str, float] = {}

    def add(self, reason: str, detail: str, now: float) -> None:
        if now - self._reported_at.get(reason, -1e18) >= REPORT_PERIOD_S:
            count = self._pending.pop(reason, (0, detail))[0] + 1
            self._report(reason, count, detail, now)
        else:
            count, first = self._pending.get(reason, (0, detail))
            self._pending[reason] = (count + 1, first)

    def flush(self, now: float) -> None:
        for reason, (count, detail) in list(self._pending.items()):
            if now - self._reported_at.get(reason, -1e18) >= REPORT_PERIOD_S:
                del self._pending[reason]
                self._report(reason, count, detail, now)

    def _report(self, reason: str, count: int, detail: str, now: float) -> None:
        self._reported_at[reason] = now
        message = detail if count == 1 else f"{count} x {reason} in the last second, e.g. {detail}"
        self._events.put(self._kind, message, reason=reason, count=count)


class CommandInbox:
    """Latest-value slot for commands, plus counters, operator presence and the active operator.

    ``offer`` runs on the transport's callback thread: it does no I/O and never blocks beyond a
    short lock, so it is safe to call from a Zenoh callback.
    """

    def __init__(self, workspace: Workspace, config: CommandConfig, events: EventQueue,
                 operator_policy: str = "any", clock: Callable[[], float] = time.monotonic,
                 wall_clock: Callable[[], float] = time.time) -> None:
        self._workspace = workspace
        self._config = config
        self._events = events
        self._policy = operator_policy
        self._clock = clock
        self._wall_clock = wall_clock
        self._lock = threading.Lock()
        self._latest: Command | None = None
        self._operators: OrderedDict[str, str] = OrderedDict()  # id -> token key, in order of arrival
        self._last_seq: OrderedDict[str, tuple[int, float]] = OrderedDict()  # sender -> (seq, received)
        self._tokens = float(RATE_BURST)
        self._tokens_at: float | None = None
        self._rejections = _Coalescer(events, "rejected")
        self._clamps = _Coalescer(events, "clamped")
        self.active_operator: str | None = None
        self.accepted = 0
        self.rejected = 0
        self.clamped = 0
        self.rejected_by_reason: dict[str, int] = {}

    def offer(self, payload: bytes, encoding: str, received: float | None = None,
              received_wall: float | None = None) -> Command | None:
        received = self._clock() if received is None else received
        try:
            with self._lock:  # Zenoh calls this from several threads: one bucket, updated by one at a time
                admitted = self._take_token(received)
            if not admitted:  # before decoding: a flood costs a few operations each
                raise CommandRejected("rate_limited", f"more than {self._config.max_rate_hz:g} commands per second")
            received_wall = self._wall_clock() if received_wall is None else received_wall
            message = decode_payload(payload, encoding, self._config.max_payload_bytes)
            command = parse_command(message, received, self._workspace, self._config, received_wall)
            with self._lock:
                self._admit(command)
                self.accepted += 1
                self.clamped += command.clamped
                self._latest = command
                if command.clamped:
                    self._clamps.add("out_of_workspace", "target moved into the workspace", received)
        except CommandRejected as rejection:
            self.reject(rejection.reason, rejection.detail, received)
            return None
        return command

    def _take_token(self, now: float) -> bool:
        elapsed = 0.0 if self._tokens_at is None else max(0.0, now - self._tokens_at)
        self._tokens_at = now
        self._tokens = min(float(RATE_BURST), self._tokens + elapsed * self._config.max_rate_hz)
        if self._tokens < 1.0:
            return False
        self._tokens -= 1.0
        return True

    def reject(self, reason: str, detail: str, now: float | None = None) -> None:
        """Count a rejection (also one the transport made before the inbox saw the bytes)."""
        now = self._clock() if now is None else now
        with self._lock:
            self.rejected += 1
            self.rejected_by_reason[reason] = self.rejected_by_reason.get(reason, 0) + 1
            self._rejections.add(reason, detail, now)

    def flush_reports(self) -> None:
        """Publish the counts held back for the current second (called from the I/O thread)."""
        now = self._clock()
        with self._lock:
            self._rejections.flush(now)
            self._clamps.flush(now)

    def _admit(self, command: Command) -> None:
        """Operator policy and sequence checks; raises CommandRejected. Caller holds the lock."""
        if self._policy != "any":
            if command.operator is None or command.operator not in self._operators:
                raise CommandRejected("not_operator", "commands need the id of a live operator token "
                                                      f"(policy {self._policy})")
            if self.active_operator is None:
                self._hand_over(command.operator, "free")
            elif command.operator != self.active_operator:
                if self._policy == "exclusive":
                    raise CommandRejected("not_operator", f"operator {self.active_operator} is in control")
                self._hand_over(command.operator, "takeover")
        # Per operator: senders without an id cannot be told apart, so their seqs are not compared.
        sender = command.operator
        if command.seq is not None and sender is not None:
            last = self._last_seq.get(sender)
            if last is not None and command.seq < last[0] and command.received - last[1] < self._config.seq_reset_s:
                raise CommandRejected("old_seq", f"seq {command.seq} is lower than the sender's last {last[0]}")
            self._last_seq[sender] = (command.seq, command.received)
            self._last_seq.move_to_end(sender)
            if len(self._last_seq) > MAX_SENDERS:
                self._last_seq.popitem(last=False)

    def _hand_over(self, new: str | None, reason: str) -> None:
        previous, self.active_operator = self.active_operator, new
        what = f"operator {new} in control" if new else "no operator in control"
        self._events.put("operator", f"{what} ({reason}; was {previous})", active=new, previous=previous,
                         reason=reason)

    @property
    def latest(self) -> Command | None:
        return self._latest

    def operator_joined(self, token: str) -> None:
        ident = operator_id(token)
        with self._lock:
            self._operators[ident] = token
        self._events.put("operator", f"operator {ident} is live", token=token, live=True)

    def operator_left(self, token: str) -> None:
        ident = operator_id(token)
        with self._lock:
            self._operators.pop(ident, None)
            self._last_seq.pop(ident, None)
            if ident == self.active_operator:
                self._hand_over(None, "token_lost")
        self._events.put("operator", f"operator {ident} left", token=token, live=False)

    @property
    def live_operators(self) -> list[str]:
        """Ids of the live operator tokens, in order of arrival."""
        with self._lock:
            return list(self._operators)

    @property
    def operator_count(self) -> int:
        """Live operators that may command: all of them under ``any``, else the active one (0 or 1)."""
        if self._policy == "any":
            return len(self._operators)
        return int(self.active_operator is not None and self.active_operator in self._operators)
