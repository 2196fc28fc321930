"""The messages between the policy stage and its style worker process, over a multiprocessing pipe.

The stage sends :class:`StepRequest` (and :class:`Stop` at shutdown); the worker sends :class:`Ready`
once, after loading, then per request one :class:`StepReply` (the target, sent as soon as it is
known) followed by one :class:`StepLosses` (the logged losses, which cost more than the target), or
one :class:`StepFailed`. Each carries the request's id: a reply whose id is not the one awaited
answers a request that already timed out and is dropped, never taken for the answer to the next one. This module imports no torch, so both sides can
load it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Ready:
    """The worker loaded what it could: the styles it serves, and why the others are not served."""

    loaded: list[str]
    problems: list[str]


@dataclass(frozen=True)
class StepRequest:
    request_id: int
    style: str
    operator: np.ndarray  # the operator's target, m
    robot: np.ndarray  # the end effector, m
    fresh: bool  # start a new window (a new style, or the stage lost its history)


@dataclass(frozen=True)
class StepReply:
    request_id: int
    target: np.ndarray  # the styled target, m
    content: np.ndarray  # the window the policy saw (mm), for the recording
    generated: np.ndarray  # the window it generated (mm)
    rest_factor: float = 1.0  # how much of the style is left while the operator holds still (rest_fade.py)


@dataclass(frozen=True)
class StepLosses:
    """The policy's losses for the window of the step answered by the :class:`StepReply` of the same id."""

    request_id: int
    losses: dict[str, float]


@dataclass(frozen=True)
class StepFailed:
    """The step (or its losses, after its reply) raised in the worker; the worker goes on serving.
    ``traceback`` is reported in the stage's error event."""

    request_id: int
    error: str  # repr of the exception
    traceback: str


@dataclass(frozen=True)
class Stop:
    """Exit the worker."""


WorkerReply = StepReply | StepLosses | StepFailed
