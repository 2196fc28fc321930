"""``npst``: the one console script, with a subcommand for each job."""

from __future__ import annotations

import argparse
import importlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("RERUN_ANALYTICS", "0")

DEFAULT_CONFIG = "config/default.yaml"
# Subcommands that live in their own modules; each module exposes ``register(subparsers)``.
PLUGIN_COMMANDS = ("clients.commands.train", "clients.commands.train_ae", "clients.commands.eval_styles",
                   "clients.commands.paint", "clients.commands.iron", "clients.commands.import_ae", "clients.commands.optimize",
                   "clients.commands.train_discrete")


def _endpoints(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--connect", action="append", metavar="ENDPOINT",
                        help="Zenoh endpoint of the daemon or a router (repeatable; default tcp/127.0.0.1:7447, "
                             "or the --zenoh-config file's)")
    parser.add_argument("--robot", default="panda", help="robot name, the key prefix npst/<robot>/ (default panda)")
    parser.add_argument("--zenoh-config", metavar="FILE",
                        help="Zenoh's own JSON5 config: TLS certificates, user/password (config/zenoh/ has examples)")
    parser.add_argument("--zenoh-mode", choices=("peer", "client"), default="peer",
                        help="client: everything through the endpoint connected to (use it through a router)")


def _client(args: argparse.Namespace):
    from clients.api import NpstClient

    return NpstClient(robot=args.robot, connect=args.connect or None, zenoh_config=args.zenoh_config,
                      mode=args.zenoh_mode)


# --- daemon -------------------------------------------------------------------------------
def cmd_daemon(args: argparse.Namespace) -> int:
    from service.config import ConfigError, load_config
    from service.daemon import run_daemon

    config_path = args.config
    if config_path is None and Path(DEFAULT_CONFIG).exists():
        config_path = DEFAULT_CONFIG
    try:
        config = load_config(config_path)
    except ConfigError as error:
        print(f"npst daemon: {error}", file=sys.stderr)
        return 2
    if args.robot:
        config.robot.name = args.robot
    if args.listen:
        config.zenoh.listen = list(args.listen)
    if args.connect:
        config.zenoh.connect = list(args.connect)
    if args.zenoh_config:
        config.zenoh.config_file = args.zenoh_config
    if config.zenoh.config_file:
        from service.bus import load_zenoh_file

        try:
            load_zenoh_file(config.zenoh.config_file)
        except ConfigError as error:
            print(f"npst daemon: {error}", file=sys.stderr)
            return 2
    if args.no_record:
        config.recording.enabled = False
    record = Path(args.record) if args.record else None
    return run_daemon(config, record, args.rerun_connect, args.duration)


# --- operator side ------------------------------------------------------------------------
def cmd_teleop(args: argparse.Namespace) -> int:
    from clients.api import NoReply
    from clients.teleop import ShapeSpec, file_trajectory, shape_trajectory, stream

    try:
        if args.file:
            trajectory = file_trajectory(Path(args.file), args.rate)
        else:
            trajectory = shape_trajectory(args.shape, ShapeSpec(center=tuple(args.center), size=args.size,
                                                                speed=args.speed))
    except (OSError, ValueError) as error:
        print(f"npst teleop: {error}", file=sys.stderr)
        return 2
    with _client(args) as client:
        client.become_operator()
        try:
            client.wait_for_daemon(timeout=args.wait)
        except NoReply as error:
            print(f"npst teleop: {error}", file=sys.stderr)
            return 1
        sent = stream(client, trajectory, args.rate, args.duration)
    print(f"npst teleop: sent {sent} commands in {args.duration:.1f} s")
    return 0


def cmd_style(args: argparse.Namespace) -> int:
    from clients.api import NoReply

    with _client(args) as client:
        try:
            reply = client.style(args.name, args.strength, timeout=args.timeout)
        except NoReply as error:
            print(f"npst style: {error}", file=sys.stderr)
            return 1
    print(json.dumps(reply))
    return 0 if reply.get("ok") else 1


def cmd_review(args: argparse.Namespace) -> int:
    from clients.review import format_summary, summarise

    path = Path(args.file)
    try:
        summary = summarise(path)
    except (OSError, ValueError) as error:
        print(f"npst review: cannot read {path}: {error}", file=sys.stderr)
        return 1
    print(json.dumps(summary, indent=2) if args.json else format_summary(summary))
    if args.open:
        viewer = shutil.which("rerun") or str(Path(sys.executable).with_name("rerun"))
        if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
            print("npst review: no display here; open it elsewhere with: rerun " + str(path))
            return 0
        subprocess.Popen([viewer, str(path)])
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    if args.target in ("cgda", "npst"):
        module = importlib.import_module(f"clients.commands.bench_{args.target}")
        return module.run(args)
    from clients import bench

    if args.seconds is None:
        args.seconds = {"recording": 3600.0, "flood": 5.0}.get(args.target, 10.0)
    return bench.run(args)


def cmd_router(args: argparse.Namespace) -> int:
    from clients.router import DEFAULT_LISTEN, run_router
    from service.config import ConfigError

    listen = args.listen or ([] if args.zenoh_config else [DEFAULT_LISTEN])
    try:
        return run_router(listen, args.connect or [], args.zenoh_config, args.duration)
    except ConfigError as error:
        print(f"npst router: {error}", file=sys.stderr)
        return 2


