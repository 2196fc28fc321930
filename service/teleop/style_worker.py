"""Entry point of the style-policy process: loads every style once, then answers step requests.

The messages are :mod:`service.teleop.style_messages`; a step that raises is answered with
:class:`StepFailed` (its traceback included) and the worker goes on serving. The target is sent before
the step's losses are computed, so the losses (for the recording) never delay the robot's target.
Between steps it sleeps until ``worker_prewarm_ms`` before the next request is due, warms the style it
last stepped and polls until the request comes (see :func:`next_request`).
"""

from __future__ import annotations

import time
import traceback
from pathlib import Path

from service.config import PolicyConfig
from service.teleop.style_messages import Ready, StepFailed, StepLosses, StepReply, StepRequest, Stop

TRACEBACK_FRAMES = 8  # enough to see where in the policy a step failed, short enough for an event


def serve(conn, weights_dir: str, styles: list[str], config: PolicyConfig) -> None:
    import torch  # noqa: PLC0415 - only the worker process loads torch

    torch.set_num_threads(1)
    try:
        from policies.npst3.online import OnlineStyleTransfer, load_style_policies  # noqa: PLC0415 - see above
    except ImportError as error:
        conn.send(Ready([], [f"style policies unavailable: {error}"]))
        return

    window_steps = max(2, round(config.window_s * config.rate_hz))
    runners, problems = {}, []
    for index, style in enumerate(styles):
        try:  # the runner too: building it traces the actor (a second or so), which must not delay a step
            policy = load_style_policies(Path(weights_dir), [style])[style]
            runners[style] = OnlineStyleTransfer(policy, window_steps=window_steps,
                                                 intent_seed=config.intent_seed + index, rest=config.rest,
                                                 rate_hz=config.rate_hz)
        except Exception as error:  # noqa: BLE001 - reported to the daemon, which carries on without it
            problems.append(f"style {style!r} not loaded: {error}")
    conn.send(Ready(list(runners), problems))
    period, lead = 1.0 / config.rate_hz, config.worker_prewarm_ms / 1e3
    expected_at, warm = None, None
    while True:
        try:
            request = next_request(conn, expected_at, lead, warm)
        except (EOFError, OSError):
            return
        expected_at = time.monotonic() + period
        if isinstance(request, Stop) or not isinstance(request, StepRequest):
            return  # Stop, or a peer that does not speak this protocol: nothing sensible to answer
        try:
            runner = runners[request.style]
            if request.fresh:
                runner.reset(request.operator, request.robot)
            warm = runner.warm
            target = runner.step(request.operator, request.robot)
            conn.send(StepReply(request.request_id, target, runner.window_content.copy(),
                                runner.window_generated.copy(), runner.rest.factor))
            conn.send(StepLosses(request.request_id, dict(runner.last_losses)))
        except Exception as error:  # noqa: BLE001 - a failing step must not kill the worker
            conn.send(StepFailed(request.request_id, repr(error), traceback.format_exc(limit=TRACEBACK_FRAMES)))


def next_request(conn, expected_at: float | None, lead_s: float, warm) -> object:
    """The next message on ``conn``. A request expected at ``expected_at`` (monotonic s) is awaited
    asleep until ``lead_s`` before it, then with ``warm()`` run once and the pipe polled without
    sleeping, so that the wake-up from a blocked read and a cold actor delay the step less; if none has
    come ``lead_s`` after the expected time (the stage stopped stepping), it blocks again."""
    if expected_at is None or lead_s <= 0.0 or warm is None:
        return conn.recv()
    if conn.poll(max(0.0, expected_at - lead_s - time.monotonic())):
        return conn.recv()
    try:
        warm()
    except Exception:  # noqa: BLE001 - only a speed-up; the step itself reports what fails
        pass
    give_up = expected_at + lead_s
    while time.monotonic() < give_up:
        if conn.poll(0.0):
            return conn.recv()
    return conn.recv()
