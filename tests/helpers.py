"""Shared builders for the tests."""

from __future__ import annotations

import msgpack

from service.config import DaemonConfig
from service.control_loop import ControlLoop, build_panda_loop
from service.state import EventQueue


def build_loop(config: DaemonConfig | None = None) -> ControlLoop:
    return build_panda_loop(config or DaemonConfig(), EventQueue())


def packed(position, **extra) -> bytes:
    return msgpack.packb({"pos": list(position), **extra})
