"""The transport: one Zenoh session and everything declared on it, under ``<prefix>/<robot>/``.

Callbacks run on Zenoh's threads and only hand data over (store, enqueue); queries are answered
from a worker thread of our own, never from inside a Zenoh callback, and wait in a bounded queue.

Zenoh's own JSON5 config (``zenoh.config_file``) is the base when given: TLS, mTLS, user/password,
access control and downsampling are all Zenoh's. Our keys fill in what it leaves at Zenoh's defaults,
and override it only where they differ from our own defaults (a ``--listen`` on the command line).
"""

from __future__ import annotations

import json
import queue
import threading
from collections.abc import Callable

import zenoh

from service.config import ZenohConfig
from service.config_schema import ConfigError
from service.wire import encode_payload

MSGPACK = zenoh.Encoding("application/msgpack")
QueryHandler = Callable[[bytes | None, str], dict]
OversizeHandler = Callable[[int], None]


def load_zenoh_file(path: str) -> zenoh.Config:
    try:
        return zenoh.Config.from_file(path)
    except Exception as error:  # noqa: BLE001 - zenoh raises its own ZError for a missing or invalid file
        raise ConfigError(f"config key 'zenoh.config_file': cannot use {path}: {error}") from None


def zenoh_config(config: ZenohConfig, robot: str | None = None) -> zenoh.Config:
    """The session's config: Zenoh's file (if any), then ours. With ``robot`` (the daemon), incoming
    ``cmd`` puts are downsampled and oversized messages refused, unless the file says otherwise."""
    conf = load_zenoh_file(config.config_file) if config.config_file else zenoh.Config()
    ours, zenoh_defaults = ZenohConfig(), zenoh.Config()

    def apply(key: str, value, our_default) -> None:
        file_sets_it = config.config_file is not None and conf.get_json(key) != zenoh_defaults.get_json(key)
        if not file_sets_it or value != our_default:
            conf.insert_json5(key, json.dumps(value))

    apply("mode", config.mode, ours.mode)
    apply("scouting/multicast/enabled", config.multicast_scouting, ours.multicast_scouting)
    apply("listen/endpoints", list(config.listen), ours.listen)
    apply("connect/endpoints", list(config.connect), ours.connect)
    if robot is not None:
        cmd_limit = [{"id": "npst-cmd", "flows": ["ingress"], "messages": ["put"],
                      "rules": [{"key_expr": f"{config.key_prefix}/{robot}/cmd", "freq": config.cmd_max_rate_hz}]}]
        apply("downsampling", cmd_limit, cmd_limit)
        apply("transport/link/rx/max_message_size", config.max_message_bytes, config.max_message_bytes)
    return conf


def close_session(session: zenoh.Session, declared: list) -> None:
    """Undeclare everything (last declared first), then close: an unclosed session can hang at exit."""
    for entity in reversed(declared):
        entity.undeclare()
    session.close()