def cmd_demo(args: argparse.Namespace) -> int:
    from clients.demo import run_demo

    return run_demo(args)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="npst", description="npst-teleop: styled teleoperation daemon and tools")
    sub = parser.add_subparsers(dest="command", required=True)

    daemon = sub.add_parser("daemon", help="run the teleoperation daemon")
    daemon.add_argument("--config", help=f"YAML config (default {DEFAULT_CONFIG})")
    daemon.add_argument("--robot", help="robot name, the key prefix npst/<robot>/ (default from config: panda)")
    daemon.add_argument("--listen", action="append", metavar="ENDPOINT", help="Zenoh listen endpoint (repeatable)")
    daemon.add_argument("--connect", action="append", metavar="ENDPOINT",
                        help="Zenoh endpoint to connect to, e.g. a zenohd router tcp/HOST:7447 (repeatable)")
    daemon.add_argument("--zenoh-config", metavar="FILE",
                        help="Zenoh's own JSON5 config merged in: TLS, mTLS, user/password, access control "
                             "(examples in config/zenoh/)")
    daemon.add_argument("--record", metavar="PATH", help="Rerun file (default recordings/<UTC time>-<robot>.rrd)")
    daemon.add_argument("--no-record", action="store_true", help="do not write a recording file")
    daemon.add_argument("--rerun-connect", metavar="URL", help="also stream live to a Rerun viewer")
    daemon.add_argument("--duration", type=float, help="stop by itself after this many seconds")
    daemon.set_defaults(handler=cmd_daemon)

    teleop = sub.add_parser("teleop", help="scripted operator streaming a shape or a CSV trajectory")
    _endpoints(teleop)
    teleop.add_argument("--shape", choices=("line", "circle", "figure8", "square"), default="figure8")
    teleop.add_argument("--file", help="CSV trajectory: rows t,x,y,z or x,y,z (metres)")
    teleop.add_argument("--rate", type=float, default=50.0, help="commands per second (default 50)")
    teleop.add_argument("--duration", type=float, default=10.0, help="seconds (default 10)")
    teleop.add_argument("--speed", type=float, default=0.15, help="path speed in m/s (default 0.15)")
    teleop.add_argument("--size", type=float, default=0.12, help="half-extent of the shape in metres")
    teleop.add_argument("--center", type=float, nargs=3, default=(0.5, 0.0, 0.45), metavar=("X", "Y", "Z"))
    teleop.add_argument("--wait", type=float, default=10.0, help="seconds to wait for the daemon")
    teleop.set_defaults(handler=cmd_teleop)

    style = sub.add_parser("style", help="query the style, or switch it: npst style NAME [--strength X]")
    _endpoints(style)
    style.add_argument("name", nargs="?", help="style to switch to (none, angry, happy, calm, sad, ...)")
    style.add_argument("--strength", type=float, help="blend between operator (0) and style policy (1)")
    style.add_argument("--timeout", type=float, default=2.0)
    style.set_defaults(handler=cmd_style)

    review = sub.add_parser("review", help="summarise a recording")
    review.add_argument("file", help="the .rrd file (its .partN segments are read too)")
    review.add_argument("--json", action="store_true", help="print the summary as JSON")
    review.add_argument("--open", action="store_true", help="also open it in the Rerun viewer")
    review.set_defaults(handler=cmd_review)

    bench = sub.add_parser("bench", help="benchmarks: latency, loop, recording, cgda, npst")
    bench.add_argument("target", choices=("latency", "loop", "recording", "flood", "soak", "cgda", "npst"))
    bench.add_argument("--minutes", type=float, default=10.0, help="soak: how long (default 10)")
    bench.add_argument("--seconds", type=float, default=None,
                       help="length of each measured phase (default 10; flood: 5; recording: simulated seconds, default 3600)")
    bench.add_argument("--config", help="YAML config for the daemon under test")
    for target in ("cgda", "npst"):
        try:
            importlib.import_module(f"clients.commands.bench_{target}").add_arguments(bench)
        except ImportError:
            pass
    bench.set_defaults(handler=cmd_bench)

    router = sub.add_parser("router", help="a Zenoh router for daemons and clients on several hosts")
    router.add_argument("--listen", action="append", metavar="ENDPOINT",
                        help="endpoint to route on (repeatable; default tcp/127.0.0.1:7447, or the config file's)")
    router.add_argument("--connect", action="append", metavar="ENDPOINT", help="another router (repeatable)")
    router.add_argument("--zenoh-config", metavar="FILE", help="Zenoh's own JSON5 config (TLS, access control)")
    router.add_argument("--duration", type=float, help="stop by itself after this many seconds")
    router.set_defaults(handler=cmd_router)

    demo = sub.add_parser("demo", help="the main job: daemon + scripted figure-eight + review")
    demo.add_argument("--duration", type=float, default=30.0)
    demo.add_argument("--config", help="YAML config for the daemon")
    demo.set_defaults(handler=cmd_demo)

    for module_name in PLUGIN_COMMANDS:
        try:
            module = importlib.import_module(module_name)
        except ImportError as error:
            if error.name != module_name:
                raise
            continue
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.handler(args)


if __name__ == "__main__":
    sys.exit(main())
