"""`npst demo`: the main job: a daemon, a scripted figure-eight operator with style changes, then the review."""

from __future__ import annotations

import argparse

from clients.commands.options import add_config_arguments


def handle(args: argparse.Namespace) -> int:
    from clients.demo import run_demo

    return run_demo(args)


def register(subparsers) -> None:
    parser = subparsers.add_parser("demo", help="the main job: daemon + scripted figure-eight + review",
                                   description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=30.0, help="seconds of teleoperation (default 30)")
    add_config_arguments(parser)
    parser.set_defaults(handler=handle)
