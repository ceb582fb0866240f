"""Expert for ``fill_box``: one item at a time, the arm of the current stage (alternating) picks the
nearest item on its side top-down, lifts it above the walls, carries it over a free spot of the box,
lowers it a little and lets go; the other arm waits at home. After the N-th item both arms go back to
``HOME`` itself, not to a jittered rest pose: the last stage (task v3) needs the hands within
``HOME_TOL`` of it.

Decisions come from the current sim state (privileged: the hidden target count and which items are
inside), not from the stage index alone, so a fresh expert takes over from any state: an item held, an
item dropped next to the box, items knocked around. The only memory is per-arm motion phase with
hysteresis (descending, closing, the item being fetched and its grasp yaw), which it re-derives when
missing.
"""

from __future__ import annotations

import numpy as np

from ..layout import ARMS
from ..tasks.fill_box import BOX_INNER, BOX_OUTER, ITEM_HALF, WALL_TOP, rect_distance, side_arm
from .base import GRIP_CLOSED, GRIP_OPEN, Expert

HOLD_OPENING = 2 * ITEM_HALF + 0.006  # fingers pressed onto an item: at most this open
CARRY_Z = 0.15  # pinch height while carrying (item bottom well above the wall top)
RELEASE_Z = 0.055  # item centre height at release (item bottom 3.5 cm above the floor)
RELEASE_GRIP = 0.3  # partial opening at release (0.052 m): the fingers stay off the walls
ESCAPE_GRIP = 0.3
CARRY_SPEED = 0.7
REACH_X = 0.22  # an arm takes items up to this far across the middle
SPOTS = np.array([[-0.045, -0.035], [-0.045, 0.035], [0.045, -0.035], [0.045, 0.035]])  # box frame
FINGER_REACH = 0.05  # finger centre distance from the item centre when open


