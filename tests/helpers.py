"""Shared builders for the tests."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import msgpack

from clients.api import NpstClient
from service.config import DaemonConfig
from service.daemon import Daemon
from service.events import EventQueue
from service.teleop.loop import ControlLoop, build_panda_loop

REPO = Path(__file__).resolve().parents[1]
# the thesis authors' published data, beside the checkout (absent on a user's machine: what needs it skips)
SHARED_DATA = REPO.parent / "shared" / "data"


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


RERUN = str(Path(sys.executable).with_name("rerun"))


def verify(path: Path) -> None:
    """The rerun CLI accepts the recording at ``path``."""
    result = subprocess.run([RERUN, "rrd", "verify", str(path)], capture_output=True, text=True,
                            env=dict(os.environ, RERUN_ANALYTICS="0"), timeout=60)
    assert result.returncode == 0, result.stdout + result.stderr


def send_for(client, seconds: float, target=(0.5, 0.1, 0.45), period: float = 0.01) -> None:
    """Send ``target`` through ``client`` every ``period`` for ``seconds``."""
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        client.send(list(target))
        time.sleep(period)


@contextmanager
def serving(config: DaemonConfig) -> Iterator[tuple[Daemon, NpstClient]]:
    """A started daemon and a client that has seen it alive; the daemon is stopped on the way out."""
    daemon = Daemon(config)
    daemon.start()
    try:
        with NpstClient(connect=config.zenoh.listen) as client:
            client.wait_for_daemon(15.0)
            yield daemon, client
    finally:
        daemon.stop()
