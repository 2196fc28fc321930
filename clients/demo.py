"""The main job: a daemon, a scripted figure-eight operator with style changes, then the review."""

from __future__ import annotations

import logging
import time
from datetime import UTC, datetime
from pathlib import Path

from clients.daemon_process import DaemonProcess
from clients.review import format_summary, summarise
from clients.teleop import ShapeSpec, shape_trajectory, stream

log = logging.getLogger(__name__)


def style_schedule(available: list[str], duration: float) -> list[tuple[float, str, float]]:
    """(time, style, strength): plain operator first, then every style in turn, one at half strength."""
    styles = [s for s in available if s != "none"]
    if not styles:
        return [(0.0, "none", 0.0)]
    slot = duration / (len(styles) + 1)
    schedule = [(0.0, "none", 0.0)]
    for i, style in enumerate(styles):
        start = slot * (i + 1)
        schedule.append((start, style, 1.0))
        if i == 0:
            schedule.append((start + slot / 2, style, 0.5))
    return schedule


def run_demo(args) -> int:
    stamp = datetime.now(UTC).strftime("%Y%m%dT%H%M%SZ")
    record = Path("recordings") / f"{stamp}-demo-panda.rrd"
    daemon_log = Path("recordings") / f"{stamp}-demo-daemon.log"
    record.parent.mkdir(parents=True, exist_ok=True)
    log.info("starting the daemon (its output in %s)", daemon_log)
    overrides = [word for override in args.overrides for word in ("--set", override)]
    daemon = DaemonProcess(*overrides, record=record, config=args.config, log=daemon_log).start(timeout=120.0)
    try:
        with daemon.client() as client:
            client.become_operator("demo")
            available = client.style()["available"]
            if available == ["none"]:
                log.warning("no style policies loaded (policies/weights); running without styles")
            schedule = style_schedule(available, args.duration)
            pending = list(schedule)

            def switch(t: float) -> None:
                while pending and pending[0][0] <= t:
                    _, style, strength = pending.pop(0)
                    reply = client.style(style, strength)
                    state = "ok" if reply.get("ok") else f"refused: {reply.get('error')}"
                    log.info("t=%5.1f s style %s strength %.1f (%s)", t, style, strength, state)

            trajectory = shape_trajectory("figure8", ShapeSpec(speed=0.15))
            log.info("streaming a figure-eight for %.0f s", args.duration)
            sent = stream(client, trajectory, 50.0, args.duration, on_tick=switch)
            log.info("sent %d commands", sent)
            time.sleep(0.3)  # let the watchdog bring the arm to a stop on camera
    finally:
        code = daemon.stop()
    if code != 0:
        log.error("the daemon exited with %d; see %s", code, daemon_log)
        return 1
    print(format_summary(summarise(record)))
    print(f"\nrecording: {record}\nopen it with: .venv/bin/rerun {record}")
    return 0
