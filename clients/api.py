"""The client API that operator scripts import.

    from clients.api import NpstClient
    with NpstClient(robot="panda") as client:
        client.become_operator()
        client.send([0.5, 0.0, 0.4])
        print(client.style("happy", strength=0.8))

    with NpstClient(robot="teo") as client:   # TEO's paint mode
        client.paint(cells=[3, 7])             # the collaborator painted these
        client.paint(reset=True)               # a fresh wall
"""

from __future__ import annotations

import json
import math
import threading
import time
import uuid
from collections.abc import Iterable, Sequence
from typing import Literal, cast

import msgpack
import zenoh

from clients.defaults import DAEMON_WAIT_S, DEFAULT_ENDPOINT, DEFAULT_ROBOT, QUERY_TIMEOUT_S
from service.bus import close_session, zenoh_config
from service.config import ZenohConfig

__all__ = ["DEFAULT_ENDPOINT", "NoReply", "NpstClient", "client_config", "free_local_endpoint"]
MSGPACK = zenoh.Encoding("application/msgpack")
ClientMode = Literal["peer", "client"]  # Zenoh's session modes a client may use (a router is `npst router`)


class NoReply(TimeoutError):
    """The daemon did not answer in time (is it running, and are the endpoints right?)."""


def client_config(connect: Sequence[str], listen: Sequence[str] = (), multicast_scouting: bool = False,
                  config_file: str | None = None, mode: ClientMode = "peer") -> zenoh.Config:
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
    def __init__(self, robot: str = DEFAULT_ROBOT, connect: Sequence[str] | None = None,
                 listen: Sequence[str] = (), key_prefix: str = "npst", encoding: str = "msgpack",
                 zenoh_config: str | None = None, mode: ClientMode = "peer") -> None:
        """``connect`` defaults to the file's endpoints with ``zenoh_config`` (Zenoh's own JSON5 config:
        TLS certificates, user/password), else to tcp/127.0.0.1:7447. Through a router, use
        ``mode="client"``: peers that cannot reach each other directly do not talk through it."""
        if encoding not in ("msgpack", "json"):
            raise ValueError("encoding must be 'msgpack' or 'json'")
        self.prefix = f"{key_prefix}/{robot}"
        self._encoding = encoding
        if connect is None:
            connect = () if zenoh_config else (DEFAULT_ENDPOINT,)
        self._session: zenoh.Session | None = zenoh.open(client_config(connect, listen, config_file=zenoh_config, mode=mode))
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._declared: list = []
        self._state: dict | None = None
        self._state_event = threading.Event()
        self._events: list[dict] = []
        self._events_lock = threading.Lock()
        self._seq = 0
        self._watching = False
        self._operator: tuple[str, zenoh.LivelinessToken] | None = None  # (id, liveliness token)

    # --- context management ---------------------------------------------------------------
    def __enter__(self) -> NpstClient:
        return self

    def __exit__(self, *_) -> None:
        self.close()

    @property
    def _open_session(self) -> zenoh.Session:
        if self._session is None:
            raise RuntimeError("the client is closed")
        return self._session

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
            publisher = self._open_session.declare_publisher(f"{self.prefix}/{suffix}")
            self._publishers[suffix] = publisher
        payload, encoding = self.encode(message)
        publisher.put(payload, encoding=encoding)

    def put_raw(self, suffix: str, payload: bytes, encoding: zenoh.Encoding | None = None) -> None:
        """Send bytes as they are (for tools and tests of the daemon's input handling)."""
        if encoding is None:
            self._open_session.put(f"{self.prefix}/{suffix}", payload)
        else:
            self._open_session.put(f"{self.prefix}/{suffix}", payload, encoding=encoding)

    def send(self, position: Iterable[float], velocity: Iterable[float] | None = None) -> int:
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
    def query(self, suffix: str, message: dict | None = None, timeout: float = QUERY_TIMEOUT_S) -> dict:
        key = f"{self.prefix}/{suffix}"
        if message is None:
            replies = self._open_session.get(key, timeout=timeout)
        else:
            payload, encoding = self.encode(message)
            replies = self._open_session.get(key, payload=payload, encoding=encoding, timeout=timeout)
        for reply in replies:
            if reply.ok is not None:
                return cast(dict, decode(reply.ok.payload.to_bytes()))  # the daemon replies with a map
        raise NoReply(f"no reply on {key} within {timeout} s")

    def style(self, style: str | None = None, strength: float | None = None,
              timeout: float = QUERY_TIMEOUT_S) -> dict:
        """Query (no arguments) or switch the style; the reply has ``ok``, ``style``, ``strength``, ``available``."""
        request = {k: v for k, v in (("style", style), ("strength", strength)) if v is not None}
        return self.query("style", request or None, timeout)

    # --- TEO's paint and iron modes ----------------------------------------------------------
    def paint(self, cells: Sequence[int] | None = None, reset: bool = False) -> dict:
        """Tell the paint mode that the collaborator painted ``cells`` (row-major from the wall's top
        left), or start a fresh wall with ``reset=True``; returns the message put on ``<prefix>/paint``.
        The daemon checks the cells against its wall and reports a rejection as an event."""
        message = paint_message(cells, reset)
        self.put("paint", message)
        return message

    def iron(self, board: Sequence[float] | None = None, push: Sequence[float] | None = None,
             duration: float | None = None, restart: bool = False) -> dict:
        """Disturb the iron mode: move the board by ``board`` (m), push the forearm with ``push`` (N) for
        ``duration`` seconds, or ``restart`` the action once it is over; returns the message put on
        ``<prefix>/iron``. The daemon checks it against ``iron.max_*`` and reports a rejection as an event."""
        message = iron_message(board, push, duration, restart)
        self.put("iron", message)
        return message

    # --- state and events -----------------------------------------------------------------
    def watch(self) -> None:
        """Start keeping the latest ``state`` and every ``events`` message (idempotent)."""
        if self._watching:
            return
        self._watching = True

        def on_state(sample: zenoh.Sample) -> None:
            self._state = cast(dict, decode(sample.payload.to_bytes()))  # the daemon's state is a map
            self._state_event.set()

        def on_event(sample: zenoh.Sample) -> None:
            with self._events_lock:
                self._events.append(cast(dict, decode(sample.payload.to_bytes())))  # each event is a map

        self._declared.append(self._open_session.declare_subscriber(f"{self.prefix}/state", on_state))
        self._declared.append(self._open_session.declare_subscriber(f"{self.prefix}/events", on_event))

    def state(self, timeout: float = QUERY_TIMEOUT_S, fresh: bool = False) -> dict:
        self.watch()
        if fresh:
            self._state_event.clear()
        if (fresh or self._state is None) and not self._state_event.wait(timeout):
            raise NoReply(f"no state on {self.prefix}/state within {timeout} s")
        assert self._state is not None  # set before the event that the wait above saw
        return self._state

    def events(self) -> list[dict]:
        with self._events_lock:
            events, self._events = self._events, []
        return events

    def become_operator(self, operator_id: str | None = None) -> str:
        """Hold the operator liveliness token; returns its id, which ``send`` puts in every command."""
        self.release_operator()
        operator_id = operator_id or uuid.uuid4().hex[:8]
        token = self._open_session.liveliness().declare_token(f"{self.prefix}/operator/{operator_id}")
        self._operator = (operator_id, token)
        return operator_id

    def release_operator(self) -> None:
        """Withdraw the operator token: an explicit hand-over under ``control.operator_policy: exclusive``."""
        if self._operator is not None:
            self._operator[1].undeclare()
            self._operator = None

    def daemon_alive(self, timeout: float = 1.0) -> bool:
        replies = self._open_session.liveliness().get(f"{self.prefix}/alive", timeout=timeout)
        return any(reply.ok is not None for reply in replies)

    def wait_for_daemon(self, timeout: float = DAEMON_WAIT_S) -> None:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.daemon_alive(timeout=0.5):
                return
            time.sleep(0.1)
        raise NoReply(f"daemon {self.prefix} not alive within {timeout} s")


