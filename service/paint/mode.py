"""TEO paints a wall together with a person: CGDA's paint action executed online by the OET loop.

The OET machinery (threads, joint executor, planner hand-over) is :class:`service.oet.mode.OetMode`;
here the wall: the executed tool paints the live wall, the planner perceives it (the collaborator's
cells included), and collaborator messages on ``npst/<robot>/paint`` are only stored by the callback
and applied by the control thread.
"""

from __future__ import annotations

import time

import numpy as np

from policies.cgda.oet import OetPlanner, PerceivedState
from policies.cgda.paint import PAINTERS, LiveWall, PaintWall
from service.bus import Bus
from service.config import DaemonConfig
from service.oet.mode import OetMode
from service.oet.recording import INFO_EVENT, REJECTED_EVENT
from service.paint.recording import COLLABORATOR_PAINTER, PAINT_EVENT, ROBOT_PAINTER, PaintRecording
from service.paint.state import PaintSnapshot
from service.robots.teo import TeoBackend, TeoMentalSimulator
from service.wire import CommandRejected, decode_payload


class PaintMode(OetMode):
    name = "paint"

    def __init__(self, config: DaemonConfig) -> None:
        self.wall = PaintWall(config.cgda.paint)
        self.live = LiveWall(self.wall)
        robot = TeoBackend(config.teo, wall_cells=self.wall.centres)
        planner = OetPlanner.from_config(TeoMentalSimulator(config.teo), self.wall, config.cgda,
                                         rng=np.random.default_rng(config.paint.seed))
        super().__init__(config, robot, planner,
                         PaintRecording(robot.link_geometry(), self.wall, config.recording.rate_hz))
        self.wasted_waypoints = 0
        self._pending_cells: list[int] = []
        self._reset_requested = False
        self._painted_before_motion = 0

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
            self.events.put(REJECTED_EVENT, rejection.detail, reason=rejection.reason)
            return
        with self._lock:
            if message.get("reset"):
                self._reset_requested = True
                self._pending_cells.clear()
            self._pending_cells.extend(cells)

    def start(self) -> None:
        super().start()
        self.events.put(INFO_EVENT, f"paint mode: {self.wall.cell_count} cells, {self.planner.n} goals")

    # --- OetMode hooks --------------------------------------------------------------------
    def perceive(self) -> PerceivedState:
        began = time.perf_counter()
        return PerceivedState(self.live.features(), self.robot.search_positions(), self.live.snapshot(), began)

    def on_motion_start(self) -> None:
        self._painted_before_motion = int(np.count_nonzero(self.live.state))

    def after_step(self, ticks: int, finished: bool) -> None:
        if ticks % self.config.paint.paint_check_every == 0 or finished:
            for cell in self.live.paint_with_tool(self.robot.tool_position()[None, :]):
                self.events.put(PAINT_EVENT, f"robot painted cell {cell}", cell=cell, painter=ROBOT_PAINTER)

    def on_motion_end(self) -> None:
        if int(np.count_nonzero(self.live.state)) == self._painted_before_motion:
            self.wasted_waypoints += 1

    def done_report(self) -> tuple[str, dict]:
        painted = self.live.painted_percentage()
        return (f"paint finished: {self.planner.status.reason}, {painted:.1f}% painted",
                {"painted_percentage": painted})

    def on_done(self) -> None:
        if self.config.paint.restart_when_done:
            with self._lock:
                self._reset_requested = True

    def apply_messages(self) -> None:
        if not self._pending_cells and not self._reset_requested:
            return
        with self._lock:
            cells, self._pending_cells = self._pending_cells, []
            reset, self._reset_requested = self._reset_requested, False
        if reset:
            self.live.reset()
            self.wasted_waypoints = 0
            self.events.put(PAINT_EVENT, "fresh wall", reset=True)
            self.restart()
        for cell in self.live.mark_collaborator(cells):
            self.events.put(PAINT_EVENT, f"collaborator painted cell {cell}", cell=cell, painter=COLLABORATOR_PAINTER)

    # --- state ----------------------------------------------------------------------------
    def snapshot(self) -> PaintSnapshot:
        return PaintSnapshot(**self.base_fields(), wall=[PAINTERS[int(v)] for v in self.live.state],
                             painted_percentage=self.live.painted_percentage(), wasted_waypoints=self.wasted_waypoints)

    def summary(self) -> str:
        status = self.planner.status
        return (f"{self.sim_seconds:.1f} s sim, {self.live.painted_percentage():.1f}% painted, {status.steps} waypoints "
                f"({self.wasted_waypoints} wasted), {status.evaluations} evaluations, median planning "
                f"{self.median_planning()}")
