"""The client API that operator scripts import.

    from clients.api import NpstClient
    with NpstClient(robot="panda") as client:
        client.become_operator()
        client.send([0.5, 0.0, 0.4])
        print(client.style("happy", strength=0.8))
"""

from __future__ import annotations

import json
import threading
import time
import uuid
from collections.abc import Sequence

import msgpack
import zenoh

from service.bus import close_session, zenoh_config
from service.config import ZenohConfig

DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"
MSGPACK = zenoh.Encoding("application/msgpack")


class NoReply(TimeoutError):
    """The daemon did not answer in time (is it running, and are the endpoints right?)."""


def client_config(connect: Sequence[str], listen: Sequence[str] = (), multicast_scouting: bool = False,
                  config_file: str | None = None, mode: str = "peer") -> zenoh.Config:
    """A client session's config; ``config_file`` is Zenoh's own JSON5 (certificates, credentials), whose
    ``connect`` endpoints are used when ``connect`` is empty. ``mode="client"`` routes everything through
    the one it connects to (a router network); it must reach it at once."""
    return zenoh_config(ZenohConfig(mode=mode, listen=list(listen), connect=list(connect),
                                    multicast_scouting=multicast_scouting, config_file=config_file))


def decode(payload: bytes) -> object:
    try:
        return msgpack.unpackb(payload, raw=False, strict_map_key=False)
    except Exception:  # noqa: BLE001 - fall back to JSON text
        return json.loads(payload.decode("utf-8"))


