"""The policy stage: what sits between the operator's target and Ruckig.

At style ``none`` or strength 0 the operator's target passes straight through at command rate.
Otherwise a style policy, running at its own rate in a separate process (so inference can never
hold the control thread), proposes a styled target; the stage blends it with the operator's by
``strength``. The control thread only ever reads the latest proposal: ``target`` costs microseconds.
"""

from __future__ import annotations

import multiprocessing
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from pathlib import Path

import numpy as np

from service.config import PolicyConfig
from service.events import EventQueue
from service.teleop.state import Snapshot, Status
from service.teleop.style_messages import Ready, StepFailed, StepLosses, StepReply, StepRequest, Stop, WorkerReply

NO_STYLE = "none"
STYLE_EVENT = "style"  # a switch of style or strength: data style, strength, previous_style, previous_strength


def resolve_weights_dir(configured: str) -> Path:
    """A relative ``weights_dir`` is looked up from the working directory, then from the installed project."""
    path = Path(configured)
    if path.is_absolute() or path.exists():
        return path
    project = Path(__file__).resolve().parents[1]
    return project / path


class StyleError(ValueError):
    """A style request that cannot be honoured; nothing was changed."""


@dataclass(frozen=True)
class StyleState:
    style: str
    strength: float
    available: list[str]

    def to_message(self) -> dict:
        return {"style": self.style, "strength": self.strength, "available": self.available}


@dataclass(frozen=True)
class PolicyStep:
    """One step of the style policy, kept for the recording."""

    sim_time: float
    style: str
    target: np.ndarray
    losses: dict[str, float]
    content_window: np.ndarray
    generated_window: np.ndarray
    compute_ms: float
    rest_factor: float = 1.0  # how much of the style was left (the operator holding still fades it)


