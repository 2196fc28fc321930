"""`npst paint`: the collaborator's client. Marks wall cells as painted by the person, or starts a fresh wall.

    npst paint --cells 3,7      # put {cells: [3, 7]} on npst/teo/paint
    npst paint --reset          # put {reset: true}

Cells are indexed row-major from the top left of the wall (see ``policies.cgda.paint``). The payload is
a msgpack map; the daemon's paint mode subscribes to the key and the OET loop sees the cells at its next
perception step.
"""

from __future__ import annotations

import argparse
import json
import sys

import msgpack

KEY = "npst/teo/paint"
DEFAULT_ENDPOINT = "tcp/127.0.0.1:7447"


def parse_cells(text: str) -> list[int]:
    """``"3,7"`` -> ``[3, 7]`` (duplicates dropped, order kept)."""
    cells: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            cell = int(part)
        except ValueError:
            raise argparse.ArgumentTypeError(f"cell {part!r} is not an integer") from None
        if cell < 0:
            raise argparse.ArgumentTypeError(f"cell {cell} is negative")
        if cell not in cells:
            cells.append(cell)
    if not cells:
        raise argparse.ArgumentTypeError("give at least one cell, e.g. --cells 3,7")
    return cells


def payload(args: argparse.Namespace) -> bytes:
    message: dict = {"reset": True} if args.reset else {"cells": list(args.cells)}
    return msgpack.packb(message)


def open_session(endpoints: list[str]):
    import zenoh

    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("connect/endpoints", json.dumps(endpoints))
    return zenoh.open(config)


def send(args: argparse.Namespace, payload: bytes, what: str, command: str = "paint") -> int:
    """Put ``payload`` on ``args.key`` through a Zenoh session to ``args.connect``; say ``what`` it did."""
    endpoints = args.connect or [DEFAULT_ENDPOINT]
    try:
        session = open_session(endpoints)
    except Exception as error:  # noqa: BLE001 - zenoh raises its own error types
        print(f"npst {command}: cannot open a Zenoh session to {', '.join(endpoints)}: {error}", file=sys.stderr)
        return 1
    try:
        session.put(args.key, payload)
    finally:
        session.close()
    print(f"npst {command}: {what} (put on {args.key})")
    return 0


def handle(args: argparse.Namespace) -> int:
    what = "reset the wall" if args.reset else f"cells {','.join(map(str, args.cells))} painted by the collaborator"
    return send(args, payload(args), what)


def register(subparsers) -> None:
    parser = subparsers.add_parser("paint", help="mark wall cells painted by the collaborator, or reset the wall",
                                   description=__doc__.splitlines()[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--cells", type=parse_cells, help="comma-separated cell indices, e.g. 3,7")
    what.add_argument("--reset", action="store_true", help="start a fresh wall")
    parser.add_argument("--connect", action="append", metavar="ENDPOINT",
                        help=f"Zenoh endpoint of the daemon (repeatable; default {DEFAULT_ENDPOINT})")
    parser.add_argument("--key", default=KEY, help=f"Zenoh key (default {KEY})")
    parser.set_defaults(handler=handle)
