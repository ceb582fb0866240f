"""Expert for ``handover``: left picks the block's -x end, lifts it to the transfer point, right grasps
the +x end, left lets go and retreats, right carries the block to the pad and releases it.

Which behaviour runs is decided from who holds the block now, not from the stage index, so a fresh
expert recovers from a block that was dropped, knocked or half handed over.
"""

from __future__ import annotations

import numpy as np

from ..tasks.handover import BLOCK_HALF
from .base import GRIP_CLOSED, GRIP_OPEN, Expert, grasp_yaw

TRANSFER = np.array([0.0, 0.0, 0.2])  # block centre during the exchange
WAIT = {"right": np.array([0.12, 0.0, 0.32]), "left": np.array([-0.2, 0.0, 0.3])}
CLOSE_STEPS = 6  # control steps to wait for the fingers to close before lifting
GIVE_UP_STEPS = 14  # closing this long without a grasp: open and retry
PLACE_Z = BLOCK_HALF[2] + 0.006


class HandoverExpert(Expert):
    def plan(self) -> dict[str, np.ndarray]:
        env, task = self.env, self.task
        g = task.block_geom
        left_holds, right_holds = env.grasped("left", g), env.grasped("right", g)
        block = task.block_pos()
        yaw = grasp_yaw(2.0 * np.arctan2(env.data.xquat[task.block_body][3], env.data.xquat[task.block_body][0]))
        if right_holds and not env.touched_by("left", g):
            return {"right": self._place(block, yaw), "left": self.home("left")}
        if right_holds and left_holds:
            # the exchange: left opens where it is, right keeps its grip
            return {"left": self.hold("left", GRIP_OPEN), "right": self.hold("right", GRIP_CLOSED)}
        if left_holds:
            return self._bring_and_take(block, yaw)
        if env.tracker.success:
            return {arm: self.home(arm) for arm in ("left", "right")}
        return {"left": self._grasp("left", block + task.grasp_offset(-1.0), yaw), "right": self.home("right")}

    # -- behaviours --------------------------------------------------------------------------------
    def _grasp(self, arm: str, point: np.ndarray, yaw: float) -> np.ndarray:
        """Approach ``point`` from above with an open gripper, close, wait; retry if the grasp missed."""
        if self.closing[arm]:
            self.closing[arm] += 1
            if self.closing[arm] > GIVE_UP_STEPS:
                self.closing[arm] = 0
                return self.move(arm, point + np.array([0, 0, 0.05]), yaw, grip=GRIP_OPEN)
            return self.move(arm, point, yaw, grip=GRIP_CLOSED)
        if self.at(arm, point, tol=0.008) and self.opening(arm) > 0.06:
            self.closing[arm] = 1
            return self.move(arm, point, yaw, grip=GRIP_CLOSED)
        return self.transit(arm, point, yaw, grip=GRIP_OPEN, safe_z=point[2] + 0.08)

    def _bring_and_take(self, block: np.ndarray, yaw: float) -> dict[str, np.ndarray]:
        """Left (holding) lifts straight up, then carries the block to the transfer point; right waits
        above it and grasps the +x end once the block has arrived."""
        task = self.task
        self.closing["left"] = 0
        d_pos, d_yaw, _ = self.env.arms["left"].desired(self.env.data)
        if block[2] < TRANSFER[2] - 0.04 and np.linalg.norm(block[:2] - TRANSFER[:2]) > 0.05:
            left = self.move("left", (d_pos[0], d_pos[1], TRANSFER[2]), d_yaw, grip=GRIP_CLOSED, speed=0.6)
        else:
            target = self.ee("left") + (TRANSFER - block)
            left = self.move("left", target, d_yaw, grip=GRIP_CLOSED, speed=0.6)
        if np.linalg.norm(block - TRANSFER) > 0.03 and not self.closing["right"]:
            wait = WAIT["right"]
            return {"left": left, "right": self.transit("right", wait, grip=GRIP_OPEN, safe_z=wait[2])}
        return {"left": left, "right": self._grasp("right", block + task.grasp_offset(1.0), yaw)}

    def _place(self, block: np.ndarray, yaw: float) -> np.ndarray:
        task = self.task
        self.closing["right"] = 0
        pad = task.data.geom_xpos[task.pad_geom]
        target = np.array([pad[0], pad[1], PLACE_Z]) + task.grasp_offset(1.0)
        if np.linalg.norm(block[:2] - pad[:2]) < 0.02 and block[2] < PLACE_Z + 0.012:
            return self.move("right", self.ee("right") + [0, 0, 0.03], yaw, grip=GRIP_OPEN)
        return self.transit("right", target, yaw, grip=GRIP_CLOSED, safe_z=TRANSFER[2], tol=0.015)

    def _lifted(self, block: np.ndarray) -> bool:
        return bool(block[2] > TRANSFER[2] - 0.05)

