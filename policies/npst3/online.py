"""The online NPST3 runtime the daemon's policy worker calls at 10 Hz (pure: no threads, no I/O).

Content C = operator targets, Generated G = the robot's end effector, both relative to the start of
the current 5 s window (50 samples) and zero-padded while the window fills. The operator's target
is one step ahead of the robot: each ``step`` adds the robot's measured position to G and the
operator's new target to C, and returns G's next point as the robot target, from the policy's action
as :func:`~policies.npst3.environment.next_generated_point` defines it for the policy's action mode.

When a window is full the next one starts from the current points (the operator's last target and
the robot's position), so consecutive windows join without a jump, and each window is anchored to
the operator so the robot cannot drift away from it over any number of windows:

- ``content_offset`` and ``content_velocity`` policies: G is measured from the operator's window start,
  so the robot target is always the operator's target plus a bounded stylistic offset.
- ``velocity`` policies (thesis): G is measured from the robot's window start, as in training; the
  offset between robot and operator at the window start (what is left of the endpoint error, L_ep)
  is removed linearly over the new window. The policy sees G without that correction.

Policies trained with ``window_mode='sliding'`` have no windows to start: at every step the policy
sees the newest 50 operator targets and the points it commanded, measured from the oldest operator
target among them, exactly as in training, and its offset from the operator carries on from step to
step. G is the commanded points here, not the measured robot: the policy's offset is its own state,
so the smoother's lag does not feed back into it (the daemon's smoother and safety layer bring the
robot to the commanded points).

With a rest fade enabled (``rest``; the daemon's ``policy.rest``) every policy's target is then faded towards
the operator's while the operator holds still (rest_fade.py).
"""

from __future__ import annotations

import warnings
import weakref
from pathlib import Path

import numpy as np
import torch

from policies.npst3.actions import next_generated_point, squash
from policies.npst3.autoencoder import Autoencoder
from policies.npst3.intent import online_intent
from policies.npst3.losses import LOSS_NAMES, LossForm, kinematic_target, step_losses
from policies.npst3.networks import Actor
from policies.npst3.policy_file import PolicyFileError, load_policy
from policies.npst3.rest_fade import RestFade, RestFadeConfig
from policies.npst3.trajectories import pad

__all__ = ["OnlineStyleTransfer", "load_style_policies", "blend", "inference_copy", "PolicyFileError"]


def load_style_policies(weights_dir: str | Path, styles: list[str], device: str = "cpu") -> dict[str, Actor]:
    """Every ``<weights_dir>/<style>.pt`` as an actor in eval mode; a missing or malformed file raises
    :class:`PolicyFileError` naming it."""
    weights_dir = Path(weights_dir)
    return {style: load_policy(weights_dir / f"{style}.pt", device) for style in styles}


# per actor: (window steps, its tensors' versions) and the copy traced then; a runner per shape (the
# evaluation) would otherwise trace the same actor again each time, about a second each
_TRACED: weakref.WeakKeyDictionary[Actor, tuple[tuple, torch.jit.ScriptModule]] = weakref.WeakKeyDictionary()


def inference_copy(policy: Actor, window_steps: int) -> torch.jit.ScriptModule:
    """``policy`` traced and frozen for one window at a time: the same function (float32 rounding aside)
    at about a third of the eager module's cost, which is mostly Python's per-layer overhead. The copy
    holds the weights ``policy`` has now; it is traced again only once they have changed in place.

    TorchScript is deprecated in favour of ``torch.compile`` and ``torch.export``; here the first needs
    a C++ compiler when the daemon starts and the second ran slower than the eager module, so the
    warning is silenced and the pinned torch's tracer is used."""
    state = (window_steps, tuple(t._version for t in (*policy.parameters(), *policy.buffers())))
    cached = _TRACED.get(policy)
    if cached is not None and cached[0] == state:
        return cached[1]
    device = next(policy.parameters()).device
    window = torch.zeros((1, window_steps, 3), device=device)
    inputs = (window, window, torch.zeros((1, policy.intent_channels), device=device)) if policy.intent_channels \
        else (window, window)
    with torch.no_grad(), warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        traced = torch.jit.freeze(torch.jit.trace(policy.eval(), inputs))
    _TRACED[policy] = (state, traced)
    return traced


