import dataclasses

import numpy as np
import pytest

from policies.npst3.actions import held_offset_mm
from policies.npst3.evaluation.motion_targets import (
    MotionTargets,
    limit_per_step,
    log_dimensionless_jerk,
    periodicity,
    pool,
    reachable_limits_mm,
    run_figures,
    tonality,
    wasserstein_1,
    window_ends,
)
from policies.npst3.evaluation.rollout import Rollout
from policies.npst3.networks import Actor
from policies.npst3.presets import CPU, SLIDING


def _rollout(executed: np.ndarray, operator: np.ndarray, starts: list[int]) -> Rollout:
    window_starts = np.zeros(len(executed), dtype=bool)
    window_starts[starts] = True
    return Rollout(operator, executed.copy(), executed, window_starts, np.zeros(len(executed), dtype=int),
                   np.zeros(len(executed) - 1), "ideal")


def test_wasserstein_of_shifted_and_equal_samples():
    a = np.random.default_rng(0).normal(size=400)
    assert wasserstein_1(a, a + 3.0) == pytest.approx(3.0)
    assert wasserstein_1(a, a[::-1]) == 0.0
    assert wasserstein_1([0.0, 1.0], [0.0]) == pytest.approx(0.5)
    with pytest.raises(ValueError, match="non-empty"):
        wasserstein_1([], [1.0])


def test_log_dimensionless_jerk_prefers_a_smooth_reach():
    s = np.linspace(0, 1, 50)
    reach = (10 * s ** 3 - 15 * s ** 4 + 6 * s ** 5)[:, None] * np.array([100.0, 0.0, 0.0])
    shaky = reach + np.random.default_rng(1).normal(0, 2.0, reach.shape)
    smooth, rough = log_dimensionless_jerk(np.stack([reach, shaky]))
    assert smooth > rough


def test_a_frozen_offset_pinned_at_the_limit_and_a_jump_at_a_window_start():
    operator = np.outer(np.arange(100.0), [4.0, 0.0, 0.0])
    pinned = operator + np.array([17.0, -5.0, 0.0])
    figures = run_figures(_rollout(pinned, operator, [1, 50]), np.full(100, 17.0))
    assert figures.frozen_share == 1.0 and figures.pinned_share == 1.0
    assert figures.boundary_ratio == pytest.approx(1.0)
    jumped = pinned.copy()
    jumped[50:] += np.array([0.0, 0.0, 20.0])
    figures = run_figures(_rollout(jumped, operator, [1, 50]), np.full(100, 30.0))
    assert figures.boundary_ratio > 4.0 and figures.pinned_share == 0.0
    assert list(window_ends(_rollout(jumped, operator, [1, 50]))) == [49]
    assert list(window_ends(_rollout(jumped, operator, [1]))) == [49, 98]  # no window starts: every 5 s
    sliding = run_figures(_rollout(jumped, operator, [1]), np.full(100, 30.0))  # the jump is at a 5 s mark
    assert sliding.boundary_kind == "marks" and sliding.boundary_ratio > 2.0
    smooth = run_figures(_rollout(pinned, operator, [1]), np.full(100, 30.0))
    assert smooth.boundary_ratio == pytest.approx(1.0)


def test_a_squashed_offset_resting_at_the_largest_it_can_hold_is_pinned():
    """A squash never reaches its limit L, so the pinned share is measured against the largest offset the
    policy's largest action holds (27.2 mm for L 30 and 18 mm actions; less with a leak); a clip keeps L."""
    squashed = Actor(SLIDING)
    held = held_offset_mm(30.0, 18.0)
    assert 26.0 < held < 28.0
    np.testing.assert_allclose(reachable_limits_mm(squashed), held)
    leaky = Actor(dataclasses.replace(SLIDING, offset_leak_time_s=0.5))
    assert reachable_limits_mm(leaky)[0] < held - 1.0
    clipped = Actor(CPU)
    np.testing.assert_allclose(reachable_limits_mm(clipped), CPU.offset_limit_mm)
    assert reachable_limits_mm(object()) is None
    operator = np.outer(np.arange(100.0), [4.0, 0.0, 0.0])
    resting = operator + np.array([held - 0.5, 3.0, 0.0])
    rollout = _rollout(resting, operator, [1])
    assert run_figures(rollout, limit_per_step(squashed, rollout)).pinned_share == 1.0
    assert run_figures(rollout, np.full(100, 30.0)).pinned_share == 0.0  # what the check read before