class NpstClient:
    def __init__(self, robot: str = "panda", connect: Sequence[str] | None = None,
                 listen: Sequence[str] = (), key_prefix: str = "npst", encoding: str = "msgpack",
                 zenoh_config: str | None = None, mode: str = "peer") -> None:
        """``connect`` defaults to the file's endpoints with ``zenoh_config`` (Zenoh's own JSON5 config:
        TLS certificates, user/password), else to tcp/127.0.0.1:7447. Through a router, use
        ``mode="client"``: peers that cannot reach each other directly do not talk through it."""
        if encoding not in ("msgpack", "json"):
            raise ValueError("encoding must be 'msgpack' or 'json'")
        self.prefix = f"{key_prefix}/{robot}"
        self._encoding = encoding
        if connect is None:
            connect = () if zenoh_config else (DEFAULT_ENDPOINT,)
        self._session = zenoh.open(client_config(connect, listen, config_file=zenoh_config, mode=mode))
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._declared: list = []
        self._state: dict | None = None
        self._state_event = threading.Event()
        self._events: list[dict] = []
        self._events_lock = threading.Lock()
        self._seq = 0
        self._watching = False
        self._operator: tuple[str, object] | None = None  # (id, liveliness token)

    # --- context management ---------------------------------------------------------------
    def __enter__(self) -> NpstClient:
        return self

    def __exit__(self, *_) -> None:
        self.close()

    def close(self) -> None:
        if self._session is None:
            return
        tokens = [self._operator[1]] if self._operator is not None else []
        close_session(self._session, [*self._publishers.values(), *self._declared, *tokens])
        self._operator = None
        self._session = None

    # --- sending --------------------------------------------------------------------------
    def encode(self, message: dict) -> tuple[bytes, zenoh.Encoding]:
        if self._encoding == "json":
            return json.dumps(message).encode(), zenoh.Encoding.APPLICATION_JSON
        return msgpack.packb(message, use_bin_type=True), MSGPACK

    def put(self, suffix: str, message: dict) -> None:
        publisher = self._publishers.get(suffix)
        if publisher is None:
            publisher = self._session.declare_publisher(f"{self.prefix}/{suffix}")
            self._publishers[suffix] = publisher
        payload, encoding = self.encode(message)
        publisher.put(payload, encoding=encoding)

    def put_raw(self, suffix: str, payload: bytes, encoding: zenoh.Encoding | None = None) -> None:
        """Send bytes as they are (for tools and tests of the daemon's input handling)."""
        if encoding is None:
            self._session.put(f"{self.prefix}/{suffix}", payload)
        else:
            self._session.put(f"{self.prefix}/{suffix}", payload, encoding=encoding)

    def send(self, position: Sequence[float], velocity: Sequence[float] | None = None) -> int:
        """Send an operator target (metres, robot base frame); returns its sequence number."""
        self._seq += 1
        message = {"pos": [float(v) for v in position], "seq": self._seq, "stamp": time.time()}
        if self._operator is not None:
            message["operator"] = self._operator[0]
        if velocity is not None:
            message["vel"] = [float(v) for v in velocity]
        self.put("cmd", message)
        return self._seq

    # --- queries --------------------------------------------------------------------------
    def query(self, suffix: str, message: dict | None = None, timeout: float = 2.0) -> dict:
        key = f"{self.prefix}/{suffix}"
        if message is None:
            replies = self._session.get(key, timeout=timeout)
        else:
            payload, encoding = self.encode(message)
            replies = self._session.get(key, payload=payload, encoding=encoding, timeout=timeout)
        for reply in replies:
            if reply.ok is not None:
                return decode(reply.ok.payload.to_bytes())
        raise NoReply(f"no reply on {key} within {timeout} s")

    def style(self, style: str | None = None, strength: float | None = None, timeout: float = 2.0) -> dict:
        """Query (no arguments) or switch the style; the reply has ``ok``, ``style``, ``strength``, ``available``."""
        request = {k: v for k, v in (("style", style), ("strength", strength)) if v is not None}
        return self.query("style", request or None, timeout)

    # --- state and events -----------------------------------------------------------------
    def watch(self) -> None:
        """Start keeping the latest ``state`` and every ``events`` message (idempotent)."""
        if self._watching:
            return
        self._watching = True

        def on_state(sample: zenoh.Sample) -> None:
            self._state = decode(sample.payload.to_bytes())
            self._state_event.set()

        def on_event(sample: zenoh.Sample) -> None:
            with self._events_lock:
                self._events.append(decode(sample.payload.to_bytes()))

        self._declared.append(self._session.declare_subscriber(f"{self.prefix}/state", on_state))
        self._declared.append(self._session.declare_subscriber(f"{self.prefix}/events", on_event))

    def state(self, timeout: float = 2.0, fresh: bool = False) -> dict:
        self.watch()
        if fresh:
            self._state_event.clear()
        if (fresh or self._state is None) and not self._state_event.wait(timeout):
            raise NoReply(f"no state on {self.prefix}/state within {timeout} s")
        return self._state

    def events(self) -> list[dict]:
        with self._events_lock:
            events, self._events = self._events, []
        return events

    def become_operator(self, operator_id: str | None = None) -> str:
        """Hold the operator liveliness token; returns its id, which ``send`` puts in every command."""
        self.release_operator()
        operator_id = operator_id or uuid.uuid4().hex[:8]
        token = self._session.liveliness().declare_token(f"{self.prefix}/operator/{operator_id}")
        self._operator = (operator_id, token)
        return operator_id

    def release_operator(self) -> None:
        """Withdraw the operator token: an explicit hand-over under ``control.operator_policy: exclusive``."""
        if self._operator is not None:
            self._operator[1].undeclare()
            self._operator = None

    def daemon_alive(self, timeout: float = 1.0) -> bool:
        replies = self._session.liveliness().get(f"{self.prefix}/alive", timeout=timeout)
        return any(reply.ok is not None for reply in replies)

    def wait_for_daemon(self, timeout: float = 10.0) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.daemon_alive(timeout=0.5):
                return
            time.sleep(0.1)
        raise NoReply(f"daemon {self.prefix} not alive within {timeout} s")


def free_local_endpoint() -> str:
    """A TCP endpoint on loopback with a port that is free right now."""
    import socket  # noqa: PLC0415 - only tests and benchmarks need a free port

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{probe.getsockname()[1]}"
