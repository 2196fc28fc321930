"""Options several commands share (not a command itself): the daemon's config file with its
``--set`` overrides, and a client's Zenoh endpoints.

A client option's default comes from the same place as the client API's (``clients.defaults``), so the
two never disagree.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from clients.defaults import DEFAULT_ENDPOINT, DEFAULT_ROBOT

DEFAULT_CONFIG = "config/default.yaml"

log = logging.getLogger(__name__)


def add_config_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--config", metavar="FILE",
                        help=f"YAML config (default {DEFAULT_CONFIG} when it exists, else the built-in defaults)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="set a config key, e.g. control.watchdog_timeout_s=0.2 (repeatable; validated, "
                             "bounds included, as the file's keys are)")


def config_path(args: argparse.Namespace) -> str | None:
    """``--config``, else ``config/default.yaml`` when run from a checkout, else None (built-in defaults)."""
    if args.config is not None:
        return args.config
    return DEFAULT_CONFIG if Path(DEFAULT_CONFIG).exists() else None


def add_endpoint_arguments(parser: argparse.ArgumentParser, robot: str = DEFAULT_ROBOT) -> None:
    parser.add_argument("--connect", action="append", metavar="ENDPOINT",
                        help=f"Zenoh endpoint of the daemon or a router (repeatable; default {DEFAULT_ENDPOINT}, "
                             "or the --zenoh-config file's)")
    parser.add_argument("--robot", default=robot, help=f"robot name, the key prefix npst/<robot>/ (default {robot})")
    parser.add_argument("--zenoh-config", metavar="FILE",
                        help="Zenoh's own JSON5 config: TLS certificates, user/password (config/zenoh/ has examples)")
    parser.add_argument("--zenoh-mode", choices=("peer", "client"), default="peer",
                        help="client: everything through the endpoint connected to (use it through a router)")


def client(args: argparse.Namespace):
    """An ``NpstClient`` for the endpoint options of ``args``."""
    from clients.api import NpstClient

    return NpstClient(robot=args.robot, connect=args.connect or None, zenoh_config=args.zenoh_config,
                      mode=args.zenoh_mode)
