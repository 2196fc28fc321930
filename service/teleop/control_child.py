"""Entry point of the control process: the 1 kHz loop on its main thread, a link thread beside it.

The main thread only ticks, in the paced loop every mode runs in (``ControlLoop.run``): commands
come from shared memory, snapshots, tick times and latencies go to shared memory, and nothing it
does waits on the daemon. The link thread answers the daemon's requests (style, fault, stop) and
every ``process_link_period_s`` passes on events (with their own wall time), style changes, policy
steps and the fault reason; it sleeps in ``poll`` in between, holding no lock the loop needs.
SIGINT is ignored: a Ctrl-C reaches the whole process group, and the daemon stops this process
itself once it has stopped taking commands. If the daemon's end of the pipe closes, the loop stops.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import traceback

from service.config import DaemonConfig
from service.events import EventQueue
from service.teleop.control_messages import (
    Events,
    Failed,
    FaultReported,
    FaultRequest,
    PolicyStepTaken,
    Ready,
    Stop,
    Stopped,
    StyleChanged,
    StyleReply,
    StyleRequest,
    ToControl,
)
from service.teleop.control_slots import CommandSlot, RingLatencies, RingTickStatistics, SharedInboxView, SnapshotSlot
from service.teleop.loop import ControlLoop, build_panda_loop
from service.teleop.placement import place_process
from service.teleop.shared_slots import SharedCounters, SharedRing
from service.teleop.style_stage import StyleError

# As in the daemon: the loop must get the interpreter back quickly from the link and policy threads.
GIL_SWITCH_INTERVAL_S = 0.0002


def take_realtime_priority(priority: int, events: EventQueue) -> None:
    """SCHED_FIFO for every thread of this process: the loop, and the threads that hold the interpreter
    now and then, or that numpy's BLAS may hand work to (were one of them preempted by an ordinary
    process meanwhile, the loop would wait as long). Processes and threads started later are ordinary;
    the policy worker is already running, and stays ordinary."""
    if priority == 0:
        return
    try:
        for task in os.listdir("/proc/self/task"):
            os.sched_setscheduler(int(task), os.SCHED_FIFO | os.SCHED_RESET_ON_FORK, os.sched_param(priority))
    except OSError as error:
        events.put("info", f"control loop without real-time priority {priority} ({error}): ordinary processes "
                           "may delay it; grant CAP_SYS_NICE or an rtprio limit, or set control.realtime_priority: 0")
        return
    events.put("info", f"control loop at real-time priority {priority} (SCHED_FIFO)")


class ChildLink:
    """The control process's side of the pipe (only this thread sends, once the loop runs)."""

    def __init__(self, conn, loop: ControlLoop, events: EventQueue, stop: threading.Event, period: float) -> None:
        self._conn = conn
        self._loop = loop
        self._events = events
        self._stop = stop
        self._period = period
        self._sent_style = loop.stage.state
        self._sent_steps = 0
        self._sent_fault: str | None = None

    def run(self) -> None:
        try:
            while not self._stop.is_set():
                if self._conn.poll(self._period):
                    self._handle(self._conn.recv())
                self.forward()
        except (EOFError, OSError):  # the daemon is gone: nobody to serve
            self._stop.set()
        except Exception as error:  # without its link the daemon cannot see the arm: brake it
            self._loop.fault(f"control link failed: {error!r}")
            raise

    def _handle(self, request: ToControl) -> None:
        if isinstance(request, Stop):
            self._stop.set()
        elif isinstance(request, FaultRequest):
            self._loop.fault(request.reason)
        elif isinstance(request, StyleRequest):
            try:
                error = None
                self._loop.stage.request(request.style, request.strength)
            except StyleError as rejected:
                error = str(rejected)
            self.forward()  # the style event before the answer, as when the stage was in the daemon
            self._conn.send(StyleReply(request.request_id, error, self._loop.stage.state))

    def forward(self) -> None:
        events = self._events.drain()
        if events:
            self._conn.send(Events(events))
        stage = self._loop.stage
        style = stage.state
        if style != self._sent_style:
            self._conn.send(StyleChanged(style))
            self._sent_style = style
        if stage.steps != self._sent_steps:
            self._sent_steps = stage.steps
            self._conn.send(PolicyStepTaken(stage.latest_step, stage.steps))
        reason = self._loop.fault_reason
        if reason is not None and reason != self._sent_fault:
            self._conn.send(FaultReported(reason))
            self._sent_fault = reason


def serve_control(conn, config: DaemonConfig, commands: CommandSlot, counters: SharedCounters,
                  snapshots: SnapshotSlot, tick_times: SharedRing, latencies: SharedRing,
                  latency_seqs: SharedRing) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    sys.setswitchinterval(GIL_SWITCH_INTERVAL_S)
    events = EventQueue()
    try:
        loop = build_panda_loop(config, events, SharedInboxView(commands, counters), on_snapshot=snapshots.write)
        loop.statistics, loop.latencies = RingTickStatistics(tick_times), RingLatencies(latencies, latency_seqs)
        loop.stage.start(lambda: loop.latest_snapshot)
    except Exception:  # noqa: BLE001 - told to the daemon, which refuses to start
        conn.send(Failed(traceback.format_exc(limit=5)))
        sys.exit(1)
    conn.send(Ready(loop.stage.state))
    stop = threading.Event()
    link = ChildLink(conn, loop, events, stop, config.control.process_link_period_s)
    link_thread = threading.Thread(target=link.run, name="control-link", daemon=True)
    link_thread.start()
    take_realtime_priority(config.control.realtime_priority, events)
    if config.control.cpus:  # after the policy worker started: it stays on the daemon's CPUs
        place_process(set(config.control.cpus))
        events.put("info", f"control loop on CPUs {sorted(config.control.cpus)}, waiting by {config.control.wait}")
    failure = None
    try:
        loop.run(stop)
    except Exception:  # noqa: BLE001 - e.g. braking itself failed: the daemon faults on our exit
        failure = traceback.format_exc(limit=5)
    stop.set()
    loop.stage.stop()
    link_thread.join()
    try:
        link.forward()
        conn.send(Failed(failure) if failure else Stopped())
    except (OSError, EOFError):
        pass
    sys.exit(1 if failure else 0)
