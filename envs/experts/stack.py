"""Expert for ``stack``: one pick-and-place job at a time, chosen from the current sim state.

Each step the expert looks at the tower as it stands (is the base flat on the table within both arms'
reach, does the middle block rest on it, the top on the middle, is anything in the way) and at the
stage latches (a *pick* stage needs the named arm to lift its block, even if the block already lies
where it belongs), and derives the one job that is due: which block goes where, moved by which arm.
The arm doing it approaches from above with the gripper yaw aligned to the cube, closes (retrying a
missed grasp), lifts, carries at a safe height, lowers slowly onto the target and opens; the other arm
puts down anything it holds and goes home. A block out of the named arm's reach is first moved by the
other arm to a hand-off spot the named arm reaches. Dropped blocks, knocked-over towers and blocks
lying in the way all come out of the same decision, so a fresh expert takes over from any state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..control import wrap_angle
from ..layout import ARMS
from ..tasks.stack import HALF, other_arm
from .base import GRIP_CLOSED, GRIP_OPEN, Expert

RELEASE_WAIT = 10  # at most this many steps of opening in place before moving off a touched block
REACH_X = 0.1  # the left arm reaches blocks at x <= REACH_X, the right arm at x >= -REACH_X
REACH_FAR_X = 0.42
REACH_Y = 0.3
BASE_X = 0.07  # the base must lie within |x| <= BASE_X (both arms reach above it)
HANDOFF_X = 0.03  # a hand-off spot for the left arm lies at x = -HANDOFF_X (right: +HANDOFF_X)
RETREAT_Z = 0.16  # an arm leaving the centre rises this high before heading home (not higher: reach)
CLEAR_DIST = 0.13  # the other arm's hand this close to where the job arm works: wait
FREE_DIST = 0.08  # a put-down spot keeps this distance from every other block
CLEARANCE = 0.06  # a carried block's centre travels this high above the highest other block
CARRY_SPEED = 0.6
LOWER_SPEED = 0.25
ALIGN_TOL = 0.006
YAW_TOL = 0.1
NEIGHBOUR_DIST = 0.09  # a block this close may be in the way of the fingers


@dataclass(frozen=True)
class Job:
    """Move ``block`` onto ``onto`` (a block key) or to the table spot ``spot``, by ``arm``."""

    block: str
    arm: str
    onto: str | None = None
    spot: tuple[float, float] | None = None


def half_turn(angle: float) -> float:
    """An angle modulo pi (the two fingers are interchangeable), in [-pi/2, pi/2)."""
    return float((angle + np.pi / 2) % np.pi - np.pi / 2)


def cube_yaw(yaw: float) -> float:
    """A cube's grasp yaw: equivalent modulo pi/2, in [-pi/4, pi/4)."""
    return float((yaw + np.pi / 4) % (np.pi / 2) - np.pi / 4)


