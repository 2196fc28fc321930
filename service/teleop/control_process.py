"""The 1 kHz loop in a control process of its own (``control.isolation: process``), as seen from the daemon.

The daemon's process keeps the Zenoh bus, the inbox (decoding and validation on Zenoh's callback
threads), publishing, recording and supervision; none of it shares an interpreter with the loop.
The control process (``control_child``, started with ``spawn``: Zenoh sessions do not survive a
fork) owns the robot, the IK, the smoother and the policy stage with its worker.

- Commands and counters go to it, and snapshots, tick times and latencies come back, through
  shared memory that neither side waits on (``control_slots``).
- Events (each with the wall time it happened at), style changes, policy steps and fault reasons
  come back over a pipe (``control_messages``), which the daemon's control thread reads; style requests and faults go the
  other way and carry the request's id.
- A control process that dies faults the mode: the daemon's control thread raises, so the daemon
  reports, withdraws ``alive`` and exits 1 as for any failed thread.
"""

from __future__ import annotations

import atexit
import itertools
import multiprocessing
import threading
import time
from dataclasses import dataclass, field
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess

from service.config import DaemonConfig
from service.events import EventQueue
from service.robots.base import LinkGeometry
from service.robots.panda import LINK_BODIES, PANDA_SHAPES
from service.teleop.command import Command
from service.teleop.control import LATENCY_RING
from service.teleop.control_messages import (
    Events,
    Failed,
    FaultReported,
    FaultRequest,
    FromControl,
    PolicyStepTaken,
    Ready,
    Stop,
    Stopped,
    StyleChanged,
    StyleReply,
    StyleRequest,
    ToControl,
)
from service.teleop.control_slots import (
    ACCEPTED,
    OPERATORS,
    REJECTED,
    CommandSlot,
    RingLatencies,
    RingTickStatistics,
    SnapshotSlot,
)
from service.teleop.inbox import CommandInbox
from service.teleop.loop import RawSnapshot, build_snapshot
from service.teleop.placement import PlacementError, other_cpus, place_process
from service.teleop.shared_slots import SharedCounters, SharedRing
from service.teleop.state import Snapshot, Status
from service.teleop.style_stage import NO_STYLE, PolicyStep, StyleError, StyleState


class ControlProcessFailed(RuntimeError):
    """The control process could not start, or ended without being asked to."""


def panda_link_geometry() -> list[LinkGeometry]:
    """The display shapes the recording needs before the control process exists (the backend's table)."""
    return [LinkGeometry(shape.body, shape.radius, shape.start, shape.end) for shape in PANDA_SHAPES]


class RemoteStage:
    """The policy stage of the control process, as the daemon's threads use it."""

    def __init__(self, control: ControlProcess, strength: float) -> None:
        self._control = control
        self.current = StyleState(NO_STYLE, strength, [NO_STYLE])
        self.latest_step: PolicyStep | None = None
        self.steps = 0

    @property
    def state(self) -> StyleState:
        return self.current

    def request(self, style: str | None = None, strength: float | None = None) -> StyleState:
        """Validated and applied by the stage itself; raises StyleError as it would."""
        return self._control.style_request(style, strength)


@dataclass
class _Waiter:
    done: threading.Event = field(default_factory=threading.Event)
    reply: StyleReply | None = None


