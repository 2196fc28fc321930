"""`npst paint`: the collaborator's client. Marks wall cells as painted by the person, or starts a fresh wall.

    npst paint --cells 3,7      # put {cells: [3, 7]} on npst/teo/paint
    npst paint --reset          # put {reset: true}

Cells are indexed row-major from the top left of the wall (see ``policies.cgda.paint``). The message goes
through :meth:`clients.api.NpstClient.paint` to ``npst/<robot>/paint``; the daemon's paint mode checks it
against its wall and the OET loop sees the cells at its next perception step.
"""

from __future__ import annotations

import argparse
import logging

import msgpack

from clients.api import paint_message
from clients.commands.options import add_endpoint_arguments, client
from clients.defaults import TEO_ROBOT

log = logging.getLogger(__name__)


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


def message(args: argparse.Namespace) -> dict:
    return paint_message(reset=True) if args.reset else paint_message(cells=args.cells)


def payload(args: argparse.Namespace) -> bytes:
    """The msgpack bytes ``NpstClient.paint`` puts for these arguments."""
    return msgpack.packb(message(args))


def send(args: argparse.Namespace, suffix: str, put, what: str) -> int:
    """Open a client for ``args``' endpoints, ``put(client)`` the message, say ``what`` was sent."""
    from service.config_schema import ConfigError

    try:
        with client(args) as session:
            put(session)
            key = f"{session.prefix}/{suffix}"
    except ConfigError as error:  # a bad --zenoh-config file
        log.error("%s", error)
        return 2
    except Exception as error:  # noqa: BLE001 - zenoh raises its own error types
        log.error("cannot send on %s: %s", f"npst/{args.robot}/{suffix}", error)
        return 1
    print(f"npst {suffix}: {what} (put on {key})")
    return 0


def handle(args: argparse.Namespace) -> int:
    what = "reset the wall" if args.reset else f"cells {','.join(map(str, args.cells))} painted by the collaborator"
    sent = message(args)
    return send(args, "paint", lambda c: c.paint(**sent), what)


def register(subparsers) -> None:
    parser = subparsers.add_parser("paint", help="mark wall cells painted by the collaborator, or reset the wall",
                                   description=__doc__.splitlines()[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--cells", type=parse_cells, help="comma-separated cell indices, e.g. 3,7")
    what.add_argument("--reset", action="store_true", help="start a fresh wall")
    add_endpoint_arguments(parser, robot=TEO_ROBOT)
    parser.set_defaults(handler=handle)
