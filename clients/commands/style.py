"""`npst style`: query the daemon's style, or switch it: ``npst style NAME [--strength X]``."""

from __future__ import annotations

import argparse
import json
import logging

from clients.commands.options import add_endpoint_arguments, client
from clients.defaults import QUERY_TIMEOUT_S

log = logging.getLogger(__name__)


def handle(args: argparse.Namespace) -> int:
    from clients.api import NoReply

    with client(args) as session:
        try:
            reply = session.style(args.name, args.strength, timeout=args.timeout)
        except NoReply as error:
            log.error("%s", error)
            return 1
    print(json.dumps(reply))
    return 0 if reply.get("ok") else 1


def register(subparsers) -> None:
    parser = subparsers.add_parser("style", help="query the style, or switch it: npst style NAME [--strength X]",
                                   description=__doc__.splitlines()[0])
    add_endpoint_arguments(parser)
    parser.add_argument("name", nargs="?", help="style to switch to (none, angry, happy, calm, sad, ...)")
    parser.add_argument("--strength", type=float, help="blend between operator (0) and style policy (1)")
    parser.add_argument("--timeout", type=float, default=QUERY_TIMEOUT_S,
                        help=f"seconds to wait for the daemon's answer (default {QUERY_TIMEOUT_S:g})")
    parser.set_defaults(handler=handle)
