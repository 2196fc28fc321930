"""Shared slots between the daemon and its control process: consistent reads without locks (real processes)."""

import multiprocessing

import numpy as np
import pytest

from service.teleop.command import Command
from service.teleop.control_slots import CommandSlot, SnapshotSlot
from service.teleop.shared_slots import Layout, SeqlockSlot, SharedRing
from tests.helpers import build_loop, packed

SPAWN = multiprocessing.get_context("spawn")
WIDE = 20_000  # wide enough that a copy racing a write would see two values if the sequence did not guard it


def _write_constant_vectors(slot: SeqlockSlot, writes: int, done) -> None:
    for k in range(1, writes + 1):
        slot.write(np.full(WIDE, float(k)))
    done.set()


def test_a_reader_never_sees_a_half_written_value_from_another_process():
    slot = SeqlockSlot(SPAWN, Layout([("values", WIDE)]))
    done = SPAWN.Event()
    writer = SPAWN.Process(target=_write_constant_vectors, args=(slot, 3000, done))
    writer.start()
    reads, seen = 0, set()
    while not done.is_set() or reads == 0:
        got = slot.read()
        if got is None:
            continue
        version, values = got
        assert version % 2 == 0
        assert values.min() == values.max(), f"torn read: {values.min()} .. {values.max()}"
        seen.add(values[0])
        reads += 1
    writer.join()
    assert writer.exitcode == 0
    assert len(seen) > 1  # the reads overlapped the writes
    assert slot.read()[1][0] == 3000.0 and slot.version == 2 * 3000


def test_layout_names_its_runs_and_refuses_empty_or_repeated_fields():
    layout = Layout([("a", 1), ("b", 3)])
    values = np.arange(4.0)
    assert layout.size == 4 and layout.scalar(values, "a") == 0.0 and layout.view(values, "b").tolist() == [1, 2, 3]
    for fields in ([("a", 0)], [("a", 1), ("a", 2)]):
        with pytest.raises(ValueError):
            Layout(fields)


def test_a_ring_hands_out_what_came_since_a_count_and_keeps_clear_of_the_writer():
    ring = SharedRing(SPAWN, size=40, margin=8)
    for value in range(10):
        ring.add(float(value))
    values, count = ring.since(0)
    assert values.tolist() == list(range(10)) and count == 10
    assert ring.since(7)[0].tolist() == [7.0, 8.0, 9.0] and ring.since(10)[0].size == 0
    for value in range(10, 100):
        ring.add(float(value))
    values, count = ring.since(0)
    assert count == 100 and values.tolist() == list(range(68, 100))  # the newest size - margin only
    with pytest.raises(ValueError):
        SharedRing(SPAWN, size=8, margin=8)


@pytest.mark.parametrize("seq", [None, 0, 7, -3, 2**53 + 1, 2**64 - 1, -(2**63)])
def test_a_command_crosses_the_slot_unchanged(seq):
    slot = CommandSlot(SPAWN)
    assert slot.version == 0
    command = Command(np.array([0.5, -0.1, 0.4]), None if seq is None else np.array([0.1, 0.0, -0.2]), seq,
                      None if seq is None else 1.7e9 + 0.25, 123.456, seq == 7, 1.7e9 + 0.5, "op")
    slot.write(command)
    version, copy = slot.read()
    assert version == 2
    assert copy.position.tolist() == command.position.tolist() and copy.seq == seq and copy.stamp == command.stamp
    assert (copy.velocity is None) == (command.velocity is None)
    if command.velocity is not None:
        assert copy.velocity.tolist() == command.velocity.tolist()
    assert (copy.received, copy.received_wall, copy.clamped) == (command.received, command.received_wall,
                                                                 command.clamped)
    assert copy.operator is None  # the operator policy is applied in the daemon: the loop never needs the id


def test_a_snapshot_crosses_the_slot_into_the_same_state_message():
    from service.teleop.loop import build_snapshot

    loop = build_loop()
    loop.inbox.offer(packed([0.55, 0.05, 0.42], seq=2**40, stamp=99.0), "", received=10.0, received_wall=100.0)
    for k in range(200):
        loop.tick(10.0 + k * loop.dt)
    raw = loop._raw_snapshot
    names = list(raw.link_poses[0])
    slot = SnapshotSlot(SPAWN, len(raw.joint_positions), names)
    slot.write(raw)
    copy = slot.read()
    original, crossed = build_snapshot(raw, "calm", 0.5, "teleop"), build_snapshot(copy, "calm", 0.5, "teleop")
    assert crossed.to_message() == original.to_message()
    assert crossed.last_seq == 2**40 and crossed.status == original.status
    assert [(f.name, f.position.tolist(), f.rotation.tolist()) for f in crossed.link_frames] == \
        [(f.name, f.position.tolist(), f.rotation.tolist()) for f in original.link_frames]


def test_latencies_come_out_with_the_seqs_of_their_commands():
    from service.teleop.control_slots import RingLatencies

    latencies = RingLatencies(SharedRing(SPAWN, 40, margin=8), SharedRing(SPAWN, 40, margin=8))
    for seq in range(100):
        latencies.add(seq / 1000.0, None if seq == 99 else seq)
    values, seqs, count = latencies.since_with_seqs(90)
    assert count == 100 and values.tolist() == [s / 1000.0 for s in range(90, 100)]
    assert seqs[:-1].tolist() == list(range(90, 99)) and np.isnan(seqs[-1])
    values, seqs, _ = latencies.since_with_seqs(0)  # only the newest size - margin, still in step
    assert len(values) == len(seqs) == 32 and (np.round(values[:-1] * 1000) == seqs[:-1]).all()
