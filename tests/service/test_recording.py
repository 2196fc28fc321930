"""Recordings are real Rerun files: verified by the rerun CLI and read back by ``npst review``."""

import os
import time
from pathlib import Path

import pytest

from clients.review import format_summary, read_recording, segments, summarise
from service.config import RecordingConfig, Workspace
from service.events import Event
from service.recording import Recorder
from service.recording_reader import RecordedEvent
from service.teleop.recording import TeleopRecording, teleop_blueprint
from tests.helpers import build_loop, packed, verify


def record_run(path: Path, config: RecordingConfig, seconds: float) -> Recorder:
    loop = build_loop()
    schema = TeleopRecording(loop.robot.link_geometry(), Workspace(), config.rate_hz)
    recorder = Recorder(config, path, None, teleop_blueprint(config.trail_seconds), schema.log_static)
    recorder.start()
    wall = 0.0
    latencies_logged = 0
    started = time.monotonic()
    while time.monotonic() - started < seconds:
        for _ in range(20):
            loop.inbox.offer(packed([0.5, 0.1, 0.45], stamp=wall - 0.002), "", received=wall)
            loop.tick(wall)
            wall += loop.dt
        recorder.at(loop.sim_time)
        for event in loop.events.drain():
            recorder.event(event)
        new_latencies, latencies_logged = loop.latencies.since(latencies_logged)
        schema.snapshot(recorder, loop.latest_snapshot, new_latencies)
    recorder.event(Event("style", "style calm at strength 0.50"))
    recorder.close()
    return recorder


def test_recording_verifies_and_reads_back(tmp_path):
    path = tmp_path / "run.rrd"
    record_run(path, RecordingConfig(), seconds=1.0)
    verify(path)
    recording = read_recording(path)
    assert len(recording.values("metrics/tracking/error_mm")) > 10
    assert recording.mode == "teleop"
    summary = summarise(path)
    assert summary["mode"] == "teleop"
    assert summary["accepted"] > 100
    assert summary["style_switches"] == ["style calm at strength 0.50"]
    assert summary["latency_ms"]["p50"] > 1.0
    assert summary["duration_s"] > 0.5


def test_long_runs_rotate_into_segments_that_all_verify(tmp_path):
    path = tmp_path / "long.rrd"
    recorder = record_run(path, RecordingConfig(rotate_after_s=1.0), seconds=4.0)
    assert len(recorder.segments) >= 2
    assert segments(path) == recorder.segments
    for segment in recorder.segments:
        verify(segment)
    single = summarise(path)
    assert single["segments"] == len(recorder.segments)
    assert single["accepted"] > 0


def test_review_reads_what_retention_left_when_the_first_file_is_gone(tmp_path):
    path = tmp_path / "long.rrd"
    recorder = record_run(path, RecordingConfig(rotate_after_s=1.0), seconds=4.0)
    assert len(recorder.segments) >= 3
    whole = summarise(path)
    path.unlink()  # retention deletes the oldest segment first
    assert segments(path) == recorder.segments[1:]
    left = summarise(path)
    assert left["segments"] == len(recorder.segments) - 1
    assert left["accepted"] > 0 and 0 < left["duration_s"] < whole["duration_s"]


def test_an_unreachable_live_viewer_never_holds_up_the_file(tmp_path):
    loop = build_loop()
    config = RecordingConfig(flush_timeout_s=0.5)
    schema = TeleopRecording(loop.robot.link_geometry(), Workspace(), config.rate_hz)
    path = tmp_path / "with-viewer.rrd"
    recorder = Recorder(config, path, "rerun+http://127.0.0.1:9/proxy", teleop_blueprint(5.0), schema.log_static)
    recorder.start()
    for _ in range(200):
        loop.tick(0.0)
    recorder.at(loop.sim_time)
    schema.snapshot(recorder, loop.latest_snapshot, [])
    started = time.monotonic()
    recorder.close()
    assert time.monotonic() - started < 20.0
    verify(path)
    assert summarise(path)["duration_s"] >= 0.0


