"""``npst``: the one console script. Every subcommand is a module of ``clients.commands`` with a
``register(subparsers)``; ``COMMANDS`` below is the whole list.

Exit codes: 0 done, 1 failed (no daemon, a fault, a refused request), 2 bad usage or config (argparse's
own code), 128 + N after signal N (the daemon, on a second SIGINT or SIGTERM; 130 on Ctrl-C elsewhere).
Messages go through ``logging`` to stderr (``--log-level``); a command's results go to stdout.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
from importlib.metadata import PackageNotFoundError, version

from clients.commands import (
    bench,
    config,
    daemon,
    demo,
    eval_styles,
    import_ae,
    iron,
    optimize,
    paint,
    review,
    router,
    style,
    teleop,
    train,
    train_ae,
    train_discrete,
)

os.environ.setdefault("RERUN_ANALYTICS", "0")

COMMANDS = (daemon, teleop, style, paint, iron, review, demo, config, router, bench, train, train_ae,
            train_discrete, eval_styles, optimize, import_ae)
LOG_LEVELS = ("debug", "info", "warning", "error")
LOG_FORMAT = "%(asctime)s %(levelname)s %(name)s: %(message)s"


def package_version() -> str:
    try:
        return version("npst-teleop")
    except PackageNotFoundError:  # run from a checkout that was never installed
        return "unknown (not installed)"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="npst", description="npst-teleop: styled teleoperation daemon and tools")
    parser.add_argument("--version", action="version", version=f"npst {package_version()}")
    parser.add_argument("--log-level", choices=LOG_LEVELS, default="info",
                        help="messages at this level and above go to stderr (default info)")
    sub = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=args.log_level.upper(), format=LOG_FORMAT, stream=sys.stderr)
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        return 128 + signal.SIGINT


if __name__ == "__main__":
    sys.exit(main())