class Bus:
    def __init__(self, config: ZenohConfig, robot: str) -> None:
        self._config = config
        self.prefix = f"{config.key_prefix}/{robot}"
        self._session: zenoh.Session | None = None
        self._declared: list = []  # undeclared in reverse order on close
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._robot = robot
        self._queries: queue.Queue = queue.Queue(maxsize=config.style_queue)
        self._query_handlers: dict[str, QueryHandler] = {}
        self._query_thread: threading.Thread | None = None
        self._tokens: dict[str, zenoh.LivelinessToken] = {}
        self.queries_dropped = 0

    def key(self, suffix: str) -> str:
        return f"{self.prefix}/{suffix}"

    @property
    def _open_session(self) -> zenoh.Session:
        if self._session is None:
            raise RuntimeError("the bus is not open: call open() first")
        return self._session

    def open(self) -> None:
        self._session = zenoh.open(zenoh_config(self._config, self._robot))
        self._query_thread = threading.Thread(target=self._serve_queries, name="zenoh-queries", daemon=True)
        self._query_thread.start()

    def subscribe(self, suffix: str, on_sample: Callable[[bytes, str], None], max_bytes: int | None = None,
                  on_oversize: OversizeHandler | None = None) -> None:
        """``on_sample(payload, encoding)`` runs on a Zenoh thread: keep it short, never block. A payload
        over ``max_bytes`` is never copied out of Zenoh: ``on_oversize(size)`` is told instead."""
        def callback(sample: zenoh.Sample) -> None:
            if max_bytes is not None:
                size = len(sample.payload)
                if size > max_bytes:
                    if on_oversize is not None:
                        on_oversize(size)
                    return
            on_sample(sample.payload.to_bytes(), str(sample.encoding))

        self._declared.append(self._open_session.declare_subscriber(self.key(suffix), callback))

    def serve(self, suffix: str, handler: QueryHandler) -> None:
        """Answer gets on ``suffix``: ``handler(payload or None, encoding)`` returns the reply map. When
        ``zenoh.style_queue`` queries wait already, more are dropped unanswered (the querier times out)."""
        key = self.key(suffix)
        self._query_handlers[key] = handler

        def enqueue(query: zenoh.Query) -> None:
            try:
                self._queries.put_nowait(query)
            except queue.Full:
                self.queries_dropped += 1

        self._declared.append(self._open_session.declare_queryable(key, enqueue))

    def other_holders(self, suffix: str, timeout: float) -> list[str]:
        """Keys of liveliness tokens under ``suffix`` held by anyone (before we declare ours)."""
        replies = self._open_session.liveliness().get(self.key(suffix), timeout=timeout)
        return [str(reply.ok.key_expr) for reply in replies if reply.ok is not None]

    def publish(self, suffix: str, message: dict) -> None:
        publisher = self._publishers.get(suffix)
        if publisher is None:
            publisher = self._open_session.declare_publisher(self.key(suffix), encoding=MSGPACK)
            self._publishers[suffix] = publisher
        publisher.put(encode_payload(message))

    def hold_token(self, suffix: str) -> None:
        self._tokens[suffix] = self._open_session.liveliness().declare_token(self.key(suffix))

    def withdraw_token(self, suffix: str) -> None:
        token = self._tokens.pop(suffix, None)
        if token is not None:
            token.undeclare()

    def watch_tokens(self, suffix_pattern: str, on_join: Callable[[str], None], on_leave: Callable[[str], None]) -> None:
        def callback(sample: zenoh.Sample) -> None:
            token = str(sample.key_expr)
            (on_join if sample.kind == zenoh.SampleKind.PUT else on_leave)(token)

        subscriber = self._open_session.liveliness().declare_subscriber(self.key(suffix_pattern), callback, history=True)
        self._declared.append(subscriber)

    def close(self) -> None:
        if self._session is None:
            return
        self._put_stop()
        close_session(self._session, [*self._declared, *self._tokens.values(), *self._publishers.values()])
        self._tokens.clear()
        if self._query_thread is not None:
            self._query_thread.join(timeout=self._config.close_timeout_s)
        self._declared.clear()
        self._publishers.clear()
        self._session = None

    def _put_stop(self) -> None:
        while True:  # the stop marker must get in even when the queue is full
            try:
                self._queries.put_nowait(None)
                return
            except queue.Full:
                try:
                    self._queries.get_nowait()
                except queue.Empty:
                    pass

    def _serve_queries(self) -> None:
        while True:
            query = self._queries.get()
            if query is None:
                return
            handler = self._query_handlers.get(str(query.key_expr))
            payload = query.payload.to_bytes() if query.payload is not None else None
            encoding = str(query.encoding) if query.encoding is not None else ""
            try:
                reply = handler(payload or None, encoding) if handler else {"ok": False, "error": "no handler"}
            except Exception as error:  # noqa: BLE001 - a bad query gets an error reply, never a crash
                reply = {"ok": False, "error": f"internal error: {error}"}
            try:
                query.reply(query.key_expr, encode_payload(reply), encoding=MSGPACK)
            except Exception:  # noqa: BLE001 - the querier may have gone away
                pass
            del query