class ControlProcess:
    def __init__(self, config: DaemonConfig, inbox: CommandInbox, events: EventQueue) -> None:
        self._config = config
        self._inbox = inbox
        self._events = events
        self._context = multiprocessing.get_context("spawn")
        self._commands = CommandSlot(self._context)
        self._counters = SharedCounters(self._context, 3)
        self._snapshots = SnapshotSlot(self._context, len(config.robot.home), list(LINK_BODIES))
        self.tick_times = RingTickStatistics(SharedRing(self._context, config.control.tick_stats_window))
        self.latencies = RingLatencies(SharedRing(self._context, LATENCY_RING), SharedRing(self._context, LATENCY_RING))
        self.stage = RemoteStage(self, config.policy.strength)
        self.link_geometry = panda_link_geometry()
        self._process: BaseProcess | None = None
        self._conn: Connection | None = None
        self._send_lock = threading.Lock()  # the pipe is written by the query, I/O and control threads
        self._write_lock = threading.Lock()  # the shared slots have one writer: whichever Zenoh thread holds this
        self._written: Command | None = None
        self._request_ids = itertools.count(1)
        self._waiters: dict[int, _Waiter] = {}
        self._fault_requested: str | None = None
        self._fault_reported: str | None = None  # the loop's own reason, from the control process
        self._death: str | None = None
        self._stopping = False
        self._cached: tuple[int, StyleState, Snapshot] | None = None
        self._last_raw: RawSnapshot | None = None

    # --- lifecycle ------------------------------------------------------------------------
    def start(self) -> None:
        from service.teleop.control_child import serve_control  # noqa: PLC0415 - the child's entry point

        timeout = self._config.control.process_start_timeout_s
        if self._config.control.cpus:
            # The whole daemon (Zenoh's threads included) off the loop's CPUs, before the control process
            # and its policy worker are started from here and inherit it; the control process then moves itself.
            try:
                place_process(other_cpus(self._config.control.cpus))
            except PlacementError as error:
                raise ControlProcessFailed(str(error)) from None
        parent, child = self._context.Pipe()
        # Not daemonic: a daemonic process may not start the policy worker. So that an interpreter that
        # exits without stopping the daemon does not wait on it forever, it is ended at exit.
        self._process = self._context.Process(
            target=serve_control, name="npst-control",
            args=(child, self._config, self._commands, self._counters, self._snapshots, self.tick_times.ring,
                  self.latencies.ring, self.latencies.seqs))
        self._process.start()
        atexit.register(self._kill)
        child.close()
        self._conn = parent
        try:
            if not parent.poll(timeout):
                raise ControlProcessFailed(f"the control process did not start within {timeout:g} s")
            message = parent.recv()
        except (EOFError, OSError):
            self._process.join(1.0)
            message = Failed(f"the control process exited while starting (code {self._process.exitcode})")
        except ControlProcessFailed:
            self._kill()
            raise
        if not isinstance(message, Ready):
            self._kill()
            raise ControlProcessFailed(message.detail if isinstance(message, Failed) else repr(message))
        self.stage.current = message.style  # its events (style weights missing, ...) follow over the link

    @property
    def pid(self) -> int | None:
        return None if self._process is None else self._process.pid

    def run(self, stop: threading.Event) -> None:
        """Hand over what the control process sends until ``stop``, then stop it."""
        period = self._config.control.process_link_period_s
        while not stop.is_set():
            self._receive_all(wait=period)
            if self._death is not None:
                raise ControlProcessFailed(self._death)
        self._shutdown()

    def stop(self) -> None:
        """After ``run`` has ended (or never ran): make sure the control process is gone."""
        if self._process is not None and self._process.is_alive():
            self._shutdown()
        if self._conn is not None:
            self._conn.close()
            self._conn = None

    def _shutdown(self) -> None:
        self._stopping = True
        process = self._process
        if process is None:
            return
        self._send(Stop())
        deadline = time.monotonic() + self._config.control.process_stop_timeout_s
        while process.is_alive() and time.monotonic() < deadline:
            if isinstance(self._receive_all(wait=min(0.05, max(0.0, deadline - time.monotonic()))), Stopped):
                break
        process.join(max(0.0, deadline - time.monotonic()))
        self._kill()

    def _kill(self) -> None:
        atexit.unregister(self._kill)
        if self._process is None or not self._process.is_alive():
            return
        self._process.terminate()
        self._process.join(2.0)
        if self._process.is_alive():
            self._process.kill()
            self._process.join()

    # --- the pipe ---------------------------------------------------------------------------
    def _send(self, message: ToControl) -> bool:
        with self._send_lock:
            if self._conn is None:
                return False
            try:
                self._conn.send(message)
                return True
            except (OSError, ValueError):  # closed or broken
                return False

    def _receive_all(self, wait: float = 0.0) -> FromControl | None:
        """Take every message waiting (after up to ``wait`` s for the first); the last one taken."""
        message = None
        conn, process = self._conn, self._process
        if conn is None or process is None:
            return None
        try:
            ready = conn.poll(wait)
            while ready:
                message = conn.recv()
                self._take(message)
                ready = conn.poll(0)
        except (EOFError, OSError):
            process.join(0.5)
            if not self._stopping and self._death is None:
                self._death = f"the control process ended (exit code {process.exitcode})"
        return message

    def _take(self, message: FromControl) -> None:
        if isinstance(message, Events):
            for event in message.events:
                self._events.put_event(event)  # stamped when it happened, not when it got here
        elif isinstance(message, StyleChanged):
            self.stage.current = message.style
        elif isinstance(message, PolicyStepTaken):
            self.stage.latest_step, self.stage.steps = message.step, message.steps
        elif isinstance(message, FaultReported):
            self._fault_reported = message.reason
        elif isinstance(message, StyleReply):
            waiter = self._waiters.get(message.request_id)
            if waiter is not None:  # else its requester gave up waiting
                waiter.reply = message
                waiter.done.set()
        elif isinstance(message, Failed) and not self._stopping:
            self._death = f"the control process failed: {message.detail}"

    def style_request(self, style: str | None, strength: float | None) -> StyleState:
        """On a query thread: ask the stage, wait for its answer (at most ``process_reply_timeout_s``)."""
        request_id = next(self._request_ids)
        waiter = self._waiters[request_id] = _Waiter()
        try:
            if not self._send(StyleRequest(request_id, style, strength)):
                raise StyleError("the control process is not running")
            timeout = self._config.control.process_reply_timeout_s
            if not waiter.done.wait(timeout):
                raise StyleError(f"the control process did not answer within {timeout:g} s; nothing was changed")
        finally:
            del self._waiters[request_id]
        reply = waiter.reply
        assert reply is not None  # set before done
        self.stage.current = reply.style
        if reply.error is not None:
            raise StyleError(reply.error)
        return reply.style

    # --- commands (Zenoh callback threads) -------------------------------------------------
    def inbox_changed(self) -> None:
        inbox = self._inbox
        with self._write_lock:
            latest = inbox.latest
            if latest is not None and latest is not self._written:
                self._commands.write(latest)
                self._written = latest
            counters = self._counters.values
            counters[ACCEPTED], counters[REJECTED], counters[OPERATORS] = (inbox.accepted, inbox.rejected,
                                                                           inbox.operator_count)

    # --- fault, status, snapshots ---------------------------------------------------------------
    def fault(self, reason: str) -> None:
        """Brake the arm to rest and obey no more commands. A control process already gone cannot brake:
        the events that a brake would have given are sent from here."""
        if self._fault_requested is not None:
            return
        self._fault_requested = reason
        if self._death is None and self._send(FaultRequest(reason)):
            return
        previous = self._raw().status.name.lower()
        self._events.put("error", f"fault, the control process is gone: {reason}", code=int(Status.FAULT))
        self._events.put("status", f"{previous} -> fault", previous=previous, status="fault", code=int(Status.FAULT))

    @property
    def faulted(self) -> bool:
        if self._fault_reported is not None or self._fault_requested is not None or self._death is not None:
            return True
        return self._last_raw is not None and self._raw().status == Status.FAULT  # even if its link thread failed

    @property
    def fault_reason(self) -> str | None:
        return self._fault_reported or self._fault_requested or self._death

    @property
    def status(self) -> Status:
        if self._death is not None or self._fault_requested is not None:
            return Status.FAULT
        return self._raw().status

    @property
    def at_rest(self) -> bool:
        """From the latest snapshot; after a fault only once the control process has taken it."""
        if self._death is not None:
            return True  # nothing moves any more
        raw = self._raw()
        if self.faulted and raw.status != Status.FAULT:
            return False
        return float(abs(raw.joint_velocities).max()) < self._config.robot.joints.at_rest_speed

    def _raw(self) -> RawSnapshot:
        raw = self._snapshots.read()
        if raw is not None:
            self._last_raw = raw
        if self._last_raw is None:
            raise ControlProcessFailed("the control process has not written a snapshot yet")
        return self._last_raw

    def snapshot(self) -> Snapshot:
        version, style = self._snapshots.version, self.stage.current
        cached = self._cached
        if cached is not None and cached[0] == version and cached[1] is style:
            return cached[2]
        snapshot = build_snapshot(self._raw(), style.style, style.strength, "teleop")
        self._cached = (version, style, snapshot)
        return snapshot
