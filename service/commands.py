"""Operator commands: decoding payloads (msgpack or JSON) and validating them.

Decoding never raises anything but :class:`CommandRejected`, whose ``reason`` is a short stable
code that the daemon counts and reports on ``events``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import msgpack
import numpy as np

from service.config import CommandConfig, Workspace


class CommandRejected(ValueError):
    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail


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
DETAIL_CHARS = 80  # a rejected value is quoted this far at most: events and logs stay small under a flood


def short_repr(value: object) -> str:
    text = repr(value)
    return text if len(text) <= DETAIL_CHARS else text[:DETAIL_CHARS] + "..."


def decode_payload(payload: bytes, encoding: str, max_bytes: int) -> object:
    """Decode a sample's bytes; JSON when the encoding says so, msgpack when it says so, else both."""
    if len(payload) > max_bytes:
        raise CommandRejected("oversize", f"payload of {len(payload)} bytes exceeds {max_bytes}")
    encoding = encoding.split(";")[0].strip().lower()
    if "json" in encoding:
        decoders = [_json]
    elif "msgpack" in encoding:
        decoders = [_msgpack]
    else:
        decoders = [_msgpack, _json]
    for decode in decoders:
        try:
            return decode(payload)
        except Exception:  # noqa: BLE001 - any decoder failure just means "not this format"
            continue
    raise CommandRejected("undecodable", f"payload is not valid {'/'.join(d.__name__[1:] for d in decoders)}")


def encode_payload(value: object) -> bytes:
    return msgpack.packb(value, use_bin_type=True)


def _json(payload: bytes) -> object:
    return json.loads(payload.decode("utf-8"))


def _msgpack(payload: bytes) -> object:
    return msgpack.unpackb(payload, raw=False, strict_map_key=False)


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