class StackExpert(Expert):
    def reset(self) -> None:
        super().reset()
        self.release_wait: dict[str, int] = {arm: 0 for arm in ARMS}

    # -- reading the state -------------------------------------------------------------------------
    def holder(self, key: str) -> str | None:
        g = self.task.geom(key)
        for arm in ARMS:
            if self.env.grasped(arm, g):
                return arm
        return None

    def held(self, arm: str) -> str | None:
        for key in self.task.keys:
            if self.env.grasped(arm, self.task.geom(key)):
                return key
        return None

    def can_reach(self, arm: str, key: str) -> bool:
        x, y, _ = self.task.pos(key)
        # own side: x * sx in [-REACH_FAR_X, REACH_X] means from the far edge of its own side to just
        # past the centre
        sx = 1.0 if arm == "left" else -1.0
        return bool(-REACH_FAR_X <= sx * x <= REACH_X and abs(y) <= REACH_Y)

    def resting_on(self, lower: str) -> list[str]:
        """Blocks lying on top of ``lower`` (touching it, their centre higher than its top)."""
        task, g = self.task, self.task.geom(lower)
        z = task.pos(lower)[2]
        return [
            k
            for k in task.keys
            if k != lower and self.env.in_contact(task.geom(k), g) and task.pos(k)[2] > z + 1.25 * HALF
        ]

    def base_ok(self) -> bool:
        x, y, _ = self.task.pos("base")
        return self.task.on_table("base") and abs(x) <= BASE_X and abs(y) <= REACH_Y - 0.05

    def in_place(self, key: str) -> bool:
        """The block lies where the tower needs it (a block being let go of there is released)."""
        task = self.task
        if key == "base":
            return self.base_ok()
        if key == "mid":
            return task.rests_on("mid", "base")
        if key == "top":
            return task.rests_on("top", "mid")
        return False

    def free_spot(self, candidates, exclude: str) -> tuple[float, float]:
        others = [self.task.pos(k)[:2] for k in self.task.keys if k != exclude]
        for c in candidates:
            c = np.asarray(c, float)
            if all(np.linalg.norm(c - o) >= FREE_DIST for o in others):
                return float(c[0]), float(c[1])
        return tuple(float(v) for v in candidates[0])

    def aside_spot(self, key: str, arm: str) -> tuple[float, float]:
        """Where ``arm`` puts a block that is in the way: near its start spot, or on the arm's own side
        of the table when the start spot lies beyond the arm's reach."""
        s = np.array(self.task.start[key], float)
        sx = 1.0 if arm == "left" else -1.0  # sx * x <= REACH_X on the arm's own side
        if sx * s[0] > REACH_X - 0.03:
            s[0] = -sx * 0.22
        side = -sx
        cands = [s, s + (0, 0.09), s - (0, 0.09), s + (0, 0.18), s - (0, 0.18)]
        cands += [(side * 0.25, y) for y in (0.2, -0.2, 0.0)]
        cands = [c for c in cands if abs(c[1]) <= REACH_Y - 0.05] or cands
        return self.free_spot(cands, key)

    def handoff_spot(self, arm: str, key: str) -> tuple[float, float]:
        sx = -1.0 if arm == "left" else 1.0
        by = float(self.task.pos("base")[1])
        cands = [(sx * HANDOFF_X, by + d) for d in (0.1, -0.1, 0.18, -0.18)]
        return self.free_spot(cands, key)

    def base_spot(self) -> tuple[float, float]:
        y = float(np.clip(self.task.start["base"][1], -0.1, 0.1))
        return self.free_spot([(0.0, y), (0.0, y + 0.1), (0.0, y - 0.1), (0.0, 0.0)], "base")

    # -- deciding the job --------------------------------------------------------------------------
    def _need(self) -> tuple[str, str | None, str | None, str | None] | None:
        """The due move as (block, onto, spot, required arm), or None when the tower stands; ``spot`` is
        ``"aside"`` or ``"base"`` (resolved once the arm is known)."""
        task, idx = self.task, self.env.tracker.index
        if not self.base_ok():
            on_base = self.resting_on("base")
            if on_base:
                return on_base[0], None, "aside", None
            return "base", None, "base", None
        if idx == 0 or not task.rests_on("mid", "base"):
            for k in self.resting_on("base"):
                if k != "mid":
                    return k, None, "aside", None
            for k in self.resting_on("mid"):
                return k, None, "aside", None
            return "mid", "base", None, task.arm_of["mid"] if idx == 0 else None
        for k in self.resting_on("mid"):
            if k != "top":
                return k, None, "aside", None
        if idx == 2 or not task.rests_on("top", "mid"):
            for k in self.resting_on("top"):
                return k, None, "aside", None
            return "top", "mid", None, task.arm_of["top"] if idx == 2 else None
        return None

    def _assign(self, block: str, onto: str | None, spot: str | None, required: str | None) -> Job:
        holder = self.holder(block)
        if required is not None:
            if holder == required or (holder is None and self.can_reach(required, block)):
                return Job(block, required, onto)
            helper = other_arm(required)
            return Job(block, helper, None, self.handoff_spot(required, block))
        if holder is not None:
            arm = holder
        else:
            side = "left" if self.task.pos(block)[0] < 0 else "right"
            order = [side, other_arm(side)]
            reach = [a for a in order if self.can_reach(a, block)] or order
            free = [a for a in reach if self.held(a) is None]
            arm = (free or reach)[0]
        if spot == "aside":
            return Job(block, arm, None, self.aside_spot(block, arm))
        if spot == "base":
            return Job(block, arm, None, self.base_spot())
        return Job(block, arm, onto)

    def plan(self) -> dict[str, np.ndarray]:
        env = self.env
        if env.tracker.success or self.task.failed:
            return {arm: self._idle(arm, None) for arm in ARMS}
        need = self._need()
        if need is None:  # the tower stands; only the retreat is left
            return {arm: self._idle(arm, None) for arm in ARMS}
        job = self._assign(*need)
        out = {}
        held = self.held(job.arm)
        other = other_arm(job.arm)
        if held is not None and held != job.block:
            out[job.arm] = self._idle(job.arm, None)  # let go of it where it belongs, or put it aside
        elif self._in_the_way(other, job):
            # the other arm is still over the spot (it just put a block there): wait for it to leave
            out[job.arm] = self.hold(job.arm, GRIP_CLOSED) if held else self._home(job.arm)
        else:
            out[job.arm] = self._pick_place(job.arm, job.block, job.onto, job.spot)
        out[other] = self._idle(other, job.block)
        return out

    def _in_the_way(self, other: str, job: Job) -> bool:
        task = self.task
        if job.arm == self.holder(job.block):
            goal = task.pos(job.onto)[:2] if job.onto is not None else np.asarray(job.spot)
        else:
            goal = task.pos(job.block)[:2]
        return bool(np.linalg.norm(self.ee(other)[:2] - goal) < CLEAR_DIST and self.ee(other)[2] < 0.22)

    # -- behaviours --------------------------------------------------------------------------------
    def _idle(self, arm: str, job_block: str | None) -> np.ndarray:
        """Put down whatever the arm holds (let go of the job's block), then go home."""
        held = self.held(arm)
        if held is not None and held != job_block and not self.in_place(held):
            return self._pick_place(arm, held, None, self.aside_spot(held, arm))
        if held is not None or self._releasing(arm):
            return self.hold(arm, GRIP_OPEN)
        self.closing[arm] = 0
        return self._home(arm)

    def _home(self, arm: str) -> np.ndarray:
        """Rise to ``RETREAT_Z`` where the hand is, then head home on a straight line up and out (an arm
        stretched over the far half of the table cannot rise to the home height in place)."""
        p, home = self.ee(arm), self.rest_pose(arm)
        self.descending[arm] = False
        if p[2] < RETREAT_Z - 0.02 and np.linalg.norm(p[:2] - home[:2]) > 0.03:
            d_pos = self.env.arms[arm].desired(self.env.data)[0]
            return self.move(arm, (d_pos[0], d_pos[1], RETREAT_Z))
        return self.move(arm, home)

    def _releasing(self, arm: str) -> bool:
        """The fingers touch a block and are not yet open: open in place first (bounded wait)."""
        touching = any(self.env.touched_by(arm, self.task.geom(k)) for k in self.task.keys)
        if touching and self.opening(arm) < 0.065 and self.release_wait[arm] < RELEASE_WAIT:
            self.release_wait[arm] += 1
            return True
        self.release_wait[arm] = 0
        return False

    def _pick_place(self, arm: str, block: str, onto: str | None, spot) -> np.ndarray:
        task = self.task
        if onto is not None:
            dest = task.pos(onto) + np.array([0.0, 0.0, 2 * HALF])
            lower = task.geom(onto)
        else:
            dest = np.array([spot[0], spot[1], HALF])
            lower = task.table_geom
        if self.env.grasped(arm, task.geom(block)):
            self.closing[arm] = 0
            self.release_wait[arm] = 0
            return self._carry(arm, block, dest, lower)
        return self._grasp(arm, block)

    def _grasp(self, arm: str, block: str, tol: float = 0.008) -> np.ndarray:
        """Approach the cube from above with an open gripper, close, wait; retry if the grasp missed."""
        point = self.task.pos(block)
        yaw = self._grip_yaw(arm, block)
        yaw_err = abs(half_turn(self.env.arms[arm].ee_euler(self.env.data)[0] - yaw))
        action = self.closing_step(arm, point, yaw, tol=tol, aligned=yaw_err < YAW_TOL)
        if action is not None:
            return action
        if self._releasing(arm) and not self.env.touched_by(arm, self.task.geom(block)):
            return self.hold(arm, GRIP_OPEN)
        if yaw_err > 2 * YAW_TOL and self.ee(arm)[2] > point[2] + 0.035:
            point = point + np.array([0.0, 0.0, 0.06])  # turn the fingers above the block, then descend
        return self.transit(arm, point, yaw, grip=GRIP_OPEN, safe_z=point[2] + 0.08)

    def _grip_yaw(self, arm: str, block: str) -> float:
        """Arm-frame gripper yaw closing the fingers across the cube's faces: the one nearest to 0,
        unless a neighbouring block lies along that closing line (then the one turned by 90 degrees)."""
        task = self.task
        base_yaw = 0.0 if arm == "left" else np.pi
        first = cube_yaw(wrap_angle(task.face_yaw(block) - base_yaw))
        options = (first, half_turn(first + np.pi / 2))
        p = task.pos(block)
        near = [task.pos(k) - p for k in task.keys if k != block]
        # blocks beside it (not under or on top of it), where the fingers go down
        near = [
            d[:2] for d in near if abs(d[2]) < 1.5 * HALF and 1e-3 < np.linalg.norm(d[:2]) < NEIGHBOUR_DIST
        ]
        if not near:
            return first

        def clash(yaw: float) -> float:
            line = np.array([-np.sin(yaw + base_yaw), np.cos(yaw + base_yaw)])  # the fingers close along it
            return max(abs(float(line @ d)) / float(np.linalg.norm(d)) for d in near)

        return options[1] if clash(options[1]) < clash(options[0]) - 0.2 else first

    def _carry(self, arm: str, block: str, dest: np.ndarray, lower: int) -> np.ndarray:
        """Lift the held block, carry it above ``dest``, lower it slowly onto it and open."""
        task = self.task
        pos = task.pos(block)
        hand = self.ee(arm)
        d_pos, d_yaw, _ = self.env.arms[arm].desired(self.env.data)
        # blocks the carried one must clear: every other block not in a hand (a held one moves too)
        others = [task.pos(k)[2] for k in task.keys if k != block and self.holder(k) is None]
        carry_z = max(dest[2], max(others, default=HALF)) + CLEARANCE
        exy = float(np.linalg.norm(dest[:2] - pos[:2]))
        aligned = exy < ALIGN_TOL or (self.descending[arm] and exy < 0.02)
        if not aligned:
            self.descending[arm] = False
            if pos[2] < carry_z - 0.02 and exy > 0.02:
                return self.move(
                    arm, (d_pos[0], d_pos[1], hand[2] + carry_z - pos[2]), d_yaw, grip=GRIP_CLOSED
                )
            target = hand + (np.array([dest[0], dest[1], carry_z]) - pos)
            if exy <= 0.02:  # close: correct xy without climbing back up
                target[2] = hand[2]
            return self.move(arm, target, d_yaw, grip=GRIP_CLOSED, speed=CARRY_SPEED)
        self.descending[arm] = True
        landed = pos[2] < dest[2] + 0.004 or (
            self.env.in_contact(task.geom(block), lower) and pos[2] < dest[2] + 0.012
        )
        if landed:
            return self.hold(arm, GRIP_OPEN)
        target = hand + (dest - pos) - np.array([0.0, 0.0, 0.003])
        speed = CARRY_SPEED if pos[2] > dest[2] + 0.04 else LOWER_SPEED
        return self.move(arm, target, d_yaw, grip=GRIP_CLOSED, speed=speed)
