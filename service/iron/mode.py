"""TEO irons: CGDA's iron action (generalized from the demonstrations, or the built-in one when they
are absent) executed online by the OET loop, on the iron scene with real MuJoCo contact.

Perception reads the sole's position, the board and the wrist force sensor (the mean of the last
``cgda.iron.sensing_s``); the features are relative to the board, so when the board is moved the
action moves with it. Messages on ``npst/<robot>/iron`` (stored by the callback, applied by the
control thread):

- ``{board: [dx, dy, dz]}`` moves the board (m), ``{push: [fx, fy, fz], duration: s}`` pushes the
  forearm (N): disturbances OET recovers from at its next perception (an action already over starts
  again from where the iron is);
- ``{restart: true}``, once the action is over: back to the start pose, then iron again.
"""

from __future__ import annotations

import time
from collections import deque
from pathlib import Path

import numpy as np

from policies.cgda.config import GeneralizationConfig
from policies.cgda.demonstrations import DemonstrationsMissing
from policies.cgda.generalization import GeneralizedAction, generalize
from policies.cgda.iron import (
    IronTask,
    iron_oet,
    iron_optimizer,
    iron_stops,
    joints_for,
    load_iron_demonstrations,
    sensed_state,
)
from policies.cgda.mental import MentalExecutor
from policies.cgda.oet import OetPlanner, PerceivedState
from policies.cgda.optimizers import make_optimizer
from service.bus import Bus
from service.config import DaemonConfig
from service.iron.recording import DISTURBANCE_EVENT, IronRecording
from service.iron.state import IronSnapshot
from service.oet.mode import OetMode
from service.oet.recording import INFO_EVENT, REJECTED_EVENT
from service.oet.state import Status
from service.robots.teo import TeoBackend, TeoMentalSimulator
from service.wire import CommandRejected, decode_payload


def _vector(message: dict, key: str, limit: float) -> np.ndarray | None:
    if key not in message:
        return None
    value = message[key]
    if (not isinstance(value, list) or len(value) != 3
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) or not abs(v) <= limit for v in value)):
        raise CommandRejected(f"bad_{key}", f"'{key}' must be 3 numbers, each within +-{limit:g}")
    return np.array(value, dtype=float)


