"""Ordered stage checklists with latched completion (paper Sec. 3.1: the events the memory records).

A stage completes when its predicate holds on the sim state *and every earlier stage has completed*;
it then stays completed (latched) and its control step is recorded. Latching avoids the false
successes of unlatched stage ladders (NOTES s.4, gym-aloha). Success = every stage completed.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

SUBTASK_DONE = "all stages done"
"""The ``subtask`` text once every stage has completed."""


@dataclass(frozen=True)
class Stage:
    """One checklist entry.

    Attributes:
        text: what the stage is, naming the arm ("left arm: pick up the red block").
        predicate: ``predicate() -> bool`` on the current sim state.
        weight: milestone weight for the partial-credit score.
        shaping: ``shaping() -> float`` distance-like progress measure inside the stage (>= 0, 0 = done);
            used only by the ``dense`` reward mode.
    """

    text: str
    predicate: Callable[[], bool]
    weight: float = 1.0
    shaping: Callable[[], float] | None = None


class StageTracker:
    """Latches an ordered list of stages and derives the stage metrics from the latches."""

    def __init__(self) -> None:
        self.stages: list[Stage] = []
        self.texts: tuple[str, ...] = ()
        self.done_step = np.full(0, -1, dtype=np.int64)
        self._index = 0

    def reset(self, stages: list[Stage]) -> None:
        if not stages:
            raise ValueError("a task needs at least one stage")
        self.stages = list(stages)
        self.texts = tuple(st.text for st in stages)
        self._weights = np.array([st.weight for st in stages], dtype=float)
        self.done_step = np.full(len(stages), -1, dtype=np.int64)
        self._index = 0

    @property
    def num_stages(self) -> int:
        return len(self.stages)

    @property
    def index(self) -> int:
        """Index of the active stage (= number of completed stages; ``num_stages`` once all are done)."""
        return self._index

    @property
    def done(self) -> np.ndarray:
        return self.done_step >= 0

    @property
    def success(self) -> bool:
        return self.index == self.num_stages

    def update(self, step: int) -> int:
        """Evaluates the active stage's predicate (and the next ones, in order) at control step ``step``.

        Returns:
            The number of stages newly latched at this step.
        """
        newly = 0
        while self.index < self.num_stages and self.stages[self.index].predicate():
            self.done_step[self.index] = step
            self._index += 1
            newly += 1
        return newly

    @property
    def ssr(self) -> float:
        """Stage success rate of this episode: fraction of stages completed (BiCoord's SSR)."""
        return self.index / self.num_stages

    @property
    def score(self) -> float:
        """0-100 milestone score with partial credit (RoboDojo-style Score): weighted completed share."""
        w = self._weights
        return float(100.0 * w[: self._index].sum() / w.sum())

    @property
    def subtask(self) -> str:
        return self.texts[self._index] if not self.success else SUBTASK_DONE

    @property
    def completed(self) -> list[str]:
        return list(self.texts[: self._index])

    def shaping(self) -> float:
        """Bounded in-stage progress term in ``[0, 1]`` for the dense reward (1 at the stage's goal, 0 when
        every stage is done)."""
        if self.success or self.stages[self.index].shaping is None:
            return 0.0
        dist = max(0.0, float(self.stages[self.index].shaping()))
        return float(np.exp(-10.0 * dist))

    def get_state(self) -> np.ndarray:
        return self.done_step.copy()

    def set_state(self, done_step: np.ndarray) -> None:
        if len(done_step) != len(self.stages):
            raise ValueError(f"snapshot has {len(done_step)} stages, the episode has {len(self.stages)}")
        done_step = np.asarray(done_step, dtype=np.int64).copy()
        n_done = int((done_step >= 0).sum())
        if not (done_step[:n_done] >= 0).all():
            raise ValueError(f"stage latches must be a prefix (stages complete in order), got {done_step}")
        self.done_step = done_step
        self._index = n_done
