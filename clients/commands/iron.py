"""`npst iron`: disturb TEO's ironing (the daemon's iron mode), or start it again once it is over.

    npst iron --board 0.03,0,0                # move the board 3 cm forward: {board: [0.03, 0, 0]}
    npst iron --push 0,0,40 --duration 0.5    # push the forearm up with 40 N for half a second
    npst iron --restart                       # back to the start pose, then iron again

The message goes through :meth:`clients.api.NpstClient.iron` to ``npst/<robot>/iron``; the daemon checks
it against its limits (``iron.max_board_shift``, ``iron.max_push_force``, ``iron.max_push_s``) and OET
recovers at its next perception.
"""

from __future__ import annotations

import argparse
import logging
import math

import msgpack

from clients.api import iron_message
from clients.commands.options import add_endpoint_arguments
from clients.commands.paint import send
from clients.defaults import TEO_ROBOT

PUSH_S = 0.5

log = logging.getLogger(__name__)


def parse_vector(text: str) -> list[float]:
    """``"0.03,0,0"`` -> ``[0.03, 0.0, 0.0]``."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not three comma-separated numbers") from None
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"{text!r} is not three finite numbers, e.g. 0.03,0,0")
    return values


def message(args: argparse.Namespace) -> dict:
    if args.restart:
        return iron_message(restart=True)
    if args.board is not None:
        return iron_message(board=args.board)
    return iron_message(push=args.push, duration=args.duration)


def payload(args: argparse.Namespace) -> bytes:
    """The msgpack bytes ``NpstClient.iron`` puts for these arguments."""
    return msgpack.packb(message(args))


def handle(args: argparse.Namespace) -> int:
    if args.restart:
        what = "restart"
    elif args.board is not None:
        what = f"board moved by {args.board} m"
    else:
        what = f"arm pushed with {args.push} N for {args.duration:g} s"
    try:
        sent = message(args)  # checked before a session opens
    except ValueError as error:
        log.error("%s", error)
        return 2
    return send(args, "iron", lambda c: c.iron(**sent), what)


def register(subparsers) -> None:
    parser = subparsers.add_parser("iron", help="move the ironing board, push TEO's arm, or iron again",
                                   description=__doc__.splitlines()[0])
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--board", type=parse_vector, metavar="DX,DY,DZ", help="move the board (m)")
    what.add_argument("--push", type=parse_vector, metavar="FX,FY,FZ", help="push the forearm (N)")
    what.add_argument("--restart", action="store_true", help="once the action is over: iron again from the start")
    parser.add_argument("--duration", type=float, default=PUSH_S,
                        help=f"seconds a --push lasts (default {PUSH_S:g}; the daemon caps it at iron.max_push_s)")
    add_endpoint_arguments(parser, robot=TEO_ROBOT)
    parser.set_defaults(handler=handle)
