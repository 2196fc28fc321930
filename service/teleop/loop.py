"""The real-time control loop: operator target -> policy stage -> Ruckig -> IK -> joint actuators.

One ``tick`` is one physics step. ``run`` ticks the loop in :class:`service.pacing.PacedLoop`, the
paced loop and failure path every mode shares: ticks follow the monotonic clock (a wall-clock step can
neither disable nor trip the watchdog), and a tick that raises faults the loop. The loop keeps the
statistics the daemon reports (tick compute time here, overruns and real-time factor from the pacing).

After a fault the arm is braked, never let coast nor stopped dead (:meth:`ControlLoop.hold_on_fault`):
through Ruckig while the Cartesian pipeline still works, else joint by joint within the joint
acceleration limits.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from collections.abc import Callable
from typing import NamedTuple, Protocol

import numpy as np
from ruckig import ControlInterface, InputParameter, OutputParameter, Ruckig

from service.config import DaemonConfig, JointLimits
from service.events import EventQueue
from service.pacing import PacedLoop
from service.robots.base import LinkFrame, RobotBackend
from service.robots.ik import DifferentialIK
from service.robots.panda import MujocoPanda
from service.teleop.command import Command
from service.teleop.inbox import CommandInbox
from service.teleop.smoother import CartesianSmoother, ruckig_step
from service.teleop.state import Snapshot, Status
from service.teleop.style_stage import PolicyStage


class CommandSource(Protocol):
    """Where the loop reads commands: the inbox itself, or its mirror in a control process."""

    @property
    def latest(self) -> Command | None: ...

    @property
    def operator_count(self) -> int: ...

    @property
    def accepted(self) -> int: ...

    @property
    def rejected(self) -> int: ...


class TickRecorder(Protocol):
    def add(self, seconds: float) -> None: ...


class LatencyRecorder(Protocol):
    def add(self, seconds: float, seq: int | None = None) -> None: ...


def tick_summary_us(seconds: np.ndarray, count: int) -> dict[str, float]:
    """p50, p99 and max of tick compute times given in seconds, in microseconds; ``count``: ticks ever."""
    times = np.asarray(seconds) * 1e6
    if len(times) == 0:
        return {"p50": 0.0, "p99": 0.0, "max": 0.0, "count": 0}
    p50, p99 = np.percentile(times, [50, 99])
    return {"p50": float(p50), "p99": float(p99), "max": float(times.max()), "count": count}


class TickStatistics:
    """Ring buffer of tick compute times (seconds)."""

    def __init__(self, size: int) -> None:
        self._times = np.zeros(size)
        self._count = 0

    def add(self, seconds: float) -> None:
        self._times[self._count % len(self._times)] = seconds
        self._count += 1

    def summary_us(self) -> dict[str, float]:
        return tick_summary_us(self._times[: min(self._count, len(self._times))], self._count)


class LatencyLog:
    """Command latencies as they happen: a bounded history and a running count, so a reader on
    another thread can take exactly the ones it has not seen (the most recent ``size`` of them)."""

    def __init__(self, size: int = 10_000) -> None:
        self._recent: deque[float] = deque(maxlen=size)
        self._lock = threading.Lock()
        self.count = 0

    def add(self, seconds: float, seq: int | None = None) -> None:
        """``seq``: the command's, for a reader that pairs latencies with the sender's (not kept here)."""
        with self._lock:
            self._recent.append(seconds)
            self.count += 1

    def since(self, count: int) -> tuple[list[float], int]:
        """The latencies added after the first ``count`` ones (at most the last ``size``), and the
        count to ask from next time."""
        with self._lock:
            total = self.count
            new = min(total - count, len(self._recent))
            return [self._recent[-i] for i in range(new, 0, -1)], total

    def __len__(self) -> int:
        return len(self._recent)

    def __getitem__(self, index: int) -> float:
        return self._recent[index]


class RawSnapshot(NamedTuple):
    """References to what a snapshot shows, taken on the control thread (nothing referenced is mutated later)."""

    sim_time: float
    wall_time: float
    now: float
    joint_positions: np.ndarray
    joint_velocities: np.ndarray
    ee_position: np.ndarray
    operator_target: np.ndarray
    policy_target: np.ndarray
    setpoint: np.ndarray
    status: Status
    command_received: float | None  # monotonic receipt of the last accepted command
    last_seq: int | None
    last_latency: float | None
    tick_compute: float
    real_time_factor: float
    overruns: int
    accepted: int
    rejected: int
    link_poses: tuple[list[str], np.ndarray, np.ndarray]


class JointBrake:
    """Ruckig in joint space, velocity interface, target zero: a jerk-limited stop of every joint
    within its acceleration limit, for when the Cartesian pipeline cannot be trusted."""

    def __init__(self, joints: JointLimits, scale: float, dt: float, q: np.ndarray, dq: np.ndarray) -> None:
        dof = len(q)
        self._ruckig = Ruckig(dof, dt)
        self._input = InputParameter(dof)
        self._output = OutputParameter(dof)
        self._input.control_interface = ControlInterface.Velocity
        self._input.current_position = q.tolist()
        self._input.current_velocity = np.clip(dq, -np.array(joints.max_velocity), joints.max_velocity).tolist()
        self._input.current_acceleration = [0.0] * dof
        self._input.target_velocity = [0.0] * dof
        self._input.target_acceleration = [0.0] * dof
        self._input.max_velocity = list(joints.max_velocity)
        self._input.max_acceleration = (np.asarray(joints.max_acceleration) * scale).tolist()
        self._input.max_jerk = (np.asarray(joints.max_jerk) * scale).tolist()
        self._lower, self._upper = np.asarray(joints.lower), np.asarray(joints.upper)
        self._q, self._dq = q, np.zeros(dof)

    def step(self) -> tuple[np.ndarray, np.ndarray]:
        if ruckig_step(self._ruckig, self._input, self._output) is not None:
            self._q = np.clip(np.array(self._output.new_position), self._lower, self._upper)
            self._dq = np.array(self._output.new_velocity)
        else:  # nothing left to trust: hold the last reference
            self._dq = np.zeros_like(self._q)
        return self._q, self._dq


class ControlLoop:
    def __init__(self, config: DaemonConfig, robot: RobotBackend, ik: DifferentialIK, inbox: CommandSource,
                 stage: PolicyStage, events: EventQueue, mode: str = "teleop",
                 on_snapshot: Callable[[RawSnapshot], None] | None = None) -> None:
        self.config = config
        self.robot = robot
        self.ik = ik
        self.inbox = inbox
        self.stage = stage
        self.events = events
        self.mode = mode
        self.dt = robot.timestep
        self.smoother = CartesianSmoother(config.robot.cartesian, config.robot.workspace, self.dt)
        self.statistics: TickRecorder = TickStatistics(config.control.tick_stats_window)
        self.latencies: LatencyRecorder = LatencyLog()
        self.pacing = PacedLoop(self.dt, spin=config.control.spins)
        self._on_snapshot = on_snapshot  # called on the control thread with each snapshot (a control process copies it out)
        self.status = Status.IDLE
        self.sim_time = 0.0
        self.ticks = 0
        self._raw_snapshot: RawSnapshot | None = None
        self._built_snapshot: tuple | None = None
        self._snapshot_every = max(1, round(1.0 / (config.control.state_rate_hz * self.dt)))
        self._command = None
        self._operator_velocity = np.zeros(3)
        self._last_latency: float | None = None
        self._last_compute = 0.0
        self._now = 0.0
        self._joint_brake: JointBrake | None = None  # once the IK is not trusted
        self._commanded: tuple = (np.zeros(0), np.zeros(0))  # the last joint command (q, dq)
        self.fault_reason: str | None = None
        self.reset()

    def reset(self) -> None:
        home = np.asarray(self.config.robot.home, dtype=float)
        self.robot.reset(home)
        self.ik.reset(home)
        start = self.robot.tool_position()
        self.smoother.reset(start)
        self.operator_target = self.smoother.position.copy()
        self.policy_target = self.operator_target.copy()
        self._take_snapshot()

    # --- one physics step -----------------------------------------------------------------
    def tick(self, now: float | None = None) -> None:
        """One physics step at monotonic time ``now`` (the clock the inbox stamps ``received`` with;
        read from it when not given, as the paced loop ticks)."""
        now = time.monotonic() if now is None else now
        started = time.perf_counter()
        self._now = now
        command = self.inbox.latest
        if command is not None and command is not self._command:
            self._accept(command, now)
        self._update_status(now)
        if self.status == Status.TRACKING:
            position, velocity = self.stage.target(self.operator_target, self._operator_velocity)
            if position is not self.policy_target or self.smoother.stopping:
                # Re-plan only when the target changed: Ruckig's input is costly to rewrite.
                self.policy_target = position
                self.smoother.track(position, velocity)
        elif not self.smoother.stopping:
            self.smoother.hold()
        setpoint = self.smoother.step()
        self._commanded = (self.ik.step(setpoint), self.ik.dq)
        self.robot.command(*self._commanded)
        self.robot.step()
        self.sim_time += self.dt
        self.ticks += 1
        if self.ticks % self._snapshot_every == 0:
            self._take_snapshot()
        self._last_compute = time.perf_counter() - started
        self.statistics.add(self._last_compute)

    def fault(self, reason: str, detail: str = "") -> None:
        """Stop obeying commands and brake the arm to rest (any thread may call this). ``detail``, the
        traceback of a failed tick, is not published: the error event's message names the error."""
        if self.status in (Status.FAULT, Status.STOPPED):
            return
        self.fault_reason = reason
        self.events.put("error", f"fault, braking the arm to rest: {reason}", code=int(Status.FAULT))
        self.events.put("status", f"{self.status.name.lower()} -> fault", previous=self.status.name.lower(),
                        status="fault", code=int(Status.FAULT))
        self.status = Status.FAULT

    @property
    def faulted(self) -> bool:
        """From the moment :meth:`fault` has set the status: the paced loop then ticks :meth:`hold_on_fault`."""
        return self.status == Status.FAULT

    @property
    def at_rest(self) -> bool:
        # the IK may still settle its posture (null space) slowly once the set-point is at rest
        return float(np.abs(self.robot.joint_velocities()).max()) < self.config.robot.joints.at_rest_speed

    def hold_on_fault(self, now: float | None = None) -> None:
        """One physics step once faulted, at monotonic time ``now`` (read when not given): brake to rest
        and stay there until the daemon restarts, with Ruckig while the Cartesian pipeline works, else
        per joint within its acceleration limit."""
        self._now = time.monotonic() if now is None else now
        if self._joint_brake is None:
            try:
                if not self.smoother.stopping:
                    self.smoother.hold()
                setpoint = self.smoother.step()
                self._commanded = (self.ik.step(setpoint), self.ik.dq)
                self.robot.command(*self._commanded)
            except Exception:  # noqa: BLE001 - the IK or the smoother is what failed: brake the joints
                self._joint_brake = self._brake_start()
        if self._joint_brake is not None:
            q, dq = self._joint_brake.step()
            self.robot.command(q, dq)
        self.robot.step()
        self.sim_time += self.dt
        self.ticks += 1
        if self.ticks % self._snapshot_every == 0:
            self._take_snapshot()

    def _brake_start(self) -> JointBrake:
        """Brake from the last joint command (a jump of the reference to where the arm lags would
        itself be a hard stop), or from the measured state if that command is unusable."""
        q, dq = (np.array(v, dtype=float) for v in self._commanded)
        if not (q.shape == dq.shape == self.robot.joint_positions().shape and np.all(np.isfinite(q))
                and np.all(np.isfinite(dq))):
            q, dq = self.robot.joint_positions().copy(), self.robot.joint_velocities().copy()
        return JointBrake(self.config.robot.joints, self.config.robot.joints.brake_share, self.dt, q, dq)

    def _accept(self, command, now: float) -> None:
        previous = self._command
        if command.velocity is not None:
            velocity = command.velocity
        elif previous is not None and command.received > previous.received:
            estimate = (command.position - previous.position) / (command.received - previous.received)
            alpha = self.config.command.velocity_filter
            velocity = alpha * estimate + (1.0 - alpha) * self._operator_velocity
        else:
            velocity = np.zeros(3)
        speed = float(np.linalg.norm(velocity))
        limit = self.config.command.max_target_speed
        self._operator_velocity = velocity * (limit / speed) if speed > limit else velocity
        self._command = command
        self.operator_target = command.position
        waited = now - command.received  # in the inbox, on the monotonic clock
        # the sender's stamp is on its wall clock: compare it with ours at receipt only
        transit = command.received_wall - command.stamp if command.stamp is not None else 0.0
        self._last_latency = transit + waited
        self.latencies.add(self._last_latency, command.seq)

    def _update_status(self, now: float) -> None:
        command = self._command
        if self.status == Status.FAULT:
            return
        if command is None:
            status = Status.IDLE
        elif self.config.control.require_operator and self.inbox.operator_count == 0:
            status = Status.NO_OPERATOR
        elif now - command.received > self.config.control.watchdog_timeout_s:
            status = Status.STALE
        else:
            status = Status.TRACKING
        if status != self.status:
            if status == Status.STALE and command is not None:
                self.events.put("watchdog", f"no command for {now - command.received:.3f} s: stopping",
                                age=now - command.received)
            self.events.put("status", f"{self.status.name.lower()} -> {status.name.lower()}",
                            previous=self.status.name.lower(), status=status.name.lower(), code=int(status))
            if self.fault_reason is None:  # another thread may have called fault() meanwhile
                self.status = status

    def _take_snapshot(self) -> None:
        """Keep references to what a snapshot shows (cheap, on the control thread); the Snapshot is
        built by whichever thread reads ``latest_snapshot``."""
        command = self._command
        self._raw_snapshot = raw = RawSnapshot(
            self.sim_time, time.time(), self._now, self.robot.joint_positions(), self.robot.joint_velocities(),
            self.robot.tool_position(), self.operator_target, self.policy_target, self.smoother.position,
            self.status, None if command is None else command.received, None if command is None else command.seq,
            self._last_latency, self._last_compute, self.real_time_factor,
            self.overruns, self.inbox.accepted, self.inbox.rejected, self.robot.link_poses(),
        )
        if self._on_snapshot is not None:
            self._on_snapshot(raw)

    @property
    def latest_snapshot(self) -> Snapshot:
        raw = self._raw_snapshot
        assert raw is not None  # taken by reset() in the constructor
        cached = self._built_snapshot
        if cached is not None and cached[0] is raw:
            return cached[1]
        style = self.stage.state
        snapshot = build_snapshot(raw, style.style, style.strength, self.mode)
        self._built_snapshot = (raw, snapshot)
        return snapshot

    # --- real-time pacing -------------------------------------------------------------------
    @property
    def overruns(self) -> int:
        return self.pacing.overruns

    @property
    def real_time_factor(self) -> float:
        return self.pacing.real_time_factor

    def run(self, stop: threading.Event) -> None:
        """Tick at the physics rate until ``stop`` is set; then STOPPED, in a last snapshot."""
        self.pacing.run(stop, self)
        self.status = Status.STOPPED
        self._take_snapshot()


