"""The main job: a daemon, a scripted figure-eight operator with style changes, then the review."""

from __future__ import annotations

import sys
import time
from datetime import UTC, datetime
from pathlib import Path

from clients.daemon_process import DaemonProcess
from clients.review import format_summary, summarise
from clients.teleop import ShapeSpec, shape_trajectory, stream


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
    log = Path("recordings") / f"{stamp}-demo-daemon.log"
    record.parent.mkdir(parents=True, exist_ok=True)
    print(f"npst demo: starting the daemon (log {log})", flush=True)
    daemon = DaemonProcess(record=record, config=args.config, log=log).start(timeout=120.0)
    try:
        with daemon.client() as client:
            client.become_operator("demo")
            available = client.style()["available"]
            if available == ["none"]:
                print("npst demo: no style policies loaded (policies/weights); running without styles", flush=True)
            schedule = style_schedule(available, args.duration)
            pending = list(schedule)

            def switch(t: float) -> None:
                while pending and pending[0][0] <= t:
                    _, style, strength = pending.pop(0)
                    reply = client.style(style, strength)
                    state = "ok" if reply.get("ok") else f"refused: {reply.get('error')}"
                    print(f"npst demo: t={t:5.1f} s style {style} strength {strength:.1f} ({state})", flush=True)

            trajectory = shape_trajectory("figure8", ShapeSpec(speed=0.15))
            print(f"npst demo: streaming a figure-eight for {args.duration:.0f} s", flush=True)
            sent = stream(client, trajectory, 50.0, args.duration, on_tick=switch)
            print(f"npst demo: sent {sent} commands", flush=True)
            time.sleep(0.3)  # let the watchdog bring the arm to a stop on camera
    finally:
        code = daemon.stop()
    if code != 0:
        print(f"npst demo: the daemon exited with {code}; see {log}", file=sys.stderr)
        return 1
    print(format_summary(summarise(record)))
    print(f"\nrecording: {record}\nopen it with: .venv/bin/rerun {record}")
    return 0
