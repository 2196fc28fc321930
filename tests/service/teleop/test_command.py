import json
import math

import msgpack
import numpy as np
import pytest

from service.config import CommandConfig, Workspace
from service.events import EventQueue
from service.teleop.command import parse_command
from service.teleop.inbox import CommandInbox
from service.wire import CommandRejected, decode_payload

WORKSPACE = Workspace()
CONFIG = CommandConfig()


def command(message, config=CONFIG):
    return parse_command(message, 0.0, WORKSPACE, config)


@pytest.mark.parametrize("encoding", ["application/msgpack", "application/json", "zenoh/bytes", ""])
def test_both_encodings_and_none_decode(encoding):
    message = {"pos": [0.5, 0.0, 0.4], "seq": 3}
    payload = json.dumps(message).encode() if "json" in encoding else msgpack.packb(message)
    if encoding in ("zenoh/bytes", ""):
        for candidate in (json.dumps(message).encode(), msgpack.packb(message)):
            assert decode_payload(candidate, encoding, 4096) == message
    else:
        assert decode_payload(payload, encoding, 4096) == message


def test_json_encoding_is_not_tried_as_msgpack():
    with pytest.raises(CommandRejected) as error:
        decode_payload(msgpack.packb({"pos": [0, 0, 0]}), "application/json", 4096)
    assert error.value.reason == "undecodable"


@pytest.mark.parametrize("payload, reason", [
    (b"\xc1\xff\x00garbage", "undecodable"),
    (b"x" * 5000, "oversize"),
])
def test_undecodable_and_oversize(payload, reason):
    with pytest.raises(CommandRejected) as error:
        decode_payload(payload, "", 4096)
    assert error.value.reason == reason


@pytest.mark.parametrize("message, reason", [
    ([0.5, 0, 0.4], "not_a_map"),
    ({"seq": 1}, "missing_pos"),
    ({"pos": "here"}, "bad_pos"),
    ({"pos": [0.5, 0.0]}, "bad_pos"),
    ({"pos": [0.5, 0.0, 0.4, 1.0]}, "bad_pos"),
    ({"pos": [0.5, "a", 0.4]}, "bad_pos"),
    ({"pos": [0.5, math.nan, 0.4]}, "bad_pos"),
    ({"pos": [0.5, math.inf, 0.4]}, "bad_pos"),
    ({"pos": [0.5, True, 0.4]}, "bad_pos"),
    ({"pos": [0.5, 10**400, 0.4]}, "bad_pos"),
    ({"pos": [0.5, 0.0, 0.4], "vel": [0, 0]}, "bad_vel"),
    ({"pos": [0.5, 0.0, 0.4], "seq": 1.5}, "bad_seq"),
    ({"pos": [0.5, 0.0, 0.4], "stamp": "now"}, "bad_stamp"),
])
def test_malformed_commands_are_rejected_with_a_reason(message, reason):
    with pytest.raises(CommandRejected) as error:
        command(message)
    assert error.value.reason == reason


def test_out_of_workspace_is_clamped_or_rejected():
    clamped = command({"pos": [5.0, -5.0, 0.4]})
    assert clamped.clamped
    assert np.allclose(clamped.position, [WORKSPACE.max[0], WORKSPACE.min[1], 0.4])
    with pytest.raises(CommandRejected) as error:
        command({"pos": [5.0, 0.0, 0.4]}, CommandConfig(out_of_workspace="reject"))
    assert error.value.reason == "out_of_workspace"


def test_velocity_hint_is_limited():
    fast = command({"pos": [0.5, 0.0, 0.4], "vel": [100.0, 0.0, 0.0]})
    assert np.linalg.norm(fast.velocity) == pytest.approx(CONFIG.max_target_speed)


def test_inbox_counts_and_reports():
    events = EventQueue()
    inbox = CommandInbox(WORKSPACE, CONFIG, events)
    assert inbox.offer(msgpack.packb({"pos": [0.5, 0.0, 0.4]}), "") is not None
    assert inbox.offer(b"{not json", "application/json") is None
    assert inbox.offer(msgpack.packb({"pos": [0.5, None, 0.4]}), "") is None
    assert (inbox.accepted, inbox.rejected) == (1, 2)
    reasons = [e.data["reason"] for e in events.drain() if e.kind == "rejected"]
    assert reasons == ["undecodable", "bad_pos"]
    assert np.allclose(inbox.latest.position, [0.5, 0.0, 0.4])


