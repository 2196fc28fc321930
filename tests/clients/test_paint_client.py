import argparse
import json
import socket
import threading

import msgpack
import pytest
import zenoh

from clients.commands import paint


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="npst")
    paint.register(parser.add_subparsers())
    return parser


def test_arguments_and_payloads():
    args = _parser().parse_args(["paint", "--cells", "3, 7,3"])
    assert args.cells == [3, 7] and args.handler is paint.handle
    assert msgpack.unpackb(paint.payload(args)) == {"cells": [3, 7]}
    args = _parser().parse_args(["paint", "--reset", "--connect", "tcp/127.0.0.1:1", "--connect", "tcp/127.0.0.1:2"])
    assert msgpack.unpackb(paint.payload(args)) == {"reset": True}
    assert args.connect == ["tcp/127.0.0.1:1", "tcp/127.0.0.1:2"]
    for bad in (["paint"], ["paint", "--cells", "x"], ["paint", "--cells", "-1"], ["paint", "--cells", "1", "--reset"]):
        with pytest.raises(SystemExit):
            _parser().parse_args(bad)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_cells_and_reset_arrive_over_real_zenoh():
    endpoint = f"tcp/127.0.0.1:{_free_port()}"
    config = zenoh.Config()
    config.insert_json5("mode", '"peer"')
    config.insert_json5("scouting/multicast/enabled", "false")
    config.insert_json5("listen/endpoints", json.dumps([endpoint]))
    session = zenoh.open(config)
    received, arrived = [], threading.Event()

    def on_sample(sample):
        received.append(msgpack.unpackb(sample.payload.to_bytes()))
        arrived.set()

    subscriber = session.declare_subscriber("npst/teo/paint", on_sample)  # the default robot: teo
    try:
        for argv, expected in ((["paint", "--cells", "3,7"], {"cells": [3, 7]}), (["paint", "--reset"], {"reset": True})):
            arrived.clear()
            args = _parser().parse_args(argv + ["--connect", endpoint])
            assert args.handler(args) == 0
            assert arrived.wait(5.0), "no sample arrived"
            assert received[-1] == expected
    finally:
        subscriber.undeclare()
        session.close()
