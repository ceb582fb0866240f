"""Seed ranges per purpose. They never overlap, so no evaluation episode was ever a demonstration.

==============  ========================  ==========================================================
purpose         range                     used by
==============  ========================  ==========================================================
expert checks   [0, 1_000_000)            ``cogwam-rl experts`` (a property of the suite, no data)
demonstrations  [1_000_000, 2_000_000)    ``cogwam-rl demos`` (episode ``i`` of a task: start + i)
validation      [2_000_000, 3_000_000)    closed-loop validation during training
evaluation      [3_000_000, 4_000_000)    ``cogwam-rl evaluate`` / ``compare-gates``
finetune        [4_000_000, 5_000_000)    on-policy collection of ``cogwam-rl finetune`` (env RNGs)
==============  ========================  ==========================================================

The dataset's own train/validation split is by episode, inside the demonstration range.
"""

from __future__ import annotations

SEED_RANGES: dict[str, tuple[int, int]] = {
    "expert_check": (0, 1_000_000),
    "demos": (1_000_000, 2_000_000),
    "validation": (2_000_000, 3_000_000),
    "evaluation": (3_000_000, 4_000_000),
    "finetune": (4_000_000, 5_000_000),
}


def seed_for(purpose: str, index: int) -> int:
    """The ``index``-th seed of a purpose's range."""
    if purpose not in SEED_RANGES:
        raise ValueError(f"unknown seed purpose {purpose!r}; valid: {', '.join(SEED_RANGES)}")
    lo, hi = SEED_RANGES[purpose]
    if not 0 <= index < hi - lo:
        raise ValueError(f"seed index {index} outside the {purpose} range of {hi - lo} seeds")
    return lo + index
