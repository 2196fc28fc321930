"""A small L-BFGS-B in torch: limited-memory BFGS with box constraints by projection.

scipy is not installed in this project, so this is our own, on flat torch vectors. Each iteration
takes the two-loop L-BFGS direction (initial Hessian s'y / y'y, ``memory`` pairs), zeroes the components
that would leave the box at an active bound, and backtracks (Armijo, c1 = 1e-4, halving) along the
path projected onto the box. The first step, and any step while no curvature pair is stored, has
length ``first_step`` (scipy's L-BFGS-B starts with 1 / ||d||, i.e. a unit step, too). Variables at a
bound whose gradient pushes them out are held (the active set); the direction is computed on the free
ones, and the memory is dropped when it stops being a descent direction. A pair with
s'y <= 1e-10 s's (no curvature along the step) is not stored. It runs in float64. This is the
projected form of L-BFGS-B, not the generalised-Cauchy-point method of Byrd et al.; without bounds
(the thesis gives none) the two are the same L-BFGS.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import torch

Objective = Callable[[torch.Tensor], tuple[float, torch.Tensor]]


@dataclass
class LbfgsbResult:
    x: torch.Tensor
    f: float
    iterations: int
    evaluations: int


def _project(x: torch.Tensor, lower: torch.Tensor | None, upper: torch.Tensor | None) -> torch.Tensor:
    if lower is not None:
        x = torch.maximum(x, lower)
    if upper is not None:
        x = torch.minimum(x, upper)
    return x


def _direction(g: torch.Tensor, pairs: list[tuple[torch.Tensor, torch.Tensor, float]]) -> torch.Tensor:
    if not pairs:
        return -g
    q = g.clone()
    alphas = []
    for s, y, rho in reversed(pairs):
        alpha = rho * torch.dot(s, q)
        q -= alpha * y
        alphas.append(alpha)
    if pairs:
        s, y, _ = pairs[-1]
        q *= torch.dot(s, y) / torch.dot(y, y)
    for (s, y, rho), alpha in zip(pairs, reversed(alphas)):
        beta = rho * torch.dot(y, q)
        q += (alpha - beta) * s
    return -q


def lbfgsb(objective: Objective, x0: torch.Tensor, iterations: int, memory: int = 10, first_step: float = 1.0,
           lower: torch.Tensor | None = None, upper: torch.Tensor | None = None, max_backtracks: int = 30,
           tolerance: float = 1e-12) -> LbfgsbResult:
    """Minimise ``objective`` (x -> (f, gradient)) from ``x0`` with at most ``iterations`` iterations."""
    dtype = x0.dtype
    x = x0.detach().clone().double()  # in float64: along the unsquared norm's ray, y = g' - g is pure roundoff
    lower = lower.double() if lower is not None else None
    upper = upper.double() if upper is not None else None
    x = _project(x, lower, upper)
    f, g = objective(x)
    evaluations, done = 1, 0
    pairs: list[tuple[torch.Tensor, torch.Tensor, float]] = []
    for _ in range(iterations):
        if lower is None and upper is None:
            g_free, d = g, _direction(g, pairs)
        else:
            free = torch.ones_like(g, dtype=torch.bool)
            if lower is not None:
                free &= ~((x <= lower) & (g > 0))
            if upper is not None:
                free &= ~((x >= upper) & (g < 0))
            g_free = torch.where(free, g, torch.zeros_like(g))
            d = torch.where(free, _direction(g_free, pairs), torch.zeros_like(g))
        if float(torch.dot(g, d)) >= 0:  # not a descent direction on the free variables: forget the pairs
            pairs, d = [], -g_free
        d_norm = float(torch.linalg.vector_norm(d))
        if d_norm <= tolerance:
            break
        t = first_step / d_norm if not pairs else 1.0
        for _ in range(max_backtracks):
            x_new = _project(x + t * d, lower, upper)
            f_new, g_new = objective(x_new)
            evaluations += 1
            if f_new <= f + 1e-4 * float(torch.dot(g, x_new - x)):
                break
            t *= 0.5
        else:
            break  # no decrease found: keep x
        s, y = x_new - x, g_new - g
        sy = float(torch.dot(s, y))
        if sy > 1e-10 * float(torch.dot(s, s)):
            pairs = [*pairs, (s, y, 1.0 / sy)][-memory:]
        x, f, g = x_new, f_new, g_new
        done += 1
    return LbfgsbResult(x.to(dtype), float(f), done, evaluations)