def build_snapshot(raw: RawSnapshot, style: str, strength: float, mode: str) -> Snapshot:
    """The Snapshot (lists, link frames) that the state message and the recording use."""
    names, positions, rotations = raw.link_poses
    return Snapshot(
        sim_time=raw.sim_time,
        wall_time=raw.wall_time,
        joint_positions=raw.joint_positions.tolist(),
        joint_velocities=raw.joint_velocities.tolist(),
        ee_position=raw.ee_position.tolist(),
        operator_target=raw.operator_target.tolist(),
        policy_target=np.asarray(raw.policy_target).tolist(),
        setpoint=raw.setpoint.tolist(),
        style=style,
        strength=strength,
        mode=mode,
        status=raw.status,
        command_age=(raw.now - raw.command_received) if raw.command_received is not None else float("inf"),
        accepted=raw.accepted,
        rejected=raw.rejected,
        last_seq=raw.last_seq,
        last_latency=raw.last_latency,
        tick_compute_us=raw.tick_compute * 1e6,
        real_time_factor=raw.real_time_factor,
        overruns=raw.overruns,
        link_frames=[LinkFrame(n, p, r) for n, p, r in zip(names, positions, rotations)],
    )


def build_panda_loop(config: DaemonConfig, events: EventQueue, inbox: CommandSource | None = None,
                     on_snapshot: Callable[[RawSnapshot], None] | None = None) -> ControlLoop:
    """The Panda pipeline: MuJoCo backend, its IK, an inbox (a new one unless given) and a policy stage."""
    dt = 1.0 / config.control.physics_rate_hz
    robot = MujocoPanda(config.robot, dt)
    ik = DifferentialIK(robot.model, robot.tcp_site_id, config.robot.joints, config.robot.ik, dt, config.robot.home)
    if inbox is None:
        inbox = CommandInbox(config.robot.workspace, config.command, events, config.control.operator_policy)
    return ControlLoop(config, robot, ik, inbox, PolicyStage(config.policy, events), events, on_snapshot=on_snapshot)
