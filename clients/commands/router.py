"""`npst router`: a Zenoh router for daemons and clients on several hosts."""

from __future__ import annotations

import argparse
import logging

from clients.defaults import DEFAULT_ENDPOINT

log = logging.getLogger(__name__)


def handle(args: argparse.Namespace) -> int:
    from clients.router import run_router
    from service.config import ConfigError

    listen = args.listen or ([] if args.zenoh_config else [DEFAULT_ENDPOINT])
    try:
        return run_router(listen, args.connect or [], args.zenoh_config, args.duration)
    except ConfigError as error:
        log.error("%s", error)
        return 2


def register(subparsers) -> None:
    parser = subparsers.add_parser("router", help="a Zenoh router for daemons and clients on several hosts",
                                   description=__doc__.splitlines()[0])
    parser.add_argument("--listen", action="append", metavar="ENDPOINT",
                        help=f"endpoint to route on (repeatable; default {DEFAULT_ENDPOINT}, or the config file's)")
    parser.add_argument("--connect", action="append", metavar="ENDPOINT", help="another router (repeatable)")
    parser.add_argument("--zenoh-config", metavar="FILE", help="Zenoh's own JSON5 config (TLS, access control)")
    parser.add_argument("--duration", type=float, help="stop by itself after this many seconds")
    parser.set_defaults(handler=handle)
