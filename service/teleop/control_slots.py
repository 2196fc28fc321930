"""What the daemon and its control process share, and how it is laid out in float64 slots.

Daemon -> control process: the latest accepted command (a :class:`CommandSlot`) and the inbox's
counters. Control process -> daemon: the latest snapshot (a :class:`SnapshotSlot`), the tick compute
times and the command latencies (rings). Everything else (events, style requests, policy steps)
goes over a pipe; see ``control_process``.
"""

from __future__ import annotations

import math
from multiprocessing.context import SpawnContext
from typing import Any

import numpy as np

from service.teleop.command import Command
from service.teleop.loop import RawSnapshot, tick_summary_us
from service.teleop.shared_slots import Layout, SeqlockSlot, SharedCounters, SharedRing
from service.teleop.state import Status

NAN = float("nan")
SEQ_SPLIT = 1 << 32  # a seq may be any 64-bit integer: carried as two halves that float64 holds exactly

ACCEPTED, REJECTED, OPERATORS = range(3)  # the inbox counters, in SharedCounters


def _optional(value: float | None) -> float:
    return NAN if value is None else float(value)


def _maybe(value: float) -> float | None:
    return None if math.isnan(value) else value


def _split_seq(seq: int | None) -> tuple[float, float]:
    return (NAN, NAN) if seq is None else (float(seq >> 32), float(seq & (SEQ_SPLIT - 1)))


def _join_seq(high: float, low: float) -> int | None:
    return None if math.isnan(high) else (int(high) << 32) | int(low)


COMMAND_LAYOUT = Layout([("position", 3), ("velocity", 3), ("seq", 2), ("stamp", 1), ("received", 1),
                         ("received_wall", 1), ("clamped", 1)])


class CommandSlot:
    """The latest accepted command. The daemon writes it, the control loop reads it as its inbox's ``latest``."""

    def __init__(self, context: SpawnContext) -> None:
        self._slot = SeqlockSlot(context, COMMAND_LAYOUT)
        self._buffer = np.zeros(COMMAND_LAYOUT.size)

    def write(self, command: Command) -> None:
        values, layout = self._buffer, COMMAND_LAYOUT
        layout.put(values, "position", command.position)
        layout.put(values, "velocity", NAN if command.velocity is None else command.velocity)
        layout.put(values, "seq", _split_seq(command.seq))
        layout.put(values, "stamp", _optional(command.stamp))
        layout.put(values, "received", command.received)
        layout.put(values, "received_wall", command.received_wall)
        layout.put(values, "clamped", float(command.clamped))
        self._slot.write(values)

    @property
    def version(self) -> int:
        return self._slot.version

    def read(self) -> tuple[int, Command] | None:
        """(version, the command; its operator id stays in the daemon), or None if a write was under way."""
        got = self._slot.read()
        if got is None:
            return None
        version, values = got
        layout = COMMAND_LAYOUT
        velocity = layout.view(values, "velocity")
        seq = layout.view(values, "seq")
        return version, Command(
            position=layout.view(values, "position").copy(),
            velocity=None if math.isnan(velocity[0]) else velocity.copy(),
            seq=_join_seq(seq[0], seq[1]),
            stamp=_maybe(layout.scalar(values, "stamp")),
            received=layout.scalar(values, "received"),
            clamped=bool(layout.scalar(values, "clamped")),
            received_wall=layout.scalar(values, "received_wall"),
        )


class SharedInboxView:
    """The control process's inbox: the daemon's latest command and counters, read from shared memory."""

    def __init__(self, commands: CommandSlot, counters: SharedCounters) -> None:
        self._commands = commands
        self._counters = counters
        self._version = 0  # nothing written yet
        self._latest: Command | None = None

    @property
    def latest(self) -> Command | None:
        if self._commands.version != self._version:  # one integer read per tick while nothing is new
            got = self._commands.read()
            if got is not None:  # else the write under way is taken next tick
                self._version, self._latest = got
        return self._latest

    @property
    def operator_count(self) -> int:
        return int(self._counters.values[OPERATORS])

    @property
    def accepted(self) -> int:
        return int(self._counters.values[ACCEPTED])

    @property
    def rejected(self) -> int:
        return int(self._counters.values[REJECTED])


SNAPSHOT_FIELDS = ("sim_time", "wall_time", "now", "q", "dq", "ee", "operator", "policy", "setpoint", "status",
                   "command_received", "seq", "latency", "compute", "rtf", "overruns", "accepted", "rejected",
                   "link_positions", "link_rotations")  # the order SnapshotSlot.write copies them in