class PolicyStage:
    """Pass-through by default; style policies when a worker process has loaded them."""

    def __init__(self, config: PolicyConfig, events: EventQueue) -> None:
        self._config = config
        self._events = events
        self._available: list[str] = [NO_STYLE]
        self._style = NO_STYLE
        self._strength = config.strength
        self._lock = threading.Lock()
        self._styled: tuple[np.ndarray, np.ndarray] | None = None
        self._blend_key: tuple | None = None
        self._blend: tuple[np.ndarray, np.ndarray] | None = None
        self.latest_step: PolicyStep | None = None
        self.steps = 0
        self.fallbacks = 0
        self._worker: PolicyWorker | None = None

    # --- control thread -------------------------------------------------------------------
    def target(self, operator_position: np.ndarray, operator_velocity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        styled = self._styled
        strength = self._strength
        if styled is None or strength <= 0.0:
            return operator_position, operator_velocity
        key = (id(operator_position), id(styled), strength)
        blend = self._blend
        if blend is None or key != self._blend_key:  # blend once per new input, so the caller can tell nothing changed
            position, velocity = styled
            blend = (operator_position + strength * (position - operator_position),
                     operator_velocity + strength * (velocity - operator_velocity))
            self._blend = blend
            self._blend_key = key
        return blend

    # --- style requests (any thread) ------------------------------------------------------
    @property
    def state(self) -> StyleState:
        return StyleState(self._style, self._strength, list(self._available))

    def request(self, style: str | None = None, strength: float | None = None) -> StyleState:
        """Validate and apply a style/strength change; it takes effect at the next policy step."""
        if style is not None and (not isinstance(style, str) or style not in self._available):
            raise StyleError(f"unknown style {style!r}; available: {', '.join(self._available)}")
        if strength is not None:
            if isinstance(strength, bool) or not isinstance(strength, (int, float)) or not 0.0 <= strength <= 1.0:
                raise StyleError(f"strength must be a number in [0, 1], got {strength!r}")
        with self._lock:
            before = (self._style, self._strength)
            if style is not None:
                self._style = style
            if strength is not None:
                self._strength = float(strength)
            if self._style == NO_STYLE:
                self._styled = None
            after = (self._style, self._strength)
        if after != before:
            self._events.put(STYLE_EVENT, f"style {after[0]} at strength {after[1]:.2f}",
                             style=after[0], strength=after[1], previous_style=before[0], previous_strength=before[1])
        return self.state

    # --- lifecycle ------------------------------------------------------------------------
    def start(self, snapshot_source: Callable[[], Snapshot | None]) -> None:
        """Load the configured style policies in a worker process and start stepping them."""
        wanted = []
        weights_dir = resolve_weights_dir(self._config.weights_dir)
        for style in self._config.styles:
            weights = weights_dir / f"{style}.pt"
            if style == NO_STYLE:
                continue
            if weights.exists():
                wanted.append(style)
            else:
                self._events.put("error", f"style {style!r} not loaded: no weights file {weights}")
        if not wanted:
            return
        worker = PolicyWorker(self._config, weights_dir)
        loaded, problems = worker.start(wanted, self._config.worker_start_timeout_s)
        for problem in problems:
            self._events.put("error", problem)
        if not loaded:
            worker.stop()
            return
        self._worker = worker
        self._available = [NO_STYLE, *loaded]
        if self._config.style != NO_STYLE:
            try:
                self.request(self._config.style)
            except StyleError as error:
                self._events.put("error", f"configured style unavailable: {error}")
        self._thread = threading.Thread(target=self._supervised_run, args=(snapshot_source,), name="policy",
                                        daemon=True)
        self._stop = threading.Event()
        self._thread.start()

    def stop(self) -> None:
        if self._worker is None:
            return
        self._stop.set()
        self._thread.join(timeout=self._config.worker_stop_timeout_s)
        self._worker.stop()
        self._worker = None

    def _supervised_run(self, snapshot_source: Callable[[], Snapshot | None]) -> None:
        """The policy thread; if it fails, styles are switched off (the operator's targets pass) and said so."""
        try:
            self._run(snapshot_source)
        except Exception as error:  # noqa: BLE001 - recoverable: teleoperation goes on without styles
            with self._lock:
                self._styled, self._available, self._style = None, [NO_STYLE], NO_STYLE
            self._events.put("error", f"style policy thread failed, only style 'none' is available now: {error!r}")

    def _run(self, snapshot_source: Callable[[], Snapshot | None]) -> None:
        worker = self._worker
        if worker is None:
            return
        period = 1.0 / self._config.rate_hz
        deadline = time.monotonic()
        window_style: str | None = None
        previous: np.ndarray | None = None
        while not self._stop.is_set():
            deadline += period
            self._stop.wait(max(0.0, deadline - time.monotonic()))
            deadline = max(deadline, time.monotonic() - period)
            snapshot = snapshot_source()
            style = self._style
            if snapshot is None or snapshot.status != Status.TRACKING or style == NO_STYLE or self._strength <= 0.0:
                window_style, previous, self._styled = None, None, None
                continue
            started = time.perf_counter()
            fresh = style != window_style
            reply = worker.step(style, snapshot.operator_target, snapshot.ee_position, fresh,
                                self._config.step_timeout_s)
            if not isinstance(reply, StepReply):
                window_style, previous, self._styled = None, None, None
                if isinstance(reply, StepFailed):
                    self._events.put("error", f"style {style} policy step failed: {reply.error}; passing operator "
                                     "targets through", style=style, detail=reply.traceback)
                    continue
                if not worker.alive:
                    self._events.put("error", "style policy worker died; only style 'none' is available now")
                    with self._lock:
                        self._available, self._style = [NO_STYLE], NO_STYLE
                    return
                self._events.put("error", "style policy did not answer; passing operator targets through")
                continue
            target = np.asarray(reply.target, dtype=float)
            problem = check_policy_target(target, snapshot.operator_target, self._config.max_offset_m)
            if problem is not None:
                # Start a fresh window next step: the policy's own history led it here.
                window_style, previous, self._styled = None, None, None
                self.fallbacks += 1
                self._events.put("policy_fallback", f"style {style}: {problem}; using the operator's target",
                                 style=style, problem=problem)
                continue
            velocity = np.zeros(3) if previous is None else (target - previous) / period
            previous, window_style = target, style
            if self._style == style:
                self._styled = (target, velocity)
            self.steps += 1
            compute_ms = (time.perf_counter() - started) * 1e3
            self.latest_step = PolicyStep(snapshot.sim_time, style, target, self._losses_of(worker, reply, style),
                                          reply.content, reply.generated, compute_ms, reply.rest_factor)

    def _losses_of(self, worker: PolicyWorker, reply: StepReply, style: str) -> dict[str, float]:
        """The losses the worker sends after ``reply`` (the target is already in use); {} when they fail."""
        answer = worker.await_reply(reply.request_id, StepLosses, self._config.step_timeout_s)
        if isinstance(answer, StepLosses):
            return answer.losses
        if isinstance(answer, StepFailed):
            self._events.put("error", f"style {style} policy losses failed: {answer.error}; not recorded this step",
                             style=style, detail=answer.traceback)
        return {}


def check_policy_target(target: np.ndarray, operator: list[float], max_offset: float) -> str | None:
    """Why a policy's target may not be used (not finite, too far from the operator's), or None."""
    if target.shape != (3,) or not np.all(np.isfinite(target)):
        return f"target {np.asarray(target).tolist()} is not 3 finite numbers"
    offset = float(np.linalg.norm(target - np.asarray(operator, dtype=float)))
    if offset > max_offset:
        return f"target is {offset * 1000:.0f} mm from the operator's (max {max_offset * 1000:.0f} mm)"
    return None


class PolicyWorker:
    """A child process that owns torch and the style networks; talks over a pipe in the messages of
    :mod:`service.teleop.style_messages`. Each request carries an id that the reply echoes, so an answer
    that comes after its timeout is recognised and dropped instead of being taken for the answer to the
    next request."""

    def __init__(self, config: PolicyConfig, weights_dir: Path) -> None:
        self._config = config
        self._weights_dir = weights_dir
        self._context = multiprocessing.get_context("spawn")
        self._conn: Connection | None = None
        self._process: BaseProcess | None = None
        self._request_id = 0
        self.late_replies = 0

    def start(self, styles: list[str], timeout: float) -> tuple[list[str], list[str]]:
        """Start the process and wait up to ``timeout`` s for it to load ``styles``: (loaded, problems)."""
        from service.teleop.style_worker import serve  # noqa: PLC0415 - the worker's module imports torch

        parent, child = self._context.Pipe()
        self._process = self._context.Process(
            target=serve, args=(child, str(self._weights_dir), styles, self._config), name="npst-policy", daemon=True)
        self._process.start()
        child.close()
        self._conn = parent
        if not parent.poll(timeout):
            return [], [f"style policy worker did not start within {timeout:.0f} s"]
        try:
            ready = parent.recv()
        except EOFError:
            return [], ["style policy worker exited while loading"]
        if not isinstance(ready, Ready):
            return [], [f"style policy worker sent {type(ready).__name__} instead of Ready"]
        return list(ready.loaded), list(ready.problems)

    def step(self, style: str, operator: list[float], robot: list[float], fresh: bool,
             timeout: float = 1.0) -> WorkerReply | None:
        """The worker's answer to one step, or None when none came within ``timeout`` or the pipe broke."""
        conn = self._conn
        if conn is None:
            return None
        self._request_id += 1
        request = StepRequest(self._request_id, style, np.asarray(operator, dtype=float),
                              np.asarray(robot, dtype=float), fresh)
        try:
            conn.send(request)
        except OSError:
            return None
        return self.await_reply(request.request_id, StepReply, timeout)

    def await_reply(self, request_id: int, kind: type[StepReply] | type[StepLosses],
                    timeout: float) -> WorkerReply | None:
        """The worker's ``kind`` message (or its StepFailed) for ``request_id``, or None when none came
        within ``timeout`` or the pipe broke. Anything else that arrives answered an earlier request
        that timed out and is dropped."""
        conn = self._conn
        if conn is None:
            return None
        deadline = time.monotonic() + timeout
        try:
            while conn.poll(max(0.0, deadline - time.monotonic())):
                reply = conn.recv()
                if isinstance(reply, (kind, StepFailed)) and reply.request_id == request_id:
                    return reply
                self.late_replies += 1
        except (EOFError, OSError):
            return None
        return None

    @property
    def pid(self) -> int | None:
        return None if self._process is None else self._process.pid

    @property
    def alive(self) -> bool:
        return self._process is not None and self._process.is_alive()

    def stop(self) -> None:
        if self._conn is not None:
            try:
                self._conn.send(Stop())
            except OSError:
                pass
            self._conn.close()
        if self._process is not None:
            self._process.join(timeout=self._config.worker_stop_timeout_s)
            if self._process.is_alive():
                self._process.terminate()
