"""`npst bench TARGET`: the daemon's benchmarks (latency, loop, recording, flood, soak, in
``clients.bench``; policy, in ``clients.bench_policy``) and the thesis reproductions (cgda:
``bench_cgda``, npst: ``bench_npst``)."""

from __future__ import annotations

import argparse

from clients.commands import bench_cgda, bench_npst

DAEMON_TARGETS = ("latency", "loop", "recording", "flood", "soak")
# seconds of each measured phase when --seconds is not given (recording: simulated seconds)
DEFAULT_SECONDS = {"recording": 3600.0, "flood": 5.0, "policy": 30.0}
PHASE_SECONDS = 10.0


def handle(args: argparse.Namespace) -> int:
    if args.target == "cgda":
        return bench_cgda.run(args)
    if args.target == "npst":
        return bench_npst.run(args)
    if args.seconds is None:
        args.seconds = DEFAULT_SECONDS.get(args.target, PHASE_SECONDS)
    if args.target == "policy":
        from clients.bench_policy import bench_policy  # only this target loads the style worker

        return bench_policy(args.seconds, args.config)
    from clients import bench

    return bench.run(args)


def register(subparsers) -> None:
    parser = subparsers.add_parser("bench", help="benchmarks: latency, loop, recording, flood, soak, policy, cgda, npst",
                                   description=__doc__.splitlines()[0])
    parser.add_argument("target", choices=(*DAEMON_TARGETS, "policy", "cgda", "npst"))
    parser.add_argument("--minutes", type=float, default=10.0, help="soak: how long (default 10)")
    parser.add_argument("--seconds", type=float, default=None,
                        help=f"length of each measured phase (default {PHASE_SECONDS:g}; flood: "
                             f"{DEFAULT_SECONDS['flood']:g}; policy: per style, default {DEFAULT_SECONDS['policy']:g}; "
                             f"recording: simulated seconds, default {DEFAULT_SECONDS['recording']:g})")
    parser.add_argument("--config", help="YAML config for the daemon under test")
    bench_cgda.add_arguments(parser)
    bench_npst.add_arguments(parser)
    parser.set_defaults(handler=handle)