def test_inbox_rate_limit_and_coalesced_rejection_reports():
    events = EventQueue()
    config = CommandConfig(max_rate_hz=100.0)
    inbox = CommandInbox(WORKSPACE, config, events, clock=lambda: 5.0)
    garbage = b"\xc1" * 10
    for _ in range(50):  # a burst at one instant: the first 20 are looked at, then the limit applies
        inbox.offer(garbage, "")
    assert inbox.rejected_by_reason == {"undecodable": 20, "rate_limited": 30}
    first = events.drain()
    assert [(e.data["reason"], e.data["count"]) for e in first] == [("undecodable", 1), ("rate_limited", 1)]
    assert all(len(e.message) < 200 for e in first)
    inbox._clock = lambda: 6.1
    inbox.flush_reports()  # the rest of that second, as one count per reason
    assert sorted((e.data["reason"], e.data["count"]) for e in events.drain()) == [("rate_limited", 29),
                                                                                    ("undecodable", 19)]


def test_essential_events_are_never_dropped():
    events = EventQueue(capacity=5)
    for _ in range(10):
        events.put("rejected", "x", reason="bad_pos")
    events.put("watchdog", "stale", age=0.2)
    events.put("status", "tracking -> stale")
    kinds = [e.kind for e in events.drain()]
    assert kinds.count("rejected") == 5 and events.dropped == 5
    assert kinds[-2:] == ["watchdog", "status"]


def test_seq_backwards_and_operator_ids():
    events = EventQueue()
    now = {"t": 0.0}
    inbox = CommandInbox(WORKSPACE, CommandConfig(seq_reset_s=1.0), events, clock=lambda: now["t"])

    def offer(seq, **extra):
        return inbox.offer(msgpack.packb({"pos": [0.5, 0, 0.4], "seq": seq, **extra}), "")

    assert offer(10, operator="a") is not None
    assert offer(9, operator="a") is None  # backwards from the same operator
    assert offer(9, operator="b") is not None  # another operator's own sequence
    assert offer(3) is not None and offer(2) is not None  # senders without an id are not compared
    now["t"] = 2.0  # operator a was silent for longer than seq_reset_s: a restart
    assert offer(1, operator="a") is not None
    assert inbox.rejected_by_reason == {"old_seq": 1}
    with pytest.raises(CommandRejected) as error:
        command({"pos": [0.5, 0, 0.4], "operator": "a/b"})
    assert error.value.reason == "bad_operator"


@pytest.mark.parametrize("policy", ["any", "exclusive"])
def test_after_a_flood_the_operators_next_command_is_the_latest(policy):
    """The inbox keeps no backlog of a flood, and its rate limit does not outlast the flood: once the
    clock has moved on by one command's share of the rate, the operator's next command is the one obeyed."""
    events = EventQueue()
    now = {"t": 10.0}
    inbox = CommandInbox(WORKSPACE, CONFIG, events, policy, clock=lambda: now["t"])
    inbox.operator_joined("npst/panda/operator/op")
    held = [0.5, 0.0, 0.45]
    assert inbox.offer(msgpack.packb({"pos": held, "operator": "op"}), "") is not None
    rng = np.random.default_rng(0)
    for i in range(2000):  # far more at one instant than the token bucket holds
        payload = rng.bytes(100) if i % 2 else msgpack.packb({"pos": rng.uniform(-1.0, 2.0, 3).tolist(), "seq": i})
        inbox.offer(payload, "")
    assert inbox.rejected_by_reason["rate_limited"] > 1900
    flood_obeyed = not np.allclose(inbox.latest.position, held)
    assert flood_obeyed == (policy == "any")  # under exclusive the flooder, no operator, is refused
    now["t"] += 1.0 / CONFIG.max_rate_hz
    assert inbox.offer(msgpack.packb({"pos": held, "operator": "op"}), "") is not None
    assert np.allclose(inbox.latest.position, held) and inbox.latest.operator == "op"