def blend(operator_target_m: np.ndarray, styled_target_m: np.ndarray, strength: float) -> np.ndarray:
    """0: the operator's target, 1: the policy's output, linear in between."""
    s = float(np.clip(strength, 0.0, 1.0))
    return (1.0 - s) * np.asarray(operator_target_m, dtype=np.float64) + s * np.asarray(styled_target_m, dtype=np.float64)


def _reference_style_window(policy: Actor) -> np.ndarray | None:
    """A style window for the logged losses when none is given: the procedural one of a known style."""
    from policies.npst3.motion_generator import STYLES  # noqa: PLC0415 - only needed for this default
    from policies.npst3.style_data import procedural_style_data  # noqa: PLC0415

    style, preset = policy.info.get("style"), policy.info.get("preset")
    if style not in STYLES or preset is None:
        return None
    return procedural_style_data(style, preset).windows[0]


class OnlineStyleTransfer:
    """Styles an operator's motion online with one NPST3 actor.

    ``style_window_mm`` (50, 3) and ``loss_network`` only feed ``last_losses`` (for logging); by
    default they come from the policy file (its loss network) and the procedural style generator.
    ``last_losses`` is computed when first read after a step, not by ``step``: the losses cost more than
    the actor, and a caller that needs the target first (the daemon's worker) reads them after answering.
    """

    def __init__(self, policy: Actor, window_steps: int = 50, robot_threshold_mm: float = 300.0,
                 loss_network: Autoencoder | None = None, style_window_mm: np.ndarray | None = None,
                 anchor_steps: int | None = None, intent_seed: int = 0, rest: RestFadeConfig | None = None,
                 rate_hz: float = 10.0) -> None:
        if window_steps < 2:
            raise ValueError(f"window_steps must be at least 2, got {window_steps}")
        self.policy = policy.eval()
        self._actor = inference_copy(policy, window_steps)
        self.window_steps = window_steps
        self.robot_threshold_mm = float(robot_threshold_mm)
        self.anchor_steps = anchor_steps or window_steps - 1
        self.alignment = getattr(policy, "alignment", "left")
        self.action_mode = getattr(policy, "action_mode", "velocity")
        self.offset_limits_mm = getattr(policy, "offset_limits_mm", (float("inf"),) * window_steps)
        self.offset_leak = getattr(policy, "offset_leak", 1.0)
        info = getattr(policy, "info", {}) or {}
        self.loss_network = loss_network if loss_network is not None else info.get("loss_network")
        self.style_window_mm = style_window_mm if style_window_mm is not None else _reference_style_window(policy)
        self._kinematic_reference = None if self.style_window_mm is None else kinematic_target(
            torch.as_tensor(self.style_window_mm, dtype=torch.float32)[None], getattr(policy, "kinematic_span", 1))
        self._device = next(policy.parameters()).device
        self._last_losses: dict[str, float] | None = dict.fromkeys(LOSS_NAMES, float("nan"))
        self.last_action_mm = np.zeros(3)
        self.windows_started = 0
        self._content = np.zeros((1, 3))
        self._generated = np.zeros((1, 3))
        self._content_start = np.zeros(3)
        self._generated_start = np.zeros(3)
        self._offset = np.zeros(3)
        self._steps_in_window = 0
        self._previous_operator = np.zeros(3)
        self._start_pending = True
        preset = info.get("preset")
        self._loss_form = LossForm.of(preset) if preset is not None else None  # logged as the policy was trained
        self.sliding = getattr(preset, "window_mode", "restart") == "sliding"
        self._operator_history: list[np.ndarray] = []
        self._commanded_history: list[np.ndarray] = []
        channels = getattr(policy, "intent_channels", 0)
        if channels and not self.sliding:
            raise ValueError("an actor with an intent input runs on sliding windows only")
        self._intent = online_intent(policy, intent_seed)
        self.rest = RestFade(rest or RestFadeConfig(), rate_hz)  # the style fades while the operator holds still

    # -- logging views
    @property
    def window_content(self) -> np.ndarray:
        """The operator's samples of the current window, (n + 1, 3) mm relative to its start."""
        return self._content.copy()

    @property
    def window_generated(self) -> np.ndarray:
        """The robot's samples of the current window plus the point just commanded, (n + 1, 3) mm."""
        return self._generated.copy()

    @property
    def last_losses(self) -> dict[str, float]:
        """The losses of the window after the last step (NaN before the first step, and without a loss
        network the network's terms)."""
        if self._last_losses is None:
            self._last_losses = self._losses()
        return self._last_losses

    # -- runtime
    def reset(self, operator_pos_m: np.ndarray, robot_pos_m: np.ndarray) -> None:
        """Forget the past; the next ``step`` opens a new window."""
        self._previous_operator = np.asarray(operator_pos_m, dtype=np.float64) * 1000.0
        self._generated_start = np.asarray(robot_pos_m, dtype=np.float64) * 1000.0
        self._content = np.zeros((1, 3))
        self._generated = np.zeros((1, 3))
        self._start_pending = True
        self.windows_started = 0
        limit = self.offset_limits_mm[-1]
        operator_mm = self._previous_operator
        self._operator_history = [operator_mm.copy()]
        self._commanded_history = [operator_mm + squash(self._generated_start - operator_mm, limit)]
        self._last_losses = dict.fromkeys(LOSS_NAMES, float("nan"))
        self.last_action_mm = np.zeros(3)
        if self._intent is not None:
            self._intent.reset()
        self.rest.reset(operator_mm)

    def _start_window(self, robot_mm: np.ndarray) -> None:
        self._content_start = self._previous_operator.copy()
        if self.action_mode != "velocity":
            self._generated_start = self._content_start.copy()
        else:
            self._generated_start = robot_mm.copy()
        self._offset = self._generated_start - self._content_start
        self._content = np.zeros((1, 3))
        self._generated = (robot_mm - self._generated_start)[None]
        self._steps_in_window = 0
        self._start_pending = False
        self.windows_started += 1

    def _removed(self, steps: int) -> np.ndarray:
        """The part of the window-start offset removed after ``steps`` steps of this window."""
        return self._offset * min(steps, self.anchor_steps) / self.anchor_steps

    def step(self, operator_pos_m: np.ndarray, robot_pos_m: np.ndarray) -> np.ndarray:
        """The styled target position (m, base frame) for the next 0.1 s."""
        operator_mm = np.asarray(operator_pos_m, dtype=np.float64) * 1000.0
        robot_mm = np.asarray(robot_pos_m, dtype=np.float64) * 1000.0
        self.rest.step(operator_mm)
        styled_mm = self._sliding_step(operator_mm) if self.sliding else self._window_step(operator_mm, robot_mm)
        return self.rest.apply(operator_mm, styled_mm) / 1000.0

    def _window_step(self, operator_mm: np.ndarray, robot_mm: np.ndarray) -> np.ndarray:
        """The next target (mm) of a policy on 5 s windows; the robot it measured closes the loop (a faded
        target included)."""
        window_full = len(self._generated) >= self.window_steps
        content_left_rt = np.max(np.abs(self._content[-1])) > self.robot_threshold_mm
        if self._start_pending or window_full or content_left_rt:
            self._start_window(robot_mm)
        else:  # the measured robot replaces the point commanded at the previous step
            measured = robot_mm - self._generated_start + self._removed(self._steps_in_window)
            self._generated[-1] = measured
        self._content = np.vstack([self._content, operator_mm - self._content_start])
        self._previous_operator = operator_mm

        content = pad(self._content, self.window_steps, self.alignment)
        generated = pad(self._generated, self.window_steps, self.alignment)
        with torch.no_grad():
            as_tensor = lambda x: torch.as_tensor(x, dtype=torch.float32, device=self._device)[None]  # noqa: E731
            action = self._actor(as_tensor(content), as_tensor(generated))[0].cpu().numpy().astype(np.float64)
        self.last_action_mm = action
        next_point = next_generated_point(self.action_mode, self._generated[-1], self._content[-1], action,
                                          self._content[-2], self._offset_limit_at(len(self._generated)),
                                          self.offset_leak)
        self._generated = np.vstack([self._generated, next_point])
        self._steps_in_window += 1
        self._last_losses = None
        return self._generated_start + next_point - self._removed(self._steps_in_window)

    def _sliding_step(self, operator_mm: np.ndarray) -> np.ndarray:
        """The next commanded point (mm) of a sliding-window policy; see the module docstring."""
        steps = self.window_steps
        if self._start_pending:
            self._start_pending = False
            self.windows_started = 1
        self._operator_history.append(operator_mm)
        # the newest window_steps operator targets and window_steps - 1 commanded points, as in training
        del self._operator_history[:-steps]
        del self._commanded_history[:-(steps - 1)]
        origin = self._operator_history[0]
        content = np.asarray(self._operator_history) - origin
        generated = np.asarray(self._commanded_history) - origin
        with torch.no_grad():
            as_tensor = lambda x: torch.as_tensor(pad(x, steps, self.alignment), dtype=torch.float32,  # noqa: E731
                                                  device=self._device)[None]
            intent = None if self._intent is None else torch.as_tensor(
                self._intent.step(), dtype=torch.float32, device=self._device)[None]
            windows = (as_tensor(content), as_tensor(generated))
            action = (self._actor(*windows) if intent is None else self._actor(*windows, intent))[0].cpu().numpy() \
                .astype(np.float64)
        self.last_action_mm = action
        next_point = next_generated_point(self.action_mode, generated[-1], content[-1], action, content[-2],
                                          self.offset_limits_mm[-1], self.offset_leak)
        self._commanded_history.append(next_point + origin)
        self._previous_operator = operator_mm
        self._content = content
        self._generated = np.vstack([generated, next_point])
        self._last_losses = None
        return next_point + origin

    def warm(self) -> None:
        """One actor pass on zeros, state untouched. Run just before a step that follows an idle spell, it
        brings the actor's code and weights back into the caches: after 100 ms asleep a step takes four to
        five times one run back to back, and about three times after this (docs/experiments.md)."""
        zeros = torch.zeros(1, self.window_steps, 3, device=self._device)
        with torch.no_grad():
            if self._intent is None:
                self._actor(zeros, zeros)
            else:
                self._actor(zeros, zeros, torch.zeros(1, self.policy.intent_channels, device=self._device))

    def _offset_limit_at(self, index: int) -> float:
        return self.offset_limits_mm[min(index, len(self.offset_limits_mm) - 1)]

    def _losses(self) -> dict[str, float]:
        n = len(self._generated)
        final = n == self.window_steps
        c, g = self._content[:n], self._generated
        p = float(np.mean(((g[-1] - c[-1]) / self.robot_threshold_mm) ** 2))
        losses = dict.fromkeys(LOSS_NAMES, float("nan")) | {"p": p, "ep": p if final else 0.0}
        if self.loss_network is not None and self.style_window_mm is not None:
            as_batch = lambda x: torch.as_tensor(pad(x, self.window_steps), dtype=torch.float32)[None]  # noqa: E731
            computed = step_losses(self.loss_network, as_batch(c), as_batch(self.style_window_mm[:n]),
                                   as_batch(g), n, final, self._kinematic_reference, self._loss_form)
            losses = computed.as_floats()
        return losses