def test_retention_deletes_the_oldest_files_by_total_and_age_never_the_current(tmp_path):
    from service.recording import apply_retention

    now = time.time()
    sizes = {"a.rrd": 400_000, "b.rrd": 400_000, "c.rrd": 400_000, "current.rrd": 400_000}
    for age_h, (name, size) in zip((50, 30, 2, 100), sizes.items()):
        (tmp_path / name).write_bytes(b"x" * size)
        os.utime(tmp_path / name, (now - age_h * 3600, now - age_h * 3600))
    (tmp_path / "notes.txt").write_text("not a recording")
    notices = apply_retention(tmp_path, tmp_path / "current.rrd", max_total_mb=1.0, max_age_h=40, now=now)
    # a.rrd: older than 40 h; b.rrd: the total was still over 1 MB; c.rrd fits; current.rrd is never deleted
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.rrd", "current.rrd", "notes.txt"]
    assert len(notices) == 2 and "older than 40 h" in notices[0] and "over 1 MB" in notices[1]
    assert apply_retention(tmp_path, None, max_total_mb=0.0, max_age_h=0.0, now=now) == []  # both off


def test_a_rotating_run_keeps_only_what_retention_allows(tmp_path):
    import dataclasses

    config = RecordingConfig(rotate_after_s=1.0, max_total_mb=0.000001)
    loop = build_loop()
    schema = TeleopRecording(loop.robot.link_geometry(), Workspace(), config.rate_hz)
    recorder = Recorder(config, tmp_path / "kept.rrd", None, teleop_blueprint(config.trail_seconds), schema.log_static)
    recorder.start()
    for frame in range(200):  # 4 s of simulated time at 50 Hz, however busy the machine is
        schema.snapshot(recorder, dataclasses.replace(loop.latest_snapshot, sim_time=frame / 50.0), [])
    recorder.close()
    assert len(recorder.segments) >= 3
    assert [p for p in tmp_path.iterdir()] == [recorder.segments[-1]]  # the segment being written stayed
    assert len(recorder.take_notices()) == len(recorder.segments) - 1
    verify(recorder.segments[-1])


def test_events_come_back_with_their_data_and_review_reads_facts_from_it(tmp_path):
    path = tmp_path / "events.rrd"
    loop = build_loop()
    schema = TeleopRecording(loop.robot.link_geometry(), Workspace(), 50.0)
    recorder = Recorder(RecordingConfig(), path, None, teleop_blueprint(5.0), schema.log_static)
    recorder.start()
    recorder.at(1.0)
    recorder.event(Event("rejected", "bad_pos: 'pos' must be 3 numbers", {"reason": "bad_pos"}))
    recorder.at(2.0)
    recorder.event(Event("rejected", "old_seq: 4 more this second", {"reason": "old_seq", "count": 4, "seq": [1, 2]}))
    recorder.event(Event("info", "nothing attached"))
    recorder.close()
    recording = read_recording(path)
    assert recording.events("rejected") == [
        RecordedEvent(1.0, "bad_pos: 'pos' must be 3 numbers", {"reason": "bad_pos"}),
        RecordedEvent(2.0, "old_seq: 4 more this second", {"reason": "old_seq", "count": 4, "seq": [1, 2]})]
    assert recording.events("info") == [RecordedEvent(2.0, "nothing attached", {})]
    summary = summarise(path)
    assert summary["rejected_by_reason"] == {"bad_pos": 1, "old_seq": 4}
    assert "1 bad_pos, 4 old_seq" in format_summary(summary)


def test_review_refuses_a_recording_of_an_unknown_mode(tmp_path):
    path = tmp_path / "dance.rrd"
    recorder = Recorder(RecordingConfig(), path, None, teleop_blueprint(5.0), lambda r: r.mark_mode("dance"))
    recorder.start()
    recorder.close()
    with pytest.raises(ValueError, match="unknown mode 'dance'"):
        summarise(path)


def test_policy_steps_record_their_losses_time_and_how_much_of_the_style_was_left(tmp_path):
    import numpy as np

    from service.teleop.recording import POLICY_STEP_MS, STYLE_REST_FACTOR
    from service.teleop.style_stage import PolicyStep

    path = tmp_path / "steps.rrd"
    schema = TeleopRecording(build_loop().robot.link_geometry(), Workspace(), 50.0)
    recorder = Recorder(RecordingConfig(), path, None, teleop_blueprint(5.0), schema.log_static)
    recorder.start()
    for i, factor in enumerate((1.0, 0.9, 0.8)):
        window = np.zeros((3, 3))
        schema.policy_step(recorder, PolicyStep(0.1 * (i + 1), "happy", np.zeros(3), {"content": 0.5}, window, window,
                                                2.0 + i, factor))
    recorder.close()
    verify(path)
    recording = read_recording(path)
    assert list(recording.values(STYLE_REST_FACTOR)) == pytest.approx([1.0, 0.9, 0.8])
    assert list(recording.values(POLICY_STEP_MS)) == pytest.approx([2.0, 3.0, 4.0])
    assert summarise(path)["policy_steps"] == 3
