"""What TEO's paint and iron modes share: a CGDA action executed online by the OET loop.

Threads: the control thread ticks TEO's physics and moves the searched joints to the current waypoint
through the joint executor (:class:`policies.cgda.motion.WaypointStepper`, Ruckig in joint space);
the planner thread perceives, evolves the next waypoint with mental executions on its own MuJoCo data,
and hands it over. Bus callbacks only store what they received; the control thread applies it.

The control thread is a :class:`service.pacing.PacedLoop`, the failure path every mode shares. A
fault (a control tick or the planner thread raised, or another thread of the daemon failed) takes no
more waypoints: the move under way is a rest-to-rest Ruckig trajectory within the joint limits, so
:meth:`OetMode.hold_on_fault` lets the arm finish it, come to rest and hold there; the daemon then
reports the fault and exits non-zero.

The status (:class:`service.oet.state.Status`) changes only through :meth:`OetMode.set_status`, which
publishes each change as a ``status`` event; the ``state`` message is the mode's snapshot dataclass.

A mode provides :meth:`perceive` and :meth:`snapshot`, and may hook :meth:`apply_messages` (each tick,
first), :meth:`after_step` (each tick, after the physics step), :meth:`on_motion_start`,
:meth:`on_motion_end`, :meth:`done_report` and :meth:`on_done`.
"""

from __future__ import annotations

import threading
import time
import traceback

import numpy as np

from policies.cgda.motion import MotionLimits, WaypointStepper
from policies.cgda.oet import OetPlanner, PerceivedState
from service.config import DaemonConfig
from service.events import EventQueue
from service.mode import DaemonMode
from service.oet.recording import ERROR_EVENT, STATUS_EVENT
from service.oet.state import OetSnapshot, Status
from service.pacing import PacedLoop
from service.recording import Recorder
from service.robots.teo import TeoBackend