def snapshot_layout(joints: int, links: int) -> Layout:
    sizes = {"q": joints, "dq": joints, "ee": 3, "operator": 3, "policy": 3, "setpoint": 3, "seq": 2,
             "link_positions": 3 * links, "link_rotations": 9 * links}
    return Layout([(name, sizes.get(name, 1)) for name in SNAPSHOT_FIELDS])


class SnapshotSlot:
    """The control loop's latest snapshot: written by the control process, read by the daemon."""

    def __init__(self, context: SpawnContext, joints: int, link_names: list[str]) -> None:
        self.link_names = list(link_names)
        self._layout = snapshot_layout(joints, len(link_names))
        self._runs = [self._layout.run(name) for name in SNAPSHOT_FIELDS]
        self._slot = SeqlockSlot(context, self._layout)
        self._buffer = np.zeros(self._layout.size)

    def write(self, raw: RawSnapshot) -> None:
        """On the control thread, every snapshot: the runs are copied in a fixed order, without lookups."""
        values = self._buffer
        fields: tuple[Any, ...] = (
                raw.sim_time, raw.wall_time, raw.now, raw.joint_positions, raw.joint_velocities, raw.ee_position,
                raw.operator_target, raw.policy_target, raw.setpoint, int(raw.status),
                _optional(raw.command_received), _split_seq(raw.last_seq), _optional(raw.last_latency),
                raw.tick_compute, raw.real_time_factor, raw.overruns, raw.accepted, raw.rejected,
                raw.link_poses[1].reshape(-1), raw.link_poses[2].reshape(-1))
        for run, value in zip(self._runs, fields):
            values[run] = value
        self._slot.write(values)

    @property
    def version(self) -> int:
        return self._slot.version

    def read(self) -> RawSnapshot | None:
        got = self._slot.read()
        if got is None:
            return None
        values, layout = got[1], self._layout
        view = layout.view
        seq = view(values, "seq")
        return RawSnapshot(
            sim_time=layout.scalar(values, "sim_time"), wall_time=layout.scalar(values, "wall_time"),
            now=layout.scalar(values, "now"), joint_positions=view(values, "q"), joint_velocities=view(values, "dq"),
            ee_position=view(values, "ee"), operator_target=view(values, "operator"),
            policy_target=view(values, "policy"), setpoint=view(values, "setpoint"),
            status=Status(int(layout.scalar(values, "status"))),
            command_received=_maybe(layout.scalar(values, "command_received")), last_seq=_join_seq(seq[0], seq[1]),
            last_latency=_maybe(layout.scalar(values, "latency")), tick_compute=layout.scalar(values, "compute"),
            real_time_factor=layout.scalar(values, "rtf"), overruns=int(layout.scalar(values, "overruns")),
            accepted=int(layout.scalar(values, "accepted")), rejected=int(layout.scalar(values, "rejected")),
            link_poses=(self.link_names, view(values, "link_positions").reshape(-1, 3),
                        view(values, "link_rotations").reshape(-1, 3, 3)),
        )


class RingTickStatistics:
    """Tick compute times in a shared ring: added by the control loop, summarised by the daemon."""

    def __init__(self, ring: SharedRing) -> None:
        self.ring = ring

    def add(self, seconds: float) -> None:
        self.ring.add(seconds)

    def summary_us(self) -> dict[str, float]:
        return tick_summary_us(self.ring.recent(), self.ring.count)


class RingLatencies:
    """Command latencies in a shared ring, handed out once each (as ``LatencyLog.since``), and beside
    them in a second ring the commands' seqs (NaN for none), so a benchmark can pair them with the
    sender's. The seq goes in first: the latency ring's count says both are there."""

    def __init__(self, ring: SharedRing, seqs: SharedRing) -> None:
        self.ring = ring
        self.seqs = seqs

    def add(self, seconds: float, seq: int | None = None) -> None:
        self.seqs.add(NAN if seq is None else float(seq))
        self.ring.add(seconds)

    def since(self, count: int) -> tuple[list[float], int]:
        values, total = self.ring.since(count)
        return values.tolist(), total

    def since_with_seqs(self, count: int) -> tuple[np.ndarray, np.ndarray, int]:
        """(latencies, their seqs, the count to ask from next time); seqs above 2**53 are not exact."""
        values, total = self.ring.since(count)
        return values, self.seqs.between(total - len(values), total), total
