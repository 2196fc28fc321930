"""`npst config show`: print the effective daemon config (the file, the ``--set`` overrides, the
defaults) as YAML, less the sections the config's mode does not read; the output reads back as a
config file that gives the same daemon.

    npst config show [--config FILE] [--set KEY=VALUE ...]
"""

from __future__ import annotations

import argparse
import logging

from clients.commands.options import add_config_arguments, config_path

log = logging.getLogger(__name__)


def show(args: argparse.Namespace) -> int:
    from service.config import ConfigError, dump_config, load_config

    try:
        config = load_config(config_path(args), args.overrides)
    except ConfigError as error:
        log.error("%s", error)
        return 2
    print(dump_config(config), end="")
    return 0


def register(subparsers) -> None:
    parser = subparsers.add_parser("config", help="the daemon's configuration: npst config show",
                                   description=__doc__.splitlines()[0])
    actions = parser.add_subparsers(dest="config_action", required=True)
    show_parser = actions.add_parser("show", help="print the effective config as YAML")
    add_config_arguments(show_parser)
    show_parser.set_defaults(handler=show)