def item_yaw(xmat: np.ndarray) -> float:
    """Yaw of a cube's vertical faces from its body rotation (9 numbers), in (-pi/4, pi/4] (a cube looks
    the same every 90 deg)."""
    rot = np.asarray(xmat).reshape(3, 3)
    up = int(np.argmax(np.abs(rot[2])))
    axis = rot[:, (up + 1) % 3]
    yaw = float(np.arctan2(axis[1], axis[0]))
    return float((yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4)


def other_arm(arm: str) -> str:
    return "right" if arm == "left" else "left"


class FillBoxExpert(Expert):
    def reset(self) -> None:
        super().reset()
        self.target: dict[str, int | None] = {arm: None for arm in ARMS}
        self.grasp: dict[str, tuple[int, np.ndarray, float] | None] = {arm: None for arm in ARMS}

    # -- reading the scene -------------------------------------------------------------------------
    def _holding(self, arm: str) -> list[int]:
        env, task = self.env, self.task
        if self.opening(arm) > HOLD_OPENING:
            return []
        return [i for i in range(task.n_items) if env.grasped(arm, int(task.item_geoms[i]))]

    def _item_yaw(self, i: int) -> float:
        return item_yaw(self.env.data.xmat[self.task.item_bodies[i]])

    def _clearance(self, i: int, yaw: float) -> float:
        """Free space around the two finger positions when grasping item ``i`` at gripper yaw ``yaw``."""
        task = self.task
        pos = task.items_pos()
        u = np.array([-np.sin(yaw), np.cos(yaw)])  # the fingers close along the gripper's y axis
        others = [pos[j, :2] for j in range(task.n_items) if j != i]
        if task.distractor_color is not None:
            others.append(self.env.data.geom_xpos[task.distractor_geom][:2])
        best = np.inf
        for s in (1.0, -1.0):
            f = pos[i, :2] + s * FINGER_REACH * u
            for q in others:
                best = min(best, float(np.linalg.norm(f - q)) - 0.035)
            rel = f - task.box_xy
            if np.all(np.abs(rel) < BOX_INNER):
                wall = float(np.min(np.asarray(BOX_INNER) - np.abs(rel)))
            else:
                wall = rect_distance(rel, BOX_OUTER)
            best = min(best, wall - 0.01)
        return best

    def _grasp_yaw(self, i: int) -> float:
        base = self._item_yaw(i)
        alt = base - np.sign(base or 1.0) * np.pi / 2
        c_base, c_alt = self._clearance(i, base), self._clearance(i, alt)
        return alt if c_alt > c_base + 0.01 and c_base < 0.02 else base

    def _candidates(self, arm: str, own_side: bool) -> list[int]:
        task = self.task
        pos = task.items_pos()
        inside = task.inside()
        sign = -1.0 if arm == "left" else 1.0
        taken = self._holding(other_arm(arm))
        out = []
        for i in range(task.n_items):
            if inside[i] or i in taken:
                continue
            x = pos[i, 0]
            if own_side and side_arm(x) != arm:
                continue
            if sign * x < -REACH_X:
                continue
            out.append(i)
        ee = self.ee(arm)
        return sorted(out, key=lambda i: float(np.linalg.norm(pos[i, :2] - ee[:2])))

    # -- the plan ----------------------------------------------------------------------------------
    def plan(self) -> dict[str, np.ndarray]:
        env, task = self.env, self.task
        remaining = task.n_target - task.n_in_box()
        if env.tracker.success or task.failed:
            return {arm: self._idle(arm) for arm in ARMS}
        if remaining <= 0:
            return {arm: self._idle(arm, exact=True) for arm in ARMS}  # the last stage: rest at HOME
        planned = task.arm_plan[min(env.tracker.index, len(task.arm_plan) - 1)]
        held = {arm: self._holding(arm) for arm in ARMS}
        holders = [arm for arm in (planned, other_arm(planned)) if held[arm]]
        if holders:
            first = holders[0]
            out = {first: self._carry(first, held[first][0])}
            second = other_arm(first)
            out[second] = self._wait(second) if held[second] else self._idle(second)
            return out
        arm = self._choose_arm(planned)
        if arm is None:
            return {a: self._idle(a) for a in ARMS}
        item = self._choose_item(arm)
        return {arm: self._grasp(arm, item), other_arm(arm): self._idle(other_arm(arm))}

    def _choose_arm(self, planned: str) -> str | None:
        other = other_arm(planned)
        # keep the arm that is already closing on an item
        for arm in (planned, other):
            if self.closing[arm] and self.target[arm] is not None:
                return arm
        for arm, own in ((planned, True), (other, True), (planned, False), (other, False)):
            if self._candidates(arm, own):
                return arm
        return None

    def _choose_item(self, arm: str) -> int:
        cands = self._candidates(arm, True) or self._candidates(arm, False)
        keep = self.target[arm]
        if keep is not None and keep in cands:
            return keep
        self.target[arm] = cands[0]
        self.closing[arm] = 0
        return cands[0]

    # -- behaviours --------------------------------------------------------------------------------
    def _in_box(self, arm: str) -> bool:
        """The hand is down inside the box (fingers below the wall top)."""
        p = self.ee(arm)
        rel = np.abs(p[:2] - self.task.box_xy)
        return bool(np.all(rel < BOX_INNER) and p[2] < WALL_TOP + 0.025)

    def _escape(self, arm: str) -> np.ndarray:
        """Straight up out of the box with the fingers only slightly open (they stay off the walls)."""
        d_pos, d_yaw, _ = self.env.arms[arm].desired(self.env.data)
        return self.move(arm, (d_pos[0], d_pos[1], CARRY_Z), d_yaw, grip=ESCAPE_GRIP)

    def _idle(self, arm: str, exact: bool = False) -> np.ndarray:
        """Out of the box, then to the rest pose (``exact``: ``HOME`` itself, as the last stage needs)."""
        self.target[arm] = None
        self.closing[arm] = 0
        if self._in_box(arm):
            return self._escape(arm)
        return self.home(arm, exact=exact)

    def _wait(self, arm: str) -> np.ndarray:
        """Keep holding an item, lifted, on the arm's own side, until the other arm is done."""
        d_pos, d_yaw, _ = self.env.arms[arm].desired(self.env.data)
        wait = np.array([-0.25 if arm == "left" else 0.25, -0.05, CARRY_Z])
        return self.transit(arm, wait, d_yaw, grip=GRIP_CLOSED, safe_z=CARRY_Z, speed=CARRY_SPEED)

    def on_grasp_give_up(self, arm: str) -> None:
        self.grasp[arm] = None  # re-plan the grasp of the next attempt

    def _grasp_yaw_cached(self, arm: str, i: int) -> float:
        pos = self.task.item_pos(i)
        g = self.grasp[arm]
        if g is not None and g[0] == i and np.linalg.norm(g[1] - pos) < 0.01:
            return g[2]
        yaw = self._grasp_yaw(i)
        self.grasp[arm] = (i, pos, yaw)
        return yaw

    def _grasp(self, arm: str, i: int, tol: float = 0.008) -> np.ndarray:
        """Approach item ``i`` from above with an open gripper, close, wait; retry if the grasp missed."""
        if self._in_box(arm):
            return self._escape(arm)
        point = self.task.item_pos(i)
        yaw = self._grasp_yaw_cached(arm, i)
        action = self.closing_step(arm, point, yaw, tol=tol)
        if action is not None:
            return action
        return self.transit(arm, point, yaw, grip=GRIP_OPEN, safe_z=point[2] + 0.08)

    def _spot(self, arm: str, held: int) -> np.ndarray:
        """The free spot of the box (world xy) farthest from the items already inside, own side first."""
        task = self.task
        pos = task.items_pos()
        inside = task.inside()
        others = [pos[j, :2] - task.box_xy for j in range(task.n_items) if inside[j] and j != held]
        sign = -1.0 if arm == "left" else 1.0

        def score(s: np.ndarray) -> tuple[float, float]:
            free = min((float(np.linalg.norm(s - q)) for q in others), default=1.0)
            return (min(free, 0.06), sign * s[0])

        best = max(SPOTS, key=score)
        return task.box_xy + best

    def _carry(self, arm: str, i: int) -> np.ndarray:
        """Lift the held item above the walls, carry it over a free spot, lower it and let go."""
        self.closing[arm] = 0
        self.target[arm] = None
        item = self.task.item_pos(i)
        hand = self.ee(arm)
        spot = self._spot(arm, i)
        offset = hand - item
        target = np.array([spot[0], spot[1], RELEASE_Z]) + offset
        d_yaw = self.env.arms[arm].desired(self.env.data)[1]
        over = np.linalg.norm(item[:2] - spot) < 0.02
        if over and item[2] < RELEASE_Z + 0.01:
            return self.hold(arm, RELEASE_GRIP)
        return self.transit(
            arm, target, d_yaw, grip=GRIP_CLOSED, safe_z=CARRY_Z, tol=0.012, speed=CARRY_SPEED
        )
