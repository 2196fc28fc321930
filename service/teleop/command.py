"""Operator commands for teleoperation: a decoded map validated into a :class:`Command`.

Validation never raises anything but :class:`service.wire.CommandRejected`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from service.config import CommandConfig, Workspace
from service.wire import CommandRejected, short_repr


@dataclass(frozen=True)
class Command:
    position: np.ndarray  # (3,) metres, base frame, inside the workspace
    velocity: np.ndarray | None  # (3,) m/s, or None when the operator sent none
    seq: int | None
    stamp: float | None  # sender wall-clock seconds
    received: float  # receiver monotonic seconds (what the watchdog compares: immune to clock steps)
    clamped: bool  # the position was moved into the workspace
    received_wall: float = 0.0  # receiver wall-clock seconds, to compare with ``stamp``
    operator: str | None = None  # the sender's operator id (its liveliness token operator/<id>)

MAX_OPERATOR_ID = 64


def parse_command(message: object, received: float, workspace: Workspace, config: CommandConfig,
                  received_wall: float | None = None) -> Command:
    """Validate a decoded command map and bring its target into the workspace (or reject it).

    ``received`` is the receiver's monotonic time, ``received_wall`` its wall-clock time (defaults to
    ``received``), against which a ``stamp`` older than ``config.max_age_s`` is rejected as ``late``.
    """
    received_wall = received if received_wall is None else received_wall
    if not isinstance(message, dict):
        raise CommandRejected("not_a_map", f"command must be a map, got {type(message).__name__}")
    if "pos" not in message:
        raise CommandRejected("missing_pos", "command has no 'pos'")
    position = _vector(message["pos"], "pos")
    velocity = _vector(message["vel"], "vel") if message.get("vel") is not None else None
    seq = message.get("seq")
    if seq is not None and (isinstance(seq, bool) or not isinstance(seq, int)):
        raise CommandRejected("bad_seq", f"'seq' must be an integer, got {short_repr(seq)}")
    stamp = message.get("stamp")
    if stamp is not None:
        stamp = _finite_number(stamp, "stamp")
        if config.max_age_s is not None and received_wall - stamp > config.max_age_s:
            raise CommandRejected("late", f"stamp is {received_wall - stamp:.3f} s old (max {config.max_age_s} s)")
    operator = message.get("operator")
    if operator is not None and (not isinstance(operator, str) or not 0 < len(operator) <= MAX_OPERATOR_ID
                                 or "/" in operator):
        raise CommandRejected("bad_operator", f"'operator' must be an id of 1 to {MAX_OPERATOR_ID} characters "
                                              f"without '/', got {short_repr(operator)}")

    low, high = np.asarray(workspace.min), np.asarray(workspace.max)
    outside = bool(np.any(position < low) or np.any(position > high))
    if outside and config.out_of_workspace == "reject":
        raise CommandRejected("out_of_workspace", f"pos {position.tolist()} is outside the workspace")
    if velocity is not None:
        speed = float(np.linalg.norm(velocity))
        if speed > config.max_target_speed:
            velocity = velocity * (config.max_target_speed / speed)
    return Command(np.clip(position, low, high), velocity, seq, stamp, received, outside, received_wall, operator)


def _vector(value: object, name: str) -> np.ndarray:
    if not isinstance(value, (list, tuple)):
        raise CommandRejected(f"bad_{name}", f"'{name}' must be a list of 3 numbers, got {type(value).__name__}")
    if len(value) != 3:
        raise CommandRejected(f"bad_{name}", f"'{name}' must have 3 elements, got {len(value)}")
    return np.array([_finite_number(v, name) for v in value], dtype=float)


def _finite_number(value: object, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise CommandRejected(f"bad_{name}", f"'{name}' must be numeric, got {short_repr(value)}")
    try:
        number = float(value)
    except OverflowError:
        number = math.inf
    if not math.isfinite(number):
        raise CommandRejected(f"bad_{name}", f"'{name}' must be finite, got {short_repr(value)}")
    return number