def test_continuity_at_the_marks_asks_whether_they_differ_from_any_instant():
    # Bursts of speed away from the 5 s marks: a style's own spread, not a restart.
    speed = np.where((np.arange(199) % 49) == 20, 12.0, 3.0)
    bursty = np.concatenate([[0.0], np.cumsum(speed)])[:, None] * np.array([1.0, 0.0, 0.0])
    operator = np.zeros_like(bursty)
    free = run_figures(_rollout(bursty, operator, [1]), np.full(200, 30.0))
    assert free.largest_ratio == pytest.approx(4.0) and free.boundary_ratio < 1.0
    # The same bursts moved onto the marks (the steps into samples 50, 99, ...): the marks now differ.
    on_marks = np.where((np.arange(199) % 49) == 0, 12.0, 3.0)
    jumpy = np.concatenate([[0.0], np.cumsum(on_marks)])[:, None] * np.array([1.0, 0.0, 0.0])
    marked = run_figures(_rollout(jumpy, operator, [1]), np.full(200, 30.0))
    assert marked.largest_ratio == pytest.approx(4.0) and marked.boundary_ratio > 2.5
    pooled = pool([free, marked], np.cumsum(np.full((4, 50, 3), 2.0), axis=1))
    assert pooled.continuity_kind == "marks"
    assert pooled.continuity_ratio == pytest.approx(np.concatenate([free.mark_steps, marked.mark_steps]).mean())
    assert not pool([marked], np.cumsum(np.full((4, 50, 3), 2.0), axis=1)).checks()["continuity"]
    assert pool([free], np.cumsum(np.full((4, 50, 3), 2.0), axis=1)).checks()["continuity"]


def test_pooled_figures_and_their_checks():
    rng = np.random.default_rng(2)
    operator = np.cumsum(rng.normal(0, 3.0, (150, 3)), axis=0)
    take = np.cumsum(rng.normal(0, 3.0, (20, 50, 3)), axis=1)
    same = pool([run_figures(_rollout(operator, operator, [1]), np.full(150, 17.0))], take)
    assert same.speed_ratio == pytest.approx(1.0) and same.content_mean_mm == 0.0
    checks = same.checks()
    assert not checks["speed"] and not checks["frozen"] and checks["content"] and checks["pinned"]
    assert same.continuity_kind == "marks" and same.largest_ratio >= same.continuity_ratio and not same.meets()
    assert set(same.to_dict()["checks"]) == set(checks)
    with pytest.raises(ValueError, match="positive"):
        MotionTargets(frozen_share=0.0)
    with pytest.raises(ValueError, match="no runs"):
        pool([], take)


def test_tonality_tells_a_steady_cycle_from_broadband_motion():
    t = np.arange(50) / 10.0
    cycle = 20.0 * np.sin(2 * np.pi * 1.4 * t)[:, None] * np.array([1.0, 0.5, 0.0])
    walk = np.cumsum(np.random.default_rng(3).normal(0, 3.0, (8, 50, 3)), axis=1)
    pure, = tonality(cycle[None])
    assert pure > 0.9 and np.median(tonality(walk)) < 0.5
    operator = np.zeros((200, 3))
    steady = 20.0 * np.sin(2 * np.pi * 1.4 * np.arange(200) / 10.0)[:, None] * np.array([1.0, 0.0, 0.0])
    pooled = pool([run_figures(_rollout(steady, operator, [1]), np.full(200, 30.0))], walk)
    assert pooled.tonality_median > 0.9 and pooled.tonality_take < 0.5


def test_the_offset_tonality_is_the_styles_part_and_the_operators_own_is_beside_it():
    # A looped operator path with broadband wobble on top: the executed motion is tonal because of the
    # operator, the offset (what the style adds) is not.
    t = np.arange(300) / 10.0
    operator = 80.0 * np.stack([np.sin(2 * np.pi * 0.4 * t), np.cos(2 * np.pi * 0.4 * t), 0 * t], axis=1)
    wobble = np.cumsum(np.random.default_rng(4).normal(0, 1.0, (300, 3)), axis=0)
    figures = run_figures(_rollout(operator + wobble, operator, [1]), np.full(300, 30.0))
    walk = np.cumsum(np.random.default_rng(5).normal(0, 3.0, (8, 50, 3)), axis=1)
    pooled = pool([figures], walk)
    assert pooled.tonality_median > 0.8 and pooled.tonality_operator > 0.9
    assert pooled.tonality_offset < 0.5


def test_periodicity_finds_a_cycle_that_is_not_a_sine_and_tonality_does_not():
    t = np.arange(50) / 10.0
    # a cycle of 1.25 s made of two harmonics: its power splits between them
    harmonics = (20.0 * np.sin(2 * np.pi * 0.8 * t) + 6.5 * np.sin(2 * np.pi * 2.4 * t))[None, :, None] * np.ones(3)
    walk = np.cumsum(np.random.default_rng(3).normal(0, 3.0, (8, 50, 3)), axis=1)
    assert tonality(harmonics)[0] < 0.7 and periodicity(harmonics)[0] > 0.9
    assert np.median(periodicity(walk)) < 0.5
    drift = np.linspace(0, 100, 50)[None, :, None] * np.ones(3) + t[None, :, None] ** 2  # never turns back
    assert periodicity(drift)[0] == 0.0
    operator = np.zeros((300, 3))
    steady = 20.0 * np.sin(2 * np.pi * 0.8 * np.arange(300) / 10.0)[:, None] * np.array([1.0, 0.0, 0.0])
    pooled = pool([run_figures(_rollout(steady, operator, [1]), np.full(300, 30.0))], walk)
    assert pooled.periodicity_offset > 0.9 and pooled.periodicity_take < 0.5 and pooled.periodicity_operator == 0.0
