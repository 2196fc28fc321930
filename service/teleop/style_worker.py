"""Entry point of the style-policy process: loads every style once, then answers step requests."""

from __future__ import annotations

import traceback
from pathlib import Path

from service.config import PolicyConfig


def serve(conn, weights_dir: str, styles: list[str], config: PolicyConfig) -> None:
    import torch  # noqa: PLC0415 - only the worker process loads torch

    torch.set_num_threads(1)
    try:
        from policies.npst3.online import OnlineStyleTransfer, load_style_policies  # noqa: PLC0415 - see above
    except ImportError as error:
        conn.send(("ready", [], [f"style policies unavailable: {error}"]))
        return

    loaded, problems = {}, []
    for style in styles:
        try:
            loaded.update(load_style_policies(Path(weights_dir), [style]))
        except Exception as error:  # noqa: BLE001 - reported to the daemon, which carries on without it
            problems.append(f"style {style!r} not loaded: {error}")
    conn.send(("ready", list(loaded), problems))
    window_steps = max(2, round(config.window_s * config.rate_hz))
    runners = {name: OnlineStyleTransfer(actor, window_steps=window_steps) for name, actor in loaded.items()}
    while True:
        try:
            request = conn.recv()
        except (EOFError, OSError):
            return
        if request[0] == "stop":
            return
        _, request_id, style, operator, robot, fresh = request
        try:
            runner = runners[style]
            if fresh:
                runner.reset(operator, robot)
            target = runner.step(operator, robot)
            conn.send(("ok", request_id, {"target": target, "losses": dict(runner.last_losses),
                                          "content": runner.window_content.copy(),
                                          "generated": runner.window_generated.copy()}))
        except Exception:  # noqa: BLE001 - a failing step must not kill the worker
            conn.send(("error", request_id, traceback.format_exc(limit=3)))