class OetMode(DaemonMode):
    name = "oet"

    def __init__(self, config: DaemonConfig, robot: TeoBackend, planner: OetPlanner, recording) -> None:
        self.config = config
        self.events = EventQueue()
        self.robot = robot
        self.planner = planner
        low, high = config.teo.search_box()
        indices = config.teo.search_indices()
        self.motion = WaypointStepper(robot, indices, MotionLimits.of(config.teo.limits, indices), low, high)
        self.motion.hold(robot.joint_positions())
        self.sim_seconds = 0.0
        self.status = Status.PLANNING
        self.pacing = PacedLoop(robot.timestep)
        self._lock = threading.Lock()
        self._status_lock = threading.Lock()
        self._restart_planner = False
        self._waypoint: np.ndarray | None = None
        self._need_plan = threading.Event()
        self._need_plan.set()
        self._stop_planner = threading.Event()
        self._motion_started = 0.0
        self._ticks = 0
        self._recording = recording
        self._planner_thread: threading.Thread | None = None
        self.fault_reason: str | None = None

    # --- hooks ----------------------------------------------------------------------------
    def perceive(self) -> PerceivedState:
        raise NotImplementedError

    def apply_messages(self) -> None:
        """Apply what the bus callbacks stored (control thread)."""

    def after_step(self, ticks: int, finished: bool) -> None:
        """After each physics step; ``finished`` on the step that ends a move."""

    def on_motion_start(self) -> None: ...

    def on_motion_end(self) -> None: ...

    def done_report(self) -> tuple[str, dict]:
        """The ``status`` event's message and extra data when the action is over."""
        return f"{self.name} finished: {self.planner.status.reason}", {}

    def on_done(self) -> None:
        """The planner says the action is over (``planner.status.reason`` says why); after the event."""

    def snapshot(self) -> OetSnapshot:
        """The mode's ``state`` message as its snapshot dataclass (built from :meth:`base_fields`)."""
        raise NotImplementedError

    def restart(self) -> None:
        """Start the action again from what is perceived next (control thread)."""
        if self.faulted:
            return
        self._restart_planner = True
        self.set_status(Status.PLANNING)
        self._need_plan.set()

    def set_status(self, status: Status, message: str | None = None, **data: object) -> None:
        """Change the status and say so with a ``status`` event (any thread). A fault is final: after
        it, nothing but the fault is reported."""
        with self._status_lock:
            previous = self.status
            if previous == status or previous == Status.FAULT:
                return
            self.status = status
        self.events.put(STATUS_EVENT, message or f"{previous.label} -> {status.label}", previous=previous.label,
                        status=status.label, code=int(status), **data)

    # --- lifecycle ------------------------------------------------------------------------
    def start(self) -> None:
        self._planner_thread = threading.Thread(target=self._plan_loop, name="oet-planner", daemon=True)
        self._planner_thread.start()

    def stop(self) -> None:
        self.set_status(Status.STOPPED)
        self._stop_planner.set()
        self._need_plan.set()
        if self._planner_thread is not None:  # None: the daemon stopped before the mode started
            self._planner_thread.join(timeout=self.config.control.planner_stop_timeout_s)

    @property
    def sim_time(self) -> float:
        return self.sim_seconds

    # --- faults ---------------------------------------------------------------------------
    def fault(self, reason: str, detail: str = "") -> None:
        """Take no more waypoints; the move under way ends at rest (any thread)."""
        if self.fault_reason is not None:
            return
        self.fault_reason = reason
        self._waypoint = None
        self._stop_planner.set()
        self._need_plan.set()
        self.events.put(ERROR_EVENT, f"fault, the arm finishes its move and holds: {reason}", detail=detail,
                        code=int(Status.FAULT))
        self.set_status(Status.FAULT, reason=reason)

    @property
    def faulted(self) -> bool:
        return self.fault_reason is not None

    @property
    def at_rest(self) -> bool:
        return not self.motion.moving

    # --- control thread -------------------------------------------------------------------
    def run(self, stop: threading.Event) -> None:
        self.pacing.run(stop, self)

    def tick(self) -> None:
        """One physics step in normal operation (see :class:`service.pacing.PacedLoop`)."""
        self.apply_messages()
        waypoint = None if self.faulted else self._waypoint
        if waypoint is not None:
            self._waypoint = None
            self.motion.start(waypoint)
            self._motion_started = self.sim_seconds
            self.on_motion_start()
            self.set_status(Status.MOVING)
        finished = self.motion.tick()
        self._advance()
        self.after_step(self._ticks, finished)
        if finished and not self.faulted:
            self.planner.record_motion(self.sim_seconds - self._motion_started)
            self.on_motion_end()
            self.set_status(Status.PLANNING)
            self._need_plan.set()

    def hold_on_fault(self) -> None:
        """One physics step once faulted: no messages, no hooks, no new waypoint; the rest-to-rest move
        under way runs to its end and the joints hold there. If the joint executor itself fails, the
        last joint targets are held as they are."""
        try:
            self.motion.tick()
        except Exception:  # noqa: BLE001 - the executor is what failed: hold its last targets
            self.robot.command(self.motion.targets)
            self.robot.step()
            self.motion.moving = False
        self._advance()

    def _advance(self) -> None:
        self.sim_seconds += self.robot.timestep
        self._ticks += 1

    # --- planner thread -------------------------------------------------------------------
    def _plan_loop(self) -> None:
        try:
            self._plan_until_stopped()
        except Exception as error:  # noqa: BLE001 - whatever the planner raised, the arm must come to rest
            self.fault(f"planner failed: {error!r}", traceback.format_exc(limit=8))

    def _plan_until_stopped(self) -> None:
        while True:
            self._need_plan.wait()
            self._need_plan.clear()
            if self._stop_planner.is_set():
                return
            if self._restart_planner:
                self._restart_planner = False
                self.planner.reset()
            waypoint = self.planner.plan_next(self.perceive())
            if waypoint is None:
                message, data = self.done_report()
                self.set_status(Status.DONE, message, reason=self.planner.status.reason, **data)
                self.on_done()
                continue
            self._waypoint = waypoint

    # --- state and recording --------------------------------------------------------------
    def base_fields(self) -> dict:
        """The :class:`OetSnapshot` fields, for a mode's snapshot to add its own to."""
        status = self.planner.status
        return {
            "sim_time": self.sim_seconds,
            "wall_time": time.time(),
            "mode": self.name,
            "status": self.status,
            "joint_positions": self.robot.joint_positions().tolist(),
            "tool_position": self.robot.tool_position().tolist(),
            "goal_index": status.goal_index,
            "goals": self.planner.n,
            "evaluations": status.evaluations,
            "waypoints": status.steps,
            "last_rit_s": status.last_rit_s,
            "last_planning_s": status.last_planning_s,
            "last_motion_s": status.last_motion_s,
            "real_time_factor": self.pacing.real_time_factor,
            "overruns": self.pacing.overruns,
        }

    def state_message(self) -> dict:
        return self.snapshot().to_message()

    def median_planning(self) -> str:
        planning = self.planner.planning_times()
        return f"{1000 * float(np.median(planning)):.1f} ms" if len(planning) else "n/a"

    def blueprint(self):
        return self._recording.blueprint()

    def log_static(self, recorder: Recorder) -> None:
        self._recording.log_static(recorder)

    def record(self, recorder: Recorder) -> None:
        self._recording.record(recorder, self)
