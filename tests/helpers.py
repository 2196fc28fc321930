"""Shared builders for the tests."""

from __future__ import annotations

import time

import msgpack

from service.config import DaemonConfig
from service.control_loop import ControlLoop, build_panda_loop
from service.state import EventQueue


def build_loop(config: DaemonConfig | None = None) -> ControlLoop:
    return build_panda_loop(config or DaemonConfig(), EventQueue())


def packed(position, **extra) -> bytes:
    return msgpack.packb({"pos": list(position), **extra})


def wait_for(predicate, timeout: float = 10.0) -> bool:
    """Poll ``predicate`` until it holds or ``timeout`` seconds pass; whether it held."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.02)
    return False
