"""Expert for ``drawer``: the left arm pinches the handle and pulls the drawer open, lets go and
retreats; once the drawer is open the right arm picks the block, carries it over the drawer (turning it
square), lowers it inside and lets go, retreats; then the left arm pinches the handle again and pushes
the drawer closed. The arms work one stage at a time, so each stage's motion happens while its stage
text is the active subtask.

Every step decides from the current sim state (drawer opening, who holds what, where the block is) and
the stage latches, so a fresh expert takes over from any state: a half-open drawer, a dropped block, a
block in hand, a block lying in the drawer before it was picked up (it is picked up again, since the
pick stage needs a lift). A block that only the left arm can reach (dropped far toward the left) is
carried by the left arm to ``RELAY``, where the right arm picks it up.
"""

from __future__ import annotations

import numpy as np

from ..control import WORKSPACE, wrap_angle
from ..scene import ARM_BASE_X
from ..tasks.drawer import BLOCK_HALF, CAB_T, CAB_TOP, FLOOR_Z, LIFT, furniture_rect
from .base import GRIP_CLOSED, GRIP_OPEN, Expert

RELEASE_STEPS = 8  # opening this long, the hand leaves even if the fingers are not fully open
OPEN_RELEASE = 0.95  # pull until this opening fraction, then let go
OPEN_REDO = 0.85  # below this (and not holding the handle) the drawer is opened again
CLOSE_RELEASE = 0.04  # push until this opening fraction
PULL_SPEED = 0.5
CARRY_Z = 0.18  # block centre while carrying
PLACE_Z = FLOOR_Z + BLOCK_HALF + 0.006  # block centre when it is let go
WAIT = np.array([0.14, -0.06, CARRY_Z])  # right hand waits here with the block until the drawer is open
CLEAR_DIST = 0.12  # an arm's hand this far (xy) from the drawer interior, or above CLEAR_Z, is clear
CLEAR_Z = 0.14
# radii (m) around an arm's base where its hand gets down to the table (tilted inside TILT_BELOW)
REACH = (0.07, 0.57)
TILT_BELOW = 0.13  # closer to its base than this an arm grasps with its fingertips tilted back by TILT
TILT = 0.6
RELAY = np.array([0.0, -0.15, BLOCK_HALF])  # the left arm brings a block it alone can reach here
# palm and open fingers seen from above: half sizes along the gripper's x and its closing axis
HAND_HALF = (0.02, 0.055)
DISTRACTOR_HALF = BLOCK_HALF * np.sqrt(2.0)  # a cube's footprint at any yaw


def cube_yaw(yaw: float) -> float:
    """The cube's yaw folded into (-pi/4, pi/4] (a cube looks the same every quarter turn)."""
    return wrap_angle(4.0 * yaw) / 4.0


def base_distance(arm: str, xy: np.ndarray) -> float:
    """Horizontal distance (m) from ``arm``'s base axis to ``xy``."""
    base = np.array([-ARM_BASE_X if arm == "left" else ARM_BASE_X, 0.0])
    return float(np.linalg.norm(np.asarray(xy[:2]) - base))


def reaches(arm: str, xy: np.ndarray) -> bool:
    """``arm``'s hand can get down to the table at ``xy`` (radius around its base and its workspace)."""
    r = base_distance(arm, xy)
    ws = WORKSPACE[arm]
    inside = bool(np.all(xy[:2] > ws[0, :2] + 0.02) and np.all(xy[:2] < ws[1, :2] - 0.02))
    return REACH[0] < r < REACH[1] and inside


def hand_clearance(xy: np.ndarray, yaw: float, rect: tuple[np.ndarray, np.ndarray]) -> float:
    """Smallest distance (m, negative = overlap) from the hand's footprint at ``xy``, ``yaw`` to ``rect``."""
    lo, hi = rect
    c, s = np.cos(yaw), np.sin(yaw)
    ax, ay = np.array([c, s]) * HAND_HALF[0], np.array([-s, c]) * HAND_HALF[1]
    pts = [xy + i * ax + j * ay for i in (-1, 0, 1) for j in (-1, -0.5, 0, 0.5, 1)]
    best = np.inf
    for p in pts:
        out = np.maximum(lo - p, 0) + np.maximum(p - hi, 0)
        d = float(np.linalg.norm(out)) if out.any() else -float(min((p - lo).min(), (hi - p).min()))
        best = min(best, d)
    return best


