"""``npst bench policy``: how long the daemon waits for a style policy's target, per shipped style.

It drives the daemon's own style worker (a spawned process with the configured weights, over its pipe)
at the policy rate along a 15 s operator circle, and times each step from the request to the
:class:`~service.teleop.style_messages.StepReply` (the target: what the policy stage waits for) and to
the :class:`~service.teleop.style_messages.StepLosses` that follows it (the losses for the recording).
The baseline, measured in the same run and alternating with it style by style, is a second worker with
``worker_prewarm_ms`` 0: one that blocks on its pipe between steps.
"""

from __future__ import annotations

import dataclasses
import os
import time
from pathlib import Path

import numpy as np

from service.config import load_config
from service.teleop.style_messages import StepLosses, StepReply
from service.teleop.style_stage import NO_STYLE, PolicyWorker, resolve_weights_dir

STEP_TARGET_MS = 5.0  # issue 11: a policy step's p99 on this (2-core) machine
CIRCLE_CENTRE_M = np.array([0.5, 0.0, 0.45])
CIRCLE_RADIUS_M = 0.155  # about 6.5 mm per 0.1 s over a 15 s lap
CIRCLE_PERIOD_S = 15.0


def _operator_at(t: float) -> np.ndarray:
    angle = 2.0 * np.pi * t / CIRCLE_PERIOD_S
    return CIRCLE_CENTRE_M + CIRCLE_RADIUS_M * np.array([np.cos(angle) - 1.0, np.sin(angle), 0.0])


def cpu_seconds(pid: int | None) -> float:
    """User plus system CPU time of process ``pid`` so far (Linux's /proc), NaN where it cannot be read."""
    if pid is None:
        return float("nan")
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return float("nan")
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")  # utime, stime: fields 14, 15 of stat


def time_style(worker: PolicyWorker, style: str, seconds: float, rate_hz: float,
               timeout_s: float) -> tuple[np.ndarray, np.ndarray, int]:
    """(ms to the target, ms to the losses, unanswered steps) of ``style`` stepped for ``seconds``."""
    period = 1.0 / rate_hz
    robot = _operator_at(0.0)
    to_target, to_losses, unanswered = [], [], 0
    deadline = time.monotonic()
    for step in range(max(1, round(seconds * rate_hz))):
        deadline += period
        time.sleep(max(0.0, deadline - time.monotonic()))
        operator = _operator_at(step * period)
        started = time.perf_counter()
        reply = worker.step(style, operator.tolist(), robot.tolist(), step == 0, timeout_s)
        answered = time.perf_counter()
        if not isinstance(reply, StepReply):
            unanswered += 1
            continue
        losses = worker.await_reply(reply.request_id, StepLosses, timeout_s)
        if not isinstance(losses, StepLosses):
            unanswered += 1
            continue
        to_target.append((answered - started) * 1e3)
        to_losses.append((time.perf_counter() - started) * 1e3)
        robot = np.asarray(reply.target, dtype=float)  # a robot that reaches each target
    return np.asarray(to_target), np.asarray(to_losses), unanswered


def _line(name: str, values: np.ndarray) -> str:
    if not len(values):
        return f"    {name:<30} no answers"
    p50, p99 = np.percentile(values, [50, 99])
    return f"    {name:<30} p50 {p50:6.2f}  p99 {p99:6.2f}  max {values.max():6.2f} ms  (n={len(values)})"


def _start(policy, styles: list[str]) -> tuple[PolicyWorker, list[str]]:
    worker = PolicyWorker(policy, resolve_weights_dir(policy.weights_dir))
    loaded, problems = worker.start(styles, policy.worker_start_timeout_s)
    for problem in problems:
        print(f"  {problem}")
    return worker, loaded


def bench_policy(seconds: float, config_path: str | None) -> int:
    policy = load_config(config_path).policy
    styles = [s for s in policy.styles if s != NO_STYLE]
    worker, loaded = _start(policy, styles)
    baseline, baseline_loaded = _start(dataclasses.replace(policy, worker_prewarm_ms=0.0), loaded)
    if not loaded or baseline_loaded != loaded:
        worker.stop()
        baseline.stop()
        print("npst bench policy: no style policy loaded" if not loaded else
              "npst bench policy: the baseline worker did not load the same styles")
        return 1
    print(f"policy step through the daemon's style worker: {', '.join(loaded)}; {seconds:g} s each at "
          f"{policy.rate_hz:g} Hz along a {CIRCLE_PERIOD_S:g} s circle (target: p99 at most {STEP_TARGET_MS:g} ms);"
          f" baseline: a worker that blocks between steps, timed alternately with the configured one "
          f"(worker_prewarm_ms {policy.worker_prewarm_ms:g})")
    failures = []
    try:
        for index, style in enumerate(loaded):
            runs, busy = {}, {}
            for name, which in (("baseline", baseline), ("configured", worker))[::1 if index % 2 == 0 else -1]:
                cpu_before, started = cpu_seconds(which.pid), time.monotonic()
                runs[name] = time_style(which, style, seconds, policy.rate_hz, policy.step_timeout_s)
                busy[name] = (cpu_seconds(which.pid) - cpu_before) / (time.monotonic() - started)
            to_target, to_losses, unanswered = runs["configured"]
            base_target, _, base_unanswered = runs["baseline"]
            print(f"  {style}")
            print(_line("target (the stage waits this)", to_target))
            print(_line("then the losses", to_losses))
            print(_line("target, baseline worker", base_target))
            print(f"    worker CPU: {100 * busy['configured']:.1f} % of one core, baseline {100 * busy['baseline']:.1f} %")
            if len(to_target) and len(base_target):
                p99 = float(np.percentile(to_target, 99))
                print(f"    target / baseline: p50 {np.median(to_target) / np.median(base_target):.2f}x, "
                      f"p99 {p99 / np.percentile(base_target, 99):.2f}x")
                if p99 > STEP_TARGET_MS:
                    failures.append(f"{style} p99 {p99:.2f} ms")
            if unanswered or base_unanswered:
                failures.append(f"{style}: {unanswered} + {base_unanswered} (baseline) steps unanswered")
    finally:
        worker.stop()
        baseline.stop()
    print("  verdict: " + ("PASS" if not failures else "FAIL: " + "; ".join(failures)))
    return 0
