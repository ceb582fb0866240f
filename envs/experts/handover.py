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
PLACE_Z = BLOCK_HALF[2] + 0.006
LEFT_REACH_X = 0.08  # a block lying beyond this x is picked by the right arm


class HandoverExpert(Expert):
    def plan(self) -> dict[str, np.ndarray]:
        env, task = self.env, self.task
        g = task.block_geom
        left_holds, right_holds = env.grasped("left", g), env.grasped("right", g)
        block = task.block_pos()
        yaw = grasp_yaw(self._block_yaw())
        handed_over = env.tracker.index >= 2  # only "put it on the pad" is left
        if env.tracker.success:
            return {arm: self.home(arm) for arm in ("left", "right")}
        if right_holds and not env.touched_by("left", g):
            if handed_over:
                return {"right": self._place(block, yaw), "left": self.home("left")}
            # the right arm picked the block up itself (it was out of the left's reach): give it back
            return self._bring_and_take(block, yaw, holder="right")
        if right_holds and left_holds:
            if not task.lifted():
                return {
                    arm: self.move(arm, self.ee(arm) + [0, 0, 0.04], self._desired_yaw(arm), grip=GRIP_CLOSED)
                    for arm in ("left", "right")
                }
            # the exchange: left opens where it is, right keeps its grip
            return {"left": self.hold("left", GRIP_OPEN), "right": self.hold("right", GRIP_CLOSED)}
        if left_holds:
            return self._bring_and_take(block, yaw, holder="left")
        if block[2] > BLOCK_HALF[2] + 0.02:
            # nobody holds it, yet it is not on the table: it rests on a gripper; slide that hand out
            return {arm: self._slide_out(arm, block) for arm in ("left", "right")}
        if handed_over or block[0] > LEFT_REACH_X:
            return {"right": self._grasp("right", self._end("right", block), yaw), "left": self.home("left")}
        return {"left": self._grasp("left", self._end("left", block), yaw), "right": self.home("right")}

    def _slide_out(self, arm: str, block: np.ndarray) -> np.ndarray:
        if not self.env.touched_by(arm, self.task.block_geom) and np.linalg.norm(self.ee(arm) - block) > 0.12:
            return self.home(arm)
        away = -1.0 if arm == "left" else 1.0
        return self.move(arm, self.ee(arm) + [0.06 * away, 0, 0], self._desired_yaw(arm), grip=GRIP_CLOSED)

    def _block_yaw(self) -> float:
        q = self.env.data.xquat[self.task.block_body]
        return float(2.0 * np.arctan2(q[3], q[0]))

    def _end(self, arm: str, block: np.ndarray) -> np.ndarray:
        """Grasp point at the block end facing ``arm`` (left: the world -x end, right: the +x end)."""
        facing_plus_x = np.cos(self._block_yaw()) >= 0
        side = (1.0 if facing_plus_x else -1.0) * (1.0 if arm == "right" else -1.0)
        return block + self.task.grasp_offset(side)

    def _desired_yaw(self, arm: str) -> float:
        return self.env.arms[arm].desired(self.env.data)[1]

    # -- behaviours --------------------------------------------------------------------------------
    def _grasp(self, arm: str, point: np.ndarray, yaw: float, tol: float = 0.008) -> np.ndarray:
        """Approach ``point`` from above with an open gripper, close, wait; retry if the grasp missed."""
        action = self.closing_step(arm, point, yaw, tol=tol)
        if action is not None:
            return action
        return self.transit(arm, point, yaw, grip=GRIP_OPEN, safe_z=point[2] + 0.08)

    def _bring_and_take(self, block: np.ndarray, yaw: float, holder: str) -> dict[str, np.ndarray]:
        """The holding arm lifts straight up, then carries the block to the transfer point; the other
        arm waits above it and grasps its own end once the block has arrived."""
        other = "right" if holder == "left" else "left"
        self.closing[holder] = 0
        d_pos, d_yaw, _ = self.env.arms[holder].desired(self.env.data)
        if block[2] < TRANSFER[2] - 0.04 and np.linalg.norm(block[:2] - TRANSFER[:2]) > 0.05:
            carry = self.move(holder, (d_pos[0], d_pos[1], TRANSFER[2]), d_yaw, grip=GRIP_CLOSED, speed=0.6)
        elif np.linalg.norm(block - TRANSFER) < 0.02:
            carry = self.hold(holder, GRIP_CLOSED)  # dead band: a still block is easier to take
        else:
            target = self.ee(holder) + (TRANSFER - block)
            carry = self.move(holder, target, d_yaw, grip=GRIP_CLOSED, speed=0.6)
        if np.linalg.norm(block - TRANSFER) > 0.03 and not self.closing[other]:
            wait = WAIT[other]
            return {holder: carry, other: self.transit(other, wait, grip=GRIP_OPEN, safe_z=wait[2])}
        return {holder: carry, other: self._grasp(other, self._end(other, block), yaw, tol=0.012)}

    def _place(self, block: np.ndarray, yaw: float) -> np.ndarray:
        """Carry the block (held by the right arm) over the pad, lower it and let go."""
        task = self.task
        self.closing["right"] = 0
        pad = task.data.geom_xpos[task.pad_geom]
        hand = self.ee("right")
        target = np.array([pad[0], pad[1], PLACE_Z]) + (hand - block)  # keep the grasp as it is
        target[2] = PLACE_Z + (hand[2] - block[2])
        over_pad = np.linalg.norm(block[:2] - pad[:2]) < 0.025
        if over_pad and (block[2] < PLACE_Z + 0.012 or hand[2] < target[2] + 0.004):
            return self.move("right", hand + [0, 0, 0.03], yaw, grip=GRIP_OPEN)
        return self.transit(
            "right", target, self._desired_yaw("right"), grip=GRIP_CLOSED, safe_z=TRANSFER[2], tol=0.015
        )

    def _lifted(self, block: np.ndarray) -> bool:
        return bool(block[2] > TRANSFER[2] - 0.05)