class DrawerExpert(Expert):
    def reset(self) -> None:
        super().reset()
        self.releasing: dict[str, int] = {arm: 0 for arm in ("left", "right")}

    def plan(self) -> dict[str, np.ndarray]:
        env, task = self.env, self.task
        if env.tracker.success or task.failed:
            return {arm: self._release_and_home(arm) for arm in ("left", "right")}
        idx = env.tracker.index
        right_holds = env.grasped("right", task.block_geom)
        if idx >= 2 and task.block_in_drawer() and not right_holds:
            # the block lies in the drawer: the right arm gets out of the way, then the left closes it
            right = self._release_and_home("right")
            if idx >= 3 and self._clear("right"):
                return {"right": right, "left": self._close()}
            return {"right": right, "left": self._release_and_home("left")}
        block = task.block_pos()
        left_holds = env.grasped("left", task.block_geom)
        if not right_holds and (left_holds or self._needs_relay(block)):
            # out of the right arm's reach: the left arm brings the block over
            return {"left": self._relay(block, left_holds), "right": self._release_and_home("right")}
        if idx == 0 and not right_holds:
            # one stage at a time: the right arm starts once the drawer is open
            return {"left": self._open(), "right": self._release_and_home("right")}
        return {"left": self._open(), "right": self._pick_and_place(right_holds)}

    # -- helpers -----------------------------------------------------------------------------------
    def _desired_yaw(self, arm: str) -> float:
        return self.env.arms[arm].desired(self.env.data)[1]

    def _interior(self) -> np.ndarray:
        return self.task.drawer_pos()

    def _clear(self, arm: str) -> bool:
        """``arm``'s hand is out of the drawer's way (high above it or far from it)."""
        p = self.ee(arm)
        return bool(p[2] > CLEAR_Z or np.linalg.norm(p[:2] - self._interior()[:2]) > CLEAR_DIST)

    def _block_grasp_yaw(self, block: np.ndarray) -> float:
        """The quarter-turn grasp of the cube nearest to yaw 0 whose hand keeps clear of the cabinet and
        of the distractor blocks."""
        y0 = cube_yaw(self.task.block_yaw())
        y1 = wrap_angle(2.0 * (y0 + np.pi / 2)) / 2.0
        if block[2] > FLOOR_Z + 0.09 or self.task.block_in_drawer():
            return y0  # high above the cabinet, or in the drawer: fingers across the drawer
        rects = [furniture_rect(self.task)]
        for body in self.task.distractor_bodies():
            p = self.env.data.xpos[body]
            if abs(p[2] - block[2]) < 0.06:
                rects.append((p[:2] - DISTRACTOR_HALF, p[:2] + DISTRACTOR_HALF))

        def clearance(yaw: float) -> float:
            return min(hand_clearance(block[:2], yaw, r) for r in rects)

        for yaw in (y0, y1):
            if clearance(yaw) >= 0.01:
                return yaw
        # squeezed between obstacles: also try the axis-aligned yaws (parallel fingers square a rotated cube)
        return max((y0, y1, 0.0, np.pi / 2), key=clearance)

    def _release_and_home(self, arm: str) -> np.ndarray:
        """Open the gripper where the hand is, then go home (straight up first). The hand waits for the
        fingers to open only while they still touch the block or the handle, and at most
        ``RELEASE_STEPS`` (a finger pressed against a wall may never open fully)."""
        task = self.task
        holding = self.env.touched_by(arm, task.block_geom) or self.env.touched_by(arm, task.handle_geom)
        if self.opening(arm) < 0.06 and holding and self.releasing[arm] < RELEASE_STEPS:
            self.closing[arm] = 0
            self.releasing[arm] += 1
            return self.hold(arm, GRIP_OPEN)
        self.releasing[arm] = 0
        return self.home(arm)

    def _grasp(self, arm: str, point: np.ndarray, yaw: float, tol: float = 0.008) -> np.ndarray:
        """Approach ``point`` from above with an open gripper, close, wait; retry if the grasp missed.

        Close to the arm's own base the hand cannot point straight down there: it tilts its fingertips
        back toward the base (negative pitch) and comes down over the point instead of transiting."""
        pitch = -TILT if base_distance(arm, point) < TILT_BELOW else 0.0
        action = self.closing_step(arm, point, yaw, pitch, tol=tol)
        if action is not None:
            return action
        if pitch == 0.0:
            return self.transit(arm, point, yaw, grip=GRIP_OPEN, safe_z=point[2] + 0.08)
        xy_err = float(np.linalg.norm(self.ee(arm)[:2] - point[:2]))
        if xy_err < 0.012 or (self.descending[arm] and xy_err < 0.036):
            self.descending[arm] = True
            return self.move(arm, point, yaw, pitch, grip=GRIP_OPEN)
        self.descending[arm] = False
        return self.move(arm, point + np.array([0, 0, 0.07]), yaw, pitch, grip=GRIP_OPEN)

    def _drive_handle(self, target_opening: float) -> np.ndarray:
        """Left hand holds the handle and moves it toward the grasp point at ``target_opening``."""
        task = self.task
        self.closing["left"] = 0
        offset = self.ee("left") - task.handle_grasp_point()
        target = task.handle_grasp_point(target_opening) + offset
        return self.move("left", target, self._desired_yaw("left"), grip=GRIP_CLOSED, speed=PULL_SPEED)

    # -- the left arm --------------------------------------------------------------------------------
    def _open(self) -> np.ndarray:
        task, env = self.task, self.env
        q = task.opening()
        on_handle = env.grasped("left", task.handle_geom)
        if on_handle and q < OPEN_RELEASE:
            return self._drive_handle(1.0)
        if on_handle or q >= OPEN_REDO:
            return self._release_and_home("left")
        if not self._clear("right") and self.ee("right")[0] < task.handle_grasp_point()[0] + 0.08:
            return self._release_and_home("left")  # the right hand is in front of the drawer: wait
        return self._grasp("left", task.handle_grasp_point(), 0.0)

    def _close(self) -> np.ndarray:
        task, env = self.task, self.env
        q = task.opening()
        on_handle = env.grasped("left", task.handle_geom)
        if on_handle and q > CLOSE_RELEASE:
            return self._drive_handle(-0.05)
        if on_handle or q <= CLOSE_RELEASE:
            return self._release_and_home("left")
        return self._grasp("left", task.handle_grasp_point(), 0.0)

    def _needs_relay(self, block: np.ndarray) -> bool:
        return bool(
            block[2] < FLOOR_Z + 0.09
            and not self.task.block_in_drawer()
            and not reaches("right", block)
            and reaches("left", block)
        )

    def _relay(self, block: np.ndarray, holds: bool) -> np.ndarray:
        """Left arm: pick the block up and set it down at ``RELAY``, where the right arm reaches it."""
        if not holds:
            return self._grasp("left", block, self._block_grasp_yaw(block))
        self.closing["left"] = 0
        hand = self.ee("left")
        target = RELAY + np.array([0, 0, 0.006]) + (hand - block)
        if np.linalg.norm(block[:2] - RELAY[:2]) < 0.015 and block[2] < RELAY[2] + 0.014:
            return self.hold("left", GRIP_OPEN)
        return self.transit(
            "left", target, self._desired_yaw("left"), grip=GRIP_CLOSED, safe_z=0.12, tol=0.01
        )

    # -- the right arm -------------------------------------------------------------------------------
    def _pick_and_place(self, holds: bool) -> np.ndarray:
        task, env = self.task, self.env
        block = task.block_pos()
        if not holds:
            resting_on_hand = block[2] > CAB_TOP + CAB_T + BLOCK_HALF + 0.01  # higher than on the cabinet
            if resting_on_hand and env.touched_by("right", task.block_geom):
                # nobody holds it, yet it is not on a surface: it rests on the hand; pull the hand out
                return self.move("right", self.ee("right") + [0.05, 0, 0.02], self._desired_yaw("right"))
            return self._grasp("right", block, self._block_grasp_yaw(block))
        self.closing["right"] = 0
        hand = self.ee("right")
        d_pos, d_yaw, _ = self.env.arms["right"].desired(self.env.data)
        yaw = d_yaw - wrap_angle(2.0 * d_yaw) / 2.0  # fingers across the drawer (along y), block square
        lifted = block[2] > BLOCK_HALF + LIFT + 0.01
        ready = (
            task.opening() >= OPEN_REDO
            and not env.touched_by("left", task.handle_geom)
            and self._clear("left")
        )
        if ready and (env.tracker.index >= 2 or lifted):
            goal = self._interior() + np.array([0.0, 0.0, PLACE_Z - FLOOR_Z])
            target = goal + (hand - block)
            over = np.linalg.norm(block[:2] - goal[:2]) < 0.015
            if over and (block[2] < PLACE_Z + 0.008 or hand[2] < target[2] + 0.004):
                return self.hold("right", GRIP_OPEN)
            return self.transit("right", target, yaw, grip=GRIP_CLOSED, safe_z=CARRY_Z + 0.01, tol=0.01)
        if not lifted:
            return self.move(
                "right", (d_pos[0], d_pos[1], hand[2] + 0.06), d_yaw, grip=GRIP_CLOSED, speed=0.6
            )
        return self.move("right", WAIT + (hand - block), yaw, grip=GRIP_CLOSED, speed=0.8)
