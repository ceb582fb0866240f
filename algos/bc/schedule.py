"""Schedules of the pretraining run, as pure functions of the step (so a resumed run is at the same point).

- Learning rate: linear warmup, then cosine decay to a floor (paper App. B: 2,000 warmup steps of 50k,
  floor 5e-7).
- Scheduled sampling ``rho_k`` (paper Sec. 3.5, "progressive semantic conditioning"): the probability
  that the world and action branches see the planner's own predicted Semantic State. Piecewise linear
  through ``(progress, rho)`` points, 0 before the first one. The paper's ramp is 0 until 30k of 50k
  steps, 0.2 at 40k and 0.5 at 50k: ``[(0.6, 0.0), (0.8, 0.2), (1.0, 0.5)]``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

PAPER_RHO = ((0.6, 0.0), (0.8, 0.2), (1.0, 0.5))


def lr_factor(step: int, total: int, warmup: int, floor: float) -> float:
    """Multiplier of the peak learning rate at ``step`` (0-based) of ``total``.

    Args:
        step: optimisation step about to be taken.
        total: number of steps of the run.
        warmup: linear-warmup steps (the factor reaches 1 at ``step == warmup``).
        floor: the factor at the end of the cosine (``floor_lr / peak_lr``), in ``[0, 1]``.
    """
    if total < 1:
        raise ValueError(f"total steps must be >= 1, got {total}")
    if not 0.0 <= floor <= 1.0:
        raise ValueError(f"floor must be in [0, 1], got {floor}")
    if warmup > 0 and step < warmup:
        return (step + 1) / warmup
    span = max(1, total - warmup)
    progress = min(1.0, max(0.0, (step - warmup) / span))
    return floor + (1.0 - floor) * 0.5 * (1.0 + math.cos(math.pi * progress))


def check_points(points: Sequence[Sequence[float]]) -> list[tuple[float, float]]:
    """Validates a ``rho`` schedule: ``(progress, rho)`` pairs, progress increasing in ``[0, 1]``, rho in
    ``[0, 1]``."""
    out = [(float(p[0]), float(p[1])) for p in points]
    for p, r in out:
        if not (0.0 <= p <= 1.0 and 0.0 <= r <= 1.0):
            raise ValueError(f"rho schedule point {(p, r)} is outside [0, 1] x [0, 1]")
    if any(b[0] <= a[0] for a, b in zip(out, out[1:], strict=False)):
        raise ValueError(f"rho schedule progress values must increase: {out}")
    return out


def rho_at(progress: float, points: Sequence[Sequence[float]] = PAPER_RHO) -> float:
    """``rho`` at training progress ``k / K`` in ``[0, 1]``: piecewise linear through ``points``, 0 before
    the first point and constant after the last. An empty schedule is 0 throughout (no scheduled
    sampling)."""
    pts = check_points(points)
    if not pts or progress < pts[0][0]:
        return 0.0
    for (p0, r0), (p1, r1) in zip(pts, pts[1:], strict=False):
        if progress <= p1:
            return r0 + (r1 - r0) * (progress - p0) / (p1 - p0)
    return pts[-1][1]
