"""Wire decoding: sample payloads (msgpack or JSON) into Python values, and values back into msgpack.

Decoding never raises anything but :class:`CommandRejected`, whose ``reason`` is a short stable
code that the daemon counts and reports on ``events``.
"""

from __future__ import annotations

import json

import msgpack


class CommandRejected(ValueError):
    def __init__(self, reason: str, detail: str) -> None:
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail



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
