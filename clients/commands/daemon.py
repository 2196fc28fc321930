"""`npst daemon`: run the teleoperation daemon (the Panda's teleop, or TEO's paint or iron mode).

    npst daemon [--config FILE] [--set KEY=VALUE ...] [--robot NAME] [--listen ENDPOINT] [--no-record]

The flags below are shorthands for config keys (``--robot`` is ``robot.name``, ``--listen`` is
``zenoh.listen``, ...): every value goes through the config's validation, and a bad one exits 2.
"""

from __future__ import annotations

import argparse
import logging
from pathlib import Path
from typing import Any

from clients.commands.options import add_config_arguments, config_path

log = logging.getLogger(__name__)


def flag_values(args: argparse.Namespace) -> list[tuple[str, Any]]:
    """The config keys the shorthand flags set, applied after the file and ``--set``."""
    values: list[tuple[str, Any]] = []
    if args.robot:
        values.append(("robot.name", args.robot))
    if args.listen:
        values.append(("zenoh.listen", list(args.listen)))
    if args.connect:
        values.append(("zenoh.connect", list(args.connect)))
    if args.zenoh_config:
        values.append(("zenoh.config_file", args.zenoh_config))
    if args.no_record:
        values.append(("recording.enabled", False))
    return values


def handle(args: argparse.Namespace) -> int:
    from service.bus import load_zenoh_file
    from service.config import ConfigError, load_config
    from service.teleop.placement import PlacementError, other_cpus

    try:
        config = load_config(config_path(args), args.overrides, flag_values(args))
        if config.zenoh.config_file:
            load_zenoh_file(config.zenoh.config_file)
        if config.mode == "teleop" and config.control.cpus:
            other_cpus(config.control.cpus)  # the CPUs exist on this machine, and some are left
    except (ConfigError, PlacementError) as error:
        log.error("%s", error)
        return 2
    from service.daemon import run_daemon  # loads MuJoCo, Ruckig and Rerun: only once the config is good

    return run_daemon(config, Path(args.record) if args.record else None, args.rerun_connect, args.duration)


def register(subparsers) -> None:
    parser = subparsers.add_parser("daemon", help="run the teleoperation daemon", description=__doc__.splitlines()[0])
    add_config_arguments(parser)
    parser.add_argument("--robot", help="robot name, the key prefix npst/<robot>/ (robot.name)")
    parser.add_argument("--listen", action="append", metavar="ENDPOINT", help="Zenoh listen endpoint (repeatable; zenoh.listen)")
    parser.add_argument("--connect", action="append", metavar="ENDPOINT",
                        help="Zenoh endpoint to connect to, e.g. a zenohd router tcp/HOST:7447 (repeatable; zenoh.connect)")
    parser.add_argument("--zenoh-config", metavar="FILE",
                        help="Zenoh's own JSON5 config merged in: TLS, mTLS, user/password, access control "
                             "(examples in config/zenoh/; zenoh.config_file)")
    parser.add_argument("--record", metavar="PATH", help="Rerun file (default recordings/<UTC time>-<robot>.rrd)")
    parser.add_argument("--no-record", action="store_true", help="do not write a recording file (recording.enabled: false)")
    parser.add_argument("--rerun-connect", metavar="URL", help="also stream live to a Rerun viewer")
    parser.add_argument("--duration", type=float, help="stop by itself after this many seconds")
    parser.set_defaults(handler=handle)
