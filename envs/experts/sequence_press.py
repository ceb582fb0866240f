"""Expert for ``sequence_press``: press the due button with the arm on its side; the other waits at home."""

from __future__ import annotations

import numpy as np

from .base import GRIP_CLOSED, Expert

PRESS_BELOW = 0.01  # pinch target below the cap top: fingertips push the cap through its travel
HOVER = 0.07
SPEED = 0.5  # fraction of the top end-effector speed (0.5 m/s)


class SequencePressExpert(Expert):
    def plan(self) -> dict[str, np.ndarray]:
        task = self.task
        due = task.order[task.n_pressed :]
        out: dict[str, np.ndarray] = {}
        if not due or task.failed:
            return {arm: self.home(arm, grip=GRIP_CLOSED) for arm in ("left", "right")}
        color = due[0]
        arm = task.arm_for(color)
        top = task.button_top(color)
        # hover over the first button while the panel is lit (the buttons are locked until it goes dark)
        target = top + np.array([0, 0, HOVER]) if task.lit else top - np.array([0, 0, PRESS_BELOW])
        out[arm] = self.transit(arm, target, grip=GRIP_CLOSED, safe_z=top[2] + HOVER, speed=SPEED)
        # The other arm waits at home. Pre-positioning it over its next button (task v1) made the pose
        # show the next subtask, a shortcut around the memory that closed-loop policies cannot rely on.
        other = "right" if arm == "left" else "left"
        out[other] = self.home(other, grip=GRIP_CLOSED, speed=SPEED)
        return out
