"""Start and stop ``npst daemon`` as a child process (for the demo, benchmarks and tests)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

from clients.api import NpstClient, free_local_endpoint


class DaemonProcess:
    def __init__(self, *extra_args: str, endpoint: str | None = None, record: Path | None = None,
                 config: str | None = None, robot: str = "panda", log: Path | None = None) -> None:
        self.endpoint = endpoint or free_local_endpoint()
        self.robot = robot
        self.record = record
        args = [sys.executable, "-m", "clients.cli", "daemon", "--listen", self.endpoint, "--robot", robot]
        if config:
            args += ["--config", config]
        args += ["--record", str(record)] if record else ["--no-record"]
        self._args = [*args, *extra_args]
        self._log = log
        self.process: subprocess.Popen | None = None

    def start(self, timeout: float = 60.0) -> DaemonProcess:
        env = dict(os.environ, RERUN_ANALYTICS="0", PYTHONUNBUFFERED="1")
        output = open(self._log, "w") if self._log else subprocess.DEVNULL
        self.process = subprocess.Popen(self._args, stdout=output, stderr=subprocess.STDOUT, env=env)
        with NpstClient(robot=self.robot, connect=[self.endpoint]) as client:
            try:
                client.wait_for_daemon(timeout)
            except TimeoutError:
                self.stop()
                raise
        return self

    def client(self) -> NpstClient:
        return NpstClient(robot=self.robot, connect=[self.endpoint])

    def stop(self, timeout: float = 30.0) -> int:
        """SIGTERM, then wait for a clean exit; returns the exit code."""
        if self.process is None:
            return 0
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
        try:
            return self.process.wait(timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            return -9

    def __enter__(self) -> DaemonProcess:
        return self.start()

    def __exit__(self, *_) -> None:
        self.stop()
