"""The transport: one Zenoh session and everything declared on it, under ``<prefix>/<robot>/``.

Callbacks run on Zenoh's threads and only hand data over (store, enqueue); queries are answered
from a worker thread of our own, never from inside a Zenoh callback.
"""

from __future__ import annotations

import json
import queue
import threading
from typing import Callable

import zenoh

from service.commands import encode_payload
from service.config import ZenohConfig

MSGPACK = zenoh.Encoding("application/msgpack")
QueryHandler = Callable[[bytes | None, str], dict]


def zenoh_config(config: ZenohConfig) -> zenoh.Config:
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps(config.mode))
    conf.insert_json5("scouting/multicast/enabled", json.dumps(config.multicast_scouting))
    conf.insert_json5("listen/endpoints", json.dumps(list(config.listen)))
    conf.insert_json5("connect/endpoints", json.dumps(list(config.connect)))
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
        self._queries: queue.SimpleQueue = queue.SimpleQueue()
        self._query_handlers: dict[str, QueryHandler] = {}
        self._query_thread: threading.Thread | None = None

    def key(self, suffix: str) -> str:
        return f"{self.prefix}/{suffix}"

    def open(self) -> None:
        self._session = zenoh.open(zenoh_config(self._config))
        self._query_thread = threading.Thread(target=self._serve_queries, name="zenoh-queries", daemon=True)
        self._query_thread.start()

    def subscribe(self, suffix: str, on_sample: Callable[[bytes, str], None]) -> None:
        """``on_sample(payload, encoding)`` runs on a Zenoh thread: keep it short, never block."""
        def callback(sample: zenoh.Sample) -> None:
            on_sample(sample.payload.to_bytes(), str(sample.encoding))

        self._declared.append(self._session.declare_subscriber(self.key(suffix), callback))

    def serve(self, suffix: str, handler: QueryHandler) -> None:
        """Answer gets on ``suffix``: ``handler(payload or None, encoding)`` returns the reply map."""
        key = self.key(suffix)
        self._query_handlers[key] = handler
        self._declared.append(self._session.declare_queryable(key, self._queries.put))

    def publish(self, suffix: str, message: dict) -> None:
        publisher = self._publishers.get(suffix)
        if publisher is None:
            publisher = self._session.declare_publisher(self.key(suffix), encoding=MSGPACK)
            self._publishers[suffix] = publisher
        publisher.put(encode_payload(message))

    def hold_token(self, suffix: str) -> None:
        self._declared.append(self._session.liveliness().declare_token(self.key(suffix)))

    def watch_tokens(self, suffix_pattern: str, on_join: Callable[[str], None], on_leave: Callable[[str], None]) -> None:
        def callback(sample: zenoh.Sample) -> None:
            token = str(sample.key_expr)
            (on_join if sample.kind == zenoh.SampleKind.PUT else on_leave)(token)

        subscriber = self._session.liveliness().declare_subscriber(self.key(suffix_pattern), callback, history=True)
        self._declared.append(subscriber)

    def close(self) -> None:
        if self._session is None:
            return
        self._queries.put(None)
        close_session(self._session, [*self._declared, *self._publishers.values()])
        if self._query_thread is not None:
            self._query_thread.join(timeout=2.0)
        self._declared.clear()
        self._publishers.clear()
        self._session = None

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