class IronMode(OetMode):
    name = "iron"

    def __init__(self, config: DaemonConfig) -> None:
        iron = config.cgda.iron
        self.simulator = TeoMentalSimulator(config.teo)
        self.task = IronTask.for_teo(iron, config.teo, self.simulator)
        self.action, self.source, self._missing = self._action(config)
        robot = TeoBackend(config.teo)
        self.start_joints = joints_for(self.simulator, self.action.start[:3])
        robot.reset(robot.full_targets(self.start_joints))
        _, per_goal = iron_stops(iron, self.action.n)
        optimizer = make_optimizer(iron_optimizer(config.cgda.optimizer, iron))
        planner = OetPlanner(MentalExecutor(self.simulator, self.task), self.action, optimizer, per_goal,
                             iron_oet(iron, config.cgda.oet), np.random.default_rng(config.iron.seed))
        recording = IronRecording(robot.link_geometry(), self.action.goals, iron.force_scale,
                                  config.teo.iron.board_half_size, config.recording.rate_hz)
        super().__init__(config, robot, planner, recording)
        self._forces: deque[float] = deque([0.0], maxlen=max(1, int(round(iron.sensing_s / robot.timestep))))
        self.peak_force = 0.0
        self._pending: list[dict] = []
        self._push_ticks = 0
        self._returning = False

    def _action(self, config: DaemonConfig) -> tuple[GeneralizedAction, str, str]:
        """(the action, where it comes from, why the demonstrations were not used or "")."""
        try:
            demos = load_iron_demonstrations(Path(config.iron.demonstrations))
        except (DemonstrationsMissing, OSError) as error:
            return self.task.action(), "built-in", f"demonstrations not found ({error}): ironing the built-in action"
        raw = generalize(demos, GeneralizationConfig(t_min_s=config.cgda.iron.t_min_s))
        return self.task.place_demonstrated(raw), f"{len(demos)} demonstrations", ""

    # --- bus ------------------------------------------------------------------------------
    def declare(self, bus: Bus) -> None:
        bus.subscribe("iron", self.on_iron_message)

    def on_iron_message(self, payload: bytes, encoding: str) -> None:
        limits = self.config.iron
        try:
            message = decode_payload(payload, encoding, self.config.command.max_payload_bytes)
            if not isinstance(message, dict) or not message or set(message) - {"board", "push", "duration", "restart"}:
                raise CommandRejected("bad_iron", "expected {board: [dx, dy, dz]}, {push: [fx, fy, fz], duration: s} "
                                      "or {restart: true}")
            _vector(message, "board", limits.max_board_shift)
            _vector(message, "push", limits.max_push_force)
            duration = message.get("duration", 0.5)
            if "duration" in message and "push" not in message or isinstance(duration, bool) or not isinstance(
                    duration, (int, float)) or not 0 < duration <= limits.max_push_s:
                raise CommandRejected("bad_duration", f"'duration' goes with 'push', in (0, {limits.max_push_s:g}] s")
            if "restart" in message and message["restart"] is not True:
                raise CommandRejected("bad_restart", "'restart' must be true")
        except CommandRejected as rejection:
            self.events.put(REJECTED_EVENT, rejection.detail, reason=rejection.reason)
            return
        with self._lock:
            self._pending.append(message)

    def start(self) -> None:
        super().start()
        if self._missing:
            self.events.put(INFO_EVENT, self._missing)
        self.events.put(INFO_EVENT, f"iron mode: {self.source}, {self.planner.n} goals, board at "
                        f"{np.round(self.robot.board_top(), 3).tolist()}")

    # --- OetMode hooks --------------------------------------------------------------------
    def sensed(self) -> np.ndarray:
        return sensed_state(self.task, self.robot, float(np.mean(self._forces)))

    def perceive(self) -> PerceivedState:
        began = time.perf_counter()
        return PerceivedState(self.task.features(state := self.sensed()), self.robot.search_positions(), state, began)

    def after_step(self, ticks: int, finished: bool) -> None:
        force = self.robot.pressing_force()
        self._forces.append(force)
        self.peak_force = max(self.peak_force, force)
        self._count_down_push()

    def hold_on_fault(self) -> None:
        super().hold_on_fault()
        self._count_down_push()  # a push is the world's, not the controller's: it still ends on time

    def _count_down_push(self) -> None:
        if self._push_ticks:
            self._push_ticks -= 1
            if not self._push_ticks:
                self.robot.release_arm()

    def on_motion_end(self) -> None:
        if self._returning:
            self._returning = False
            self._restart_planner = True

    def done_report(self) -> tuple[str, dict]:
        force = float(self.sensed()[3])
        return (f"iron finished: {self.planner.status.reason}, force {force:.1f} N, peak {self.peak_force:.1f} N",
                {"force": force, "peak_force": self.peak_force})

    def apply_messages(self) -> None:
        if not self._pending:
            return
        with self._lock:
            messages, self._pending = self._pending, []
        for message in messages:
            self._apply(message)

    def _apply(self, message: dict) -> None:
        if "board" in message:
            top = self.robot.move_board(message["board"])
            self.events.put(DISTURBANCE_EVENT, f"board moved to {np.round(top, 3).tolist()}", board=top.tolist())
        if "push" in message:
            self.robot.push_arm(message["push"])
            self._push_ticks = max(1, int(round(message.get("duration", 0.5) / self.robot.timestep)))
            self.events.put(DISTURBANCE_EVENT, f"arm pushed with {message['push']} N", push=list(message["push"]))
        if message.get("restart"):
            if self.status != Status.DONE:
                self.events.put(REJECTED_EVENT, "restart: the action is not over yet", reason="busy")
                return
            self._returning = True
            self.set_status(Status.MOVING, "back to the start pose")
            self._waypoint = self.start_joints
        elif self.status == Status.DONE:  # a disturbance after the end: OET goes on from the last goal
            self.planner.resume()
            self.set_status(Status.PLANNING)
            self._need_plan.set()

    # --- state ----------------------------------------------------------------------------
    def snapshot(self) -> IronSnapshot:
        state = self.sensed()
        return IronSnapshot(**self.base_fields(), force=float(state[3]), peak_force=self.peak_force,
                            features=self.task.features(state).tolist(), board_top=self.robot.board_top().tolist())

    def summary(self) -> str:
        status = self.planner.status
        return (f"{self.sim_seconds:.1f} s sim, {status.steps} waypoints, {status.evaluations} evaluations, peak force "
                f"{self.peak_force:.1f} N, median planning {self.median_planning()}")
