"""TEO paints a wall together with a person: CGDA's paint action executed online by the OET loop.

Threads: the control thread ticks TEO's physics, moves the searched joints to the current waypoint
(Ruckig, joint space, TEO's limits) and paints the live wall with the executed tool; the planner
thread perceives the wall (the collaborator's cells included), evolves the next waypoint with
mental executions on its own MuJoCo data, and hands it over. Collaborator messages on
``npst/<robot>/paint`` are only stored by the callback and applied by the control thread.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from policies.cgda.motion import MotionLimits, WaypointStepper
from policies.cgda.oet import OetPlanner, PerceivedState
from policies.cgda.paint import PAINTERS, LiveWall, PaintWall
from service.bus import Bus
from service.commands import CommandRejected, decode_payload
from service.config import DaemonConfig
from service.mode import DaemonMode
from service.pacing import RealTimeClock
from service.paint_recording import PaintRecording
from service.recording import Recorder
from service.robots.teo import TeoBackend, TeoMentalSimulator
from service.state import EventQueue


class PaintMode(DaemonMode):
    def __init__(self, config: DaemonConfig) -> None:
        self.config = config
        self.events = EventQueue()
        self.wall = PaintWall(config.cgda.paint)
        self.live = LiveWall(self.wall)
        self.robot = TeoBackend(config.teo, wall_cells=self.wall.centres)
        low, high = config.teo.search_box()
        indices = config.teo.search_indices()
        self.motion = WaypointStepper(self.robot, indices, MotionLimits.of(config.teo.limits, indices), low, high)
        self.planner = OetPlanner.from_config(TeoMentalSimulator(config.teo), self.wall, config.cgda,
                                              rng=np.random.default_rng(config.paint.seed))
        self.sim_seconds = 0.0
        self.status = "planning"
        self.wasted_waypoints = 0
        self.clock = RealTimeClock(self.robot.timestep)
        self._lock = threading.Lock()
        self._pending_cells: list[int] = []
        self._reset_requested = False
        self._restart_planner = False
        self._waypoint: np.ndarray | None = None
        self._need_plan = threading.Event()
        self._need_plan.set()
        self._stop_planner = threading.Event()
        self._motion_started = 0.0
        self._painted_before_motion = 0
        self._ticks = 0
        self._recording = PaintRecording(self.robot.link_geometry(), self.wall, config.recording.rate_hz)

    # --- bus ------------------------------------------------------------------------------
    def declare(self, bus: Bus) -> None:
        bus.subscribe("paint", self.on_paint_message)

    def on_paint_message(self, payload: bytes, encoding: str) -> None:
        """``{cells: [i, ...]}`` marks cells the collaborator painted; ``{reset: true}`` starts a fresh wall."""
        try:
            message = decode_payload(payload, encoding, self.config.command.max_payload_bytes)
            if not isinstance(message, dict) or not message or set(message) - {"cells", "reset"}:
                raise CommandRejected("bad_paint", "expected a map {cells: [indices]} or {reset: true}")
            cells = message.get("cells", [])
            if not isinstance(cells, list) or len(cells) > self.config.paint.max_cells_per_message or any(
                    isinstance(c, bool) or not isinstance(c, int) or not 0 <= c < self.wall.cell_count for c in cells):
                raise CommandRejected("bad_cells", f"'cells' must be a list of integers in [0, {self.wall.cell_count})")
            if "reset" in message and not isinstance(message["reset"], bool):
                raise CommandRejected("bad_reset", "'reset' must be true or false")
        except CommandRejected as rejection:
            self.events.put("rejected", rejection.detail, reason=rejection.reason)
            return
        with self._lock:
            if message.get("reset"):
                self._reset_requested = True
                self._pending_cells.clear()
            self._pending_cells.extend(cells)

    # --- lifecycle ------------------------------------------------------------------------
    def start(self) -> None:
        self._planner_thread = threading.Thread(target=self._plan_loop, name="oet-planner", daemon=True)
        self._planner_thread.start()
        self.events.put("info", f"paint mode: {self.wall.cell_count} cells, {self.planner.n} goals")

    def stop(self) -> None:
        self._stop_planner.set()
        self._need_plan.set()
        self._planner_thread.join(timeout=10.0)

    @property
    def sim_time(self) -> float:
        return self.sim_seconds

    # --- control thread -------------------------------------------------------------------
    def run(self, stop: threading.Event) -> None:
        while not stop.is_set():
            self.clock.wait()
            self.tick()

    def tick(self) -> None:
        self._apply_collaborator()
        waypoint = self._waypoint
        if waypoint is not None:
            self._waypoint = None
            self.motion.start(waypoint)
            self._motion_started = self.sim_seconds
            self._painted_before_motion = int(np.count_nonzero(self.live.state))
            self.status = "moving"
        finished = self.motion.tick()
        self.sim_seconds += self.robot.timestep
        self._ticks += 1
        if self._ticks % self.config.paint.paint_check_every == 0 or finished:
            self._paint(self.robot.tool_position())
        if finished:
            self.planner.record_motion(self.sim_seconds - self._motion_started)
            if int(np.count_nonzero(self.live.state)) == self._painted_before_motion:
                self.wasted_waypoints += 1
            self.status = "planning"
            self._need_plan.set()

    def _paint(self, tool: np.ndarray) -> None:
        for cell in self.live.paint_with_tool(tool[None, :]):
            self.events.put("paint", f"robot painted cell {cell}", cell=cell, painter="robot")

    def _apply_collaborator(self) -> None:
        if not self._pending_cells and not self._reset_requested:
            return
        with self._lock:
            cells, self._pending_cells = self._pending_cells, []
            reset, self._reset_requested = self._reset_requested, False
        if reset:
            self.live.reset()
            self._restart_planner = True
            self.wasted_waypoints = 0
            self.events.put("paint", "fresh wall", reset=True)
            self.status = "planning"
            self._need_plan.set()
        for cell in self.live.mark_collaborator(cells):
            self.events.put("paint", f"collaborator painted cell {cell}", cell=cell, painter="collaborator")

    # --- planner thread -------------------------------------------------------------------
    def _plan_loop(self) -> None:
        while True:
            self._need_plan.wait()
            self._need_plan.clear()
            if self._stop_planner.is_set():
                return
            if self._restart_planner:
                self._restart_planner = False
                self.planner.reset()
            perceived = PerceivedState(self.live.features(), self.robot.search_positions(), self.live.snapshot(),
                                       time.perf_counter())
            waypoint = self.planner.plan_next(perceived)
            if waypoint is None:
                self.status = "done"
                self.events.put("status", f"paint finished: {self.planner.status.reason}, "
                                f"{self.live.painted_percentage():.1f}% painted", status="done")
                if self.config.paint.restart_when_done:
                    with self._lock:
                        self._reset_requested = True
                continue
            self._waypoint = waypoint

    # --- state and recording --------------------------------------------------------------
    def state_message(self) -> dict:
        status = self.planner.status
        return {
            "sim_time": self.sim_seconds,
            "wall_time": time.time(),
            "mode": "paint",
            "status_name": self.status,
            "joint_positions": self.robot.joint_positions().tolist(),
            "tool_position": self.robot.tool_position().tolist(),
            "wall": [PAINTERS[int(v)] for v in self.live.state],
            "painted_percentage": self.live.painted_percentage(),
            "goal_index": status.goal_index,
            "goals": self.planner.n,
            "evaluations": status.evaluations,
            "waypoints": status.steps,
            "wasted_waypoints": self.wasted_waypoints,
            "last_rit_s": status.last_rit_s,
            "last_planning_s": status.last_planning_s,
            "last_motion_s": status.last_motion_s,
            "real_time_factor": self.clock.real_time_factor,
            "overruns": self.clock.overruns,
        }

    def blueprint(self):
        return self._recording.blueprint()

    def log_static(self, recorder: Recorder) -> None:
        self._recording.log_static(recorder)

    def record(self, recorder: Recorder) -> None:
        self._recording.record(recorder, self)

    def summary(self) -> str:
        status = self.planner.status
        planning = self.planner.planning_times()
        median = f"{1000 * float(np.median(planning)):.1f} ms" if len(planning) else "n/a"
        return (f"{self.sim_seconds:.1f} s sim, {self.live.painted_percentage():.1f}% painted, {status.steps} waypoints "
                f"({self.wasted_waypoints} wasted), {status.evaluations} evaluations, median planning {median}")