def paint_message(cells: Sequence[int] | None = None, reset: bool = False) -> dict:
    """``{cells: [...]}`` (duplicates dropped, order kept) or ``{reset: true}``; ValueError if neither or both."""
    if reset == (cells is not None):
        raise ValueError("give either cells or reset=True")
    if reset:
        return {"reset": True}
    values = list(cells or [])
    if not values or any(isinstance(c, bool) or not isinstance(c, int) or c < 0 for c in values):
        raise ValueError(f"cells must be non-negative integers, at least one; got {values}")
    return {"cells": list(dict.fromkeys(values))}


def iron_message(board: Sequence[float] | None = None, push: Sequence[float] | None = None,
                 duration: float | None = None, restart: bool = False) -> dict:
    """``{board: [dx, dy, dz]}``, ``{push: [fx, fy, fz], duration: s}`` or ``{restart: true}``."""
    if sum((board is not None, push is not None, restart)) != 1:
        raise ValueError("give exactly one of board, push or restart=True")
    if restart:
        return {"restart": True}
    if board is not None:
        return {"board": _vector3(board, "board")}
    if duration is None or not math.isfinite(duration) or duration <= 0:
        raise ValueError(f"a push needs a positive duration in seconds; got {duration}")
    return {"push": _vector3(push, "push"), "duration": float(duration)}


def _vector3(values: Sequence[float] | None, name: str) -> list[float]:
    vector = [float(v) for v in values or []]
    if len(vector) != 3 or not all(math.isfinite(v) for v in vector):
        raise ValueError(f"{name} must be three finite numbers; got {values}")
    return vector


def free_local_endpoint() -> str:
    """A TCP endpoint on loopback with a port that is free right now."""
    import socket  # noqa: PLC0415 - only tests and benchmarks need a free port

    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{probe.getsockname()[1]}"
