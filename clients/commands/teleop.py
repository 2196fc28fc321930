"""`npst teleop`: a scripted operator streaming a shape or a CSV trajectory to the daemon."""

from __future__ import annotations

import argparse
import logging
from pathlib import Path

from clients.commands.options import add_endpoint_arguments, client
from clients.defaults import DAEMON_WAIT_S
from clients.teleop import SHAPES, ShapeSpec

log = logging.getLogger(__name__)


def handle(args: argparse.Namespace) -> int:
    from clients.api import NoReply
    from clients.teleop import file_trajectory, shape_trajectory, stream

    try:
        if args.file:
            trajectory = file_trajectory(Path(args.file), args.rate)
        else:
            trajectory = shape_trajectory(args.shape, ShapeSpec(center=tuple(args.center), size=args.size,
                                                                speed=args.speed))
    except (OSError, ValueError) as error:
        log.error("%s", error)
        return 2
    with client(args) as session:
        session.become_operator()
        try:
            session.wait_for_daemon(timeout=args.wait)
        except NoReply as error:
            log.error("%s", error)
            return 1
        sent = stream(session, trajectory, args.rate, args.duration)
    print(f"npst teleop: sent {sent} commands in {args.duration:.1f} s")
    return 0


def positive(text: str) -> float:
    value = float(text)
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be positive, got {text}")
    return value


def register(subparsers) -> None:
    spec = ShapeSpec()  # its defaults are the option defaults
    parser = subparsers.add_parser("teleop", help="scripted operator streaming a shape or a CSV trajectory",
                                   description=__doc__.splitlines()[0])
    add_endpoint_arguments(parser)
    parser.add_argument("--shape", choices=SHAPES, default="figure8")
    parser.add_argument("--file", help="CSV trajectory: rows t,x,y,z or x,y,z (metres)")
    parser.add_argument("--rate", type=positive, default=50.0, help="commands per second (default 50)")
    parser.add_argument("--duration", type=float, default=10.0, help="seconds (default 10)")
    parser.add_argument("--speed", type=positive, default=spec.speed, help=f"path speed in m/s (default {spec.speed})")
    parser.add_argument("--size", type=float, default=spec.size,
                        help=f"half-extent of the shape in metres (default {spec.size})")
    parser.add_argument("--center", type=float, nargs=3, default=spec.center, metavar=("X", "Y", "Z"))
    parser.add_argument("--wait", type=float, default=DAEMON_WAIT_S,
                        help=f"seconds to wait for the daemon (default {DAEMON_WAIT_S:g})")
    parser.set_defaults(handler=handle)
